//! The text report of `certify`: the hypothesis ledger of Theorem 5.1 (Corollary 5.1), the
//! derivation steps, the Lipschitz constants and the verdict.

/// A certified enclosure as text; `-` when it is undefined (NaN).
fn fmt_iv(m: [f64; 2]) -> String {
    if m[0].is_nan() || m[1].is_nan() {
        return "-".into();
    }
    format!("[{:.6e}, {:.6e}]", m[0], m[1])
}

/// The ledger, the derivation steps and the verdict as text.
pub(crate) fn print_certificate(rep: &cavoid_proofs::CertifyReport) {
    use cavoid_proofs::{Scope, Verdict};
    println!(
        "hypothesis ledger of {} ({:?} route{}; interval arithmetic, outward rounding)",
        match rep.theorem {
            cavoid_proofs::Theorem::Theorem51 => "Theorem 5.1",
            cavoid_proofs::Theorem::Corollary51 => "Corollary 5.1 (Delta = 0)",
        },
        rep.variant,
        if rep.variant == cavoid_proofs::Variant::Both {
            "s"
        } else {
            ""
        }
    );
    let row = |c: &cavoid_proofs::Certificate| {
        let v = match c.verdict {
            Verdict::Holds => "holds",
            Verdict::Fails => "FAILS",
            Verdict::Undecided => "UNDECIDED",
        };
        let agent = c
            .agent
            .map(|a| (a + 1).to_string())
            .unwrap_or_else(|| "-".into());
        println!(
            "  {:<32} {:>5} {:<8} {:<9} {:<32} {}  [{}]",
            c.id,
            agent,
            match c.scope {
                Scope::Design => "design",
                Scope::Scenario => "file",
            },
            v,
            fmt_iv(c.margin),
            c.claim,
            c.paper_ref
        );
    };
    println!(
        "  {:<32} {:>5} {:<8} {:<9} {:<32} claim  [paper]",
        "hypothesis", "agent", "scope", "verdict", "certified margin"
    );
    for c in &rep.ledger {
        row(c);
    }
    println!("\nthe paper's derivation steps (reported; not part of the verdict):");
    for c in &rep.derivation_steps {
        row(c);
    }
    let l = &rep.lipschitz;
    println!(
        "Lipschitz constant: paper (7) {}, tight {} (closed form max(1/(r-Delta), 1/h, 1/(R_Delta-h)) = {}), paper/tight = {}",
        fmt_iv(l.paper),
        fmt_iv(l.tight),
        fmt_iv(l.tight_closed_form),
        fmt_iv(l.ratio_paper_over_tight)
    );
    for b in &rep.beta {
        println!(
            "beta agent {}: certified sup |grad V^o| in {}, stated {}",
            b.agent + 1,
            fmt_iv(b.certified),
            b.stated
        );
    }
    if let Some(hb) = &rep.h_bounds {
        println!("admissible h (min(L2a, L2b) <= L_bar, r < h < R_Delta): {:?}; printed [h_lower, h_upper]: {:?}", hb.admissible, hb.printed);
        println!("admissible h, tight constant: {:?}", hb.admissible_tight);
    }
    if let Some(sr) = &rep.smallest_r {
        println!(
            "smallest certified r: paper {}, tight {}",
            fmt_iv(sr.paper),
            fmt_iv(sr.tight)
        );
    }
    println!(
        "work: {} boxes in {:.3} s ({:.0} boxes/s)",
        rep.work.boxes, rep.work.seconds, rep.work.boxes_per_second
    );
    println!(
        "design hypotheses hold: {}; this file's hypotheses (initial state, sensing, loop) hold: {}",
        rep.design_holds, rep.scenario_holds
    );
    if rep.all_hold {
        println!(
            "CERTIFIED: {} applies to this design and this file.",
            match rep.theorem {
                cavoid_proofs::Theorem::Theorem51 => "Theorem 5.1",
                cavoid_proofs::Theorem::Corollary51 => "Corollary 5.1",
            }
        );
    } else {
        println!("NOT CERTIFIED: not holding: {}", rep.not_holding.join(", "));
    }
    println!("\n{}", rep.about);
}
