//! Dataset generation: each demo from its own seed (so the result does not depend on thread
//! scheduling), in parallel, with a progress bar. Generic over the domain: the domain's generator
//! and expert make each demo.

use super::{Dataset, DatasetHeader, Demo};
use crate::domain::{Domain, GenError};
use rayon::prelude::*;

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct GenConfig<D: Domain> {
    pub task: D::Task,
    pub variant: D::Variant,
    pub rules: D::Rules,
    pub count: usize,
    pub seed: u64,
    /// Probability that a demo deliberately heads for a wrong object (the authors use 0.4 for
    /// grounding data).
    pub fail_prob: f64,
}

impl<D: Domain> GenConfig<D> {
    pub fn with_rules(
        task: D::Task,
        variant: D::Variant,
        rules: D::Rules,
        count: usize,
        seed: u64,
    ) -> GenConfig<D> {
        GenConfig {
            task,
            variant,
            rules,
            count,
            seed,
            fail_prob: 0.0,
        }
    }
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of demo `index` in a dataset with base seed `base`.
pub fn demo_seed(base: u64, index: u64) -> u64 {
    splitmix64(base ^ splitmix64(index))
}

fn check<D: Domain>(cfg: &GenConfig<D>) -> Result<(), GenError> {
    if !D::variants(cfg.task).contains(&cfg.variant) {
        return Err(GenError::NoSuchVariant {
            task: D::task_name(cfg.task),
            variant: D::variant_name(cfg.variant),
            available: D::variants(cfg.task)
                .iter()
                .map(|&v| D::variant_name(v))
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    if !(0.0..=1.0).contains(&cfg.fail_prob) {
        return Err(GenError::FailProb(cfg.fail_prob));
    }
    Ok(())
}

/// Generates the demo with seed `seed` (the domain's generator and expert, `expert` its scratch).
pub fn generate_one<D: Domain>(
    cfg: &GenConfig<D>,
    seed: u64,
    expert: &mut D::Expert,
) -> Result<Demo<D>, GenError> {
    check(cfg)?;
    let g = D::generate(
        cfg.task,
        cfg.variant,
        cfg.rules,
        cfg.fail_prob,
        seed,
        expert,
    )?;
    Ok(Demo {
        task: cfg.task,
        variant: cfg.variant,
        seed,
        mission: g.mission,
        initial: g.initial,
        actions: g.actions,
        success: g.success,
        legs: g.legs,
    })
}

/// Generates a whole dataset in parallel. `progress` is advanced by one per demo.
pub fn generate<D: Domain>(
    cfg: &GenConfig<D>,
    progress: &indicatif::ProgressBar,
) -> Result<Dataset<D>, GenError> {
    check(cfg)?;
    let demos = (0..cfg.count as u64)
        .into_par_iter()
        .map_init(D::expert, |expert, i| {
            let d = generate_one(cfg, demo_seed(cfg.seed, i), expert);
            progress.inc(1);
            d
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Dataset {
        header: DatasetHeader {
            domain: D::NAME.into(),
            task: cfg.task,
            variant: cfg.variant,
            rules: cfg.rules,
            seed: cfg.seed,
            fail_prob: cfg.fail_prob,
            count: demos.len(),
        },
        demos,
    })
}
