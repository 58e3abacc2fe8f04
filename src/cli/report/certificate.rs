//! The text report of `certify` (and of the audit): the verdict of Theorem 5.1 (Corollary 5.1)
//! first, then the entries of the hypothesis ledger that do not hold, then the rest grouped by
//! hypothesis with agents collapsed, the derivation steps, the constants and what a certificate
//! is about; within [`WIDTH`](super::wrap::WIDTH) columns. `--verbose` prints the full per-agent ledger instead.

use super::wrap::{agent_ranges, labelled, say};
use cavoid_proofs::{Certificate, CertifyReport, Route, Scope, Theorem, Variant, Verdict};

/// A certified enclosure as text; `-` when it is undefined (NaN).
fn fmt_iv(m: [f64; 2]) -> String {
    if m[0].is_nan() || m[1].is_nan() {
        return "-".into();
    }
    format!("[{:.6e}, {:.6e}]", m[0], m[1])
}

fn theorem_name(t: Theorem) -> &'static str {
    match t {
        Theorem::Theorem51 => "Theorem 5.1",
        Theorem::Corollary51 => "Corollary 5.1",
    }
}

fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Holds => "holds",
        Verdict::Fails => "FAILS",
        Verdict::Undecided => "UNDECIDED",
    }
}

fn route_name(r: Route) -> &'static str {
    match r {
        Route::Paper => "paper, the printed constant (7)",
        Route::Tight => "tight, the certified tight constant",
    }
}

/// Entries of one hypothesis with the same verdict (and, for entries that do not hold, the same
/// certified margin), their agents collapsed.
struct Group<'a> {
    first: &'a Certificate,
    agents: Vec<usize>,
    least_margin: f64,
}

impl Group<'_> {
    /// `initial_speed, agents 1-4`, `lemma_4_1`.
    fn label(&self) -> String {
        match self.agents.len() {
            0 => self.first.id.clone(),
            1 => format!("{}, agent {}", self.first.id, self.agents[0]),
            _ => format!("{}, agents {}", self.first.id, agent_ranges(&self.agents)),
        }
    }
}

fn groups<'a>(entries: impl Iterator<Item = &'a Certificate>, by_margin: bool) -> Vec<Group<'a>> {
    let mut out: Vec<Group<'a>> = Vec::new();
    for c in entries {
        let same = |g: &Group<'_>| {
            g.first.id == c.id
                && g.first.verdict == c.verdict
                && g.first.scope == c.scope
                && g.first.route == c.route
                && (!by_margin
                    || (g.first.margin[0].to_bits() == c.margin[0].to_bits()
                        && g.first.margin[1].to_bits() == c.margin[1].to_bits()))
        };
        let lo = c.margin[0];
        match out.iter_mut().find(|g| same(g)) {
            Some(g) => {
                g.agents.extend(c.agent.map(|a| a + 1));
                if lo < g.least_margin || g.least_margin.is_nan() {
                    g.least_margin = lo;
                }
            }
            None => out.push(Group {
                first: c,
                agents: c.agent.map(|a| a + 1).into_iter().collect(),
                least_margin: lo,
            }),
        }
    }
    for g in &mut out {
        g.agents.sort_unstable();
    }
    out
}

/// One entry that does not hold: its label, verdict and margin, then its claim wrapped under it.
fn print_failing(g: &Group<'_>) {
    let same = if g.agents.len() > 1 { " (each)" } else { "" };
    say(
        "  ",
        "      ",
        &format!(
            "{}: {}, margin {}{same}",
            g.label(),
            verdict_word(g.first.verdict),
            fmt_iv(g.first.margin)
        ),
    );
    say(
        "      ",
        "      ",
        &format!("{}  [{}]", g.first.claim, g.first.paper_ref),
    );
}

/// One line per group of entries that hold: `  initial_speed, agents 1-4   holds   least margin ...`.
fn print_holding(g: &Group<'_>) {
    let least = if g.least_margin.is_nan() {
        String::new()
    } else {
        // -0 (an equality that holds exactly) reads as 0.
        format!("least margin {:.6e}", g.least_margin + 0.0)
    };
    let line = format!(
        "  {:<44} {:<9} {least}",
        g.label(),
        verdict_word(g.first.verdict)
    );
    println!("{}", line.trim_end());
}

/// The ledger's title: the theorem, the routes, the arithmetic.
fn print_title(rep: &CertifyReport) {
    // Corollary 5.1 has one proof; Theorem 5.1 a paper and a tight route.
    let routes = match (rep.theorem, rep.variant) {
        (Theorem::Corollary51, _) => "",
        (_, Variant::Both) => "both routes; ",
        (_, Variant::Paper) => "the paper's route; ",
        (_, Variant::Tight) => "the tight route; ",
    };
    say(
        "",
        "  ",
        &format!(
            "hypothesis ledger of {}{} ({routes}interval arithmetic, outward rounding)",
            theorem_name(rep.theorem),
            if rep.theorem == Theorem::Corollary51 {
                " (Delta = 0)"
            } else {
                ""
            }
        ),
    );
}

/// The entries that do not hold and decide the verdict.
fn deciding_failures(rep: &CertifyReport) -> Vec<&Certificate> {
    rep.ledger
        .iter()
        .filter(|c| c.verdict != Verdict::Holds && rep.decides(c))
        .collect()
}

