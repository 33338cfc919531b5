//! Evaluation: roll policies out in fresh episodes (30-action cap, success = the mission predicate
//! after a step), success over episodes × seeds, and the time per episode.

pub mod table;

use crate::envs::babyai::state::ObjectState;
use crate::envs::babyai::tasks::{self, EVAL_MAX_ACTIONS};
use crate::envs::babyai::{RuleSet, Task, Variant};
use crate::policy::Policy;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::time::Instant;

#[derive(Clone, Debug, Serialize)]
pub struct EvalResult {
    pub episodes: usize,
    pub successes: usize,
    /// Mean wall time per episode, seconds.
    pub seconds_per_episode: f64,
}

impl EvalResult {
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.episodes.max(1) as f64
    }
}

/// Runs `episodes` episodes of `task`/`variant` from evaluation seed `seed` (episode i uses its own
/// stream, so methods see the same layouts).
pub fn evaluate(
    policy: &mut dyn Policy,
    task: Task,
    variant: Variant,
    episodes: usize,
    seed: u64,
) -> EvalResult {
    let t0 = Instant::now();
    let mut successes = 0;
    for i in 0..episodes {
        let mut rng =
            ChaCha8Rng::seed_from_u64(crate::demos::demo_seed(seed ^ 0x5eed_e7a1, i as u64));
        let mut ep = tasks::generate(task, variant, RuleSet::Abil, &mut rng);
        while ep.mission.holds(&ep.world) {
            ep = tasks::generate(task, variant, RuleSet::Abil, &mut rng);
        }
        let mut w = ep.world;
        for _ in 0..EVAL_MAX_ACTIONS {
            let s = ObjectState::of(&w);
            let Some(a) = policy.act(&s, &ep.mission).action else {
                break;
            };
            w.step(a);
            if ep.mission.holds(&w) {
                successes += 1;
                break;
            }
        }
    }
    EvalResult {
        episodes,
        successes,
        seconds_per_episode: t0.elapsed().as_secs_f64() / episodes.max(1) as f64,
    }
}

/// Mean and (population) standard deviation.
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len().max(1) as f64;
    let m = xs.iter().sum::<f64>() / n;
    (
        m,
        (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}
