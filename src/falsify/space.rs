//! The search space of a falsification run: what a candidate may change in a scenario.
//!
//! A candidate is a point x in the unit cube [0, 1]^d. The layout, per agent i (n coordinates
//! each): initial position q_i(0) = nominal + (2x - 1) w_pos, initial velocity in the ball of
//! radius s_i (the cube [-1, 1]^n scaled radially into the ball), target q_i^d = nominal +
//! (2x - 1) w_target; then, when the sensing errors are searched, K piecewise-constant knots per
//! ordered pair (i, j), each a vector in the ball of radius Delta.
//!
//! The box follows the theorem's hypotheses unless the scenario itself is outside them: the speed
//! radius is max(eta_i, |q_dot_i(0)|) and the least initial separation allowed is
//! min(R, the nominal's least separation). So a theorem-mode scenario is searched inside the
//! hypotheses of Theorem 5.1, and a planted stress scenario inside its own stress box.
//! [`SearchSpace::case`] rejects a candidate below the least separation;
//! [`SearchSpace::repair`] moves its initial positions onto the feasible set.

use crate::fuzzing::{Case, Stress};
use crate::scenario::{AdversarySpec, SequenceSpec};
use crate::scenario::{InitialVelocity, PairSequence, SensingSpec};
use crate::vecops;
use serde::{Deserialize, Serialize};

/// How the sensing errors are searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseChoice {
    /// Piecewise-constant knots in the Delta-ball per ordered pair (when Delta > 0), else none;
    /// a planted case whose defect lives in its sensing model (adversary, delay) keeps it.
    Auto,
    /// Always piecewise-constant knots in the Delta-ball.
    Knots,
    /// The scenario's own sensing model, unchanged.
    Scenario,
    /// The core's closed-loop worst-case adversary that makes neighbours look farther.
    Farther,
    /// The core's closed-loop adversary that pushes V up.
    LyapunovAscent,
}

/// Box sizes of the search space (None: the default named in the field's doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceOptions {
    /// Half-width of the initial-position box around the nominal (m; default R / 2).
    pub position_box: Option<f64>,
    /// Half-width of the target box around the nominal target (m; default R).
    pub target_box: Option<f64>,
    /// Radius of the initial-velocity ball (m/s; default per agent max(eta_i, |q_dot_i(0)|)).
    pub speed: Option<f64>,
    /// Least initial pairwise separation (m; default min(R, the nominal's)).
    pub min_separation: Option<f64>,
    pub noise: NoiseChoice,
    /// Knots per ordered pair (sensing-error search).
    pub knots: usize,
    /// Radius of the searched sensing errors (m): of the knots' ball and the adversaries'
    /// (default: Delta, the hypothesis; the knots stay at Delta (1 - 1e-12)). Above Delta the
    /// cases allow exceeding the bound (`cavoid bracket --hypothesis noise`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_radius: Option<f64>,
}

impl Default for SpaceOptions {
    fn default() -> Self {
        SpaceOptions {
            position_box: None,
            target_box: None,
            speed: None,
            min_separation: None,
            noise: NoiseChoice::Auto,
            knots: 3,
            noise_radius: None,
        }
    }
}

/// Why a space could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpaceError {
    #[error("{field} must be {constraint}, got {got}")]
    Invalid {
        field: &'static str,
        constraint: &'static str,
        got: String,
    },
    #[error("the scenario does not validate: {0}")]
    Scenario(String),
    /// Knots shorter than a sampling period (the sensing sequence holds each for at least one).
    #[error("--knots {knots} makes each knot's period horizon / knots = {period} s shorter than the sampling period simulation.step = {step} s: use at most {most} knots, or a longer --horizon")]
    Knots {
        knots: usize,
        period: f64,
        step: f64,
        most: u64,
    },
}

