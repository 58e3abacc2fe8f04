#!/usr/bin/env python3
"""Summarize fuzz/bench-planted.tsv (from bench_planted.sh): per stress mode, with and without the
robustness feedback, runs that found a confirmed violation, median executions and seconds to it
(over the runs that found one), and the violation kinds."""
import csv, statistics, sys
from collections import defaultdict
path = sys.argv[1] if len(sys.argv) > 1 else "fuzz/bench-planted.tsv"
rows = list(csv.DictReader(open(path), delimiter="\t"))
g = defaultdict(list)
for r in rows:
    g[(r["stress"], r["feedback"])].append(r)
modes = list(dict.fromkeys(r["stress"] for r in rows))
def cell(rs):
    f = [r for r in rs if r["found"] == "1"]
    if not f:
        return f"0/{len(rs)}"
    e = statistics.median(int(r["execs"]) for r in f)
    s = statistics.median(float(r["seconds"]) for r in f)
    return f"{len(f)}/{len(rs)}: {e:.0f} / {s:.1f} s"
print("| planted defect | with feedback: found, median execs / s | without: found, median execs / s | kinds |")
print("|---|---|---|---|")
for m in modes:
    kinds = sorted({r["kind"] for r in g[(m, "1")] + g[(m, "0")] if r["kind"] != "-"})
    print(f"| `{m}` | {cell(g[(m, '1')])} | {cell(g[(m, '0')])} | {', '.join(kinds)} |")
