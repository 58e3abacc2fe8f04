//! The Python package (`python/`), as `cargo test` runs it: built into a virtual environment
//! under `target/python-venv` with the README's command (`pip install ./python`, maturin from
//! PyPI), then its pytest suite (against this build's `cavoid` binary) and its examples with
//! small budgets.
//!
//! A test binary of its own: cargo runs test binaries one after another, so the package's
//! timing tests (two threads against one) do not share the cores with the other suites. It needs
//! `python3` with its `venv` module (`$PYTHON` names another interpreter) and the PyPI registry.

use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Run a command in the repository root; its exit code, with its output shown on failure.
fn run(what: &str, cmd: &mut Command) -> i32 {
    let out = cmd
        .current_dir(ROOT)
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let code = out.status.code().unwrap_or(-1);
    if code != 0 {
        eprintln!(
            "{what}: exit {code}\n--- stdout\n{}\n--- stderr\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    } else {
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
    code
}

/// The virtual environment, created on first use, with the package (re)installed.
fn venv() -> PathBuf {
    let dir = Path::new(ROOT).join("target").join("python-venv");
    let python = dir.join("bin").join("python");
    if !python.exists() {
        let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        assert_eq!(
            run("python3 -m venv", Command::new(&base).args(["-m", "venv"]).arg(&dir)),
            0,
            "cannot create a virtual environment with {base} -m venv (set $PYTHON to a Python >= 3.9 with venv)"
        );
    }
    let pip = |args: &[&str]| {
        run(
            &format!("pip install {}", args.join(" ")),
            Command::new(&python)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                ])
                .args(args),
        )
    };
    let started = std::time::Instant::now();
    assert_eq!(pip(&["./python"]), 0, "pip install ./python failed");
    println!(
        "pip install ./python took {:.0} s",
        started.elapsed().as_secs_f64()
    );
    assert_eq!(
        pip(&["pytest", "rtamt", "psy-taliro"]),
        0,
        "cannot install pytest, rtamt and psy-taliro from PyPI"
    );
    python
}

#[test]
fn the_package_builds_and_its_tests_and_examples_pass() {
    let python = venv();
    let code = run(
        "pytest python/tests",
        Command::new(&python)
            .args(["-m", "pytest", "-q", "python/tests"])
            .env("CAVOID_CLI", env!("CARGO_BIN_EXE_cavoid")),
    );
    // pytest exits 5 when it collected no test: not a pass.
    assert_ne!(code, 5, "pytest collected no tests in python/tests");
    assert_eq!(code, 0, "pytest python/tests failed");
    for example in [
        &["python/examples/stl_monitor.py"][..],
        &["python/examples/psytaliro_falsify.py", "--budget", "5"],
        &[
            "python/examples/psytaliro_falsify.py",
            "--budget",
            "5",
            "--model",
            "numpy",
        ],
    ] {
        assert_eq!(
            run(&example.join(" "), Command::new(&python).args(example)),
            0,
            "{} failed",
            example.join(" ")
        );
    }
}
