//! The validated integrator of the continuous loop: the Filippov system of (2)-(6) and (16)
//! with the sensing errors held over each sampling period.
//!
//! One step of length h from the enclosure X = (Q, V) at t:
//!
//! 1. **A-priori enclosure** (interval Picard iteration): a box B with
//!    X + hold([0, h]; U(B)) in the interior of B, where U(B) encloses the input over B (the
//!    hull of both branches at every switching surface, so it contains the Filippov set) and
//!    hold is the closed form of (16) for an input that stays in a box (`zoh`). A solution
//!    that left B would, up to its exit time, have its input in U(B) and so stay inside
//!    the box, in the interior of B: no solution leaves B during the step.
//! 2. **Tightening** where no input may jump in B (no theta term that switches, no vanishing
//!    speed under theta, no vanishing sensed distance): u(x(s)) = u(x(0)) + s w with w in
//!    du/dt over B (chain rule: the Hessian of (17), the Jacobian of (6) with the hull of both
//!    pieces at h and R_Delta where u is only Lipschitz, theta's rotation). With positive
//!    kernels, v(h) is in e^{-ah} V + b_v U(X) + c_v W, and q(h) is in
//!    Q + phi_q V + b_q U(X) + c_q W (c_v = b_q; c_q = (x^2/2 - (x - 1 + e^{-x}))/(m a^3)).
//!    The result is intersected with the first-order enclosure X + hold(h; U(B)).
//!    Where an input may jump, the step keeps the first-order enclosure: it is sound for the
//!    Filippov inclusion, but its width grows by about h times the jump.
//!
//! 3. **Lohner's QR method** (`lohner.rs`, state dimension up to [`LOHNER_MAX_DIMENSION`]):
//!    the enclosure is also kept as x^ + A r and mapped through the truncated Taylor map with
//!    its interval Jacobian over the box; the box and that set are intersected. After a step
//!    where an input may jump, the representation starts again from the box.
//!
//! Tightness: the global width is O(h^2) from the remainder, plus the growth of the Lohner set
//! where the flow expands (above dimension 24, of a box, which wraps: it grows like
//! e^{t sqrt(L/m)} for an input Lipschitz constant L). Chattering (many switches of theta)
//! makes each switch a first-order step. A replay whose width passes the options' limit stops
//! as undecided and says where.

use super::ivec::{max_width, norm, point, sub, Tri};
use super::law::{pt, IntervalLaw};
use super::lohner::Affine;
use super::sensing::Errors;
use super::zoh::Hold;
use super::{Divergence, Enclosure, Options, Replay, Verdict};
use crate::fuzzing::oracle::{Violation, ViolationKind};
use crate::scenario::System;
use crate::sim::{OwnedFrame, Summary};
use cavoid_proofs::avoidance::AvoidanceParams;
use inari::{const_interval, Interval};

/// Picard iterations before the step is halved.
const PICARD_ITERATIONS: usize = 12;
/// Halvings of a step before the replay gives up.
const MAX_HALVINGS: u32 = 20;
/// Largest state dimension 2 n N propagated with Lohner's QR method (its cost per step grows
/// like the cube of it); above, the box alone.
pub(super) const LOHNER_MAX_DIMENSION: usize = 24;

struct Stepper<'a> {
    law: &'a IntervalLaw,
    n: usize,
    na: usize,
    /// d_ij of the current period, per ordered pair.
    d: Vec<Option<Vec<Interval>>>,
    /// Steps that kept the first-order enclosure (an input could jump).
    pub first_order: u64,
    /// Steps after which the Lohner representation started again from the box.
    pub resets: u64,
}

