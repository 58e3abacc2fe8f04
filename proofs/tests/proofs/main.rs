//! The proofs crate's integration tests, one module per subject, in one binary (one link):
//! `cargo test -p cavoid-proofs --test proofs`, or `... --test proofs <module>::` for one.

mod common;

mod canaries;
mod certificate_classes;
mod enclosure_edges;
mod lemma_4_1;
mod objective_and_theorem;
mod thresholds;
