//! The paper's law (2)-(6) and the point mass (16) in interval arithmetic: enclosures of every
//! agent's input over a box of states, with the hull of both branches wherever the box straddles
//! a switching surface (|q_i - q_j| = R for j in N_i, |z^| = R for theta, |z^| = h or R_Delta
//! for the pieces of (6), q_dot_i = 0 for theta's direction).

use super::ivec::{hull_zero, norm, sub, Tri};
use crate::model::dynamics::Dynamics;
use crate::scenario::System;
use cavoid_proofs::objective::ObjectiveParams;
use inari::{const_interval, Interval};

/// One agent's parameters as the closed loop uses them (the validated f64 values, taken as
/// exact).
#[derive(Debug, Clone)]
pub(super) struct AgentLaw {
    pub mu: f64,
    pub mu_bar: Interval,
    pub gamma: Interval,
    pub objective: ObjectiveParams,
    pub target: Vec<f64>,
    pub mass: f64,
    pub damping: f64,
}

/// The group's law in intervals.
#[derive(Debug, Clone)]
pub(super) struct IntervalLaw {
    pub n: usize,
    pub na: usize,
    pub big_r: Interval,
    pub h: Interval,
    pub r_delta: Interval,
    /// -1 for the law as printed (u -= gamma theta), +1 for the planted wrong-sign defect.
    pub theta_sign: Interval,
    pub agents: Vec<AgentLaw>,
}

/// Why a system's closed loop has no interval replay.
pub(super) fn unsupported(sys: &System) -> Option<String> {
    let name = sys.controller().name();
    let paper = matches!(sys.controller(), crate::controller::ControllerChoice::Paper);
    let planted = matches!(
        sys.controller(),
        crate::controller::ControllerChoice::Custom(_)
    ) && name == super::WRONG_SIGN_LAW;
    if !paper && !planted {
        return Some(format!(
            "the validated replay covers the paper's law (2)-(6) (and its planted wrong-sign \
             theta); this scenario's controller is \"{name}\""
        ));
    }
    if let Some(a) = sys
        .agents()
        .iter()
        .position(|a| !matches!(a.dynamics, Dynamics::PointMass(_)))
    {
        return Some(format!(
            "the validated replay covers the point mass (16); agent {} has other dynamics",
            a + 1
        ));
    }
    None
}

pub(super) fn pt(x: f64) -> Interval {
    Interval::try_from((x, x)).expect("a finite number")
}

impl IntervalLaw {
    /// The law of a system that [`unsupported`] accepts.
    pub(super) fn new(sys: &System) -> Self {
        let law = sys.law();
        let agents = sys
            .agents()
            .iter()
            .map(|a| {
                let Dynamics::PointMass(p) = &a.dynamics else {
                    unreachable!("checked by unsupported()")
                };
                AgentLaw {
                    mu: a.gains.mu,
                    mu_bar: pt(a.gains.mu_bar),
                    gamma: pt(a.gains.gamma),
                    objective: ObjectiveParams {
                        alpha: a.objective.alpha,
                        sigma: a.objective.sigma,
                        delta: a.objective.delta,
                    },
                    target: a.objective.target.clone(),
                    mass: p.mass,
                    damping: p.damping,
                }
            })
            .collect();
        IntervalLaw {
            n: sys.n(),
            na: sys.n_agents(),
            big_r: pt(law.big_r),
            h: pt(law.avoidance.h),
            r_delta: pt(law.avoidance.r_delta),
            theta_sign: if sys.controller().name() == super::WRONG_SIGN_LAW {
                pt(1.0)
            } else {
                pt(-1.0)
            },
            agents,
        }
    }

    /// The gradient (6) of V^a at the sensed relative position z (every piece the distance
    /// enclosure meets; at a distance that may be 0 the gradient "not defined" there is any
    /// vector of norm at most 1, as the limits of -z/|z| are).
    pub(super) fn avoidance_gradient(&self, z: &[Interval], out: &mut [Interval]) {
        let d = norm(z);
        let (h, rd) = (self.h, self.r_delta);
        let one = const_interval!(1.0, 1.0);
        let unit = const_interval!(-1.0, 1.0);
        let mut first = true;
        let mut put = |v: &mut [Interval], w: &dyn Fn(usize) -> Interval| {
            for (k, o) in v.iter_mut().enumerate() {
                *o = if first { w(k) } else { o.convex_hull(w(k)) };
            }
            first = false;
        };
        // d < h: -z/d.
        if d.inf() < h.sup() {
            if d.inf() > 0.0 {
                let dd = d.intersection(Interval::try_from((0.0, h.sup())).unwrap());
                put(out, &|k| -z[k] / dd);
            } else {
                put(out, &|_| unit);
            }
        }
        // h <= d < R_Delta: (1 - R_Delta/d) z / (R_Delta - h).
        let mid = d.intersection(Interval::try_from((h.inf(), rd.sup())).unwrap());
        if !mid.is_empty() && mid.sup() > 0.0 {
            let s = (one - rd / mid) / (rd - h);
            put(out, &|k| s * z[k]);
        }
        // d >= R_Delta: 0.
        if d.sup() >= rd.inf() {
            put(out, &|_| const_interval!(0.0, 0.0));
        }
    }

