"""`cavoid.simulate` against `cavoid simulate --json --trace`: the same bits, every field but
the wall-clock ones, and every trace value."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import cavoid
from conftest import REPO, cli_json, without_timing


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    # float() of the shortest round-trip text gives back the f64 the CLI printed.
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


@pytest.mark.parametrize(
    "name, args, kwargs",
    [
        ("example-a", ["--mode", "sampled"], dict(mode="sampled")),
        ("example-a", ["--mode", "sampled", "--seed", "7"], dict(mode="sampled", seed=7)),
        ("example-a", ["--horizon", "30"], dict(horizon=30.0)),
        ("example-b", ["--mode", "sampled", "--horizon", "20"], dict(mode="sampled", horizon=20.0)),
    ],
)
def test_summary_and_trace_are_the_cli_bits(cli, tmp_path, name, args, kwargs):
    trace = tmp_path / "t.csv"
    want = cli_json(cli, ["simulate", name, *args, "--json", "--trace", str(trace)])
    run = cavoid.simulate(name, **kwargs)
    assert without_timing(run.summary) == without_timing(want)
    header, data = read_trace(trace)
    k, na, n = run.q.shape
    assert data.shape[0] == k == len(run.t)
    cols = {h: i for i, h in enumerate(header)}
    assert np.array_equal(data[:, cols["t"]], run.t)
    for what, arr in [("q", run.q), ("qd", run.q_dot), ("u", run.u)]:
        first = cols[f"{what}1_1"]
        got = arr.reshape(k, na * n)
        assert np.array_equal(data[:, first : first + na * n], got), what
    assert np.array_equal(data[:, cols["V"]], run.V)
    first = cols["d1_2"]
    assert np.array_equal(data[:, first : first + len(run.pairs)], run.distances)
    assert data.dtype == run.q.dtype == np.float64


def test_record_every_k_is_the_cli_record_every(cli, tmp_path):
    trace = tmp_path / "t.csv"
    want = cli_json(
        cli,
        ["simulate", "example-a", "--horizon", "40", "--json", "--trace", str(trace), "--record-every", "7"],
    )
    run = cavoid.simulate(cavoid.Scenario.example_a(), horizon=40.0, record_every=7)
    assert without_timing(run.summary) == without_timing(want)
    _, data = read_trace(trace)
    assert np.array_equal(data[:, 0], run.t)
    # Every 7th sample, and the last.
    steps = want["steps"]
    assert list(np.round(run.t / want["step"]).astype(int)) == sorted(
        set(range(0, steps + 1, 7)) | {steps}
    )


def test_no_trajectory_is_the_cli_without_trace(cli):
    for mode in ["sampled", "continuous"]:
        want = cli_json(cli, ["simulate", "example-a", "--mode", mode, "--horizon", "40", "--json"])
        run = cavoid.simulate("example-a", mode=mode, horizon=40.0, record_every=None)
        assert without_timing(run.summary) == without_timing(want), mode
        assert run.t is None and run.q is None


def test_arrays_are_the_simulators_buffers_without_copies():
    run = cavoid.simulate("example-a", mode="sampled", horizon=10.0)
    # q is a view (reshape) of a 1-D array that does not own its data: it lives in the
    # simulator's buffer (a copy would own it).
    flat = run.q.base
    assert isinstance(flat, np.ndarray) and flat.ndim == 1 and not flat.flags["OWNDATA"]
    assert not isinstance(flat.base, np.ndarray)
    assert not run.t.flags["OWNDATA"] and run.q.flags["C_CONTIGUOUS"]
    assert run.q.shape == (len(run.t), 4, 2)
    assert run.distances.shape == (len(run.t), 6)
    assert run.pairs[0] == (0, 1) and run.pairs[-1] == (2, 3)
    # The distances are those of the positions.
    d01 = np.linalg.norm(run.q[:, 0] - run.q[:, 1], axis=1)
    assert np.allclose(d01, run.distances[:, 0], rtol=0, atol=1e-12)


def test_same_seed_same_bits_and_seed_changes_the_noise():
    a = cavoid.simulate("example-a", mode="sampled", horizon=20.0, seed=3)
    b = cavoid.simulate("example-a", mode="sampled", horizon=20.0, seed=3)
    c = cavoid.simulate("example-a", mode="sampled", horizon=20.0, seed=4)
    assert np.array_equal(a.q, b.q)
    assert not np.array_equal(a.q, c.q)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(record_every=0), "record_every must be an integer in 1..=18446744073709551615 or None, got 0"),
        (dict(record_every=1.5), "record_every must be an integer"),
        (dict(seed=-1), "seed must be an integer in 0..=18446744073709551615 or None, got -1"),
        (dict(seed=True), "seed must be an integer"),
        (dict(mode="fast"), 'mode must be "sampled" or "continuous", got "fast"'),
        (dict(step=-0.01), "step"),
        (dict(horizon=float("nan")), "horizon"),
    ],
)
def test_bad_options_raise_scenario_error(kwargs, message):
    with pytest.raises(cavoid.ScenarioError, match=None) as e:
        cavoid.simulate("example-a", **kwargs)
    assert message in str(e.value)
    assert isinstance(e.value, ValueError)


def test_a_trajectory_too_large_for_memory_is_refused_before_the_run():
    with pytest.raises(MemoryError, match="record_every=1 would keep"):
        cavoid.simulate("example-a", mode="sampled", horizon=1e7)


def test_overrides_come_before_validation_as_in_the_cli(cli, tmp_path):
    # A horizon that is not a whole number of steps, fixed by the override.
    d = cavoid.Scenario.example_a().to_dict()
    d["simulation"].update(horizon=20.0, step=0.03)
    p = tmp_path / "s.json"
    p.write_text(__import__("json").dumps(d))
    with pytest.raises(cavoid.ScenarioError, match="whole number"):
        cavoid.Scenario.from_file(p)
    s = cavoid.Scenario.from_file(p, validate=False)
    want = cli_json(cli, ["simulate", str(p), "--horizon", "30", "--mode", "sampled", "--json"])
    run = cavoid.simulate(s, horizon=30.0, mode="sampled", record_every=None)
    assert without_timing(run.summary) == without_timing(want)
    with pytest.raises(cavoid.ScenarioError, match="whole number"):
        cavoid.simulate(s)
