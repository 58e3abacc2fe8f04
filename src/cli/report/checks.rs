//! The text table of `check`: the design conditions evaluated in f64 (not certificates).

use crate::check;

pub(crate) fn print_checks(checks: &[check::Check]) {
    println!("\ndesign conditions, evaluated in f64 (NOT certificates):");
    for c in checks {
        let margin = if c.margin.is_finite() {
            format!("{:>12.6}", c.margin)
        } else {
            format!("{:>12}", "undefined")
        };
        println!(
            "  {:<26} {:<6} margin {margin}  {}",
            c.id,
            if c.holds { "holds" } else { "FAILS" },
            c.claim
        );
    }
}
