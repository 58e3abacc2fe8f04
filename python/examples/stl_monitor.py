"""Monitor Signal Temporal Logic requirements over a cavoid run with rtamt.

    python python/examples/stl_monitor.py [--mode sampled|continuous] [--seed S]

Prints the robustness of three requirements over Example A and cavoid's own separation
robustness (the two agree exactly: the signal contains the run's closest approach).
"""

import argparse

import cavoid
import cavoid.stl as stl


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("--scenario", default="example-a")
    p.add_argument("--mode", choices=["sampled", "continuous"], default="sampled")
    p.add_argument("--seed", type=int, default=None)
    a = p.parse_args()
    run = cavoid.simulate(a.scenario, mode=a.mode, seed=a.seed)
    s = run.summary
    r, big_r, horizon = s["r"], s["detection_radius"], s["horizon"]
    requirements = {
        "separation": f"always[0,{horizon}](dmin > {r})",
        "targets": f"eventually[0,{horizon / 2}](always(etarget < {big_r / 10}))",
        "input bound": f"always[0,{horizon}](uratio <= 1.0)",
    }
    for name, req in requirements.items():
        print(f"{name:12} {req:45} robustness {stl.robustness(run, req):+.9f}")
    print(f"{'cavoid':12} {'min_distance - r':45} robustness {run.separation_robustness:+.9f}")


if __name__ == "__main__":
    main()