fn check(field: &'static str, x: Option<f64>, positive: bool) -> Result<(), SpaceError> {
    if let Some(v) = x {
        let ok = v.is_finite()
            && v.abs() <= crate::scenario::MAX_MAGNITUDE
            && if positive { v > 0.0 } else { v >= 0.0 };
        if !ok {
            return Err(SpaceError::Invalid {
                field,
                constraint: if positive {
                    "a finite number in (0, 1e100]"
                } else {
                    "a finite number in [0, 1e100]"
                },
                got: crate::error::num(v),
            });
        }
    }
    Ok(())
}

#[derive(Debug, Clone, PartialEq)]
enum Noise {
    Keep,
    Replace(SensingSpec),
    Knots {
        knots: usize,
        radius: f64,
        period: f64,
        exceeding: bool,
    },
}

/// A candidate that does not satisfy the box's initial hypotheses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Infeasible {
    /// How far the least initial separation is below the allowed one (m).
    pub shortfall: f64,
}

/// The search space around a base case.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    base: Case,
    n: usize,
    na: usize,
    position_box: f64,
    target_box: f64,
    speeds: Vec<f64>,
    /// The least initial separation a candidate must have.
    pub min_separation: f64,
    nominal_q: Vec<Vec<f64>>,
    nominal_target: Vec<Vec<f64>>,
    noise: Noise,
    dim: usize,
    /// FNV-1a 64 of the base case and the box options (see [`SearchSpace::fingerprint`]).
    fingerprint: String,
}

/// The unit interval folded onto itself: the identity on [0, 1], mirrored outside (so that an
/// unconstrained search in R^d maps onto the box without a boundary).
#[inline]
pub fn fold(y: f64) -> f64 {
    let t = y.rem_euclid(2.0);
    if t > 1.0 {
        2.0 - t
    } else {
        t
    }
}

/// Cube coordinates c in [0, 1]^n mapped into the ball of `radius`: 2c - 1 in [-1, 1]^n, scaled
/// radially onto the ball where it leaves it.
fn into_ball(c: &[f64], radius: f64, out: &mut Vec<f64>) {
    out.clear();
    out.extend(c.iter().map(|&x| 2.0 * fold(x) - 1.0));
    let norm = vecops::norm(out);
    let s = if norm > 1.0 { radius / norm } else { radius };
    out.iter_mut().for_each(|x| *x *= s);
}

