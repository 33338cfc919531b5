//! `abil table babyai`: the paper's Table 1 end to end — demos, perception by abduction, behaviour
//! modules, the BC baseline, evaluation — for every task, seed and variant.

use super::{EvalResult, evaluate, mean_std};
use crate::abduce::Abductor;
use crate::demos::{GenConfig, generate};
use crate::envs::babyai::trajectory::BabyAiTrajectory;
use crate::envs::babyai::{Task, Variant};
use crate::kb::KnowledgeBase;
use crate::learn::behaviour::{BehaviourConfig, fit_bc, fit_modules, prepare_bc, prepare_modules};
use crate::learn::perception::{PerceptionConfig, TablePerception, grounding, train};
use crate::policy::{AbilPolicy, BcPolicy};
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct TableConfig {
    pub demos: usize,
    pub episodes: usize,
    pub seeds: Vec<u64>,
    pub perception: PerceptionConfig,
    pub behaviour: BehaviourConfig,
    pub tasks: Vec<Task>,
    /// Force the perception's accuracy (flip table entries) before abduction and acting.
    pub forced_grounding: Option<f64>,
    /// Save perception, modules and baseline weights (burnpack) under this folder.
    pub checkpoints: Option<std::path::PathBuf>,
}

impl TableConfig {
    /// The paper's protocol: 1000 demos, 100 episodes, 3 seeds.
    pub fn full() -> TableConfig {
        TableConfig {
            demos: 1000,
            episodes: 100,
            seeds: vec![0, 1, 2],
            perception: PerceptionConfig::default(),
            behaviour: BehaviourConfig::default(),
            tasks: Task::PAPER.to_vec(),
            forced_grounding: None,
            checkpoints: None,
        }
    }
    /// Small enough for tests and CI.
    pub fn quick() -> TableConfig {
        TableConfig {
            demos: 500,
            episodes: 40,
            seeds: vec![0],
            perception: PerceptionConfig {
                rounds: 2,
                steps_per_round: 150,
                ..PerceptionConfig::default()
            },
            behaviour: BehaviourConfig {
                epochs: 40,
                ..BehaviourConfig::default()
            },
            tasks: Task::PAPER.to_vec(),
            forced_grounding: None,
            checkpoints: None,
        }
    }
}

/// One method on one task and variant over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub task: Task,
    pub variant: Variant,
    pub method: &'static str,
    pub mean: f64,
    pub std: f64,
    pub seconds_per_episode: f64,
    pub per_seed: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct TaskReport {
    pub task: Task,
    pub cells: Vec<Cell>,
    /// Grounding accuracy per seed on held-out demos.
    pub grounding: Vec<f64>,
    /// Per seed: fingerprints of the trained weights (perception, BC, then each module).
    pub weights: Vec<Vec<u64>>,
    pub train_seconds: f64,
}

/// Paper Table 1 values: (task, variant) → (BC, DT, PDSketch, ABIL-BC, ABIL-DT).
pub fn paper(task: Task, variant: Variant) -> Option<[f64; 5]> {
    use Task::*;
    use Variant::*;
    Some(match (task, variant) {
        (GotoSingle, Basic) => [1.00, 0.893, 1.00, 1.00, 0.963],
        (Goto, Basic) => [0.843, 0.720, 1.00, 0.900, 0.900],
        (Goto, Gen) => [0.743, 0.583, 1.00, 0.777, 0.793],
        (Pickup, Basic) => [0.723, 0.490, 0.990, 0.847, 0.845],
        (Pickup, Gen) => [0.533, 0.320, 0.973, 0.730, 0.763],
        (Open, Basic) => [0.933, 0.493, 1.00, 0.963, 0.923],
        (Open, Gen) => [0.877, 0.440, 1.00, 0.927, 0.857],
        (Put, Basic) => [0.950, 0.910, 0.697, 0.940, 0.953],
        (Put, Gen) => [0.260, 0.380, 0.417, 0.637, 0.593],
        (Unlock, Basic) => [0.957, 0.990, 0.293, 0.967, 0.993],
        (Unlock, Gen) => [0.910, 0.990, 0.247, 0.963, 0.993],
        _ => return None,
    })
}

