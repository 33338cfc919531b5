//! The fitting loop, on burn's autodiff tape or on the fused passes (`nn::fused`): the same seeded
//! batches in the same order either way; and the step timings `abil bench --train` prints.

use super::{
    BaselineHead, BcJob, BehaviourConfig, Example, HeadKind, Module, ModuleHead, ModuleJob, Trainer,
};
use crate::agent::features;
use crate::domain::{Scene, SceneSpec};
use crate::nn::fused::{AdamW, Batch, Caches, FusedNet, NetKind, Params};
use crate::nn::policy::{BehaviourNetConfig, ForgetUnused, SceneBatch};
use burn::nn::loss::CrossEntropyLossConfig;
use burn::optim::{AdamWConfig, GradientsParams};
use burn::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Tensors for a batch of examples: scenes, bound objects and goal tokens (one row per state,
/// window-major: for windows of two, row `2i` is example i's previous step and `2i + 1` its own),
/// and the decoder's action tokens `[B, T]` (0 = START, `a + 1`).
pub(super) struct BatchTensors {
    pub(super) scene: SceneBatch,
    pub(super) bound: Tensor<3>,
    pub(super) goal: Tensor<2, Int>,
    pub(super) prev: Tensor<2, Int>,
}

/// One batch of examples as flat rows. `windows`: give each example its previous step too (all
/// examples of a DT batch have one, or none have).
fn batch_rows(ex: &[&Example], windows: bool, spec: &SceneSpec) -> Batch {
    let with_prev = windows && ex.first().is_some_and(|e| e.prev.is_some());
    // (state, bound slots, goal) per row.
    let mut rows: Vec<(&Scene, &[usize], &[i64])> = Vec::new();
    let mut prev = Vec::new();
    for e in ex {
        if with_prev {
            let p = e
                .prev
                .as_deref()
                .expect("a window batch of examples with a previous step");
            rows.push((&p.state, &p.bound, e.goal.as_slice()));
            prev.extend([0, p.action + 1]);
        } else {
            prev.push(0);
        }
        rows.push((&e.state, &e.bound, e.goal.as_slice()));
    }
    let b = rows.len();
    let scenes: Vec<Vec<usize>> = rows
        .iter()
        .map(|r| features::behaviour_objects(r.0))
        .collect();
    let n = scenes.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let k = rows.iter().map(|r| r.1.len()).max().unwrap_or(1).max(1);
    let dim = spec.item_dim();
    let mut robot = Vec::with_capacity(b * rows.first().map_or(0, |r| r.0.agent.len()));
    let mut items = Vec::with_capacity(b * n * dim);
    let mut bound = Vec::with_capacity(b * k * dim);
    let width = rows.first().map_or(0, |r| r.2.len());
    let mut goal = Vec::with_capacity(b * width);
    for ((state, slots, g), all) in rows.iter().zip(&scenes) {
        robot.extend_from_slice(&state.agent);
        features::push_scene_items(state, all, n, spec, &mut items);
        let objs = if slots.is_empty() { all } else { *slots };
        features::push_scene_items(state, objs, k, spec, &mut bound);
        goal.extend(g.iter().map(|&t| t.max(0) as usize));
    }
    Batch {
        windows: ex.len(),
        t: if with_prev { 2 } else { 1 },
        robot,
        items,
        n,
        bound,
        k,
        goal,
        goal_width: width,
        prev,
        target: ex.iter().map(|e| e.action).collect(),
    }
}

/// A batch's rows as burn tensors.
fn batch_tensors(x: &Batch, device: &Device) -> BatchTensors {
    let (scene, bound, goal, prev) = x.tensors(device);
    BatchTensors {
        scene,
        bound,
        goal,
        prev,
    }
}

fn shuffled(n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(rng);
    idx
}

/// Seeded mini-batches of `examples`. With `windows`, a batch holds only examples with a previous
/// step or only examples without one, so its windows share a length.
fn batches(
    examples: &[Example],
    batch: usize,
    windows: bool,
    rng: &mut ChaCha8Rng,
) -> Vec<Vec<usize>> {
    let order = shuffled(examples.len(), rng);
    if !windows {
        return order.chunks(batch).map(<[usize]>::to_vec).collect();
    }
    let (two, one): (Vec<usize>, Vec<usize>) =
        order.into_iter().partition(|&i| examples[i].prev.is_some());
    let mut out: Vec<Vec<usize>> = two
        .chunks(batch)
        .chain(one.chunks(batch))
        .map(<[usize]>::to_vec)
        .collect();
    out.shuffle(rng);
    out
}

/// What a fit did, for `abil bench --train`: optimiser steps, examples seen, seconds, and the
/// matrix products of one step (fused only).
#[derive(Clone, Debug, Default)]
pub struct FitStats {
    pub steps: usize,
    pub examples: usize,
    pub seconds: f64,
    pub products: Vec<crate::nn::fused::Product>,
    /// Mean training loss of each epoch.
    pub losses: Vec<f32>,
}

/// Shows a fit's last epoch on the progress bar's message: which network, the epoch and its loss.
fn show_epoch(progress: &indicatif::ProgressBar, label: &str, epoch: usize, of: usize, loss: f32) {
    progress.set_message(format!("{label}: epoch {epoch}/{of}, loss {loss:.3}"));
}

/// The shared loop: shuffled mini-batches (seeded; windows of one length each for a DT head), AdamW
/// with weight decay 5e-4, cross-entropy of `logits` against each example's action, for the head's
/// epochs (`abil`: an ABIL module's). With the fused trainer (and no dropout) the same loop runs on
/// `nn::fused`'s hand-written passes over `net`'s weights, written back at the end. Returns the
/// network without autodiff.
/// Stops after `limit` optimiser steps when given.
fn fit_limited<M: burn::module::Module>(
    net: M,
    (examples, spec): (&[Example], &SceneSpec),
    (head, abil): (HeadKind, bool),
    (cfg, (kind, config)): (&BehaviourConfig, (NetKind, &BehaviourNetConfig)),
    progress: &indicatif::ProgressBar,
    logits: impl Fn(&M, BatchTensors) -> Tensor<2>,
    (limit, label): (Option<usize>, &str),
) -> (M, FitStats) {
    let dropout = head == HeadKind::Dt && cfg.dropout_of(abil) > 0.0;
    let mut stats = FitStats::default();
    let t0 = std::time::Instant::now();
    // The fused passes have no regression head: numbers the actions carry train on the tape.
    let values = config.action_values;
    if cfg.trainer == Trainer::Fused && !dropout && values == 0 {
        let params = Params::of(&net);
        if let Some(fused) = FusedNet::new(kind, config, &params.shapes) {
            let params = fit_fused(
                &fused,
                params,
                (examples, spec),
                (head, abil),
                cfg,
                progress,
                (limit, label, &mut stats),
            );
            stats.seconds = t0.elapsed().as_secs_f64();
            let net = params.write(net.valid().to_device(&crate::nn::inference_device()));
            return (net, stats);
        }
    }
    let mut net = net;
    let device = crate::nn::device();
    let windows = head == HeadKind::Dt;
    let epochs = cfg.epochs_of(head, abil);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut optim = AdamWConfig::new().with_weight_decay(5e-4).init();
    let ce = CrossEntropyLossConfig::new().init(&device);
    'epochs: for epoch in 0..epochs {
        let mut sum = 0.0;
        let mut n = 0usize;
        for chunk in batches(examples, cfg.batch, windows, &mut rng) {
            if limit.is_some_and(|l| stats.steps >= l) {
                break 'epochs;
            }
            let ex: Vec<&Example> = chunk.iter().map(|&i| &examples[i]).collect();
            let target = Tensor::from_data(
                TensorData::new(
                    ex.iter().map(|e| e.action as i64).collect::<Vec<_>>(),
                    [ex.len()],
                ),
                &device,
            );
            let rows = batch_rows(&ex, windows, spec);
            let out = logits(&net, batch_tensors(&rows, &device));
            let loss = if values == 0 {
                ce.forward(out, target)
            } else {
                regression_loss(out, target, &ex, (config.n_actions, values), &ce, &device)
            };
            sum += loss.clone().into_scalar::<f32>() as f64;
            n += 1;
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(cfg.lr_at(head, stats.steps), net, grads);
            stats.steps += 1;
            stats.examples += ex.len();
        }
        let mean = (sum / n.max(1) as f64) as f32;
        stats.losses.push(mean);
        show_epoch(progress, label, epoch + 1, epochs, mean);
        progress.inc(1);
    }
    stats.seconds = t0.elapsed().as_secs_f64();
    (net.valid().to_device(&crate::nn::inference_device()), stats)
}