impl SearchSpace {
    /// The space around `base` (its scenario must validate).
    pub fn new(base: Case, opts: &SpaceOptions) -> Result<SearchSpace, SpaceError> {
        check("position_box", opts.position_box, false)?;
        check("target_box", opts.target_box, false)?;
        check("speed", opts.speed, false)?;
        check("min_separation", opts.min_separation, false)?;
        check("noise_radius", opts.noise_radius, false)?;
        if opts.knots == 0 || opts.knots > 64 {
            return Err(SpaceError::Invalid {
                field: "knots",
                constraint: "in 1..=64",
                got: opts.knots.to_string(),
            });
        }
        let sys = base.system().ok_or_else(|| {
            SpaceError::Scenario(match base.scenario.validate() {
                Err(e) => e.to_string(),
                Ok(_) => "invalid".into(),
            })
        })?;
        let sc = &base.scenario;
        let (n, na) = (sys.n(), sys.n_agents());
        let big_r = sc.detection_radius;
        let delta = sc.sensing_error_bound;
        let nominal_sep = crate::sim::neighbors::closest_pair(na, |i| &sys.agents()[i].q0)
            .map_or(f64::INFINITY, |c| c.0);
        let min_separation = opts.min_separation.unwrap_or(big_r.min(nominal_sep));
        let speeds = sys
            .agents()
            .iter()
            .map(|a| opts.speed.unwrap_or(a.eta.max(vecops::norm(&a.qd0))))
            .collect();
        let keeps_own_model = matches!(
            sc.sensing,
            SensingSpec::Adversary(_) | SensingSpec::Delay(_)
        ) || base.stress == Stress::NoiseAboveDelta;
        let exceeding = opts.noise_radius.is_some_and(|r| r > delta);
        let adversary = |kind| {
            Noise::Replace(SensingSpec::Adversary(AdversarySpec {
                kind,
                radius: opts.noise_radius,
                allow_exceeding_bound: exceeding,
            }))
        };
        let knots = Noise::Knots {
            knots: opts.knots,
            radius: opts.noise_radius.unwrap_or(delta * (1.0 - 1e-12)),
            period: sc.simulation.horizon / opts.knots as f64,
            exceeding,
        };
        let noise = match opts.noise {
            NoiseChoice::Scenario => Noise::Keep,
            NoiseChoice::Auto if keeps_own_model || delta == 0.0 => Noise::Keep,
            NoiseChoice::Auto | NoiseChoice::Knots if delta > 0.0 => knots,
            NoiseChoice::Knots => {
                return Err(SpaceError::Invalid {
                    field: "noise",
                    constraint: "knots only with sensing_error_bound > 0",
                    got: "Delta = 0".into(),
                })
            }
            NoiseChoice::Auto => Noise::Keep,
            NoiseChoice::Farther => adversary(crate::sensing::Adversary::Farther),
            NoiseChoice::LyapunovAscent => adversary(crate::sensing::Adversary::LyapunovAscent),
        };
        if let Noise::Knots { knots, period, .. } = &noise {
            let (knots, period) = (*knots, *period);
            // Each knot holds for horizon / knots, at least one sampling period (the sequence
            // model's own constraint, said here in the search's terms).
            let step = sc.simulation.step;
            if period < step {
                // The most knots whose period (computed as above) is still a sampling period.
                let h = sc.simulation.horizon;
                let mut most = (h / step).floor() as usize + 1;
                while most > 1 && h / (most as f64) < step {
                    most -= 1;
                }
                return Err(SpaceError::Knots {
                    knots,
                    period,
                    step,
                    most: most as u64,
                });
            }
        }
        let knot_dim = match noise {
            Noise::Knots { knots, .. } => na * (na - 1) * knots * n,
            _ => 0,
        };
        let dim = 3 * n * na + knot_dim;
        if dim > 10_000_000 {
            return Err(SpaceError::Invalid {
                field: "knots",
                constraint: "such that the search space has at most 1e7 coordinates (N (N-1) knots n for the sensing errors); use fewer knots or --noise scenario",
                got: format!("{dim} coordinates"),
            });
        }
        let fingerprint = crate::fuzzing::corpus::content_hash(
            &serde_json::to_vec(&(&base, opts)).map_err(|e| SpaceError::Scenario(e.to_string()))?,
        );
        Ok(SearchSpace {
            fingerprint,
            n,
            na,
            position_box: opts.position_box.unwrap_or(big_r / 2.0),
            target_box: opts.target_box.unwrap_or(big_r),
            speeds,
            min_separation,
            nominal_q: sys.agents().iter().map(|a| a.q0.clone()).collect(),
            nominal_target: sys
                .agents()
                .iter()
                .map(|a| a.objective.target.clone())
                .collect(),
            noise,
            dim,
            base,
        })
    }

    /// Number of coordinates of a candidate.
    pub fn dim(&self) -> usize {
        self.dim
    }

    pub fn base(&self) -> &Case {
        &self.base
    }

