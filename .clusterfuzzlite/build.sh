#!/bin/bash -eu
# The same build as OSS-Fuzz's: the five targets, their seed corpora (corpus/<target>) and
# libFuzzer options, into $OUT.
exec "$SRC/cavoid/fuzz/oss-fuzz/build.sh"
