"""A pure-Python/numpy model of cavoid's **sampled** closed loop (the honest baseline).

This is what a PSY-TaLiRo user would write by hand for the paper's Example A: point-mass agents
(16) under the paper's law (2)-(6) with the objective (17), the input evaluated at every sample
t_k = k T_s and held over [t_k, t_{k+1}), and the plant advanced by the exact zero-order-hold
solution of (16). It mirrors the Rust implementation line by line:

* ``src/sim/sampled.rs``: the loop (pair pass at t_k, control pass at t_k, then the hold);
* ``src/model/dynamics.rs``: ``PointMass::zoh_coefficients`` (with its series for small
  x = rho T_s / m);
* ``src/model/objective.rs``: (17) and its gradient, ``1 - sech`` through ``expm1``, the integer
  power ``powi`` (binary exponentiation) when delta - 1 is an integer;
* ``src/model/avoidance.rs``: the gradient factor s(d) of (6);
* ``src/controller/paper.rs`` and ``src/sim/control.rs``: neighbours N_i = {j : |q_i - q_j| <= R}
  (true distance), sensed relative positions z^_ij = (q_i - q_j) - d_ij, theta switched on where
  |z^_ij| <= R, theta = 0 at q_dot_i = 0 (the sampled loop holds it);
* ``src/sensing/sensor.rs``: the ``sequence`` model's knot m = min(floor(k / (period / T_s)),
  knots - 1), lists shorter than the longest padded with their last value, unlisted pairs 0;
* ``src/scenario/validate.rs``: defaults (beta estimated from (17), mu_bar = mu / (N - 1 + eps +
  beta), gamma = eps mu_bar, ``"eta_along_target"``, R_Delta = R - Delta rounded down).

Supported: ``dimension`` any n, ``point_mass`` dynamics, ``controller`` absent or
``{"law": "paper"}``, ``sensing`` ``none`` (or absent) and ``sequence``. Anything else raises
``NotImplementedError`` (the random models draw from cavoid's own generator, which this file does
not reproduce). The arithmetic follows the Rust order of operations, so with ``libm=True``
(exp/expm1 from the C library, as Rust's f64 methods call them) a run is bit-identical to
cavoid's; with numpy's own exp/expm1 (the default, the plain numpy a user would write), which
differ from the C library's in the last bit for a few percent of arguments, trajectories agree
to about 1e-11 m over Example A's 120 s.

Run as a script to simulate Example A (``cavoid scenario example-a`` prints it) or a file::

    python numpy_closed_loop.py [scenario.json] [--horizon 120] [--step 0.01]
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

__all__ = ["NumpyResult", "simulate", "load_scenario"]


@dataclass
class NumpyResult:
    """The recorded samples of one run, shaped like ``cavoid.simulate``'s result.

    :ivar t: (K,) sample times k T_s (every ``record_every``-th sample and the last one).
    :ivar q: (K, N, n) positions.
    :ivar q_dot: (K, N, n) velocities.
    :ivar u: (K, N, n) the inputs evaluated at these states (held over the next period).
    :ivar V: (K,) the Lyapunov function (14).
    :ivar distances: (K, N (N - 1) / 2) pair distances, pairs (1,2), (1,3), ..., (N-1,N).
    :ivar summary: a few figures of the run (min sampled distance and where it occurred; the
        separation verdict against r). Unlike cavoid's summary it does not search for closest
        approaches between samples.
    """

    t: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    u: np.ndarray
    V: np.ndarray
    distances: np.ndarray
    summary: dict = field(default_factory=dict)


def load_scenario(scenario: Any) -> dict:
    """A scenario as a dict: a dict as is, an object with ``to_dict()`` (``cavoid.Scenario``), a
    JSON string, or a path to a JSON file."""
    if isinstance(scenario, Mapping):
        return dict(scenario)
    if hasattr(scenario, "to_dict"):
        return scenario.to_dict()
    if isinstance(scenario, str) and scenario.lstrip().startswith("{"):
        return json.loads(scenario)
    with open(scenario, encoding="utf-8") as f:
        return json.load(f)


# ---------------------------------------------------------------------------------------------
# Scalar helpers that must match the Rust definitions exactly.


def _r_delta(big_r: float, delta: float) -> float:
    """R_Delta = R - Delta rounded down (``theory::r_delta``): never above the real R - Delta."""
    s = big_r - delta
    e = (-delta) - (s - big_r)
    return math.nextafter(s, -math.inf) if e < 0.0 else s


def _powi(base: np.ndarray, k: np.ndarray) -> np.ndarray:
    """base ** k for integer k >= 0 by binary exponentiation, as LLVM's ``powi`` (compiler-rt
    ``__powidf2``) computes it: the product differs from a correctly rounded pow in the last
    bits, so it is reproduced, not replaced by ``np.power``."""
    a = np.array(base, dtype=float, copy=True)
    k = np.array(k, dtype=np.int64, copy=True)
    r = np.ones_like(a)
    while True:
        odd = (k & 1) == 1
        r = np.where(odd, r * a, r)
        k >>= 1
        if not k.any():
            return r
        a = np.where(k != 0, a * a, a)


_LIBM_EXP = np.vectorize(math.exp, otypes=[float])
_LIBM_EXPM1 = np.vectorize(math.expm1, otypes=[float])
_LIBM_POW = np.vectorize(math.pow, otypes=[float])


def _sech_terms(x: np.ndarray, libm: bool = False):
    """(1 - sech x, sech x, tanh x) for x >= 0, as ``objective::sech_terms``: expm1 below 0.5,
    exp above. ``libm``: the C library's exp/expm1 (what Rust's f64::exp calls) instead of
    numpy's SIMD ones, which differ from them in the last bit for a few percent of arguments."""
    if libm:
        em1 = _LIBM_EXPM1(-x)
        ex = _LIBM_EXP(-x)
    else:
        em1 = np.expm1(-x)
        ex = np.exp(-x)
    small = x < 0.5
    e = np.where(small, 1.0 + em1, ex)
    one_minus_e = np.where(small, -em1, 1.0 - ex)
    e2 = e * e
    den = 1.0 + e2
    oms = one_minus_e * one_minus_e / den
    sech = 2.0 * e / den
    tanh = one_minus_e * (1.0 + e) / den
    return oms, sech, tanh


