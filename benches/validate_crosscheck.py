#!/usr/bin/env python3
"""Cross-check `cavoid validate` against an independent high-precision reference.

`cavoid validate FILE --json --enclosures` replays a saved counterexample in interval arithmetic
and reports an enclosure [lo, hi] of every position q and velocity q_dot at each time of the
replay (`validation.trajectory`), and an enclosure of the decided distance at the times
`validation.at` (`validation.enclosure`). This script recomputes the same closed loop with
mpmath at 50 significant digits, without any code of cavoid, and checks that the reference
value lies inside every reported enclosure (both ends inclusive).

Usage::

    python3 benches/validate_crosscheck.py [--cavoid PATH] [--dps D] CORPUS_JSON...

The default binary is ``target/release/cavoid`` relative to the repository root (the parent of
this file's directory). The exit code is 0 when every case passes, 1 when some case fails, 2 on
bad input (a file this reference does not cover, or cavoid failing).

The closed loop (equations (2)-(6), (16), (17) of the paper; parameters are the scenario's f64
numbers, taken as exact):

* objective control (3): ``u^o_i = -mu_bar_i grad V^o_i(q_i)``, with
  ``grad V^o(q) = g(x) (q - q^d)/|q - q^d|``, ``x = |q - q^d|/sigma``,
  ``g(x) = (alpha delta / sigma) (1 - sech x)^(delta - 1) sech x tanh x``;
* avoidance control (4) without the theta term (the cases covered have every gamma_i = 0 and no
  sensing error): ``-mu_bar_i sum_j s(|z_ij|) z_ij`` with ``z_ij = q_i - q_j`` and
  ``s(d) = 0`` for ``d >= R_Delta``, ``-1/d`` for ``d < h``,
  ``(1 - R_Delta/d)/(R_Delta - h)`` otherwise (6); ``R_Delta = R - Delta`` as the simulator
  rounds it (down);
* point mass (16): ``m_i q_i'' = u_i - rho_i q_i'``.

Two loops, as `simulation.mode` says:

* **sampled**: u is computed at ``t_k = k T`` from the state at t_k and held over
  ``[t_k, t_{k+1}]``; the hold is the exact closed form of (16)
  (``v(tau) = e^{-a tau} v + (1 - e^{-a tau}) u / rho``, ``a = rho/m``, and its integral), so
  the reference has no truncation error. Its own error is estimated by recomputing with more
  digits.
* **continuous**: u is evaluated along the trajectory. The right-hand side is continuous but
  only piecewise smooth: it has kinks where a pair's distance crosses h or R_Delta. The
  reference integrates each smooth piece with Gragg-Bulirsch-Stoer extrapolation (modified
  midpoint rule, Neville extrapolation in the squared step, up to order 2 * 16), with every
  pair's branch of (6) held fixed over a step (the branch's formula, analytically continued).
  A crossing is detected from the pair's distance and its rate at both ends of a step (the
  branch at the end, or a root of the cubic Hermite interpolant, which also catches a pair
  that leaves and re-enters a branch within one step), located by safeguarded Newton iteration
  on the step length, and the integration restarts there on the new branch. The own error is
  estimated by a second run with half the largest step and more digits.

Times: an enclosure's time interval ``[lo, hi]`` with ``lo == hi`` is that f64 number exactly;
with ``lo < hi`` it is the sample instant ``k T`` (exact real product) that it encloses.

Per case the script prints the number of times and components checked, the smallest margin
(the reference's distance to the nearest end of an enclosure, relative to the enclosure's
width; 0.5 means at the centre, 0 on an end, negative outside), where it is attained, the
reference's estimated own error, and PASS or FAIL. A case also fails if the estimated error is
not smaller than the reference's absolute distance to the nearest enclosure end somewhere (the
check would then not be conclusive).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time
from fractions import Fraction

import mpmath
from mpmath import mp, mpf

# ---------------------------------------------------------------------------------------------
# The scenario, as the reference uses it
# ---------------------------------------------------------------------------------------------


class Unsupported(Exception):
    """The corpus entry lies outside what this reference covers."""


def next_down(x):
    """The next f64 below x (x finite, positive)."""
    return math.nextafter(x, -math.inf)


def r_delta_f64(big_r, delta):
    """R - Delta as the simulator computes it: the f64 difference, rounded down when it is
    above the real difference (so that R_Delta never exceeds the real R - Delta)."""
    s = big_r - delta
    e = (-delta) - (s - big_r)
    return next_down(s) if e < 0.0 else s


class Model:
    """The closed loop's parameters as exact numbers (mpf of the scenario's f64 values)."""

    def __init__(self, scenario):
        self.check_covered(scenario)
        sc = scenario
        self.n = int(sc["dimension"])
        self.na = len(sc["agents"])
        self.mode = sc["simulation"]["mode"]
        self.step_f64 = float(sc["simulation"]["step"])
        big_r = float(sc["detection_radius"])
        self.big_r_f64 = big_r
        self.h_f64 = float(sc["h"])
        self.r_delta_f64 = r_delta_f64(big_r, float(sc["sensing_error_bound"]))
        self.agents = sc["agents"]

    @staticmethod
    def check_covered(sc):
        """Raise Unsupported unless the entry is the paper's law on point masses, with no
        sensing error and every gamma_i = 0 (so theta (4) vanishes)."""
        ctl = sc.get("controller")
        if ctl not in (None, {}) and ctl.get("law", "paper") != "paper":
            raise Unsupported(f"controller {ctl!r} is not the paper's law")
        sens = sc.get("sensing", {"model": "none"})
        if sens.get("model") != "none":
            raise Unsupported(f"sensing model {sens.get('model')!r} (only 'none' is covered)")
        eps = float(sc.get("epsilon", 0.0))
        for i, a in enumerate(sc["agents"]):
            dyn = a["dynamics"]
            if dyn.get("model") != "point_mass":
                raise Unsupported(f"agent {i}: dynamics {dyn.get('model')!r} (only point_mass)")
            if "mu_bar" not in a:
                raise Unsupported(f"agent {i}: mu_bar is derived, not stated")
            gamma = a.get("gamma")
            if gamma is None:
                gamma = eps * float(a["mu_bar"])  # the simulator's derived gamma
            if float(gamma) != 0.0:
                raise Unsupported(f"agent {i}: gamma = {gamma} (only gamma = 0 is covered)")
            if not isinstance(a["initial_velocity"], list):
                raise Unsupported(f"agent {i}: initial_velocity is a rule, not a vector")
        mode = sc["simulation"]["mode"]
        if mode not in ("sampled", "continuous"):
            raise Unsupported(f"simulation.mode {mode!r}")

    def at_precision(self):
        """The parameters as mpf at the current mp precision (exact: f64 values)."""
        P = {}
        P["h"] = mpf(self.h_f64)
        P["rd"] = mpf(self.r_delta_f64)
        P["inv_band"] = 1 / (P["rd"] - P["h"])
        ags = []
        for a in self.agents:
            o = a["objective"]
            delta = float(o["delta"])
            dm1 = delta - 1.0
            ags.append(
                {
                    "m": mpf(float(a["dynamics"]["mass"])),
                    "rho": mpf(float(a["dynamics"]["damping"])),
                    "mu_bar": mpf(float(a["mu_bar"])),
                    "coef": mpf(float(o["alpha"])) * mpf(delta) / mpf(float(o["sigma"])),
                    "sigma": mpf(float(o["sigma"])),
                    "dm1": int(dm1) if dm1 == int(dm1) else mpf(dm1),
                    "target": [mpf(float(x)) for x in o["target"]],
                }
            )
        P["agents"] = ags
        q0 = [mpf(float(x)) for a in self.agents for x in a["initial_position"]]
        v0 = [mpf(float(x)) for a in self.agents for x in a["initial_velocity"]]
        return P, q0, v0


# ---------------------------------------------------------------------------------------------
# The law (2)-(6) with (17)
# ---------------------------------------------------------------------------------------------

INNER, BAND, OUTER = 0, 1, 2


def branch_of(d, P):
    """The piece of (6) at distance d: INNER (d < h), BAND (h <= d < R_Delta), OUTER."""
    if d >= P["rd"]:
        return OUTER
    if d < P["h"]:
        return INNER
    return BAND


def objective_gradient(ag, qi, n):
    """grad V^o (17) at q_i (0 at the target)."""
    e = [qi[k] - ag["target"][k] for k in range(n)]
    r2 = e[0] * e[0]
    for c in e[1:]:
        r2 += c * c
    r = mp.sqrt(r2)
    if r == 0:
        return [mpf(0)] * n
    x = r / ag["sigma"]
    E = mp.exp(-x)
    E2 = E * E
    den = 1 + E2
    one_m_sech = (1 - E) ** 2 / den
    sech = 2 * E / den
    tanh = (1 - E2) / den
    g = ag["coef"] * one_m_sech ** ag["dm1"] * sech * tanh
    s = g / r
    return [s * c for c in e]


def inputs(P, q, n, na, branches=None):
    """Every agent's input (2) at positions q (agent-major). With `branches` (a dict
    (i, j) -> piece for i < j), each pair's gradient (6) uses that piece's formula; without,
    the piece of the pair's actual distance."""
    u = [mpf(0)] * (na * n)
    acc = [[mpf(0)] * n for _ in range(na)]  # sum_j s z_ij, per agent
    h, rd, inv_band = P["h"], P["rd"], P["inv_band"]
    for i in range(na):
        for j in range(i + 1, na):
            b = None if branches is None else branches[(i, j)]
            if b == OUTER:
                continue
            z = [q[i * n + k] - q[j * n + k] for k in range(n)]
            d2 = z[0] * z[0]
            for c in z[1:]:
                d2 += c * c
            d = mp.sqrt(d2)
            if b is None:
                b = branch_of(d, P)
                if b == OUTER or d == 0:
                    continue
            s = -1 / d if b == INNER else (1 - rd / d) * inv_band
            for k in range(n):
                acc[i][k] += s * z[k]
                acc[j][k] -= s * z[k]
    for i, ag in enumerate(P["agents"]):
        g = objective_gradient(ag, q[i * n : (i + 1) * n], n)
        for k in range(n):
            u[i * n + k] = -ag["mu_bar"] * (g[k] + acc[i][k])
    return u


