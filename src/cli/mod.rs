//! The `cavoid` command-line tool: the top-level arguments and the dispatch to one module per
//! subcommand. Exit codes: 0 ok, 1 a checked property failed, 2 bad input, 3 numerical
//! breakdown, 4 nothing checked, 5 a counterexample not saved (printed instead).

// One module per subcommand: its arguments and its `run`.
pub mod audit;
pub mod bracket;
pub mod certify;
pub mod check;
pub mod corpus;
pub mod design;
pub mod falsify;
pub mod merge;
pub mod scenario;
pub mod simulate;
pub mod validate;

// What several subcommands share.
pub mod args;
pub mod bracket_figure;
pub mod exit;
pub mod figures;
pub mod input;
mod out_dir;
pub mod output;
mod preflight;
mod report;
pub mod signals;
mod simulation;
pub mod stdout;
pub mod sweep;

pub use args::{MethodArg, ModeArg, RunArgs, VariantArg};
pub use corpus::CorpusCommand;
pub use exit::Failure;
pub use input::{EXAMPLE_A, EXAMPLE_B};
pub use scenario::Embedded;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "cavoid",
    version,
    about = "Prove and break cooperative collision-avoidance controllers",
    long_about = "cavoid simulates the decentralized avoidance law of 'Lyapunov-Based Cooperative Avoidance \
Control for Multiple Lagrangian Systems with Bounded Sensing Uncertainties' (equations (1)-(6), (14), (16), (17)) \
and checks whether agents keep their separation r.\n\nWith no command it runs the default audit: the paper's \
Example A (embedded), with figures and a JSON summary written to cavoid-out/.\n\nExit codes: 0 ok, 1 a checked \
property failed (separation >= r or |u_i| <= mu_i), 2 bad input (the message names the field and the constraint), \
3 numerical breakdown of an accepted scenario (nothing decided; also an integrator that cannot make progress), \
4 nothing was checked (e.g. no simulation completed within falsify's time limit: not a pass), 5 a counterexample \
was found but could not be saved (it is printed on standard output instead), 130 interrupted.\n\nOutput files are written \
atomically (temporary file + rename); `-` is stdout; devices and FIFOs are written through; an output path that \
is one of the command's input files is refused.",
    after_help = "Examples:\n  cavoid                                  # audit of Example A -> cavoid-out/\n  cavoid simulate scenarios/paper_example_b.json --json\n  cavoid simulate my.json --mode sampled --seed 7 --trace run.csv\n  cavoid scenario example-a > my.json    # start a scenario from the paper's"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate a scenario (default: the embedded Example A), write figures and summary.json.
    Audit(audit::AuditArgs),
    /// Simulate a scenario and report its summary (text, or JSON with --json).
    Simulate(simulate::SimulateArgs),
    /// Validate a scenario and evaluate the design conditions in f64 (not a certificate).
    Check(check::CheckArgs),
    /// Certify the hypothesis ledger of Theorem 5.1 (Corollary 5.1 when Delta = 0) with interval
    /// arithmetic: every relation the proof uses (gains of law (4), theta dominance, Lemma 4.1,
    /// (i)-(iii), Properties 2.1/2.2/4.1/4.2, the input bound) and the file's hypotheses (initial
    /// state, sensing bound |d| <= Delta, continuous loop). The paper's intermediate derivation
    /// steps are reported separately. Exit 0 exactly when every hypothesis holds, i.e. the theorem
    /// applies to this design and this file; 1 if any fails or is undecided; 2 on bad input. With
    /// --attack, a certified design is then attacked with the falsifier inside the theorem's
    /// hypotheses; exit 1 on a confirmed violation (a contradiction, saved to --corpus).
    Certify(certify::CertifyArgs),
    /// Choose epsilon, r, h and the largest alpha budget satisfying Theorem 5.1 (Corollary 5.1
    /// when Delta = 0) for physical specifications, and write a scenario that `certify` accepts.
    Design(design::DesignArgs),
    /// Print an embedded scenario (a starting point for your own).
    Scenario(scenario::ScenarioArgs),
    /// Manage the counterexample corpus (corpus/counterexamples/).
    #[command(subcommand)]
    Corpus(corpus::CorpusCommand),
    /// Search for a separation (or input-bound, or V-rate) violation by minimizing robustness
    /// over initial conditions, targets and sensing errors (random / CMA-ES / local). Exit 0 if
    /// none is found within the budget, 1 if a confirmed violation is found (and saved to the
    /// corpus), 2 on bad input, 3 if every simulation broke down, 4 if no simulation completed
    /// (nothing was checked), 5 if the violation could not be saved (it is printed instead).
    Falsify(falsify::FalsifyArgs),
    /// Bracket one hypothesis of Theorem 5.1 between its certified bound (bisection on certify
    /// verdicts) and the first confirmed separation / collision violation the falsifier finds
    /// (scan + bisection over values, a stated budget and seed per value; the counterexample is
    /// saved to --corpus and replayed by cargo test). Text table, --json, --svg. Exit 0 when the
    /// bracket is computed (whether or not a violation was found), 1 on a confirmed violation
    /// at a certified value (a contradiction), 2 on bad input or an inapplicable hypothesis, 5
    /// if its counterexample could not be saved (it is printed instead, `falsified.unsaved`).
    Bracket(bracket::BracketArgs),
    /// Merge the JSON results (`falsify --out`) of the shards of one sweep. The files must be
    /// shards of one sweep (same scenario and box, method, property, budget, seed, time limit,
    /// shard count N), each shard once, with counts a search can produce; exit 2 otherwise.
    /// Exit 1 if a shard found a confirmed violation, 0 if none did, 4 if the shards simulated
    /// nothing.
    Merge(merge::MergeArgs),
    /// Replay counterexamples in interval arithmetic and answer proved / refuted / undecided
    /// (exit 0 when every claim is proved, 1 otherwise, 2 on bad input).
    Validate(validate::ValidateArgs),
}
/// Run the CLI; returns the process exit code.
pub fn main_with(cli: Cli) -> i32 {
    match dispatch(cli) {
        Ok(code) => code,
        Err(f) => {
            eprintln!("cavoid: {}", f.message);
            f.code
        }
    }
}

fn dispatch(cli: Cli) -> Result<i32, Failure> {
    match cli
        .command
        .unwrap_or(Command::Audit(audit::AuditArgs::default()))
    {
        Command::Audit(a) => a.run(),
        Command::Simulate(a) => a.run(),
        Command::Check(a) => a.run(),
        Command::Certify(a) => a.run(),
        Command::Design(a) => a.run(),
        Command::Scenario(a) => a.run(),
        Command::Corpus(c) => c.run(),
        Command::Falsify(a) => a.run(),
        Command::Bracket(a) => a.run(),
        Command::Merge(a) => a.run(),
        Command::Validate(a) => a.run(),
    }
}