/// `CERTIFIED: ...`, or `NOT CERTIFIED: ...` with how many entries fail and which ids.
fn print_headline(rep: &CertifyReport) {
    if rep.all_hold {
        say(
            "",
            "  ",
            &format!(
                "CERTIFIED: {} applies to this design and this file{}.",
                theorem_name(rep.theorem),
                rep.route
                    .map(|r| format!(" (route: {})", route_name(r)))
                    .unwrap_or_default()
            ),
        );
    } else {
        let deciding = deciding_failures(rep);
        let undecided = deciding
            .iter()
            .filter(|c| c.verdict == Verdict::Undecided)
            .count();
        say(
            "",
            "  ",
            &format!(
                "NOT CERTIFIED: {} entries fail and {undecided} are undecided, in: {}",
                deciding.len() - undecided,
                rep.not_holding.join(", ")
            ),
        );
        println!(
            "  design hypotheses hold: {}; this file's (initial state, sensing, loop): {}",
            rep.design_holds, rep.scenario_holds
        );
    }
}

/// The verdict and every entry that does not hold: what a reader needs first.
pub(crate) fn print_verdict(rep: &CertifyReport) {
    print_title(rep);
    print_headline(rep);
    let deciding = deciding_failures(rep);
    if !deciding.is_empty() {
        println!("\nentries that do not hold:");
        for g in groups(deciding.into_iter(), true) {
            print_failing(&g);
        }
    }
}

/// Everything after the verdict: the entries that hold grouped by hypothesis, the other route's
/// entries, the derivation steps, the constants and what a certificate is about.
pub(crate) fn print_rest(rep: &CertifyReport) {
    for (scope, title) in [
        (Scope::Scenario, "this file's hypotheses that hold"),
        (Scope::Design, "the design's hypotheses that hold"),
    ] {
        let holding = groups(
            rep.ledger
                .iter()
                .filter(|c| c.scope == scope && c.verdict == Verdict::Holds && rep.decides(c)),
            false,
        );
        if !holding.is_empty() {
            println!("\n{title}:");
            for g in &holding {
                print_holding(g);
            }
        }
    }
    let other: Vec<&Certificate> = rep.ledger.iter().filter(|c| !rep.decides(c)).collect();
    if let (false, Some(best)) = (other.is_empty(), rep.route) {
        println!();
        say(
            "",
            "",
            &format!(
                "the other route's entries (not needed: the route {} certifies without them):",
                route_name(best)
            ),
        );
        for g in groups(other.into_iter(), false) {
            print_holding(&g);
        }
    }
    println!("\nthe paper's derivation steps (reported; not part of the verdict):");
    for g in groups(rep.derivation_steps.iter(), false) {
        print_holding(&g);
    }
    println!();
    print_constants(rep);
    println!();
    say("", "", &rep.about);
}

/// The Lipschitz constants, each agent's beta, the admissible sets of h, the smallest certified
/// r and the branch-and-bound work, one labelled (wrapped) line each.
fn print_constants(rep: &CertifyReport) {
    let l = &rep.lipschitz;
    labelled(
        "Lipschitz constant",
        21,
        &format!(
            "paper (7) {}, tight {} (closed form max(1/(r-Delta), 1/h, 1/(R_Delta-h)) = {}), \
             paper/tight = {}",
            fmt_iv(l.paper),
            fmt_iv(l.tight),
            fmt_iv(l.tight_closed_form),
            fmt_iv(l.ratio_paper_over_tight)
        ),
    );
    for b in &rep.beta {
        labelled(
            &format!("beta, agent {}", b.agent + 1),
            21,
            &format!(
                "certified sup |grad V^o| in {}, stated {}",
                fmt_iv(b.certified),
                b.stated
            ),
        );
    }
    if let Some(hb) = &rep.h_bounds {
        let set = |s: &[[f64; 2]]| {
            if s.is_empty() {
                "empty".to_string()
            } else {
                s.iter()
                    .map(|p| format!("[{}, {}]", p[0], p[1]))
                    .collect::<Vec<_>>()
                    .join(" u ")
            }
        };
        labelled(
            "admissible h",
            21,
            &format!(
                "{} (min(L2a, L2b) <= L_bar, r < h < R_Delta); printed [h_lower, h_upper]: {}",
                set(&hb.admissible),
                hb.printed
                    .map(|p| format!("[{}, {}]", p[0], p[1]))
                    .unwrap_or_else(|| "not defined".into())
            ),
        );
        labelled("admissible h, tight", 21, &set(&hb.admissible_tight));
    }
    if let Some(sr) = &rep.smallest_r {
        labelled(
            "smallest certified r",
            21,
            &format!("paper {}, tight {}", fmt_iv(sr.paper), fmt_iv(sr.tight)),
        );
    }
    labelled(
        "work",
        21,
        &format!(
            "{} boxes in {:.3} s ({:.0} boxes/s)",
            rep.work.boxes, rep.work.seconds, rep.work.boxes_per_second
        ),
    );
}

/// The full ledger, one row per entry and agent (`--verbose`): the table the JSON mirrors,
/// then the same constants, verdict and scope as the default report.
pub(crate) fn print_full(rep: &CertifyReport) {
    print_title(rep);
    let row = |c: &Certificate| {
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
            verdict_word(c.verdict),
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
    println!();
    print_constants(rep);
    print_headline(rep);
    println!();
    say("", "", &rep.about);
}

/// The report as `certify` prints it: the verdict first and the rest after it, or with
/// `verbose` the full per-agent ledger.
pub(crate) fn print_certificate(rep: &CertifyReport, verbose: bool) {
    if verbose {
        print_full(rep);
    } else {
        print_verdict(rep);
        print_rest(rep);
    }
}