# ---------------------------------------------------------------------------------------------
# Sampled loop: exact zero-order hold
# ---------------------------------------------------------------------------------------------


def hold(ag, q, v, u, tau):
    """The exact solution of m q'' = u - rho q' with u constant, after time tau."""
    m, rho = ag["m"], ag["rho"]
    if rho == 0:
        qn = [q[k] + tau * v[k] + tau * tau / (2 * m) * u[k] for k in range(len(q))]
        vn = [v[k] + tau / m * u[k] for k in range(len(q))]
        return qn, vn
    a = rho / m
    one_m_e = -mp.expm1(-a * tau)  # 1 - e^{-a tau}
    phi_v = 1 - one_m_e
    b_v = one_m_e / rho
    phi_q = one_m_e / a
    b_q = (tau - one_m_e / a) / rho
    qn = [q[k] + phi_q * v[k] + b_q * u[k] for k in range(len(q))]
    vn = [phi_v * v[k] + b_v * u[k] for k in range(len(q))]
    return qn, vn


def hold_all(P, n, q, v, u, tau):
    qn, vn = [], []
    for i, ag in enumerate(P["agents"]):
        r = slice(i * n, (i + 1) * n)
        a, b = hold(ag, q[r], v[r], u[r], tau)
        qn += a
        vn += b
    return qn, vn


