//! Flags and their value types that several subcommands share: the seed, the certify route,
//! the search method, and the simulation overrides of `audit` and `simulate`.

use crate::scenario::{Mode, Scenario};
use clap::ValueEnum;

/// `--seed`: an integer in 0..=2^64-1, with a message that says so (clap's own suggests
/// `-- -1` for a negative value, which would not help).
pub(crate) fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("a seed must be an integer in 0..=18446744073709551615, got {s}"))
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum VariantArg {
    Paper,
    Tight,
    Both,
}

impl VariantArg {
    pub(crate) fn variant(self) -> cavoid_proofs::Variant {
        match self {
            VariantArg::Paper => cavoid_proofs::Variant::Paper,
            VariantArg::Tight => cavoid_proofs::Variant::Tight,
            VariantArg::Both => cavoid_proofs::Variant::Both,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MethodArg {
    /// Uniform random sampling of the box (the baseline).
    Random,
    /// CMA-ES with IPOP restarts; a linear surrogate of the runs so far picks which half of its
    /// proposals to simulate; for separation each start also tries the candidates whose pairs
    /// would come closest at their initial velocities.
    Cmaes,
    /// (1+lambda) evolution strategy around the best of a random batch.
    Local,
}

impl MethodArg {
    pub(crate) fn method(self) -> crate::falsify::Method {
        match self {
            MethodArg::Random => crate::falsify::Method::Random,
            MethodArg::Cmaes => crate::falsify::Method::Cmaes,
            MethodArg::Local => crate::falsify::Method::Local,
        }
    }
}

#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunArgs {
    /// Seed of the random sensing errors (overrides the scenario's), 0..=2^64-1.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: Option<u64>,
    /// Closed loop: sampled (zero-order hold) or continuous (overrides the scenario's).
    #[arg(long, value_enum)]
    pub mode: Option<ModeArg>,
    /// Simulated time in seconds (overrides the scenario's).
    #[arg(long, allow_negative_numbers = true)]
    pub horizon: Option<f64>,
    /// Sample period in seconds (overrides the scenario's).
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Report every pair in the per-pair table (text, --json and summary.json). By default a
    /// table of more than 2016 pairs (those of 64 agents) shows its 2016 closest pairs, closest
    /// first, and counts the rest in `pairs_omitted`.
    #[arg(long)]
    pub every_pair: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ModeArg {
    Sampled,
    Continuous,
}

impl RunArgs {
    /// The scenario with the flags' overrides applied (before validation).
    pub(crate) fn apply_overrides(&self, s: &mut Scenario) {
        if let Some(seed) = self.seed {
            s.simulation.seed = seed;
        }
        if let Some(m) = self.mode {
            s.simulation.mode = match m {
                ModeArg::Sampled => Mode::Sampled,
                ModeArg::Continuous => Mode::Continuous,
            };
        }
        if let Some(h) = self.horizon {
            s.simulation.horizon = h;
        }
        if let Some(st) = self.step {
            s.simulation.step = st;
        }
    }
}