/// What to train on and what to evaluate: usually one task and its KB; for zero-shot, the training
/// mix with its KB and Unlock with Unlock's KB (the modules are shared by operator name).
pub struct Protocol<'k> {
    pub train_task: Task,
    pub train_kb: &'k KnowledgeBase,
    /// `(task, variant, KB the ABIL policy runs)`.
    pub evals: Vec<(Task, Variant, &'k KnowledgeBase)>,
}

impl<'k> Protocol<'k> {
    pub fn same(task: Task, kb: &'k KnowledgeBase) -> Protocol<'k> {
        Protocol {
            train_task: task,
            train_kb: kb,
            evals: task.variants().iter().map(|&v| (task, v, kb)).collect(),
        }
    }
}

/// Trains and evaluates every method on one task. `progress` advances per training round and
/// epoch and per evaluation.
pub fn run_task(
    task: Task,
    kb: &KnowledgeBase,
    cfg: &TableConfig,
    progress: &indicatif::ProgressBar,
) -> Result<TaskReport, String> {
    run(&Protocol::same(task, kb), cfg, progress)
}

/// Flips each perception table entry to the other side of 0.5 with probability `1 − accuracy`
/// (the paper's imperfect-grounding study, Table 5), deterministically from `seed`.
pub fn corrupt(tables: &mut crate::learn::perception::Tables, accuracy: f64, seed: u64) {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0xbad_9e0);
    for p in tables.unary.iter_mut().chain(tables.nextto.iter_mut()) {
        if rng.random_bool((1.0 - accuracy).clamp(0.0, 1.0)) {
            *p = 1.0 - *p;
        }
    }
}