def sampled_reference(model, times, at_time, pair):
    """States at the exact times `times` (Fractions, each k T) and the pair's distance at
    `at_time` (a Fraction) of the sampled loop."""
    P, q, v = model.at_precision()
    n, na = model.n, model.na
    T = Fraction(model.step_f64)
    ks = []
    for t in times:
        k = t / T
        if k.denominator != 1:
            raise Unsupported(f"sampled-loop time {float(t)} is not a sample instant k T")
        ks.append(int(k))
    k_at = None
    if at_time is not None:
        # The period containing the decided time (its end for a time at a sample instant).
        k_at = math.ceil(at_time / T) - 1 if at_time > 0 else 0
    k_max = max(ks + ([k_at + 1] if k_at is not None else []))
    states = {0: (q, v)}
    dist = rate = None
    Tm = mpf(model.step_f64)
    for k in range(k_max):
        u = inputs(P, q, n, na)
        if k == k_at and pair is not None:
            tau = to_mpf(at_time - k * T)  # a dyadic rational: exact at this precision
            qa, va = hold_all(P, n, q, v, u, tau)
            i, j = pair
            z = [qa[i * n + c] - qa[j * n + c] for c in range(n)]
            w = [va[i * n + c] - va[j * n + c] for c in range(n)]
            dist = mp.sqrt(mp.fsum(c * c for c in z))
            rate = mp.fsum(a * b for a, b in zip(z, w)) / dist
        q, v = hold_all(P, n, q, v, u, Tm)
        states[k + 1] = (q, v)
    info = {"crossings": 0, "gbs_error": mpf(0), "distance_rate": rate if dist else mpf(0)}
    return [states[k] for k in ks], dist, info