def _gradient_norm_at(x: float, alpha: float, sigma: float, delta: float) -> float:
    """|dV^o/dq| of (17) as a function of x = |q - q^d| / sigma
    (``Objective::gradient_norm_at``)."""
    if x <= 0.0:
        return 0.0
    if x < 0.5:
        em1 = math.expm1(-x)
        e, one_minus_e = 1.0 + em1, -em1
    else:
        e = math.exp(-x)
        one_minus_e = 1.0 - e
    den = 1.0 + e * e
    oms = one_minus_e * one_minus_e / den
    sech = 2.0 * e / den
    tanh = one_minus_e * (1.0 + e) / den
    dm1 = delta - 1.0
    if dm1 == math.trunc(dm1) and abs(dm1) < 1e6:
        p = float(_powi(np.array(oms), np.array(int(dm1))))
    else:
        p = oms ** dm1
    return alpha * delta / sigma * p * sech * tanh


def _beta_estimate(alpha: float, sigma: float, delta: float) -> float:
    """beta = sup |dV^o/dq| (Property 4.2) by the grid + golden-section search of
    ``Objective::beta_estimate`` (used when a scenario leaves ``beta`` out)."""
    grid = 2000
    x_max = max(50.0, 4.0 * delta)
    scale = alpha * delta / sigma
    best = (0.0, 0.0)
    for _ in range(4):
        best = (0.0, 0.0)
        for k in range(1, grid + 1):
            x = x_max * k / grid
            g = _gradient_norm_at(x, alpha, sigma, delta)
            if g > best[1]:
                best = (x, g)
        if 2.0 * scale * math.exp(-x_max) <= best[1] * 1e-18:
            break
        x_max *= 2.0
    hstep = x_max / grid
    a, b = max(best[0] - hstep, 0.0), best[0] + hstep
    phi = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - phi * (b - a), a + phi * (b - a)
    for _ in range(200):
        if (b - a) <= 1e-14 * max(b, 1.0):
            break
        if _gradient_norm_at(c, alpha, sigma, delta) > _gradient_norm_at(d, alpha, sigma, delta):
            b = d
        else:
            a = c
        c, d = b - phi * (b - a), a + phi * (b - a)
    return max(_gradient_norm_at(0.5 * (a + b), alpha, sigma, delta), best[1])


