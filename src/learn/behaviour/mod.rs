//! Behaviour learning. ABIL: the abduced segmentation gives each step its operator and bound
//! objects; one module per learned operator (by name) imitates its steps over the operator's action
//! subset; primitive operators need none. BC baseline: one network over the task's whole action set
//! (every action the KB names), conditioned on the mission's goal tokens. Each comes with a BC head
//! (the step alone) or a Decision-Transformer head (the step and the one before it, with the action
//! taken there): DT and ABIL-DT.
//!
//! DT windows (digest §5.2): a step's window is `(s_{t−1}, s_t)` with the decoder reading
//! `[START, a_{t−1}]`, or `(s_t)` with `[START]` where there is no step before it (the demo's first
//! step for DT; a segment's first step for ABIL-DT, whose history starts afresh with each operator).
//! Only the last position is trained: it is the one the policy reads, so training sees exactly the
//! windows acting sees. (The authors also train position 0 of two-step windows, which attends to
//! the step after it; their BabyAI DT baseline keeps only each demo's last window, a bug.)

use crate::abduce::{Abduction, UNBOUND};
use crate::agent::features;
pub use crate::agent::modules::{
    BaselineHead, HeadKind, Module, ModuleHead, goal_tokens, goal_width, kb_actions, token_vocab,
};
use crate::demos::Dataset;
use crate::domain::{Domain, Scene};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::policy::BehaviourNetConfig;
use serde::Serialize;

mod fit;
pub use fit::{FitStats, time_bc, time_module};

/// How a behaviour network is fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Trainer {
    /// Hand-written forward and backward passes over flat buffers (`nn::fused`): the same
    /// function and gradients as burn's, several times faster at these sizes.
    #[default]
    Fused,
    /// burn's autodiff tape (the path before `nn::fused`; and the one that draws dropout).
    Autodiff,
}

impl Trainer {
    pub fn name(self) -> &'static str {
        match self {
            Trainer::Fused => "fused",
            Trainer::Autodiff => "autodiff",
        }
    }
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct BehaviourConfig {
    /// Epochs of BC and ABIL-BC (the authors' 80).
    pub epochs: usize,
    /// Epochs of DT (80) and ABIL-DT (the authors' 50).
    pub dt_epochs: usize,
    pub abil_dt_epochs: usize,
    /// Dropout in the DT baseline and ABIL-DT transformers. The authors use 0.03 and 0.05; we use
    /// none by default: flex draws dropout masks from one process-global RNG, so with dropout the
    /// two DT heads must fit one after the other to stay reproducible (see `eval::table::run`).
    pub dt_dropout: f64,
    pub abil_dt_dropout: f64,
    pub batch: usize,
    pub lr: f64,
    pub seed: u64,
    /// Fused by default; dropout always trains on burn's tape.
    pub trainer: Trainer,
    /// Optimiser steps over which a DT head's learning rate rises linearly to `lr` (0: none, the
    /// protocol's; left out of a report's config then, as before the option).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dt_warmup: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl Default for BehaviourConfig {
    fn default() -> Self {
        BehaviourConfig {
            epochs: 80,
            dt_epochs: 80,
            abil_dt_epochs: 50,
            dt_dropout: 0.0,
            abil_dt_dropout: 0.0,
            batch: 32,
            lr: 5e-4,
            seed: 33,
            trainer: Trainer::Fused,
            dt_warmup: 0,
        }
    }
}

impl BehaviourConfig {
    /// Epochs for a head, for ABIL (`abil`) or the baseline.
    pub fn epochs_of(&self, head: HeadKind, abil: bool) -> usize {
        match (head, abil) {
            (HeadKind::Bc, _) => self.epochs,
            (HeadKind::Dt, false) => self.dt_epochs,
            (HeadKind::Dt, true) => self.abil_dt_epochs,
        }
    }
    /// The learning rate of optimiser step `step` (from 0) for a head: `lr`, warmed up over
    /// `dt_warmup` steps for a DT head.
    pub fn lr_at(&self, head: HeadKind, step: usize) -> f64 {
        if head == HeadKind::Dt && step < self.dt_warmup {
            self.lr * (step + 1) as f64 / self.dt_warmup as f64
        } else {
            self.lr
        }
    }
    fn dropout_of(&self, abil: bool) -> f64 {
        if abil {
            self.abil_dt_dropout
        } else {
            self.dt_dropout
        }
    }
}