def to_mpf(fr):
    """A Fraction as an mpf at the current precision."""
    return mpf(fr.numerator) / mpf(fr.denominator)


# ---------------------------------------------------------------------------------------------
# Continuous loop: Gragg-Bulirsch-Stoer on each smooth piece
# ---------------------------------------------------------------------------------------------

GBS_LEVELS = 16


class Continuous:
    """The continuous closed loop y' = f(y), y = (q, q_dot), integrated piece by piece."""

    def __init__(self, model, max_step):
        self.model = model
        self.P, q0, v0 = model.at_precision()
        self.n, self.na = model.n, model.na
        self.M = self.n * self.na
        self.y = q0 + v0
        self.max_step = max_step
        self.tol = mpf(10) ** (-(mp.dps - 8))
        self.branches = {}
        for i in range(self.na):
            for j in range(i + 1, self.na):
                self.branches[(i, j)] = branch_of(self.pair_distance(self.y, i, j), self.P)
        self.crossings = []  # (time, pair, from, to)
        self.gbs_error = mpf(0)
        self.evals = 0

    def pair_distance(self, y, i, j):
        n = self.n
        return mp.sqrt(mp.fsum((y[i * n + c] - y[j * n + c]) ** 2 for c in range(n)))

    def pair_distance_rate(self, y, i, j):
        n, M = self.n, self.M
        z = [y[i * n + c] - y[j * n + c] for c in range(n)]
        w = [y[M + i * n + c] - y[M + j * n + c] for c in range(n)]
        d = mp.sqrt(mp.fsum(c * c for c in z))
        return d, mp.fsum(z[c] * w[c] for c in range(n)) / d

    def f(self, y, branches):
        self.evals += 1
        n, M = self.n, self.M
        q, v = y[:M], y[M:]
        u = inputs(self.P, q, n, self.na, branches)
        acc = []
        for i, ag in enumerate(self.P["agents"]):
            for k in range(n):
                acc.append((u[i * n + k] - ag["rho"] * v[i * n + k]) / ag["m"])
        return v + acc

    def midpoint(self, y, f0, H, steps, branches):
        """Gragg's modified midpoint rule with `steps` substeps over H."""
        hh = H / steps
        z0 = y
        z1 = [a + hh * b for a, b in zip(y, f0)]
        for _ in range(steps - 1):
            fz = self.f(z1, branches)
            z0, z1 = z1, [a + 2 * hh * b for a, b in zip(z0, fz)]
        fz = self.f(z1, branches)
        return [(a + b + hh * c) / 2 for a, b, c in zip(z1, z0, fz)]

    def gbs(self, y, H, branches):
        """One extrapolated step of length H with the branches fixed: (y(H), error estimate),
        or None if the extrapolation did not converge."""
        f0 = self.f(y, branches)
        scale = max(mpf(1), max(abs(c) for c in y))
        table = []
        ns = []
        for lvl in range(GBS_LEVELS):
            nj = 2 * (lvl + 1)
            ns.append(nj)
            row = [self.midpoint(y, f0, H, nj, branches)]
            for k in range(1, lvl + 1):
                ratio = mpf(nj) / ns[lvl - k]
                fac = 1 / (ratio * ratio - 1)
                prev, up = row[k - 1], table[lvl - 1][k - 1]
                row.append([a + (a - b) * fac for a, b in zip(prev, up)])
            table.append(row)
            if lvl >= 2:
                err = max(abs(a - b) for a, b in zip(row[-1], row[-2]))
                if err <= self.tol * scale:
                    return row[-1], err
        return None

    def step_fixed(self, y, H, branches, depth=0):
        """y(H) with the branches fixed, splitting H until GBS converges."""
        r = self.gbs(y, H, branches)
        if r is not None:
            self.gbs_error += r[1]
            return r[0]
        if depth > 12:
            raise RuntimeError("GBS does not converge")
        y1 = self.step_fixed(y, H / 2, branches, depth + 1)
        return self.step_fixed(y1, H / 2, branches, depth + 1)

    @staticmethod
    def hermite_leaves(d0, r0, d1, r1, H, level, above):
        """Does the cubic Hermite interpolant of the distance (values d, rates r at both ends of
        a step of length H) reach the other side of `level` than `above` says inside the step?
        (The branch's side, not the start value's: a step that starts on a crossing may start
        a rounding off the level on either side.) A detector only, so evaluated in f64: with
        p(s) = d0 + (d1 - d0) h01(s) + H (r0 h10(s) + r1 h11(s)), 0 <= h01 <= 1 and
        |h10|, |h11| <= 4/27 on [0, 1], p stays on one side when both ends are farther from
        the level than (4/27) H (|r0| + |r1|)."""
        e0, e1 = d0 - level, d1 - level
        bound = mpf(4) / 27 * H * (abs(r0) + abs(r1))
        if (e0 > 0) == (e1 > 0) and min(abs(e0), abs(e1)) > bound:
            return False
        e0, e1, hr0, hr1 = float(e0), float(e1), float(H * r0), float(H * r1)
        for m in range(1, 64):
            s = m / 64
            h10 = s**3 - 2 * s**2 + s
            h01 = -2 * s**3 + 3 * s**2
            h11 = s**3 - s**2
            x = e0 + (e1 - e0) * h01 + hr0 * h10 + hr1 * h11
            if (x >= 0) != above:
                return True
        return False

    def advance(self, t0, H, depth=0):
        """Advance self.y over [t0, t0 + H] (mpf), restarting at every branch crossing."""
        y0 = self.y
        y1 = self.step_fixed(y0, H, self.branches)
        # The earliest crossing, if any.
        suspects = []
        for (i, j), b in self.branches.items():
            d0, r0 = self.pair_distance_rate(y0, i, j)
            d1, r1 = self.pair_distance_rate(y1, i, j)
            end = branch_of(d1, self.P)
            if end != b:
                level = self.P["h"] if (b == INNER or (b == BAND and end == INNER)) else self.P["rd"]
                to = BAND if b != BAND else end
                suspects.append(((i, j), level, to))
                continue
            for level, above in ((self.P["h"], b != INNER), (self.P["rd"], b == OUTER)):
                if depth < 8 and self.hermite_leaves(d0, r0, d1, r1, H, level, above):
                    # A possible exit and re-entry within the step: look closer.
                    h2 = H / 2
                    self.advance(t0, h2, depth + 1)
                    self.advance(t0 + h2, h2, depth + 1)
                    return
        if not suspects:
            self.y = y1
            return
        best = None
        for pair, level, to in suspects:
            b = self.branches[pair]
            above = b == OUTER if level == self.P["rd"] else b != INNER
            tau = self.locate(y0, H, pair, level, above)
            if best is None or tau < best[0]:
                best = (tau, pair, to)
        tau, pair, to = best
        self.y = self.step_fixed(y0, tau, self.branches)
        self.crossings.append((t0 + tau, pair, self.branches[pair], to))
        self.branches = dict(self.branches)
        self.branches[pair] = to
        rest = H - tau
        if rest > 0:
            self.advance(t0 + tau, rest, depth)

    def locate(self, y0, H, pair, level, above):
        """The step length tau in (0, H) at which the pair's distance reaches `level` from the
        side `above` says (the branches of the step's start held fixed): safeguarded Newton
        on tau."""
        i, j = pair
        lo, hi = mpf(0), H
        sign0 = above
        tau = H / 2
        for _ in range(200):
            y = self.step_fixed(y0, tau, self.branches)
            d, r = self.pair_distance_rate(y, i, j)
            g = d - level
            if (g >= 0) == sign0:
                lo = tau
            else:
                hi = tau
            new = tau - g / r if r != 0 else (lo + hi) / 2
            if not (lo < new < hi):
                new = (lo + hi) / 2
            if abs(new - tau) <= self.tol * H or hi - lo <= self.tol * H:
                return new
            tau = new
        raise RuntimeError("crossing not located")

    def run(self, times):
        """The states at the increasing exact times `times` (Fractions)."""
        out = []
        t = Fraction(0)
        for target in times:
            span = target - t
            if span < 0:
                raise ValueError("times must increase")
            pieces = max(1, math.ceil(span / self.max_step)) if span > 0 else 0
            for p in range(pieces):
                a = t + span * p / pieces
                b = t + span * (p + 1) / pieces
                self.advance(to_mpf(a), to_mpf(b) - to_mpf(a))
            t = target
            M = self.M
            out.append((self.y[:M], self.y[M:]))
        return out