    /// A hash (FNV-1a 64, hex) of the base case (scenario, stress, target) and the box options:
    /// two runs search the same space exactly when their fingerprints agree (up to collisions of
    /// a 64-bit hash), which is what [`crate::falsify::merge`] checks of shards.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Repair a candidate whose initial separation is below the box's: push the closest pairs
    /// apart (each agent half the deficit, along the line between them; clamped into the position
    /// box) until every pair is at least `min_separation` apart. Returns the repaired candidate
    /// (every coordinate folded into [0, 1]; only initial positions change), or None if 100
    /// rounds do not make it feasible (a box too small for N agents this far apart). A feasible
    /// candidate is returned folded and otherwise unchanged.
    ///
    /// Violations often lie on this boundary (agents that start exactly min_separation apart
    /// interact at once); a search that only rejects infeasible candidates rarely samples it.
    pub fn repair(&self, x: &[f64]) -> Option<Vec<f64>> {
        assert_eq!(x.len(), self.dim, "candidate of the wrong dimension");
        let (n, na) = (self.n, self.na);
        let b = self.position_box;
        let mut out: Vec<f64> = x.iter().map(|&v| fold(v)).collect();
        let feasible = self.case(&out).is_ok();
        if feasible || b <= 0.0 {
            return feasible.then_some(out);
        }
        let mut q: Vec<f64> = (0..na * n)
            .map(|ik| {
                let (i, k) = (ik / n, ik % n);
                self.nominal_q[i][k] + (2.0 * out[3 * n * i + k] - 1.0) * b
            })
            .collect();
        // Aim a little beyond the bound so that rounding in the cube round trip stays feasible.
        let target = self.min_separation * (1.0 + 1e-9) + 1e-12;
        let mut dir = vec![0.0; n];
        for _ in 0..100 {
            let mut moved = false;
            for i in 0..na {
                for j in i + 1..na {
                    let (qi, qj) = (&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n]);
                    let d = vecops::dist(qi, qj);
                    if d >= target {
                        continue;
                    }
                    if d > 0.0 {
                        for k in 0..n {
                            dir[k] = (qi[k] - qj[k]) / d;
                        }
                    } else {
                        dir.iter_mut().for_each(|v| *v = 0.0);
                        dir[(i + j) % n] = 1.0;
                    }
                    let push = 0.5 * (target - d) * (1.0 + 1e-6);
                    for k in 0..n {
                        let (lo_i, hi_i) = (self.nominal_q[i][k] - b, self.nominal_q[i][k] + b);
                        let (lo_j, hi_j) = (self.nominal_q[j][k] - b, self.nominal_q[j][k] + b);
                        q[i * n + k] = (q[i * n + k] + push * dir[k]).clamp(lo_i, hi_i);
                        q[j * n + k] = (q[j * n + k] - push * dir[k]).clamp(lo_j, hi_j);
                    }
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
        for i in 0..na {
            for k in 0..n {
                let c = ((q[i * n + k] - self.nominal_q[i][k]) / b + 1.0) / 2.0;
                out[3 * n * i + k] = c.clamp(0.0, 1.0);
            }
        }
        self.case(&out).is_ok().then_some(out)
    }

    /// Coordinate k of agent i's initial position at cube coordinate c.
    #[inline]
    fn position(&self, i: usize, k: usize, c: f64) -> f64 {
        self.nominal_q[i][k] + (2.0 * fold(c) - 1.0) * self.position_box
    }

    /// Agent i's initial velocity at cube coordinates c (n of them), into `out`.
    #[inline]
    fn velocity(&self, i: usize, c: &[f64], out: &mut Vec<f64>) {
        into_ball(c, self.speeds[i] * (1.0 - 1e-12), out);
    }

    /// The least distance two agents of candidate x would reach over the horizon if each kept
    /// its initial velocity, divided by R: min over pairs of min over t in [0, horizon] of
    /// |(q_i - q_j) + (q_dot_i - q_dot_j) t| (the closest point of approach of conflict
    /// detection in air and sea traffic). Costs O(N^2 n) and no simulation; the falsifier uses
    /// it as a prior for the separation requirement (see `falsify`). Neither the control law
    /// nor the targets enter it: it ranks candidates by how directly their initial motion
    /// brings a pair together. Infeasibility is not checked.
    pub fn ballistic_closest_approach(&self, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.dim, "candidate of the wrong dimension");
        let (n, na) = (self.n, self.na);
        let horizon = self.base.scenario.simulation.horizon;
        let mut q = vec![0.0; na * n];
        let mut v = vec![0.0; na * n];
        let mut buf = Vec::with_capacity(n);
        for i in 0..na {
            let c = &x[3 * n * i..3 * n * (i + 1)];
            for k in 0..n {
                q[i * n + k] = self.position(i, k, c[k]);
            }
            self.velocity(i, &c[n..2 * n], &mut buf);
            v[i * n..(i + 1) * n].copy_from_slice(&buf);
        }
        let mut least = f64::INFINITY;
        for i in 0..na {
            for j in i + 1..na {
                let (mut pp, mut pw, mut ww) = (0.0, 0.0, 0.0);
                for k in 0..n {
                    let p = q[i * n + k] - q[j * n + k];
                    let w = v[i * n + k] - v[j * n + k];
                    pp += p * p;
                    pw += p * w;
                    ww += w * w;
                }
                let t = if ww > 0.0 {
                    (-pw / ww).clamp(0.0, horizon)
                } else {
                    0.0
                };
                // |p + w t|^2 = pp + 2 t pw + t^2 ww (>= 0 up to rounding).
                let d2 = (pp + t * (2.0 * pw + t * ww)).max(0.0);
                least = least.min(d2.sqrt());
            }
        }
        least / self.base.scenario.detection_radius
    }

    /// The case a candidate describes (coordinates outside [0, 1] are folded back), or how far it
    /// is from the initial hypotheses of the box.
    pub fn case(&self, x: &[f64]) -> Result<Case, Infeasible> {
        assert_eq!(x.len(), self.dim, "candidate of the wrong dimension");
        let (n, na) = (self.n, self.na);
        let mut case = self.base.clone();
        let mut buf = Vec::with_capacity(n);
        let mut q0 = Vec::with_capacity(na);
        for i in 0..na {
            let c = &x[3 * n * i..3 * n * (i + 1)];
            let q: Vec<f64> = (0..n).map(|k| self.position(i, k, c[k])).collect();
            self.velocity(i, &c[n..2 * n], &mut buf);
            let a = &mut case.scenario.agents[i];
            a.initial_velocity = InitialVelocity::Vector(buf.clone());
            a.objective.target = (0..n)
                .map(|k| {
                    self.nominal_target[i][k] + (2.0 * fold(c[2 * n + k]) - 1.0) * self.target_box
                })
                .collect();
            a.initial_position = q.clone();
            q0.push(q);
        }
        let least =
            crate::sim::neighbors::closest_pair(na, |i| &q0[i]).map_or(f64::INFINITY, |c| c.0);
        if least < self.min_separation {
            return Err(Infeasible {
                shortfall: self.min_separation - least,
            });
        }
        match &self.noise {
            Noise::Keep => {}
            Noise::Replace(spec) => case.scenario.sensing = spec.clone(),
            Noise::Knots {
                knots,
                radius,
                period,
                exceeding,
            } => {
                let mut off = 3 * n * na;
                let mut pairs = Vec::with_capacity(na * (na - 1));
                for i in 0..na {
                    for j in 0..na {
                        if i == j {
                            continue;
                        }
                        let values = (0..*knots)
                            .map(|_| {
                                into_ball(&x[off..off + n], *radius, &mut buf);
                                off += n;
                                buf.clone()
                            })
                            .collect();
                        pairs.push(PairSequence { i, j, values });
                    }
                }
                case.scenario.sensing = SensingSpec::Sequence(SequenceSpec {
                    period: *period,
                    pairs,
                    allow_exceeding_bound: *exceeding,
                });
            }
        }
        Ok(case)
    }
}

#[cfg(test)]
mod tests {
    use super::super::candidates::uniform;
    use super::super::space_of;

