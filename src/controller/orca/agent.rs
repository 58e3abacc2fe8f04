//! One agent's new velocity: the linear programs, the agent-agent ORCA half-planes,
//! `computeNewVelocity` and the neighbour insertion of RVO2's `Agent.cc` (agents only).
//!
//! The paper is
//!
//! > J. van den Berg, S. J. Guy, M. Lin, D. Manocha, "Reciprocal n-Body
//! > Collision Avoidance", Robotics Research (ISRR 2009), Springer Tracts in
//! > Advanced Robotics 70, pp. 3-19, 2011.
//!
//! Section references below are to that paper as we read it (not checked
//! against its text here): §4.1 (the truncated velocity obstacle
//! `VO^τ_{A|B}`), §4.2 (the reciprocal half-plane `ORCA^τ_{A|B}` built from
//! the vector `u` to the closest point of the VO boundary and its outward
//! normal `n`, each agent taking half of `u`; `ORCA^τ_A` is the intersection of
//! those half-planes with the max-speed disc, and the new velocity is its point
//! closest to the preferred velocity), §4.3 (solved as a randomised-incremental
//! 2-D linear program) and §4.4 ("densely packed conditions": if the program is
//! infeasible, pick the velocity that minimises the maximum violation, a 3-D
//! linear program).
//!
//! Static obstacles are not ported: `Agent.cc`'s obstacle lines and `insertObstacleNeighbor`
//! have no counterpart (the obstacle-line count of [`linear_program3`] is 0 here). The items
//! follow `Agent.cc`'s order; its `computeNeighbors` is
//! [`KdTree::neighbours`](super::kd_tree::KdTree::neighbours) and its `update` is part of
//! [`Simulator::step`](super::simulator::Simulator::step).

use super::line::Line;
use super::real::Real;
use super::vector2::{abs, abs_sq, add, det, div, dot, half, neg, normalize, scale, sub, V2};

/// One neighbour as agent i sees it: relative position (other - self), the other's velocity, the other's radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour<F> {
    /// Position of the neighbour minus position of the agent.
    pub rel_position: V2<F>,
    /// Current velocity of the neighbour.
    pub velocity: V2<F>,
    /// Radius of the neighbour.
    pub radius: F,
}

/// Per-agent ORCA parameters (RVO2's `Agent::radius_`, `timeHorizon_`,
/// `maxSpeed_` and the simulator's `timeStep_`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params<F> {
    /// Radius of the agent.
    pub radius: F,
    /// Time horizon `τ` of the velocity obstacles (paper §4.1): the computed
    /// velocity is collision-free for at least this long w.r.t. other agents.
    pub time_horizon: F,
    /// Control period; only used when two agents already overlap (the VO is
    /// then cut off at `1 / time_step`, so the overlap is resolved in one
    /// step).
    pub time_step: F,
    /// Maximum speed (radius of the velocity disc of paper §4.1).
    pub max_speed: F,
}

// ---------------------------------------------------------------------------
// Linear programs (paper §4.3/§4.4; RVO2 Agent.cc, anonymous namespace).

/// RVO2's `linearProgram1`: solves the 1-D linear program on line
/// `lines[line_no]` subject to the half-planes `lines[..line_no]` and the disc
/// of radius `radius` (paper §4.3, one step of the incremental algorithm).
///
/// With `direction_opt == false` it finds the point on the line closest to
/// `opt_velocity`; with `direction_opt == true` (`opt_velocity` is then a unit
/// direction) the point furthest in direction `opt_velocity`.
///
/// Returns `false` (and leaves `result` untouched) if the feasible interval
/// is empty; otherwise writes the optimum to `result` and returns `true`.
pub fn linear_program1<F: Real>(
    lines: &[Line<F>],
    line_no: usize,
    radius: F,
    opt_velocity: V2<F>,
    direction_opt: bool,
    result: &mut V2<F>,
) -> bool {
    let line = lines[line_no];
    let dot_product = dot(line.point, line.direction);
    let discriminant = dot_product * dot_product + radius * radius - abs_sq(line.point);

    if discriminant < F::ZERO {
        // Max speed circle fully invalidates line `line_no`.
        return false;
    }

    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot_product - sqrt_discriminant;
    let mut t_right = -dot_product + sqrt_discriminant;

    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, sub(line.point, other.point));

        if denominator.abs() <= F::RVO_EPSILON {
            // Lines `line_no` and `i` are (almost) parallel.
            if numerator < F::ZERO {
                return false;
            }
            continue;
        }

        let t = numerator / denominator;

        if denominator >= F::ZERO {
            // Line i bounds line `line_no` on the right.
            t_right = t_right.min(t);
        } else {
            // Line i bounds line `line_no` on the left.
            t_left = t_left.max(t);
        }

        if t_left > t_right {
            return false;
        }
    }

    let t = if direction_opt {
        // Optimise direction: take the right or the left extreme.
        if dot(opt_velocity, line.direction) > F::ZERO {
            t_right
        } else {
            t_left
        }
    } else {
        // Optimise closest point.
        let t = dot(line.direction, sub(opt_velocity, line.point));
        if t < t_left {
            t_left
        } else if t > t_right {
            t_right
        } else {
            t
        }
    };
    *result = add(line.point, scale(t, line.direction));
    true
}