def continuous_reference(model, times, at_time, pair, max_step):
    """States at the exact `times` and the pair's distance at `at_time` (continuous loop)."""
    all_times = sorted(set(times) | ({at_time} if at_time is not None else set()))
    c = Continuous(model, max_step)
    states = dict(zip(all_times, c.run(all_times)))
    dist = None
    if at_time is not None and pair is not None:
        q, _ = states[at_time]
        i, j = pair
        n = model.n
        dist = mp.sqrt(mp.fsum((q[i * n + k] - q[j * n + k]) ** 2 for k in range(n)))
    info = {"crossings": len(c.crossings), "gbs_error": c.gbs_error, "evals": c.evals,
            "crossing_list": c.crossings}
    return [states[t] for t in times], dist, info


# ---------------------------------------------------------------------------------------------
# The check
# ---------------------------------------------------------------------------------------------


def exact_time(t, step, mode):
    """The exact time an enclosure's [lo, hi] stands for (a Fraction)."""
    lo, hi = t
    T = Fraction(step)
    if lo == hi and mode == "continuous":
        return Fraction(lo)
    k = round((lo + hi) / 2 / step)
    tk = k * T
    if not (Fraction(lo) <= tk <= Fraction(hi)):
        if lo == hi:
            return Fraction(lo)
        raise ValueError(f"time interval {t} encloses no sample instant k T")
    return tk


