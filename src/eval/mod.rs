//! Evaluation: roll policies out in fresh episodes (the task's action cap from its manifest,
//! success = the mission predicate after a step), success over episodes × seeds, and the time per
//! episode.

pub mod table;

use crate::domain::{Domain, Episode};
use crate::policy::{Decision, Policy};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::time::Instant;

#[derive(Clone, Debug, Serialize)]
pub struct EvalResult {
    pub episodes: usize,
    pub successes: usize,
    /// The sum over episodes of the domain's score of the last world (`Domain::score`: 1 for a
    /// success and 0 otherwise, or the tabletop's total reward).
    pub score: f64,
    /// Mean wall time per episode, seconds.
    pub seconds_per_episode: f64,
}

impl EvalResult {
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.episodes.max(1) as f64
    }
    /// The mean score per episode: what a table reports (the success rate where the domain's
    /// score is success).
    pub fn mean_score(&self) -> f64 {
        self.score / self.episodes.max(1) as f64
    }
}

/// Runs `episodes` episodes of `task`/`variant` from evaluation seed `seed` (episode i uses its own
/// stream, so methods see the same layouts), each at most `cap` actions.
pub fn evaluate<D: Domain>(
    policy: &mut dyn Policy<D>,
    task: D::Task,
    variant: D::Variant,
    episodes: usize,
    seed: u64,
    cap: usize,
) -> EvalResult {
    let t0 = Instant::now();
    let mut successes = 0;
    let mut score = 0.0;
    for i in 0..episodes {
        let ep = episode::<D>(task, variant, seed, i);
        let cap = D::mission_cap(&ep.mission).map_or(cap, |c| c.min(cap));
        let mut w = ep.world;
        policy.reset();
        for _ in 0..cap {
            let s = D::observe(&w);
            let Some(a) = policy.act(&s, &ep.mission).action else {
                break;
            };
            D::step(&mut w, a);
            if D::success(&ep.mission, &w) {
                successes += 1;
                break;
            }
        }
        score += D::score(&ep.mission, &w);
    }
    EvalResult {
        episodes,
        successes,
        score,
        seconds_per_episode: t0.elapsed().as_secs_f64() / episodes.max(1) as f64,
    }
}

/// Evaluation episode `i` of seed `seed`: its own random stream, redrawn while the mission already
/// holds at the start.
/// The domain's default rules apply.
pub fn episode<D: Domain>(task: D::Task, variant: D::Variant, seed: u64, i: usize) -> Episode<D> {
    let mut rng = ChaCha8Rng::seed_from_u64(crate::demos::demo_seed(seed ^ 0x5eed_e7a1, i as u64));
    let rules = D::Rules::default();
    let mut ep = D::level(task, variant, rules, &mut rng);
    while D::success(&ep.mission, &ep.world) {
        ep = D::level(task, variant, rules, &mut rng);
    }
    ep
}

/// One episode played to its end, step by step: what the rollout viewer and `abil record rollout`
/// show.
#[derive(Clone, Debug)]
pub struct Rollout<D: Domain> {
    pub mission: D::Mission,
    /// Worlds `w_0 … w_T`.
    pub worlds: Vec<D::World>,
    /// The decision taken in each `w_t`, `t < T`.
    pub decisions: Vec<Decision<D>>,
    pub success: bool,
}

/// Plays `ep` with `policy`, at most `cap` actions (fewer where the mission sets its own limit).
pub fn rollout<D: Domain>(policy: &mut dyn Policy<D>, ep: &Episode<D>, cap: usize) -> Rollout<D> {
    let cap = D::mission_cap(&ep.mission).map_or(cap, |c| c.min(cap));
    let mut w = ep.world.clone();
    policy.reset();
    let mut out = Rollout {
        mission: ep.mission.clone(),
        worlds: vec![w.clone()],
        decisions: Vec::new(),
        success: false,
    };
    for _ in 0..cap {
        let d = policy.act(&D::observe(&w), &ep.mission);
        let Some(a) = d.action else {
            out.decisions.push(d);
            break;
        };
        D::step(&mut w, a);
        out.decisions.push(d);
        out.worlds.push(w.clone());
        if D::success(&ep.mission, &w) {
            out.success = true;
            break;
        }
    }
    out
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
