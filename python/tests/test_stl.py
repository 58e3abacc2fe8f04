"""STL over cavoid runs with rtamt: the separation requirement's robustness is cavoid's own
separation robustness, to the bit; the target requirement is checked against numpy."""

from __future__ import annotations

import numpy as np
import pytest

import cavoid
from conftest import REPO

stl = pytest.importorskip("cavoid.stl")
pytest.importorskip("rtamt")


@pytest.mark.parametrize("mode", ["sampled", "continuous"])
def test_separation_robustness_is_cavoids(mode):
    run = cavoid.simulate("example-a", mode=mode)
    r, horizon = run.summary["r"], run.summary["horizon"]
    rho = stl.robustness(run, f"always[0,{horizon}](dmin > {r})")
    assert rho == run.separation_robustness
    assert rho > 0 and run.summary["separation_holds"]


def test_a_violation_has_the_same_negative_robustness():
    entry = next((REPO / "corpus" / "counterexamples").glob("planted-sampled_data-*.json"))
    run = cavoid.simulate(cavoid.Scenario.from_file(entry))
    assert not run.summary["separation_holds"]
    r, horizon = run.summary["r"], run.summary["horizon"]
    rho = stl.robustness(run, f"always[0,{horizon}](dmin > {r})")
    assert rho == run.separation_robustness < 0


def test_samples_alone_miss_the_closest_approach_between_samples():
    # The canary: without the closest approach (between samples here) rtamt sees only the
    # samples, and its robustness is larger than cavoid's.
    run = cavoid.simulate("example-a", mode="sampled")
    t = run.summary["min_distance_time"]
    assert not np.any(run.t == t)
    r, horizon = run.summary["r"], run.summary["horizon"]
    rho = stl.robustness(run, f"always[0,{horizon}](dmin > {r})", closest_approach=False)
    assert rho > run.separation_robustness
    assert rho == float(run.min_distance.min() - r)


def test_time_bounds_are_seconds():
    run = cavoid.simulate("example-a", mode="sampled")
    r = run.summary["r"]
    early = stl.robustness(run, f"always[0,10](dmin > {r})")
    sig = stl.signals(run)
    want = float((sig["dmin"][sig["time"] <= 10.0] - r).min())
    assert early == want > run.separation_robustness


def test_target_requirement_against_numpy():
    run = cavoid.simulate("example-a", mode="sampled")
    big_r = run.summary["detection_radius"]
    tol = big_r / 10
    rho = stl.robustness(run, f"eventually[0,60](always(etarget < {tol}))")
    sig = stl.signals(run)
    # eventually[0,60] always f = max over t <= 60 of min over s >= t of f, and that suffix
    # minimum does not decrease in t: the minimum over s >= 60.
    want = float((tol - sig["etarget"][sig["time"] >= 60.0]).min())
    assert rho == pytest.approx(want, abs=1e-12)
    # At the end the signal is the summary's final distances to the targets.
    final = max(a["final_target_distance"] for a in run.summary["agents"])
    assert sig["etarget"][-1] == pytest.approx(final, abs=1e-12)


def test_input_bound_requirement_is_the_summary_ratio():
    run = cavoid.simulate("example-a", mode="sampled")
    rho = stl.robustness(run, "always[0,120](uratio <= 1.0)")
    assert rho == pytest.approx(1.0 - run.summary["max_input_ratio"], abs=1e-12)


def test_a_run_without_trajectory_is_refused():
    run = cavoid.simulate("example-a", mode="sampled", horizon=5.0, record_every=None)
    with pytest.raises(ValueError, match="record_every"):
        stl.robustness(run, "always(dmin > 1)")
