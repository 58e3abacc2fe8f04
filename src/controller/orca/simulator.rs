//! A kinematic multi-agent simulator replaying RVO2's `RVOSimulator::doStep` for agents only:
//! a port of RVO2's `RVOSimulator.cc`.
//!
//! Single-integrator agents whose velocity is replaced by the ORCA velocity
//! each step, their neighbours found by the port of RVO2's k-D tree
//! ([`KdTree`]) in RVO2's order. Used as the reference in the tests: in `f32`
//! it reproduces RVO2's Circle example bit for bit.

use super::agent::{new_velocity, Agent, Neighbour, Params};
use super::kd_tree::KdTree;
use super::line::Line;
use super::real::Real;
use super::vector2::{add, scale, sub, V2};

/// Agents-only `RVOSimulator`.
#[derive(Debug, Clone)]
pub struct Simulator<F> {
    /// The agents; set `pref_velocity` before each [`Simulator::step`].
    pub agents: Vec<Agent<F>>,
    /// Time step.
    pub time_step: F,
    /// Accumulated time (RVO2's `globalTime_`, summed in `F`).
    pub global_time: F,
    tree: KdTree<F>,
    new_velocities: Vec<V2<F>>,
    found: Vec<(F, usize)>,
    neighbours: Vec<Neighbour<F>>,
    lines: Vec<Line<F>>,
    proj: Vec<Line<F>>,
}

impl<F: Real> Simulator<F> {
    /// An empty simulator.
    pub fn new(time_step: F) -> Self {
        Simulator {
            agents: Vec::new(),
            time_step,
            global_time: F::ZERO,
            tree: KdTree::new(),
            new_velocities: Vec::new(),
            found: Vec::new(),
            neighbours: Vec::new(),
            lines: Vec::new(),
            proj: Vec::new(),
        }
    }

