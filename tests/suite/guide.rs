//! The commands that the README and the user guide (`docs/src/*.md`) show, run as typed, so the
//! documentation cannot drift from the code.
//!
//! Every line of a fenced ```` ```sh ```` block is a command (a leading `$ ` is dropped, a trailing
//! `\` continues it, `&&` chains commands, a final `> FILE` redirects standard output, and a
//! trailing ` # comment` is a comment). What each command must do:
//!
//! - `cavoid ARGS` (also `cargo run --release [-- ARGS]`): its arguments must parse, and it is run
//!   with the debug-profile binary in a scratch directory holding copies of `scenarios/` and
//!   `corpus/` (one directory per page, so a page's commands see each other's files). Its exit code
//!   must be 0, or the one the comment names (`# exit 1`). A comment containing `(not run)` keeps
//!   it to the parse: for commands that take hours (a day of fuzzing, a 16-machine job) or that
//!   name files only a run on the reader's machine makes (`crash-<sha1>`).
//! - `cargo fuzz run|build|cmin|tmin|coverage TARGET ...`: the target must exist in `fuzz/`; the
//!   fuzz targets are run, as typed, by `.ci/run`.
//! - `cargo run ... --example E`, `cargo run -p cavoid-tools --bin B`, `cargo test --test T`,
//!   `cargo bench --bench B`: the example, tool, test or benchmark must exist.
//! - `cargo test`, `cargo doc`, `cargo build`, `mdbook build docs`, `.ci/setup`, `.ci/run`: what
//!   `.ci/run` runs; checked to be one of these forms.
//!
//! Anything else in an `sh` block fails this test: shell scripts (a Slurm array, a loop) go in
//! ```` ```bash ```` blocks, program output in ```` ```text ```` blocks.

use clap::Parser;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The longest a guide command may take in the test profile: the guide's runnable commands are
/// meant to be quick (a long campaign is shown with its budget and `(not run)`).
const COMMAND_TIMEOUT: Duration = Duration::from_secs(300);

/// One command of a page: where it is, its words, what it must do.
#[derive(Debug)]
struct Step {
    at: String,
    words: Vec<String>,
    stdout: Option<String>,
    exit: i32,
    run: bool,
}

/// The logical lines of every ```sh block of a markdown file, with their line numbers.
fn sh_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut in_other = false;
    let mut pending: Option<(usize, String)> = None;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let trimmed = raw.trim_start();
        if let Some(info) = trimmed.strip_prefix("```") {
            if in_sh || in_other {
                in_sh = false;
                in_other = false;
            } else if info.trim() == "sh" {
                in_sh = true;
            } else {
                in_other = true;
            }
            continue;
        }
        if !in_sh {
            continue;
        }
        let body = raw.trim();
        let body = body.strip_prefix("$ ").unwrap_or(body);
        let (mut start, mut acc) = pending.take().unwrap_or((line_no, String::new()));
        if acc.is_empty() {
            start = line_no;
        }
        if let Some(head) = body.strip_suffix('\\') {
            acc.push_str(head);
            acc.push(' ');
            pending = Some((start, acc));
            continue;
        }
        acc.push_str(body);
        let acc = acc.trim().to_string();
        if !acc.is_empty() && !acc.starts_with('#') {
            out.push((start, acc));
        }
    }
    out
}

/// Splits `cmd # comment` at the first `#` that starts a word outside quotes.
fn split_comment(line: &str) -> (&str, &str) {
    let (mut single, mut double) = (false, false);
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'\'' if !double => single = !single,
            b'"' if !single => double = !double,
            b'#' if !single && !double && (i == 0 || bytes[i - 1] == b' ') => {
                return (line[..i].trim(), line[i + 1..].trim());
            }
            _ => {}
        }
    }
    (line.trim(), "")
}

/// The exit code a comment names (`exit 1`, `-> exit 2`), or 0.
fn expected_exit(comment: &str) -> i32 {
    let words: Vec<&str> = comment.split_whitespace().collect();
    words
        .windows(2)
        .find(|w| w[0] == "exit" || w[0].ends_with("exit"))
        .and_then(|w| {
            w[1].trim_matches(|c: char| !c.is_ascii_digit())
                .parse()
                .ok()
        })
        .unwrap_or(0)
}

fn steps_of(page: &str, text: &str) -> Vec<Step> {
    let mut steps = Vec::new();
    for (line_no, line) in sh_lines(text) {
        let at = format!("{page}:{line_no}");
        let (cmd, comment) = split_comment(&line);
        let exit = expected_exit(comment);
        let run = !comment.contains("(not run)");
        for part in cmd.split("&&") {
            let part = part.trim();
            let (part, stdout) = match part.rsplit_once(" > ") {
                Some((c, f)) => (c.trim(), Some(f.trim().to_string())),
                None => (part, None),
            };
            assert!(
                !part.contains(" | ") && !part.contains(';'),
                "{at}: `{part}`: pipes and `;` are not run by tests/suite/guide.rs; \
                 use a ```bash block for scripts"
            );
            let words = shell_words::split(part)
                .unwrap_or_else(|e| panic!("{at}: cannot split `{part}`: {e}"));
            steps.push(Step {
                at: at.clone(),
                words,
                stdout,
                exit,
                run,
            });
        }
    }
    steps
}

