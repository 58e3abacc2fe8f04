//! The integration tests that run in seconds, one module per subject, in one binary (one link):
//! `cargo test --test suite`, or `cargo test --test suite <module>::` for one subject. The slow
//! searches are in `tests/search/`.

mod support;

mod architecture;
mod certify_classes;
mod cli;
mod controllers;
mod corpus_replay;
mod cross_check;
mod doc_links;
mod error_messages;
mod fuzz_setup;
mod guide;
mod hostile_input;
mod large_scenarios;
mod law_registry;
mod my_controller_example;
mod numeric_limits;
mod output_files;
mod paper_examples;
mod properties;
mod reports;
mod robustness;
mod schema;
mod search_budget;
mod shard_merge;
mod simulator;
mod validated_replay;
mod verdict_only;
