//! The integration tests that run in seconds, one module per subject, in one binary (one link):
//! `cargo test --test suite`, or `cargo test --test suite <module>::` for one subject. The slow
//! searches are in `tests/search/`.

mod certify_classes;
mod cli;
mod controllers;
mod corpus_replay;
mod cross_check;
mod fuzz_setup;
mod hardening;
mod hostile_input;
mod my_controller_example;
mod paper_examples;
mod properties;
mod robustness;
mod simulator;
mod verdict_only;
