"""The extension is built from python/Cargo.lock, the CLI from Cargo.lock: every crate they
share is at a version the CLI's build uses (the same serde_json prints the same digits, the
same libm gives the same bits), so `cargo update` at the top cannot quietly drift the two."""

from __future__ import annotations

import collections

import pytest

from conftest import REPO

tomllib = pytest.importorskip("tomllib")


def versions(path):
    out = collections.defaultdict(set)
    for p in tomllib.loads(path.read_text())["package"]:
        out[p["name"]].add(p["version"])
    return out


def test_shared_crates_have_the_clis_versions():
    cli = versions(REPO / "Cargo.lock")
    ext = versions(REPO / "python" / "Cargo.lock")
    shared = cli.keys() & ext.keys()
    assert {"cavoid", "serde_json", "inari", "nalgebra", "rand"} <= shared
    drift = {k: (sorted(cli[k]), sorted(ext[k])) for k in shared if not ext[k] <= cli[k]}
    assert not drift, f"python/Cargo.lock differs from Cargo.lock (cli, extension): {drift}"
