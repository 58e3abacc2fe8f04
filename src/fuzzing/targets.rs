//! The bodies of the fuzz targets, here so that `cargo test` can run them on saved inputs through
//! the same code. Each returns `Err(message)` for a confirmed finding (the target panics with it).

use super::case::{decode, Stress, Target};
use super::oracle::{confirm, feedback, robustness_levels, run};
use crate::controller::AvoidanceFunction;
use crate::scenario::ControllerSpec;
use crate::vecops;
use arbitrary::Unstructured;

/// Report stress-mode violations too (hunting planted defects), not only theorem-mode ones.
pub fn report_stress() -> bool {
    static FLAG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FLAG.get_or_init(|| {
        std::env::var("CAVOID_FUZZ_REPORT")
            .map(|v| v == "all")
            .unwrap_or(false)
    })
}

/// Give libFuzzer the robustness feedback (default) or not (`CAVOID_FUZZ_FEEDBACK=0`, for the
/// comparison in `benches/results/2026-12-13-fuzz-planted.md`).
pub fn feedback_enabled() -> bool {
    static FLAG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FLAG.get_or_init(|| {
        std::env::var("CAVOID_FUZZ_FEEDBACK")
            .map(|v| v != "0")
            .unwrap_or(true)
    })
}

/// The controller the closed-loop targets attack: `CAVOID_CONTROLLER=paper|orca|cbf` (default
/// paper), or a JSON object as in a scenario's `"controller"` field (e.g.
/// `CAVOID_CONTROLLER='{"law":"cbf","radius":4}'`). An unreadable value is a usage error: the
/// target panics at its first input with the reason rather than fuzz the wrong law.
pub fn controller_override() -> Option<&'static ControllerSpec> {
    static SPEC: std::sync::OnceLock<Option<ControllerSpec>> = std::sync::OnceLock::new();
    SPEC.get_or_init(|| {
        let v = std::env::var("CAVOID_CONTROLLER").ok()?;
        if v.trim().is_empty() {
            return None;
        }
        Some(parse_controller(&v).unwrap_or_else(|e| panic!("CAVOID_CONTROLLER: {e}")))
    })
    .as_ref()
}

/// `paper`, `orca`, `cbf`, or a JSON controller object.
pub fn parse_controller(v: &str) -> Result<ControllerSpec, String> {
    let text = if v.trim_start().starts_with('{') {
        v.to_string()
    } else {
        format!(
            "{{\"law\":{}}}",
            serde_json::Value::String(v.trim().to_string())
        )
    };
    crate::scenario::from_json_object::<ControllerSpec>(&text, "a controller")
        .map_err(|e| format!("expected paper, orca, cbf or a controller object, got {v:?}: {e}"))
}

/// `adversarial_noise` / `adversarial_init` against the law of `CAVOID_CONTROLLER`.
pub fn closed_loop(target: Target, data: &[u8]) -> Result<(), String> {
    closed_loop_law(target, data, controller_override())
}

/// `adversarial_noise` / `adversarial_init` against `law` (None: the paper's), whatever the
/// environment says (the replay tests use it).
pub fn closed_loop_law(
    target: Target,
    data: &[u8],
    law: Option<&ControllerSpec>,
) -> Result<(), String> {
    let Some(case) = decode(target, data) else {
        return Ok(());
    };
    let case = match law {
        Some(spec) => case.with_controller(spec.clone()),
        None => case,
    };
    attack_case(target, case)
}

/// The closed-loop targets against a controller of your own (a fuzz target of five lines; see
/// `examples/my_controller.rs`): the same decoding, oracle, confirmation and feedback.
pub fn closed_loop_custom(
    target: Target,
    data: &[u8],
    controller: &std::sync::Arc<dyn crate::controller::Controller>,
) -> Result<(), String> {
    let Some(case) = decode(target, data) else {
        return Ok(());
    };
    attack_case(target, case.with_custom(controller.clone()))
}

