//! What the CLI-level tests of limits, files and messages share: the `cavoid` binary, the
//! paper's examples as JSON, scenario files in a temporary directory, and exit-code checks.

use cavoid::fuzzing::{Case, Stress, Target};
use cavoid::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The files below `dir` (recursively) whose extension is `ext`, sorted.
pub fn files_with_extension(dir: &Path, ext: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, ext, out);
            } else if p.extension().is_some_and(|x| x == ext) {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, ext, &mut out);
    out.sort();
    out
}

pub fn cavoid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cavoid"))
}

pub fn example(name: &str) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/scenarios/paper_example_{name}.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap()
}

pub fn write(dir: &Path, name: &str, v: &serde_json::Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p.to_string_lossy().into_owned()
}

pub fn case_of(v: &serde_json::Value) -> Case {
    Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: serde_json::from_value::<Scenario>(v.clone()).unwrap(),
    }
}

pub fn short_b() -> serde_json::Value {
    let mut b = example("b");
    b["simulation"]["horizon"] = serde_json::json!(4.0);
    b
}

pub fn expect_exit(args: &[&str], code: i32, needle: &str) {
    let out = cavoid().args(args).output().unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(code), "{args:?}: {so} {se}");
    assert!(
        se.contains(needle) || so.contains(needle),
        "{args:?}: expected {needle:?} in {so} {se}"
    );
    for bad in ["NaN", "inf", "null"] {
        assert!(!so.contains(bad), "{args:?} printed {bad}: {so}");
    }
}

pub fn stderr_of(args: &[&str]) -> (Option<i32>, String) {
    let out = cavoid().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
