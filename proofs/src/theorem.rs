//! The hypothesis ledger of Theorem 5.1 / Corollary 5.1 for a concrete design and scenario file.
//!
//! Every relation the proof of Theorem 5.1 (or of Corollary 5.1 when Delta = 0) uses is one
//! entry with its own id and paper reference, read off the proof line by line (the theorem's
//! conditions (i)-(iii) are stated in the [crate] documentation):
//!
//! | step of the proof | entries |
//! |---|---|
//! | the plant (1) and the V_dot computation invoke Property 2.1; V >= 0 and V(0) use 2.2 | `property_2_1`, `property_2_2`, `dissipation` |
//! | (2)-(4): the law's gains and its input bound | `mu_bar_law_4`, `gamma_law_4`, `input_bound`, `gradient_norm`, `epsilon_range` |
//! | Properties 4.1/4.2 of the objective | `property_4_1`, `objective_gradient_bound` |
//! | Lemma 4.1 on Y = {\|z\| >= r - Delta} | `lemma_4_1_domain`, `lemma_4_1` (paper route), `lemma_4_1_tight` (tight route) |
//! | theta_ij is on wherever (6) differs at q_j and q^_j | `theta_covers_avoidance` |
//! | (5) with h = r_bar + Delta, r_bar in (r, R) (Section II); the contradiction step evaluates (5) at distance r < h | `h_above_r_plus_delta` (both routes and Corollary 5.1) |
//! | V_dot <= sum (L Delta - gamma_i/(mu_bar_i (N-1))) \|q_dot_i\| <= 0 | `theta_dominance` / `theta_dominance_tight`, `lipschitz_bound` / `lipschitz_bound_tight`, `l_bar_range`, `theorem_5_1_i`, `theorem_5_1_ii` (and `_tight`) |
//! | V(0) <= sum (lambda_bar eta^2/(2 mu_bar) + alpha) and the contradiction | `theorem_5_1_iii` / `corollary_5_1` (15), `initial_separation`, `initial_speed` |
//! | the theorem's setting: \|d_ij\| <= Delta, continuous-time control | `sensing_bound`, `continuous_loop` |
//!
//! Entries with [`Role::DerivationStep`] check the paper's intermediate claims (the 1-norm steps
//! of Lemma 4.1, its pieces, the printed maximizer); they are reported and do not enter
//! `all_hold`. `all_hold` is true exactly when every hypothesis of the selected route(s) is
//! certified: Theorem 5.1 (or Corollary 5.1) then applies to this design and this file.
//!
//! Parameters are the f64 values the controller runs with, each enclosed as a point interval;
//! derived quantities (lambda bounds, c(n), L_bar, the (iii) budget, law (4)'s gains) are
//! computed in interval arithmetic from them ([`crate::quantities`]). R_Delta is the f64 the
//! controller holds (not the real R - Delta), and `theta_covers_avoidance` checks the relation
//! between it and R that the proof needs.

use crate::bnb::{iv, pt, Budget};
use crate::certificate::{
    and_all, pair, ser_pair, ser_pairs, Certificate, Role, Route, Scope, Verdict, Work,
};
use crate::exact;
use crate::hbounds::{h_bounds, HBounds, IntervalSet, PrintedStatus};
use crate::lemma41::{total_work, LemmaParams, LipschitzReport};
use crate::objective::{BetaEnclosure, ObjectiveParams};
use crate::quantities as q;
use inari::Interval;
use serde::Serialize;

/// The dynamics model of an agent, as far as the proof needs it (Properties 2.1, 2.2 and the
/// dissipation term).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// (16): m q_ddot = u - rho q_dot (M = m I, C = 0).
    PointMass { mass: f64, damping: f64 },
    /// M(q) = m I + a w w^T, w_k = cos(omega q_k), C from the Christoffel symbols, damping rho.
    AddedMassField {
        mass: f64,
        added_mass: f64,
        damping: f64,
    },
    /// A model of the user's own (the simulator's `Dynamics::Custom`): its Property 2.2 bounds
    /// and dissipation as it states them. Nothing about it is checked, so Properties 2.1 and 2.2
    /// are undecided for it and no ledger with one holds.
    Claimed {
        lambda_min: f64,
        lambda_max: f64,
        damping: f64,
    },
}

impl Model {
    fn mass(&self) -> f64 {
        match *self {
            Model::PointMass { mass, .. } | Model::AddedMassField { mass, .. } => mass,
            Model::Claimed { lambda_min, .. } => lambda_min,
        }
    }
    fn added(&self) -> f64 {
        match *self {
            Model::PointMass { .. } | Model::Claimed { .. } => 0.0,
            Model::AddedMassField { added_mass, .. } => added_mass,
        }
    }
    fn damping(&self) -> f64 {
        match *self {
            Model::PointMass { damping, .. }
            | Model::AddedMassField { damping, .. }
            | Model::Claimed { damping, .. } => damping,
        }
    }
    /// Property 2.2: (lambda_min, lambda_max) enclosures.
    pub fn lambda_bounds(&self, n: usize) -> (Interval, Interval) {
        // The eigenvalues of m I + a w w^T are m (n - 1 times) and m + a |w|^2, |w|^2 in [0, n]:
        // between m and m + a n whatever the sign of a.
        if let Model::Claimed {
            lambda_min,
            lambda_max,
            ..
        } = *self
        {
            return (pt(lambda_min), pt(lambda_max));
        }
        let (m, e) = (pt(self.mass()), q::lambda_max(self.mass(), self.added(), n));
        (m.min(e), m.max(e))
    }
    fn name(&self) -> &'static str {
        match self {
            Model::PointMass { .. } => "point_mass (16)",
            Model::AddedMassField { .. } => "added_mass_field",
            Model::Claimed { .. } => "custom model (claimed bounds)",
        }
    }
}