/// RVO2's `linearProgram2`: the 2-D linear program of paper §4.3 — the point
/// of the disc of radius `radius` intersected with the half-planes `lines`
/// that is closest to `opt_velocity` (or, with `direction_opt`, furthest in
/// the unit direction `opt_velocity`), computed incrementally in line order.
///
/// Returns `lines.len()` on success. Otherwise returns the index of the first
/// line on which the program became infeasible, with `result` holding the
/// optimum for the lines before it.
pub fn linear_program2<F: Real>(
    lines: &[Line<F>],
    radius: F,
    opt_velocity: V2<F>,
    direction_opt: bool,
    result: &mut V2<F>,
) -> usize {
    if direction_opt {
        // Optimise direction; `opt_velocity` has unit length here.
        *result = scale(radius, opt_velocity);
    } else if abs_sq(opt_velocity) > radius * radius {
        // Optimise closest point and outside circle.
        *result = scale(radius, normalize(opt_velocity));
    } else {
        // Optimise closest point and inside circle.
        *result = opt_velocity;
    }

    for (i, line) in lines.iter().enumerate() {
        if det(line.direction, sub(line.point, *result)) > F::ZERO {
            // Result does not satisfy constraint i: compute new optimal result.
            let temp_result = *result;
            if !linear_program1(lines, i, radius, opt_velocity, direction_opt, result) {
                *result = temp_result;
                return i;
            }
        }
    }
    lines.len()
}

/// RVO2's `linearProgram3` (paper §4.4, "densely packed conditions"): when
/// [`linear_program2`] failed at line `begin_line`, find the velocity in the
/// disc of radius `radius` that minimises the maximum violation
/// `det(direction, point - v)` of the lines `lines[num_obst_lines..]`, while
/// the first `num_obst_lines` lines (RVO2's obstacle lines; pass 0 if there
/// are none) stay hard constraints. This is the 3-D linear program solved as
/// a sequence of 2-D programs on the bisector lines.
///
/// `result` must hold the partial result of the failed `linear_program2`;
/// it is overwritten with the answer. `proj` is scratch space for the
/// projected lines (cleared on each use).
pub fn linear_program3<F: Real>(
    lines: &[Line<F>],
    num_obst_lines: usize,
    begin_line: usize,
    radius: F,
    result: &mut V2<F>,
    proj: &mut Vec<Line<F>>,
) {
    let mut distance = F::ZERO;

    for i in begin_line..lines.len() {
        let li = lines[i];
        if det(li.direction, sub(li.point, *result)) > distance {
            // Result does not satisfy the constraint of line i.
            proj.clear();
            proj.extend_from_slice(&lines[..num_obst_lines]);

            for lj in &lines[num_obst_lines..i] {
                let determinant = det(li.direction, lj.direction);
                let point = if determinant.abs() <= F::RVO_EPSILON {
                    // Line i and line j are parallel.
                    if dot(li.direction, lj.direction) > F::ZERO {
                        // Line i and line j point in the same direction.
                        continue;
                    }
                    // Line i and line j point in opposite directions.
                    scale(half(), add(li.point, lj.point))
                } else {
                    add(
                        li.point,
                        scale(
                            det(lj.direction, sub(li.point, lj.point)) / determinant,
                            li.direction,
                        ),
                    )
                };
                proj.push(Line {
                    point,
                    direction: normalize(sub(lj.direction, li.direction)),
                });
            }

            let temp_result = *result;
            if linear_program2(
                proj,
                radius,
                [-li.direction[1], li.direction[0]],
                true,
                result,
            ) < proj.len()
            {
                // This should in principle not happen. The result is by
                // definition already in the feasible region of this linear
                // program. If it fails, it is due to small floating point
                // error, and the current result is kept.
                *result = temp_result;
            }

            distance = det(li.direction, sub(li.point, *result));
        }
    }
}

