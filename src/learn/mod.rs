//! Training loops: perception from abduced pseudo-labels, behaviour modules from the abduced
//! segmentation, and the BC baseline. What they produce (tables, modules, checkpoints) is in
//! `agent`, which the policies read without this module.
//! Architecture invariant: no task name; the KB decides the heads, operators and action subsets.

pub mod behaviour;
pub mod crops;
pub mod goal;
pub mod perception;

pub use crate::agent::{checkpoint, features};

/// Why training could not start.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    #[error(transparent)]
    Abduce(#[from] crate::abduce::AbduceError),
    #[error(transparent)]
    Heads(#[from] crate::agent::tables::HeadsError),
    #[error("operator `{0}` has two different action subsets")]
    ActionSubsets(String),
}
