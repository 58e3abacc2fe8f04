//! The slowest inputs of a corpus directory for a closed-loop target (release, no sanitizer):
//! `cargo run --release -p cavoid-tools --bin fuzz_slowest -- <dir> [noise|init]`.
use cavoid::fuzzing::{decode, Target};
fn main() {
    let dir = std::env::args().nth(1).expect("a corpus directory");
    let target = if std::env::args().nth(2).as_deref() == Some("init") {
        Target::AdversarialInit
    } else {
        Target::AdversarialNoise
    };
    let mut rows = Vec::new();
    let mut total = 0.0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let data = std::fs::read(e.unwrap().path()).unwrap();
        let Some(c) = decode(target, &data) else {
            continue;
        };
        let Some(sys) = c.system() else { continue };
        let t = std::time::Instant::now();
        let s = cavoid::fuzzing::oracle::simulate(&sys);
        let w = t.elapsed().as_secs_f64();
        total += w;
        let (acc, rej, win, rev, stick) = s
            .as_ref()
            .map(|s| {
                (
                    s.integrator.accepted_steps,
                    s.integrator.rejected_steps,
                    s.integrator.window_periods,
                    s.integrator.reversal_shortenings,
                    s.integrator.stick_events,
                )
            })
            .unwrap_or((0, 0, 0, 0, 0));
        let sensing = serde_json::to_value(&c.scenario.sensing).unwrap();
        let kind = sensing
            .get("model")
            .or(sensing.get("kind"))
            .cloned()
            .unwrap_or(sensing.clone());
        rows.push((
            w,
            format!(
                "{:?} N={} n={} T={:.1} steps={} acc={acc} rej={rej} (rev {rev}) stick={stick} win={win} sensing={}",
                c.stress,
                sys.n_agents(),
                sys.n(),
                sys.horizon(),
                sys.steps(),
                kind.to_string().chars().take(60).collect::<String>()
            ),
        ));
    }
    rows.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
    println!("{} inputs, {total:.3} s", rows.len());
    for (w, r) in rows.iter().take(12) {
        println!("{:.4} s ({:.0}%) {r}", w, 100.0 * w / total);
    }
}
