//! The layer order of ARCHITECTURE.md, enforced: a module may use only modules of layers below
//! its own (or itself), and the files of one folder module may not use each other in a cycle.
//! The source is read as text: every `crate::a::b` path and every `super::x` outside comments
//! counts, in `use` lines or inline.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level modules of `src/`, lowest layer first (ARCHITECTURE.md, "Layers"). A module
/// may use the modules before it in this list, never one after it.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "base",
        &[
            "limits",
            "error",
            "field",
            "json",
            "vecops",
            "atomic",
            "interrupt",
        ],
    ),
    ("model", &["model", "hypothesis"]),
    ("controller", &["controller"]),
    ("sensing", &["sensing"]),
    ("scenario", &["scenario"]),
    ("simulation", &["sim", "generators"]),
    ("verification", &["check", "certify", "design"]),
    (
        "search",
        &["fuzzing", "validate", "falsify", "attack", "bracket"],
    ),
    ("cli", &["cli"]),
];

fn rank(top: &str) -> Option<usize> {
    LAYERS
        .iter()
        .flat_map(|(_, mods)| mods.iter())
        .position(|m| *m == top)
}

/// `src/a/b.rs` or `src/a/b/mod.rs` -> ["a", "b"].
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    if parts.last().map(String::as_str) == Some("mod") {
        parts.pop();
    }
    parts
}

/// The code of a file without comments (line comments, doc comments, block comments).
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut in_block = 0usize;
    for line in text.lines() {
        let mut l = line;
        if in_block > 0 {
            match l.find("*/") {
                Some(k) => {
                    in_block -= 1;
                    l = &l[k + 2..];
                }
                None => continue,
            }
        }
        // A block comment opens a line (a `/*` inside a string, such as a glob, is not one).
        if l.trim_start().starts_with("/*") {
            if !l.contains("*/") {
                in_block += 1;
            }
            continue;
        }
        // A line comment: `//` not inside a string literal (an even number of quotes before).
        let mut quotes = 0;
        let bytes = l.as_bytes();
        let mut cut = None;
        for k in 0..bytes.len() {
            match bytes[k] {
                b'"' if k == 0 || bytes[k - 1] != b'\\' => quotes += 1,
                b'/' if quotes % 2 == 0 && bytes.get(k + 1) == Some(&b'/') => {
                    cut = Some(k);
                    break;
                }
                _ => {}
            }
        }
        if let Some(k) = cut {
            l = &l[..k];
        }
        out.push_str(l);
        out.push('\n');
    }
    out
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// Every module path a file refers to: `crate::a::b::{c, d::e}` gives [a, b, c] and
/// [a, b, d, e]; `super::x` is resolved against the file's own module path.
fn references(code: &str, me: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (prefix, base) in [
        ("crate::", Vec::new()),
        ("super::", {
            let mut b = me.to_vec();
            b.pop();
            b
        }),
    ] {
        let mut rest = code;
        while let Some(k) = rest.find(prefix) {
            let before = rest[..k].chars().last();
            rest = &rest[k + prefix.len()..];
            if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '$') {
                continue;
            }
            let mut path = base.clone();
            let mut s = rest;
            loop {
                let id = ident_at(s);
                if id.is_empty() {
                    if s.starts_with('{') {
                        // a group: take each item's first identifier
                        let end = s.find('}').unwrap_or(s.len());
                        for item in s[1..end].split(',') {
                            let id = ident_at(item.trim());
                            if !id.is_empty() && id != "self" {
                                let mut p = path.clone();
                                p.push(id.to_string());
                                out.push(p);
                            }
                        }
                    }
                    break;
                }
                path.push(id.to_string());
                s = &s[id.len()..];
                match s.strip_prefix("::") {
                    Some(t) => s = t,
                    None => break,
                }
            }
            if !path.is_empty() {
                out.push(path);
            }
        }
    }
    out
}

struct Tree {
    /// Module paths that are files.
    modules: BTreeSet<Vec<String>>,
}

impl Tree {
    /// The longest prefix of `path` that is a module file.
    fn resolve(&self, path: &[String]) -> Option<Vec<String>> {
        (1..=path.len())
            .rev()
            .map(|k| path[..k].to_vec())
            .find(|p| self.modules.contains(p))
    }
}

