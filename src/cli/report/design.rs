//! The line `design` prints on standard error: the chosen parameters and whether the written
//! scenario is certified.

use crate::design::Synthesis;

/// The design's parameters and certify's verdict, on standard error (the scenario itself goes
/// to standard output or `--out`).
pub(crate) fn print_design(syn: &Synthesis) {
    eprintln!(
        "design ({:?}): epsilon = {}, r = {}, h = {}, alpha_i = {} (sum {:.6} of budget {:.6}); certify: {}",
        syn.variant, syn.epsilon, syn.r, syn.h, syn.alpha, syn.alpha_sum, syn.alpha_budget,
        if syn.all_hold {
            "CERTIFIED (Theorem 5.1 / Corollary 5.1 applies to the written file)".to_string()
        } else if syn.design_holds {
            format!("the design is certified, but NOT the file: not holding {} (from the specification)", syn.not_holding.join(", "))
        } else {
            format!("NOT CERTIFIED: not holding {}", syn.not_holding.join(", "))
        }
    );
}
