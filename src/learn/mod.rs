//! Training loops: perception from abduced pseudo-labels, behaviour modules from the abduced
//! segmentation, and the BC baseline.
//! Architecture invariant: no task name; the KB decides the heads, operators and action subsets.

pub mod behaviour;
pub mod checkpoint;
pub mod features;
pub mod goal;
pub mod perception;