fn graph() -> (BTreeMap<Vec<String>, BTreeSet<Vec<String>>>, Vec<String>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = super::support::files_with_extension(&src, "rs");
    let tree = Tree {
        modules: files.iter().map(|f| module_path(&src, f)).collect(),
    };
    let mut edges = BTreeMap::new();
    let mut problems = Vec::new();
    for f in &files {
        let me = module_path(&src, f);
        if me == ["lib"] || me == ["main"] {
            continue; // lib.rs declares the modules; main.rs is the binary
        }
        let text = std::fs::read_to_string(f).unwrap();
        let mut to = BTreeSet::new();
        for r in references(&code(&text), &me) {
            if let Some(target) = tree.resolve(&r) {
                if target != me {
                    to.insert(target);
                }
            } else if !r.is_empty() && rank(&r[0]).is_none() && r[0] != "laws" {
                problems.push(format!(
                    "{}: crate::{} is in no layer",
                    f.display(),
                    r.join("::")
                ));
            }
        }
        edges.insert(me, to);
    }
    (edges, problems)
}

/// Every edge between two top-level modules goes down the layer list.
#[test]
fn every_use_crate_goes_down_the_layers() {
    let (edges, mut problems) = graph();
    for (from, tos) in &edges {
        let Some(rf) = rank(&from[0]) else {
            problems.push(format!(
                "module {} is in no layer of ARCHITECTURE.md",
                from[0]
            ));
            continue;
        };
        for to in tos {
            let rt = rank(&to[0]).unwrap_or(usize::MAX);
            if to[0] != from[0] && rt > rf {
                problems.push(format!(
                    "{} uses {}: {} is in a layer above {}",
                    from.join("::"),
                    to.join("::"),
                    to[0],
                    from[0]
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "layer order broken:\n{}",
        problems.join("\n")
    );
}

/// Inside a folder module, the files (other than its mod.rs, which declares them) use each
/// other without a cycle.
#[test]
fn no_cycle_between_the_files_of_a_module() {
    let (edges, _) = graph();
    // Sibling edges only: a -> b with the same parent, neither the parent itself.
    let sib: BTreeMap<&Vec<String>, Vec<&Vec<String>>> = edges
        .iter()
        .map(|(from, tos)| {
            let parent = &from[..from.len() - 1];
            let s = tos
                .iter()
                .filter(|t| t.len() == from.len() && &t[..t.len() - 1] == parent)
                .collect();
            (from, s)
        })
        .collect();
    fn visit<'a>(
        n: &'a Vec<String>,
        sib: &BTreeMap<&'a Vec<String>, Vec<&'a Vec<String>>>,
        state: &mut BTreeMap<&'a Vec<String>, u8>,
        stack: &mut Vec<&'a Vec<String>>,
    ) -> Option<Vec<String>> {
        match state.get(n) {
            Some(2) => return None,
            Some(1) => {
                let k = stack.iter().position(|m| *m == n).unwrap();
                return Some(stack[k..].iter().map(|m| m.join("::")).collect());
            }
            _ => {}
        }
        state.insert(n, 1);
        stack.push(n);
        for m in sib.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, sib, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(n, 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in sib.keys() {
        if let Some(cycle) = visit(n, &sib, &mut state, &mut Vec::new()) {
            panic!("import cycle: {} -> {}", cycle.join(" -> "), cycle[0]);
        }
    }
}

/// The parser finds what the tests rely on.
#[test]
fn the_reference_parser_reads_groups_and_super() {
    let me = vec!["cli".to_string(), "falsify".to_string()];
    let first = code("use crate::sim::{neighbors::Grid, Summary};\n// use crate::bad::X;\nuse super::bracket::run;\nlet x = crate::vecops::norm(&v);");
    let refs = references(&first, &me);
    let has = |p: &[&str]| {
        refs.iter()
            .any(|r| r.iter().map(String::as_str).eq(p.iter().copied()))
    };
    assert!(
        has(&["sim", "neighbors"]) && has(&["sim", "Summary"]),
        "{refs:?}"
    );
    assert!(has(&["cli", "bracket", "run"]), "{refs:?}");
    assert!(has(&["vecops", "norm"]), "{refs:?}");
    assert!(!refs.iter().any(|r| r[0] == "bad"), "{refs:?}");
    // A glob or a URL inside a string hides nothing after it.
    let text = code("let g = \"part*/*.json\"; let u = \"https://x\"; crate::atomic::f();\nuse crate::sim::Summary;");
    let refs = references(&text, &me);
    assert!(
        refs.iter().any(|r| r[0] == "atomic") && refs.iter().any(|r| r[0] == "sim"),
        "{refs:?}"
    );
}