/// What the scenario's sensing model guarantees about |d_ij(t)|.
#[derive(Debug, Clone, PartialEq)]
pub enum SensingBound {
    /// |d_ij| <= this radius, by the model's definition (none: 0; uniform ball; adversaries).
    Radius(f64),
    /// The model's errors are these vectors (bias; explicit sequences): |d| <= max |v|.
    Vectors(Vec<Vec<f64>>),
    /// Componentwise rounding of the relative position to multiples of `step`:
    /// |d| <= step sqrt(n) / 2.
    Quantization(f64),
    /// No a-priori bound (e.g. a measurement delay): the error depends on the motion.
    Unbounded(String),
}

/// One agent of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentDesign {
    pub mu: f64,
    pub mu_bar: f64,
    pub gamma: f64,
    /// beta as stated by the design.
    pub beta: f64,
    pub eta: f64,
    pub model: Model,
    pub objective: ObjectiveParams,
    pub q0: Vec<f64>,
    pub qd0: Vec<f64>,
}

/// A design and the parts of its scenario file the theorem has hypotheses about.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub n: usize,
    pub big_r: f64,
    pub delta: f64,
    /// R_Delta as the controller holds it (the f64 its avoidance function (5)-(6) uses).
    pub r_delta: f64,
    pub r_star: f64,
    pub r: f64,
    pub h: f64,
    pub epsilon: f64,
    /// L_bar as chosen by the design; None: the largest allowed, eps / ((N - 1) Delta).
    pub l_bar: Option<f64>,
    pub agents: Vec<AgentDesign>,
    /// The sensing model's guarantee, and its name for the report.
    pub sensing: SensingBound,
    pub sensing_name: String,
    /// The control law is evaluated continuously (the theorem's setting), not sampled and held.
    pub continuous_loop: bool,
    /// The law is (2)-(6) as printed (false for any other controller: ORCA, CBF, a custom one,
    /// or a deliberately modified law such as the fuzz suite's planted theta with the wrong
    /// sign).
    pub law_is_paper: bool,
}

/// Which Lipschitz constant the Theorem 5.1 conditions use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// The printed constant (7) and the printed conditions (i)-(ii).
    Paper,
    /// The certified tight constant of Lemma 4.1's claim and its closed-form conditions.
    Tight,
    /// Both routes; `all_hold` needs the shared hypotheses and those of at least one route.
    Both,
}

/// Which result the ledger is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Theorem {
    /// Delta > 0.
    Theorem51,
    /// Delta = 0.
    Corollary51,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BetaEntry {
    pub agent: usize,
    #[serde(serialize_with = "ser_pair")]
    pub certified: [f64; 2],
    pub stated: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmallestR {
    /// $\max\lbrace r^\ast, (3 + 2 \sqrt{n - 1}) / (4 \bar L) + \Delta \rbrace$, the smallest r of
    /// condition (i).
    #[serde(serialize_with = "ser_pair")]
    pub paper: [f64; 2],
    /// $\max\lbrace r^\ast, 1 / \bar L + \Delta \rbrace$, the smallest r of the tight route.
    #[serde(serialize_with = "ser_pair")]
    pub tight: [f64; 2],
}

/// What a certificate is about, printed with every report.
pub const ABOUT: &str = "A certificate is about the design parameters as the controller holds them (the f64 \
values of the scenario file; derived values such as R_Delta, the largest f64 not above R - Delta, as the \
controller computes them), the control law (2)-(6) evaluated in exact arithmetic, and -- only when every \
scenario-scope hypothesis holds -- this scenario file: its initial state, its sensing model (|d_ij| <= \
Delta) and a continuous-time loop. all_hold = true means Theorem 5.1 (Corollary 5.1 when Delta = 0) \
applies, so no pair of the continuous-time closed loop ever comes closer than r. It says nothing about \
the simulator's floating-point integration, its Filippov treatment of theta near zero speed (below \
1e-6 max(1, eta) m/s the theta force is capped by the other forces), its f64 samples of a sensing model \
(a uniform draw or an adversary's unit vector scaled to Delta may exceed Delta by a few ulps), a \
sampled-data loop, or sensing errors beyond Delta.";

/// Everything `cavoid certify` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertifyReport {
    pub variant: Variant,
    pub theorem: Theorem,
    pub parameters: String,
    pub about: String,
    /// The hypothesis ledger: every relation the proof uses ([`Role::Hypothesis`]).
    pub ledger: Vec<Certificate>,
    /// The paper's intermediate derivation steps (reported; not part of `all_hold`).
    pub derivation_steps: Vec<Certificate>,
    /// `ledger` followed by `derivation_steps`.
    pub conditions: Vec<Certificate>,
    pub lipschitz: LipschitzReport,
    pub beta: Vec<BetaEntry>,
    /// The certified admissible set of h (paper constants, condition (ii)).
    #[serde(serialize_with = "ser_pairs")]
    pub admissible_h: IntervalSet,
    pub h_bounds: Option<HBounds>,
    pub smallest_r: Option<SmallestR>,
    /// Every design-scope hypothesis holds.
    pub design_holds: bool,
    /// Every scenario-scope hypothesis holds (initial state, sensing bound, continuous loop).
    pub scenario_holds: bool,
    /// Every hypothesis holds (with `Both`: the shared ones and one route's): the theorem
    /// applies to this design and this file.
    pub all_hold: bool,
    /// The proof route that certifies (None when no route does, or for Corollary 5.1).
    pub route: Option<Route>,
    /// Ids of the hypotheses that do not hold (fails or undecided).
    pub not_holding: Vec<String>,
    pub work: Work,
}