def decided_time(val, step, mode):
    """The time at which to evaluate the decided distance, and how far the time the enclosure
    speaks about may lie from it (a Fraction each; (None, 0) without `at`).

    Continuous loop: `at` is an exact time (an f64 number, or a sample instant k T). Sampled
    loop: the claimed time when `at` contains it (the replay decides at t_k + (t* - t_k)
    there); otherwise `at` is t_k + tau for a time tau of the period, rounded outward, and the
    midpoint of `at` stands for it, with half the width of `at` as the time's uncertainty (the
    check then adds |d'| times that to the reference error of the distance)."""
    at = val.get("at")
    if at is None:
        return None, Fraction(0)
    ct = val.get("claimed_time")
    if mode == "sampled":
        if ct is not None and at[0] <= ct <= at[1]:
            return Fraction(ct), Fraction(0)
        lo, hi = Fraction(at[0]), Fraction(at[1])
        return (lo + hi) / 2, (hi - lo) / 2
    return exact_time(at, step, mode), Fraction(0)


def margin(x, lo, hi):
    """(relative margin, absolute distance to the nearest end; negative when outside)."""
    lo, hi = mpf(lo), mpf(hi)
    a = min(x - lo, hi - x)
    w = hi - lo
    if w == 0:
        return (mpf(0) if a == 0 else mpf(-1)), a
    return a / w, a