    /// The gradient of (17) at q (any vector of norm at most |grad| where q may be the target).
    pub(super) fn objective_gradient(&self, i: usize, q: &[Interval], out: &mut [Interval]) {
        let a = &self.agents[i];
        let mut e2 = const_interval!(0.0, 0.0);
        for k in 0..self.n {
            out[k] = q[k] - pt(a.target[k]);
            e2 += out[k].sqr();
        }
        let r = e2.sqrt();
        let g = a.objective.gradient_norm(r / pt(a.objective.sigma));
        if r.inf() > 0.0 {
            let s = g / r;
            out.iter_mut().for_each(|o| *o *= s);
        } else {
            let b = Interval::try_from((-g.sup(), g.sup())).unwrap();
            out.iter_mut().for_each(|o| *o = b);
        }
    }

    /// Whether j may be in N_i (true distance at most R; None: certainly not), with the sensed
    /// relative position z^_ij = q_i - q_j - d_ij written to `z`.
    fn sensed_relative(
        &self,
        i: usize,
        j: usize,
        q: &[Interval],
        err: &dyn Fn(usize) -> Option<Vec<Interval>>,
        z: &mut [Interval],
    ) -> Option<Tri> {
        let n = self.n;
        sub(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n], z);
        let member = Tri::le(norm(z), self.big_r);
        if member == Tri::No {
            return None;
        }
        let d = err(j).expect("an error for every possible neighbour");
        for k in 0..n {
            z[k] -= d[k];
        }
        Some(member)
    }

    /// theta's direction q_dot/|q_dot| (any unit vector, or 0, where q_dot may be 0).
    pub(super) fn direction(&self, qd: &[Interval], out: &mut [Interval]) {
        let v = norm(qd);
        if v.inf() > 0.0 {
            for k in 0..self.n {
                out[k] = qd[k] / v;
            }
        } else {
            out.iter_mut().for_each(|o| *o = const_interval!(-1.0, 1.0));
        }
    }

    /// Agent i's input (2) = (3) + (4) over the box (q, q_dot), with agent i sensing j at
    /// q_j + d_ij, `err(j)` = d_ij (n intervals; needed for every j that may be in N_i).
    pub(super) fn input(
        &self,
        i: usize,
        q: &[Interval],
        qd: &[Interval],
        err: &dyn Fn(usize) -> Option<Vec<Interval>>,
        u: &mut [Interval],
    ) {
        let n = self.n;
        let a = &self.agents[i];
        let qi = &q[i * n..(i + 1) * n];
        let zero = const_interval!(0.0, 0.0);
        let mut grad = vec![zero; n];
        self.objective_gradient(i, qi, &mut grad);
        for k in 0..n {
            u[k] = -a.mu_bar * grad[k];
        }
        let mut dir = vec![zero; n];
        self.direction(&qd[i * n..(i + 1) * n], &mut dir);
        let theta = a.gamma / pt(self.na as f64 - 1.0) * self.theta_sign;
        let mut z = vec![zero; n];
        let mut term = vec![zero; n];
        for j in 0..self.na {
            if j == i {
                continue;
            }
            // j in N_i: true distance at most R.
            let Some(member) = self.sensed_relative(i, j, q, err, &mut z) else {
                continue;
            };
            self.avoidance_gradient(&z, &mut grad);
            for k in 0..n {
                term[k] = -a.mu_bar * grad[k];
            }
            // theta_ij: sensed distance at most R.
            let on = Tri::le(norm(&z), self.big_r);
            if on != Tri::No && a.gamma.sup() != 0.0 {
                for k in 0..n {
                    let t = theta * dir[k];
                    term[k] += if on == Tri::Yes { t } else { hull_zero(t) };
                }
            }
            for k in 0..n {
                u[k] += if member == Tri::Yes {
                    term[k]
                } else {
                    hull_zero(term[k])
                };
            }
        }
    }

    /// True when agent i's input may jump inside the box: a theta term (gamma_i > 0) that may
    /// switch (|q_i - q_j| or |z^_ij| straddles R, or q_dot_i may vanish while a theta term may
    /// be on), a neighbour that may enter or leave N_i while its gradient (6) may be nonzero,
    /// or a sensed distance that may vanish (where (6) is not defined).
    pub(super) fn may_jump(
        &self,
        i: usize,
        q: &[Interval],
        qd: &[Interval],
        err: &dyn Fn(usize) -> Option<Vec<Interval>>,
    ) -> bool {
        let n = self.n;
        let a = &self.agents[i];
        let theta = a.gamma.sup() != 0.0;
        let moving = norm(&qd[i * n..(i + 1) * n]).inf() > 0.0;
        let mut z = vec![const_interval!(0.0, 0.0); n];
        for j in 0..self.na {
            if j == i {
                continue;
            }
            let Some(member) = self.sensed_relative(i, j, q, err, &mut z) else {
                continue;
            };
            let dist = norm(&z);
            if dist.inf() <= 0.0 {
                return true;
            }
            // Membership switching at |q_i - q_j| = R while (6) may be nonzero (an error above
            // Delta can bring the sensed distance below R_Delta there).
            if member == Tri::Maybe && dist.inf() < self.r_delta.sup() {
                return true;
            }
            let on = Tri::le(dist, self.big_r);
            if theta && on != Tri::No && (member == Tri::Maybe || on == Tri::Maybe || !moving) {
                return true;
            }
        }
        false
    }

    /// d u_i / dt over the box (q, q_dot) where the input cannot jump ([`IntervalLaw::may_jump`]
    /// false), with the accelerations `acc` (n intervals per agent) enclosed over the same box:
    /// [`IntervalLaw::input_derivative`] along the tangent (q_dot, acc).
    pub(super) fn input_rate(
        &self,
        i: usize,
        q: &[Interval],
        qd: &[Interval],
        acc: &[Interval],
        err: &dyn Fn(usize) -> Option<Vec<Interval>>,
        out: &mut [Interval],
    ) {
        self.input_derivative(i, q, qd, qd, acc, err, out)
    }

    /// The derivative of u_i along the tangent (tq, tv) (n intervals per agent each), at every
    /// state of the box (q, q_dot) where the input cannot jump: the chain rule through the
    /// Hessian of (17), the Jacobian of (6) (the hull of the pieces' Jacobians where the
    /// distance meets h or R_Delta: u is Lipschitz there, and the hull contains Clarke's
    /// generalized Jacobian) and the derivative of theta's direction, (I - e e^T) tv_i / |q_dot_i|.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn input_derivative(
        &self,
        i: usize,
        q: &[Interval],
        qd: &[Interval],
        tq: &[Interval],
        tv: &[Interval],
        err: &dyn Fn(usize) -> Option<Vec<Interval>>,
        out: &mut [Interval],
    ) {
        let n = self.n;
        let a = &self.agents[i];
        let zero = const_interval!(0.0, 0.0);
        let qi = &q[i * n..(i + 1) * n];
        let vi = &qd[i * n..(i + 1) * n];
        // -mu_bar H_o(q_i) tq_i.
        let mut w = vec![zero; n];
        self.objective_hessian_times(i, qi, &tq[i * n..(i + 1) * n], &mut w);
        for k in 0..n {
            out[k] = -a.mu_bar * w[k];
        }
        let mut z = vec![zero; n];
        let mut dz = vec![zero; n];
        let mut active = 0usize;
        let mut active_maybe = false;
        for j in 0..self.na {
            if j == i {
                continue;
            }
            let Some(member) = self.sensed_relative(i, j, q, err, &mut z) else {
                continue;
            };
            // The sensed relative position moves with tq_i - tq_j (d_ij is held).
            sub(&tq[i * n..(i + 1) * n], &tq[j * n..(j + 1) * n], &mut dz);
            self.avoidance_jacobian_times(&z, &dz, &mut w);
            for k in 0..n {
                let t = -a.mu_bar * w[k];
                out[k] += if member == Tri::Yes { t } else { hull_zero(t) };
            }
            if Tri::le(norm(&z), self.big_r) != Tri::No {
                active += 1;
                active_maybe |= member != Tri::Yes;
            }
        }
        if active > 0 && a.gamma.sup() != 0.0 {
            // d (v/|v|) = (tv - e (e . tv)) / |v|.
            let speed = norm(vi);
            let ti = &tv[i * n..(i + 1) * n];
            let mut et = zero;
            for k in 0..n {
                et += vi[k] / speed * ti[k];
            }
            let c = a.gamma / pt(self.na as f64 - 1.0) * self.theta_sign * pt(active as f64);
            for k in 0..n {
                let t = c * (ti[k] - vi[k] / speed * et) / speed;
                out[k] += if active_maybe { hull_zero(t) } else { t };
            }
        }
    }

    /// H_o(q) w, the Hessian of (17) at q times w: phi''(r) e (e . w) + (phi'(r) / r)
    /// (w - e (e . w)), with phi'(r) = |grad V^o| and phi'(r)/r = phi''(xi) for some xi in
    /// (0, r) where r may vanish.
    fn objective_hessian_times(
        &self,
        i: usize,
        q: &[Interval],
        w: &[Interval],
        out: &mut [Interval],
    ) {
        let n = self.n;
        let a = &self.agents[i];
        let sigma = pt(a.objective.sigma);
        let mut e = vec![const_interval!(0.0, 0.0); n];
        let mut r2 = const_interval!(0.0, 0.0);
        for k in 0..n {
            e[k] = q[k] - pt(a.target[k]);
            r2 += e[k].sqr();
        }
        let r = r2.sqrt();
        let x = r / sigma;
        let second = gradient_norm_rate(&a.objective, x) / sigma;
        let hull_x = Interval::try_from((0.0, x.sup())).unwrap_or(Interval::ENTIRE);
        let over_r = if r.inf() > 0.0 {
            a.objective.gradient_norm(x) / r
        } else {
            gradient_norm_rate(&a.objective, hull_x) / sigma
        };
        if r.inf() > 0.0 {
            let mut ew = const_interval!(0.0, 0.0);
            for k in 0..n {
                e[k] /= r;
                ew += e[k] * w[k];
            }
            for k in 0..n {
                out[k] = second * e[k] * ew + over_r * (w[k] - e[k] * ew);
            }
        } else {
            // Any direction: |H w| <= max(|phi''|, |phi'/r|) |w|.
            let m = (pt(second.mag().max(over_r.mag())) * norm(w)).sup();
            let b = Interval::try_from((-m, m)).unwrap_or(Interval::ENTIRE);
            out.iter_mut().for_each(|o| *o = b);
        }
    }

    /// D(z) w, the Jacobian of (6) at the sensed relative position z times w, over the pieces
    /// the distance meets: -(w - e (e . w)) / d below h; s(d) w + R_Delta z (z . w) /
    /// (d^3 (R_Delta - h)) between h and R_Delta; 0 beyond. Requires d > 0.
    fn avoidance_jacobian_times(&self, z: &[Interval], w: &[Interval], out: &mut [Interval]) {
        let n = self.n;
        let d = norm(z);
        let (h, rd) = (self.h, self.r_delta);
        let one = const_interval!(1.0, 1.0);
        let mut zw = const_interval!(0.0, 0.0);
        for k in 0..n {
            zw += z[k] * w[k];
        }
        let mut first = true;
        let mut put = |out: &mut [Interval], f: &dyn Fn(usize) -> Interval| {
            for (k, o) in out.iter_mut().enumerate() {
                *o = if first { f(k) } else { o.convex_hull(f(k)) };
            }
            first = false;
        };
        if d.inf() < h.sup() {
            let dd = d.intersection(Interval::try_from((0.0, h.sup())).unwrap());
            put(out, &|k| -(w[k] - z[k] * zw / dd.sqr()) / dd);
        }
        let mid = d.intersection(Interval::try_from((h.inf(), rd.sup())).unwrap());
        if !mid.is_empty() {
            let s = (one - rd / mid) / (rd - h);
            let c = rd / (mid.powi(3) * (rd - h));
            put(out, &|k| s * w[k] + c * z[k] * zw);
        }
        if d.sup() >= rd.inf() {
            put(out, &|_| const_interval!(0.0, 0.0));
        }
    }
}