fn attack_case(target: Target, case: super::case::Case) -> Result<(), String> {
    let Some((sys, result, violations)) = run(&case) else {
        return Ok(());
    };
    if let (Ok(s), true) = (&result, feedback_enabled()) {
        feedback(robustness_levels(&sys, s));
    }
    // A breakdown of a decoded theorem-mode case (its numbers are moderate by construction) is a
    // defect of the simulator or of validation, not a counterexample of the controller.
    if let Some(e) = super::oracle::breakdown(&result) {
        if case.stress == Stress::None && !sys.controller().is_paper() {
            return Err(format!(
                "{e} with the {} law on a case inside the theorem's hypotheses: the law broke down numerically (a finding about that law, or about the simulator: check its inputs)",
                sys.controller().name()
            ));
        }
        if case.stress == Stress::None {
            return Err(format!(
                "{e} on a theorem-mode case: a defect of the simulator or of scenario validation, not a counterexample (do not add it to the corpus; fix the arithmetic and add a test)"
            ));
        }
    }
    let Some(first) = violations.first() else {
        return Ok(());
    };
    if case.stress != Stress::None && !report_stress() && !matches!(target, Target::Planted(_)) {
        return Ok(());
    }
    let law = &case.scenario.controller;
    match confirm(&case, first) {
        Some(v) if case.custom.0.is_some() => Err(format!(
            "confirmed {:?} violation ({:?} mode) of your controller: {v}",
            v.kind, case.stress
        )),
        Some(v) => Err(format!(
            "confirmed {:?} violation ({:?} mode, {} law): {v}; add it with `cavoid corpus add <artifact> --target {}{}`",
            v.kind,
            case.stress,
            law.law_name(),
            match target {
                Target::Planted(_) => target.stem().replacen("planted-", "planted:", 1),
                t => t.name().to_string(),
            },
            if law.is_paper() {
                String::new()
            } else {
                format!(" --controller '{}'", serde_json::to_string(law).unwrap_or_default())
            }
        )),
        None => Ok(()),
    }
}

/// `planted`: the stress mode named by `CAVOID_PLANTED` (e.g. `theta_wrong_sign`), forced.
pub fn planted_target() -> Option<Target> {
    static T: std::sync::OnceLock<Option<Target>> = std::sync::OnceLock::new();
    *T.get_or_init(|| {
        std::env::var("CAVOID_PLANTED")
            .ok()
            .and_then(|s| Target::from_name(&format!("planted:{s}")))
    })
}

