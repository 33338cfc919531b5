//! Environments: the benchmark domains (each an implementation of the `domain` layer's types),
//! their experts, the predicates each one knows, and rendering.
//! Architecture invariant: nothing here knows of KBs, learning, egui or Rerun; only this file and
//! `envs/<name>` name a concrete domain.

pub mod babyai;
pub mod minibehavior;
pub mod tabletop;

use crate::domain::DomainSpec;

/// The spec of every domain this build has, for resolving the `domain` line of a KB.
pub fn specs() -> Vec<DomainSpec> {
    vec![
        babyai::state::domain_spec(),
        minibehavior::state::domain_spec(),
        tabletop::state::domain_spec(),
    ]
}