def _zoh(mass: float, rho: float, dt: float):
    """(phi_v, b_v, phi_q, b_q) of the exact hold of (16) over dt (``zoh_coefficients``):
    v' = phi_v v + b_v u, q' = q + (phi_q v + b_q u)."""
    if rho == 0.0:
        return 1.0, dt / mass, dt, dt * dt / (2.0 * mass)
    a = rho / mass
    x = a * dt
    one_m_e = -math.expm1(-x)
    if x < 1e-3:
        x_m = x * x * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0)
    else:
        x_m = x - one_m_e
    return 1.0 - one_m_e, one_m_e / rho, one_m_e / a, x_m / (rho * a)


def _sum_squares(z: np.ndarray) -> np.ndarray:
    """sum_c z[..., c]^2 accumulated component by component, as ``vecops::norm2``."""
    s = z[..., 0] * z[..., 0]
    for c in range(1, z.shape[-1]):
        s = s + z[..., c] * z[..., c]
    return s


# ---------------------------------------------------------------------------------------------
# The scenario, read into arrays.


@dataclass
class _Model:
    n: int
    na: int
    big_r: float
    r: float
    r_delta: float
    h: float
    inv_band: float
    steps: int
    dt: float
    mass: np.ndarray
    mu_bar: np.ndarray
    gamma: np.ndarray
    ad_s: np.ndarray
    alpha: np.ndarray
    sigma: np.ndarray
    integral: np.ndarray
    all_integral: bool
    pow_int: np.ndarray
    pow_real: np.ndarray
    target: np.ndarray
    q0: np.ndarray
    qd0: np.ndarray
    zoh: tuple
    # sensing: (N, N, knots, n) table and period / T_s, or None for no error
    seq_values: np.ndarray | None
    period_samples: float