/// `lipschitz`: |grad V^a(z1) - grad V^a(z2)| <= L |z1 - z2| on segments inside Y, for the
/// paper's L (7) and the tight L* = max(1/(r-Delta), 1/h, 1/(R_Delta-h)), and |grad V^a| <= 1.
pub fn lipschitz(data: &[u8]) -> Result<(), String> {
    let mut u = Unstructured::new(data);
    let f = |u: &mut Unstructured| u.arbitrary::<u32>().unwrap_or(0) as f64 / u32::MAX as f64;
    let n = if u.arbitrary::<bool>().unwrap_or(false) {
        3
    } else {
        2
    };
    let big_r = 1.0 + 50.0 * f(&mut u);
    let delta = big_r * 0.2 * f(&mut u);
    let rd = big_r - delta;
    let h = rd * (0.05 + 0.9 * f(&mut u));
    let r = delta + (h - delta) * (0.05 + 0.95 * f(&mut u));
    if !(r - delta > 0.0 && r < h && h < rd) {
        return Ok(());
    }
    let point = |u: &mut Unstructured| -> Vec<f64> {
        (0..n).map(|_| (2.0 * f(u) - 1.0) * 1.2 * rd).collect()
    };
    let z1 = point(&mut u);
    let z2 = if u.arbitrary::<bool>().unwrap_or(false) {
        z1.iter()
            .map(|x| x + (2.0 * f(&mut u) - 1.0) * 1e-3 * rd)
            .collect()
    } else {
        point(&mut u)
    };
    // The segment must stay in Y: distance of the segment from the origin >= r - Delta.
    let dz: Vec<f64> = z2.iter().zip(&z1).map(|(a, b)| a - b).collect();
    let t = (-vecops::dot(&z1, &dz) / vecops::norm2(&dz).max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    let closest: Vec<f64> = z1.iter().zip(&dz).map(|(a, d)| a + t * d).collect();
    if vecops::norm(&closest) < r - delta {
        return Ok(());
    }
    let av = AvoidanceFunction::new(h, rd);
    let (mut g1, mut g2) = (vec![0.0; n], vec![0.0; n]);
    av.gradient(&z1, &mut g1);
    av.gradient(&z2, &mut g2);
    for g in [&g1, &g2] {
        if vecops::norm(g) > 1.0 + 1e-12 {
            return Err(format!(
                "|grad V^a| = {} > 1 at z = {z1:?}",
                vecops::norm(g)
            ));
        }
    }
    let paper = crate::model::theory::lemma_4_1_paper(n, r, delta, h, rd)[3];
    let tight = crate::model::theory::lemma_4_1_tight(n, r, delta, h, rd);
    let lhs = vecops::dist(&g1, &g2);
    let dist = vecops::norm(&dz);
    for (name, l) in [("paper", paper), ("tight", tight)] {
        // f64 slack: a few ulps of the gradients' magnitude.
        if lhs > l * dist * (1.0 + 1e-9) + 1e-14 {
            return Err(format!("Lipschitz ({name}) violated: |dg| = {lhs} > {l} * {dist} (z1 = {z1:?}, z2 = {z2:?}, r = {r}, Delta = {delta}, h = {h}, R = {big_r})"));
        }
    }
    Ok(())
}

/// `lyapunov_rate`: at random states of a theorem-mode design with errors |d_ij| <= Delta,
/// V_dot (the proof's exact expression) <= 0 (up to rounding).
pub fn lyapunov_rate(data: &[u8]) -> Result<(), String> {
    let Some(case) = decode(Target::AdversarialNoise, data) else {
        return Ok(());
    };
    if case.stress != Stress::None {
        return Ok(());
    }
    let Some(sys) = case.system() else {
        return Ok(());
    };
    let (n, na) = (sys.n(), sys.n_agents());
    let tail = &data[data.len().saturating_sub(512)..];
    let mut u = Unstructured::new(tail);
    let f = |u: &mut Unstructured| u.arbitrary::<u16>().unwrap_or(0) as f64 / 65535.0 * 2.0 - 1.0;
    let span = 2.0 * sys.regions().big_r;
    let q: Vec<f64> = (0..na * n).map(|_| f(&mut u) * span).collect();
    // Only states outside Omega are covered by the proof (separation > r, errors in the ball).
    for i in 0..na {
        for j in i + 1..na {
            if vecops::dist(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n]) <= sys.regions().r {
                return Ok(());
            }
        }
    }
    let qd: Vec<f64> = (0..na * n).map(|_| f(&mut u) * 5.0).collect();
    let mut d: Vec<f64> = (0..na * na * n).map(|_| f(&mut u)).collect();
    for c in d.chunks_mut(n) {
        let m = vecops::norm(c);
        if m > 1.0 {
            c.iter_mut().for_each(|x| *x /= m);
        }
        c.iter_mut().for_each(|x| *x *= sys.delta() * (1.0 - 1e-9));
    }
    let mut inputs = vec![0.0; na * n];
    sys.law()
        .inputs_with_errors(sys.agents(), n, &q, &qd, &d, &mut inputs);
    let rate = crate::model::lyapunov::rate(
        n,
        sys.agents(),
        &sys.law().avoidance,
        sys.law().big_r,
        &q,
        &qd,
        &inputs,
    );
    let scale: f64 = qd.iter().map(|v| v.abs()).sum::<f64>()
        * (1.0 + sys.agents().iter().map(|a| a.gains.mu).fold(0.0, f64::max));
    if rate > 1e-9 * scale {
        return Err(format!("V_dot = {rate} > 0 at q = {q:?}, q_dot = {qd:?}"));
    }
    Ok(())
}

/// `scenario_json`: never a panic; Ok or a clear error.
pub fn scenario_json(data: &[u8]) -> Result<(), String> {
    let Ok(text) = std::str::from_utf8(data) else {
        return Ok(());
    };
    match crate::scenario::Scenario::load(text) {
        Ok((_, sys)) => {
            if sys.steps() * sys.n_agents() as u64 <= 20_000 {
                let _ = crate::sim::simulate(&sys);
            }
            Ok(())
        }
        Err(e) => {
            let m = e.to_string();
            if m.is_empty() {
                Err("empty error message".into())
            } else {
                Ok(())
            }
        }
    }
}
