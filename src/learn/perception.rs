//! Perception training (paper §3.2): N_R rounds of perceive → abduce → update. Each round turns the
//! current network into lookup tables (unary predicates depend on the object's code only, `nextto`
//! on two poses), abduces every demo with them, and fits the network to the pseudo-labels with the
//! positive/negative-balanced BCE. Also the grounding accuracy on held-out demos.

use crate::abduce::Abductor;
pub use crate::agent::tables::{Heads, ReadingNoise, TablePerception, Tables};
use crate::demos::{Dataset, DemoTrajectory};
use crate::domain::{Domain, Trajectory};
use crate::kb::KnowledgeBase;
use crate::nn::perception::{CodeLayout, PerceptionNet, SeenParts};
use crate::nn::{matrix, to_vec};
use burn::module::Module as _;
use burn::optim::{AdamWConfig, GradientsParams};
use burn::prelude::*;
use burn::tensor::activation::log_sigmoid;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PerceptionConfig {
    pub rounds: usize,
    pub steps_per_round: usize,
    pub lr: f64,
    pub seed: u64,
    /// Weight of the goal-consistency loss ([`crate::learn::goal`]); 0 leaves goal consistency
    /// to abduction, whose labels already make the goal true at the end and false before.
    #[serde(default)]
    pub goal_weight: f64,
    /// Demos in each step's goal-consistency term.
    #[serde(default = "default_goal_batch")]
    pub goal_batch: usize,
    /// One embedding of an object's whole (type, colour, state) code, as the authors' perception
    /// has, instead of each predicate reading only the part it is about.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub whole_code: bool,
    /// Read each object's image crop with a small CNN ([`crate::learn::crops`], trained by
    /// abduction as well) for the unary predicates, where the domain's scenes have crops; the
    /// code-reading network keeps the rest (a pairwise head).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub crops: bool,
}

fn default_goal_batch() -> usize {
    16
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        PerceptionConfig {
            rounds: 3,
            steps_per_round: 300,
            lr: 1e-2,
            seed: 33,
            goal_weight: 0.0,
            goal_batch: default_goal_batch(),
            whole_code: false,
            crops: false,
        }
    }
}

/// What one round did.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct RoundReport {
    pub round: usize,
    pub demos_fitted: usize,
    pub labels: usize,
    pub final_loss: f32,
}

/// The weight of the unknown code's all-false labels in each predicate's loss (the negatives
/// together weigh 0.5, the positives 0.5).
const UNKNOWN_WEIGHT: f32 = 0.25;

/// The part values of every object in the demos.
fn seen_parts<D: Domain>(trajs: &[DemoTrajectory<D>], layout: &CodeLayout) -> SeenParts {
    let mut seen: SeenParts = layout.rows.iter().map(|&r| vec![false; r]).collect();
    for s in trajs.iter().flat_map(|t| &t.scenes) {
        for o in &s.objects {
            for (k, &v) in o.parts.iter().enumerate() {
                if let Some(part) = seen.get_mut(k) {
                    let last = part.len() - 1;
                    part[(v as usize).min(last)] = true;
                }
            }
        }
    }
    seen
}