def _build(d: dict, horizon: float | None, step: float | None) -> _Model:
    n = int(d["dimension"])
    agents = d["agents"]
    na = len(agents)
    if na < 2:
        raise ValueError("agents: at least 2 agents")
    ctrl = d.get("controller")
    if ctrl not in (None, {}) and ctrl.get("law", "paper") != "paper":
        raise NotImplementedError(f"controller {ctrl.get('law')!r}: only the paper's law (2)-(6)")
    big_r = float(d["detection_radius"])
    delta = float(d["sensing_error_bound"])
    h = float(d["h"])
    eps = float(d["epsilon"])
    rd = _r_delta(big_r, delta)
    sim = d["simulation"]
    horizon = float(sim["horizon"] if horizon is None else horizon)
    dt = float(sim["step"] if step is None else step)
    steps = int(round(horizon / dt))
    if abs(horizon / dt - steps) > 1e-9 + 1e-12 * steps:
        raise ValueError("simulation.horizon: a whole number of simulation.step")

    cols = {k: [] for k in ("mass", "rho", "mu_bar", "gamma", "alpha", "sigma", "odelta")}
    target, q0, qd0 = [], [], []
    for i, a in enumerate(agents):
        dyn = a["dynamics"]
        if dyn.get("model") != "point_mass":
            raise NotImplementedError(f"agents[{i}].dynamics: only point_mass (16)")
        o = a["objective"]
        alpha, sigma, od = float(o["alpha"]), float(o["sigma"]), float(o["delta"])
        beta = a.get("beta")
        beta = _beta_estimate(alpha, sigma, od) if beta is None else float(beta)
        mu = float(a["mu"])
        mu_bar = a.get("mu_bar")
        mu_bar = mu / ((na - 1.0) + eps + beta) if mu_bar is None else float(mu_bar)
        gamma = a.get("gamma")
        gamma = eps * mu_bar if gamma is None else float(gamma)
        tq = [float(x) for x in o["target"]]
        iv = a["initial_velocity"]
        if iv == "eta_along_target":
            nt = math.sqrt(sum(x * x for x in tq))
            eta = float(a["eta"])
            v0 = [0.0] * n if nt == 0.0 else [eta * x / nt for x in tq]
        elif isinstance(iv, str):
            raise ValueError(f"agents[{i}].initial_velocity: unknown rule {iv!r}")
        else:
            v0 = [float(x) for x in iv]
        for k, v in zip(cols, (dyn["mass"], dyn["damping"], mu_bar, gamma, alpha, sigma, od)):
            cols[k].append(float(v))
        target.append(tq)
        q0.append([float(x) for x in a["initial_position"]])
        qd0.append(v0)
    c = {k: np.array(v) for k, v in cols.items()}
    dm1 = c["odelta"] - 1.0
    integral = (dm1 == np.trunc(dm1)) & (np.abs(dm1) < 1e6)
    zoh = np.array([_zoh(m, rho, dt) for m, rho in zip(c["mass"], c["rho"])])

    sensing = d.get("sensing") or {"model": "none"}
    seq_values, period_samples = None, 1.0
    if sensing["model"] == "sequence":
        period = float(sensing["period"])
        if period < dt:
            raise ValueError("sensing.period: >= simulation.step")
        pairs = sensing["pairs"]
        knots = max([len(p["values"]) for p in pairs] + [1])
        seq_values = np.zeros((na, na, knots, n))
        allow = bool(sensing.get("allow_exceeding_bound", False))
        for p in pairs:
            i, j = int(p["i"]), int(p["j"])
            vals = np.array(p["values"], dtype=float).reshape(-1, n)
            if not allow and np.any(np.sqrt(_sum_squares(vals)) > delta):
                raise ValueError(f"sensing.pairs ({i}, {j}): |values| <= sensing_error_bound")
            seq_values[i, j, : len(vals)] = vals
            seq_values[i, j, len(vals):] = vals[-1]
        period_samples = period / dt
    elif sensing["model"] != "none":
        raise NotImplementedError(f"sensing {sensing['model']!r}: only none and sequence")

    return _Model(
        n=n, na=na, big_r=big_r, r=float(d["avoidance_radius"]), r_delta=rd, h=h,
        inv_band=1.0 / (rd - h), steps=steps, dt=dt, mass=c["mass"], mu_bar=c["mu_bar"],
        gamma=c["gamma"], ad_s=c["alpha"] * c["odelta"] / c["sigma"], alpha=c["alpha"],
        sigma=c["sigma"], integral=integral, all_integral=bool(integral.all()),
        pow_int=np.where(integral, dm1, 0).astype(np.int64), pow_real=dm1,
        target=np.array(target), q0=np.array(q0), qd0=np.array(qd0),
        zoh=tuple(zoh[:, k][:, None] for k in range(4)), seq_values=seq_values,
        period_samples=period_samples,
    )


# ---------------------------------------------------------------------------------------------
# The loop.


