//! Training loops: perception from abduced pseudo-labels, behaviour modules from the abduced
//! segmentation, and the BC baseline. What they produce (tables, modules, checkpoints) is in
//! `agent`, which the policies read without this module.
//! Architecture invariant: no task name; the KB decides the heads, operators and action subsets.

pub mod behaviour;
pub mod goal;
pub mod perception;

pub use crate::agent::{checkpoint, features};