/// The loss of a head that also regresses the numbers its actions carry: cross-entropy over the
/// `n_actions` logits (none for a single action), plus the mean squared error of the `values`
/// outputs after them against each example's numbers (zero-padded).
fn regression_loss(
    out: Tensor<2>,
    target: Tensor<1, Int>,
    ex: &[&Example],
    (n_actions, values): (usize, usize),
    ce: &burn::nn::loss::CrossEntropyLoss,
    device: &Device,
) -> Tensor<1> {
    let b = ex.len();
    let mut want = vec![0.0f32; b * values];
    for (i, e) in ex.iter().enumerate() {
        for (j, &v) in e.values.iter().take(values).enumerate() {
            want[i * values + j] = v;
        }
    }
    let want = crate::nn::matrix(want, b, values, device);
    let got = out.clone().slice([0..b, n_actions..n_actions + values]);
    let mse = (got - want).powi_scalar(2).mean();
    if n_actions > 1 {
        ce.forward(out.slice([0..b, 0..n_actions]), target) + mse
    } else {
        mse
    }
}

/// [`fit_limited`]'s loop on the fused network: the same batches in the same order, burn's AdamW.
fn fit_fused(
    net: &FusedNet,
    mut params: Params,
    (examples, spec): (&[Example], &SceneSpec),
    (head, abil): (HeadKind, bool),
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    (limit, label, stats): (Option<usize>, &str, &mut FitStats),
) -> Params {
    let windows = head == HeadKind::Dt;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut optim = AdamW::new(&params, 5e-4);
    let mut grads = params.zeros_like();
    let mut caches = Caches::default();
    let epochs = cfg.epochs_of(head, abil);
    'epochs: for epoch in 0..epochs {
        let mut sum = 0.0;
        let mut n = 0usize;
        for chunk in batches(examples, cfg.batch, windows, &mut rng) {
            if limit.is_some_and(|l| stats.steps >= l) {
                break 'epochs;
            }
            let ex: Vec<&Example> = chunk.iter().map(|&i| &examples[i]).collect();
            let rows = batch_rows(&ex, windows, spec);
            grads.fill_zero();
            let loss = if stats.steps == 0 {
                let (loss, log) = crate::nn::fused::logging_products(|| {
                    net.loss_and_grads(&params, &mut grads, &rows, &mut caches)
                });
                stats.products = log;
                loss
            } else {
                net.loss_and_grads(&params, &mut grads, &rows, &mut caches)
            };
            sum += loss as f64;
            n += 1;
            optim.step(cfg.lr_at(head, stats.steps), &mut params, &grads);
            stats.steps += 1;
            stats.examples += ex.len();
        }
        let mean = (sum / n.max(1) as f64) as f32;
        stats.losses.push(mean);
        show_epoch(progress, label, epoch + 1, epochs, mean);
        progress.inc(1);
    }
    params
}