/// Whether a ledger entry decides the verdict when `certifying` is the route that certifies:
/// the entries both routes share, and those of the certifying route (of every route when none
/// certifies).
fn decides(c: &Certificate, certifying: Option<Route>) -> bool {
    match (c.route, certifying) {
        (None, _) | (Some(_), None) => true,
        (Some(r), Some(best)) => r == best,
    }
}

impl CertifyReport {
    /// Whether `c` (an entry of this report's ledger) decides the verdict: the rule behind
    /// `design_holds`, `scenario_holds` and `not_holding`.
    pub fn decides(&self, c: &Certificate) -> bool {
        decides(c, self.route)
    }
}

fn sum(xs: impl Iterator<Item = Interval>) -> Interval {
    xs.fold(pt(0.0), |a, b| a + b)
}

fn min_iv(xs: &[Interval]) -> Interval {
    xs.iter()
        .copied()
        .reduce(|a, b| a.min(b))
        .unwrap_or(Interval::EMPTY)
}

fn cert(id: &str, paper: &str, claim: String, margin: Interval, verdict: Verdict) -> Certificate {
    Certificate::with_verdict(id, claim, margin, verdict).paper(paper)
}

/// A structural (non-numeric) entry: holds or fails by the model's definition.
fn structural(id: &str, paper: &str, claim: String, holds: bool) -> Certificate {
    let mut c = Certificate::with_verdict(
        id,
        claim,
        Interval::EMPTY,
        if holds {
            Verdict::Holds
        } else {
            Verdict::Fails
        },
    )
    .paper(paper);
    c.domain = "structural (by the model's definition)".into();
    c
}

fn fmt(x: Interval) -> String {
    if x.is_empty() {
        return "undefined (a division by zero or an empty domain)".into();
    }
    let [a, b] = pair(x);
    format!("[{a:.9}, {b:.9}]")
}

impl Design {
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
    fn r_delta_iv(&self) -> Interval {
        pt(self.r_delta)
    }
    /// The largest $\bar L$ Theorem 5.1 allows: $\varepsilon / ((N - 1) \Delta)$.
    pub fn l_bar_max(&self) -> Interval {
        q::l_bar_max(self.epsilon, self.n_agents(), self.delta)
    }
    /// The $\bar L$ the conditions are checked with.
    pub fn l_bar(&self) -> Interval {
        match self.l_bar {
            Some(l) => pt(l),
            None => self.l_bar_max(),
        }
    }
    fn kinetic(&self) -> Interval {
        sum(self
            .agents
            .iter()
            .map(|a| q::kinetic_term(a.model.lambda_bounds(self.n).1, a.eta, a.mu_bar)))
    }
    fn alphas(&self) -> Interval {
        sum(self.agents.iter().map(|a| pt(a.objective.alpha)))
    }
    /// Certified enclosure of the largest |d_ij| the sensing model can produce (None: no
    /// a-priori bound).
    pub fn sensing_bound(&self) -> Option<Interval> {
        match &self.sensing {
            // |.| so that a negative radius or step cannot pass for a small bound.
            SensingBound::Radius(r) => Some(pt(*r).abs()),
            SensingBound::Vectors(vs) => Some(
                vs.iter()
                    .map(|v| sum(v.iter().map(|x| pt(*x).sqr())).sqrt())
                    .fold(pt(0.0), |a, b| a.max(b)),
            ),
            SensingBound::Quantization(s) => {
                Some(pt(*s).abs() * pt(self.n as f64).sqrt() / pt(2.0))
            }
            SensingBound::Unbounded(_) => None,
        }
    }

    /// The sensing model's bound compared with Delta exactly (Section II: ||d_ij(t)|| <= Delta):
    /// a radius |rho| <= Delta, every error vector ||v|| <= Delta (a bias, an explicit sequence),
    /// or the rounding grid's |step| sqrt(n) / 2 <= Delta, each from its f64 data in rational
    /// arithmetic ([`exact`]), so a bound equal to Delta holds. None: no a-priori bound, or a
    /// non-finite input (the enclosure's verdict then stands).
    fn sensing_bound_exact(&self) -> Option<Verdict> {
        match &self.sensing {
            SensingBound::Radius(r) => exact::norm_le(&[*r], self.delta),
            SensingBound::Vectors(vs) => {
                // max over no vectors is 0.
                let mut v = exact::norm_le(&[], self.delta)?;
                for x in vs {
                    v = v.and(exact::norm_le(x, self.delta)?);
                }
                Some(v)
            }
            SensingBound::Quantization(s) => exact::quantization_le(*s, self.n, self.delta),
            SensingBound::Unbounded(_) => None,
        }
    }