/// One agent (the agent-related fields of RVO2's `Agent`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agent<F> {
    /// Position.
    pub position: V2<F>,
    /// Current velocity (RVO2's `velocity_`).
    pub velocity: V2<F>,
    /// Preferred velocity, set by the caller before each step.
    pub pref_velocity: V2<F>,
    /// Radius.
    pub radius: F,
    /// Maximum speed.
    pub max_speed: F,
    /// Neighbour search radius.
    pub neighbor_dist: F,
    /// Maximum number of neighbours taken into account.
    pub max_neighbors: usize,
    /// ORCA time horizon `τ`.
    pub time_horizon: F,
}

impl<F: Real> Agent<F> {
    /// An agent at rest at `position` with the given parameters
    /// (RVO2's `addAgent` with agent defaults).
    pub fn new(
        position: V2<F>,
        neighbor_dist: F,
        max_neighbors: usize,
        time_horizon: F,
        radius: F,
        max_speed: F,
    ) -> Self {
        Agent {
            position,
            velocity: [F::ZERO, F::ZERO],
            pref_velocity: [F::ZERO, F::ZERO],
            radius,
            max_speed,
            neighbor_dist,
            max_neighbors,
            time_horizon,
        }
    }
}

// ---------------------------------------------------------------------------
// ORCA half-planes and the new velocity (paper §4.2-§4.3; RVO2
// Agent::computeNewVelocity).

/// The half-plane `ORCA^τ_{A|B}` (paper §4.2) that agent A (with `params`
/// and current `velocity`) receives from one neighbour B: RVO2's
/// agent-loop body in `Agent::computeNewVelocity`.
///
/// If the agents do not overlap, `u` is the smallest change of the relative
/// velocity that puts it on the boundary of the truncated cone
/// `VO^τ_{A|B}` (cut-off disc centred at `rel_position / τ`, radius
/// `(r_A + r_B) / τ`, or one of the two legs). If they already overlap, the
/// cut-off disc of time `time_step` is used instead so that the overlap is
/// resolved within one step. The line passes through `velocity + u / 2`.
///
/// Returns `None` only in the degenerate overlap case where RVO2 would divide
/// by zero (relative velocity exactly equal to `rel_position / time_step`,
/// e.g. coincident agents with equal velocities); RVO2 produces a NaN line
/// there.
pub fn orca_line<F: Real>(
    params: &Params<F>,
    velocity: V2<F>,
    other: &Neighbour<F>,
) -> Option<Line<F>> {
    let inv_time_horizon = F::ONE / params.time_horizon;
    let relative_position = other.rel_position;
    let relative_velocity = sub(velocity, other.velocity);
    let dist_sq = abs_sq(relative_position);
    let combined_radius = params.radius + other.radius;
    let combined_radius_sq = combined_radius * combined_radius;

    let direction;
    let u;

    if dist_sq > combined_radius_sq {
        // No collision. Vector from cutoff centre to relative velocity.
        let w = sub(
            relative_velocity,
            scale(inv_time_horizon, relative_position),
        );
        let w_length_sq = abs_sq(w);
        let dot_product = dot(w, relative_position);

        if dot_product < F::ZERO && dot_product * dot_product > combined_radius_sq * w_length_sq {
            // Project on cut-off circle.
            let w_length = w_length_sq.sqrt();
            let unit_w = div(w, w_length);
            direction = [unit_w[1], -unit_w[0]];
            u = scale(combined_radius * inv_time_horizon - w_length, unit_w);
        } else {
            // Project on legs.
            let [px, py] = relative_position;
            let leg = (dist_sq - combined_radius_sq).sqrt();
            direction = if det(relative_position, w) > F::ZERO {
                // Project on left leg.
                div(
                    [
                        px * leg - py * combined_radius,
                        px * combined_radius + py * leg,
                    ],
                    dist_sq,
                )
            } else {
                // Project on right leg.
                div(
                    neg([
                        px * leg + py * combined_radius,
                        -px * combined_radius + py * leg,
                    ]),
                    dist_sq,
                )
            };
            u = sub(
                scale(dot(relative_velocity, direction), direction),
                relative_velocity,
            );
        }
    } else {
        // Collision. Project on cut-off circle of time `time_step`.
        let inv_time_step = F::ONE / params.time_step;
        let w = sub(relative_velocity, scale(inv_time_step, relative_position));
        let w_length = abs(w);
        if w_length <= F::ZERO {
            // Degenerate (RVO2 would produce NaN): no usable direction.
            return None;
        }
        let unit_w = div(w, w_length);
        direction = [unit_w[1], -unit_w[0]];
        u = scale(combined_radius * inv_time_step - w_length, unit_w);
    }

    Some(Line {
        point: add(velocity, scale(half(), u)),
        direction,
    })
}

