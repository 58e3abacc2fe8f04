#!/usr/bin/env bash
# Planted-defect benchmark: for each stress mode, libFuzzer runs of the `planted` target with and
# without the robustness feedback; executions and seconds to the first confirmed violation.
# Usage: fuzz/bench_planted.sh [seconds_cap] [seeds...]   (after `cargo +nightly fuzz build planted`)
set -u
cd "$(dirname "$0")"
cap=${1:-40}; shift || true
seeds=${*:-1 2}
bin=target/x86_64-unknown-linux-gnu/release/planted
out=bench-planted.tsv
echo -e "stress\tfeedback\tseed\tfound\texecs\tseconds" > $out
one() {
  local st=$1 fb=$2 seed=$3 d
  d=$(mktemp -d)
  local t0=$(date +%s.%N)
  CAVOID_PLANTED=$st CAVOID_FUZZ_FEEDBACK=$fb $bin -seed=$seed -max_total_time=$cap -artifact_prefix=$d/ $d ../corpus/adversarial_init > $d/log 2>&1
  local t1=$(date +%s.%N)
  local found=0; ls $d/crash-* >/dev/null 2>&1 && found=1
  local execs=$(grep -oE '^#[0-9]+' $d/log | tail -1 | tr -d '#')
  echo -e "$st\t$fb\t$seed\t$found\t${execs:-0}\t$(echo "$t1 - $t0" | bc)" >> $out
  rm -rf $d
}
for st in theta_wrong_sign noise_above_delta sampled_data measurement_delay eps_zero_with_noise r_below_condition_i alpha_above_budget separation_below_r speed_above_eta; do
  for seed in $seeds; do
    one $st 1 $seed & one $st 0 $seed; wait
  done
done
