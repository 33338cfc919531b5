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

/// Atomic file write (temp file + rename), for the CLI.
pub fn fsio_write(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    fsio::write_atomic(path, bytes)
}
