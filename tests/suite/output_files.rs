//! Where results go: symlinks are followed, devices written through, `-` is standard output, a
//! bad path is refused before the search, an interrupted run leaves no temporary file, and a
//! full disk is an error, not a panic.

use crate::support::cavoid;
use std::path::Path;
use std::process::Command;

#[test]
fn outputs_follow_symlinks_write_through_devices_and_accept_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.json");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let out = cavoid()
        .args([
            "falsify",
            "example-b",
            "--budget",
            "2",
            "--horizon",
            "3",
            "--no-save",
            "--out",
        ])
        .arg(&link)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&real).unwrap()).unwrap();
    assert!(v["outcome"]["simulations"].is_u64());
    // A device is written through, never replaced by a regular file.
    let out = cavoid()
        .args([
            "simulate",
            "example-b",
            "--horizon",
            "2",
            "--trace",
            "/dev/null",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
    if std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .is_ok()
    {
        let out = cavoid()
            .args([
                "simulate",
                "example-b",
                "--horizon",
                "2",
                "--trace",
                "/dev/full",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("No space left on device"));
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    }
    // `-` is standard output.
    let out = cavoid()
        .args(["simulate", "example-b", "--horizon", "2", "--trace", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("t,q1_1,q1_2"));
    assert!(!Path::new("-").exists());
    // A FIFO stays a FIFO and receives the trace.
    let fifo = dir.path().join("trace.fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap().len())
    };
    let out = cavoid()
        .args(["simulate", "example-b", "--horizon", "2", "--trace"])
        .arg(&fifo)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(reader.join().unwrap() > 1000);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_bad_out_path_is_refused_before_the_search() {
    let t = std::time::Instant::now();
    let out = cavoid()
        .args([
            "falsify",
            "example-a",
            "--budget",
            "100000",
            "--out",
            "/nonexistent/dir/r.json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write /nonexistent/dir/r.json"));
    // (Refused at once: a search of 100000 simulations would take hours.)
    assert!(t.elapsed().as_secs() < 60);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, "").unwrap();
    let out = cavoid()
        .args(["falsify", "example-a", "--budget", "100000", "--corpus"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--corpus"));
}

#[test]
fn sigint_removes_the_temporary_trace() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("x.csv");
    let mut child = cavoid()
        .args([
            "simulate",
            "example-a",
            "--mode",
            "sampled",
            "--horizon",
            "1e6",
            "--trace",
        ])
        .arg(&trace)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the temporary file exists, then interrupt.
    let tmp = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .count()
    };
    let start = std::time::Instant::now();
    while tmp(dir.path()) == 0 && start.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert_eq!(
        tmp(dir.path()),
        1,
        "the trace is written to a temporary file"
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_eq!(tmp(dir.path()), 0, "temporary file left behind");
    assert!(!trace.exists());
}

/// A full disk behind stdout is an error, not a panic (exit 101).
#[test]
fn a_full_disk_behind_standard_output_is_an_error_not_a_panic() {
    if std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .is_ok()
    {
        let out = cavoid()
            .args(["simulate", "example-b", "--horizon", "1", "--json"])
            .stdout(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write to standard output"));
    }
}
