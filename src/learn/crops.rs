//! Perception from image crops, trained by abduction: where a domain's learners see each object as
//! a crop (the tabletop's 24 × 24), one small CNN ([`crate::nn::crops::CropNet`]) gives a logit per
//! learned unary predicate of the KB. Each round reads every crop of every demo, abduces with those
//! readings, and fits the net to the pseudo-labels with positive/negative-balanced BCE per
//! predicate, as the code-reading perception does; grounding is measured the same way.

use super::perception::{Grounding, RoundReport};
use crate::abduce::{Abductor, Perception};
use crate::demos::{Dataset, DemoTrajectory};
use crate::domain::{Domain, Trajectory};
use crate::kb::KnowledgeBase;
use crate::nn::crops::{CropNet, batch};
use crate::nn::to_vec;
use burn::module::Module as _;
use burn::optim::{AdamWConfig, GradientsParams};
use burn::tensor::activation::log_sigmoid;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CropConfig {
    pub rounds: usize,
    pub steps_per_round: usize,
    pub batch: usize,
    pub lr: f64,
    pub seed: u64,
}

impl Default for CropConfig {
    fn default() -> Self {
        CropConfig {
            rounds: 3,
            steps_per_round: 200,
            batch: 128,
            lr: 3e-3,
            seed: 33,
        }
    }
}

/// A trained crop perception: the net and which domain predicate each of its logits is.
pub struct CropPerception {
    pub net: CropNet,
    pub heads: Vec<u16>,
    pub side: usize,
}

/// Every crop's readings of one demo: `probs[t][slot][head]`.
pub struct Readings {
    probs: Vec<Vec<Vec<f32>>>,
}

/// A demo's readings as abduction's perception: a learned unary predicate with a head reads its
/// probability, anything else 0.5.
struct ReadPerception<'a, D: Domain> {
    readings: &'a Readings,
    heads: &'a [u16],
    traj: &'a DemoTrajectory<'a, D>,
}

impl<D: Domain> Perception for ReadPerception<'_, D> {
    fn prob(&self, t: usize, pred: u16, args: &[usize]) -> f32 {
        let (Some(h), [id]) = (self.heads.iter().position(|&p| p == pred), args) else {
            return 0.5;
        };
        self.traj
            .slot_of(t, *id)
            .and_then(|s| self.readings.probs.get(t)?.get(s)?.get(h).copied())
            .unwrap_or(0.5)
    }
}

fn crop_side<D: Domain>() -> Option<usize> {
    D::spec().scene.crop.map(|(w, h)| w.min(h) as usize)
}

impl CropPerception {
    /// Reads every crop of `traj` (in batches, on the CPU).
    pub fn read<D: Domain>(&self, traj: &DemoTrajectory<D>) -> Readings {
        let device = crate::nn::inference_device();
        let net = &self.net;
        let h = self.heads.len();
        let mut probs = Vec::with_capacity(traj.scenes.len());
        for scene in &traj.scenes {
            let crops: Vec<&[u8]> = scene
                .objects
                .iter()
                .map(|o| o.crop.as_ref().map_or(&[][..], |c| &c.pixels[..]))
                .collect();
            let v = if crops.is_empty() {
                Vec::new()
            } else {
                let z = to_vec(burn::tensor::activation::sigmoid(
                    net.logits(batch(&crops, self.side, &device)),
                ));
                z.chunks(h).map(<[f32]>::to_vec).collect()
            };
            probs.push(v);
        }
        Readings { probs }
    }
}

