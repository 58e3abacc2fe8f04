//! Files the CLI writes: always to a temporary file in the target directory, then renamed, so
//! a reader never sees a half-written file and an interrupted run never destroys a saved one.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically (temp file in the same directory + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut w = AtomicFile::create(path)?;
    w.write_all(bytes)?;
    w.commit()
}

/// A file that appears at its path only when [`AtomicFile::commit`] succeeds.
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    pub fn create(dest: &Path) -> std::io::Result<Self> {
        let dir = dest
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        let file = std::fs::File::create(&tmp)?;
        Ok(AtomicFile {
            tmp,
            dest: dest.to_path_buf(),
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    pub fn commit(mut self) -> std::io::Result<()> {
        let f = self.file.take().expect("not yet committed");
        let f = f.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&self.tmp, &self.dest)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("open").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("open").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Streams frames into a CSV trace: t, q, q_dot, u per agent and axis, V, pair distances.
pub struct CsvTrace {
    out: AtomicFile,
    n: usize,
    na: usize,
    header_done: bool,
    error: Option<std::io::Error>,
    line: String,
}

impl CsvTrace {
    pub fn create(path: &Path, n: usize, na: usize) -> std::io::Result<Self> {
        Ok(CsvTrace {
            out: AtomicFile::create(path)?,
            n,
            na,
            header_done: false,
            error: None,
            line: String::new(),
        })
    }
    pub fn finish(mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.commit()
    }
}

impl crate::sim::Recorder for CsvTrace {
    fn frame(&mut self, f: &crate::sim::Frame<'_>) {
        use std::fmt::Write as _;
        if self.error.is_some() {
            return;
        }
        let (n, na) = (self.n, self.na);
        let l = &mut self.line;
        l.clear();
        if !self.header_done {
            l.push('t');
            for what in ["q", "qd", "u"] {
                for i in 0..na {
                    for k in 0..n {
                        let _ = write!(l, ",{what}{}_{}", i + 1, k + 1);
                    }
                }
            }
            l.push_str(",V");
            if f.pair_distances.is_some() {
                for i in 0..na {
                    for j in i + 1..na {
                        let _ = write!(l, ",d{}_{}", i + 1, j + 1);
                    }
                }
            }
            l.push('\n');
            self.header_done = true;
        }
        let _ = write!(l, "{}", f.t);
        for v in f.q.iter().chain(f.qd).chain(f.u) {
            let _ = write!(l, ",{v}");
        }
        let _ = write!(l, ",{}", f.lyapunov);
        if let Some(d) = f.pair_distances {
            for v in d {
                let _ = write!(l, ",{v}");
            }
        }
        l.push('\n');
        if let Err(e) = self.out.write_all(l.as_bytes()) {
            self.error = Some(e);
        }
    }
}
