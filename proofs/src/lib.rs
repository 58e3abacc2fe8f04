//! `cavoid-proofs`: interval-arithmetic certificates of the paper's sufficient conditions.
//!
//! This crate is a placeholder for issue 3 (inari-based branch-and-bound proofs of Lemma 4.1,
//! the h-bounds, Theorem 5.1 and Corollary 5.1). It deliberately contains no claims yet: nothing
//! here certifies anything, and the core crate does not present any of its f64 design checks as
//! certificates.
