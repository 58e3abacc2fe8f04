"""cavoid: prove and break cooperative collision-avoidance controllers, from Python.

The simulator, the interval-arithmetic certificate of Theorem 5.1, the falsifier and the
validated replay of the Rust suite `cavoid`, as functions of a :class:`Scenario`::

    import cavoid
    s = cavoid.Scenario.example_a()
    run = cavoid.simulate(s, mode="sampled")
    run.summary["min_distance"], run.q.shape          # (K, N, n) positions
    cavoid.certify(s)["all_hold"]


Every result is the command-line tool's, bit for bit: ``simulate(...).summary`` is the object
``cavoid simulate FILE --json`` prints, the arrays are its ``--trace`` CSV, and ``certify``,
``falsify``, ``bracket`` and ``validate`` return what their ``--json`` prints. Bad input raises
:class:`ScenarioError` (a ``ValueError``) whose message names the field path, as the CLI's does.

Long calls release the GIL (run several from a thread pool) and honour Ctrl-C: while the main
thread is in a cavoid call, Ctrl-C stops every running cavoid call, and each raises
``KeyboardInterrupt`` (never a partial result); see :func:`interrupt` for pools.

Interop: :mod:`cavoid.stl` monitors Signal Temporal Logic over a run with rtamt, and
:mod:`cavoid.psytaliro` exposes the simulator to PSY-TaLiRo.
"""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from ._native import Scenario, ScenarioError, SimulationError, __version__
from . import _native

__all__ = [
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "Simulation",
    "simulate",
    "certify",
    "falsify",
    "bracket",
    "validate",
    "interrupt",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]


def _scenario(s: Union[Scenario, PathLike, Dict[str, Any]]) -> Scenario:
    """A Scenario from a Scenario, a dict or a path (a str or path object naming a file)."""
    if isinstance(s, Scenario):
        return s
    if isinstance(s, dict):
        return Scenario.from_dict(s)
    if isinstance(s, (str, os.PathLike)):
        name = os.fspath(s)
        if name == "example-a":
            return Scenario.example_a()
        if name == "example-b":
            return Scenario.example_b()
        return Scenario.from_file(name)
    raise ScenarioError(
        f"a scenario must be a cavoid.Scenario, a dict or a path, got {type(s).__name__}"
    )


_U64_MAX = 2**64 - 1


def _uint(name: str, v: Any, *, optional: bool = False, low: int = 0) -> Any:
    """An integer option in low..=2**64-1 (not a bool), else ScenarioError naming it."""
    if v is None and optional:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not low <= v <= _U64_MAX:
        alt = " or None" if optional else ""
        raise ScenarioError(f"{name} must be an integer in {low}..={_U64_MAX}{alt}, got {v!r}")
    return int(v)


class Simulation:
    """One run of the closed loop: :attr:`summary` and, unless ``record_every=None``, the
    trajectory at every ``record_every``-th sample (and the last).

    Attributes:
        summary: the summary ``cavoid simulate --json`` prints (dict).
        t: sample times, shape (K,).
        q, q_dot, u: positions, velocities and inputs, shape (K, N, n) (u as evaluated at t,
            held over the next period in the sampled loop).
        V: the Lyapunov function (14) at t, shape (K,).
        distances: |q_i - q_j| for the pairs :attr:`pairs`, shape (K, N(N-1)/2), or None
            when the run keeps no per-pair statistics.
        scenario: the :class:`Scenario` simulated (before the call's overrides).
    """

    __slots__ = ("summary", "t", "q", "q_dot", "u", "V", "distances", "scenario")

    def __init__(
        self, summary: Dict[str, Any], arrays: Optional[Dict[str, Any]], scenario: Scenario
    ):
        self.scenario = scenario
        self.summary = summary
        a = arrays or {}
        self.t: Optional[np.ndarray] = a.get("t")
        self.q: Optional[np.ndarray] = a.get("q")
        self.q_dot: Optional[np.ndarray] = a.get("q_dot")
        self.u: Optional[np.ndarray] = a.get("u")
        self.V: Optional[np.ndarray] = a.get("V")
        self.distances: Optional[np.ndarray] = a.get("distances")

    @property
    def pairs(self) -> List[Tuple[int, int]]:
        """The (i, j) agent indices (0-based, i < j) of the columns of :attr:`distances` (empty
        without distances)."""
        if self.distances is None:
            return []
        na = self.summary["n_agents"]
        return [(i, j) for i in range(na) for j in range(i + 1, na)]

    @property
    def holds(self) -> bool:
        """Separation and the input bound hold (the CLI's exit code 0)."""
        return bool(self.summary["separation_holds"] and self.summary["input_bound_holds"])

    @property
    def separation_robustness(self) -> float:
        """cavoid's robustness of separation: the least pairwise distance of the run (sample
        instants and the closest approach between them) minus r; separation holds iff it is
        > 0 (the summary's ``separation_holds``)."""
        d = self.summary["min_distance"]
        return float("inf") if d is None else d - self.summary["r"]

    @property
    def min_distance(self) -> Optional[np.ndarray]:
        """The least pairwise distance at each recorded sample, shape (K,)."""
        return None if self.distances is None else self.distances.min(axis=1)

    def __repr__(self) -> str:
        s = self.summary
        k = 0 if self.t is None else len(self.t)
        return (
            f"Simulation({s['scenario']!r}, {s['mode']}, seed {s['seed']}, {k} samples, "
            f"min distance {s['min_distance']}, holds {self.holds})"
        )