/// The one-hot columns of an object row that no training example's object has set (a colour or
/// type the demos never showed): the fitted network forgets them ([`ForgetUnused`]), so such a
/// value reads as none rather than through random initial weights. Numeric columns are kept.
fn unused_columns(examples: &[Example], spec: &SceneSpec) -> Vec<bool> {
    let mut unused = spec.indicator_columns();
    let mut row = Vec::with_capacity(spec.item_dim());
    let states = examples
        .iter()
        .flat_map(|e| std::iter::once(&e.state).chain(e.prev.as_deref().map(|p| &p.state)));
    for s in states {
        for i in features::behaviour_objects(s) {
            row.clear();
            spec.push_row(&s.objects[i], &mut row);
            for (u, &x) in unused.iter_mut().zip(&row) {
                *u &= x == 0.0;
            }
        }
    }
    unused
}

/// Fits one module, stopping after `limit` optimiser steps when given.
pub(super) fn fit_module_limited(
    job: ModuleJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    limit: Option<usize>,
) -> (Module, FitStats) {
    let ModuleJob {
        op,
        actions,
        examples,
        net,
        config,
        scene,
    } = job;
    let unused = unused_columns(&examples, &scene);
    let (net, stats) = match net {
        ModuleHead::Bc(net) => {
            let (net, stats) = fit_limited(
                net,
                (&examples, &scene),
                (HeadKind::Bc, true),
                (cfg, (NetKind::Module, &config)),
                progress,
                |net, b| net.forward(b.scene, b.bound, b.goal),
                (limit, &format!("seed {} · ABIL-BC {op}", cfg.seed)),
            );
            (ModuleHead::Bc(net.forget_unused(&unused)), stats)
        }
        ModuleHead::Dt(net) => {
            let (net, stats) = fit_limited(
                net,
                (&examples, &scene),
                (HeadKind::Dt, true),
                (cfg, (NetKind::ModuleDt, &config)),
                progress,
                |net, b| net.forward(b.scene, b.bound, b.goal, b.prev),
                (limit, &format!("seed {} · ABIL-DT {op}", cfg.seed)),
            );
            (ModuleHead::Dt(net.forget_unused(&unused)), stats)
        }
    };
    (Module { op, actions, net }, stats)
}

