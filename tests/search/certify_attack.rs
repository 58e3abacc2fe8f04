//! Certify x falsify: random physical specifications ([`cavoid::attack::random_spec`]) become
//! designs (`cavoid design`, paper and tight variants); every design the interval certificate
//! accepts (all_hold: Theorem 5.1, or Corollary 5.1 when Delta = 0, applies) is attacked with
//! the falsifier in theorem mode ([`cavoid::attack::attack`], the runs of `cavoid certify
//! --attack`). A confirmed violation of a certified design contradicts the certificate (or the
//! simulator): it is saved into corpus/counterexamples/ -- where `tests/suite/corpus_replay.rs` replays
//! every `falsify-*.json` as a regression -- and fails the test.
//!
//! Cost: 12 specs x 2 variants synthesized in parallel, each certified design attacked with 90
//! simulations over a 15 s horizon (the CMA-ES runs simulate at least their first generation,
//! 2-3 lambda candidates, whatever their share). About 2-3 minutes on 2 cores.

use cavoid::attack::{self, attack, random_spec, search_space};
use cavoid::fuzzing::Case;
use cavoid::scenario::{AdversarySpec, DynamicsSpec, SensingSpec, SequenceSpec};
use cavoid::scenario::{InitialVelocity, Mode, Scenario};
use cavoid_proofs::Variant;
use rand::RngCore;
use rayon::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// Specs drawn (each synthesized with both variants).
const SPECS: u64 = 12;
/// Seed of the spec stream.
const SPEC_SEED: u64 = 0x5eed_ce27;
/// Simulated time of every design [s].
const HORIZON: f64 = 15.0;
/// Simulations per attacked design (split over its 9 or 3 runs).
const BUDGET: u64 = 90;

struct Design {
    spec: u64,
    variant: Variant,
    scenario: Scenario,
}

struct Drawn {
    drawn: usize,
    certified: Vec<Design>,
}

/// The certified designs of the sweep (synthesized once, in parallel; Delta = 0 designs, which
/// both variants give alike, once).
fn designs() -> &'static Drawn {
    static D: OnceLock<Drawn> = OnceLock::new();
    D.get_or_init(|| {
        let t = std::time::Instant::now();
        let jobs: Vec<(u64, Variant)> = (0..SPECS)
            .flat_map(|k| [(k, Variant::Paper), (k, Variant::Tight)])
            .collect();
        let mut certified: Vec<Design> = jobs
            .par_iter()
            .filter_map(|&(k, variant)| {
                let spec = random_spec(SPEC_SEED, k, HORIZON);
                let syn = cavoid::design::synthesize(&spec, variant).ok()?;
                syn.all_hold.then_some(Design {
                    spec: k,
                    variant,
                    scenario: syn.scenario,
                })
            })
            .collect();
        let mut seen: Vec<Scenario> = Vec::new();
        certified.retain(|d| {
            let new = !seen.contains(&d.scenario);
            if new {
                seen.push(d.scenario.clone());
            }
            new
        });
        eprintln!(
            "{} designs synthesized, {} certified, in {:.1} s",
            jobs.len(),
            certified.len(),
            t.elapsed().as_secs_f64()
        );
        Drawn {
            drawn: jobs.len(),
            certified,
        }
    })
}

/// Whether a case certifies by the route its design was synthesized for.
fn certifies(case: &Case, variant: Variant) -> bool {
    let sys = case.system().expect("a candidate case validates");
    cavoid::certify::certify(&sys, variant).all_hold
}

#[test]
fn no_certified_design_is_falsified() {
    let d = designs();
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/counterexamples");
    let (mut sims, mut runs, mut delta_zero) = (0u64, 0usize, 0usize);
    let mut contradictions = Vec::new();
    for (k, des) in d.certified.iter().enumerate() {
        let seed = 1000 + k as u64;
        let t = std::time::Instant::now();
        let rep = attack(&des.scenario, BUDGET, seed, Some(&corpus)).expect("the attack runs");
        eprintln!(
            "design {k} (spec {}, {:?}, N = {}, n = {}, Delta = {:.3e}): {} simulations in {:.1} s",
            des.spec,
            des.variant,
            des.scenario.agents.len(),
            des.scenario.dimension,
            des.scenario.sensing_error_bound,
            rep.simulations,
            t.elapsed().as_secs_f64()
        );
        sims += rep.simulations;
        runs += rep.runs.len();
        delta_zero += usize::from(des.scenario.sensing_error_bound == 0.0);
        assert_eq!(
            rep.runs.len(),
            attack::plan(des.scenario.sensing_error_bound).len()
        );
        assert_eq!(rep.space.mode, Mode::Continuous);
        assert_eq!(rep.space.min_separation, des.scenario.detection_radius);
        for r in rep.runs.iter().filter(|r| r.violation.is_some()) {
            contradictions.push(format!(
                "spec {} ({:?}, seed {seed}): {:?} guided by {:?} with {:?} noise; saved {:?}; its case re-certifies: {:?}",
                des.spec, des.variant, r.violation, r.property, r.noise, r.saved, r.case_certified
            ));
        }
    }
    eprintln!(
        "certify x falsify: {} designs drawn, {} certified and attacked ({delta_zero} with Delta = 0), {runs} runs, {sims} simulations, {} contradictions",
        d.drawn,
        d.certified.len(),
        contradictions.len()
    );
    assert!(
        contradictions.is_empty(),
        "certified designs falsified (counterexamples saved into corpus/counterexamples/, replayed by tests/suite/corpus_replay.rs):\n{}",
        contradictions.join("\n")
    );
    assert!(
        d.certified.len() >= 12,
        "only {} of {} designs certified: the sweep tests too little",
        d.certified.len(),
        d.drawn
    );
    assert!(
        delta_zero >= 1,
        "no Delta = 0 design (Corollary 5.1) attacked"
    );
    assert!(sims >= d.certified.len() as u64 * 30, "{sims} simulations");
}

