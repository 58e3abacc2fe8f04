//! The text report of one simulation (`simulate`, `audit`): the summary's headline, the
//! per-pair table and the per-agent table.

use super::wrap::labelled;
use crate::sim::Summary;

fn opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into())
}

/// The verdict of a run in one line: the properties the exit code is about.
pub(crate) fn print_verdict(s: &Summary) {
    labelled(
        "simulation",
        15,
        &format!(
            "separation {}, input bound {}, {} (exit code {})",
            if s.separation_holds {
                "holds"
            } else {
                "VIOLATED"
            },
            if s.input_bound_holds {
                "holds"
            } else {
                "VIOLATED"
            },
            if s.collision_free {
                "no collision"
            } else {
                "COLLISION"
            },
            crate::cli::exit::verdict(s)
        ),
    );
}

/// The summary of a run as text.
pub(crate) fn print_summary(s: &Summary) {
    labelled(
        "scenario",
        15,
        &format!(
            "{} ({:?} mode, seed {}, {} agents, n = {})",
            s.scenario, s.mode, s.seed, s.n_agents, s.dimension
        ),
    );
    labelled(
        "horizon",
        15,
        &format!("{} s, step {} s, {} steps", s.horizon, s.step, s.steps),
    );
    match (s.min_distance, s.min_distance_pair, s.min_distance_time) {
        (Some(d), Some(p), Some(t)) => labelled(
            "min distance",
            15,
            &format!(
                "{d:.6} m, agents {{{}, {}}} at t = {t:.4} s",
                p[0] + 1,
                p[1] + 1
            ),
        ),
        _ => labelled(
            "min distance",
            15,
            &format!("no pair came within R = {}", s.detection_radius),
        ),
    }
    labelled(
        "separation",
        15,
        &format!(
            "{} (min distance > r = {})",
            if s.separation_holds {
                "holds"
            } else {
                "VIOLATED"
            },
            s.r
        ),
    );
    labelled(
        "collisions",
        15,
        &format!(
            "{} (min distance > r* = {})",
            if s.collision_free {
                "none"
            } else {
                "COLLISION"
            },
            s.r_star
        ),
    );
    labelled(
        "input bound",
        15,
        &format!(
            "{} (max |u_i|/mu_i = {:.6}, agent {} at t = {:.4} s)",
            if s.input_bound_holds {
                "holds"
            } else {
                "VIOLATED"
            },
            s.max_input_ratio,
            s.max_input_ratio_agent + 1,
            s.max_input_ratio_time
        ),
    );
    labelled(
        "Lyapunov V",
        15,
        &format!(
            "V(0) = {:.6}, final {:.6}, largest increase {:.3e} (t {:.3} -> {:.3})",
            s.lyapunov.initial,
            s.lyapunov.last,
            s.lyapunov.max_increase,
            s.lyapunov.max_increase_from,
            s.lyapunov.max_increase_to
        ),
    );
    labelled(
        "sensing",
        15,
        &format!(
            "max |d_ij| produced {:.6} (model bound {}, Delta = {})",
            s.max_sensing_error,
            s.sensing_declared_bound
                .map(|b| format!("{b}"))
                .unwrap_or_else(|| "none a priori".into()),
            s.sensing_error_bound
        ),
    );
    labelled(
        "integrator",
        15,
        &format!(
            "{}: {} steps accepted, {} rejected, {} stick events",
            s.integrator.method,
            s.integrator.accepted_steps,
            s.integrator.rejected_steps,
            s.integrator.stick_events
        ),
    );
    if let Some(pairs) = &s.pairs {
        if s.pairs_omitted > 0 {
            println!(
                "\nthe {} closest of {} pairs, closest first (--every-pair for all of them):",
                pairs.len(),
                pairs.len() as u64 + s.pairs_omitted
            );
        }
        println!("\npair      min dist   at t [s]   enters D (#)      W          Omega      T");
        for p in pairs {
            println!(
                "{{{},{}}}{:>12.4} {:>10.3} {:>10} ({:>2}) {:>10} {:>10} {:>10}",
                p.pair[0] + 1,
                p.pair[1] + 1,
                p.min_distance,
                p.min_distance_time,
                opt(p.first_detection),
                p.detection_entries,
                opt(p.first_conflict),
                opt(p.first_avoidance),
                opt(p.first_antitarget)
            );
        }
    }
    println!("\nagent  closest  partner  final |q - q^d|  max |u|/mu");
    for a in s.agents.iter().take(64) {
        println!(
            "{:>5} {:>8} {:>8} {:>16.4} {:>11.6}",
            a.agent + 1,
            opt(a.closest_distance),
            a.closest_partner
                .map(|p| (p + 1).to_string())
                .unwrap_or_else(|| "-".into()),
            a.final_target_distance,
            a.max_input_ratio
        );
    }
    println!(
        "\nwall time      {:.3} s, {:.3e} agent-steps/s",
        s.wall_time_s, s.agent_steps_per_second
    );
}