def simulate(scenario: Any, seed: int | None = None, mode: str | None = None,
             horizon: float | None = None, step: float | None = None,
             record_every: int = 1, *, libm: bool = False) -> NumpyResult:
    """Simulate the sampled closed loop of a scenario; the signature of ``cavoid.simulate``.

    :param scenario: a scenario dict (the JSON format of ``scenarios/*.json``), a
        ``cavoid.Scenario``, a JSON string or a file path.
    :param seed: ignored (the supported sensing models are deterministic); accepted so the
        function is a drop-in for ``cavoid.simulate``.
    :param mode: ``"sampled"``, or ``None`` for the scenario's ``simulation.mode`` (default
        sampled). This model is the sampled loop only: ``"continuous"`` raises
        ``NotImplementedError`` (that loop needs an adaptive integrator with the Filippov
        treatment of theta, which is cavoid's job).
    :param horizon: simulated time in seconds (default: the scenario's).
    :param step: sample period T_s in seconds (default: the scenario's).
    :param record_every: keep every k-th sample (and always the last one).
    :param libm: evaluate exp/expm1 with the C library (as cavoid does) rather than numpy. With
        it the run is bit-identical to cavoid's sampled loop (checked by
        ``tests/test_numpy_model.py``) at a few percent more time; without it the two agree to
        rounding (about 1e-11 m over Example A).
    :returns: a `NumpyResult`.
    """
    del seed
    d = load_scenario(scenario)
    if (mode or d["simulation"].get("mode", "sampled")) != "sampled":
        raise NotImplementedError(
            "the numpy model is the sampled loop only: pass mode='sampled' (the scenario says "
            f"{d['simulation'].get('mode')!r})")
    m = _build(d, horizon, step)
    n, na, steps = m.n, m.na, m.steps
    every = max(1, int(record_every))
    kept = list(range(0, steps + 1, every))
    if kept[-1] != steps:
        kept.append(steps)
    nk = len(kept)
    iu, ju = np.triu_indices(na, 1)
    out_t = np.empty(nk)
    out_q = np.empty((nk, na, n))
    out_qd = np.empty((nk, na, n))
    out_u = np.empty((nk, na, n))
    out_v = np.empty(nk)
    out_d = np.empty((nk, len(iu)))

    q, qd = m.q0.copy(), m.qd0.copy()
    phi_v, b_v, phi_q, b_q = m.zoh
    off_diag = ~np.eye(na, dtype=bool)
    theta_den = na - 1.0
    knots = 0 if m.seq_values is None else m.seq_values.shape[2]
    zero_err = np.zeros((na, na, n))
    half_mass = 0.5 * m.mass
    slot = 0
    for k in range(steps + 1):
        # Pair pass at t_k: true relative positions and distances, N_i = {j : |z_ij| <= R}.
        z = q[:, None, :] - q[None, :, :]
        dist = np.sqrt(_sum_squares(z))
        nbr = (dist <= m.big_r) & off_diag
        # Sensing: d_ij at sample k (sequence knot m, padded), z^_ij = (q_i - q_j) - d_ij.
        if knots:
            knot = min(int(math.floor(k / m.period_samples)), knots - 1)
            err = m.seq_values[:, :, knot, :]
        else:
            err = zero_err
        zh = z - err
        dh = np.sqrt(_sum_squares(zh))
        # (6): the gradient factor s(|z^|), 0 outside R_Delta, at 0, and for non-neighbours.
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(dh < m.h, -1.0 / dh, (1.0 - m.r_delta / dh) * m.inv_band)
        s = np.where(nbr & (dh < m.r_delta) & (dh != 0.0), s, 0.0)
        theta_count = np.count_nonzero(nbr & (dh <= m.big_r), axis=1)
        # (17) and its gradient (3).
        dv = q - m.target
        d_t = np.sqrt(_sum_squares(dv))
        with np.errstate(divide="ignore", invalid="ignore"):
            oms, sech, tanh = _sech_terms(d_t / m.sigma, libm)
            p = _powi(oms, m.pow_int)
            if not m.all_integral:
                real = _LIBM_POW(oms, m.pow_real) if libm else oms ** m.pow_real
                p = np.where(m.integral, p, real)
            g = m.ad_s * p * sech * tanh / d_t
        grad = np.where((d_t == 0.0)[:, None], 0.0, dv * g[:, None])
        v_obj = np.where(d_t == 0.0, 0.0, m.alpha * oms * p)
        # (4), first sum, neighbours in increasing j (the Rust summation order), then -mu_bar.
        for j in range(na):
            grad = grad + s[:, j, None] * zh[:, j, :]
        u = grad * (-m.mu_bar)[:, None]
        # (4), theta: -gamma k_i / (N - 1) q_dot/|q_dot|, 0 at q_dot = 0 (held over the period).
        f = m.gamma * theta_count / theta_den
        speed = np.sqrt(_sum_squares(qd))
        with np.errstate(divide="ignore", invalid="ignore"):
            cth = np.where((f != 0.0) & (speed > 0.0), -(f / speed), 0.0)
        u = u + cth[:, None] * qd
        if slot < nk and kept[slot] == k:
            pd = dist[iu, ju]
            va = np.where((pd <= m.big_r) & (pd < m.r_delta), _avoidance_value(pd, m), 0.0)
            out_t[slot] = k * m.dt
            out_q[slot], out_qd[slot], out_u[slot] = q, qd, u
            out_v[slot] = _lyapunov(va, half_mass * _sum_squares(qd) / m.mu_bar, v_obj)
            out_d[slot] = pd
            slot += 1
        if k == steps:
            break
        # Exact zero-order hold of (16) over [t_k, t_k+1).
        q, qd = q + (phi_q * qd + b_q * u), phi_v * qd + b_v * u

    summary = {}
    if out_d.size:
        flat = int(np.argmin(out_d))
        kk, pp = divmod(flat, out_d.shape[1])
        summary = {
            "min_distance": float(out_d[kk, pp]),
            "min_distance_pair": [int(iu[pp]), int(ju[pp])],
            "min_distance_time": float(out_t[kk]),
            "r": m.r,
            "separation_holds": bool(out_d[kk, pp] > m.r),
            "note": "minimum over the recorded samples only",
        }
    return NumpyResult(out_t, out_q, out_qd, out_u, out_v, out_d, summary)


