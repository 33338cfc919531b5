//! A trained agent's run-time artefacts: the perception read out as tables, the behaviour modules
//! and baselines, the feature rows their networks read, and checkpoints of all of them. `learn`
//! produces them; `policy`, `eval`, the workbench and the CLI read them without the training code.

pub mod checkpoint;
pub mod features;
pub mod modules;
pub mod tables;
