//! What a corpus of a closed-loop target reaches, by the suite's own counters: how many of its
//! cases bring some pair into the detection region D (within R), the conflict region W (within
//! r_bar), the avoidance region Omega (within r) and the antitarget T (within r*); theta switches,
//! stick events, stress modes and sensing models. Each input is decoded and simulated to the
//! horizon (the full run, not the oracle's verdict-only one), so corpora written by different
//! versions of the fuzzer are measured with the same ruler.
//!
//! ```text
//! cargo run --release -p cavoid-tools --bin fuzz_depth -- <corpus dir> [noise|init]
//! ```
use cavoid::fuzzing::{decode, Target};
use std::collections::BTreeMap;

fn main() {
    let dir = std::env::args().nth(1).expect("a corpus directory");
    let target = match std::env::args().nth(2).as_deref() {
        Some("init") => Target::AdversarialInit,
        _ => Target::AdversarialNoise,
    };
    let (mut inputs, mut cases) = (0, 0);
    let mut regions = [0usize; 4];
    let (mut switches, mut sticks, mut with_switch, mut with_stick) = (0u64, 0u64, 0, 0);
    let mut stress: BTreeMap<String, usize> = BTreeMap::new();
    let mut sensing: BTreeMap<String, usize> = BTreeMap::new();
    let mut entries = std::fs::read_dir(&dir)
        .expect("a readable directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect::<Vec<_>>();
    entries.sort();
    for p in entries {
        let Ok(data) = std::fs::read(&p) else {
            continue;
        };
        inputs += 1;
        let Some(c) = decode(target, &data) else {
            continue;
        };
        let Some(sys) = c.system() else { continue };
        let Ok(s) = cavoid::sim::simulate(&sys) else {
            continue;
        };
        cases += 1;
        *stress.entry(format!("{:?}", c.stress)).or_default() += 1;
        let v = serde_json::to_value(&c.scenario.sensing).unwrap();
        let kind = match (v.get("model"), v.get("kind")) {
            (Some(m), Some(k)) => format!(
                "{}:{}",
                m.as_str().unwrap_or("?"),
                k.as_str().unwrap_or("?")
            ),
            (Some(m), None) => m.as_str().unwrap_or("?").to_string(),
            _ => v.to_string(),
        };
        *sensing.entry(kind).or_default() += 1;
        if let Some(d) = s.min_distance {
            let reg = sys.regions();
            for (k, lim) in [reg.big_r, reg.r_bar, reg.r, reg.r_star].iter().enumerate() {
                regions[k] += usize::from(d <= *lim);
            }
        }
        switches += s.integrator.theta_switches;
        sticks += s.integrator.stick_events;
        with_switch += usize::from(s.integrator.theta_switches > 0);
        with_stick += usize::from(s.integrator.stick_events > 0);
    }
    let pct = |k: usize| 100.0 * k as f64 / cases.max(1) as f64;
    println!("{dir}: {inputs} inputs, {cases} decoded cases");
    println!(
        "  entered D {} ({:.0}%), W {} ({:.0}%), Omega {} ({:.0}%), T {} ({:.0}%)",
        regions[0],
        pct(regions[0]),
        regions[1],
        pct(regions[1]),
        regions[2],
        pct(regions[2]),
        regions[3],
        pct(regions[3])
    );
    println!(
        "  theta switches {switches} in {with_switch} cases ({:.0}%), stick events {sticks} in {with_stick} cases ({:.0}%)",
        pct(with_switch),
        pct(with_stick)
    );
    println!("  stress modes {stress:?}");
    println!("  sensing {sensing:?}");
}
