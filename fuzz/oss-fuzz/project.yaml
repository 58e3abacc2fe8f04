homepage: "https://example.invalid/cavoid"
language: rust
primary_contact: "cavoid maintainers"
sanitizers:
  - address
fuzzing_engines:
  - libfuzzer
main_repo: "https://example.invalid/cavoid.git"
