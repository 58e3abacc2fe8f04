#!/usr/bin/env bash
# Planted-defect benchmark: for each stress mode, libFuzzer runs of the `planted` target with and
# without the robustness feedback; executions and seconds to the first confirmed violation.
# Usage: fuzz/bench_planted.sh [seconds_cap] [seeds...]   (after `cargo fuzz build planted`)
# JOBS=2 runs the with/without pair in parallel (default 1: one run at a time). MODES overrides
# the list of stress modes. Results: fuzz/bench-planted.tsv (one row per run); a found input is
# kept as fuzz/bench-planted/<mode>-<feedback>-<seed>.crash.
set -u
cd "$(dirname "$0")"
cap=${1:-60}; shift || true
seeds=${*:-1 2 3 4 5}
jobs=${JOBS:-1}
modes=${MODES:-theta_wrong_sign noise_above_delta sampled_data measurement_delay eps_zero_with_noise r_below_condition_i alpha_above_budget separation_below_r speed_above_eta}
bin=target/x86_64-unknown-linux-gnu/release/planted
out=bench-planted.tsv
mkdir -p bench-planted
echo -e "stress\tfeedback\tseed\tfound\texecs\tseconds\tkind" > $out
one() {
  local st=$1 fb=$2 seed=$3 d
  d=$(mktemp -d)
  local t0=$(date +%s.%N)
  CAVOID_PLANTED=$st CAVOID_FUZZ_FEEDBACK=$fb $bin -seed=$seed -max_total_time=$cap \
    -print_final_stats=1 -artifact_prefix=$d/ $d ../corpus/adversarial_init > $d/log 2>&1
  local t1=$(date +%s.%N)
  local found=0 kind=-
  if ls $d/crash-* >/dev/null 2>&1; then
    found=1
    cp "$(ls $d/crash-* | head -1)" bench-planted/$st-$fb-$seed.crash
    kind=$(grep -oE 'confirmed [A-Za-z]+ violation' $d/log | head -1 | cut -d' ' -f2)
  fi
  local execs=$(grep -oE 'stat::number_of_executed_units: [0-9]+' $d/log | grep -oE '[0-9]+$')
  echo -e "$st\t$fb\t$seed\t$found\t${execs:-0}\t$(echo "$t1 - $t0" | bc)\t$kind" >> $out
  rm -rf $d
}
for st in $modes; do
  for seed in $seeds; do
    if [ "$jobs" -ge 2 ]; then
      one $st 1 $seed & one $st 0 $seed; wait
    else
      one $st 1 $seed; one $st 0 $seed
    fi
  done
done
