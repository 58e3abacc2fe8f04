"""Falsify Example A's separation with PSY-TaLiRo, in the sampled loop.

The requirement is Theorem 5.1's claim ``always (dmin > r)`` (r = 3.67 m), monitored by
staliro's RTAMT specification over the trace of ``cavoid.psytaliro``. Inside the theorem's
hypotheses (|d_ij| <= Delta = 0.15 m) there is nothing to find, so the default search is the
**stress case**, where violations are known to exist:

* sensing errors d_ij for every ordered pair, |d_ij| <= 14 m (about 93 Delta): a neighbour sensed
  more than its true distance away, roughly along the line to it, turns the avoidance term (6)
  from a repulsion into an attraction;
* 6 knots over a 60 s horizon (errors held 10 s each), the initial positions offset within
  +-1 m per axis.

Uniform random search finds a violation in this space at about one sample in 40 to 60.

Usage::

    python psytaliro_falsify.py --budget 200 --seed 1 --model cavoid
    python psytaliro_falsify.py --budget 5              # smoke test
    python psytaliro_falsify.py --model numpy --optimizer annealing
    python psytaliro_falsify.py --model cli --cli /path/to/cavoid

``--model cavoid`` runs ``cavoid.simulate`` (the Python extension); ``numpy`` the pure-numpy model
of ``numpy_closed_loop.py``; ``cli`` the ``cavoid`` binary through a subprocess (``--cli`` or
``$CAVOID_CLI``). It prints the least robustness found, the number of simulations to the first
violation and the simulations per second (``--json`` prints them as one JSON object).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
EXAMPLE_A = os.path.join(REPO, "scenarios", "paper_example_a.json")

#: The stress case (see the module docs).
PLANTED = {"noise_radius": 14.0, "horizon": 60.0, "knots": 6, "position_box": 1.0}


def load_adapter():
    """``cavoid.psytaliro``; without the built extension (``import cavoid`` fails), the same
    file loaded on its own (it imports cavoid only for the native simulator)."""
    try:
        from cavoid import psytaliro

        return psytaliro
    except ImportError:
        path = os.path.join(HERE, "..", "cavoid", "psytaliro.py")
        spec = importlib.util.spec_from_file_location("cavoid_psytaliro", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod
        spec.loader.exec_module(mod)
        return mod


def load_numpy_model():
    """``numpy_closed_loop`` from this directory."""
    sys.path.insert(0, HERE)
    import numpy_closed_loop

    return numpy_closed_loop


def simulator(kind: str, adapter, cli: str | None):
    """The ``simulate=`` callable of the adapter for ``--model``."""
    if kind == "cavoid":
        return adapter.native_simulator()
    if kind == "numpy":
        return load_numpy_model().simulate
    if kind == "cli":
        return adapter.cli_simulator(cli)
    raise ValueError(f"--model: cavoid, numpy or cli; got {kind!r}")


def optimizer(kind: str):
    """A staliro optimizer that stops at the first negative robustness."""
    from staliro.optimizers import DualAnnealing, UniformRandom

    if kind == "random":
        return UniformRandom(min_cost=0.0)
    if kind == "annealing":
        return DualAnnealing(min_cost=0.0)
    raise ValueError(f"--optimizer: random or annealing; got {kind!r}")


def falsify(*, model: str = "cavoid", optimizer_kind: str = "random", budget: int = 200,
            seed: int = 1, scenario: str = EXAMPLE_A, cli: str | None = None,
            trace_every: int = 1, simulate=None, **case) -> dict:
    """One staliro run on the stress case (``case`` overrides its fields); returns the figures
    (``robustness``: least cost found, ``first_violation``: 1-based simulation count or None,
    ``simulations``, ``wall_s``, ``sims_per_s``) and the counterexample scenario, if any."""
    from staliro import staliro

    adapter = load_adapter()
    params = {**PLANTED, **case}
    with open(scenario, encoding="utf-8") as f:
        base = json.load(f)
    m = adapter.blackbox(base, trace_every=trace_every,
                         simulate=simulate or simulator(model, adapter, cli), **params)
    spec = adapter.separation_requirement(m)
    opts = adapter.options(m, iterations=budget, seed=seed)
    t0 = time.perf_counter()
    runs = staliro(m, spec, optimizer(optimizer_kind), opts)
    wall = time.perf_counter() - t0
    evs = runs[0].evaluations
    best = min(evs, key=lambda e: e.cost)
    first = adapter.first_violation(runs[0])
    return {
        "model": model,
        "optimizer": optimizer_kind,
        "seed": seed,
        "budget": budget,
        "case": params,
        "robustness": float(best.cost),
        "first_violation": first,
        "simulations": len(evs),
        "wall_s": wall,
        "sims_per_s": len(evs) / wall,
        "counterexample": evs[first - 1].extra.model.scenario if first else None,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Falsify Example A's separation with PSY-TaLiRo.")
    ap.add_argument("--budget", type=int, default=200, help="simulations at most (default 200)")
    ap.add_argument("--seed", type=int, default=1, help="staliro's seed, > 0 (default 1)")
    ap.add_argument("--model", choices=["cavoid", "numpy", "cli"], default="cavoid")
    ap.add_argument("--optimizer", choices=["random", "annealing"], default="random")
    ap.add_argument("--scenario", default=EXAMPLE_A, help="scenario file (default Example A)")
    ap.add_argument("--cli", help="cavoid binary for --model cli (default $CAVOID_CLI, cavoid)")
    ap.add_argument("--noise-radius", type=float, default=PLANTED["noise_radius"])
    ap.add_argument("--horizon", type=float, default=PLANTED["horizon"])
    ap.add_argument("--knots", type=int, default=PLANTED["knots"])
    ap.add_argument("--position-box", type=float, default=PLANTED["position_box"])
    ap.add_argument("--trace-every", type=int, default=1,
                    help="samples per trace point (window minima; default 1)")
    ap.add_argument("--save", help="write the first counterexample scenario to this file")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = ap.parse_args(argv)
    out = falsify(model=a.model, optimizer_kind=a.optimizer, budget=a.budget, seed=a.seed,
                  scenario=a.scenario, cli=a.cli, trace_every=a.trace_every,
                  noise_radius=a.noise_radius, horizon=a.horizon, knots=a.knots,
                  position_box=a.position_box)
    cex = out.pop("counterexample")
    if a.save and cex is not None:
        with open(a.save, "w", encoding="utf-8") as f:
            json.dump(cex, f, indent=1)
    if a.json:
        print(json.dumps(out))
    else:
        first = out["first_violation"]
        print(f"model {out['model']}, optimizer {out['optimizer']}, seed {out['seed']}, "
              f"budget {out['budget']}")
        print(f"robustness found: {out['robustness']:.6g} "
              f"({'violation' if out['robustness'] < 0 else 'no violation'})")
        print(f"simulations to first violation: {first if first else 'none'} "
              f"(of {out['simulations']} run)")
        print(f"simulations per second: {out['sims_per_s']:.2f} "
              f"({out['simulations']} in {out['wall_s']:.2f} s)")
        if a.save and cex is not None:
            print(f"counterexample written to {a.save} (cavoid simulate {a.save})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