/// The attack searches inside the theorem's hypotheses: every candidate case of its search
/// spaces (uniform in the cube, repaired onto the initial-separation constraint as CMA-ES does)
/// has initial separation >= R, speeds <= eta, |d_ij| <= Delta and the continuous loop; for the
/// point-mass designs (cheap to certify) the certificate of the design is recomputed on the case
/// and still holds.
#[test]
fn attacked_cases_stay_inside_the_theorems_hypotheses() {
    let d = designs();
    let (mut checked, mut recertified) = (0, 0);
    for des in d.certified.iter().step_by(2) {
        let point_masses = des
            .scenario
            .agents
            .iter()
            .all(|a| matches!(a.dynamics, DynamicsSpec::PointMass(_)));
        let big_r = des.scenario.detection_radius;
        let delta = des.scenario.sensing_error_bound;
        for (_, noise) in attack::plan(delta).into_iter().take(3) {
            let space = search_space(&des.scenario, noise).expect("the space builds");
            assert_eq!(space.min_separation, big_r);
            let mut rng = cavoid::sensing::PairRng::new(des.spec, 0, 1, 2);
            for c in 0..3 {
                let x: Vec<f64> = (0..space.dim())
                    .map(|_| ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64)
                    .collect();
                let Some(x) = space.repair(&x) else { continue };
                let case = space.case(&x).expect("a repaired candidate is feasible");
                let sc = &case.scenario;
                assert_eq!(sc.simulation.mode, Mode::Continuous);
                for i in 0..sc.agents.len() {
                    for j in i + 1..sc.agents.len() {
                        let dist = cavoid::vecops::dist(
                            &sc.agents[i].initial_position,
                            &sc.agents[j].initial_position,
                        );
                        assert!(dist >= big_r, "initial separation {dist} < R = {big_r}");
                    }
                }
                for (a, b) in sc.agents.iter().zip(&des.scenario.agents) {
                    let InitialVelocity::Vector(v) = &a.initial_velocity else {
                        panic!("the space sets velocity vectors")
                    };
                    assert!(cavoid::vecops::norm(v) <= b.eta);
                }
                match &sc.sensing {
                    SensingSpec::Sequence(SequenceSpec {
                        pairs,
                        allow_exceeding_bound,
                        ..
                    }) => {
                        assert!(!allow_exceeding_bound);
                        for p in pairs {
                            for v in &p.values {
                                assert!(cavoid::vecops::norm(v) <= delta);
                            }
                        }
                    }
                    SensingSpec::Adversary(AdversarySpec {
                        radius,
                        allow_exceeding_bound,
                        ..
                    }) => {
                        assert!(!allow_exceeding_bound);
                        assert!(radius.is_none_or(|r| r <= delta));
                    }
                    other => assert_eq!(other, &des.scenario.sensing),
                }
                checked += 1;
                if point_masses && c == 0 {
                    let variant = if delta == 0.0 {
                        Variant::Paper
                    } else {
                        des.variant
                    };
                    assert!(
                        certifies(&case, variant),
                        "spec {} ({:?}), {noise:?}: a candidate of the attack's space does not certify",
                        des.spec,
                        des.variant
                    );
                    recertified += 1;
                }
            }
        }
    }
    assert!(
        checked >= 12 && recertified >= 2,
        "{checked} candidate cases checked, {recertified} re-certified"
    );
}

/// The budget is split evenly over the runs (the first budget mod K get one more), every run
/// gets at least one simulation, and the seeds differ per run.
#[test]
fn the_budget_is_split_evenly_over_the_runs() {
    assert_eq!(attack::plan(0.1).len(), 9);
    assert_eq!(attack::plan(0.0).len(), 3);
    for (budget, runs) in [(100u64, 9usize), (270, 9), (5, 3), (3, 9)] {
        let shares: Vec<u64> = (0..runs).map(|k| attack::share(budget, runs, k)).collect();
        assert_eq!(shares.iter().sum::<u64>(), budget.max(runs as u64));
        assert!(shares.iter().max().unwrap() - shares.iter().min().unwrap() <= 1);
    }
    let seeds: Vec<u64> = (0..9).map(|k| attack::run_seed(7, k)).collect();
    let mut unique = seeds.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), 9);
}