/// RVO2's Agent::computeNewVelocity without obstacles: the ORCA half-planes of every neighbour, then linearProgram2 and, if infeasible, linearProgram3. `lines` is scratch (cleared first, reused to avoid allocation); the projection lines of linearProgram3 use `proj` as scratch.
///
/// This is `ORCA^τ_A` of paper §4.1: one half-plane per neighbour
/// ([`orca_line`], §4.2), intersected with the disc of radius
/// `params.max_speed`; the result is the permitted velocity closest to
/// `pref_velocity` ([`linear_program2`], §4.3), or, if the half-planes have
/// no common point in the disc, the velocity minimising the maximum
/// violation ([`linear_program3`], §4.4).
///
/// The lines are built in the order of `neighbours`; the result is
/// (mathematically) order independent when feasible, but the rounding and
/// the infeasible-case answer are not. RVO2 passes its `maxNeighbors`
/// nearest neighbours within `neighborDist`, sorted by increasing distance
/// (see [`KdTree::neighbours`](super::kd_tree::KdTree::neighbours)). After return, `lines` holds the ORCA lines that were
/// used.
pub fn new_velocity<F: Real>(
    params: &Params<F>,
    velocity: V2<F>,
    pref_velocity: V2<F>,
    neighbours: &[Neighbour<F>],
    lines: &mut Vec<Line<F>>,
    proj: &mut Vec<Line<F>>,
) -> V2<F> {
    lines.clear();
    lines.extend(
        neighbours
            .iter()
            .filter_map(|nb| orca_line(params, velocity, nb)),
    );

    let mut result = [F::ZERO, F::ZERO];
    let line_fail = linear_program2(lines, params.max_speed, pref_velocity, false, &mut result);
    if line_fail < lines.len() {
        linear_program3(lines, 0, line_fail, params.max_speed, &mut result, proj);
    }
    result
}

// ---------------------------------------------------------------------------
// Neighbour insertion (RVO2 Agent::insertAgentNeighbor).