impl Stepper<'_> {
    fn err(&self, i: usize) -> impl Fn(usize) -> Option<Vec<Interval>> + '_ {
        move |j| self.d[i * self.na + j].clone()
    }

    fn inputs(&self, q: &[Interval], v: &[Interval], u: &mut [Interval]) {
        let n = self.n;
        for i in 0..self.na {
            self.law
                .input(i, q, v, &self.err(i), &mut u[i * n..(i + 1) * n]);
        }
    }

    /// One validated step whose length lies in the interval `h` (the difference of two exact
    /// times), from every state of the box (q, v).
    fn step(&mut self, q: &[Interval], v: &[Interval], h: Interval) -> Option<Step> {
        let (n, na) = (self.n, self.na);
        let m = na * n;
        let zero = const_interval!(0.0, 0.0);
        let span = Interval::try_from((0.0, h.sup())).ok()?;
        let holds_span: Vec<Hold> = self
            .law
            .agents
            .iter()
            .map(|a| Hold::new(a.mass, a.damping, span))
            .collect();
        let mut u = vec![zero; m];
        self.inputs(q, v, &mut u);
        // A first guess: the hold with the start's input, widened.
        let (mut bq, mut bv) = (vec![zero; m], vec![zero; m]);
        apply_all(&holds_span, n, q, v, &u, &mut bq, &mut bv);
        let mut ok = false;
        let mut ub = vec![zero; m];
        let (mut nq, mut nv) = (vec![zero; m], vec![zero; m]);
        for _ in 0..PICARD_ITERATIONS {
            inflate(&mut bq);
            inflate(&mut bv);
            self.inputs(&bq, &bv, &mut ub);
            apply_all(&holds_span, n, q, v, &ub, &mut nq, &mut nv);
            if nq
                .iter()
                .zip(&bq)
                .all(|(a, b)| !a.is_empty() && a.interior(*b))
                && nv
                    .iter()
                    .zip(&bv)
                    .all(|(a, b)| !a.is_empty() && a.interior(*b))
            {
                ok = true;
                break;
            }
            for k in 0..m {
                bq[k] = bq[k].convex_hull(nq[k]);
                bv[k] = bv[k].convex_hull(nv[k]);
            }
        }
        if !ok {
            return None;
        }
        // B = (nq, nv) is an enclosure too (a subset of the box), with ub the input over bq, bv.
        let holds_h: Vec<Hold> = self
            .law
            .agents
            .iter()
            .map(|a| Hold::new(a.mass, a.damping, h))
            .collect();
        let (mut q1, mut v1) = (vec![zero; m], vec![zero; m]);
        apply_all(&holds_h, n, q, v, &ub, &mut q1, &mut v1);
        let jumps = (0..na).any(|i| self.law.may_jump(i, &bq, &bv, &self.err(i)));
        let mut remainder = None;
        if jumps {
            self.first_order += 1;
        } else {
            // Accelerations over B, then du/dt over B.
            let mut acc = vec![zero; m];
            for (a, p) in self.law.agents.iter().enumerate() {
                for k in a * n..(a + 1) * n {
                    acc[k] = (ub[k] - pt(p.damping) * bv[k]) / pt(p.mass);
                }
            }
            let mut w = vec![zero; m];
            for i in 0..na {
                self.law
                    .input_rate(i, &bq, &bv, &acc, &self.err(i), &mut w[i * n..(i + 1) * n]);
            }
            let mut rem = vec![zero; 2 * m];
            for (a, p) in self.law.agents.iter().enumerate() {
                let hh = &holds_h[a];
                let (cv, cq) = second_order(p.mass, p.damping, h);
                for k in a * n..(a + 1) * n {
                    rem[k] = cq * w[k];
                    rem[m + k] = cv * w[k];
                    let q2 = q[k] + (hh.phi_q * v[k] + hh.b_q * u[k] + cq * w[k]);
                    let v2 = hh.phi_v * v[k] + hh.b_v * u[k] + cv * w[k];
                    let (qi, vi) = (q1[k].intersection(q2), v1[k].intersection(v2));
                    // Both are enclosures of the same point: an empty intersection would be a
                    // bug in one of them, never a reason to report something.
                    if !qi.is_empty() && !vi.is_empty() {
                        q1[k] = qi;
                        v1[k] = vi;
                    }
                }
            }
            remainder = Some(rem);
        }
        Some(Step {
            q: q1,
            v: v1,
            holds: holds_h,
            remainder,
        })
    }

    /// The truncated Taylor map T(x) = (q + phi_q v + b_q u(x), phi_v v + b_v u(x)) at the point
    /// x^ (enclosed: rounding only), plus the remainder box.
    fn taylor_at(&self, xhat: &[f64], st: &Step) -> Vec<Interval> {
        let (n, m) = (self.n, self.na * self.n);
        let q: Vec<Interval> = xhat[..m].iter().map(|&x| point(x)).collect();
        let v: Vec<Interval> = xhat[m..].iter().map(|&x| point(x)).collect();
        let mut u = vec![const_interval!(0.0, 0.0); m];
        self.inputs(&q, &v, &mut u);
        let rem = st.remainder.as_ref().expect("a smooth step");
        let mut z = vec![const_interval!(0.0, 0.0); 2 * m];
        for (a, hh) in st.holds.iter().enumerate() {
            for k in a * n..(a + 1) * n {
                z[k] = q[k] + (hh.phi_q * v[k] + hh.b_q * u[k]) + rem[k];
                z[m + k] = hh.phi_v * v[k] + hh.b_v * u[k] + rem[m + k];
            }
        }
        z
    }

    /// The interval Jacobian of T over the box (q, v), row-major 2m x 2m (state order: every q,
    /// then every q_dot).
    fn taylor_jacobian(&self, q: &[Interval], v: &[Interval], st: &Step) -> Vec<Interval> {
        let (n, na) = (self.n, self.na);
        let m = na * n;
        let d = 2 * m;
        let zero = const_interval!(0.0, 0.0);
        let one = const_interval!(1.0, 1.0);
        let mut jac = vec![zero; d * d];
        let (mut tq, mut tv) = (vec![zero; m], vec![zero; m]);
        let mut du = vec![zero; m];
        for c in 0..d {
            tq.iter_mut().for_each(|x| *x = zero);
            tv.iter_mut().for_each(|x| *x = zero);
            if c < m {
                tq[c] = one;
            } else {
                tv[c - m] = one;
            }
            for i in 0..na {
                self.law.input_derivative(
                    i,
                    q,
                    v,
                    &tq,
                    &tv,
                    &self.err(i),
                    &mut du[i * n..(i + 1) * n],
                );
            }
            for (a, hh) in st.holds.iter().enumerate() {
                for k in a * n..(a + 1) * n {
                    // q row: e_q + phi_q e_v + b_q du; v row: phi_v e_v + b_v du.
                    let mut jq = hh.b_q * du[k];
                    let mut jv = hh.b_v * du[k];
                    if c == k {
                        jq += one;
                    }
                    if c == m + k {
                        jq += hh.phi_q;
                        jv += hh.phi_v;
                    }
                    jac[k * d + c] = jq;
                    jac[(m + k) * d + c] = jv;
                }
            }
        }
        jac
    }
}

