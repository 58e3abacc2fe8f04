"""The guide's Python chapter (docs/src/python.md), run as written: every ```python block in
order, in one namespace, from the repository root (the chapter reads scenarios/ and corpus/)."""

from __future__ import annotations

import os
import re

from conftest import REPO


def blocks(text: str):
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_every_python_block_of_the_chapter_runs(monkeypatch, capsys):
    text = (REPO / "docs" / "src" / "python.md").read_text()
    code = blocks(text)
    assert len(code) >= 6
    monkeypatch.chdir(REPO)
    before = set(os.listdir(REPO / "corpus" / "counterexamples"))
    ns: dict = {}
    for k, block in enumerate(code):
        exec(compile(block, f"docs/src/python.md block {k + 1}", "exec"), ns)
    out = capsys.readouterr().out
    # The values the chapter's comments state.
    assert "agents[2].mu must be > 0, got -1" in out
    assert "(12001, 4, 2) (12001, 6)" in out
    assert "proved" in out
    assert ns["rho"] == ns["run"].separation_robustness
    assert ns["ledger"]["all_hold"] is True
    assert ns["found"]["validation"]["verdict"] == "proved"
    assert ns["b"]["contradiction"] is False
    # Nothing was saved into the repository's corpus.
    assert set(os.listdir(REPO / "corpus" / "counterexamples")) == before


def test_the_readme_python_block_runs(monkeypatch):
    code = blocks((REPO / "README.md").read_text())
    assert code
    monkeypatch.chdir(REPO)
    ns: dict = {}
    for k, block in enumerate(code):
        exec(compile(block, f"README.md python block {k + 1}", "exec"), ns)
    assert ns["run"].q.shape == (12001, 4, 2)