/// One training example: a state, the objects an operator is bound to, the action taken, and the
/// step before it in the same window (DT heads read it; BC heads do not).
#[derive(Clone)]
struct Example {
    state: Scene,
    /// Slots of the bound objects in `state.objects`.
    bound: Vec<usize>,
    goal: Vec<i64>,
    action: usize,
    /// The numbers the action carries (`Domain::action_values`), regressed beside its logit.
    values: Vec<f32>,
    prev: Option<Box<Prev>>,
}

/// The step before an example's: its state, the bound objects' slots there, its action.
#[derive(Clone)]
struct Prev {
    state: Scene,
    bound: Vec<usize>,
    action: usize,
}

/// An operator name, its action subset and its examples.
type OperatorExamples = (String, Vec<String>, Vec<Example>);

/// The examples for each learned operator name, from the abduced segmentations.
fn module_examples<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    abductions: &[Option<Abduction>],
) -> Result<Vec<OperatorExamples>, super::LearnError> {
    let mut ops: Vec<OperatorExamples> = Vec::new();
    for e in &kb.edges {
        if let Behaviour::Learned { actions, .. } = &e.behaviour {
            let acts: Vec<String> = actions.iter().map(|(a, _)| a.clone()).collect();
            match ops.iter().find(|(op, _, _)| *op == e.op) {
                Some((_, a, _)) if *a != acts => {
                    return Err(super::LearnError::ActionSubsets(e.op.clone()));
                }
                Some(_) => {}
                None => ops.push((e.op.clone(), acts, Vec::new())),
            }
        }
    }
    for (d, a) in ds.demos.iter().zip(abductions) {
        let Some(a) = a.as_ref().filter(|a| a.segmented && d.success) else {
            continue;
        };
        let states: Vec<Scene> = d.states().iter().map(D::scene).collect();
        let goal = goal_tokens(kb, &d.params());
        // The previous step of the same segment (same edge), kept for DT windows.
        let mut last: Option<(usize, Prev)> = None; // (edge, step)
        for (t, &e) in a.ops.iter().enumerate() {
            let edge = &kb.edges[e];
            let Some(entry) = ops.iter_mut().find(|(op, _, _)| *op == edge.op) else {
                last = None;
                continue;
            };
            let Some(action) = entry
                .1
                .iter()
                .position(|x| x == D::action_name(d.actions[t]))
            else {
                last = None;
                continue;
            };
            // The objects bound at this step (a repeated operator's rebound variable moves on).
            let binding = a.binding_at(t);
            let ids: Vec<usize> = edge
                .args
                .iter()
                .filter_map(|(v, _)| kb.vars.iter().position(|(w, _)| w == v))
                .filter_map(|i| binding.get(i).copied().filter(|&o| o != UNBOUND))
                .collect();
            let slots = |s: &Scene| -> Vec<usize> {
                ids.iter()
                    .filter_map(|&id| features::scene_slot_of(s, id))
                    .collect()
            };
            let prev = last.take().filter(|(le, _)| *le == e).map(|(_, mut p)| {
                p.bound = slots(&p.state);
                Box::new(p)
            });
            let bound = slots(&states[t]);
            entry.2.push(Example {
                state: states[t].clone(),
                bound: bound.clone(),
                goal: goal.clone(),
                action,
                values: D::action_values(d.actions[t]),
                prev,
            });
            last = Some((
                e,
                Prev {
                    state: states[t].clone(),
                    bound,
                    action,
                },
            ));
        }
    }
    Ok(ops)
}

