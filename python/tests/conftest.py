"""Shared fixtures: the command-line tool the package is compared with, and JSON comparison
that leaves out wall-clock measurements (the only fields two runs may differ in)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, List

import pytest

REPO = Path(__file__).resolve().parents[2]

# Fields that measure wall-clock time or speed; everything else must agree bit for bit.
TIMING = {"wall_time_s", "seconds", "elapsed"}


def is_timing(key: str) -> bool:
    return key in TIMING or key.endswith("_per_second") or key.endswith("_seconds")


def without_timing(v: Any) -> Any:
    """`v` with every timing field removed, recursively."""
    if isinstance(v, dict):
        return {k: without_timing(x) for k, x in v.items() if not is_timing(k)}
    if isinstance(v, list):
        return [without_timing(x) for x in v]
    return v


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `cavoid` binary: $CAVOID_CLI, else this checkout's, built with `cargo build` (a no-op
    when it is up to date)."""
    given = os.environ.get("CAVOID_CLI")
    if given:
        p = Path(given)
        assert p.is_file(), f"CAVOID_CLI={given} is not a file"
        return p
    if shutil.which("cargo") is None:
        pytest.skip("no cargo to build the command-line tool (set CAVOID_CLI)")
    subprocess.run(
        ["cargo", "build", "--quiet", "--bin", "cavoid"], cwd=REPO, check=True
    )
    return REPO / "target" / "debug" / "cavoid"


def run_cli(cli: Path, args: List[str], cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True)


def cli_json(cli: Path, args: List[str], cwd: Path = REPO, codes=(0, 1)) -> Any:
    r = run_cli(cli, args, cwd)
    assert r.returncode in codes, f"cavoid {' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    return json.loads(r.stdout)