/// What one validated step gives: the box at its end, the hold's coefficients over its length
/// and, where no input can jump, the Taylor form's remainder box (q rows, then q_dot rows).
struct Step {
    q: Vec<Interval>,
    v: Vec<Interval>,
    holds: Vec<Hold>,
    remainder: Option<Vec<Interval>>,
}

impl Stepper<'_> {
    /// Advance the Lohner representation over the step `st` from the box (q, v) (None: start
    /// again from the step's box).
    fn lohner(&self, affine: &Affine, q: &[Interval], v: &[Interval], st: &Step) -> Option<Affine> {
        st.remainder.as_ref()?;
        // The mean-value form needs the segment from x^ to every start in the box: x^ must lie
        // in the box (q, v) over which the Jacobian and the no-jump test hold.
        let m = q.len();
        let inside = affine.xhat.iter().enumerate().all(|(c, &x)| {
            let b = if c < m { q[c] } else { v[c - m] };
            b.contains(x)
        });
        if !inside {
            return None;
        }
        let z = self.taylor_at(&affine.xhat, st);
        let jac = self.taylor_jacobian(q, v, st);
        affine.advance(&z, &jac)
    }
}

/// c_v = int_0^h e^{-a(h-s)} s / m ds and c_q = int_0^h c_v(sigma) d sigma, over the step
/// lengths h.
fn second_order(mass: f64, damping: f64, h: Interval) -> (Interval, Interval) {
    let (m, hh) = (pt(mass), h);
    if damping == 0.0 {
        return (hh.sqr() / (pt(2.0) * m), hh.powi(3) / (pt(6.0) * m));
    }
    let hold = Hold::new(mass, damping, hh);
    let a = pt(damping) / m;
    let x = a * hh;
    // c_q = (x^2/2 - x_m) / (m a^3), x_m = b_q rho a = b_q m a^2.
    let x_m = hold.b_q * m * a.sqr();
    let cq = if x.sup() < 0.5 {
        // x^2/2 - x_m = sum_{k>=3} -(-x)^k/k!: x^3/6 - x^4/24 + ..., alternating, decreasing.
        let lo = x.powi(3) / pt(6.0) - x.powi(4) / pt(24.0);
        let hi = x.powi(3) / pt(6.0);
        Interval::try_from((lo.inf(), hi.sup())).unwrap_or(Interval::ENTIRE) / (m * a.powi(3))
    } else {
        (x.sqr() / pt(2.0) - x_m) / (m * a.powi(3))
    };
    (hold.b_q, cq)
}