/// Modules ready to train: their examples and freshly initialised weights. Initialisation is
/// sequential and seeded (flex's RNG is process-global); fitting can then run on several threads,
/// as long as at most one of them draws from that RNG (DT heads do, for dropout).
pub struct ModuleJob {
    op: String,
    actions: Vec<String>,
    examples: Vec<Example>,
    net: ModuleHead,
    config: BehaviourNetConfig,
    /// How the examples' scenes become network rows.
    scene: crate::domain::SceneSpec,
}

pub fn prepare_modules<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    abductions: &[Option<Abduction>],
    cfg: &BehaviourConfig,
    head: HeadKind,
) -> Result<Vec<ModuleJob>, super::LearnError> {
    let device = crate::nn::device();
    Ok(module_examples(kb, ds, abductions)?
        .into_iter()
        .map(|(op, actions, examples)| {
            crate::nn::seed(&device, cfg.seed);
            let c = crate::agent::modules::net_config(kb, actions.len());
            let net = match head {
                HeadKind::Bc => ModuleHead::Bc(c.init_module(&device)),
                HeadKind::Dt => ModuleHead::Dt(
                    c.clone()
                        .with_dropout(cfg.dropout_of(true))
                        .init_module_dt(&device),
                ),
            };
            net.fingerprint(); // draw the initial weights now, in order
            ModuleJob {
                op,
                actions,
                examples,
                net,
                config: c,
                scene: kb.spec.scene.clone(),
            }
        })
        .collect())
}

