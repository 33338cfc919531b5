//! ABIL Workbench: neuro-symbolic abductive imitation learning (Shao et al., KDD'25) as a Rust
//! toolkit. The headless core lives here; the `abil` binary is the CLI over it.
//! See `ARCHITECTURE.md` for the data flow and the module map.

pub mod abduce;
pub mod agent;
pub mod app;
pub mod bench;
pub mod catalogue;
pub mod demos;
pub mod domain;
pub mod envs;
pub mod eval;
pub(crate) mod fsio;
pub mod kb;
pub mod learn;
pub mod logic;
pub mod nn;
pub mod pipeline;
pub mod policy;
pub mod record;

pub use demos::{Dataset, DatasetHeader, Demo, GenConfig};
pub use envs::babyai;

/// A BabyAI demo with its states rebuilt.
pub type BabyAiTrajectory<'a> = demos::DemoTrajectory<'a, babyai::BabyAi>;

/// BabyAI's generation config under the authors' rule set (the composition root's shorthand; the
/// generic constructor is [`GenConfig::with_rules`]).
impl GenConfig<babyai::BabyAi> {
    pub fn new(
        task: babyai::Task,
        variant: babyai::Variant,
        count: usize,
        seed: u64,
    ) -> GenConfig<babyai::BabyAi> {
        GenConfig::with_rules(task, variant, babyai::RuleSet::Abil, count, seed)
    }
}

/// Atomic file write (temp file + rename), for the CLI.
pub fn fsio_write(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    fsio::write_atomic(path, bytes)
}
