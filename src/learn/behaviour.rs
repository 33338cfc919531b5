//! Behaviour learning. ABIL: the abduced segmentation gives each step its operator and bound
//! objects; one module per learned operator (by name) imitates its steps over the operator's action
//! subset; primitive operators need none. BC baseline: one network over the task's whole action set
//! (every action the KB names), conditioned on the mission's goal tokens.

use super::features;
use crate::abduce::{Abduction, UNBOUND};
use crate::demos::Dataset;
use crate::envs::babyai::state::ObjectState;
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::policy::{BcNet, GOAL_TOKENS, ITEM_DIM, ModuleNet, scene_batch};
use burn::nn::loss::CrossEntropyLossConfig;
use burn::optim::{AdamWConfig, GradientsParams};
use burn::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct BehaviourConfig {
    pub epochs: usize,
    pub batch: usize,
    pub lr: f64,
    pub seed: u64,
}

impl Default for BehaviourConfig {
    fn default() -> Self {
        BehaviourConfig {
            epochs: 80,
            batch: 32,
            lr: 5e-4,
            seed: 33,
        }
    }
}

/// One training example: a state, the objects an operator is bound to, the action taken.
#[derive(Clone)]
struct Example {
    state: ObjectState,
    /// Slots of the bound objects in `state.objects`.
    bound: Vec<usize>,
    goal: [i64; GOAL_TOKENS],
    action: usize,
}

/// A trained module for one operator name.
#[derive(Clone)]
pub struct Module {
    pub op: String,
    pub actions: Vec<String>,
    pub net: ModuleNet,
}

/// The mission's goal tokens: the values of the KB's mission parameters, in declaration order, as
/// indices into the domain's sort values (0 pads).
pub fn goal_tokens(kb: &KnowledgeBase, params: &[(String, String)]) -> [i64; GOAL_TOKENS] {
    let vocab = token_vocab(kb);
    let mut out = [0i64; GOAL_TOKENS];
    for (k, p) in kb.params.iter().take(GOAL_TOKENS).enumerate() {
        if let Some((_, v)) = params.iter().find(|(n, _)| *n == p.name) {
            out[k] = vocab
                .iter()
                .position(|w| w == v)
                .map_or(0, |i| i as i64 + 1);
        }
    }
    out
}