/// Fits prepared modules (AdamW, cross-entropy over each operator's action subset, plus the
/// squared error of the numbers the actions carry where the domain's do).
pub fn fit_modules(
    jobs: Vec<ModuleJob>,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> Vec<Module> {
    jobs.into_iter()
        .map(|j| fit_module(j, cfg, progress))
        .collect()
}

/// Fits one module (its own seeded batch order: the result does not depend on the thread).
pub fn fit_module(
    job: ModuleJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> Module {
    fit_module_stats(job, cfg, progress).0
}

/// [`fit_module`], with what the fit did (its loss per epoch among it).
pub fn fit_module_stats(
    job: ModuleJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> (Module, FitStats) {
    fit::fit_module_limited(job, cfg, progress, None)
}

/// Relative cost of a fit, for scheduling: examples × epochs, a DT head about three times a BC
/// head's per example (it encodes two states and runs the transformer), a baseline's scene
/// encoder about 1.5 times a module's pair of encoders.
fn fit_cost(examples: usize, cfg: &BehaviourConfig, head: HeadKind, abil: bool) -> f64 {
    let per = match head {
        HeadKind::Bc => 1.0,
        HeadKind::Dt => 3.0,
    } * if abil { 1.0 } else { 1.5 };
    examples as f64 * cfg.epochs_of(head, abil) as f64 * per
}

impl ModuleJob {
    pub fn cost(&self, cfg: &BehaviourConfig) -> f64 {
        fit_cost(self.examples.len(), cfg, self.net.kind(), true)
    }
}

impl ModuleJob {
    /// The operator this module is for.
    pub fn op(&self) -> &str {
        &self.op
    }
    /// How many training examples.
    pub fn n_examples(&self) -> usize {
        self.examples.len()
    }
}

/// A baseline ready to train.
pub struct BcJob {
    actions: Vec<String>,
    examples: Vec<Example>,
    net: BaselineHead,
    config: BehaviourNetConfig,
    /// How the examples' scenes become network rows.
    scene: crate::domain::SceneSpec,
}

impl BcJob {
    pub fn cost(&self, cfg: &BehaviourConfig) -> f64 {
        fit_cost(self.examples.len(), cfg, self.net.kind(), false)
    }
}

/// The BC (or DT) baseline, ready to fit: every step of every successful demo, over the KB's whole
/// action set.
pub fn prepare_bc<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    cfg: &BehaviourConfig,
    head: HeadKind,
) -> BcJob {
    let actions = kb_actions(kb);
    let mut examples = Vec::new();
    for d in ds.demos.iter().filter(|d| d.success) {
        let goal = goal_tokens(kb, &d.params());
        let mut last: Option<Prev> = None;
        for (t, s) in d.states().iter().map(D::scene).enumerate().take(d.len()) {
            let Some(action) = actions
                .iter()
                .position(|a| a == D::action_name(d.actions[t]))
            else {
                last = None;
                continue;
            };
            let prev = last.take().map(Box::new);
            if head == HeadKind::Dt {
                last = Some(Prev {
                    state: s.clone(),
                    bound: vec![],
                    action,
                });
            }
            examples.push(Example {
                state: s,
                bound: vec![],
                goal: goal.clone(),
                action,
                values: D::action_values(d.actions[t]),
                prev,
            });
        }
    }
    let device = crate::nn::device();
    crate::nn::seed(&device, cfg.seed);
    let c = crate::agent::modules::baseline_config(kb, actions.len());
    let net = match head {
        HeadKind::Bc => BaselineHead::Bc(c.init_bc(&device)),
        HeadKind::Dt => BaselineHead::Dt(
            c.clone()
                .with_dropout(cfg.dropout_of(false))
                .init_dt(&device),
        ),
    };
    net.fingerprint(); // draw the initial weights now, in order
    BcJob {
        actions,
        examples,
        net,
        config: c,
        scene: kb.spec.scene.clone(),
    }
}

pub fn fit_bc(
    job: BcJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> (BaselineHead, Vec<String>) {
    fit_bc_stats(job, cfg, progress).0
}

/// [`fit_bc`], with what the fit did (its loss per epoch among it).
pub fn fit_bc_stats(
    job: BcJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> (Baseline, FitStats) {
    fit::fit_bc_limited(job, cfg, progress, None)
}

/// A fitted baseline and its action names.
pub type Baseline = (BaselineHead, Vec<String>);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dt_head_warms_up_and_a_bc_head_does_not() {
        let cfg = BehaviourConfig {
            dt_warmup: 4,
            ..BehaviourConfig::default()
        };
        let dt: Vec<f64> = (0..6)
            .map(|s| cfg.lr_at(HeadKind::Dt, s) / cfg.lr)
            .collect();
        assert_eq!(dt, [0.25, 0.5, 0.75, 1.0, 1.0, 1.0]);
        assert!((0..6).all(|s| cfg.lr_at(HeadKind::Bc, s) == cfg.lr));
        // None by default: the protocol's constant rate.
        let plain = BehaviourConfig::default();
        assert_eq!(plain.lr_at(HeadKind::Dt, 0), plain.lr);
    }

    #[test]
    fn every_mission_parameter_gets_a_goal_token() {
        let text = "kb three\ndomain babyai\nmission ?C : colour, ?T : type, ?D : colour\nvars k\n\
                    predicate facing/1 given\nnode start : true\nnode goal : facing(k)\n\
                    edge start -> goal : goto(k) learned [forward, left, right]\n\
                    start start\ngoal goal\n";
        let kb = crate::catalogue::parse_kb(text, "three.kb").unwrap();
        assert_eq!(goal_width(&kb), 3);
        let params = |c: &str, t: &str, d: &str| {
            vec![
                ("C".to_string(), c.to_string()),
                ("T".to_string(), t.to_string()),
                ("D".to_string(), d.to_string()),
            ]
        };
        let a = goal_tokens(&kb, &params("red", "key", "blue"));
        let b = goal_tokens(&kb, &params("red", "key", "green"));
        assert_eq!(a.len(), 3);
        assert_eq!(a[..2], b[..2]);
        assert_ne!(a[2], b[2], "the third parameter reaches the network");
        assert!(a.iter().all(|&t| t > 0));
        // A one-parameter KB keeps the authors' two tokens, the second empty.
        let pickup = crate::catalogue::bundled("kbs/babyai/goto.kb").unwrap();
        assert_eq!(goal_width(&pickup), pickup.params.len().max(2));
    }
}
