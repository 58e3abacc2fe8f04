"""PSY-TaLiRo (``psy-taliro`` 3.2, module ``staliro``) adapter: falsify cavoid scenarios with
PSY-TaLiRo's optimizers and RTAMT specifications.

The search space is the one ``cavoid falsify`` searches, written as PSY-TaLiRo inputs:

* **static inputs** ``q0_{i}_{c}``: an offset of agent i's initial position along axis c, in
  ``[-position_box, position_box]`` (left out when ``position_box`` is 0);
* **signals** ``d_{i}_{j}_{c}``: component c of the sensing error d_ij with which agent i senses
  agent j (an ordered pair, 0-based), one control point per knot. At each knot time
  t_m = m H / K (H the horizon, K the knots) the adapter evaluates every signal, projects each
  error vector d_ij(t_m) into the ball of radius ``noise_radius`` (default: the scenario's
  ``sensing_error_bound`` Delta, so the search stays inside Theorem 5.1's hypothesis) and writes
  the ``sequence`` sensing model (``src/sensing/spec.rs``) into a copy of the scenario: d_ij is
  held from one knot to the next, as cavoid's sampled loop holds it. Ordered pairs that are not
  searched get d_ij = 0.

The model runs the scenario's **sampled** loop (zero-order hold, exact solution of (16)) and
returns a ``staliro.Trace`` that maps each sample time to ``{"dmin": least pair distance, ...}``,
so ``always (dmin > r)`` is the separation claim of Theorem 5.1 at the sample instants. (The
trace holds the samples only; cavoid's own robustness, ``min_distance - r`` of the summary, also
covers the closest approach between samples, and may be lower: see ``cavoid.stl``.)

Example (the whole loop; see ``examples/psytaliro_falsify.py``)::

    import cavoid
    from cavoid import psytaliro
    from staliro import staliro
    from staliro.optimizers import UniformRandom

    model = psytaliro.blackbox(cavoid.Scenario.example_a(), noise_radius=14.0, horizon=60.0,
                               knots=6, position_box=1.0)
    spec = psytaliro.separation_requirement(model)
    options = psytaliro.options(model, iterations=100, seed=7)
    runs = staliro(model, spec, UniformRandom(min_cost=0.0), options)
    k = psytaliro.first_violation(runs[0])   # 1-based simulation count, or None

Why not ``staliro.blackbox``: a ``Blackbox`` model evaluates every signal at
``floor(duration / step_size) + 1`` points of a ``linspace``; with the sample period as step that
is tens of thousands of interpolator calls per simulation, and with the knot period as step a
rounding of ``duration / step_size`` can drop the last knot and the grid's times need not equal
the control points' times bit for bit (a piecewise-constant signal then returns the previous
knot's value). `CavoidModel` is a plain ``staliro.models.Model`` that evaluates the signals at
exactly the control points' times (the same ``linspace`` staliro builds them with).

Any simulator with cavoid's result shape can be plugged in with ``simulate=``: a callable that
takes a scenario dict and returns an object with ``t`` (K,) and ``distances`` (K, P), and
optionally ``V`` (K,) and ``summary`` (dict), e.g. ``examples/numpy_closed_loop.py``'s
``simulate`` or `cli_simulator` (the ``cavoid`` binary, through a subprocess).
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
from staliro import SignalInput, TestOptions
from staliro.models import Model
from staliro.models import Result as TraceResult
from staliro.signals import piecewise_constant

__all__ = [
    "CavoidExtra",
    "CavoidModel",
    "blackbox",
    "cli_simulator",
    "first_violation",
    "native_simulator",
    "separation_requirement",
    "options",
    "project_to_ball",
]

#: A simulator: scenario dict -> result with ``t`` (K,), ``distances`` (K, P) and optionally
#: ``V`` (K,) and ``summary``.
Simulator = Callable[[dict], Any]


@dataclass(frozen=True)
class CavoidExtra:
    """What each evaluation keeps besides its trace (``Evaluation.extra.model`` in staliro).

    :ivar scenario: the scenario dict that was simulated (offsets and the ``sequence`` sensing
        model written in): replay it with ``cavoid simulate`` to reproduce the evaluation.
    :ivar min_distance: the least pair distance over the samples.
    :ivar summary: the simulator's summary (cavoid's JSON summary, which also searches for
        closest approaches between samples), or None.
    """

    scenario: dict
    min_distance: float
    summary: dict | None


def native_simulator() -> Simulator:
    """``cavoid.simulate`` (the Python extension) on the scenario dict, every sample recorded."""
    import cavoid  # imported here: the adapter also serves other simulators without it

    def run(d: dict) -> Any:
        return cavoid.simulate(d, record_every=1)

    return run


def cli_simulator(cli: str | None = None, *, workdir: str | None = None) -> Simulator:
    """A simulator that runs the ``cavoid`` binary (``cavoid simulate FILE --json --trace``)
    in a subprocess and parses its CSV trace: for machines without the Python extension, and
    as a reference.

    :param cli: path of the binary (default: ``$CAVOID_CLI``, else ``cavoid`` on ``PATH``).
    :param workdir: directory for the scenario and trace files (default: a temporary one).
    :returns: a callable scenario dict -> result with ``t``, ``q``, ``q_dot``, ``u``, ``V``,
        ``distances`` (numpy arrays shaped as ``cavoid.simulate``'s) and ``summary``.
    """
    exe = cli or os.environ.get("CAVOID_CLI") or "cavoid"
    path = shutil.which(exe) or exe
    tmp = workdir or tempfile.mkdtemp(prefix="cavoid-psytaliro-")

    def run(d: dict) -> Any:
        fd, scen = tempfile.mkstemp(suffix=".json", dir=tmp)  # one pair of files per call:
        trace = scen[:-5] + ".csv"                             # safe under staliro's threads
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(d, f)
            p = subprocess.run([path, "simulate", scen, "--json", "--trace", trace],
                               capture_output=True, text=True)
            if p.returncode not in (0, 1):  # 1: a checked property failed, still a trace
                raise RuntimeError(f"cavoid simulate exited {p.returncode}: {p.stderr.strip()}")
            return _read_trace(trace, len(d["agents"]), int(d["dimension"]),
                               json.loads(p.stdout))
        finally:
            for f in (scen, trace):
                if os.path.exists(f):
                    os.remove(f)

    return run


def _read_trace(path: str, na: int, n: int, summary: dict) -> Any:
    """The CSV trace (t, q, q_dot, u, V, d1_2, ...) as arrays."""
    with open(path, newline="", encoding="utf-8") as f:
        header = next(csv.reader(f))
        a = np.loadtxt(f, delimiter=",", ndmin=2)
    if len(header) != a.shape[1]:
        raise RuntimeError(f"{path}: {len(header)} columns in the header, {a.shape[1]} in rows")
    w = na * n
    return SimpleNamespace(
        t=a[:, 0], q=a[:, 1:1 + w].reshape(-1, na, n),
        q_dot=a[:, 1 + w:1 + 2 * w].reshape(-1, na, n),
        u=a[:, 1 + 2 * w:1 + 3 * w].reshape(-1, na, n), V=a[:, 1 + 3 * w],
        distances=a[:, 2 + 3 * w:], summary=summary)


def _scenario_dict(scenario: Any) -> dict:
    """A private copy of a scenario as a dict: from a dict, a ``cavoid.Scenario`` (``to_dict``),
    JSON text or a file path."""
    if isinstance(scenario, Mapping):
        return copy.deepcopy(dict(scenario))
    if hasattr(scenario, "to_dict"):
        if not getattr(scenario, "is_plain", True):
            raise ValueError(
                f"the adapter searches a plain scenario; {scenario.source} is a planted case "
                f"({scenario.stress}) whose defect a scenario dict cannot carry"
            )
        return copy.deepcopy(scenario.to_dict())
    if isinstance(scenario, str) and scenario.lstrip().startswith("{"):
        d = json.loads(scenario)
    else:
        with open(scenario, encoding="utf-8") as f:
            d = json.load(f)
    if "stress" in d or "case" in d:
        raise ValueError("the adapter searches a plain scenario, not a planted case or corpus entry")
    return d


def _norm(v: np.ndarray) -> np.ndarray:
    """|v| over the last axis, summed component by component as cavoid's ``vecops::norm``."""
    s = v[..., 0] * v[..., 0]
    for c in range(1, v.shape[-1]):
        s = s + v[..., c] * v[..., c]
    return np.sqrt(s)


def project_to_ball(e: np.ndarray, radius: float) -> np.ndarray:
    """Each vector of ``e`` (last axis) scaled onto the ball |e| <= radius when outside, so that
    the bound holds in f64 as cavoid checks it (scaling by radius/|e| alone can leave |e| one
    ulp above the radius, which cavoid would refuse at radius Delta)."""
    e = np.array(e, dtype=float, copy=True)
    nrm = _norm(e)
    out = nrm > radius
    if radius == 0.0:
        e[...] = 0.0
        return e
    if out.any():
        e[out] *= (radius / nrm[out])[:, None]
        while True:
            still = _norm(e) > radius
            if not still.any():
                break
            e[still] *= 1.0 - np.finfo(float).eps
    return e


class CavoidModel(Model):
    """A ``staliro`` model of one scenario's sampled closed loop (see the module docs).

    Build it with `blackbox`. Its attributes describe the search space that `options`
    turns into a ``TestOptions``.

    :ivar scenario: the base scenario dict (not modified).
    :ivar pairs: the searched ordered pairs (i, j), 0-based.
    :ivar knots: K, the number of control points per signal.
    :ivar horizon: H (s); the knot period is H / K.
    :ivar noise_radius: the radius of the ball each d_ij is projected into.
    :ivar position_box: half-width of the initial-position offsets.
    :ivar trace_every: samples per trace point (each point holds the window's minimum).
    """

    def __init__(self, scenario: dict, *, pairs: list[tuple[int, int]], knots: int,
                 horizon: float, step: float, noise_radius: float, position_box: float,
                 trace_every: int, pair_outputs: bool, simulate: Simulator):
        self.scenario = scenario
        self.pairs = pairs
        self.knots = knots
        self.horizon = horizon
        self.step = step
        self.noise_radius = noise_radius
        self.position_box = position_box
        self.trace_every = trace_every
        self.pair_outputs = pair_outputs
        self._simulate = simulate
        self.n = int(scenario["dimension"])
        self.n_agents = len(scenario["agents"])
        # The control points' times, computed as staliro's TestOptions computes them.
        self.knot_times: list[float] = np.linspace(
            0.0, horizon, num=knots, endpoint=False, dtype=float).tolist()

    # -- the search space ----------------------------------------------------------------

    @property
    def static_names(self) -> list[str]:
        """``q0_{i}_{c}`` for every agent i and axis c (empty when ``position_box`` is 0)."""
        if self.position_box <= 0.0:
            return []
        return [f"q0_{i}_{c}" for i in range(self.n_agents) for c in range(self.n)]

    @property
    def signal_names(self) -> list[str]:
        """``d_{i}_{j}_{c}`` for every searched ordered pair (i, j) and axis c."""
        return [f"d_{i}_{j}_{c}" for i, j in self.pairs for c in range(self.n)]

    @property
    def safe_radius(self) -> float:
        """r, the scenario's ``avoidance_radius`` (Theorem 5.1 proves |q_i - q_j| > r)."""
        return float(self.scenario["avoidance_radius"])

    # -- one simulation ------------------------------------------------------------------

    def scenario_for(self, static: Mapping[str, float],
                     errors: Mapping[str, Sequence[float]]) -> dict:
        """The scenario of one sample: ``static`` maps ``q0_{i}_{c}`` to offsets, ``errors``
        maps ``d_{i}_{j}_{c}`` to its values at the K knots (unprojected)."""
        d = copy.deepcopy(self.scenario)
        for name, off in static.items():
            _, i, c = name.split("_")
            d["agents"][int(i)]["initial_position"][int(c)] += float(off)
        delta = float(d["sensing_error_bound"])
        seq = []
        for i, j in self.pairs:
            e = np.array([errors[f"d_{i}_{j}_{c}"] for c in range(self.n)], dtype=float).T
            e = project_to_ball(e, self.noise_radius)
            seq.append({"i": i, "j": j, "values": e.tolist()})
        d["sensing"] = {"model": "sequence", "period": self.horizon / self.knots, "pairs": seq}
        if self.noise_radius > delta:
            d["sensing"]["allow_exceeding_bound"] = True
        sim = d["simulation"]
        sim.update(mode="sampled", horizon=self.horizon, step=self.step)
        return d

    def run(self, d: dict) -> TraceResult:
        """Simulate a scenario dict and build the staliro trace."""
        r = self._simulate(d)
        if getattr(r, "distances", None) is None:
            raise RuntimeError("the simulator returned no pair distances (cavoid keeps them for "
                               "at most 64 agents, or with neighbor_search \"all_pairs\")")
        t = np.asarray(r.t, dtype=float)
        dist = np.asarray(r.distances, dtype=float)
        dmin = dist.min(axis=1)
        w = self.trace_every
        if w > 1:
            starts = np.arange(0, len(t), w)
            t = t[starts]
            dmin = np.minimum.reduceat(dmin, starts)
            dist = np.minimum.reduceat(dist, starts, axis=0)
        states: list[dict[str, float]]
        if self.pair_outputs:
            names = [f"d{i + 1}_{j + 1}" for i in range(self.n_agents)
                     for j in range(i + 1, self.n_agents)]
            states = [{"dmin": m, **dict(zip(names, row))}
                      for m, row in zip(dmin.tolist(), dist.tolist())]
        else:
            states = [{"dmin": m} for m in dmin.tolist()]
        extra = CavoidExtra(d, float(dmin.min()), getattr(r, "summary", None))
        return TraceResult(times=t.tolist(), states=states, extra=extra)

    def simulate(self, inputs):  # staliro's Model interface
        """Evaluate the signals at the knots, write the scenario, simulate, return the trace."""
        errors = {name: inputs.signals[name].at_times(self.knot_times)
                  for name in self.signal_names}
        return self.run(self.scenario_for(inputs.static, errors))


def blackbox(scenario: Any, *, pairs: Iterable[tuple[int, int]] | None = None, knots: int = 12,
             noise_radius: float | None = None, position_box: float = 0.0,
             horizon: float | None = None, step: float | None = None, trace_every: int = 1,
             pair_outputs: bool = False, simulate: Simulator | None = None) -> CavoidModel:
    """A PSY-TaLiRo model of a scenario's sampled loop under searched sensing errors and
    initial-position offsets.

    :param scenario: a ``cavoid.Scenario``, a scenario dict (the JSON format), JSON text or a
        file path. Not modified.
    :param pairs: the ordered pairs (i, j) (0-based, i != j) whose d_ij is searched; default
        every ordered pair. Pairs not listed get d_ij = 0.
    :param knots: K, control points per signal, at t_m = m H / K; the errors are held from one
        knot to the next (the knot period H / K must be at least the sample period).
    :param noise_radius: radius of the ball the errors are projected into; default the scenario's
        Delta (``sensing_error_bound``). Above Delta the scenario is marked
        ``allow_exceeding_bound`` (a stress test outside Theorem 5.1's hypothesis).
    :param position_box: offsets of the initial positions are searched in
        [-position_box, position_box] per agent and axis; 0 searches none.
    :param horizon: simulated time (s); default the scenario's.
    :param step: sample period T_s (s); default the scenario's.
    :param trace_every: samples per trace point; each point holds the minimum over its window,
        so ``always`` formulas keep their robustness while RTAMT reads fewer points. The trace
        period is then ``trace_every * step``; staliro's discrete-time RTAMT wrapper rounds it to
        two decimals, so keep it a multiple of 0.01 s (or use ``parse_dense``).
    :param pair_outputs: also put every pair distance ``d{i}_{j}`` (1-based, as in cavoid's CSV)
        into the trace.
    :param simulate: the simulator (scenario dict -> result with ``t`` and ``distances``):
        default `native_simulator` (``cavoid.simulate``); ``numpy_closed_loop.simulate`` or
        `cli_simulator` ``(...)`` plug in the same way.
    :returns: a `CavoidModel`.
    """
    d = _scenario_dict(scenario)
    na, n = len(d["agents"]), int(d["dimension"])
    if pairs is None:
        pairs = [(i, j) for i in range(na) for j in range(na) if i != j]
    pairs = [(int(i), int(j)) for i, j in pairs]
    for i, j in pairs:
        if not (0 <= i < na and 0 <= j < na and i != j):
            raise ValueError(f"pairs: ({i}, {j}) is not an ordered pair of distinct agents < {na}")
    if len(set(pairs)) != len(pairs):
        raise ValueError("pairs: each ordered pair at most once")
    horizon = float(d["simulation"]["horizon"] if horizon is None else horizon)
    step = float(d["simulation"]["step"] if step is None else step)
    knots = int(knots)
    if knots < 1 or horizon / knots < step:
        raise ValueError(f"knots: in 1..=horizon/step ({horizon}/{step}); got {knots}")
    delta = float(d["sensing_error_bound"])
    radius = delta if noise_radius is None else float(noise_radius)
    if not (radius >= 0.0 and math.isfinite(radius)):
        raise ValueError(f"noise_radius: a finite number >= 0; got {noise_radius}")
    if not (position_box >= 0.0 and math.isfinite(position_box)):
        raise ValueError(f"position_box: a finite number >= 0; got {position_box}")
    if int(trace_every) < 1:
        raise ValueError("trace_every: >= 1")
    if not pairs and position_box <= 0.0:
        raise ValueError("nothing to search: no pairs and position_box = 0")
    return CavoidModel(d, pairs=pairs, knots=knots, horizon=horizon, step=step,
                       noise_radius=radius, position_box=float(position_box),
                       trace_every=int(trace_every), pair_outputs=bool(pair_outputs),
                       simulate=simulate or native_simulator())


def options(model: CavoidModel, *, iterations: int = 100, runs: int = 1,
                 seed: int = 1, factory=piecewise_constant, **kwargs) -> TestOptions:
    """The ``staliro.TestOptions`` of a model's search space.

    (Not named ``test_options``: pytest would collect a ``test_*`` function imported into a test
    module.)

    :param model: a `CavoidModel` from `blackbox`.
    :param iterations: the budget (simulations per run).
    :param runs: optimizer runs.
    :param seed: staliro's seed; it must be > 0 (TestOptions refuses 0).
    :param factory: the signal factory; the default ``piecewise_constant`` makes the held
        errors exactly the control points. A smooth factory (``pchip``, ``piecewise_linear``)
        is sampled at the knots, which gives the same values: the adapter holds d_ij between
        knots either way.
    :param kwargs: further ``TestOptions`` fields (``processes``, ``threads``).
    :returns: ``TestOptions`` with ``tspan = (0, H)``, the static inputs ``q0_{i}_{c}`` in
        ``[-position_box, position_box]`` and the signals ``d_{i}_{j}_{c}`` with K control
        points in ``[-noise_radius, noise_radius]``.
    """
    box, rad = model.position_box, model.noise_radius
    static = {name: (-box, box) for name in model.static_names}
    signals = {}
    if rad > 0.0:
        signals = {name: SignalInput(control_points=[(-rad, rad)] * model.knots, factory=factory)
                   for name in model.signal_names}
    if not static and not signals:
        raise ValueError("the model searches nothing (position_box = 0 and noise_radius = 0)")
    return TestOptions(tspan=(0.0, model.horizon), static_inputs=static, signals=signals,
                       iterations=int(iterations), runs=int(runs), seed=int(seed), **kwargs)


def separation_requirement(model: CavoidModel | None = None, radius: float | None = None, *,
                           dense: bool = False):
    """The RTAMT specification ``always (dmin > r)`` (staliro.specifications.rtamt).

    :param model: its ``avoidance_radius`` is r unless ``radius`` is given.
    :param radius: the radius (e.g. the scenario's ``safe_distance`` r* for collisions).
    :param dense: dense-time semantics (``parse_dense``) instead of discrete (``parse_discrete``,
        several times faster on a uniformly sampled trace).
    :returns: a staliro ``Specification`` whose robustness is min_t dmin(t) - r.
    """
    from staliro.specifications import rtamt  # not re-exported by staliro.specifications

    if radius is None:
        if model is None:
            raise ValueError("separation_requirement: a model or a radius")
        radius = model.safe_radius
    formula = f"always (dmin > {float(radius)!r})"
    return rtamt.parse_dense(formula) if dense else rtamt.parse_discrete(formula)


def first_violation(run) -> int | None:
    """The 1-based number of the first evaluation of a staliro ``Run`` whose cost is negative
    (a violation of the requirement), or None."""
    for k, ev in enumerate(run.evaluations, start=1):
        if ev.cost < 0.0:
            return k
    return None