fn apply_all(
    holds: &[Hold],
    n: usize,
    q: &[Interval],
    v: &[Interval],
    u: &[Interval],
    q_out: &mut [Interval],
    v_out: &mut [Interval],
) {
    for (a, h) in holds.iter().enumerate() {
        let r = a * n..(a + 1) * n;
        let (qo, vo) = (&mut q_out[r.clone()], &mut v_out[r.clone()]);
        h.apply(&q[r.clone()], &v[r.clone()], &u[r], qo, vo);
    }
}

/// Widen a box by 10% of its width plus a little, so the Picard image can fall in its interior.
fn inflate(b: &mut [Interval]) {
    for x in b.iter_mut() {
        let e = 0.1 * x.wid() + 1e-15 * (1.0 + x.mag());
        *x = Interval::try_from((x.inf() - e, x.sup() + e)).unwrap_or(Interval::ENTIRE);
    }
}

/// V (14) over the state enclosure: the avoidance terms of the pairs within R, the objective
/// terms, the kinetic terms over mu_bar.
fn lyapunov(law: &IntervalLaw, q: &[Interval], v: &[Interval]) -> Interval {
    let (n, na) = (law.n, law.na);
    let av = AvoidanceParams {
        n,
        rho_min: const_interval!(0.0, 0.0),
        h: law.h,
        r_delta: law.r_delta,
    };
    let mut total = const_interval!(0.0, 0.0);
    let mut z = vec![const_interval!(0.0, 0.0); n];
    for i in 0..na {
        for j in i + 1..na {
            sub(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n], &mut z);
            let d = norm(&z);
            let member = Tri::le(d, law.big_r);
            if member == Tri::No {
                continue;
            }
            let va = av.value_radial(d);
            total += if member == Tri::Yes {
                va
            } else {
                super::ivec::hull_zero(va)
            };
        }
    }
    for (i, a) in law.agents.iter().enumerate() {
        let mut e2 = const_interval!(0.0, 0.0);
        for k in 0..n {
            e2 += (q[i * n + k] - pt(a.target[k])).sqr();
        }
        let x = e2.sqrt() / pt(a.objective.sigma);
        total += pt(a.objective.alpha) * a.objective.value_over_alpha(x);
        let mut s2 = const_interval!(0.0, 0.0);
        for k in 0..n {
            s2 += v[i * n + k].sqr();
        }
        total += pt(0.5) * pt(a.mass) * s2 / a.mu_bar;
    }
    total
}

