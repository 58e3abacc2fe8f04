"""The pure-numpy sampled loop (examples/numpy_closed_loop.py) against cavoid's CLI trace.

The numpy model is the baseline of benches/psytaliro_models.py and a drop-in simulator of
cavoid.psytaliro; these tests pin that it simulates the same closed loop: Example A in the sampled
loop, with no sensing error, with explicit piecewise-constant errors inside the Delta ball, and in
the stress case (|d_ij| up to 14 m) on a run that violates the separation r.

The CLI is ``$CAVOID_CLI`` (default ``cavoid`` on PATH); the tests skip without it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PYROOT = os.path.dirname(HERE)
REPO = os.path.dirname(PYROOT)
sys.path.insert(0, os.path.join(PYROOT, "examples"))

import numpy_closed_loop as ncl  # noqa: E402

CLI = shutil.which(os.environ.get("CAVOID_CLI", "cavoid"))
needs_cli = pytest.mark.skipif(CLI is None, reason="no cavoid CLI ($CAVOID_CLI or cavoid on PATH)")

#: Positions must agree to this over the horizon (m); measured: about 1e-11 with numpy's exp.
TOLERANCE = 1e-9


def example_a(**simulation) -> dict:
    with open(os.path.join(REPO, "scenarios", "paper_example_a.json"), encoding="utf-8") as f:
        d = json.load(f)
    d["simulation"].update(mode="sampled", **simulation)
    return d


def random_sequence(seed: int, radius: float, knots: int, period: float, na: int = 4,
                    n: int = 2, ragged: bool = False) -> list[dict]:
    """Errors uniform in the disc of ``radius`` for every ordered pair; ``ragged``: some pairs
    left out (d_ij = 0) and some with fewer knots (padded with their last value)."""
    rng = np.random.default_rng(seed)
    pairs = []
    for i in range(na):
        for j in range(na):
            if i == j:
                continue
            v = rng.normal(size=(knots, n))
            v /= np.linalg.norm(v, axis=1, keepdims=True)
            v *= radius * np.sqrt(rng.uniform(size=(knots, 1))) * 0.999999
            if ragged and (i + j) % 5 == 0:
                continue
            if ragged and (i * na + j) % 3 == 0:
                v = v[: knots // 2]
            pairs.append({"i": i, "j": j, "values": v.tolist()})
    return pairs


def cli_trace(d: dict, tmp_path) -> tuple[dict, np.ndarray]:
    path = tmp_path / "scenario.json"
    trace = tmp_path / "trace.csv"
    path.write_text(json.dumps(d))
    p = subprocess.run([CLI, "simulate", str(path), "--json", "--trace", str(trace)],
                       capture_output=True, text=True)
    assert p.returncode in (0, 1), p.stderr
    return json.loads(p.stdout), np.loadtxt(trace, delimiter=",", skiprows=1, ndmin=2)


def columns(a: np.ndarray, na: int = 4, n: int = 2) -> dict:
    w = na * n
    return {"t": a[:, 0], "q": a[:, 1:1 + w].reshape(-1, na, n),
            "q_dot": a[:, 1 + w:1 + 2 * w].reshape(-1, na, n),
            "u": a[:, 1 + 2 * w:1 + 3 * w].reshape(-1, na, n), "V": a[:, 1 + 3 * w],
            "distances": a[:, 2 + 3 * w:]}


def assert_same_run(d: dict, tmp_path) -> float:
    """numpy vs CLI: positions within TOLERANCE with numpy's exp, bit for bit with libm's."""
    _, a = cli_trace(d, tmp_path)
    ref = columns(a)
    r = ncl.simulate(d)
    assert r.t.shape == ref["t"].shape and np.array_equal(r.t, ref["t"])
    dq = float(np.abs(r.q - ref["q"]).max())
    assert dq < TOLERANCE, f"max |q_numpy - q_cavoid| = {dq:.3e} m"
    assert np.abs(r.distances - ref["distances"]).max() < TOLERANCE
    exact = ncl.simulate(d, libm=True)
    for name in ("q", "q_dot", "u", "V", "distances"):
        assert np.array_equal(getattr(exact, name), ref[name]), f"{name} differs with libm=True"
    return dq


@needs_cli
def test_example_a_sampled_without_sensing_error_matches_cavoid(tmp_path):
    d = example_a()
    d["sensing"] = {"model": "none"}
    assert_same_run(d, tmp_path)


@needs_cli
def test_example_a_sampled_with_sequence_errors_inside_delta_matches_cavoid(tmp_path):
    d = example_a()
    # 1.12 s knots: 1.12 / 0.01 = 112.00000000000001 in f64, so cavoid's knot index
    # floor(k / (period / T_s)) switches one sample after m * 1.12 s; the numpy model must
    # follow. 80 knots end at 89.6 s (the last one is held); ragged lists exercise the padding
    # and the unlisted pairs.
    pairs = random_sequence(7, d["sensing_error_bound"], knots=80, period=1.12, ragged=True)
    d["sensing"] = {"model": "sequence", "period": 1.12, "pairs": pairs}
    assert_same_run(d, tmp_path)


@needs_cli
def test_stress_case_with_a_separation_violation_matches_cavoid(tmp_path):
    # |d_ij| up to 14 m (93 Delta) over 60 s: this seed brings agents 3 and 4 to 2.70 m < r, so
    # the avoidance term (6), theta switching and the sensed-distance branches all act.
    d = example_a(horizon=60.0)
    d["sensing"] = {"model": "sequence", "period": 10.0, "allow_exceeding_bound": True,
                    "pairs": random_sequence(98, 14.0, knots=6, period=10.0)}
    assert_same_run(d, tmp_path)
    r = ncl.simulate(d)
    assert r.distances.min() < d["avoidance_radius"]


@needs_cli
def test_derived_gains_and_a_non_integer_objective_power_match_cavoid(tmp_path):
    # beta estimated from (17) (grid + golden section), mu_bar and gamma derived (4); delta 6.5
    # takes powf instead of powi.
    d = example_a(horizon=40.0)
    d["sensing"] = {"model": "none"}
    for a in d["agents"]:
        for k in ("beta", "mu_bar", "gamma"):
            del a[k]
    d["agents"][2]["objective"]["delta"] = 6.5
    assert_same_run(d, tmp_path)


def test_refuses_what_it_does_not_model():
    d = example_a(horizon=1.0)
    with pytest.raises(NotImplementedError):
        ncl.simulate(d)  # Example A's sensing is uniform_ball (cavoid's own generator)
    d["sensing"] = {"model": "none"}
    with pytest.raises(NotImplementedError):
        ncl.simulate(d, mode="continuous")


def load_adapter():
    try:
        from cavoid import psytaliro
        return psytaliro
    except ImportError:  # the extension is not built: the adapter file on its own
        spec = importlib.util.spec_from_file_location(
            "cavoid_psytaliro_test", os.path.join(PYROOT, "cavoid", "psytaliro.py"))
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod
        spec.loader.exec_module(mod)
        return mod


@needs_cli
def test_psytaliro_adapter_gives_the_same_trace_with_the_numpy_model_and_the_cli():
    pytest.importorskip("staliro")
    from staliro import Sample

    adapter = load_adapter()
    d = example_a()
    kw = dict(noise_radius=14.0, horizon=30.0, knots=3, position_box=1.0)
    m_np = adapter.blackbox(d, simulate=ncl.simulate, **kw)
    m_cli = adapter.blackbox(d, simulate=adapter.cli_simulator(CLI), **kw)
    opts = adapter.options(m_np, iterations=1, seed=3)
    rng = np.random.default_rng(11)
    bounds = opts.intervals()
    sample = Sample([rng.uniform(b.start, b.end) for b in bounds])
    inputs = opts.parse_sample(sample)
    a, b = m_np.simulate(inputs), m_cli.simulate(inputs)
    ta, tb = a.value, b.value
    assert list(ta.times) == list(tb.times)
    da = np.array([s["dmin"] for s in ta.states])
    db = np.array([s["dmin"] for s in tb.states])
    assert np.abs(da - db).max() < TOLERANCE
    # The errors were projected into the noise ball and written as the sequence model.
    seq = a.extra.scenario["sensing"]
    assert seq["model"] == "sequence" and seq["allow_exceeding_bound"] is True
    for p in seq["pairs"]:
        assert np.all(np.linalg.norm(np.array(p["values"]), axis=1) <= 14.0)
    spec = adapter.separation_requirement(m_np)
    assert spec.evaluate(ta).value == pytest.approx(da.min() - d["avoidance_radius"])
