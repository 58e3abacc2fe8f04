//! Files the suite writes (results, traces, figures, corpus entries): nothing a user saved is
//! ever lost or half-written.
//!
//! - A regular file (or a path that does not exist yet) is written to a temporary file next to
//!   it and renamed over it only when complete ([`AtomicFile::commit`]). A symlink is followed to
//!   its real path first, so the link stays and its target is replaced.
//! - `-` is standard output; a path that is not a regular file (a device such as `/dev/null` or
//!   `/dev/full`, a FIFO) or an existing path under `/dev/` or `/proc/` (`/dev/stdout`, also
//!   through a symlink) is written through (appended), never replaced by a regular file. A
//!   directory is refused. A replaced file keeps its permissions.
//! - A temporary file is removed when the write fails, when the rename fails, when the writer
//!   is dropped uncommitted, and on SIGINT/SIGTERM once the binary calls [`remove_pending`] from
//!   its signal handler.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files not yet renamed or removed (for [`remove_pending`]).
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remove every temporary file still pending (call from a signal handler before exiting).
pub fn remove_pending() {
    for p in pending().drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

/// Where the bytes for `dest` go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    Stdout,
    /// Opened and written in place (devices, FIFOs, /dev/*, /proc/*).
    WriteThrough(PathBuf),
    /// Temporary file in `dir`, renamed to `path` (the real path, symlinks resolved).
    Replace {
        path: PathBuf,
    },
}

/// Whether `p` names a device or kernel file (under /dev or /proc, e.g. /dev/stdout, which
/// resolves through /proc/self/fd/1 to whatever standard output is).
fn is_system_path(p: &Path) -> bool {
    p.starts_with("/dev") || p.starts_with("/proc")
}

/// Resolve `dest` (see the module doc). Errors: a directory, a symlink loop.
pub fn destination(dest: &Path) -> std::io::Result<Destination> {
    if dest.as_os_str() == "-" {
        return Ok(Destination::Stdout);
    }
    // Follow symlinks by hand, so that a dangling link still names the file to create.
    let mut path = dest.to_path_buf();
    for _ in 0..40 {
        // An existing path under /dev or /proc (directly or through a link) is written where it
        // is: replacing it would detach it from what it stands for (a device, a shell's
        // redirection of stdout). A new file there (/dev/shm/x) is created as anywhere else.
        if is_system_path(&path) {
            if let Ok(m) = std::fs::metadata(&path) {
                if !m.is_dir() {
                    return Ok(Destination::WriteThrough(path));
                }
            }
        }
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&path)?;
                path = match path.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Ok(m) if m.is_dir() => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    format!("{} is a directory", path.display()),
                ))
            }
            Ok(m) if m.is_file() => return Ok(Destination::Replace { path }),
            Ok(_) => return Ok(Destination::WriteThrough(path)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Destination::Replace { path })
            }
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other(format!(
        "{}: too many levels of symbolic links",
        dest.display()
    )))
}

/// Check, before a long computation, that `dest` can be written: its directory exists and
/// takes a new file (a temporary file is created and removed), or it is a device / FIFO / `-`.
/// Nothing at `dest` is changed.
pub fn check_writable(dest: &Path) -> std::io::Result<()> {
    match destination(dest)? {
        Destination::Stdout | Destination::WriteThrough(_) => Ok(()),
        Destination::Replace { path } => {
            let f = AtomicFile::create(&path)?;
            drop(f);
            Ok(())
        }
    }
}

/// Whether writing `dest` would write over the existing file `input`: the same file by
/// identity (device and inode, after following symlinks, so hard links, `./x` and `../d/x`
/// count; not a comparison of the strings). `-` is not; `/dev/stdout` is when it stands for the
/// input.
pub fn overwrites(dest: &Path, input: &Path) -> bool {
    if dest.as_os_str() == "-" {
        return false;
    }
    // `metadata` follows symlinks; a destination that does not exist yet is not the input.
    match (std::fs::metadata(dest), std::fs::metadata(input)) {
        (Ok(out), Ok(inp)) => same_file(&out, &inp, dest, input),
        _ => false,
    }
}

#[cfg(unix)]
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata, _: &Path, _: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_file(_: &std::fs::Metadata, _: &std::fs::Metadata, a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Check that files can be written into `dir` once it is created: `dir` if it exists, else its
/// nearest existing ancestor, takes a new file. Nothing is created.
pub fn check_dir_writable(dir: &Path) -> std::io::Result<()> {
    let mut d = dir;
    loop {
        match std::fs::metadata(d) {
            Ok(m) if m.is_dir() => return check_writable(&d.join(".cavoid-probe")),
            Ok(_) => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    format!("{} is not a directory", d.display()),
                ))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                d = match d.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
            }
            Err(e) => return Err(e),
        }
    }
}

/// Write `bytes` to `path` (see the module doc).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut w = AtomicFile::create(path)?;
    w.write_all(bytes)?;
    w.commit()
}

enum Sink {
    Temp {
        tmp: PathBuf,
        dest: PathBuf,
        file: std::io::BufWriter<std::fs::File>,
    },
    Through(std::io::BufWriter<std::fs::File>),
    Stdout(std::io::Stdout),
}

/// A file that appears at its path only when [`AtomicFile::commit`] succeeds (or, for the
/// write-through destinations, is written in place).
pub struct AtomicFile {
    sink: Option<Sink>,
}