/// g'(x) for g(x) = |grad V^o| (17) at x = |q - q^d| / sigma: C u^{p-1} s (p s t^2 - u t^2 +
/// u s^2) with u = 1 - sech x, s = sech x, t = tanh x, p = delta - 1, C = alpha delta / sigma
/// (for delta = 1, C s (s^2 - t^2); the whole line where u^{p-1} is unbounded).
fn gradient_norm_rate(o: &ObjectiveParams, x: Interval) -> Interval {
    let x = x.intersection(Interval::try_from((0.0, f64::INFINITY)).unwrap());
    if x.is_empty() {
        return Interval::EMPTY;
    }
    let c = pt(o.alpha) * pt(o.delta) / pt(o.sigma);
    let two = pt(2.0);
    let s = x.cosh().recip();
    let t = x.tanh();
    let p = o.delta - 1.0;
    if p == 0.0 {
        return c * s * (s.sqr() - t.sqr());
    }
    let u = (two * (x / two).sinh().sqr() / x.cosh())
        .intersection(Interval::try_from((0.0, 1.0)).unwrap());
    let up = if p >= 1.0 && (p - 1.0).fract() == 0.0 && p < 1e6 {
        u.powi((p - 1.0) as i32)
    } else if u.inf() > 0.0 {
        u.pow(pt(p - 1.0))
    } else {
        return Interval::ENTIRE;
    };
    c * up * s * (pt(p) * s * t.sqr() - u * t.sqr() + u * s.sqr())
}
