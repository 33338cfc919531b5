//! A BabyAI demo as a `Trajectory`: the generic [`DemoTrajectory`] over [`BabyAi`](super::BabyAi)
//! (its replayed object-centric states and exact predicates by index).

/// A BabyAI demo with its states rebuilt.
pub type BabyAiTrajectory<'a> = crate::demos::DemoTrajectory<'a, super::BabyAi>;
