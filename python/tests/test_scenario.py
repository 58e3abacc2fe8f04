"""`cavoid.Scenario`: every way in, and errors that name the field path exactly as the CLI's."""

from __future__ import annotations

import json

import pytest

import cavoid
from conftest import REPO, run_cli


def test_examples_and_files_agree():
    a = cavoid.Scenario.example_a()
    f = cavoid.Scenario.from_file(REPO / "scenarios" / "paper_example_a.json")
    assert a.to_dict() == f.to_dict()
    assert cavoid.Scenario.from_dict(a.to_dict()).to_json() == a.to_json()
    assert cavoid.Scenario.from_json(a.to_json()).to_json() == a.to_json()
    assert (a.n_agents, a.dimension, a.name) == (4, 2, "paper_example_a")
    assert a.is_plain and a.stress == "none"
    b = cavoid.Scenario.example_b()
    assert b.name == "paper_example_b"


def test_planted_cases_and_corpus_entries_are_read():
    p = cavoid.Scenario.from_file(REPO / "scenarios" / "planted" / "theta_wrong_sign.json")
    assert not p.is_plain and p.stress == "theta_wrong_sign"
    entry = next((REPO / "corpus" / "counterexamples").glob("planted-sampled_data-*.json"))
    e = cavoid.Scenario.from_file(entry)
    assert e.claim_json() is not None


def broken(tmp_path, edit):
    d = cavoid.Scenario.example_a().to_dict()
    edit(d)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    return d, p


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d["agents"][2].__setitem__("mu", -1.0),
        lambda d: d.__setitem__("sensing_error_bound", -0.1),
        lambda d: d["agents"][1]["objective"].__setitem__("alpha", "three"),
        lambda d: d.__setitem__("detection_radius", 1.0),
        lambda d: d["agents"][0].__setitem__("unknown_field", 1),
        lambda d: d.__setitem__("agents", d["agents"][:1]),
    ],
)
def test_errors_are_the_cli_messages(cli, tmp_path, edit):
    d, p = broken(tmp_path, edit)
    r = run_cli(cli, ["simulate", str(p)])
    assert r.returncode == 2
    with pytest.raises(cavoid.ScenarioError) as e:
        cavoid.Scenario.from_file(p)
    # The CLI prints "error: <message>" (and nothing else) for bad input.
    assert str(e.value) in r.stderr
    with pytest.raises(cavoid.ScenarioError) as e2:
        cavoid.Scenario.from_dict(d)
    # From a dict: the same message without the file name (and no JSON line/column).
    msg = str(e2.value)
    assert msg in str(e.value) or msg.split(": ", 1)[-1] in str(e.value)
    assert " at line " not in msg


def test_field_paths_name_the_field():
    d = cavoid.Scenario.example_a().to_dict()
    d["agents"][3]["objective"]["target"] = [1.0, float("inf")]
    with pytest.raises(cavoid.ScenarioError, match=r"agents\[3\]\.objective\.target\[1\] must be a finite number, got inf"):
        cavoid.Scenario.from_dict(d)
    d = cavoid.Scenario.example_a().to_dict()
    d["agents"][1]["mu"] = "fast"
    with pytest.raises(cavoid.ScenarioError, match=r"agents\[1\]\.mu: invalid type"):
        cavoid.Scenario.from_dict(d)
    with pytest.raises(cavoid.ScenarioError, match="cannot read scenario"):
        cavoid.Scenario.from_file("/nonexistent/scenario.json")
    with pytest.raises(cavoid.ScenarioError, match="must be a dict"):
        cavoid.Scenario.from_dict([1, 2])
    with pytest.raises(cavoid.ScenarioError):
        cavoid.Scenario.from_json("{not json")


def test_numpy_values_are_accepted():
    np = pytest.importorskip("numpy")
    d = cavoid.Scenario.example_a().to_dict()
    d["agents"][0]["initial_position"] = np.array([35.0, 0.0])
    d["agents"][0]["mu"] = np.float64(100.0)
    s = cavoid.Scenario.from_dict(d)
    assert s.to_dict() == cavoid.Scenario.example_a().to_dict()


def test_cyclic_and_deep_values_are_refused_with_their_path():
    l = []
    l.append(l)
    with pytest.raises(cavoid.ScenarioError, match="nested more than 128 levels"):
        cavoid.Scenario.from_dict({"name": "x", "agents": l})
    deep = {"name": "x"}
    for _ in range(1000):
        deep = {"a": deep}
    with pytest.raises(cavoid.ScenarioError, match="nested more than 128 levels"):
        cavoid.Scenario.from_dict(deep)


def test_a_planted_case_keeps_its_defect_only_in_the_case():
    p = cavoid.Scenario.from_file(REPO / "scenarios" / "planted" / "theta_wrong_sign.json")
    case = json.loads(p.case_json())
    assert case["stress"] == "theta_wrong_sign"
    assert "stress" not in p.to_dict()