def simulate(
    scenario: Union[Scenario, PathLike, Dict[str, Any]],
    *,
    seed: Optional[int] = None,
    mode: Optional[str] = None,
    horizon: Optional[float] = None,
    step: Optional[float] = None,
    record_every: Optional[int] = 1,
    every_pair: bool = False,
) -> Simulation:
    """Simulate a scenario (``cavoid simulate``).

    Args:
        scenario: a :class:`Scenario`, a dict in the scenario format, or a path.
        seed: seed of the random sensing errors (overrides the scenario's), 0..=2**64-1.
        mode: ``"sampled"`` (zero-order hold) or ``"continuous"`` (overrides the scenario's).
        horizon, step: simulated time and sample period in s (override the scenario's).
        record_every: keep every K-th sample (and the last) as arrays, K >= 1; ``None`` keeps
            none. The summary is that of ``cavoid simulate FILE --json --trace T.csv
            --record-every K`` (``None``: of ``cavoid simulate FILE --json``); in the
            continuous loop every recorded sample ends an integration step, so K is part of
            the run, as in the CLI.
        every_pair: report every pair in the summary's per-pair table (``--every-pair``).

    Raises:
        ScenarioError: bad input (an override the scenario refuses, a bad option).
        SimulationError: the floating-point arithmetic cannot carry the run.
    """
    s = _scenario(scenario)
    summary, arrays = _native.simulate(
        s,
        seed=_uint("seed", seed, optional=True),
        mode=mode,
        horizon=horizon,
        step=step,
        record_every=_uint("record_every", record_every, optional=True, low=1),
        every_pair=every_pair,
    )
    return Simulation(json.loads(summary), arrays, s)


