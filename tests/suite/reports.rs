//! The default text reports read on a terminal: `cavoid` (the audit) and `cavoid certify` print
//! the verdict first and the entries that do not hold next, within 100 columns; `--verbose`
//! prints the full per-agent ledger, and `--json` is the same whatever the text looks like.

use super::support::cavoid;

fn run(args: &[&str], dir: &std::path::Path) -> (i32, String) {
    let out = cavoid().args(args).current_dir(dir).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
    )
}

fn assert_fits(what: &str, text: &str) {
    for (k, line) in text.lines().enumerate() {
        assert!(
            line.chars().count() <= 100,
            "{what}, line {}: {} columns: {line}",
            k + 1,
            line.chars().count()
        );
    }
}

/// The ledger's ids that do not hold, from `certify --json`.
fn not_holding(scenario: &str, dir: &std::path::Path) -> (Vec<String>, usize) {
    let (_, json) = run(&["certify", scenario, "--variant", "both", "--json"], dir);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let ids = v["not_holding"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect();
    let rows =
        v["ledger"].as_array().unwrap().len() + v["derivation_steps"].as_array().unwrap().len();
    (ids, rows)
}

#[test]
fn the_default_audit_puts_both_verdicts_and_the_failures_on_the_first_screen() {
    let dir = tempfile::tempdir().unwrap();
    let (code, text) = run(&[], dir.path());
    assert_eq!(code, 0, "{text}");
    assert_fits("cavoid", &text);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[2].starts_with("simulation "), "{text}");
    let verdict = lines
        .iter()
        .position(|l| l.starts_with("NOT CERTIFIED"))
        .unwrap();
    assert!(verdict < 6, "{text}");
    let (ids, _) = not_holding("example-a", dir.path());
    assert!(!ids.is_empty());
    let first_screen = lines[..40.min(lines.len())].join("\n");
    for id in &ids {
        assert!(
            first_screen.contains(&format!("  {id}")),
            "{id} is not among the first 40 lines:\n{first_screen}"
        );
    }
    // The simulation's details and the holding entries come after the failures.
    let details = lines
        .iter()
        .position(|l| l.starts_with("scenario "))
        .unwrap();
    let first_fail = lines.iter().position(|l| l.contains(": FAILS")).unwrap();
    assert!(first_fail < details);
    assert!(text.contains("  property_2_1, agents 1-4"), "{text}");
}

#[test]
fn certify_groups_agents_and_verbose_prints_every_row() {
    let dir = tempfile::tempdir().unwrap();
    let (code, text) = run(&["certify", "example-a", "--variant", "both"], dir.path());
    assert_eq!(code, 1);
    assert_fits("cavoid certify", &text);
    assert!(
        text.starts_with("hypothesis ledger of Theorem 5.1"),
        "{text}"
    );
    assert!(
        text.lines().nth(1).unwrap().starts_with("NOT CERTIFIED"),
        "{text}"
    );
    // One line per hypothesis for the holding ones, not one per agent.
    assert_eq!(text.matches("  initial_speed").count(), 1, "{text}");
    let (verbose_code, verbose) = run(
        &["certify", "example-a", "--variant", "both", "--verbose"],
        dir.path(),
    );
    assert_eq!(verbose_code, 1);
    let (_, rows) = not_holding("example-a", dir.path());
    let table_rows = verbose
        .lines()
        .filter(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            l.starts_with("  ")
                && w.len() > 3
                && (w[1] == "-" || w[1].parse::<usize>().is_ok())
                && (w[2] == "design" || w[2] == "file")
        })
        .count();
    assert_eq!(table_rows, rows, "{verbose}");
    assert_eq!(verbose.matches("  initial_speed").count(), 4);
}

#[test]
fn a_certified_design_reports_certified_first() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = format!(
        "{}/scenarios/designed_example_a_paper.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let (code, text) = run(&["certify", &scenario], dir.path());
    assert_eq!(code, 0, "{text}");
    assert_fits("cavoid certify (certified)", &text);
    assert!(
        text.lines()
            .nth(1)
            .unwrap()
            .starts_with("CERTIFIED: Theorem 5.1"),
        "{text}"
    );
    assert!(!text.contains("entries that do not hold"), "{text}");
}

#[test]
fn corollary_5_1_reports_fit_too() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = format!(
        "{}/scenarios/paper_example_b.json",
        env!("CARGO_MANIFEST_DIR")
    );
    for variant in ["paper", "both"] {
        let (code, text) = run(&["certify", &scenario, "--variant", variant], dir.path());
        assert_eq!(code, 1, "{text}");
        assert_fits("cavoid certify example B", &text);
        assert!(
            text.starts_with("hypothesis ledger of Corollary 5.1 (Delta = 0) (interval"),
            "{text}"
        );
        assert!(
            text.lines().nth(1).unwrap().starts_with("NOT CERTIFIED"),
            "{text}"
        );
    }
}
