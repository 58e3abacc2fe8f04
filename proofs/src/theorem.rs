//! Theorem 5.1 (i)-(iii), Corollary 5.1 (15), the hypotheses on the initial state and the input
//! bound, for a concrete design, in the paper's variant (the printed Lipschitz constant (7)) and
//! the tight variant (the certified L* of Lemma 4.1).
//!
//! Parameters are the f64 values the controller runs with; each is enclosed as the point interval
//! [x, x]. A decimal such as 0.15 in a scenario file is therefore certified as the f64 nearest to
//! it, which is what the simulator and any implementation reading the same file use.

use crate::bnb::{iv, pt, Budget};
use crate::certificate::{pair, Certificate, Verdict, Work};
use crate::hbounds::{h_bounds, HBounds, IntervalSet};
use crate::lemma41::{c_n, total_work, LemmaParams, LipschitzReport};
use crate::objective::{BetaEnclosure, ObjectiveParams};
use inari::Interval;
use serde::Serialize;

/// One agent of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentDesign {
    pub mu: f64,
    pub mu_bar: f64,
    pub gamma: f64,
    /// beta as stated by the design.
    pub beta: f64,
    pub eta: f64,
    /// Largest eigenvalue bound of M_i (Property 2.2).
    pub lambda_max: f64,
    pub objective: ObjectiveParams,
    pub q0: Vec<f64>,
    pub qd0: Vec<f64>,
}

/// A design: the group-wide parameters and the agents.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub n: usize,
    pub big_r: f64,
    pub delta: f64,
    pub r_star: f64,
    pub r: f64,
    pub h: f64,
    pub epsilon: f64,
    /// L_bar as chosen by the design; None: the largest allowed, eps / ((N - 1) Delta).
    pub l_bar: Option<f64>,
    pub agents: Vec<AgentDesign>,
}