pub fn run(
    proto: &Protocol,
    cfg: &TableConfig,
    progress: &indicatif::ProgressBar,
) -> Result<TaskReport, String> {
    let t0 = std::time::Instant::now();
    let kb = proto.train_kb;
    let task = proto.train_task;
    let mut abil: Vec<Vec<EvalResult>> = vec![Vec::new(); proto.evals.len()];
    let mut bc: Vec<Vec<EvalResult>> = vec![Vec::new(); proto.evals.len()];
    let mut ground = Vec::new();
    let mut weights = Vec::new();
    for &seed in &cfg.seeds {
        let hidden = indicatif::ProgressBar::hidden();
        let ds = generate(
            &GenConfig::new(task, Variant::Basic, cfg.demos, seed),
            &hidden,
        )
        .map_err(|e| e.to_string())?;
        let held_out = generate(
            &GenConfig::new(task, Variant::Basic, 100, seed + 1000),
            &hidden,
        )
        .map_err(|e| e.to_string())?;
        let pcfg = PerceptionConfig {
            seed,
            ..cfg.perception.clone()
        };
        let (pnet, mut tables, _) = train(kb, &ds, &pcfg, progress)?;
        if let Some(acc) = cfg.forced_grounding {
            corrupt(&mut tables, acc, seed);
        }
        ground.push(grounding(&tables, kb, &held_out).accuracy);
        let mut ab = Abductor::new(kb)?;
        let abductions: Vec<_> = ds
            .demos
            .iter()
            .map(|d| {
                let traj = BabyAiTrajectory::new(d);
                ab.abduce(
                    &traj,
                    &TablePerception {
                        tables: &tables,
                        traj: &traj,
                    },
                )
                .ok()
            })
            .collect();
        let bcfg = BehaviourConfig {
            seed,
            ..cfg.behaviour.clone()
        };
        // Initialise in order (seeded), then fit ABIL's modules and the baseline on two threads.
        let module_jobs = prepare_modules(kb, &ds, &abductions, &bcfg)?;
        let bc_job = prepare_bc(kb, &ds, &bcfg);
        let (modules, (bc_net, bc_actions)) = std::thread::scope(|sc| {
            let m = sc.spawn(|| fit_modules(module_jobs, &bcfg, progress));
            let b = fit_bc(bc_job, &bcfg, progress);
            (m.join().expect("module training panicked"), b)
        });
        if let Some(dir) = &cfg.checkpoints {
            let dir = dir.join(format!("{}-seed{seed}", task.name()));
            use burn::module::Module as _;
            crate::learn::checkpoint::save(&dir, &pnet.valid(), &modules, &bc_net)
                .map_err(|e| e.to_string())?;
        }
        let mut w = vec![
            crate::nn::fingerprint(&pnet),
            crate::nn::fingerprint(&bc_net),
        ];
        w.extend(modules.iter().map(|m| crate::nn::fingerprint(&m.net)));
        weights.push(w);
        let mut bc_policy = BcPolicy {
            kb,
            net: bc_net,
            actions: bc_actions,
            device: burn::prelude::Device::flex(),
        };
        for (k, &(etask, variant, ekb)) in proto.evals.iter().enumerate() {
            let mut abil_policy = AbilPolicy::new(ekb, tables.clone(), modules.clone());
            abil[k].push(evaluate(
                &mut abil_policy,
                etask,
                variant,
                cfg.episodes,
                seed + 1,
            ));
            bc[k].push(evaluate(
                &mut bc_policy,
                etask,
                variant,
                cfg.episodes,
                seed + 1,
            ));
            progress.inc(1);
        }
    }
    let mut cells = Vec::new();
    for (k, &(etask, variant, _)) in proto.evals.iter().enumerate() {
        for (method, results) in [("BC", &bc[k]), ("ABIL-BC", &abil[k])] {
            let rates: Vec<f64> = results.iter().map(EvalResult::rate).collect();
            let (mean, std) = mean_std(&rates);
            let secs = results.iter().map(|r| r.seconds_per_episode).sum::<f64>()
                / results.len().max(1) as f64;
            cells.push(Cell {
                task: etask,
                variant,
                method,
                mean,
                std,
                seconds_per_episode: secs,
                per_seed: rates,
            });
        }
    }
    Ok(TaskReport {
        task,
        cells,
        grounding: ground,
        weights,
        train_seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The report as Markdown, beside the paper's numbers.
pub fn markdown(reports: &[TaskReport]) -> String {
    let mut s = String::from(
        "| task | eval | BC | paper BC | ABIL-BC | paper ABIL-BC | grounding acc | ms/episode BC / ABIL-BC |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in reports {
        let (g, _) = mean_std(&r.grounding);
        let mut seen = Vec::new();
        for c in &r.cells {
            if seen.contains(&(c.task, c.variant)) {
                continue;
            }
            seen.push((c.task, c.variant));
            let cell = |m: &str| {
                r.cells
                    .iter()
                    .find(|x| x.task == c.task && x.variant == c.variant && x.method == m)
            };
            let (Some(bc), Some(ab)) = (cell("BC"), cell("ABIL-BC")) else {
                continue;
            };
            let p = if r.task == c.task {
                paper(c.task, c.variant)
            } else {
                paper_zeroshot(c.task)
            };
            let label = if r.task == c.task {
                c.task.name().to_string()
            } else {
                format!("{} (trained on {})", c.task.name(), r.task.name())
            };
            s += &format!(
                "| {label} | {} | {:.3} ± {:.3} | {} | {:.3} ± {:.3} | {} | {:.4} | {:.2} / {:.2} |\n",
                c.variant.name(),
                bc.mean,
                bc.std,
                p.map_or("–".into(), |p| format!("{:.3}", p[0])),
                ab.mean,
                ab.std,
                p.map_or("–".into(), |p| format!("{:.3}", p[3])),
                g,
                bc.seconds_per_episode * 1e3,
                ab.seconds_per_episode * 1e3,
            );
        }
    }
    s
}

/// Paper Table 4, BabyAI zero-shot Unlock: (BC, DT, PDSketch, ABIL-BC, ABIL-DT).
pub fn paper_zeroshot(task: Task) -> Option<[f64; 5]> {
    match task {
        Task::Unlock => Some([0.120, 0.057, 0.127, 0.980, 0.993]),
        _ => None,
    }
}
