//! What a run reports: the summary (JSON-serializable) and the per-pair statistics.

use serde::Serialize;

/// Closest approach and first region entries of one unordered pair (0-based indices).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairStats {
    pub pair: [usize; 2],
    pub min_distance: f64,
    pub min_distance_time: f64,
    /// First time the pair was within R (detection region D).
    pub first_detection: Option<f64>,
    /// How many times the pair entered D from outside (checked at every step end).
    pub detection_entries: u32,
    /// First time d <= r_bar (conflict region W, or nearer).
    pub first_conflict: Option<f64>,
    /// First time d <= r (avoidance region Omega).
    pub first_avoidance: Option<f64>,
    /// First time d <= r* (antitarget T: a collision).
    pub first_antitarget: Option<f64>,
}

impl PairStats {
    pub(crate) fn new(i: usize, j: usize) -> Self {
        PairStats {
            pair: [i, j],
            min_distance: f64::INFINITY,
            min_distance_time: 0.0,
            first_detection: None,
            detection_entries: 0,
            first_conflict: None,
            first_avoidance: None,
            first_antitarget: None,
        }
    }
}

/// Per-agent closest approach (always available, also when per-pair statistics are not kept).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentStats {
    pub agent: usize,
    /// Closest distance to any other agent that came within R (None: never within R).
    pub closest_distance: Option<f64>,
    pub closest_partner: Option<usize>,
    pub closest_time: Option<f64>,
    pub max_input_ratio: f64,
    pub final_target_distance: f64,
}

/// Lyapunov function (14) along the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LyapunovStats {
    pub initial: f64,
    pub last: f64,
    pub max: f64,
    /// max over s <= t of V(t) - V(s) (0 when V never increased).
    pub max_increase: f64,
    /// The (s, t) attaining it.
    pub max_increase_from: f64,
    pub max_increase_to: f64,
    /// max over consecutive evaluations of V (every accepted integration step in the continuous
    /// loop) of V(t_k) - V(t_{k-1}): how close V came to rising (< 0 when it fell at every
    /// evaluation; a falsifier's gradient before any increase).
    pub max_step_change: f64,
    /// max over the same consecutive evaluations of (V(t_k) - V(t_{k-1})) / (t_k - t_{k-1}):
    /// the largest mean rate of V over one step (< 0 when V fell at every evaluation). Unlike
    /// `max_step_change` it does not shrink with the step size, which the integrator cuts where
    /// pairs enter R; it is the falsifier's signal before any increase (f64::MIN before two
    /// evaluations at distinct times).
    pub max_rate: f64,
}

/// Integrator bookkeeping.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct IntegratorStats {
    pub method: &'static str,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    /// Continuous mode: times an agent's velocity reached 0 while the theta terms could hold it
    /// (Filippov sticking; see the simulator docs).
    pub stick_events: u64,
    /// Continuous mode: sampling periods integrated in windows without interaction (the
    /// integrator stepped across their sample instants; see the simulator docs).
    pub window_periods: u64,
    /// Continuous mode: trial steps shortened to end at a velocity reversal (counted among the
    /// rejected steps).
    pub reversal_shortenings: u64,
    /// Continuous mode: steps redone because a pair without a sensing error came within R.
    pub late_errors: u64,
    /// Continuous mode: theta-mode switches (a pair's true or sensed distance crossing R), each
    /// located by `theta_switch_locations` shortened trial steps (counted among the rejected).
    pub theta_switches: u64,
    pub theta_switch_locations: u64,
    /// Continuous mode: (pair, sampling period) in which a pair's theta mode switched
    /// `sim::MAX_SWITCHES_PER_PAIR` times (chattering at a switching surface): its further
    /// switches in that period were applied at the ends of accepted steps, not located.
    pub theta_chatter_periods: u64,
    pub tolerance: f64,
}

/// The summary of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub mode: crate::scenario::Mode,
    pub seed: u64,
    pub n_agents: usize,
    pub dimension: usize,
    pub horizon: f64,
    pub step: f64,
    pub steps: u64,
    /// Smallest pairwise distance over the run, including between samples (see docs).
    /// None if no pair ever came within R and per-pair statistics were not kept.
    pub min_distance: Option<f64>,
    pub min_distance_pair: Option<[usize; 2]>,
    pub min_distance_time: Option<f64>,
    pub r: f64,
    pub r_star: f64,
    pub detection_radius: f64,
    /// min_distance > r (the pair never entered Omega).
    pub separation_holds: bool,
    /// min_distance > r* (no collision).
    pub collision_free: bool,
    /// max over agents and samples of |u_i| / mu_i.
    pub max_input_ratio: f64,
    pub max_input_ratio_agent: usize,
    pub max_input_ratio_time: f64,
    pub input_bound_holds: bool,
    pub lyapunov_max_increase: f64,
    pub lyapunov: LyapunovStats,
    /// Largest |d_ij| the sensing model produced, and the bound it declares (None: delay).
    pub max_sensing_error: f64,
    pub sensing_declared_bound: Option<f64>,
    pub sensing_error_bound: f64,
    /// Samples at which two agents coincided (where (6) is undefined).
    pub coincident_samples: u64,
    pub pairs: Option<Vec<PairStats>>,
    /// Rows of `pairs` left out by [`Summary::keep_closest_pairs`] (0: the table is whole).
    #[serde(skip_serializing_if = "is_zero")]
    pub pairs_omitted: u64,
    pub agents: Vec<AgentStats>,
    pub integrator: IntegratorStats,
    pub wall_time_s: f64,
    pub agent_steps: u64,
    /// Set when the run was ended early by the isolation certificate
    /// ([`crate::sim::isolation_certificate`]; only with `RunOptions::verdict_only`): the time from
    /// which no pair could come within R before the horizon.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped_at: Option<f64>,
    pub agent_steps_per_second: f64,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

/// Largest per-pair table a report prints whole: the pairs of 64 agents (every table of the
/// all-pairs search that `neighbor_search: "auto"` picks in n <= 6).
pub const PAIR_TABLE_ROWS: usize = 64 * 63 / 2;

impl Summary {
    /// Cut the per-pair table to its `rows` closest pairs (by closest approach, then by pair),
    /// closest first, and count the rest in `pairs_omitted`; a table of at most `rows` pairs is
    /// left as it is. Thousands of agents have millions of pairs: a report of them all is
    /// asked for, not given by default.
    pub fn keep_closest_pairs(&mut self, rows: usize) {
        let Some(pairs) = &mut self.pairs else {
            return;
        };
        if pairs.len() <= rows {
            return;
        }
        let by_closeness = |a: &PairStats, b: &PairStats| {
            a.min_distance
                .total_cmp(&b.min_distance)
                .then(a.pair.cmp(&b.pair))
        };
        if rows > 0 {
            pairs.select_nth_unstable_by(rows - 1, by_closeness);
        }
        self.pairs_omitted += (pairs.len() - rows) as u64;
        pairs.truncate(rows);
        pairs.sort_by(by_closeness);
    }
}
