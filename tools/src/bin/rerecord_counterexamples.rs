//! Re-record the violations of `corpus/counterexamples/*.json` after a deliberate change of the
//! simulator's numerics (the replay test asserts them bit for bit). Refuses an entry whose
//! violation changed kind or no longer survives confirmation; prints old and new values.
//! Run: `cargo run --release -p cavoid-tools --bin rerecord_counterexamples`.
use cavoid::fuzzing::{check, confirm, decode, CorpusEntry, Target};
use std::path::Path;

fn main() {
    let dir = Path::new("corpus/counterexamples");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("run from the repository root")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("json"))
        .collect();
    paths.sort();
    let mut failed = false;
    for p in paths {
        let mut entry: CorpusEntry =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        let raw = std::fs::read(dir.join(&entry.input)).unwrap();
        let case = if entry.target == Target::Falsify {
            entry.case.clone()
        } else {
            decode(entry.target, &raw).expect("decodes")
        };
        let (_, vs) = check(&case).expect("validates");
        let (Some(new), Some(old)) = (vs.first(), entry.violation.as_ref()) else {
            println!("{}: no violation any more", p.display());
            failed = true;
            continue;
        };
        if new.kind != old.kind || confirm(&case, new).is_none() {
            println!(
                "{}: {:?} -> {:?} (confirmed: {})",
                p.display(),
                old.kind,
                new.kind,
                confirm(&case, new).is_some()
            );
            failed = true;
            continue;
        }
        if new == old {
            continue;
        }
        println!(
            "{}: {:?} value {:e} -> {:e}, time {} -> {}",
            p.display(),
            new.kind,
            old.value,
            new.value,
            old.time,
            new.time
        );
        entry.violation = Some(new.clone());
        let text = serde_json::to_string_pretty(&entry).unwrap() + "\n";
        let tmp = p.with_extension("json.tmp");
        std::fs::write(&tmp, text).unwrap();
        std::fs::rename(&tmp, &p).unwrap();
    }
    if failed {
        std::process::exit(1);
    }
}