def certify(
    scenario: Union[Scenario, PathLike, Dict[str, Any]],
    *,
    variant: str = "paper",
    attack: Optional[int] = None,
    seed: int = 0,
    corpus: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """The hypothesis ledger of Theorem 5.1 in interval arithmetic (``cavoid certify --json``).

    Returns the report: ``ledger`` (one dict per hypothesis and agent: ``id``, ``verdict``,
    ``margin``, ...), ``all_hold``, ``not_holding`` and the rest ``certify --json`` prints.
    With ``attack=BUDGET`` a certified design is attacked by the falsifier (theorem mode),
    reported under ``"attack"``; a violation proved with admissible sensing errors counts in
    ``attack["contradictions"]``. Counterexamples are saved into ``corpus`` when given (the CLI
    saves into corpus/counterexamples by default; the package saves nothing unasked).

    Args:
        variant: ``"paper"`` (the printed constant (7)), ``"tight"`` or ``"both"``.
    """
    out = json.loads(
        _native.certify(
            _scenario(scenario),
            variant=variant,
            attack=_uint("attack", attack, optional=True, low=1),
            seed=_uint("seed", seed),
            corpus=None if corpus is None else os.fspath(corpus),
        )
    )
    for run in (out.get("attack") or {}).get("runs", []):
        if run.get("save_error"):
            warnings.warn(f"cavoid.certify: {run['save_error']}", RuntimeWarning, stacklevel=2)
    return out


def falsify(
    scenario: Union[Scenario, PathLike, Dict[str, Any]],
    *,
    method: str = "cmaes",
    property: str = "auto",
    budget: int = 1000,
    seed: int = 0,
    time_limit: Optional[float] = None,
    shard: Optional[str] = None,
    threads: Optional[int] = None,
    position_box: Optional[float] = None,
    target_box: Optional[float] = None,
    speed: Optional[float] = None,
    min_separation: Optional[float] = None,
    noise: str = "auto",
    knots: int = 3,
    noise_radius: Optional[float] = None,
    horizon: Optional[float] = None,
    keep_going: bool = False,
    stop_on_any: bool = False,
    corpus: Optional[PathLike] = None,
    validate: str = "auto",
) -> Dict[str, Any]:
    """Search for a violation by minimizing robustness (``cavoid falsify --json``).

    The options are those of ``cavoid falsify`` (``--keep-going`` is ``keep_going=True``, and so
    on), with the same defaults; see ``cavoid falsify --help`` or the guide. ``method`` is
    ``"random"``, ``"cmaes"`` or ``"local"``; ``property`` is ``"auto"``, ``"any"``,
    ``"separation"``, ``"input_bound"`` or ``"lyapunov"``; ``noise`` is ``"auto"``,
    ``"knots"``, ``"scenario"``, ``"farther"`` or ``"lyapunov_ascent"``; ``validate`` is
    ``"auto"``, ``"always"`` or ``"never"``; ``shard`` is ``"i/N"``.

    Returns ``{"scenario", "stress", "outcome", "saved"}``: ``outcome["found"]`` is the
    confirmed violation (with its interval validation) or None. A counterexample is saved into
    ``corpus`` only when given; if that fails, ``"save_error"`` says why (and a RuntimeWarning).
    """
    out = json.loads(
        _native.falsify(
            _scenario(scenario),
            method=method,
            property=property,
            budget=_uint("budget", budget),
            seed=_uint("seed", seed),
            time_limit=time_limit,
            shard=shard,
            threads=_uint("threads", threads, optional=True),
            position_box=position_box,
            target_box=target_box,
            speed=speed,
            min_separation=min_separation,
            noise=noise,
            knots=_uint("knots", knots),
            noise_radius=noise_radius,
            horizon=horizon,
            keep_going=keep_going,
            stop_on_any=stop_on_any,
            corpus=None if corpus is None else os.fspath(corpus),
            validate=validate,
        )
    )
    if out.get("save_error"):
        warnings.warn(f"cavoid.falsify: {out['save_error']}", RuntimeWarning, stacklevel=2)
    return out


def bracket(
    scenario: Union[Scenario, PathLike, Dict[str, Any]],
    *,
    hypothesis: str,
    budget: int = 300,
    seed: int = 0,
    method: str = "cmaes",
    knots: int = 3,
    scan: int = 6,
    refine: int = 6,
    tolerance: float = 0.05,
    time_limit: float = 10.0,
    variant: str = "both",
    shard: Optional[str] = None,
    threads: Optional[int] = None,
    horizon: Optional[float] = None,
    corpus: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Push one hypothesis between its certified bound and the first confirmed separation
    violation (``cavoid bracket --json``). ``hypothesis`` is one of ``noise``, ``delay``,
    ``period``, ``alpha``, ``speed``, ``separation``, ``radius``, ``epsilon``, ``gamma``
    (optionally ``noise:farther`` and the like, as ``--hypothesis``). The other options are
    ``cavoid bracket``'s, with its defaults; nothing is saved unless ``corpus`` is given.
    """
    out = json.loads(
        _native.bracket(
            _scenario(scenario),
            hypothesis=hypothesis,
            budget=_uint("budget", budget),
            seed=_uint("seed", seed),
            method=method,
            knots=_uint("knots", knots),
            scan=_uint("scan", scan),
            refine=_uint("refine", refine),
            tolerance=tolerance,
            time_limit=time_limit,
            variant=variant,
            shard=shard,
            threads=_uint("threads", threads, optional=True),
            horizon=horizon,
            corpus=None if corpus is None else os.fspath(corpus),
        )
    )
    if (out.get("falsified") or {}).get("save_error"):
        warnings.warn(f"cavoid.bracket: {out['falsified']['save_error']}", RuntimeWarning, stacklevel=2)
    return out


def interrupt() -> None:
    """Stop every running cavoid call: each raises ``KeyboardInterrupt``. Ctrl-C does this by
    itself while the main thread is inside a cavoid call; a program whose main thread waits
    elsewhere (on a thread pool's futures) calls it from its own ``KeyboardInterrupt``
    handler::

        try:
            results = list(pool.map(job, cases))
        except KeyboardInterrupt:
            cavoid.interrupt()
            raise
    """
    _native.interrupt()


def validate(
    counterexample: Union[Scenario, PathLike, Dict[str, Any]],
    *,
    max_width: float = 1.0,
    step: Optional[float] = None,
    enclosures: bool = False,
) -> Dict[str, Any]:
    """Replay a counterexample in interval arithmetic (one record of ``cavoid validate FILE
    --json``): ``{"file", "validation"}`` with ``validation["verdict"]`` ``"proved"``,
    ``"refuted"`` or ``"undecided"``, or ``{"file", "error"}``.

    A corpus entry (a path, or a Scenario read from one) has its recorded violation validated;
    any other scenario, the most severe violation of an f64 run.
    """
    return json.loads(
        _native.validate(
            _scenario(counterexample), max_width=max_width, step=step, enclosures=enclosures
        )
    )
