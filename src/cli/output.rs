//! Files the CLI writes, through [`crate::atomic`]: a temporary file in the target directory,
//! renamed when complete (a reader never sees a half-written file, an interrupted run never
//! destroys a saved one); devices, FIFOs and `-` written through.

use std::io::Write;
use std::path::Path;

pub use crate::atomic::{check_writable, write_atomic, AtomicFile};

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