/// Trains a crop perception on `ds` (demos, no labels) with the KB's abduction. `None` when the
/// domain's scenes have no crops.
pub fn train<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    cfg: &CropConfig,
    progress: &indicatif::ProgressBar,
) -> Result<Option<(CropPerception, Vec<RoundReport>)>, super::LearnError> {
    let Some(side) = crop_side::<D>() else {
        return Ok(None);
    };
    let spec = &kb.spec;
    let heads: Vec<u16> = kb
        .relevant_predicates()
        .into_iter()
        .filter(|&p| {
            let s = &spec.predicates[p as usize];
            s.arity == 1 && s.kind == crate::domain::PredicateKind::Learned
        })
        .collect();
    let device = crate::nn::device();
    crate::nn::seed(&device, cfg.seed);
    let mut net = CropNet::new(side, heads.len(), &device);
    crate::nn::fingerprint(&net);
    let mut optim = AdamWConfig::new().with_weight_decay(5e-4).init();
    let trajs: Vec<DemoTrajectory<D>> = ds.demos.iter().map(DemoTrajectory::new).collect();
    let mut ab = Abductor::new(kb)?;
    let mut reports = Vec::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed);
    for round in 0..cfg.rounds {
        let perc = CropPerception {
            net: net.valid(),
            heads: heads.clone(),
            side,
        };
        // (demo, t, slot, head) → value, from every fitted demo's labels.
        let mut examples: Vec<(usize, usize, usize, usize, bool)> = Vec::new();
        let mut fitted = 0;
        for (i, traj) in trajs.iter().enumerate() {
            let readings = perc.read(traj);
            let p = ReadPerception {
                readings: &readings,
                heads: &heads,
                traj,
            };
            let Ok(a) = ab.abduce(traj, &p) else {
                continue;
            };
            fitted += 1;
            for l in a.labels.iter().filter(|l| l.weight > 0.0) {
                let (Some(h), [id]) = (heads.iter().position(|&p| p == l.pred), &l.args[..]) else {
                    continue;
                };
                if let Some(s) = traj.slot_of(l.t as usize, *id as usize) {
                    examples.push((i, l.t as usize, s, h, l.value));
                }
            }
        }
        // Balanced per predicate: each example weighs 1 / (2 · its side's count).
        let mut count: BTreeMap<(usize, bool), f32> = BTreeMap::new();
        for e in &examples {
            *count.entry((e.3, e.4)).or_default() += 1.0;
        }
        let mut last = 0.0;
        for step in 0..cfg.steps_per_round {
            if examples.is_empty() {
                break;
            }
            let picked: Vec<&(usize, usize, usize, usize, bool)> = (0..cfg.batch)
                .map(|_| &examples[rng.random_range(0..examples.len())])
                .collect();
            let crops: Vec<&[u8]> = picked
                .iter()
                .map(|&&(i, t, s, _, _)| {
                    trajs[i].scenes[t].objects[s]
                        .crop
                        .as_ref()
                        .map_or(&[][..], |c| &c.pixels[..])
                })
                .collect();
            let hn = heads.len();
            let (mut w1, mut w0) = (vec![0f32; picked.len() * hn], vec![0f32; picked.len() * hn]);
            for (k, &&(_, _, _, h, v)) in picked.iter().enumerate() {
                let w = 1.0 / (2.0 * count[&(h, v)]);
                if v {
                    w1[k * hn + h] = w;
                } else {
                    w0[k * hn + h] = w;
                }
            }
            let total: f32 = w1.iter().chain(&w0).sum::<f32>().max(1e-12);
            let z = net.logits(batch(&crops, side, &device));
            let m1 = crate::nn::matrix(w1, picked.len(), hn, &device);
            let m0 = crate::nn::matrix(w0, picked.len(), hn, &device);
            let loss = (m1 * log_sigmoid(z.clone()) + m0 * log_sigmoid(z.neg()))
                .sum()
                .neg()
                / total;
            if step + 1 == cfg.steps_per_round {
                last = to_vec(loss.clone()).first().copied().unwrap_or(0.0);
            }
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(cfg.lr, net, grads);
        }
        reports.push(RoundReport {
            round,
            demos_fitted: fitted,
            labels: examples.len(),
            final_loss: last,
        });
        progress.inc(1);
    }
    Ok(Some((
        CropPerception {
            net: net.valid(),
            heads,
            side,
        },
        reports,
    )))
}

/// Grounding accuracy of a crop perception on held-out demos: every head for every object that
/// is not scenery in every state, thresholded at 0.5, against the truth; micro-averaged, and per
/// predicate.
pub fn grounding<D: Domain>(p: &CropPerception, kb: &KnowledgeBase, ds: &Dataset<D>) -> Grounding {
    let mut per: BTreeMap<u16, (usize, usize)> = BTreeMap::new();
    for d in &ds.demos {
        let traj = DemoTrajectory::new(d);
        let r = p.read(&traj);
        for (t, scene) in traj.scenes.iter().enumerate() {
            for (s, o) in scene.objects.iter().enumerate().filter(|(_, o)| !o.scenery) {
                for (h, &pred) in p.heads.iter().enumerate() {
                    let ok = (r.probs[t][s][h] >= 0.5) == traj.truth(t, pred, &[o.id as usize]);
                    let e = per.entry(pred).or_default();
                    e.0 += ok as usize;
                    e.1 += 1;
                }
            }
        }
    }
    Grounding::of(&per, &kb.spec)
}
