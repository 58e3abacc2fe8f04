//! The text report of `certify --attack`: the falsifier's runs against a certified design, and
//! the loud line of each contradiction.

use super::wrap::say;
use crate::scenario::Mode;

/// The loud line of a run that found a confirmed violation of a certified design.
pub(crate) fn contradiction_line(r: &crate::attack::AttackRun) -> Option<String> {
    let v = r.violation.as_ref()?;
    let (head, tail) = if r.proved() {
        (
            "CONTRADICTION: a certified design violates",
            "; the validated replay proves it: the certificate is wrong".to_string(),
        )
    } else {
        (
            "UNPROVED: the f64 simulation of a certified design violates",
            format!(
                "; the validated replay does not prove it ({}): not a counterexample to Theorem 5.1 unless proved, the simulator or the certificate is wrong",
                r.validation
                    .as_ref()
                    .map_or("not run".to_string(), |x| format!("{}: {}", x.verdict.as_str(), x.reason))
            ),
        )
    };
    Some(format!(
        "{head} {:?} (t = {:.4} s, pair {}, agent {}, value {} vs threshold {}; {:?}-guided search, {:?} noise, seed {}){}{}{tail}",
        v.kind,
        v.time,
        v.pair.map_or("-".into(), |p| format!("{{{}, {}}}", p[0] + 1, p[1] + 1)),
        v.agent.map_or("-".into(), |a| (a + 1).to_string()),
        v.value,
        v.threshold,
        r.property,
        r.noise,
        r.seed,
        match &r.saved {
            Some(p) => format!("; counterexample saved to {}", p.display()),
            None => "; not saved".into(),
        },
        match r.case_certified {
            Some(true) => "; its case re-certifies",
            Some(false) => "; its case does NOT re-certify (the search left the hypotheses?)",
            None => "",
        },
    ))
}

/// The attack's box, its runs as a table, the totals and every contradiction.
pub(crate) fn print_attack(a: &crate::attack::AttackReport) {
    let s = &a.space;
    println!();
    say("",
            "  ",
            &format!(
        "attack: {} falsifier in theorem mode ({} loop, horizon {} s), budget {} simulations split over {} runs, seed {}",
        match a.method {
            crate::falsify::Method::Cmaes => "CMA-ES",
            crate::falsify::Method::Random => "random",
            crate::falsify::Method::Local => "local",
        },
        match s.mode {
            Mode::Continuous => "continuous",
            Mode::Sampled => "sampled",
        },
        s.horizon,
        a.budget,
        a.runs.len(),
        a.seed
            ));
    say("  ",
            "    ",
            &format!(
        "box: initial positions +- {} m and targets +- {} m around the file's; initial separation >= {} m (R); speeds <= {}; |d_ij| <= Delta = {}",
        s.position_box,
        s.target_box,
        s.min_separation,
        s.speed
            .map_or("eta_i".to_string(), |v| format!("{v} (min eta_i)")),
        s.sensing_error_bound
            ));
    println!(
        "  {:<12} {:<15} {:>20} {:>6} {:>10} {:>11} {:>7}  result",
        "guided by", "noise", "seed", "sims", "least rho", "dmin-r [m]", "t [s]"
    );
    for r in &a.runs {
        println!(
            "  {:<12} {:<15} {:>20} {:>6} {:>10} {:>11} {:>7.1}  {}",
            serde_json::to_value(r.property)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            serde_json::to_value(r.noise)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            r.seed,
            r.simulations,
            r.least_robustness
                .map_or("-".into(), |v| format!("{v:.3e}")),
            r.least_robustness_separation
                .map_or("-".into(), |v| format!("{v:.4}")),
            r.wall_seconds,
            if r.violation.is_some() {
                "VIOLATED"
            } else {
                "none"
            }
        );
    }
    println!(
        "totals: {} simulations in {:.2} s, {} contradiction{} (proved by the validated replay), {} unproved f64 violation{}",
        a.simulations,
        a.wall_seconds,
        a.contradictions,
        if a.contradictions == 1 { "" } else { "s" },
        a.unproved,
        if a.unproved == 1 { "" } else { "s" }
    );
    if a.contradictions == 0 && a.unproved == 0 {
        println!(
            "no confirmed violation: the certificate stands against {} simulations",
            a.simulations
        );
    }
    for r in &a.runs {
        if let Some(line) = contradiction_line(r) {
            say("", "  ", &line);
        }
    }
}
