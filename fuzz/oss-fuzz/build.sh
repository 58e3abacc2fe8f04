#!/bin/bash -eu
# OSS-Fuzz / ClusterFuzzLite build script for cavoid's cargo-fuzz targets.
# For OSS-Fuzz, copy this directory to projects/cavoid in oss-fuzz (with project.yaml and
# Dockerfile); for ClusterFuzzLite, .clusterfuzzlite/build.sh runs this script. The fuzz crate
# builds the core without inari, so no GMP/m4.
# The same targets, seeds and libFuzzer options as `cargo fuzz run <target>` locally.
cd "$SRC/cavoid"
cargo fuzz build -O --debug-assertions
for t in adversarial_noise adversarial_init lipschitz lyapunov_rate scenario_json; do
  cp "fuzz/target/x86_64-unknown-linux-gnu/release/$t" "$OUT/"
  # The committed seed corpus (what `cargo fuzz run` copies into fuzz/corpus/<target> locally).
  (cd "corpus/$t" && zip -q -r "$OUT/${t}_seed_corpus.zip" .)
  # libFuzzer options (max_len: the length a local run uses).
  cp "fuzz/oss-fuzz/$t.options" "$OUT/"
done