/// Fits a baseline, stopping after `limit` optimiser steps when given.
pub(super) fn fit_bc_limited(
    job: BcJob,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    limit: Option<usize>,
) -> ((BaselineHead, Vec<String>), FitStats) {
    let BcJob {
        actions,
        examples,
        net,
        config,
        scene,
    } = job;
    let unused = unused_columns(&examples, &scene);
    let (net, stats) = match net {
        BaselineHead::Bc(net) => {
            let (net, stats) = fit_limited(
                net,
                (&examples, &scene),
                (HeadKind::Bc, false),
                (cfg, (NetKind::Bc, &config)),
                progress,
                |net, b| net.forward(b.scene, b.goal),
                (limit, &format!("seed {} · BC", cfg.seed)),
            );
            (BaselineHead::Bc(net.forget_unused(&unused)), stats)
        }
        BaselineHead::Dt(net) => {
            let (net, stats) = fit_limited(
                net,
                (&examples, &scene),
                (HeadKind::Dt, false),
                (cfg, (NetKind::Dt, &config)),
                progress,
                |net, b| net.forward(b.scene, b.goal, b.prev),
                (limit, &format!("seed {} · DT", cfg.seed)),
            );
            (BaselineHead::Dt(net.forget_unused(&unused)), stats)
        }
    };
    ((net, actions), stats)
}

/// Times the first `steps` optimiser steps of a module's fit (`abil bench --train`).
pub fn time_module(job: ModuleJob, cfg: &BehaviourConfig, steps: usize) -> FitStats {
    fit_module_limited(job, cfg, &indicatif::ProgressBar::hidden(), Some(steps)).1
}

/// Times the first `steps` optimiser steps of a baseline's fit (`abil bench --train`).
pub fn time_bc(job: BcJob, cfg: &BehaviourConfig, steps: usize) -> FitStats {
    fit_bc_limited(job, cfg, &indicatif::ProgressBar::hidden(), Some(steps)).1
}
