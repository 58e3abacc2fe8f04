"""`certify`, `falsify`, `bracket` and `validate` against the CLI's `--json`: the same results
(every field but wall-clock time), and the CLI's option checks."""

from __future__ import annotations

import pytest

import cavoid
from conftest import REPO, cli_json, without_timing


def test_certify_is_the_cli_ledger(cli):
    for variant in ["paper", "tight"]:
        want = cli_json(cli, ["certify", "example-a", "--json", "--variant", variant])
        got = cavoid.certify(cavoid.Scenario.example_a(), variant=variant)
        assert without_timing(got) == without_timing(want)
        assert isinstance(got["ledger"], list) and got["ledger"]
        assert {"id", "verdict"} <= set(got["ledger"][0])


def test_certify_of_a_designed_scenario_holds_and_a_canary_fails():
    designed = REPO / "scenarios" / "designed_example_a_tight.json"
    ok = cavoid.certify(designed, variant="tight")
    assert ok["all_hold"] is True
    # The same design with one agent's input bound halved must not be certified.
    d = cavoid.Scenario.from_file(designed).to_dict()
    d["agents"][0]["mu"] *= 0.5
    bad = cavoid.certify(cavoid.Scenario.from_dict(d), variant="tight")
    assert bad["all_hold"] is False and bad["not_holding"]


def test_falsify_is_the_cli_search(cli):
    args = ["--budget", "12", "--seed", "5", "--method", "random", "--horizon", "30"]
    want = cli_json(cli, ["falsify", "example-a", *args, "--json", "--no-save"])
    got = cavoid.falsify(
        cavoid.Scenario.example_a(), budget=12, seed=5, method="random", horizon=30.0
    )
    assert without_timing(got) == without_timing(want)
    assert got["saved"] is None


def test_falsify_finds_the_planted_defect_and_saves_only_when_asked(cli, tmp_path):
    planted = REPO / "scenarios" / "planted" / "noise_above_delta.json"
    want = cli_json(
        cli, ["falsify", str(planted), "--budget", "40", "--json", "--no-save"]
    )
    got = cavoid.falsify(str(planted), budget=40)
    assert without_timing(got["outcome"]) == without_timing(want["outcome"])
    assert got["outcome"]["found"] is not None
    saved = cavoid.falsify(str(planted), budget=40, corpus=tmp_path)
    assert saved["saved"] and (tmp_path / saved["saved"].split("/")[-1]).is_file()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(method="bayes"), "method must be one of random, cmaes, local, got \"bayes\""),
        (dict(property="safety"), "property must be one of"),
        (dict(shard="3/2"), "shard must be i/N with 0 <= i < N, got 3/2"),
        (dict(threads=0), "threads must be in 1..=1024, got 0"),
        (dict(noise="loud"), "noise must be one of"),
        (dict(validate="sometimes"), "validate must be one of auto, always, never"),
        (dict(position_box=-1.0), "position_box"),
        (dict(corpus="/proc/no/such/dir"), "cannot write into /proc/no/such/dir (corpus)"),
        (dict(budget=-1), "budget must be an integer in 0..=18446744073709551615, got -1"),
        (dict(seed=1.5), "seed must be an integer"),
        (dict(knots=True), "knots must be an integer"),
    ],
)
def test_falsify_options_are_checked(kwargs, message):
    with pytest.raises(cavoid.ScenarioError) as e:
        cavoid.falsify("example-a", **{"budget": 2, **kwargs})
    assert message in str(e.value)


def test_validate_is_the_cli_record(cli):
    entry = next((REPO / "corpus" / "counterexamples").glob("planted-sampled_data-*.json"))
    want = cli_json(cli, ["validate", str(entry), "--json"])[0]
    got = cavoid.validate(str(entry))
    assert without_timing(got) == without_timing(want)
    assert got["validation"]["verdict"] == "proved"
    # A Scenario read from the entry carries its recorded violation.
    again = cavoid.validate(cavoid.Scenario.from_file(entry))
    assert without_timing(again) == without_timing(got)


def test_bracket_is_the_cli_bracket(cli):
    args = ["--hypothesis", "speed", "--budget", "6", "--scan", "1", "--refine", "0", "--horizon", "20"]
    want = cli_json(cli, ["bracket", "example-a", *args, "--json", "--no-save"])
    got = cavoid.bracket(
        "example-a", hypothesis="speed", budget=6, scan=1, refine=0, horizon=20.0
    )
    assert without_timing(got) == without_timing(want)
    with pytest.raises(cavoid.ScenarioError, match="hypothesis"):
        cavoid.bracket("example-a", hypothesis="courage")
