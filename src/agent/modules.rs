//! Trained behaviour networks as a policy reads them: a module per operator (`Module`, with a BC
//! or DT head), the BC and DT baselines (`BaselineHead`), and how a mission and a KB become their
//! inputs and outputs (goal tokens, the token vocabulary, the action set). Training lives in
//! `learn::behaviour`.

use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::policy::{BcNet, DtNet, ModuleDtNet, ModuleNet};
use serde::Serialize;

/// Which head a behaviour network has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum HeadKind {
    Bc,
    Dt,
}

/// A behaviour module's network.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // a handful of long-lived networks, never moved in a loop
pub enum ModuleHead {
    Bc(ModuleNet),
    Dt(ModuleDtNet),
}

impl ModuleHead {
    pub fn kind(&self) -> HeadKind {
        match self {
            ModuleHead::Bc(_) => HeadKind::Bc,
            ModuleHead::Dt(_) => HeadKind::Dt,
        }
    }
    pub fn fingerprint(&self) -> u64 {
        match self {
            ModuleHead::Bc(n) => crate::nn::fingerprint(n),
            ModuleHead::Dt(n) => crate::nn::fingerprint(n),
        }
    }
}

/// A trained module for one operator name.
#[derive(Clone)]
pub struct Module {
    pub op: String,
    pub actions: Vec<String>,
    pub net: ModuleHead,
}

/// The baseline's network.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one long-lived network
pub enum BaselineHead {
    Bc(BcNet),
    Dt(DtNet),
}

impl BaselineHead {
    pub fn kind(&self) -> HeadKind {
        match self {
            BaselineHead::Bc(_) => HeadKind::Bc,
            BaselineHead::Dt(_) => HeadKind::Dt,
        }
    }
    pub fn fingerprint(&self) -> u64 {
        match self {
            BaselineHead::Bc(n) => crate::nn::fingerprint(n),
            BaselineHead::Dt(n) => crate::nn::fingerprint(n),
        }
    }
}

/// The mission's goal tokens: the values of the KB's mission parameters, in declaration order, as
/// indices into the domain's sort values (0 pads).
pub fn goal_tokens(kb: &KnowledgeBase, params: &[(String, String)]) -> Vec<i64> {
    let vocab = token_vocab(kb);
    let mut out = vec![0i64; goal_width(kb)];
    for (k, p) in kb.params.iter().enumerate() {
        if let Some((_, v)) = params.iter().find(|(n, _)| *n == p.name) {
            out[k] = vocab
                .iter()
                .position(|w| w == v)
                .map_or(0, |i| i as i64 + 1);
        }
    }
    out
}

/// Goal tokens per mission: one per mission parameter of the KB, and at least the authors' two
/// (a KB with one parameter pads with the empty token 0).
pub fn goal_width(kb: &KnowledgeBase) -> usize {
    kb.params.len().max(2)
}

/// A behaviour module's shape for `kb` (its domain's scene widths) over `n_actions` actions and
/// the numbers the domain's actions carry. Where actions carry numbers (a place to regress), the
/// module reads the mission's goal tokens too, as the authors' modules do: its target need not be
/// among its arguments (the bowl of the mission's colour).
pub fn net_config(kb: &KnowledgeBase, n_actions: usize) -> crate::nn::policy::BehaviourNetConfig {
    let c = shape(kb, n_actions);
    if kb.spec.action_values > 0 {
        with_goal(c, kb)
    } else {
        c
    }
}

fn shape(kb: &KnowledgeBase, n_actions: usize) -> crate::nn::policy::BehaviourNetConfig {
    let scene = &kb.spec.scene;
    crate::nn::policy::BehaviourNetConfig::new(scene.agent_dim, scene.item_dim(), n_actions)
        .with_action_values(kb.spec.action_values)
}

fn with_goal(
    c: crate::nn::policy::BehaviourNetConfig,
    kb: &KnowledgeBase,
) -> crate::nn::policy::BehaviourNetConfig {
    c.with_n_tokens(token_vocab(kb).len())
        .with_goal_tokens(goal_width(kb))
}

/// The baselines' network shape for `kb`: the scene, the action set and the goal tokens.
pub fn baseline_config(
    kb: &KnowledgeBase,
    n_actions: usize,
) -> crate::nn::policy::BehaviourNetConfig {
    with_goal(shape(kb, n_actions), kb)
}

/// Every value of every parameter sort of the KB's domain.
pub fn token_vocab(kb: &KnowledgeBase) -> Vec<String> {
    kb.spec
        .sorts
        .iter()
        .flat_map(|(_, vs)| vs.iter().map(|v| v.to_string()))
        .collect()
}

/// Every action the KB's operators use, in first-seen order: the baselines' action set.
pub fn kb_actions(kb: &KnowledgeBase) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for e in &kb.edges {
        let acts: Vec<String> = match &e.behaviour {
            Behaviour::Primitive { action, .. } => vec![action.clone()],
            Behaviour::Learned { actions, .. } => actions.iter().map(|(a, _)| a.clone()).collect(),
        };
        for a in acts {
            if !out.contains(&a) {
                out.push(a);
            }
        }
    }
    out
}