def reference(model, times, at_time, pair, run):
    """Run the reference of the model's loop; `run` 0 is the primary run, 1 the error check."""
    if model.mode == "sampled":
        return sampled_reference(model, times, at_time, pair)
    max_step = Fraction(1, 1000) if run == 0 else Fraction(1, 2000)
    return continuous_reference(model, times, at_time, pair, max_step)


def check_case(path, validation, dps):
    """Check one case; returns a dict of results."""
    entry = json.load(open(path))
    model = Model(entry["case"]["scenario"])
    traj = validation.get("trajectory") or []
    times = [exact_time(e["t"], model.step_f64, model.mode) for e in traj]
    at_time, at_spread = decided_time(validation, model.step_f64, model.mode)
    pair = validation.get("pair")
    start = time.time()
    mp.dps = dps
    states, dist, info = reference(model, times, at_time, pair, 0)
    mp.dps = dps + 15
    states2, dist2, info2 = reference(model, times, at_time, pair, 1)
    mp.dps = dps
    err = mpf(0)
    for (q1, v1), (q2, v2) in zip(states, states2):
        for a, b in zip(q1 + v1, q2 + v2):
            err = max(err, abs(a - b))
    if dist is not None:
        err = max(err, abs(dist - dist2))
    err = max(err, info.get("gbs_error", 0))
    worst = None  # (relative margin, absolute, where)
    outside = []
    widths = []
    checked = 0
    for e, (q, v) in zip(traj, states):
        for kind, vals, encs in (("q", q, e["q"]), ("qd", v, e["qd"])):
            for c, (x, (lo, hi)) in enumerate(zip(vals, encs)):
                checked += 1
                widths.append(hi - lo)
                rel, ab = margin(x, lo, hi)
                where = (e["t"], kind, c // model.n, c % model.n, lo, hi, x)
                if ab < 0:
                    outside.append(where)
                elif ab <= err:
                    outside.append(where + ("not conclusive: error >= distance to end",))
                if worst is None or rel < worst[0]:
                    worst = (rel, ab, where)
    dist_res = None
    if dist is not None and validation.get("enclosure") is not None:
        lo, hi = validation["enclosure"]
        rel, ab = margin(dist, lo, hi)
        d_err = err
        if at_spread:
            d_err += abs(info.get("distance_rate", 0)) * to_mpf(at_spread)
        dist_res = (rel, ab, lo, hi, dist, float(at_time), d_err)
        if ab < 0:
            outside.append(("distance", validation["at"], lo, hi, dist))
        elif ab <= d_err:
            outside.append(("distance", validation["at"], lo, hi, dist,
                            "not conclusive: error >= distance to end"))
    return {
        "file": path,
        "mode": model.mode,
        "agents": model.na,
        "times": len(traj),
        "components": checked,
        "worst": worst,
        "distance": dist_res,
        "error": err,
        "outside": outside,
        "widths": (min(widths), max(widths)) if widths else (0.0, 0.0),
        "seconds": time.time() - start,
        "info": info,
        "verdict": validation.get("verdict"),
    }


def run_cavoid(cavoid, path):
    r = subprocess.run(
        [cavoid, "validate", path, "--json", "--enclosures"],
        capture_output=True,
        text=True,
    )
    if r.returncode not in (0, 1):
        raise RuntimeError(f"{cavoid} validate {path}: exit {r.returncode}: {r.stderr.strip()}")
    out = json.loads(r.stdout)
    if "error" in out[0]:
        raise RuntimeError(f"{path}: cavoid: {out[0]['error']}")
    return out[0]["validation"]


def fmt(x, digits=3):
    return mpmath.nstr(x, digits) if isinstance(x, mpf) else f"{x:.{digits}g}"


def main(argv=None):
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cavoid", default=os.path.join(repo, "target", "release", "cavoid"),
                    help="the cavoid binary (default: target/release/cavoid of the repository)")
    ap.add_argument("--dps", type=int, default=50, help="significant digits (default 50)")
    ap.add_argument("files", nargs="+", metavar="CORPUS_JSON")
    args = ap.parse_args(argv)
    total = time.time()
    results = []
    for path in args.files:
        try:
            validation = run_cavoid(args.cavoid, path)
            res = check_case(path, validation, args.dps)
        except (Unsupported, RuntimeError, ValueError, OSError) as e:
            print(f"{path}: error: {e}", file=sys.stderr)
            return 2
        results.append(res)
        report(res)
    print()
    print("| case | loop | verdict | times | components | min margin (rel. width) | "
          "distance margin | reference error | enclosure widths | crossings | result |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    ok = True
    for r in results:
        passed = not r["outside"]
        ok &= passed
        d = r["distance"]
        print(f"| {os.path.basename(r['file'])} | {r['mode']} | {r['verdict']} | {r['times']} | "
              f"{r['components']} | {fmt(r['worst'][0]) if r['worst'] else '-'} | "
              f"{fmt(d[0]) if d else '-'} | {fmt(r['error'], 2)} | "
              f"{r['widths'][0]:.2g} .. {r['widths'][1]:.2g} | "
              f"{r['info']['crossings'] if r['mode'] == 'continuous' else '-'} | "
              f"{'PASS' if passed else 'FAIL'} |")
    print(f"\ntotal {time.time() - total:.1f} s; {'all pass' if ok else 'SOME CASE FAILS'}")
    return 0 if ok else 1


def report(r):
    """Per-case detail lines."""
    name = os.path.basename(r["file"])
    passed = not r["outside"]
    print(f"{name}: {r['mode']} loop, {r['agents']} agents, cavoid verdict {r['verdict']}")
    print(f"  checked {r['times']} times, {r['components']} components "
          f"(enclosure widths {r['widths'][0]:.3g} .. {r['widths'][1]:.3g})")
    if r["worst"]:
        rel, ab, (t, kind, a, c, lo, hi, x) = r["worst"]
        print(f"  smallest margin {fmt(rel)} of the width ({fmt(ab)} absolute) at t = {t}, "
              f"{kind}[agent {a}, comp {c}] (0-based): [{lo!r}, {hi!r}] vs {mpmath.nstr(x, 20)}")
    if r["distance"]:
        rel, ab, lo, hi, x, t, d_err = r["distance"]
        print(f"  decided distance at t = {t!r}: [{lo!r}, {hi!r}] vs reference "
              f"{mpmath.nstr(x, 20)} (margin {fmt(rel)} of the width, error {fmt(d_err, 2)})")
    info = r["info"]
    extra = ""
    if r["mode"] == "continuous":
        extra = f"; {info['crossings']} branch crossings, {info['evals']} right-hand sides"
    print(f"  reference error estimate {fmt(r['error'], 2)}{extra}; {r['seconds']:.1f} s")
    for o in r["outside"]:
        print(f"  OUTSIDE: {o}")
    print(f"  {'PASS' if passed else 'FAIL'}")


if __name__ == "__main__":
    sys.exit(main())