fn exists(rel: &str) -> bool {
    Path::new(ROOT).join(rel).exists()
}

fn fuzz_targets() -> Vec<String> {
    let dir = Path::new(ROOT).join("fuzz/fuzz_targets");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    names
}

/// The value after `flag` in `words`.
fn value_of<'a>(words: &'a [String], flags: &[&str]) -> Option<&'a str> {
    words
        .iter()
        .position(|w| flags.contains(&w.as_str()))
        .and_then(|k| words.get(k + 1))
        .map(String::as_str)
}

/// What a `cargo` command of the guide means: `Some(args)` when it runs the `cavoid` binary,
/// `None` when it was checked here and is run by `.ci/run`.
fn cargo_step(at: &str, words: &[String]) -> Option<Vec<String>> {
    let sub = words.get(1).map(String::as_str).unwrap_or("");
    match sub {
        "fuzz" => {
            let action = words.get(2).map(String::as_str).unwrap_or("");
            match action {
                "run" | "cmin" | "tmin" | "coverage" => {
                    let target = words.get(3).map(String::as_str).unwrap_or("");
                    let targets = fuzz_targets();
                    assert!(
                        targets.iter().any(|t| t == target),
                        "{at}: `cargo fuzz {action} {target}`: no such fuzz target (have {targets:?})"
                    );
                }
                "build" | "list" => {}
                other => panic!("{at}: `cargo fuzz {other}` is not a cargo-fuzz command we use"),
            }
            None
        }
        "run" => {
            let (cargo, rest) = match words.iter().position(|w| w == "--") {
                Some(k) => (&words[..k], words[k + 1..].to_vec()),
                None => (words, Vec::new()),
            };
            if let Some(example) = value_of(cargo, &["--example"]) {
                assert!(
                    exists(&format!("examples/{example}.rs")),
                    "{at}: no example `{example}` in examples/"
                );
                return None;
            }
            let package = value_of(cargo, &["-p", "--package"]);
            if let Some(bin) = value_of(cargo, &["--bin"]) {
                if package == Some("cavoid-tools") {
                    assert!(
                        exists(&format!("tools/src/bin/{bin}.rs")),
                        "{at}: no tool `{bin}` in tools/src/bin/"
                    );
                    return None;
                }
                assert_eq!(bin, "cavoid", "{at}: unknown binary `{bin}`");
            }
            assert!(
                package.is_none() || package == Some("cavoid"),
                "{at}: unknown package {package:?}"
            );
            Some(rest)
        }
        "test" => {
            if let Some(t) = value_of(words, &["--test"]) {
                assert!(
                    exists(&format!("tests/{t}")) || exists(&format!("proofs/tests/{t}")),
                    "{at}: no test binary `{t}` in tests/ or proofs/tests/"
                );
            }
            None
        }
        "bench" => {
            if let Some(b) = value_of(words, &["--bench"]) {
                assert!(
                    exists(&format!("benches/{b}.rs")),
                    "{at}: no benchmark `{b}` in benches/"
                );
            }
            None
        }
        "doc" | "build" | "fmt" | "clippy" | "install" => None,
        other => panic!("{at}: `cargo {other}` is not a command the guide may show"),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

fn run_cavoid(step: &Step, args: &[String], dir: &Path) {
    let parsed = cavoid::cli::Cli::try_parse_from(
        std::iter::once("cavoid".to_string()).chain(args.iter().cloned()),
    );
    if let Err(e) = &parsed {
        let help = matches!(
            e.kind(),
            clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
        );
        assert!(
            help || step.exit == 2,
            "{}: `cavoid {}` does not parse:\n{e}",
            step.at,
            args.join(" ")
        );
    }
    if !step.run {
        return;
    }
    let stdout = match &step.stdout {
        Some(f) => Stdio::from(std::fs::File::create(dir.join(f)).unwrap()),
        None => Stdio::piped(),
    };
    let mut child = super::support::cavoid()
        .args(args)
        .current_dir(dir)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > COMMAND_TIMEOUT {
            let _ = child.kill();
            panic!(
                "{}: `cavoid {}` ran longer than {COMMAND_TIMEOUT:?}; give it a smaller budget \
                 or mark it `(not run)`",
                step.at,
                args.join(" ")
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        status.code(),
        Some(step.exit),
        "{}: `cavoid {}` exited with {status}, the guide says {}\nstdout (end): {}\nstderr: {}",
        step.at,
        args.join(" "),
        step.exit,
        tail(&String::from_utf8_lossy(&out.stdout)),
        tail(&String::from_utf8_lossy(&out.stderr)),
    );
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(30)..].join("\n")
}

/// The Python package's commands, which `.ci/run` runs in its virtual environment (the
/// install, the tests, the examples; the ```` ```python ```` blocks of docs/src/python.md are run
/// by python/tests/test_guide.py): `pip install ./python [extras]`, `python -m pytest
/// python/tests`, `python python/examples/E.py ...` or `python python/benches/B.py ...` (the
/// file must exist), `python -m venv DIR`.
fn python_step(step: &Step) {
    let w: Vec<&str> = step.words.iter().map(String::as_str).collect();
    match w.as_slice() {
        ["pip", "install", first, ..] => assert!(
            first.starts_with("./python") || w[2..].iter().all(|p| !p.starts_with('.')),
            "{}: the package is installed with `pip install ./python`",
            step.at
        ),
        [_, "-m", "pytest", "python/tests", ..] | [_, "-m", "venv", _] => {}
        [_, file, ..]
            if file.starts_with("python/examples/") || file.starts_with("python/benches/") =>
        {
            assert!(exists(file), "{}: no {file}", step.at)
        }
        _ => panic!(
            "{}: `{}` is not a Python command tests/suite/guide.rs checks",
            step.at,
            w.join(" ")
        ),
    }
}

/// Checks and runs every command of one markdown file (relative to the repository root).
fn check_page(rel: &str) {
    let text =
        std::fs::read_to_string(Path::new(ROOT).join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    copy_dir(&Path::new(ROOT).join("scenarios"), &dir.join("scenarios"));
    copy_dir(&Path::new(ROOT).join("corpus"), &dir.join("corpus"));
    for step in steps_of(rel, &text) {
        let head = step.words.first().map(String::as_str).unwrap_or("");
        match head {
            "cavoid" => run_cavoid(&step, &step.words[1..], dir),
            "cargo" => {
                if let Some(args) = cargo_step(&step.at, &step.words) {
                    run_cavoid(&step, &args, dir);
                }
            }
            ".ci/setup" | ".ci/run" => assert!(exists(head), "{}: no {head}", step.at),
            "pip" | "python" | "python3" => python_step(&step),
            "mdbook" => assert_eq!(
                step.words[1..],
                ["build", "docs"],
                "{}: the guide is built with `mdbook build docs`",
                step.at
            ),
            other => panic!(
                "{}: `{other}` is not a command tests/suite/guide.rs checks; show it in a \
                 ```bash or ```text block, or teach guide.rs to check it",
                step.at
            ),
        }
    }
}

/// The markdown pages whose commands are checked: the README and every page of the guide.
fn pages() -> Vec<String> {
    let root = Path::new(ROOT);
    std::iter::once("README.md".to_string())
        .chain(
            super::support::files_with_extension(&root.join("docs/src"), "md")
                .iter()
                .map(|p| p.strip_prefix(root).unwrap().display().to_string()),
        )
        .collect()
}

/// One test per page (they run in parallel); `every_page_is_listed` keeps the list complete.
macro_rules! guide_pages {
    ($($test:ident => $page:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                check_page($page);
            }
        )*
        const LISTED: &[&str] = &[$($page),*];
    };
}

guide_pages! {
    readme => "README.md",
    summary => "docs/src/SUMMARY.md",
    introduction => "docs/src/introduction.md",
    getting_started => "docs/src/getting-started.md",
    scenario_file => "docs/src/scenario-file.md",
    simulate => "docs/src/simulate.md",
    ledger => "docs/src/ledger.md",
    proofs_findings => "docs/src/proofs-findings.md",
    falsify => "docs/src/falsify.md",
    validate => "docs/src/validate.md",
    bracket => "docs/src/bracket.md",
    fuzzing => "docs/src/fuzzing.md",
    controllers => "docs/src/controllers.md",
    many_machines => "docs/src/many-machines.md",
    exit_codes => "docs/src/exit-codes.md",
    performance => "docs/src/performance.md",
    python => "docs/src/python.md",
    faq => "docs/src/faq.md",
}

#[test]
fn every_page_is_listed() {
    for page in pages() {
        assert!(
            LISTED.contains(&page.as_str()),
            "{page} is not in guide_pages! of tests/suite/guide.rs"
        );
    }
}

#[test]
fn the_checker_reads_commands_as_documented() {
    let text = "```sh\n$ cavoid certify example-a --json > c.json  # exit 1\ncavoid falsify x.json \\\n  --budget 3 # (not run)\n# a comment\n```\n```bash\nsbatch job.sh\n```\n";
    let steps = steps_of("t.md", text);
    assert_eq!(steps.len(), 2);
    assert_eq!(steps[0].words, ["cavoid", "certify", "example-a", "--json"]);
    assert_eq!(steps[0].stdout.as_deref(), Some("c.json"));
    assert_eq!((steps[0].exit, steps[0].run), (1, true));
    assert_eq!(
        steps[1].words,
        ["cavoid", "falsify", "x.json", "--budget", "3"]
    );
    assert_eq!(steps[1].at, "t.md:3");
    assert!(!steps[1].run);
    assert_eq!(
        split_comment("cavoid simulate 'a # b'"),
        ("cavoid simulate 'a # b'", "")
    );
}