    /// `RVOSimulator::doStep` without obstacles: build the k-D tree,
    /// compute every agent's neighbours and new velocity from the
    /// current state, then update all agents
    /// (`velocity = new_velocity; position += velocity * time_step`).
    pub fn step(&mut self) {
        self.tree.build(&self.agents);
        self.new_velocities.clear();
        for i in 0..self.agents.len() {
            self.tree.neighbours(&self.agents, i, &mut self.found);
            let me = &self.agents[i];
            self.neighbours.clear();
            self.neighbours.extend(self.found.iter().map(|&(_, j)| {
                let other = &self.agents[j];
                Neighbour {
                    rel_position: sub(other.position, me.position),
                    velocity: other.velocity,
                    radius: other.radius,
                }
            }));
            let params = Params {
                radius: me.radius,
                time_horizon: me.time_horizon,
                time_step: self.time_step,
                max_speed: me.max_speed,
            };
            let v = new_velocity(
                &params,
                me.velocity,
                me.pref_velocity,
                &self.neighbours,
                &mut self.lines,
                &mut self.proj,
            );
            self.new_velocities.push(v);
        }
        for (a, &v) in self.agents.iter_mut().zip(&self.new_velocities) {
            a.velocity = v;
            a.position = add(a.position, scale(self.time_step, v));
        }
        self.global_time = self.global_time + self.time_step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::orca::vector2::{abs, abs_sq, dot, neg, normalize};

    // ------------------------------------------------------------------
    // Kinematic simulation helpers.

    /// Exact float bits, for hashing.
    trait Bits: Real {
        fn bits(self) -> u64;
        fn cos(self) -> Self;
        fn sin(self) -> Self;
    }
    impl Bits for f32 {
        fn bits(self) -> u64 {
            u64::from(self.to_bits())
        }
        fn cos(self) -> Self {
            f32::cos(self)
        }
        fn sin(self) -> Self {
            f32::sin(self)
        }
    }
    impl Bits for f64 {
        fn bits(self) -> u64 {
            self.to_bits()
        }
        fn cos(self) -> Self {
            f64::cos(self)
        }
        fn sin(self) -> Self {
            f64::sin(self)
        }
    }

    /// FNV-1a over the little-endian bytes of all position coordinates;
    /// for f32 identical to `hashpos` in the C++ harness.
    fn hash_positions<F: Bits>(agents: &[Agent<F>]) -> u64 {
        let nbytes = std::mem::size_of::<F>();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for a in agents {
            for c in a.position {
                let b = c.bits();
                for k in 0..nbytes {
                    h ^= (b >> (8 * k)) & 0xff;
                    h = h.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
        }
        h
    }

    /// Minimum distance over the segment between two consecutive positions
    /// of a pair (positions are linear in time between steps).
    fn segment_min_dist(d0: V2<f64>, d1: V2<f64>) -> f64 {
        let dd = sub(d1, d0);
        let len_sq = abs_sq(dd);
        let t = if len_sq > 0.0 {
            (-dot(d0, dd) / len_sq).clamp(0.0, 1.0)
        } else {
            0.0
        };
        abs(add(d0, scale(t, dd)))
    }

    struct CircleRun<F> {
        steps: usize,
        time: F,
        /// Minimum over steps of the minimum pairwise squared distance,
        /// computed in `F` after each step (as the C++ harness).
        min_dist_sq: F,
        /// Minimum pairwise distance in continuous time (f64).
        min_dist_continuous: f64,
        /// `hashes[k]`: position hash after `k` steps.
        hashes: Vec<u64>,
        final_agents: Vec<Agent<F>>,
        goals: Vec<V2<F>>,
    }

    /// RVO2 examples/Circle.cc (as the harness circle_ref.cc / circle_ref2.cc):
    /// `n` agents on a circle of radius `circle_radius` at angles
    /// `i * 2pi * (1/n)`, goals antipodal, defaults (15, 10, 10, 10, 1.5, 2),
    /// time step 0.25, pref velocity = goal - pos normalised if longer than 1,
    /// until all agents are within 1.5 of their goals or 20001 steps.
    fn run_circle<F: Bits>(n: usize, circle_radius: f64, continuous: bool) -> CircleRun<F> {
        let c = F::from_f64;
        let mut sim = Simulator::new(c(0.25));
        let two_pi = c(std::f64::consts::TAU);
        let k = F::ONE / F::from_f64(n as f64);
        let mut goals = Vec::new();
        for i in 0..n {
            let ang = F::from_f64(i as f64) * two_pi * k;
            let pos = scale(c(circle_radius), [ang.cos(), ang.sin()]);
            sim.agents
                .push(Agent::new(pos, c(15.0), 10, c(10.0), c(1.5), c(2.0)));
            goals.push(neg(pos));
        }
        let mut run = CircleRun {
            steps: 0,
            time: F::ZERO,
            min_dist_sq: c(1e30),
            min_dist_continuous: f64::INFINITY,
            hashes: vec![hash_positions(&sim.agents)],
            final_agents: Vec::new(),
            goals: Vec::new(),
        };
        let goal_sq = c(1.5) * c(1.5);
        let mut prev: Vec<V2<f64>> = Vec::new();
        loop {
            let done = sim
                .agents
                .iter()
                .zip(&goals)
                .all(|(a, &g)| abs_sq(sub(a.position, g)) <= goal_sq);
            if done || run.steps > 20000 {
                break;
            }
            for (a, &g) in sim.agents.iter_mut().zip(&goals) {
                let mut pv = sub(g, a.position);
                if abs_sq(pv) > F::ONE {
                    pv = normalize(pv);
                }
                a.pref_velocity = pv;
            }
            if continuous {
                prev.clear();
                prev.extend(
                    sim.agents
                        .iter()
                        .map(|a| [a.position[0].to_f64(), a.position[1].to_f64()]),
                );
            }
            sim.step();
            run.steps += 1;
            let ag = &sim.agents;
            for i in 0..ag.len() {
                for j in i + 1..ag.len() {
                    let d = abs_sq(sub(ag[i].position, ag[j].position));
                    if d < run.min_dist_sq {
                        run.min_dist_sq = d;
                    }
                    if continuous && d.to_f64() < 25.0 {
                        let p = |a: &Agent<F>| [a.position[0].to_f64(), a.position[1].to_f64()];
                        let dm = segment_min_dist(sub(prev[i], prev[j]), sub(p(&ag[i]), p(&ag[j])));
                        run.min_dist_continuous = run.min_dist_continuous.min(dm);
                    }
                }
            }
            run.hashes.push(hash_positions(ag));
        }
        run.time = sim.global_time;
        run.final_agents = sim.agents;
        run.goals = goals;
        run
    }

    /// Position hashes printed by `circle_ref2 N R` (stderr, "step hash")
    /// at the given steps.
    fn check_hashes(run: &CircleRun<f32>, expected: &[(usize, u64)]) {
        for &(step, h) in expected {
            assert_eq!(
                run.hashes.get(step).copied(),
                Some(h),
                "positions differ from RVO2 after {step} steps (first mismatch: step {:?})",
                expected
                    .iter()
                    .find(|&&(s, h)| run.hashes.get(s) != Some(&h))
                    .map(|x| x.0)
            );
        }
    }

    /// FNV-1a over the little-endian bytes of every per-step position hash
    /// (steps 0..=steps), i.e. a digest of the whole trajectory; computed
    /// from the stderr of circle_ref2 with the same fold.
    fn trajectory_digest(hashes: &[u64]) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in hashes {
            for b in v.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        h
    }

    // Reference numbers from RVO2 (C++, x86-64, SSE, no FMA; tests/rvo2/README.md):
    //   g++ -O2 -std=c++11 -I. Agent.cc KdTree.cc Line.cc Obstacle.cc RVOSimulator.cc \
    //        Vector2.cc tests/rvo2/circle_ref2.cc -o circle_ref2     (in RVO2's src/)
    //   ./circle_ref2 250 200 2>hash250.txt
    //     -> n 250 R 200 steps 3547 time 886.75 (bits 445db000)
    //        min_distance 2.3442 (bits 401607aa = 2.34421778) final_hash 7e8706ef2f9176e3
    //   ./circle_ref2 64 64 2>hash_64_64.txt
    //     -> n 64 R 64 steps 1298 time 324.50 (bits 43a24000)
    //        min_distance 2.7041 (bits 402d1009 = 2.70410371) final_hash 75cdff593d778ada
    // circle_ref2.cc is RVO2's examples/Circle.cc with N agents on radius R (angle
    // i * 2pi * (1.0F/N), identical to 0.004F for N = 250), the minimum taken
    // over squared distances (sqrt is monotone, so the same minimum), and an
    // FNV-1a hash of the position bits printed after every step (stderr).
    // The trajectory digests fold all of those per-step hashes, so the tests
    // check that the positions of every agent are bit-identical to RVO2's
    // after every single step; the sampled hashes only locate a divergence.

    const CIRCLE250_HASHES: &[(usize, u64)] = &[
        (0, 0xe0fa_6f26_b4cc_7ffd),
        (1, 0x1a99_ddfb_5b32_3660),
        (10, 0xaed6_7fbb_6954_ffd7),
        (100, 0x6204_bc56_fc0b_df6a),
        (1000, 0x0119_e5fa_0160_5924),
        (2000, 0x059b_2b7c_38c8_3475),
        (3000, 0xc81c_f27b_4192_5090),
        (3546, 0x2b47_a795_ca75_a73d),
        (3547, 0x7e87_06ef_2f91_76e3),
    ];
    const CIRCLE64_HASHES: &[(usize, u64)] = &[
        (0, 0xbf0f_7fae_31d3_7395),
        (1, 0xef5d_7838_ac35_d5e1),
        (10, 0x6cd8_f61c_6a96_9240),
        (100, 0xe02b_8d40_d227_f6e2),
        (500, 0xe669_6cd6_218c_22da),
        (1000, 0x330d_e78e_0029_b205),
        (1298, 0x75cd_ff59_3d77_8ada),
    ];

    /// The full RVO2 Circle example in f32: bit-identical to the C++ run.
    #[test]
    fn circle250_f32_matches_rvo2_bit_for_bit() {
        let run = run_circle::<f32>(250, 200.0, false);
        check_hashes(&run, CIRCLE250_HASHES);
        assert_eq!(trajectory_digest(&run.hashes), 0xc8eb_d5f6_b685_0260);
        assert_eq!(run.steps, 3547);
        assert_eq!(run.time.to_bits(), 0x445d_b000); // 886.75
        assert_eq!(run.min_dist_sq.sqrt().to_bits(), 0x4016_07aa); // 2.34421778
    }

    /// A smaller Circle (64 agents, radius 64), also run in C++; fast enough
    /// for unoptimised test builds.
    #[test]
    fn circle64_f32_matches_rvo2_bit_for_bit() {
        let run = run_circle::<f32>(64, 64.0, false);
        check_hashes(&run, CIRCLE64_HASHES);
        assert_eq!(trajectory_digest(&run.hashes), 0x9132_cf07_2d10_43bf);
        assert_eq!(run.steps, 1298);
        assert_eq!(run.time.to_bits(), 0x43a2_4000); // 324.5
        assert_eq!(run.min_dist_sq.sqrt().to_bits(), 0x402d_1009); // 2.70410371
    }

    /// The same Circle in f64: every agent reaches its goal. Like RVO2, the
    /// discrete-time ORCA in the dense centre (only the 10 nearest neighbours
    /// are constrained, and infeasible programs fall back to the
    /// least-violating velocity) does not keep all pairs at 2 * radius = 3:
    /// RVO2 itself (f32) reaches 2.3442. Measured in f64: 2576 steps (644 s,
    /// vs 3547 in f32 - the trajectories are chaotic), minimum distance
    /// 2.33501 both at the steps and in continuous time (linear motion
    /// between steps). We require at least 0.75 * 3 = 2.25.
    #[test]
    fn circle250_f64_reaches_goals() {
        let run = run_circle::<f64>(250, 200.0, true);
        assert!(run.steps <= 20000, "did not finish");
        for (a, g) in run.final_agents.iter().zip(&run.goals) {
            assert!(abs(sub(a.position, *g)) <= 1.5);
        }
        let d = run.min_dist_sq.sqrt();
        eprintln!(
            "f64 circle250: steps {} time {} min distance {d} (continuous {})",
            run.steps, run.time, run.min_dist_continuous
        );
        assert!(d >= 0.75 * 3.0 && run.min_dist_continuous >= 0.75 * 3.0);
    }

    /// A smaller f64 Circle (100 agents, radius 100; RVO2 in f32, and this
    /// port in f32: 1473 steps, min distance 2.5425; measured here in f64:
    /// 2150 steps, min distance 2.58031, continuous too; we require 0.8 * 3). Note that the 64/64 Circle, which RVO2
    /// finishes in f32, deadlocks in f64 (the symmetric configuration is kept
    /// too well), as do 60/80 and 80/80.
    #[test]
    fn circle100_f64_reaches_goals() {
        let run = run_circle::<f64>(100, 100.0, true);
        assert!(run.steps <= 20000, "did not finish");
        for (a, g) in run.final_agents.iter().zip(&run.goals) {
            assert!(abs(sub(a.position, *g)) <= 1.5);
        }
        let d = run.min_dist_sq.sqrt();
        eprintln!(
            "f64 circle100: steps {} time {} min distance {d} (continuous {})",
            run.steps, run.time, run.min_dist_continuous
        );
        assert!(d >= 0.8 * 3.0 && run.min_dist_continuous >= 0.8 * 3.0);
    }

    /// Small symmetric circles deadlock in RVO2 (agents jam in the centre and
    /// never reach their goals; the harness stops after 20001 steps). The
    /// port reproduces that run bit for bit as well:
    ///   ./circle_ref2 16 20 -> steps 20001 time 5000.25 (bits 459c4200)
    ///   min_distance 3.0000 (bits 403ffffe = 2.99999952) final_hash 41e82ef3f40d4891
    #[test]
    fn circle16_f32_deadlock_matches_rvo2_bit_for_bit() {
        let run = run_circle::<f32>(16, 20.0, false);
        check_hashes(
            &run,
            &[
                (0, 0xb824_a4cf_e1fc_b813),
                (1, 0xdf77_9f6e_a23f_66bb),
                (100, 0xca94_64ed_9a47_e3fc),
                (1000, 0x797d_a7e3_45b2_383e),
                (10000, 0xd2c9_245e_bfe8_a5e5),
                (20001, 0x41e8_2ef3_f40d_4891),
            ],
        );
        assert_eq!(trajectory_digest(&run.hashes), 0x4646_a557_f14b_28c9);
        assert_eq!(run.steps, 20001);
        assert_eq!(run.time.to_bits(), 0x459c_4200); // 5000.25
        assert_eq!(run.min_dist_sq.sqrt().to_bits(), 0x403f_fffe); // 2.99999952
        let stuck = run
            .final_agents
            .iter()
            .zip(&run.goals)
            .filter(|(a, g)| abs_sq(sub(a.position, **g)) > 2.25)
            .count();
        assert!(stuck > 0);
    }

    /// Two agents head-on: they pass each other (each to its right, RVO2's
    /// tie rule) without the distance ever dropping below the combined
    /// radius, also between steps, and both reach their goals.
    #[test]
    fn head_on_two_agents() {
        let mut sim = Simulator::new(0.25);
        let goals = [[10.0, 0.0], [-10.0, 0.0]];
        sim.agents
            .push(Agent::new([-10.0, 0.0], 15.0, 10, 10.0, 1.5, 2.0));
        sim.agents
            .push(Agent::new([10.0, 0.0], 15.0, 10, 10.0, 1.5, 2.0));
        let mut min_d = f64::INFINITY;
        let mut max_dev = [0.0f64; 2];
        for _ in 0..200 {
            for (a, &g) in sim.agents.iter_mut().zip(&goals) {
                let mut pv = sub(g, a.position);
                if abs_sq(pv) > 1.0 {
                    pv = normalize(pv);
                }
                a.pref_velocity = pv;
            }
            let d0 = sub(sim.agents[1].position, sim.agents[0].position);
            sim.step();
            let d1 = sub(sim.agents[1].position, sim.agents[0].position);
            min_d = min_d.min(segment_min_dist(d0, d1));
            // Signed deviation to each agent's right (agent 0 heads +x, its
            // right is -y; agent 1 heads -x, its right is +y).
            max_dev[0] = max_dev[0].max(-sim.agents[0].position[1]);
            max_dev[1] = max_dev[1].max(sim.agents[1].position[1]);
        }
        eprintln!("head-on: continuous min distance {min_d}, max deviation {max_dev:?}");
        assert!(min_d >= 3.0 * (1.0 - 1e-9), "min distance {min_d}");
        assert!(max_dev[0] > 0.5 && max_dev[1] > 0.5, "{max_dev:?}");
        for (a, g) in sim.agents.iter().zip(&goals) {
            assert!(abs(sub(a.position, *g)) < 1e-6, "{:?}", a.position);
        }
    }
}
