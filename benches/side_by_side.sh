#!/bin/bash
# Two cavoid binaries side by side: each run alternately REPS times with the same arguments;
# prints the median (and range) of the simulator's own `agent_steps_per_second` and the ratio
# NEW / OLD. Build OLD in a worktree of the commit to compare against.
#
#   benches/side_by_side.sh OLD NEW REPS simulate scenarios/paper_example_a.json --json
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: $0 OLD_BINARY NEW_BINARY REPS ARGS... (ARGS must make cavoid print JSON)" >&2
    exit 2
fi
old=$1
new=$2
reps=$3
shift 3
for _ in $(seq "$reps"); do
    for b in "$old" "$new"; do
        "$b" "$@" | python3 -c "import json, sys; print(sys.argv[1], json.load(sys.stdin)['agent_steps_per_second'])" "$b"
    done
done | python3 -c "
import statistics as st, sys
runs = {}
for line in sys.stdin:
    b, v = line.rsplit(' ', 1)
    runs.setdefault(b, []).append(float(v))
(old, a), (new, b) = runs.items()
for name, v in ((old, a), (new, b)):
    print(f'{name}: median {st.median(v):.4g} agent-steps/s over {len(v)} runs (min {min(v):.4g}, max {max(v):.4g})')
print(f'ratio new/old: {st.median(b) / st.median(a):.2f}')
"
