//! Dataset generation: each demo from its own seed (so the result does not depend on thread
//! scheduling), in parallel, with a progress bar.

use super::{Dataset, DatasetHeader, Demo};
use crate::envs::babyai::expert::{Leg, LegGoal, Match, Planner, legs_for};
use crate::envs::babyai::tasks::{self, Episode};
use crate::envs::babyai::{Action, Mission, ObjType, RuleSet, Task, Variant};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Layouts tried per demo before giving up (the paper's tasks need a handful at most).
const MAX_LAYOUTS: usize = 1000;

/// What to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct GenConfig {
    pub task: Task,
    pub variant: Variant,
    pub rules: RuleSet,
    pub count: usize,
    pub seed: u64,
    /// Probability that a demo deliberately heads for a wrong object (the authors use 0.4 for
    /// grounding data).
    pub fail_prob: f64,
}

impl GenConfig {
    pub fn new(task: Task, variant: Variant, count: usize, seed: u64) -> GenConfig {
        GenConfig {
            task,
            variant,
            rules: RuleSet::Abil,
            count,
            seed,
            fail_prob: 0.0,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum GenError {
    #[error("{task} has no {variant} variant (the paper evaluates it in: {available})")]
    NoSuchVariant {
        task: &'static str,
        variant: &'static str,
        available: String,
    },
    #[error("fail probability {0} is not within [0, 1]")]
    FailProb(f64),
    #[error("demo seed {seed}: no solvable {task} layout in {MAX_LAYOUTS} tries")]
    Unsolvable { task: &'static str, seed: u64 },
    #[error("demo seed {seed}: the expert's plan for {task} did not reach the goal (a bug)")]
    ExpertFailed { task: &'static str, seed: u64 },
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

fn check(cfg: &GenConfig) -> Result<(), GenError> {
    if !cfg.task.variants().contains(&cfg.variant) {
        return Err(GenError::NoSuchVariant {
            task: cfg.task.name(),
            variant: cfg.variant.name(),
            available: cfg
                .task
                .variants()
                .iter()
                .map(|v| v.name())
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    if !(0.0..=1.0).contains(&cfg.fail_prob) {
        return Err(GenError::FailProb(cfg.fail_prob));
    }
    Ok(())
}

/// The expert's legs for a task (Unlock fetches the key first; Put carries ball or box, 50/50,
/// as the authors' expert does).
/// The legs the expert follows for `task` in `ep` (Unlock fetches the door's key first; Put carries
/// either object to the other, chosen by `rng`).
pub fn expert_legs(task: Task, ep: &Episode, rng: &mut ChaCha8Rng) -> Vec<Leg> {
    match (task, ep.mission) {
        (Task::Unlock, Mission::Open { colour }) => {
            let mut legs = vec![Leg {
                goal: LegGoal::Face(Match::of(ObjType::Key, colour)),
                then: Some(Action::Pickup),
            }];
            legs.extend(legs_for(&ep.mission));
            legs
        }
        (_, Mission::Put { a, b }) if rng.random_bool(0.5) => {
            legs_for(&Mission::Put { a: b, b: a })
        }
        (_, m) => legs_for(&m),
    }
}

/// Legs that head for a wrong object: a random object that does not satisfy the mission (any
/// object when none is wrong). Put picks an object up and puts it straight back.
fn decoy_legs(task: Task, ep: &Episode, rng: &mut ChaCha8Rng) -> Vec<Leg> {
    let w = &ep.world;
    let pick = |rng: &mut ChaCha8Rng,
                ok: &dyn Fn(&crate::envs::babyai::Obj) -> bool,
                wrong: &dyn Fn(&crate::envs::babyai::Obj) -> bool| {
        let all: Vec<_> = w
            .grid_objects()
            .filter(|(_, o)| ok(o))
            .map(|(p, o)| (p, *o))
            .collect();
        let wrong_ones: Vec<_> = all.iter().copied().filter(|(_, o)| wrong(o)).collect();
        let pool = if wrong_ones.is_empty() {
            all
        } else {
            wrong_ones
        };
        pool.get(rng.random_range(0..pool.len().max(1))).copied()
    };
    let not_wall = |o: &crate::envs::babyai::Obj| o.kind != ObjType::Wall;
    let target = |o: &crate::envs::babyai::Obj| match ep.mission {
        Mission::Goto { kind, colour } | Mission::Pickup { kind, colour } => {
            o.kind == kind && o.colour == colour
        }
        Mission::Open { colour } => o.colour == colour,
        Mission::Put { .. } => false,
    };
    match (task, ep.mission) {
        (Task::Unlock, Mission::Open { colour }) => {
            let key = pick(rng, &|o| o.kind == ObjType::Key, &|o| o.colour != colour);
            let mut legs = key
                .map(|(_, k)| {
                    vec![Leg {
                        goal: LegGoal::Face(Match::id(k.id)),
                        then: Some(Action::Pickup),
                    }]
                })
                .unwrap_or_default();
            legs.extend(legs_for(&ep.mission));
            legs
        }
        (_, Mission::Put { a, .. }) => match pick(rng, &|o| o.kind == a, &|_| true) {
            Some((p, o)) => vec![
                Leg {
                    goal: LegGoal::Face(Match::id(o.id)),
                    then: Some(Action::Pickup),
                },
                Leg {
                    goal: LegGoal::FaceEmptyAt(p),
                    then: Some(Action::Drop),
                },
            ],
            None => Vec::new(),
        },
        (_, Mission::Open { .. }) => match pick(rng, &|o| o.kind == ObjType::Door, &|o| !target(o))
        {
            Some((_, d)) => vec![Leg {
                goal: LegGoal::Face(Match::id(d.id)),
                then: Some(Action::Toggle),
            }],
            None => Vec::new(),
        },
        (_, m) => match pick(rng, &not_wall, &|o| !target(o)) {
            Some((_, o)) => {
                let then = matches!(m, Mission::Pickup { .. }).then_some(Action::Pickup);
                vec![Leg {
                    goal: LegGoal::Face(Match::id(o.id)),
                    then,
                }]
            }
            None => Vec::new(),
        },
    }
}

/// What a leg aimed at, read off the world at its last pose (`w` before its terminal action).
fn leg_truth(
    leg: &Leg,
    w: &crate::envs::babyai::World,
    end: usize,
    terminal: bool,
) -> super::LegTruth {
    let front = w.front_pos();
    let faced = w.get(front).map(|o| o.id);
    let held = w.carrying.map(|o| o.id);
    let (target, acted_on) = match leg.goal {
        LegGoal::Face(_) => (faced, faced),
        LegGoal::FaceEmptyNextTo(m) => {
            let next = [0u8, 1, 2, 3]
                .iter()
                .filter_map(|&d| w.get(front.step(crate::envs::babyai::Dir(d))))
                .filter(|o| m.accepts(o))
                .map(|o| o.id)
                .min();
            (next, held)
        }
        LegGoal::FaceEmptyAt(_) => (held, held),
    };
    super::LegTruth {
        end: end as u16,
        target: target.unwrap_or(u16::MAX),
        acted_on: acted_on.unwrap_or(u16::MAX),
        terminal,
    }
}

/// Generates the demo with seed `seed`. Success is the mission predicate after each step; the demo
/// stops at the first step where it holds.
pub fn generate_one(cfg: &GenConfig, seed: u64, planner: &mut Planner) -> Result<Demo, GenError> {
    check(cfg)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let fail = cfg.fail_prob > 0.0 && rng.random_bool(cfg.fail_prob);
    for _ in 0..MAX_LAYOUTS {
        let ep = tasks::generate(cfg.task, cfg.variant, cfg.rules, &mut rng);
        if ep.mission.holds(&ep.world) {
            continue;
        }
        let legs = if fail {
            decoy_legs(cfg.task, &ep, &mut rng)
        } else {
            expert_legs(cfg.task, &ep, &mut rng)
        };
        if legs.is_empty() {
            continue;
        }
        let Some(plan) = planner.plan(&ep.world, &legs) else {
            continue;
        };
        let legs_plan = legs;
        let mut w = ep.world.clone();
        let mut actions = Vec::with_capacity(plan.len());
        let mut success = false;
        let mut legs = Vec::with_capacity(legs_plan.len());
        let mut leg_i = 0;
        for a in plan {
            let before = w.clone();
            w.step(a);
            actions.push(a);
            // A leg ends with its terminal action, or (no terminal) where the plan ends.
            if let Some(leg) = legs_plan.get(leg_i) {
                let ends = match leg.then {
                    Some(t) => a == t,
                    None => false,
                };
                if ends {
                    legs.push(leg_truth(leg, &before, actions.len(), true));
                    leg_i += 1;
                }
            }
            if ep.mission.holds(&w) {
                success = true;
                break;
            }
        }
        if let Some(leg) = legs_plan.get(leg_i)
            && leg.then.is_none()
        {
            legs.push(leg_truth(leg, &w, actions.len(), false));
        }
        if !fail && !success {
            return Err(GenError::ExpertFailed {
                task: cfg.task.name(),
                seed,
            });
        }
        if actions.is_empty() {
            continue;
        }
        return Ok(Demo {
            task: cfg.task,
            variant: cfg.variant,
            seed,
            mission: ep.mission,
            initial: ep.world,
            actions,
            success,
            legs,
        });
    }
    Err(GenError::Unsolvable {
        task: cfg.task.name(),
        seed,
    })
}

/// Generates a whole dataset in parallel. `progress` is advanced by one per demo.
pub fn generate(cfg: &GenConfig, progress: &indicatif::ProgressBar) -> Result<Dataset, GenError> {
    check(cfg)?;
    let demos = (0..cfg.count as u64)
        .into_par_iter()
        .map_init(Planner::new, |planner, i| {
            let d = generate_one(cfg, demo_seed(cfg.seed, i), planner);
            progress.inc(1);
            d
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Dataset {
        header: DatasetHeader {
            domain: "babyai".into(),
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