/// A pose number ordered by value (`f32::total_cmp`), so pairs of poses can key a map.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PoseKey(f32);
impl Eq for PoseKey {}
impl PartialOrd for PoseKey {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for PoseKey {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// Label counts per unique input: `(n_true, n_false)`; pairs keyed by their two poses.
#[derive(Default)]
struct Counts {
    unary: BTreeMap<(usize, usize), (f32, f32)>,
    nextto: BTreeMap<Vec<PoseKey>, (f32, f32)>,
}

/// Trains the perception on `ds` (demos, no labels) with the KB's abduction.
pub fn train<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    cfg: &PerceptionConfig,
    progress: &indicatif::ProgressBar,
) -> Result<(PerceptionNet, Tables, Vec<RoundReport>), super::LearnError> {
    let heads = Heads::of(kb)?;
    let device = crate::nn::device();
    crate::nn::seed(&device, cfg.seed);
    let mut net = PerceptionNet::new(
        heads.unary.len(),
        &heads.layout,
        (heads.pose_dim, cfg.whole_code),
        &device,
    );
    crate::nn::fingerprint(&net); // draw the initial weights now, in order
    let mut optim = AdamWConfig::new().with_weight_decay(5e-4).init();
    let trajs: Vec<DemoTrajectory<D>> = ds.demos.iter().map(DemoTrajectory::new).collect();
    let mut tables = Tables::of(&net.valid(), &heads, &crate::nn::inference_device());
    let mut reports = Vec::new();
    let mut ab = Abductor::new(kb)?;
    let learned = kb.spec.learned_mask();
    for round in 0..cfg.rounds {
        // Perceive and abduce.
        let mut counts = Counts::default();
        let mut fitted = 0;
        let mut n_labels = 0;
        for traj in &trajs {
            let perc = TablePerception {
                tables: &tables,
                traj,
            };
            let Ok(a) = ab.abduce(traj, &perc) else {
                continue;
            };
            fitted += 1;
            for l in a.labels.iter().filter(|l| l.weight > 0.0) {
                let s = &traj.scenes[l.t as usize];
                let slots: Vec<Option<usize>> = l
                    .args
                    .iter()
                    .map(|&id| traj.slot_of(l.t as usize, id as usize))
                    .collect();
                let entry = if let Some(c) = heads.unary.iter().position(|&p| p == l.pred) {
                    let Some(Some(o)) = slots.first() else {
                        continue;
                    };
                    counts
                        .unary
                        .entry((tables.code(&s.objects[*o]), c))
                        .or_default()
                } else if Some(l.pred) == heads.nextto {
                    let (Some(Some(a)), Some(Some(b))) = (slots.first(), slots.get(1)) else {
                        continue;
                    };
                    let (pa, pb) = (&s.objects[*a].pose, &s.objects[*b].pose);
                    counts
                        .nextto
                        .entry(pa.iter().chain(pb).map(|&v| PoseKey(v)).collect())
                        .or_default()
                } else {
                    continue;
                };
                if l.value {
                    entry.0 += 1.0
                } else {
                    entry.1 += 1.0
                }
                n_labels += 1;
            }
        }
        // An object part the demos never show satisfies no learned predicate (the open-world
        // prior that lets a perception trained without keys see a key as none of ball, box …).
        for c in 0..heads.unary.len() {
            counts.unary.entry((heads.layout.unknown(), c)).or_default();
        }
        let goals = if cfg.goal_weight > 0.0 {
            crate::learn::goal::prepare(kb, &trajs, &tables)
        } else {
            Vec::new()
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed ^ (round as u64) << 32);
        // Update.
        let mut last = 0.0;
        for step in 0..cfg.steps_per_round {
            let mut loss = balanced_loss(&net, &counts, &heads, &device);
            if !goals.is_empty() {
                let picked: Vec<usize> = (0..cfg.goal_batch.min(goals.len()))
                    .map(|_| rng.random_range(0..goals.len()))
                    .collect();
                if let Some(g) = crate::learn::goal::loss(
                    &net, &heads, &goals, &picked, &trajs, &learned, &device,
                ) {
                    loss = loss + g * cfg.goal_weight as f32;
                }
            }
            if step + 1 == cfg.steps_per_round {
                last = to_vec(loss.clone()).first().copied().unwrap_or(0.0);
            }
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(cfg.lr, net, grads);
        }
        tables = Tables::of(&net.valid(), &heads, &crate::nn::inference_device());
        reports.push(RoundReport {
            round,
            demos_fitted: fitted,
            labels: n_labels,
            final_loss: last,
        });
        progress.inc(1);
    }
    let net = net.forget_unseen(&seen_parts(&trajs, &heads.layout));
    let tables = Tables::of(&net.valid(), &heads, &crate::nn::inference_device());
    Ok((net, tables, reports))
}

/// Positive/negative-balanced BCE per predicate (Jacinle's `pn_balanced_binary_cross_entropy`),
/// averaged over the predicates that have labels.
fn balanced_loss(
    net: &PerceptionNet,
    counts: &Counts,
    heads: &Heads,
    device: &Device,
) -> Tensor<1> {
    let n_unary = heads.reads.len();
    let mut terms: Vec<Tensor<1>> = Vec::new();
    let mut n_preds = 0usize;
    if !counts.unary.is_empty() {
        let codes: Vec<usize> = {
            let mut c: Vec<usize> = counts.unary.keys().map(|k| k.0).collect();
            c.dedup();
            c
        };
        let row = |code: usize| codes.binary_search(&code).unwrap_or(0);
        let (mut pos, mut neg) = (vec![0f32; n_unary], vec![0f32; n_unary]);
        for (&(_, c), &(t, f)) in &counts.unary {
            pos[c] += t;
            neg[c] += f;
        }
        let mut w1 = vec![0f32; codes.len() * n_unary];
        let mut w0 = vec![0f32; codes.len() * n_unary];
        for (&(code, c), &(t, f)) in &counts.unary {
            let i = row(code) * n_unary + c;
            if pos[c] > 0.0 {
                w1[i] = t / (2.0 * pos[c]);
            }
            if neg[c] > 0.0 {
                w0[i] = f / (2.0 * neg[c]);
            }
            if code == heads.layout.unknown() && pos[c] + neg[c] > 0.0 {
                w0[i] = UNKNOWN_WEIGHT;
            }
        }
        n_preds += (0..n_unary).filter(|&c| pos[c] + neg[c] > 0.0).count();
        let idx = Tensor::<1, Int>::from_data(
            TensorData::new(
                codes.iter().map(|&c| c as i64).collect::<Vec<_>>(),
                [codes.len()],
            ),
            device,
        );
        let z = net.unary_logits(idx, &heads.reads, &heads.layout);
        let w1 = matrix(w1, codes.len(), n_unary, device);
        let w0 = matrix(w0, codes.len(), n_unary, device);
        let l = (w1 * log_sigmoid(z.clone()) + w0 * log_sigmoid(z.neg()))
            .sum()
            .neg();
        terms.push(l);
    }
    if !counts.nextto.is_empty() {
        let (pos, neg) = counts
            .nextto
            .values()
            .fold((0f32, 0f32), |a, v| (a.0 + v.0, a.1 + v.1));
        let n = counts.nextto.len();
        let width = 2 * heads.pose_dim.max(1);
        let mut poses = Vec::with_capacity(n * width);
        let (mut w1, mut w0) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (p, &(t, f)) in &counts.nextto {
            poses.extend(p.iter().map(|v| v.0));
            w1.push(if pos > 0.0 { t / (2.0 * pos) } else { 0.0 });
            w0.push(if neg > 0.0 { f / (2.0 * neg) } else { 0.0 });
        }
        n_preds += 1;
        let z = net.nextto_logits(matrix(poses, n, width, device));
        let l = (matrix(w1, n, 1, device) * log_sigmoid(z.clone())
            + matrix(w0, n, 1, device) * log_sigmoid(z.neg()))
        .sum()
        .neg();
        terms.push(l);
    }
    let total = terms
        .into_iter()
        .reduce(|a, b| a + b)
        .unwrap_or_else(|| Tensor::zeros([1], device));
    total / (n_preds.max(1) as f32)
}

/// Grounding accuracy on held-out demos: every KB-relevant learned predicate for every object
/// that is not scenery (pairs of them for `nextto`) in every state, thresholded at 0.5, against the truth;
/// micro-averaged. Also per predicate name.
#[derive(Clone, Debug, Serialize)]
pub struct Grounding {
    pub accuracy: f64,
    pub checked: usize,
    pub per_predicate: Vec<(String, f64)>,
}

pub fn grounding<D: Domain>(tables: &Tables, kb: &KnowledgeBase, ds: &Dataset<D>) -> Grounding {
    let domain = &kb.spec;
    let relevant = kb.relevant_predicates();
    let mut per: BTreeMap<u16, (usize, usize)> = BTreeMap::new();
    for d in &ds.demos {
        let traj = DemoTrajectory::new(d);
        for (t, (s, scene)) in traj.states.iter().zip(&traj.scenes).enumerate() {
            let ids: Vec<usize> = scene
                .objects
                .iter()
                .filter(|o| !o.scenery)
                .map(|o| o.id as usize)
                .collect();
            let slot = |id: usize| traj.slot_of(t, id).unwrap_or(0);
            for &p in tables.heads.unary.iter().filter(|p| relevant.contains(p)) {
                for &id in &ids {
                    let ok = (tables.prob::<D>(s, scene, p, &[slot(id)]) >= 0.5)
                        == traj.truth(t, p, &[id]);
                    let e = per.entry(p).or_default();
                    e.0 += ok as usize;
                    e.1 += 1;
                }
            }
            if let Some(p) = tables.heads.nextto.filter(|p| relevant.contains(p)) {
                for &a in &ids {
                    for &b in &ids {
                        if a == b {
                            continue;
                        }
                        let ok = (tables.prob::<D>(s, scene, p, &[slot(a), slot(b)]) >= 0.5)
                            == traj.truth(t, p, &[a, b]);
                        let e = per.entry(p).or_default();
                        e.0 += ok as usize;
                        e.1 += 1;
                    }
                }
            }
        }
    }
    Grounding::of(&per, domain)
}

impl Grounding {
    /// Micro-averaged and per-predicate accuracy from `(right, checked)` counts per predicate.
    pub fn of(
        per: &BTreeMap<u16, (usize, usize)>,
        domain: &crate::domain::DomainSpec,
    ) -> Grounding {
        let (right, total) = per.values().fold((0, 0), |a, v| (a.0 + v.0, a.1 + v.1));
        Grounding {
            accuracy: if total == 0 {
                1.0
            } else {
                right as f64 / total as f64
            },
            checked: total,
            per_predicate: per
                .iter()
                .map(|(&p, &(r, n))| {
                    (
                        domain.predicates[p as usize].name.clone(),
                        r as f64 / n.max(1) as f64,
                    )
                })
                .collect(),
        }
    }
}