    /// An enclosure of min_{i<j} |q_i(0) - q_j(0)| - R, the margin of `initial_separation`,
    /// by a sweep instead of all N (N - 1) / 2 pairs: the agents sorted by one coordinate x (the
    /// f64 order is exact), each agent i is compared with the agents after it until the
    /// rounded-down difference inf(x_j - x_i) exceeds R. Then for that j and every later one
    /// (x only grows, rounding down is monotone) |q_i - q_j| >= x_j - x_i > R: one enclosure
    /// [inf(x_j - x_i - R), sup(|q_i - q_j| - R)] of their least margin stands for all of them. The pairs compared get the interval
    /// distance. Sound for any axis; the widest spread is used for speed.
    fn initial_separation_margin(&self) -> Interval {
        let na = self.n_agents();
        let big_r = pt(self.big_r);
        let spread = |k: usize| {
            let xs = self.agents.iter().map(|a| a.q0[k]);
            xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min)
        };
        let axis = (0..self.n)
            .max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
            .unwrap_or(0);
        let mut order: Vec<usize> = (0..na).collect();
        order.sort_by(|&a, &b| self.agents[a].q0[axis].total_cmp(&self.agents[b].q0[axis]));
        // The running minimum (memory O(N), not one enclosure per pair compared).
        let mut least: Option<Interval> = None;
        let mut add = |m: Interval| least = Some(least.map_or(m, |l| l.min(m)));
        for (a, &i) in order.iter().enumerate() {
            let qi = &self.agents[i].q0;
            for &j in &order[a + 1..] {
                let qj = &self.agents[j].q0;
                let dx = pt(qj[axis]) - pt(qi[axis]);
                let d = sum(qi.iter().zip(qj).map(|(a, b)| (pt(*a) - pt(*b)).sqr())).sqrt();
                if dx.inf() > self.big_r {
                    // The least margin of this j and all later ones lies in
                    // [inf(x_j - x_i) - R, |q_i - q_j| - R] (finite: no inf in the report).
                    add(iv((dx - big_r).inf().max(0.0), (d - big_r).sup()));
                    break;
                }
                add(d - big_r);
            }
        }
        least.unwrap_or(Interval::EMPTY)
    }

    /// The scenario-scope hypotheses: initial state, sensing bound, continuous loop.
    fn scenario_entries(&self, out: &mut Vec<Certificate>) {
        let margin = self.initial_separation_margin();
        out.push(
            Certificate::closed_form(
                "initial_separation",
                format!("|q_i(0) - q_j(0)| >= R = {} for all i != j", self.big_r),
                margin,
                false,
            )
            .paper("Theorem 5.1 / Corollary 5.1: ||q_i(0) - q_j(0)|| >= R")
            .scenario(),
        );
        for (i, a) in self.agents.iter().enumerate() {
            let s = sum(a.qd0.iter().map(|v| pt(*v).sqr())).sqrt();
            // q_dot_i(0) and eta_i are f64 data: ||q_dot_i(0)|| <= eta_i is decided exactly
            // (sum_k q_dot_ik(0)^2 <= eta_i^2 in rationals), so a speed equal to its bound
            // holds; the enclosure of the square root is the reported margin.
            let margin = pt(a.eta) - s;
            let v = match Verdict::of_margin(margin, false) {
                Verdict::Undecided => exact::norm_le(&a.qd0, a.eta).unwrap_or(Verdict::Undecided),
                v => v,
            };
            out.push(
                Certificate::with_verdict(
                    "initial_speed",
                    format!("|q_dot_{}(0)| <= eta_{} = {}", i + 1, i + 1, a.eta),
                    exact::sharpen(margin, v),
                    v,
                )
                .paper("Theorem 5.1 / Corollary 5.1: ||q_dot_i(0)|| <= eta_i")
                .scenario()
                .for_agent(i),
            );
        }
        let delta = pt(self.delta);
        let c = match self.sensing_bound() {
            Some(b) => {
                // Exactly only where the enclosure cannot decide (a table of 5e7 numbers in
                // rationals costs what a file asks for).
                let v = match Verdict::le(b, delta) {
                    Verdict::Undecided => self.sensing_bound_exact().unwrap_or(Verdict::Undecided),
                    v => v,
                };
                Certificate::with_verdict(
                    "sensing_bound",
                    format!(
                        "the sensing model {} keeps |d_ij(t)| <= Delta = {}: its bound is {}",
                        self.sensing_name,
                        self.delta,
                        fmt(b)
                    ),
                    exact::sharpen(delta - b, v),
                    v,
                )
            }
            None => {
                let why = match &self.sensing {
                    SensingBound::Unbounded(w) => w.clone(),
                    _ => String::new(),
                };
                Certificate::with_verdict(
                    "sensing_bound",
                    format!(
                        "the sensing model {} keeps |d_ij(t)| <= Delta = {}: not decided, the model has no a-priori bound we can check ({why})",
                        self.sensing_name, self.delta
                    ),
                    Interval::ENTIRE,
                    Verdict::Undecided,
                )
            }
        };
        out.push(
            c.paper("Section II and Theorem 5.1: ||d_ij(t)|| <= Delta for all t (Corollary 5.1: d_ij = 0)")
                .scenario(),
        );
        out.push(
            structural(
                "continuous_loop",
                "Theorem 5.1 / Corollary 5.1: the control (2)-(6) acts in continuous time",
                if self.continuous_loop {
                    "the control law is evaluated continuously (simulation.mode = continuous)".into()
                } else {
                    "the control law is evaluated continuously: NOT covered, the file's loop is sampled (zero-order hold); the theorem is continuous-time".into()
                },
                self.continuous_loop,
            )
            .scenario(),
        );
    }

    /// Properties 2.1, 2.2 and the dissipation of each agent's model.
    fn model_entries(&self, out: &mut Vec<Certificate>) {
        for (i, a) in self.agents.iter().enumerate() {
            let k = i + 1;
            out.push(
                structural(
                    "property_2_1",
                    "Property 2.1 (used in the V_dot computation of Theorem 5.1's proof)",
                    match a.model {
                        Model::PointMass { .. } => format!("agent {k}, {}: M = m I is constant and C = 0, so M_dot = 0 = C + C^T", a.model.name()),
                        Model::AddedMassField { .. } => format!("agent {k}, {}: C is built from the Christoffel symbols of the first kind of M, so M_dot = C + C^T", a.model.name()),
                        Model::Claimed { .. } => format!("agent {k}, {}: M_dot = C + C^T is not checked for a model of your own", a.model.name()),
                    },
                    !matches!(a.model, Model::Claimed { .. }),
                )
                .for_agent(i),
            );
            if let Model::Claimed { .. } = a.model {
                let last = out.len() - 1;
                out[last].verdict = Verdict::Undecided;
            }
            let (lmin, lmax) = a.model.lambda_bounds(self.n);
            out.push(
                Certificate::closed_form(
                    "property_2_2",
                    format!(
                        "agent {k}, {}: lambda_min I <= M(q) <= lambda_bar I with lambda_min = {} > 0 and lambda_bar = {} (m + a n for the added-mass field, |w|^2 <= n)",
                        a.model.name(),
                        fmt(lmin),
                        fmt(lmax)
                    ),
                    lmin,
                    true,
                )
                .paper("Property 2.2 (lambda_bar_i in (iii) / (15); V >= 0)")
                .for_agent(i),
            );
            if let Model::Claimed { .. } = a.model {
                // Stated, not derived from a model we know: never "holds".
                let last = out.len() - 1;
                out[last].verdict = Verdict::Undecided;
                out[last].claim += " (bounds claimed by a model of your own: not checked)";
            }
            out.push(
                Certificate::closed_form(
                    "dissipation",
                    format!(
                        "agent {k}: the model's dissipation rho = {} >= 0, so its term -rho |q_dot|^2 / mu_bar in V_dot is <= 0",
                        a.model.damping()
                    ),
                    pt(a.model.damping()),
                    false,
                )
                .paper("(16): the term -rho q_dot added to (1)")
                .for_agent(i),
            );
        }
    }

    /// Properties 4.1 / 4.2, law (4)'s gains and the input bound (2), per agent.
    fn gain_entries(&self, out: &mut Vec<Certificate>) -> Vec<BetaEntry> {
        let na = self.n_agents();
        let mut beta_entries = Vec::new();
        // sup |grad V^o| and Property 4.1 do not depend on the target: sup |grad V^o| is
        // (alpha / sigma) times the sup for alpha = sigma = 1 ([`ObjectiveParams::beta_enclosure`]),
        // so its branch and bound runs once per distinct delta and is scaled per agent;
        // Property 4.1 (one box) once per (alpha, delta). A crowd of 10k agents with 10k
        // different alphas and sigmas costs one branch and bound per delta.
        let mut units: std::collections::HashMap<u64, BetaEnclosure> =
            std::collections::HashMap::new();
        let mut p41s: std::collections::HashMap<[u64; 2], Certificate> =
            std::collections::HashMap::new();
        for (i, a) in self.agents.iter().enumerate() {
            let k = i + 1;
            let o = &a.objective;
            let unit = *units
                .entry(o.delta.to_bits())
                .or_insert_with(|| ObjectiveParams::unit_beta_enclosure(o.delta));
            let enc = o.scale_beta(&unit);
            let p41 = p41s
                .entry([o.alpha.to_bits(), o.delta.to_bits()])
                .or_insert_with(|| o.certify_property_4_1())
                .clone();
            out.push(a.objective.certify_beta(a.beta, &enc).for_agent(i));
            out.push(p41.for_agent(i));
            beta_entries.push(BetaEntry {
                agent: i,
                certified: [enc.lo, enc.hi],
                stated: a.beta,
            });
            let law = q::mu_bar_law_4(a.mu, na, self.epsilon, a.beta);
            out.push(
                cert(
                    "mu_bar_law_4",
                    "(4): mu_bar_i = mu_i / (N - 1 + eps + beta_i)",
                    format!(
                        "agent {k}: 0 < mu_bar = {} <= mu/(N - 1 + eps + beta) = {} (law (4)'s value, rarely an f64; a smaller mu_bar spends less input and is checked by (iii) and theta dominance)",
                        a.mu_bar,
                        fmt(law)
                    ),
                    (law - pt(a.mu_bar)).min(pt(a.mu_bar)),
                    Verdict::lt(pt(0.0), pt(a.mu_bar)).and(Verdict::le(pt(a.mu_bar), law)),
                )
                .for_agent(i),
            );
            let g = q::gamma_law_4(self.epsilon, a.mu_bar);
            out.push(
                cert(
                    "gamma_law_4",
                    "(4): gamma_i = eps mu_bar_i",
                    format!(
                        "agent {k}: 0 <= gamma = {} <= eps mu_bar = {} (law (4)'s value; whether gamma is large enough is theta_dominance)",
                        a.gamma,
                        fmt(g)
                    ),
                    (g - pt(a.gamma)).min(pt(a.gamma)),
                    Verdict::le(pt(0.0), pt(a.gamma)).and(Verdict::le(pt(a.gamma), g)),
                )
                .for_agent(i),
            );
            // |u_i| <= mu_bar |grad V^o| + mu_bar (N - 1) + gamma (|dV^a/dq_i| <= 1 by
            // `gradient_norm`, |sum_j theta_ij| <= 1) <= mu_i.
            let need = pt(a.mu_bar) * (iv(enc.lo, enc.hi) + pt(na as f64) - pt(1.0)) + pt(a.gamma);
            out.push(
                cert(
                    "input_bound",
                    "(2): ||u_i|| <= mu_i",
                    format!(
                        "agent {k}: mu_bar (sup|grad V^o| + N - 1) + gamma = {} <= mu = {} (|dV^a/dq_i| <= 1, |sum_j theta_ij| <= 1), mu_bar = {}, gamma = {}",
                        fmt(need),
                        a.mu,
                        a.mu_bar,
                        a.gamma
                    ),
                    pt(a.mu) - need,
                    Verdict::le(need, pt(a.mu)),
                )
                .for_agent(i),
            );
        }
        beta_entries
    }

    /// Theta dominance per agent for a Lipschitz bound `l` (the route's certified constant).
    fn theta_dominance(&self, id: &str, l: Interval, what: &str, out: &mut Vec<Certificate>) {
        let na = self.n_agents();
        for (i, a) in self.agents.iter().enumerate() {
            let m = q::theta_dominance_margin(a.gamma, a.mu_bar, na, self.delta, l);
            out.push(
                Certificate::closed_form(
                    id,
                    format!(
                        "agent {}: gamma/mu_bar = {} / {} >= (N - 1) Delta L with L = {what} = {}",
                        i + 1,
                        a.gamma,
                        a.mu_bar,
                        fmt(l)
                    ),
                    m,
                    false,
                )
                .paper("proof of Theorem 5.1: V_dot <= sum_i sum_j (L Delta - gamma_i/(mu_bar_i (N-1))) |q_dot_i| <= 0")
                .for_agent(i),
            );
        }
    }

    pub fn certify(&self, variant: Variant, budget: Budget) -> CertifyReport {
        let na = self.n_agents();
        let theorem = if self.delta > 0.0 {
            Theorem::Theorem51
        } else {
            Theorem::Corollary51
        };
        let paper_route = theorem == Theorem::Theorem51 && variant != Variant::Tight;
        let tight_route = theorem == Theorem::Theorem51 && variant != Variant::Paper;
        let mut conditions = Vec::new();
        let params = format!(
            "N = {na}, n = {}, R = {}, Delta = {}, R_Delta = {} (the controller's f64), r* = {}, r = {}, h = {}, eps = {}, L_bar = {} (f64 values as point intervals)",
            self.n,
            self.big_r,
            self.delta,
            self.r_delta,
            self.r_star,
            self.r,
            self.h,
            self.epsilon,
            match self.l_bar {
                Some(l) => l.to_string(),
                None => "eps/((N-1) Delta)".into(),
            }
        );

        self.scenario_entries(&mut conditions);
        conditions.push(structural(
            "control_law",
            "(2)-(6): the control law the theorem is about",
            if self.law_is_paper {
                "the controller is (2)-(6) as printed (theta_ij with the sign of (4))".into()
            } else {
                "the controller is NOT (2)-(6) as printed: another law (ORCA, CBF, one of your own) or the paper's modified (the planted theta with the wrong sign)".into()
            },
            self.law_is_paper,
        ));
        self.model_entries(&mut conditions);
        let beta_entries = self.gain_entries(&mut conditions);
        conditions.push(cert(
            "epsilon_range",
            "(4) and Theorem 5.1: eps in [0, 1)",
            format!("0 <= eps = {} < 1", self.epsilon),
            pt(self.epsilon).min(pt(1.0) - pt(self.epsilon)),
            Verdict::le(pt(0.0), pt(self.epsilon)).and(Verdict::lt(pt(self.epsilon), pt(1.0))),
        ));

        // Lemma 4.1 for this design (R_Delta as the controller holds it).
        let lp = LemmaParams {
            n: self.n,
            r: self.r,
            delta: self.delta,
            h: self.h,
            r_delta: self.r_delta,
        };
        let (lipschitz, lemma_certs) = lp.certify(budget);
        for mut c in lemma_certs {
            let used = match c.id.as_str() {
                "lemma_4_1" => {
                    c.route = Some(Route::Paper);
                    paper_route
                }
                "lemma_4_1_tight" => {
                    c.route = Some(Route::Tight);
                    tight_route
                }
                _ => true,
            };
            if !used {
                c.role = Role::DerivationStep;
            }
            conditions.push(c);
        }

        let (rd, r, h, rs, delta) = (
            self.r_delta_iv(),
            pt(self.r),
            pt(self.h),
            pt(self.r_star),
            pt(self.delta),
        );
        // theta_ij switches at R on the sensed distance; (6) vanishes beyond R_Delta at the true
        // and at the sensed distance. With |d| <= Delta, (6) nonzero at either implies the sensed
        // distance is < R_Delta + Delta, so theta_ij is on if R_Delta + Delta <= R.
        conditions.push(cert(
            "theta_covers_avoidance",
            "(4)-(6) and the proof of Theorem 5.1: each pair term of V_dot is paired with its theta_ij",
            format!(
                "R_Delta + Delta = {} + {} <= R = {}: wherever dV^a/dq_i differs at q_j and q^_j, the sensed distance is <= R and theta_ij is on",
                self.r_delta, self.delta, self.big_r
            ),
            // (R - R_Delta) first: exact when R_Delta is near R (Sterbenz), so the margin's
            // enclosure is as tight as one rounding.
            (pt(self.big_r) - rd) - delta,
            Verdict::of_margin((pt(self.big_r) - rd) - delta, false),
        ));
        // Section II takes r_bar in (r, R) and (5) defines h = r_bar + Delta: every h the
        // theorem speaks of satisfies r + Delta < h, a hypothesis of both routes of Theorem
        // 5.1 ((ii) and its tight form ask only r < h). Corollary 5.1's proof uses the same
        // Lyapunov function (14) with V^a of (5), with Delta = 0: h = r_bar > r. Its contradiction
        // step (V^a -> (R + h)/2 - r as |q_i - q_j| -> r) evaluates the branch |q_i - q_j| < h of
        // (5) at distance r, which needs exactly that; the corollary's statement lists h < R
        // only, so the entry belongs to its ledger too. Strict: holds iff sup(r + Delta) < h,
        // fails iff inf(r + Delta) >= h.
        let r_plus_delta = r + delta;
        // r, Delta and h are f64 data: r + Delta < h is decided exactly.
        let h_verdict =
            exact::sum_lt(self.r, self.delta, self.h).unwrap_or(Verdict::lt(r_plus_delta, h));
        conditions.push(cert(
            "h_above_r_plus_delta",
            "Section II (r_bar in (r, R)) and (5): h = r_bar + Delta > r + Delta",
            format!(
                "r + Delta = {} + {} = {} < h = {} (h = r_bar + Delta with r_bar > r)",
                self.r,
                self.delta,
                fmt(r_plus_delta),
                self.h
            ),
            exact::sharpen(h - r_plus_delta, h_verdict),
            h_verdict,
        ));

        let kinetic = self.kinetic();
        let budget_iii = q::alpha_budget(rd, self.h, self.r, kinetic);
        let alphas = self.alphas();
        let mut hb = None;
        let mut smallest = None;
        let mut admissible = vec![];
        match theorem {
            Theorem::Theorem51 => {
                let lb = self.l_bar();
                let lmax = self.l_bar_max();
                // Without a stated L_bar it *is* eps/((N-1) Delta): only L_bar > 0 is to check.
                let (m, v) = match self.l_bar {
                    Some(_) => (
                        lb.min(lmax - lb),
                        Verdict::lt(pt(0.0), lb).and(Verdict::le(lb, lmax)),
                    ),
                    None => (lb, Verdict::lt(pt(0.0), lb)),
                };
                conditions.push(cert(
                    "l_bar_range",
                    "Theorem 5.1: L_bar in (0, eps/((N-1) Delta)]",
                    format!(
                        "0 < L_bar = {} <= eps/((N-1) Delta) = {}{}",
                        fmt(lb),
                        fmt(lmax),
                        if self.l_bar.is_none() {
                            " (L_bar not stated: the largest allowed value)"
                        } else {
                            ""
                        }
                    ),
                    m,
                    v,
                ));
                let r_paper = q::r_min_paper(self.n, lb, self.delta);
                let r_tight = q::r_min_tight(lb, self.delta);
                smallest = Some(SmallestR {
                    paper: pair(r_paper.max(rs)),
                    tight: pair(r_tight.max(rs)),
                });
                let b = h_bounds(self.n, self.r, rd, lb);
                admissible = b.admissible.clone();
                let first_paper = conditions.len();
                if paper_route {
                    let parts = [r_paper - rs, r - r_paper, rd - r];
                    let v = and_all(&[
                        Verdict::le(rs, r_paper),
                        Verdict::le(r_paper, r),
                        Verdict::lt(r, rd),
                    ]);
                    conditions.push(cert(
                        "theorem_5_1_i",
                        "Theorem 5.1 (i)",
                        format!(
                            "r* <= (3+2sqrt(n-1))/(4 L_bar) + Delta = {} <= r < R_Delta with L_bar = {}",
                            fmt(r_paper),
                            fmt(lb)
                        ),
                        min_iv(&parts),
                        v,
                    ));
                    let (v, m, what) = match (b.printed_status, b.printed_lower, b.printed_upper) {
                        (PrintedStatus::Defined, Some(lo), Some(hi)) => {
                            // Enclosures of h_lower and h_upper, each compared in the right
                            // direction: r < h_lower needs sup r < inf h_lower, h_lower <= h
                            // needs sup h_lower <= h, h <= h_upper needs h <= inf h_upper.
                            let (lo, hi) = (iv(lo[0], lo[1]), iv(hi[0], hi[1]));
                            let v = and_all(&[
                                Verdict::lt(r, lo),
                                Verdict::le(lo, h),
                                Verdict::le(h, hi),
                                Verdict::lt(hi, rd),
                            ]);
                            (
                                v,
                                min_iv(&[lo - r, h - lo, hi - h, rd - hi]),
                                format!("h_lower in {}, h_upper in {}", fmt(lo), fmt(hi)),
                            )
                        }
                        (PrintedStatus::Undefined, ..) => (
                            Verdict::Fails,
                            Interval::ENTIRE,
                            "both discriminants are negative: h_lower and h_upper do not exist".into(),
                        ),
                        _ => (
                            Verdict::Undecided,
                            Interval::ENTIRE,
                            "the sign of a discriminant (or L_bar > 0) is not decided: whether h_lower and h_upper exist is undecided".into(),
                        ),
                    };
                    conditions.push(cert(
                        "theorem_5_1_ii",
                        "Theorem 5.1 (ii)",
                        format!(
                            "r < h_lower <= h = {} <= h_upper < R_Delta with the printed closed forms (a branch with negative discriminant is left out, the printed \"2L\" read as 2 L_bar): {what}",
                            self.h
                        ),
                        m,
                        v,
                    ));
                    let k = lp.paper_constants();
                    conditions.push(
                        Certificate::closed_form(
                            "lipschitz_bound",
                            format!(
                                "L = max(L1, min(L2a, L2b)) = {} <= L_bar (what the proof of Theorem 5.1 uses (i)-(ii) for)",
                                fmt(k.l)
                            ),
                            lb - k.l,
                            false,
                        )
                        .paper("proof of Theorem 5.1: L <= L_bar <= eps/((N-1) Delta)"),
                    );
                    self.theta_dominance(
                        "theta_dominance",
                        k.l,
                        "max(L1, min(L2a, L2b)) (7)",
                        &mut conditions,
                    );
                }
                for c in &mut conditions[first_paper..] {
                    c.route = Some(Route::Paper);
                }
                let first_tight = conditions.len();
                if tight_route {
                    let rmin = r_tight.max(rs);
                    conditions.push(cert(
                        "theorem_5_1_i_tight",
                        "Theorem 5.1 (i) with the tight constant",
                        format!(
                            "max(r*, 1/L_bar + Delta) = {} <= r < R_Delta (tight Y1 constant 1/(r - Delta) <= L_bar)",
                            fmt(rmin)
                        ),
                        (r - rmin).min(rd - r),
                        Verdict::le(rmin, r).and(Verdict::lt(r, rd)),
                    ));
                    let parts = [h - r, lb - h.recip(), lb - (rd - h).recip(), rd - h];
                    conditions.push(cert(
                        "theorem_5_1_ii_tight",
                        "Theorem 5.1 (ii) with the tight constant",
                        format!(
                            "r < h < R_Delta and max(1/h, 1/(R_Delta - h)) <= L_bar, i.e. h in {:?}",
                            b.admissible_tight
                        ),
                        min_iv(&parts),
                        and_all(&[
                            Verdict::lt(r, h),
                            Verdict::le(h.recip(), lb),
                            Verdict::le((rd - h).recip(), lb),
                            Verdict::lt(h, rd),
                        ]),
                    ));
                    // The whole certified enclosure [lo, hi] of L* = sup_Y ||d^2 V^a/dq_i dq_j||_2
                    // enters both comparisons: L* <= L_bar holds iff hi <= inf L_bar (every
                    // point of the enclosure satisfies it) and fails only if lo > sup L_bar (the
                    // supremum is at least lo); an L_bar inside [lo, hi) is undecided. The
                    // margins L_bar - L* and gamma/mu_bar - (N-1) Delta L* are enclosed with it,
                    // so [`Verdict::of_margin`] decides on the right ends.
                    let lt = iv(lipschitz.tight[0], lipschitz.tight[1]);
                    conditions.push(
                        Certificate::closed_form(
                            "lipschitz_bound_tight",
                            format!(
                                "L* <= L_bar = {} with L* in {} (certified enclosure of the supremum; closed form max(1/(r-Delta), 1/h, 1/(R_Delta-h)) = {})",
                                fmt(lb),
                                fmt(lt),
                                fmt(lp.tight_closed_form())
                            ),
                            lb - lt,
                            false,
                        )
                        .paper("proof of Theorem 5.1 with the certified tight constant: L* <= L_bar"),
                    );
                    self.theta_dominance(
                        "theta_dominance_tight",
                        lt,
                        "L*, the certified tight constant (its enclosure)",
                        &mut conditions,
                    );
                }
                for c in &mut conditions[first_tight..] {
                    c.route = Some(Route::Tight);
                }
                conditions.push(
                    Certificate::closed_form(
                        "theorem_5_1_iii",
                        format!(
                            "sum alpha = {} < (R_Delta + h)/2 - r - sum lambda_bar eta^2/(2 mu_bar) = {}",
                            fmt(alphas),
                            fmt(budget_iii)
                        ),
                        budget_iii - alphas,
                        true,
                    )
                    .paper("Theorem 5.1 (iii)"),
                );
                hb = Some(b);
            }
            Theorem::Corollary51 => {
                conditions.push(cert(
                    "corollary_5_1_epsilon",
                    "Corollary 5.1: eps = 0",
                    format!("eps = {} = 0", self.epsilon),
                    -pt(self.epsilon),
                    if self.epsilon == 0.0 {
                        Verdict::Holds
                    } else {
                        Verdict::Fails
                    },
                ));
                conditions.push(cert(
                    "corollary_5_1_r",
                    "Corollary 5.1: r >= r*",
                    format!("r = {} >= r* = {}", self.r, self.r_star),
                    r - rs,
                    Verdict::le(rs, r),
                ));
                conditions.push(cert(
                    "corollary_5_1_h",
                    "Corollary 5.1: h < R",
                    format!("h = {} < R = R_Delta = {}", self.h, self.r_delta),
                    rd - h,
                    Verdict::lt(h, rd),
                ));
                conditions.push(
                    Certificate::closed_form(
                        "corollary_5_1",
                        format!(
                            "sum alpha = {} < (R + h)/2 - r - sum lambda_bar eta^2/(2 mu_bar) = {} (15)",
                            fmt(alphas),
                            fmt(budget_iii)
                        ),
                        budget_iii - alphas,
                        true,
                    )
                    .paper("Corollary 5.1, (15)"),
                );
            }
        }

        let (ledger, derivation_steps): (Vec<_>, Vec<_>) = conditions
            .iter()
            .cloned()
            .partition(|c| c.role == Role::Hypothesis);
        // With both routes the theorem applies when the shared hypotheses hold and those of at
        // least one route do (each route is a complete proof).
        let route_holds = |r: Route| {
            ledger
                .iter()
                .filter(|c| c.route == Some(r))
                .all(|c| c.verdict == Verdict::Holds)
        };
        let routes: Vec<Route> = match (theorem, variant) {
            (Theorem::Corollary51, _) => vec![],
            (_, Variant::Paper) => vec![Route::Paper],
            (_, Variant::Tight) => vec![Route::Tight],
            (_, Variant::Both) => vec![Route::Paper, Route::Tight],
        };
        let best_route = routes.iter().copied().find(|r| route_holds(*r));
        let counts = |c: &Certificate| decides(c, best_route);
        let holds = |scope: Scope| {
            ledger
                .iter()
                .filter(|c| c.scope == scope && counts(c))
                .all(|c| c.verdict == Verdict::Holds)
        };
        let design_holds = holds(Scope::Design);
        let scenario_holds = holds(Scope::Scenario);
        let mut not_holding: Vec<String> = Vec::new();
        for c in ledger
            .iter()
            .filter(|c| c.verdict != Verdict::Holds && counts(c))
        {
            if !not_holding.contains(&c.id) {
                not_holding.push(c.id.clone());
            }
        }
        let work = total_work(&conditions);
        let mut conditions = ledger.clone();
        conditions.extend(derivation_steps.iter().cloned());
        CertifyReport {
            variant,
            theorem,
            parameters: params,
            about: ABOUT.into(),
            ledger,
            derivation_steps,
            conditions,
            lipschitz,
            beta: beta_entries,
            admissible_h: admissible,
            h_bounds: hb,
            smallest_r: smallest,
            design_holds,
            scenario_holds,
            all_hold: design_holds && scenario_holds,
            route: best_route,
            not_holding,
            work,
        }
    }
}
