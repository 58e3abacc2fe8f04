"""The cost of a Python call over the Rust library: Example A, sampled loop, 120 s.

    python python/benches/call_overhead.py [--reps 200] [--cli target/release/cavoid]

For each call the library's own time of the simulation (the summary's `wall_time_s`, measured
inside `cavoid::sim::simulate_with`) is taken side by side with the call's wall-clock time in
Python, so the difference is what the binding adds: validating the scenario with the
overrides, the worker thread that releases the GIL, the JSON summary, the numpy arrays (and
recording the frames they hold). With --cli, a subprocess per call (`cavoid simulate example-a
--mode sampled --json`) is timed too: what a script pays without the package.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics as st
import subprocess
import time

import cavoid


def median_ms(v):
    return 1e3 * st.median(v)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=200)
    p.add_argument("--cli", default=None, help="a cavoid binary to time per subprocess")
    a = p.parse_args()
    s = cavoid.Scenario.example_a()
    rows = []
    for label, kw in [
        ("summary only (record_every=None)", dict(record_every=None)),
        ("summary + arrays of 12,001 samples (record_every=1)", dict(record_every=1)),
    ]:
        cavoid.simulate(s, mode="sampled", **kw)  # warm up
        total, lib = [], []
        for _ in range(a.reps):
            t0 = time.perf_counter()
            run = cavoid.simulate(s, mode="sampled", **kw)
            total.append(time.perf_counter() - t0)
            lib.append(run.summary["wall_time_s"])
        over = [x - y for x, y in zip(total, lib)]
        rows.append((label, median_ms(total), median_ms(lib), median_ms(over)))
    if a.cli:
        sub = []
        for _ in range(max(20, a.reps // 10)):
            t0 = time.perf_counter()
            out = subprocess.run(
                [a.cli, "simulate", "example-a", "--mode", "sampled", "--json"],
                capture_output=True, check=False,
            )
            json.loads(out.stdout)
            sub.append(time.perf_counter() - t0)
        rows.append(("a CLI subprocess per call (--json)", median_ms(sub), float("nan"), float("nan")))
    print(f"Example A, sampled, 120 s (12,000 periods); {a.reps} calls each; medians")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {__import__('numpy').__version__}")
    print()
    print("| call | Python call (ms) | library simulate (ms) | overhead (ms) | overhead |")
    print("|---|---|---|---|---|")
    for label, tot, lib, over in rows:
        rel = f"{100 * over / lib:.1f} %" if lib == lib else ""
        libs = f"{lib:.3f}" if lib == lib else ""
        overs = f"{over:.3f}" if over == over else ""
        print(f"| {label} | {tot:.3f} | {libs} | {overs} | {rel} |")


if __name__ == "__main__":
    main()
