//! ABIL Workbench: neuro-symbolic abductive imitation learning (Shao et al., KDD'25) as a Rust
//! toolkit. The headless core lives here; the `abil` binary is the CLI over it.
//! See `ARCHITECTURE.md` for the data flow and the module map.

pub mod bench;
pub mod demos;
pub mod envs;
pub(crate) mod fsio;

pub use demos::{Dataset, DatasetHeader, Demo, GenConfig};
pub use envs::babyai;
