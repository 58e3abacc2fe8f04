"""PSY-TaLiRo falsification of Example A's separation, cavoid vs a pure-numpy model.

Runs the stress case of ``examples/psytaliro_falsify.py`` (the same optimizer, seed and budget)
with each model plugged into ``cavoid.psytaliro`` and prints a markdown table: simulations per
second, the time of one evaluation split into the simulation and the rest (trace building and the
RTAMT robustness, staliro's bookkeeping), the number of simulations to the first violation and the
least robustness found. The two models simulate the same closed loop (tests/test_numpy_model.py),
so with one seed they see the same samples and must report the same first violation.

Usage (pin to one core on a shared machine; repetitions alternate the models)::

    taskset -c 1 python benches/psytaliro_models.py --seed 1 --budget 300 --repeat 3
    python benches/psytaliro_models.py --models cavoid,numpy,cli --cli /path/to/cavoid

Models: ``cavoid`` (``cavoid.simulate``, the extension), ``numpy``
(``examples/numpy_closed_loop.py``), ``cli`` (the ``cavoid`` binary through a subprocess and its
CSV trace: ``--cli`` or ``$CAVOID_CLI``).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "examples"))

import psytaliro_falsify as pf  # noqa: E402


class Timed:
    """A simulator wrapper that adds up the time spent simulating."""

    def __init__(self, inner):
        self.inner = inner
        self.seconds = 0.0

    def __call__(self, d):
        t0 = time.perf_counter()
        try:
            return self.inner(d)
        finally:
            self.seconds += time.perf_counter() - t0


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="cavoid,numpy", help="comma-separated: cavoid,numpy,cli")
    ap.add_argument("--optimizer", choices=["random", "annealing"], default="random")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--budget", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=1, help="runs per model (medians reported)")
    ap.add_argument("--trace-every", type=int, default=1)
    ap.add_argument("--cli", help="cavoid binary for the cli model")
    a = ap.parse_args(argv)
    models = [m.strip() for m in a.models.split(",") if m.strip()]
    adapter = pf.load_adapter()

    results: dict[str, list[dict]] = {m: [] for m in models}
    errors: dict[str, str] = {}
    load_before = load()
    for _ in range(a.repeat):
        for m in models:  # alternate the models within each repetition
            if m in errors:
                continue
            try:
                sim = Timed(pf.simulator(m, adapter, a.cli))
            except Exception as e:  # e.g. the extension is not built
                errors[m] = f"{type(e).__name__}: {e}"
                continue
            out = pf.falsify(model=m, optimizer_kind=a.optimizer, budget=a.budget, seed=a.seed,
                             trace_every=a.trace_every, simulate=sim)
            out["sim_s"] = sim.seconds
            results[m].append(out)
    load_after = load()

    case = pf.PLANTED
    print(f"PSY-TaLiRo {a.optimizer} search, seed {a.seed}, budget {a.budget}, "
          f"{a.repeat} run(s) per model; stress case: |d_ij| <= {case['noise_radius']} m, "
          f"{case['knots']} knots over {case['horizon']} s, initial offsets +-"
          f"{case['position_box']} m, sampled loop T_s = 0.01 s, trace every {a.trace_every} "
          f"sample(s).")
    print(f"Machine: {platform.machine()}, {os.cpu_count()} cores, affinity "
          f"{sorted(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else 'n/a'}; "
          f"load average before {load_before}, after {load_after}.")
    print()
    print("| model | simulations/s | ms per evaluation: simulate + rest | "
          "simulations to first violation | robustness found |")
    print("|---|---:|---:|---:|---:|")
    rates = {}
    for m in models:
        if m in errors:
            print(f"| {m} | unavailable ({errors[m]}) | | | |")
            continue
        rs = results[m]
        rate = statistics.median(r["sims_per_s"] for r in rs)
        rates[m] = rate
        sim_ms = statistics.median(1e3 * r["sim_s"] / r["simulations"] for r in rs)
        all_ms = statistics.median(1e3 * r["wall_s"] / r["simulations"] for r in rs)
        firsts = sorted({r["first_violation"] for r in rs}, key=lambda x: (x is None, x))
        first = ", ".join("none" if f is None else str(f) for f in firsts)
        rob = ", ".join(sorted({f"{r['robustness']:.6g}" for r in rs}))
        print(f"| {m} | {rate:.2f} | {sim_ms:.1f} + {all_ms - sim_ms:.1f} | {first} | {rob} |")
    if "cavoid" in rates and "numpy" in rates:
        print()
        print(f"cavoid / numpy simulations per second: {rates['cavoid'] / rates['numpy']:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
