"""Signal Temporal Logic over cavoid runs, monitored with rtamt (``pip install rtamt``).

A run becomes dense-time signals (piecewise linear between samples, rtamt's dense-time
semantics), and a requirement over them is evaluated to its robustness::

    import cavoid, cavoid.stl
    run = cavoid.simulate("example-a", mode="sampled")
    cavoid.stl.robustness(run, "always[0,120](dmin > 3.67)")
    cavoid.stl.robustness(run, "eventually[0,60](always(etarget < 2.0))")

Signals (see :func:`signals`):

- ``dmin``: the least pairwise distance. With ``closest_approach=True`` (the default) the run's
  closest approach (the summary's ``min_distance`` at ``min_distance_time``, which may lie
  between samples) is a point of the signal, so the robustness of ``always[0,T](dmin > r)``
  over the whole run is exactly cavoid's separation robustness ``min_distance - r``
  (:attr:`cavoid.Simulation.separation_robustness`).
- ``etarget``: the largest distance of an agent from its target ``objective.target``.
- ``uratio``: the largest input ratio ``|u_i| / mu_i`` (the input bound holds while <= 1).
"""

from __future__ import annotations

from typing import Dict, List, Optional

import numpy as np

__all__ = ["signals", "monitor", "robustness"]


def signals(run, *, closest_approach: bool = True) -> Dict[str, np.ndarray]:
    """The run's signals ``time``, ``dmin``, ``etarget``, ``uratio`` as arrays of equal length.

    ``run`` must carry a trajectory (``simulate(..., record_every=K)``, not ``None``).
    """
    if run.t is None:
        raise ValueError("the run has no trajectory: simulate with record_every=K, not None")
    if run.distances is None:
        raise ValueError("the run keeps no pairwise distances (too many agents)")
    agents = run.scenario.to_dict()["agents"]
    t = run.t
    dmin = run.distances.min(axis=1)
    out = {"time": t, "dmin": dmin}
    try:
        targets = np.array([a["objective"]["target"] for a in agents], dtype=float)
        out["etarget"] = np.linalg.norm(run.q - targets[None, :, :], axis=2).max(axis=1)
    except (KeyError, TypeError):
        pass
    mu = np.array([a.get("mu", np.nan) for a in agents], dtype=float)
    out["uratio"] = (np.linalg.norm(run.u, axis=2) / mu[None, :]).max(axis=1)
    tc, dc = run.summary.get("min_distance_time"), run.summary.get("min_distance")
    if closest_approach and tc is not None and dc is not None:
        k = int(np.searchsorted(t, tc))
        if k < len(t) and t[k] == tc:
            out["dmin"] = dmin.copy()
            out["dmin"][k] = min(dmin[k], dc)
        else:
            # A point between samples k-1 and k: the other signals linearly interpolated, as
            # rtamt's dense-time semantics sees them anyway.
            out = {
                name: np.insert(v, k, dc if name == "dmin" else (tc if name == "time" else np.interp(tc, t, v)))
                for name, v in out.items()
            }
    return out


def _spec(names: List[str], requirement: str):
    import rtamt

    spec = rtamt.StlDenseTimeSpecification()
    for n in names:
        spec.declare_var(n, "float")
    spec.declare_var("cavoid_out", "float")
    spec.spec = f"cavoid_out = {requirement}"
    spec.parse()
    return spec


def monitor(run, requirement: str, *, closest_approach: bool = True) -> List[List[float]]:
    """rtamt's robustness signal of ``requirement`` (an STL formula over ``dmin``, ``etarget``
    and ``uratio``, time bounds in seconds) over the run: ``[[t, rho], ...]``."""
    sig = signals(run, closest_approach=closest_approach)
    names = [n for n in sig if n != "time"]
    spec = _spec(names, requirement)
    t = sig["time"].tolist()
    args = []
    for n in names:
        args.append([n, [[a, b] for a, b in zip(t, sig[n].tolist())]])
    return spec.evaluate(*args)


def robustness(run, requirement: str, *, closest_approach: bool = True) -> float:
    """The robustness of ``requirement`` at t = 0 (positive: satisfied, negative: violated)."""
    rob = monitor(run, requirement, closest_approach=closest_approach)
    if not rob or rob[0][0] != 0:
        raise ValueError(f"rtamt gave no robustness at t = 0 for {requirement!r}")
    return float(rob[0][1])