pub(super) fn replay(
    sys: &System,
    claim: &Violation,
    frames: &[OwnedFrame],
    summary: &Summary,
    opts: &Options,
) -> Replay {
    let law = IntervalLaw::new(sys);
    let (n, na, ts) = (sys.n(), sys.n_agents(), sys.step());
    let h0 = opts.step.unwrap_or(ts / 10.0);
    let mut out = Replay::new(opts.record);
    out.method = format!(
        "validated integration of the Filippov system (a-priori enclosure by interval Picard \
         iteration, second-order Taylor form of the input, Lohner's QR method), steps of at \
         most {h0} s"
    );
    let mut errs = Errors::new(sys, frames);
    let (mut q, mut v) = super::initial_state(sys);
    // The times to stop at: t* for a pair or input claim; t1 and t2 of V's largest rise.
    let lyap = claim.kind == ViolationKind::LyapunovIncrease;
    let (t1, t2) = if lyap {
        (
            summary.lyapunov.max_increase_from,
            summary.lyapunov.max_increase_to,
        )
    } else {
        (claim.time, claim.time)
    };
    let t_end = t2;
    let mut v1: Option<Interval> = None;
    let mut stepper = Stepper {
        law: &law,
        n,
        na,
        d: vec![None; na * na],
        first_order: 0,
        resets: 0,
    };
    let finish = |mut out: Replay, st: &Stepper, errs: Errors| {
        out.method.push_str(&format!(
            "; {} of the steps kept the first-order enclosure (an input could jump); {}",
            st.first_order,
            if 2 * st.n * st.na <= LOHNER_MAX_DIMENSION {
                format!(
                    "Lohner's QR method, restarted from the box after {} steps",
                    st.resets
                )
            } else {
                format!("a box (the state dimension is above {LOHNER_MAX_DIMENSION})")
            }
        ));
        out.finish(errs.check)
    };
    // Time: `t` is an f64 number that is the exact current time, except at a sample instant,
    // where the exact time is k T_s (the real product) and `t_exact` encloses it. Every step's
    // length is enclosed as the difference of the two exact times.
    let m = na * n;
    let mut affine = Affine::from_box(&[q.clone(), v.clone()].concat());
    let mut k: u64 = 0;
    let mut t = 0.0f64;
    let mut t_exact = point(0.0);
    let mut t1_exact = point(0.0);
    if lyap && t1 <= 0.0 {
        v1 = Some(lyapunov(&law, &q, &v));
    }
    // At t = 0 (a claim at the initial state).
    if t_end <= 0.0 {
        decide_at(&law, claim, &q, &v, point(0.0), &mut out);
        return finish(out, &stepper, errs);
    }
    loop {
        // Sample k: the errors held over [t_k, t_{k+1}).
        if let Err(e) = errs.begin(k, &q) {
            out.reason = e;
            return finish(out, &stepper, errs);
        }
        for i in 0..na {
            for j in 0..na {
                stepper.d[i * na + j] = (i != j).then(|| errs.error(k, i, j, &q));
            }
        }
        let end_exact = pt((k + 1) as f64) * pt(ts);
        let t_next = (k + 1) as f64 * ts;
        let mut h = h0;
        loop {
            // The next stop: a target time inside the period, or the period's end.
            let mut stop = None;
            for target in [t1, t2] {
                if target > t && target < t_next && stop.is_none_or(|s| target < s) {
                    stop = Some(target);
                }
            }
            // A target at the period's end (an f64 sample time) is taken at the exact sample
            // instant (k + 1) T_s, which `end_exact` encloses.
            let at_end = t1 == t_next || t2 == t_next;
            let (to, to_exact, lands) = match stop {
                Some(s) if s - t <= h => (s, point(s), true),
                Some(_) => (t + h, point(t + h), false),
                None if t_next - t <= h * 1.000001 => (t_next, end_exact, at_end),
                None => (t + h, point(t + h), false),
            };
            if crate::interrupt::requested() {
                out.reason = format!("interrupted at t = {t} s (crate::interrupt)");
                return finish(out, &stepper, errs);
            }
            let tau = to_exact - t_exact;
            if !(tau.inf() > 0.0) {
                out.reason = format!("a step of length {tau:?} at t = {t} s");
                return finish(out, &stepper, errs);
            }
            match stepper.step(&q, &v, tau) {
                Some(st) => {
                    let next = if 2 * m <= LOHNER_MAX_DIMENSION {
                        stepper.lohner(&affine, &q, &v, &st)
                    } else {
                        None
                    };
                    let (mut qn, mut vn) = (st.q, st.v);
                    match next {
                        Some(a) => {
                            // Both enclose the state: keep the tighter, componentwise.
                            let b = a.to_box();
                            for k in 0..m {
                                let (x, y) =
                                    (qn[k].intersection(b[k]), vn[k].intersection(b[m + k]));
                                if !x.is_empty() && !y.is_empty() {
                                    qn[k] = x;
                                    vn[k] = y;
                                }
                            }
                            affine = a;
                        }
                        None if 2 * m <= LOHNER_MAX_DIMENSION => {
                            stepper.resets += 1;
                            affine = Affine::from_box(&[qn.clone(), vn.clone()].concat());
                        }
                        None => {}
                    }
                    q = qn;
                    v = vn;
                    t = to;
                    t_exact = to_exact;
                    out.steps += 1;
                    h = (h * 1.5).min(h0);
                }
                None => {
                    h /= 2.0;
                    if h < h0 / 2f64.powi(MAX_HALVINGS as i32) {
                        out.reason =
                            format!("no a-priori enclosure for a step of {h:.1e} s at t = {t} s");
                        out.widened_at = Some(t);
                        return finish(out, &stepper, errs);
                    }
                    continue;
                }
            }
            let w = max_width(&q).max(max_width(&v));
            out.max_width = w;
            if let Some(rec) = out.trajectory.as_mut() {
                rec.push(Enclosure::of(t_exact, &q, &v));
            }
            if !(w <= opts.max_width) {
                out.reason = format!(
                    "the enclosure grew to width {w:.3e} at t = {t} s, above the limit {:.1e}",
                    opts.max_width
                );
                out.widened_at = Some(t);
                return finish(out, &stepper, errs);
            }
            if lands && t == t1 && v1.is_none() {
                v1 = Some(lyapunov(&law, &q, &v));
                t1_exact = t_exact;
            }
            if lands && t == t_end {
                if lyap {
                    let Some(a) = v1 else {
                        out.reason = format!("the replay did not stop at t1 = {t1} s");
                        return finish(out, &stepper, errs);
                    };
                    let b = lyapunov(&law, &q, &v);
                    out.decide_above(
                        b - a,
                        const_interval!(0.0, 0.0),
                        t1_exact.convex_hull(t_exact),
                    );
                    if out.verdict == Verdict::Refuted {
                        out.reason =
                            format!("V (14) does not rise from t1 = {t1} s to t2 = {t2} s");
                    }
                } else {
                    decide_at(&law, claim, &q, &v, t_exact, &mut out);
                    // A claim at an f64 sample time was decided at the exact instant k T_s, up
                    // to an ulp away: a proof there stands, a refutation does not speak of t*.
                    if out.verdict == Verdict::Refuted && to == t_next && claim.time != 0.0 {
                        out.verdict = Verdict::Undecided;
                        out.reason = format!(
                            "{} at the sample instant nearest the claimed time, not at it",
                            out.reason
                        );
                    }
                }
                return finish(out, &stepper, errs);
            }
            if to == t_next {
                break;
            }
        }
        k += 1;
        if let Some(f) = frames.get(k as usize) {
            if out.diverged.is_none() {
                out.diverged = Divergence::find(&q, &v, f, n).map(|mut d| {
                    d.sample = k;
                    d
                });
            }
        }
        if k > sys.steps() {
            out.reason = "the claimed time lies after the horizon".into();
            return finish(out, &stepper, errs);
        }
    }
}

/// A pair's distance (or an agent's input ratio) at the enclosure of one instant.
fn decide_at(
    law: &IntervalLaw,
    claim: &Violation,
    q: &[Interval],
    v: &[Interval],
    at: Interval,
    out: &mut Replay,
) {
    let n = law.n;
    let _ = v;
    if let Some([i, j]) = claim.pair {
        let mut z = vec![const_interval!(0.0, 0.0); n];
        sub(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n], &mut z);
        let d = norm(&z);
        out.enclosure = Some(d);
        out.at = Some(at);
        let thr = point(claim.threshold);
        out.verdict = if d.is_empty() {
            out.reason = "an empty enclosure (a bug: never a verdict)".into();
            Verdict::Undecided
        } else if d.sup() < thr.inf() {
            Verdict::Proved
        } else if d.inf() > thr.sup() {
            out.reason = format!(
                "the pair's distance is above {} at t = {} s",
                claim.threshold,
                at.inf()
            );
            Verdict::Refuted
        } else {
            out.reason = "the distance's enclosure straddles the threshold".into();
            Verdict::Undecided
        };
    } else {
        out.reason = "the continuous replay decides distances and V (14)".into();
    }
}
