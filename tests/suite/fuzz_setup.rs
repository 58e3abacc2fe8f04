//! `cargo fuzz run <target>` on the default (stable) toolchain relies on `.cargo/config.toml`
//! naming every crate of the fuzz build in `RUSTC_BOOTSTRAP` (see the comment there). This test
//! keeps that list equal to the fuzz crate's target dependency graph (plus its binaries and
//! cargo's probe `___`), so that a new dependency cannot silently break the literal command.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn bootstrap_list() -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join(".cargo/config.toml")).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("RUSTC_BOOTSTRAP"))
        .expect("RUSTC_BOOTSTRAP in .cargo/config.toml");
    let value = line.split('"').nth(1).expect("a quoted value");
    value.split(',').map(str::to_string).collect()
}

fn fuzz_bins() -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join("fuzz/Cargo.toml")).unwrap();
    let mut bins = BTreeSet::new();
    let mut in_bin = false;
    for l in text.lines() {
        let l = l.trim();
        if l.starts_with('[') {
            in_bin = l == "[[bin]]";
        } else if in_bin && l.starts_with("name") {
            bins.insert(l.split('"').nth(1).unwrap().to_string());
        }
    }
    bins
}

#[test]
fn every_fuzz_target_has_a_source_and_a_seed_corpus() {
    for b in fuzz_bins() {
        assert!(
            root().join(format!("fuzz/fuzz_targets/{b}.rs")).is_file(),
            "fuzz/fuzz_targets/{b}.rs"
        );
        let src =
            std::fs::read_to_string(root().join(format!("fuzz/fuzz_targets/{b}.rs"))).unwrap();
        assert!(
            src.contains("seeds::sync(env!(\"CARGO_MANIFEST_DIR\")"),
            "{b} must start from the committed seeds (seeds::sync in its init)"
        );
        let corpus = if b == "planted" {
            "adversarial_init"
        } else {
            b.as_str()
        };
        assert!(
            std::fs::read_dir(root().join("corpus").join(corpus))
                .map(|d| d.count() > 0)
                .unwrap_or(false),
            "corpus/{corpus} has seeds"
        );
    }
}

#[test]
fn bootstrap_list_matches_the_fuzz_dependency_graph() {
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args([
            "tree",
            "--manifest-path",
            "fuzz/Cargo.toml",
            "-e",
            "normal,no-proc-macro",
            "--prefix",
            "none",
            "-f",
            "{lib}",
        ])
        .current_dir(root())
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut want: BTreeSet<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap_or("").to_string())
        .filter(|s| !s.is_empty())
        .collect();
    want.extend(fuzz_bins());
    want.insert("___".into());
    let have = bootstrap_list();
    let missing: Vec<_> = want.difference(&have).collect();
    let extra: Vec<_> = have.difference(&want).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "RUSTC_BOOTSTRAP in .cargo/config.toml must list exactly the fuzz build's crates: \
         missing {missing:?}, not in the graph {extra:?}"
    );
}