impl AtomicFile {
    pub fn create(dest: &Path) -> std::io::Result<Self> {
        let sink = match destination(dest)? {
            Destination::Stdout => Sink::Stdout(std::io::stdout()),
            // Appended: a regular file reached as /dev/stdout keeps what was printed before.
            Destination::WriteThrough(p) => Sink::Through(std::io::BufWriter::new(
                std::fs::OpenOptions::new().append(true).open(&p)?,
            )),
            Destination::Replace { path } => {
                let dir = path
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new("."));
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "out".into());
                let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&tmp)
                    .or_else(|e| {
                        // A stale temp file of an earlier process with our pid: replace it.
                        if e.kind() == std::io::ErrorKind::AlreadyExists {
                            std::fs::remove_file(&tmp)?;
                            std::fs::File::create_new(&tmp)
                        } else {
                            Err(e)
                        }
                    })?;
                // The replacement keeps the permissions of the file it replaces.
                if let Ok(m) = std::fs::metadata(&path) {
                    file.set_permissions(m.permissions())?;
                }
                pending().push(tmp.clone());
                Sink::Temp {
                    tmp,
                    dest: path,
                    file: std::io::BufWriter::new(file),
                }
            }
        };
        Ok(AtomicFile { sink: Some(sink) })
    }

    /// Finish: flush, sync and rename (the temporary file is removed if any of it fails).
    pub fn commit(mut self) -> std::io::Result<()> {
        match self.sink.take().expect("not yet committed") {
            Sink::Stdout(mut s) => s.flush(),
            Sink::Through(f) => {
                let f = f.into_inner().map_err(|e| e.into_error())?;
                f.sync_all().or_else(|e| {
                    // Devices and FIFOs may not support fsync.
                    if e.kind() == std::io::ErrorKind::InvalidInput {
                        Ok(())
                    } else {
                        Err(e)
                    }
                })
            }
            Sink::Temp { tmp, dest, file } => {
                let done = (|| {
                    let f = file.into_inner().map_err(|e| e.into_error())?;
                    f.sync_all()?;
                    drop(f);
                    std::fs::rename(&tmp, &dest)
                })();
                if done.is_err() {
                    let _ = std::fs::remove_file(&tmp);
                }
                pending().retain(|p| p != &tmp);
                done
            }
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.sink.as_mut().expect("open") {
            Sink::Temp { file, .. } | Sink::Through(file) => file.write(buf),
            Sink::Stdout(s) => s.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self.sink.as_mut().expect("open") {
            Sink::Temp { file, .. } | Sink::Through(file) => file.flush(),
            Sink::Stdout(s) => s.flush(),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(Sink::Temp { tmp, .. }) = self.sink.take() {
            let _ = std::fs::remove_file(&tmp);
            pending().retain(|p| p != &tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_are_replaced_symlinks_followed_devices_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.json");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        // A symlink stays a symlink; its target gets the bytes.
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("a.json", &link).unwrap();
        write_atomic(&link, b"three").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&f).unwrap(), b"three");
        // A dangling symlink creates its target.
        let dangling = dir.path().join("d.json");
        std::os::unix::fs::symlink("new.json", &dangling).unwrap();
        write_atomic(&dangling, b"four").unwrap();
        assert_eq!(std::fs::read(dir.path().join("new.json")).unwrap(), b"four");
        // Devices are written through, not replaced.
        write_atomic(Path::new("/dev/null"), b"x").unwrap();
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        if Path::new("/dev/full").exists() {
            assert!(write_atomic(Path::new("/dev/full"), &[0u8; 65536]).is_err());
            assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
        }
        // A directory is refused.
        assert!(write_atomic(dir.path(), b"x").is_err());
        // A link to /dev/null is written through; permissions survive a replacement.
        let dn = dir.path().join("null-link");
        std::os::unix::fs::symlink("/dev/null", &dn).unwrap();
        write_atomic(&dn, b"x").unwrap();
        assert!(std::fs::symlink_metadata(&dn)
            .unwrap()
            .file_type()
            .is_symlink());
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&f, b"five").unwrap();
        assert_eq!(
            std::fs::metadata(&f).unwrap().permissions().mode() & 0o777,
            0o600
        );
        // No temporary file is left behind.
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[test]
    fn a_failed_rename_or_an_uncommitted_writer_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("x.csv");
        // The rename fails: dest became a non-empty directory meanwhile.
        let mut w = AtomicFile::create(&dest).unwrap();
        w.write_all(b"data").unwrap();
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join("keep"), b"k").unwrap();
        assert!(w.commit().is_err());
        let mut w = AtomicFile::create(&dir.path().join("y.csv")).unwrap();
        w.write_all(b"partial").unwrap();
        drop(w);
        assert!(!dir.path().join("y.csv").exists());
        let tmp: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect();
        assert!(tmp.is_empty(), "{tmp:?}");
        assert!(!pending().iter().any(|p| p.starts_with(dir.path())));
    }

    #[test]
    fn check_writable_catches_a_bad_path_without_touching_anything() {
        let dir = tempfile::tempdir().unwrap();
        assert!(check_writable(&dir.path().join("missing/dir/out.json")).is_err());
        assert!(check_writable(dir.path()).is_err());
        let ok = dir.path().join("out.json");
        check_writable(&ok).unwrap();
        assert!(!ok.exists());
        check_writable(Path::new("-")).unwrap();
        check_writable(Path::new("/dev/stdout")).unwrap();
    }
}