    /// With every velocity coordinate at the cube's centre the agents are at rest at their
    /// nominal positions: the closest approach is the least initial distance.
    #[test]
    fn ballistic_closest_approach_at_rest_is_the_least_initial_distance() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/speed_above_eta.json"
        ));
        let sc = &space.base().scenario;
        let least = (0..sc.agents.len())
            .flat_map(|i| (i + 1..sc.agents.len()).map(move |j| (i, j)))
            .map(|(i, j)| {
                crate::vecops::dist(
                    &sc.agents[i].initial_position,
                    &sc.agents[j].initial_position,
                )
            })
            .fold(f64::INFINITY, f64::min);
        let got = space.ballistic_closest_approach(&vec![0.5; space.dim()]);
        let want = least / sc.detection_radius;
        assert!((got - want).abs() <= 1e-14 * want, "{got} vs {want}");
    }

    /// The closed form against a dense scan of the straight-line motions over the horizon: never
    /// above the scan's minimum, and below it by at most what the scan's step can miss.
    #[test]
    fn ballistic_closest_approach_matches_a_dense_scan() {
        for file in [
            include_str!("../../scenarios/planted/hard/speed_above_eta.json"),
            include_str!("../../scenarios/planted/hard/measurement_delay.json"),
        ] {
            let space = space_of(file);
            let big_r = space.base().scenario.detection_radius;
            let horizon = space.base().scenario.simulation.horizon;
            let steps = 20_000;
            for k in 0..20 {
                let Some(x) = space.repair(&uniform(9, k, 0, space.dim())) else {
                    continue;
                };
                let case = space.case(&x).expect("a repaired candidate is feasible");
                let agents = &case.scenario.agents;
                let vel = |a: &crate::scenario::AgentSpec| match &a.initial_velocity {
                    crate::scenario::InitialVelocity::Vector(v) => v.clone(),
                    _ => unreachable!("the space sets vectors"),
                };
                let (mut scan, mut fastest) = (f64::INFINITY, 0.0f64);
                for i in 0..agents.len() {
                    for j in i + 1..agents.len() {
                        let (vi, vj) = (vel(&agents[i]), vel(&agents[j]));
                        let w: Vec<f64> = vi.iter().zip(&vj).map(|(a, b)| a - b).collect();
                        fastest = fastest.max(crate::vecops::norm(&w));
                        for s in 0..=steps {
                            let t = horizon * s as f64 / steps as f64;
                            let p: Vec<f64> = (0..w.len())
                                .map(|c| {
                                    agents[i].initial_position[c] - agents[j].initial_position[c]
                                        + w[c] * t
                                })
                                .collect();
                            scan = scan.min(crate::vecops::norm(&p));
                        }
                    }
                }
                let got = space.ballistic_closest_approach(&x) * big_r;
                let slack = fastest * horizon / steps as f64;
                assert!(got <= scan * (1.0 + 1e-12), "{got} above the scan's {scan}");
                assert!(
                    got >= scan - slack,
                    "{got} below the scan's {scan} - {slack}"
                );
            }
        }
    }

    /// Repair moves only initial positions, lands every pair at >= min_separation inside the
    /// box, and leaves a feasible candidate alone.
    #[test]
    fn repair_lands_on_the_feasible_set() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/r_below_condition_i.json"
        ));
        let (n, na) = (
            space.base().scenario.dimension,
            space.base().scenario.agents.len(),
        );
        let (mut repaired, mut feasible) = (0, 0);
        for k in 0..300 {
            let x = uniform(3, k, 0, space.dim());
            match (space.case(&x), space.repair(&x)) {
                (Ok(_), Some(r)) => {
                    feasible += 1;
                    assert_eq!(r, x, "a feasible candidate is returned unchanged");
                }
                (Ok(_), None) => panic!("a feasible candidate must repair to itself"),
                (Err(_), Some(r)) => {
                    repaired += 1;
                    let c = space.case(&r).expect("repaired candidate is feasible");
                    assert!(r.iter().all(|v| (0.0..=1.0).contains(v)));
                    for i in 0..na {
                        let o = 3 * n * i;
                        // Velocities and targets untouched.
                        assert_eq!(&r[o + n..o + 3 * n], &x[o + n..o + 3 * n]);
                    }
                    let q: Vec<_> = c
                        .scenario
                        .agents
                        .iter()
                        .map(|a| &a.initial_position)
                        .collect();
                    for i in 0..na {
                        for j in i + 1..na {
                            let d = crate::vecops::dist(q[i], q[j]);
                            assert!(d >= space.min_separation, "{d} < {}", space.min_separation);
                        }
                    }
                }
                (Err(_), None) => {}
            }
        }
        assert!(
            repaired > 100 && feasible > 0,
            "{repaired} repaired, {feasible} feasible"
        );
    }
}