def _lyapunov(va: np.ndarray, kinetic: np.ndarray, v_obj: np.ndarray) -> float:
    """V (14) summed in ``lyapunov::value``'s order: ((sum V^a + KE_1/mu_bar_1) + ...) + sum V^o."""
    v = 0.0
    for x in va.tolist():
        v += x
    for x in kinetic.tolist():
        v += x
    o = 0.0
    for x in v_obj.tolist():
        o += x
    return v + o


def _avoidance_value(d: np.ndarray, m: _Model) -> np.ndarray:
    """V^a (5) as a function of the distance."""
    rd, h = m.r_delta, m.h
    return np.where(d >= rd, 0.0, np.where(d < h, (rd + h) / 2.0 - d,
                                           (d - rd) * (d - rd) / (2.0 * (rd - h))))


def _main(argv: list[str]) -> int:
    import argparse
    import subprocess

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", help="scenario JSON (default: cavoid's Example A)")
    ap.add_argument("--horizon", type=float)
    ap.add_argument("--step", type=float)
    ap.add_argument("--cli", default="cavoid", help="cavoid binary, to print Example A")
    args = ap.parse_args(argv)
    if args.scenario:
        d = load_scenario(args.scenario)
    else:
        d = json.loads(subprocess.run([args.cli, "scenario", "example-a"], check=True,
                                      capture_output=True, text=True).stdout)
    t0 = time.perf_counter()
    r = simulate(d, horizon=args.horizon, step=args.step)
    wall = time.perf_counter() - t0
    print(json.dumps({**r.summary, "samples": len(r.t), "wall_s": round(wall, 3)}))
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