/// RVO2's `Agent::insertAgentNeighbor`: sorted insertion into a list of
/// at most `max_neighbors`, shrinking `range_sq` once it is full.
pub fn insert_agent_neighbor<F: Real>(
    agents: &[Agent<F>],
    me: usize,
    other: usize,
    range_sq: &mut F,
    out: &mut Vec<(F, usize)>,
) {
    if me == other {
        return;
    }
    let dist_sq = abs_sq(sub(agents[me].position, agents[other].position));
    if dist_sq < *range_sq {
        let max = agents[me].max_neighbors;
        if out.len() < max {
            out.push((dist_sq, other));
        }
        let mut i = out.len() - 1;
        while i != 0 && dist_sq < out[i - 1].0 {
            out[i] = out[i - 1];
            i -= 1;
        }
        out[i] = (dist_sq, other);
        if out.len() == max {
            *range_sq = out[out.len() - 1].0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::orca::testing::Rng;

    // ------------------------------------------------------------------
    // Hand-derived linear-program checks.

    fn l(point: [f64; 2], direction: [f64; 2]) -> Line<f64> {
        Line { point, direction }
    }

    /// Violation of `v` w.r.t. `line` (> 0: outside the permitted half-plane).
    fn viol(line: &Line<f64>, v: V2<f64>) -> f64 {
        det(line.direction, sub(line.point, v))
    }

    #[test]
    fn lp_no_lines_clips_to_max_speed_disc() {
        let mut r = [9.0, 9.0];
        // Inside the disc: returned unchanged.
        assert_eq!(linear_program2(&[], 2.0, [0.5, -1.0], false, &mut r), 0);
        assert_eq!(r, [0.5, -1.0]);
        // Outside: scaled onto the circle (exact for an axis vector).
        assert_eq!(linear_program2(&[], 2.0, [0.0, 4.0], false, &mut r), 0);
        assert_eq!(r, [0.0, 2.0]);
        // (3,4) -> 2 * (0.6, 0.8), as (3 * (1/5)) * 2 etc.
        assert_eq!(linear_program2(&[], 2.0, [3.0, 4.0], false, &mut r), 0);
        assert_eq!(r, [2.0 * (3.0 * (1.0 / 5.0)), 2.0 * (4.0 * (1.0 / 5.0))]);
        assert!((r[0] - 1.2).abs() < 1e-15 && (r[1] - 1.6).abs() < 1e-15);
        // Direction optimisation: radius times the unit direction.
        assert_eq!(linear_program2(&[], 2.0, [0.0, -1.0], true, &mut r), 0);
        assert_eq!(r, [0.0, -2.0]);
    }

    #[test]
    fn lp_one_half_plane_projection() {
        // Half-plane x <= 1 (line x = 1 directed +y; permitted side on the left).
        let lines = [l([1.0, 0.0], [0.0, 1.0])];
        assert!(viol(&lines[0], [1.5, 0.0]) > 0.0 && viol(&lines[0], [0.5, 0.0]) < 0.0);
        let mut r = [0.0; 2];
        // Pref (3, 0.5) is outside the speed disc (r=2) and the half-plane:
        // the result is the projection of the pref onto x = 1, i.e. (1, 0.5).
        assert_eq!(linear_program2(&lines, 2.0, [3.0, 0.5], false, &mut r), 1);
        assert_eq!(r, [1.0, 0.5]);
        // Pref (3, 3): projection (1, 3) is outside the disc; the segment of
        // x = 1 inside the disc is y in [-sqrt 3, sqrt 3] -> (1, sqrt 3).
        assert_eq!(linear_program2(&lines, 2.0, [3.0, 3.0], false, &mut r), 1);
        assert_eq!(r, [1.0, 3.0f64.sqrt()]);
        // Pref already permitted: unchanged.
        assert_eq!(linear_program2(&lines, 2.0, [-1.0, 0.25], false, &mut r), 1);
        assert_eq!(r, [-1.0, 0.25]);
        // linear_program1 directly, and the disc fully invalidating the line.
        let mut r1 = [7.0, 7.0];
        assert!(linear_program1(&lines, 0, 2.0, [3.0, 0.5], false, &mut r1));
        assert_eq!(r1, [1.0, 0.5]);
        assert!(linear_program1(&lines, 0, 2.0, [0.0, 1.0], true, &mut r1));
        assert_eq!(r1, [1.0, 3.0f64.sqrt()]);
        let far = [l([3.0, 0.0], [0.0, 1.0])];
        let mut r2 = [7.0, 7.0];
        assert!(!linear_program1(&far, 0, 2.0, [3.0, 0.5], false, &mut r2));
        assert_eq!(r2, [7.0, 7.0]);
    }

    #[test]
    fn lp_two_half_planes_corner() {
        // x <= 1 and y <= 1; pref (3, 3) inside the big disc -> corner (1, 1).
        let lines = [l([1.0, 0.0], [0.0, 1.0]), l([0.0, 1.0], [-1.0, 0.0])];
        let mut r = [0.0; 2];
        assert_eq!(linear_program2(&lines, 10.0, [3.0, 3.0], false, &mut r), 2);
        assert_eq!(r, [1.0, 1.0]);
        // Pref (3, 0): only the first line is active -> (1, 0).
        assert_eq!(linear_program2(&lines, 10.0, [3.0, 0.0], false, &mut r), 2);
        assert_eq!(r, [1.0, 0.0]);
    }

    #[test]
    fn lp_infeasible_uses_least_violating_velocity() {
        // x <= -1 and x >= 1: no common point. LP2 fails on line 1 with the
        // partial result (-1, 0) (projection of the pref onto line 0).
        let lines = [l([-1.0, 0.0], [0.0, 1.0]), l([1.0, 0.0], [0.0, -1.0])];
        let mut r = [0.0; 2];
        assert_eq!(linear_program2(&lines, 2.0, [0.5, 0.0], false, &mut r), 1);
        assert_eq!(r, [-1.0, 0.0]);
        // LP3: the bisector of the two parallel lines is x = 0 (directed +y);
        // maximising along the inward normal of line 1, (1, 0), over x <= 0
        // in the disc gives any point of x = 0, and LP1's tie rule
        // (opt . dir = 0 -> left extreme) picks (0, -2). Both lines are then
        // violated by exactly 1, the minimum possible maximum violation.
        let mut proj = Vec::new();
        linear_program3(&lines, 0, 1, 2.0, &mut r, &mut proj);
        assert_eq!(r, [0.0, -2.0]);
        assert_eq!(viol(&lines[0], r), 1.0);
        assert_eq!(viol(&lines[1], r), 1.0);
        assert_eq!(proj, vec![l([0.0, 0.0], [0.0, 1.0])]);

        // Through new_velocity: an agent squeezed between two overlapping
        // neighbours on either side gets the same treatment (symmetric pushes
        // cancel; the answer is on the bisector, with speed <= max_speed).
        let p = Params {
            radius: 1.0,
            time_horizon: 2.0,
            time_step: 0.5,
            max_speed: 1.0,
        };
        let nbs = [
            Neighbour {
                rel_position: [1.0, 0.0],
                velocity: [0.0, 0.0],
                radius: 1.0,
            },
            Neighbour {
                rel_position: [-1.0, 0.0],
                velocity: [0.0, 0.0],
                radius: 1.0,
            },
        ];
        let (mut lines, mut proj) = (Vec::new(), Vec::new());
        let v = new_velocity(&p, [0.0, 0.0], [1.0, 0.0], &nbs, &mut lines, &mut proj);
        // Overlap: cut-off disc of time 0.5 -> the lines x <= -1 and x >= 1.
        assert_eq!(
            lines,
            vec![l([-1.0, 0.0], [0.0, 1.0]), l([1.0, 0.0], [0.0, -1.0])]
        );
        let mut lp2 = [0.0; 2];
        assert_eq!(linear_program2(&lines, 1.0, [1.0, 0.0], false, &mut lp2), 1);
        assert!(v[0].abs() < 1e-12, "{v:?}");
        assert!(abs(v) <= 1.0 + 1e-12);
        let m = viol(&lines[0], v).max(viol(&lines[1], v));
        assert_eq!(m, 1.0);
    }

    /// Random line sets: LP2's answer is feasible and no sampled feasible
    /// point is closer to the pref; LP3's answer is (up to sampling) the
    /// minimiser of the maximum violation over the disc.
    #[test]
    fn lp_random_optimality() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let radius = 2.0;
        let samples: Vec<V2<f64>> = {
            let mut s = Vec::new();
            let n = 120;
            for i in 0..=n {
                for j in 0..=n {
                    let p = [
                        -radius + 2.0 * radius * i as f64 / n as f64,
                        -radius + 2.0 * radius * j as f64 / n as f64,
                    ];
                    if abs_sq(p) <= radius * radius {
                        s.push(p);
                    }
                }
            }
            s
        };
        let (mut feasible, mut infeasible) = (0, 0);
        for _ in 0..300 {
            let k = 1 + (rng.next() * 6.0) as usize;
            let lines: Vec<Line<f64>> = (0..k)
                .map(|_| {
                    let a = rng.range(0.0, std::f64::consts::TAU);
                    Line {
                        point: [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)],
                        direction: [a.cos(), a.sin()],
                    }
                })
                .collect();
            let pref = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
            let mut r = [0.0; 2];
            let fail = linear_program2(&lines, radius, pref, false, &mut r);
            let max_viol = |v: V2<f64>| lines.iter().map(|ln| viol(ln, v)).fold(f64::MIN, f64::max);
            if fail == lines.len() {
                feasible += 1;
                assert!(max_viol(r) <= 1e-9 && abs(r) <= radius + 1e-9);
                let d = abs(sub(r, pref));
                for &s in &samples {
                    if max_viol(s) <= 0.0 {
                        assert!(abs(sub(s, pref)) >= d - 1e-9, "{s:?} beats {r:?}");
                    }
                }
            } else {
                infeasible += 1;
                let mut proj = Vec::new();
                linear_program3(&lines, 0, fail, radius, &mut r, &mut proj);
                assert!(abs(r) <= radius + 1e-9);
                let best = samples
                    .iter()
                    .map(|&s| max_viol(s))
                    .fold(f64::MAX, f64::min);
                // Grid spacing 4/120: the sampled optimum is within ~0.034 of
                // the true one (lines have unit directions).
                assert!(max_viol(r) <= best + 1e-9, "{} > {best}", max_viol(r));
                assert!(max_viol(r) >= best - 0.05, "{} << {best}", max_viol(r));
            }
        }
        assert!(feasible > 50 && infeasible > 20, "{feasible} {infeasible}");
    }

    #[test]
    fn orca_line_geometry() {
        let s3 = 3.0f64.sqrt();
        let mut p = Params {
            radius: 1.0,
            time_horizon: 10.0,
            time_step: 0.1,
            max_speed: 2.0,
        };
        let b = |rel_position, velocity| Neighbour {
            rel_position,
            velocity,
            radius: 1.0,
        };
        // Legs: A at rest, B at (4, 0) approaching with (-1, 0), combined
        // radius 2, tau = 10. Relative velocity (1, 0), w = (1,0) - (4,0)/10 =
        // (0.6, 0) points away from the cut-off centre (w . p > 0), so the
        // closest boundary point is on a leg; det(p, w) = 0 -> right leg,
        // the tangent from the origin to the disc of radius 2 at (4, 0) at
        // -30°, directed towards the origin: (-cos 30°, sin 30°).
        let ln = orca_line(&p, [0.0, 0.0], &b([4.0, 0.0], [-1.0, 0.0])).unwrap();
        assert!(
            (ln.direction[0] + s3 / 2.0).abs() < 1e-15 && (ln.direction[1] - 0.5).abs() < 1e-15
        );
        // u = projection of (1, 0) onto the leg minus (1, 0); A takes half.
        let u = sub(
            scale(dot([1.0, 0.0], ln.direction), ln.direction),
            [1.0, 0.0],
        );
        assert!((u[0] + 0.25).abs() < 1e-15 && (u[1] + s3 / 4.0).abs() < 1e-15);
        assert_eq!(ln.point, scale(0.5, u));
        // (1, 0) + u lies on the leg; the current velocity violates the line.
        assert!(det(ln.direction, add([1.0, 0.0], u)).abs() < 1e-15);
        assert!(viol(&ln, [0.0, 0.0]) > 0.0);

        // Cut-off circle: tau = 2, B approaching with (-0.5, 0). w = (0.5, 0)
        // - (2, 0) = (-1.5, 0), |w| = 1.5 > r / tau = 1: the relative
        // velocity is outside VO (collision only after 4 s), and the closest
        // VO point is (1, 0) on the cut-off circle, so u = (0.5, 0) and A may
        // approach at up to 0.25: the line x = 0.25, permitted x <= 0.25.
        p.time_horizon = 2.0;
        let ln = orca_line(&p, [0.0, 0.0], &b([4.0, 0.0], [-0.5, 0.0])).unwrap();
        assert_eq!(ln, l([0.25, 0.0], [0.0, 1.0]));
        assert!(viol(&ln, [0.0, 0.0]) < 0.0 && viol(&ln, [0.3, 0.0]) > 0.0);

        // Overlap (distance 1 < 2): cut-off circle of time `time_step` = 0.1.
        // w = -(1, 0) / 0.1 = (-10, 0), u = (2 / 0.1 - 10) * (-1, 0) = (-10, 0).
        let ln = orca_line(&p, [0.0, 0.0], &b([1.0, 0.0], [0.0, 0.0])).unwrap();
        assert_eq!(ln, l([-5.0, 0.0], [0.0, 1.0]));

        // Degenerate overlap (coincident, same velocity): no line, not NaN.
        assert_eq!(orca_line(&p, [0.0, 0.0], &b([0.0, 0.0], [0.0, 0.0])), None);
    }
}
