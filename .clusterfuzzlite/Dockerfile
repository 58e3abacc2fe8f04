# The builder image has nightly Rust and cargo-fuzz. ClusterFuzzLite builds from the checked-out
# repository (the build context is its root), so the source is copied, not cloned. The fuzz crate
# builds cavoid without the CLI and without inari, so no GMP, MPFR or m4 is needed.
FROM gcr.io/oss-fuzz-base/base-builder-rust
COPY . $SRC/cavoid
WORKDIR $SRC/cavoid
COPY .clusterfuzzlite/build.sh $SRC/
