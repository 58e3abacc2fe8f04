# ClusterFuzzLite (https://google.github.io/clusterfuzzlite/): the fuzz targets of fuzz/, built
# with cargo fuzz (AddressSanitizer, the only sanitizer for Rust). See docs/src/fuzzing.md.
language: rust