/// Which Lipschitz constant the Theorem 5.1 conditions use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    Paper,
    Tight,
    Both,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BetaEntry {
    pub agent: usize,
    pub certified: [f64; 2],
    pub stated: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmallestR {
    /// max(r*, (3 + 2 sqrt(n-1))/(4 L_bar) + Delta) with L_bar = eps/((N-1) Delta).
    pub paper: [f64; 2],
    /// max(r*, 1/L_bar + Delta).
    pub tight: [f64; 2],
}

/// Everything `cavoid certify` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertifyReport {
    pub variant: Variant,
    pub parameters: String,
    pub conditions: Vec<Certificate>,
    pub lipschitz: LipschitzReport,
    pub beta: Vec<BetaEntry>,
    /// The certified admissible set of h (paper constants, condition (ii)).
    pub admissible_h: IntervalSet,
    pub h_bounds: Option<HBounds>,
    pub smallest_r: Option<SmallestR>,
    pub all_hold: bool,
    pub work: Work,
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

fn and_all(cs: &[Verdict]) -> Verdict {
    cs.iter().copied().fold(Verdict::Holds, Verdict::and)
}

fn cert(id: &str, claim: String, margin: Interval, verdict: Verdict) -> Certificate {
    let mut c = Certificate::closed_form(id, claim, margin, false);
    c.verdict = verdict;
    c
}

impl Design {
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
    fn r_delta(&self) -> Interval {
        pt(self.big_r) - pt(self.delta)
    }
    /// The largest L_bar Theorem 5.1 allows: eps / ((N - 1) Delta).
    pub fn l_bar_max(&self) -> Interval {
        pt(self.epsilon) / (pt(self.n_agents() as f64 - 1.0) * pt(self.delta))
    }
    /// The L_bar the conditions are checked with.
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
            .map(|a| pt(a.lambda_max) * pt(a.eta).sqr() / (pt(2.0) * pt(a.mu_bar))))
    }
    fn alphas(&self) -> Interval {
        sum(self.agents.iter().map(|a| pt(a.objective.alpha)))
    }

    pub fn certify(&self, variant: Variant, budget: Budget) -> CertifyReport {
        let na = self.n_agents();
        let mut conditions = Vec::new();
        let params = format!(
            "N = {na}, n = {}, R = {}, Delta = {}, r* = {}, r = {}, h = {}, eps = {} (f64 values as point intervals)",
            self.n, self.big_r, self.delta, self.r_star, self.r, self.h, self.epsilon
        );

        // Hypotheses on the initial state.
        let mut seps = Vec::new();
        for i in 0..na {
            for j in i + 1..na {
                let d = sum(self.agents[i]
                    .q0
                    .iter()
                    .zip(&self.agents[j].q0)
                    .map(|(a, b)| (pt(*a) - pt(*b)).sqr()))
                .sqrt();
                seps.push(d - pt(self.big_r));
            }
        }
        let m = min_iv(&seps);
        conditions.push(Certificate::closed_form(
            "initial_separation",
            format!("|q_i(0) - q_j(0)| >= R = {} for all i != j", self.big_r),
            m,
            false,
        ));
        for (i, a) in self.agents.iter().enumerate() {
            let s = sum(a.qd0.iter().map(|v| pt(*v).sqr())).sqrt();
            conditions.push(
                Certificate::closed_form(
                    "initial_speed",
                    format!("|q_dot_{i}(0)| <= eta_{i} = {}", a.eta),
                    pt(a.eta) - s,
                    false,
                )
                .for_agent(i),
            );
        }

        // Properties 4.1 / 4.2 and the input bound.
        let mut betas: Vec<BetaEnclosure> = Vec::new();
        let mut beta_entries = Vec::new();
        for (i, a) in self.agents.iter().enumerate() {
            let enc = a.objective.beta_enclosure();
            conditions.push(a.objective.certify_beta(a.beta, &enc).for_agent(i));
            conditions.push(a.objective.certify_property_4_1().for_agent(i));
            beta_entries.push(BetaEntry {
                agent: i,
                certified: [enc.lo, enc.hi],
                stated: a.beta,
            });
            // |u_i| <= mu_bar |grad V^o| + mu_bar (N - 1) + gamma <= mu_i.
            let need = pt(a.mu_bar) * (iv(enc.lo, enc.hi) + pt(na as f64 - 1.0)) + pt(a.gamma);
            conditions.push(
                Certificate::closed_form(
                    "input_bound",
                    format!(
                        "mu_bar_{i} (sup|grad V^o_{i}| + N - 1) + gamma_{i} <= mu_{i} = {} (|dV^a/dq_i| <= 1, |sum theta| <= 1), mu_bar = {}, gamma = {}",
                        a.mu, a.mu_bar, a.gamma
                    ),
                    pt(a.mu) - need,
                    false,
                )
                .for_agent(i),
            );
            betas.push(enc);
        }

        // Lemma 4.1 for this design.
        let lp = LemmaParams {
            n: self.n,
            r: self.r,
            delta: self.delta,
            h: self.h,
            big_r: self.big_r,
        };
        let (lipschitz, lemma_certs) = lp.certify(budget);
        conditions.extend(lemma_certs);

        let rd = self.r_delta();
        let (r, h, rs) = (pt(self.r), pt(self.h), pt(self.r_star));
        let budget_iii = if self.delta > 0.0 {
            (rd + h) / pt(2.0)
        } else {
            (pt(self.big_r) + h) / pt(2.0)
        } - r
            - self.kinetic();
        let mut hb = None;
        let mut smallest = None;
        let mut admissible = vec![];
        if self.delta > 0.0 {
            let lb = self.l_bar();
            if let Some(l) = self.l_bar {
                let m = self.l_bar_max() - pt(l);
                let v = Verdict::of_margin(m, false).and(if l > 0.0 {
                    Verdict::Holds
                } else {
                    Verdict::Fails
                });
                conditions.push(cert(
                    "l_bar_range",
                    format!("0 < L_bar = {l} <= eps/((N-1) Delta)"),
                    m,
                    v,
                ));
            }
            let k = lp.paper_constants();
            let cn = c_n(self.n);
            let r_paper = cn / (pt(4.0) * lb) + pt(self.delta);
            let r_tight = lb.recip() + pt(self.delta);
            smallest = Some(SmallestR {
                paper: pair(r_paper.max(rs)),
                tight: pair(r_tight.max(rs)),
            });
            let b = h_bounds(self.n, self.r, rd, lb);
            admissible = b.admissible.clone();
            let strict_rd = |x: Interval| Verdict::of_margin(rd - x, true);
            if matches!(variant, Variant::Paper | Variant::Both) {
                let parts = [r_paper - rs, r - r_paper, rd - r];
                let v = and_all(&[
                    Verdict::of_margin(parts[0], false),
                    Verdict::of_margin(parts[1], false),
                    strict_rd(r),
                ]);
                conditions.push(cert(
                    "theorem_5_1_i",
                    format!(
                        "r* <= (3+2sqrt(n-1))/(4 L_bar) + Delta <= r < R_Delta with L_bar = {} in [{:.9}, {:.9}]; smallest r = [{:.9}, {:.9}]",
                        if self.l_bar.is_some() { "the stated value" } else { "eps/((N-1) Delta)" },
                        lb.inf(),
                        lb.sup(),
                        r_paper.inf(),
                        r_paper.sup()
                    ),
                    min_iv(&parts),
                    v,
                ));
                let (v, m) = match b.printed {
                    Some([lo, hi]) => {
                        let (lo, hi) = (iv(lo, lo), iv(hi, hi));
                        let parts = [lo - r, h - lo, hi - h, rd - hi];
                        let v = and_all(&[
                            Verdict::of_margin(parts[0], true),
                            Verdict::of_margin(parts[1], false),
                            Verdict::of_margin(parts[2], false),
                            Verdict::of_margin(parts[3], true),
                        ]);
                        (v, min_iv(&parts))
                    }
                    None => (
                        Verdict::Fails,
                        pt(f64::NEG_INFINITY).convex_hull(pt(f64::MIN)),
                    ),
                };
                conditions.push(cert(
                    "theorem_5_1_ii",
                    format!(
                        "r < h_lower <= h = {} <= h_upper < R_Delta with the printed closed forms (a branch with negative discriminant is left out); printed [h_lower, h_upper] = {:?}",
                        self.h, b.printed
                    ),
                    m,
                    v,
                ));
                conditions.push(Certificate::closed_form(
                    "lipschitz_bound",
                    format!("L = max(L1, min(L2a, L2b)) = [{:.9}, {:.9}] <= L_bar (what the proof of Theorem 5.1 uses (i)-(ii) for)", k.l.inf(), k.l.sup()),
                    lb - k.l,
                    false,
                ));
                conditions.push(Certificate::closed_form(
                    "theorem_5_1_iii",
                    format!("sum alpha = {} < (R_Delta + h)/2 - r - sum lambda_max eta^2/(2 mu_bar) = [{:.9}, {:.9}]", self.alphas().sup(), budget_iii.inf(), budget_iii.sup()),
                    budget_iii - self.alphas(),
                    true,
                ));
            }
            if matches!(variant, Variant::Tight | Variant::Both) {
                let lt = lp.tight_closed_form();
                let rmin = r_tight.max(rs);
                let v = and_all(&[Verdict::of_margin(r - rmin, false), strict_rd(r)]);
                conditions.push(cert(
                    "theorem_5_1_i_tight",
                    format!("max(r*, 1/L_bar + Delta) = [{:.9}, {:.9}] <= r < R_Delta (tight Y1 constant 1/(r - Delta) <= L_bar)", rmin.inf(), rmin.sup()),
                    (r - rmin).min(rd - r),
                    v,
                ));
                let parts = [h - r, lb - h.recip(), lb - (rd - h).recip(), rd - h];
                let v = and_all(&[
                    Verdict::of_margin(parts[0], true),
                    Verdict::of_margin(parts[1], false),
                    Verdict::of_margin(parts[2], false),
                    Verdict::of_margin(parts[3], true),
                ]);
                conditions.push(cert(
                    "theorem_5_1_ii_tight",
                    format!(
                        "r < h < R_Delta and max(1/h, 1/(R_Delta - h)) <= L_bar, i.e. h in {:?}",
                        b.admissible_tight
                    ),
                    min_iv(&parts),
                    v,
                ));
                conditions.push(Certificate::closed_form(
                    "lipschitz_bound_tight",
                    format!(
                        "L* = max(1/(r-Delta), 1/h, 1/(R_Delta-h)) = [{:.9}, {:.9}] <= L_bar",
                        lt.inf(),
                        lt.sup()
                    ),
                    lb - lt,
                    false,
                ));
                conditions.push(Certificate::closed_form(
                    "theorem_5_1_iii_tight",
                    format!("sum alpha < (R_Delta + h)/2 - r - sum lambda_max eta^2/(2 mu_bar) = [{:.9}, {:.9}] (same as (iii))", budget_iii.inf(), budget_iii.sup()),
                    budget_iii - self.alphas(),
                    true,
                ));
            }
            hb = Some(b);
        } else {
            // Corollary 5.1: eps = 0, Delta = 0, (15).
            let mut c = Certificate::closed_form(
                "corollary_5_1",
                format!(
                    "eps = 0, r >= r*, h < R and sum alpha = {} < (R + h)/2 - r - sum lambda_max eta^2/(2 mu_bar) = [{:.9}, {:.9}] (15)",
                    self.alphas().sup(),
                    budget_iii.inf(),
                    budget_iii.sup()
                ),
                budget_iii - self.alphas(),
                true,
            );
            if self.epsilon != 0.0 || self.r < self.r_star || self.h >= self.big_r {
                c.verdict = Verdict::Fails;
            }
            conditions.push(c);
        }

        let all_hold = conditions.iter().all(|c| c.verdict == Verdict::Holds);
        let work = total_work(&conditions);
        CertifyReport {
            variant,
            parameters: params,
            conditions,
            lipschitz,
            beta: beta_entries,
            admissible_h: admissible,
            h_bounds: hb,
            smallest_r: smallest,
            all_hold,
            work,
        }
    }
}