/// Every value of every parameter sort of the KB's domain.
pub fn token_vocab(kb: &KnowledgeBase) -> Vec<String> {
    let domain = crate::envs::domain(&kb.domain);
    domain
        .map(|d| {
            d.sorts
                .iter()
                .flat_map(|(_, vs)| vs.iter().map(|v| v.to_string()))
                .collect()
        })
        .unwrap_or_default()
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

fn batch_tensors(
    ex: &[&Example],
    device: &Device,
) -> (
    crate::nn::policy::SceneBatch,
    Tensor<3>,
    Tensor<2, Int>,
    Tensor<1, Int>,
) {
    let b = ex.len();
    let scenes: Vec<Vec<usize>> = ex
        .iter()
        .map(|e| features::scene_objects(&e.state))
        .collect();
    let n = scenes.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let k = ex.iter().map(|e| e.bound.len()).max().unwrap_or(1).max(1);
    let mut robot = Vec::with_capacity(b * 6);
    let mut items = Vec::with_capacity(b * n * ITEM_DIM);
    let mut bound = Vec::with_capacity(b * k * ITEM_DIM);
    let mut goal = Vec::with_capacity(b * GOAL_TOKENS);
    let mut target = Vec::with_capacity(b);
    for (e, all) in ex.iter().zip(&scenes) {
        robot.extend_from_slice(&features::robot(&e.state));
        features::push_items(&e.state, all, n, &mut items);
        let objs = if e.bound.is_empty() { all } else { &e.bound };
        features::push_items(&e.state, objs, k, &mut bound);
        goal.extend_from_slice(&e.goal);
        target.push(e.action as i64);
    }
    (
        scene_batch(robot, items, b, n, device),
        crate::nn::cube(bound, b, k, ITEM_DIM, device),
        Tensor::from_data(TensorData::new(goal, [b, GOAL_TOKENS]), device),
        Tensor::from_data(TensorData::new(target, [b]), device),
    )
}

/// An operator name, its action subset and its examples.
type OperatorExamples = (String, Vec<String>, Vec<Example>);

/// The examples for each learned operator name, from the abduced segmentations.
fn module_examples(
    kb: &KnowledgeBase,
    ds: &Dataset,
    abductions: &[Option<Abduction>],
) -> Result<Vec<OperatorExamples>, String> {
    let mut ops: Vec<OperatorExamples> = Vec::new();
    for e in &kb.edges {
        if let Behaviour::Learned { actions, .. } = &e.behaviour {
            let acts: Vec<String> = actions.iter().map(|(a, _)| a.clone()).collect();
            match ops.iter().find(|(op, _, _)| *op == e.op) {
                Some((_, a, _)) if *a != acts => {
                    return Err(format!(
                        "operator `{}` has two different action subsets",
                        e.op
                    ));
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
        let states = d.states();
        let goal = goal_tokens(kb, &d.mission.owned_params());
        for (t, &e) in a.ops.iter().enumerate() {
            let edge = &kb.edges[e];
            let Some(entry) = ops.iter_mut().find(|(op, _, _)| *op == edge.op) else {
                continue;
            };
            let Some(action) = entry.1.iter().position(|x| x == d.actions[t].name()) else {
                continue;
            };
            let bound: Vec<usize> = edge
                .args
                .iter()
                .filter_map(|(v, _)| kb.vars.iter().position(|(w, _)| w == v))
                .filter_map(|i| a.binding.get(i).copied().filter(|&o| o != UNBOUND))
                .filter_map(|id| features::slot_of(&states[t], id))
                .collect();
            entry.2.push(Example {
                state: states[t].clone(),
                bound,
                goal,
                action,
            });
        }
    }
    Ok(ops)
}

fn shuffled(n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(rng);
    idx
}

/// Modules ready to train: their examples and freshly initialised weights. Initialisation is
/// sequential and seeded (flex's RNG is process-global); fitting can then run on several threads.
pub struct ModuleJob {
    op: String,
    actions: Vec<String>,
    examples: Vec<Example>,
    net: ModuleNet,
}

pub fn prepare_modules(
    kb: &KnowledgeBase,
    ds: &Dataset,
    abductions: &[Option<Abduction>],
    cfg: &BehaviourConfig,
) -> Result<Vec<ModuleJob>, String> {
    let device = crate::nn::device();
    Ok(module_examples(kb, ds, abductions)?
        .into_iter()
        .map(|(op, actions, examples)| {
            crate::nn::seed(&device, cfg.seed);
            let net = ModuleNet::new(actions.len(), &device);
            crate::nn::fingerprint(&net); // draw the initial weights now, in order
            ModuleJob {
                op,
                actions,
                examples,
                net,
            }
        })
        .collect())
}

/// Fits prepared modules (AdamW, cross-entropy over each operator's action subset).
pub fn fit_modules(
    jobs: Vec<ModuleJob>,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> Vec<Module> {
    jobs.into_iter()
        .map(
            |ModuleJob {
                 op,
                 actions,
                 examples,
                 net,
             }| {
                let net = fit(net, &examples, cfg, progress, |net, ex, device| {
                    let (scene, bound, _, _) = batch_tensors(ex, device);
                    net.forward(scene, bound)
                });
                Module { op, actions, net }
            },
        )
        .collect()
}

/// The shared loop: shuffled mini-batches (seeded), AdamW with weight decay 5e-4, cross-entropy of
/// `logits` against each example's action. Returns the network without autodiff.
fn fit<M: burn::module::Module>(
    mut net: M,
    examples: &[Example],
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    logits: impl Fn(&M, &[&Example], &Device) -> Tensor<2>,
) -> M {
    let device = crate::nn::device();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut optim = AdamWConfig::new().with_weight_decay(5e-4).init();
    let ce = CrossEntropyLossConfig::new().init(&device);
    for _ in 0..cfg.epochs {
        for chunk in shuffled(examples.len(), &mut rng).chunks(cfg.batch) {
            let ex: Vec<&Example> = chunk.iter().map(|&i| &examples[i]).collect();
            let target = Tensor::from_data(
                TensorData::new(
                    ex.iter().map(|e| e.action as i64).collect::<Vec<_>>(),
                    [ex.len()],
                ),
                &device,
            );
            let loss = ce.forward(logits(&net, &ex, &device), target);
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(cfg.lr, net, grads);
        }
        progress.inc(1);
    }
    net.valid().to_device(&crate::nn::inference_device())
}

/// Trains one module per learned operator on the abduced segmentation.
pub fn train_modules(
    kb: &KnowledgeBase,
    ds: &Dataset,
    abductions: &[Option<Abduction>],
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> Result<Vec<Module>, String> {
    Ok(fit_modules(
        prepare_modules(kb, ds, abductions, cfg)?,
        cfg,
        progress,
    ))
}

/// The BC baseline ready to train.
pub struct BcJob {
    actions: Vec<String>,
    examples: Vec<Example>,
    net: BcNet,
}

/// The BC baseline: every step of every successful demo, over the KB's whole action set.
pub fn train_bc(
    kb: &KnowledgeBase,
    ds: &Dataset,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> (BcNet, Vec<String>) {
    fit_bc(prepare_bc(kb, ds, cfg), cfg, progress)
}

pub fn prepare_bc(kb: &KnowledgeBase, ds: &Dataset, cfg: &BehaviourConfig) -> BcJob {
    let actions = kb_actions(kb);
    let mut examples = Vec::new();
    for d in ds.demos.iter().filter(|d| d.success) {
        let goal = goal_tokens(kb, &d.mission.owned_params());
        for (t, s) in d.states().into_iter().enumerate().take(d.len()) {
            if let Some(action) = actions.iter().position(|a| a == d.actions[t].name()) {
                examples.push(Example {
                    state: s,
                    bound: vec![],
                    goal,
                    action,
                });
            }
        }
    }
    let device = crate::nn::device();
    crate::nn::seed(&device, cfg.seed);
    let net = BcNet::new(token_vocab(kb).len(), actions.len(), &device);
    crate::nn::fingerprint(&net); // draw the initial weights now, in order
    BcJob {
        actions,
        examples,
        net,
    }
}

pub fn fit_bc(
    job: BcJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
) -> (BcNet, Vec<String>) {
    let BcJob {
        actions,
        examples,
        net,
    } = job;
    let net = fit(net, &examples, cfg, progress, |net, ex, device| {
        let (scene, _, goal, _) = batch_tensors(ex, device);
        net.forward(scene, goal)
    });
    (net, actions)
}
