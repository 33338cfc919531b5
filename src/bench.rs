//! `abil bench`: throughput of the env, the experts and the dataset format, on one core. Numbers
//! for the README and the closing notes come from here, never from timed unit tests.

use crate::babyai::expert::Planner;
use crate::babyai::{Action, RuleSet, Task, Variant, tasks};
use crate::demos::{Dataset, GenConfig, demo_seed, generate_one};
use crate::domain::Domain;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// One measured quantity.
#[derive(Clone, Debug)]
pub struct Row {
    pub what: String,
    pub value: f64,
    pub unit: &'static str,
    pub note: String,
}

#[derive(Clone, Debug, Default)]
pub struct Report {
    pub rows: Vec<Row>,
}

impl Report {
    pub fn to_markdown(&self) -> String {
        let mut s = String::from("| measurement | value | unit | note |\n|---|---:|---|---|\n");
        for r in &self.rows {
            let v = if r.value >= 100.0 {
                format!("{:.0}", r.value)
            } else {
                format!("{:.3}", r.value)
            };
            s += &format!("| {} | {} | {} | {} |\n", r.what, v, r.unit, r.note);
        }
        s
    }
}

/// Runs `f` repeatedly for about `budget`; returns (calls, seconds).
fn time_loop(budget: Duration, mut f: impl FnMut() -> u64) -> (u64, f64) {
    let t0 = Instant::now();
    let mut n = 0;
    while t0.elapsed() < budget {
        n += f();
    }
    (n, t0.elapsed().as_secs_f64())
}

/// Env steps per second: `stream`'s actions from `initial`, a fresh copy every 30 steps.
fn steps_per_s<D: crate::domain::Domain>(
    budget: Duration,
    initial: &D::World,
    stream: &[D::Action],
) -> f64 {
    let mut k = 0usize;
    let (n, secs) = time_loop(budget, || {
        let mut w = initial.clone();
        for _ in 0..30 {
            D::step(&mut w, stream[k % stream.len()]);
            k += 1;
        }
        black_box(&w);
        30
    });
    n as f64 / secs
}

/// Runs every measurement of the domains named (all when `domains` is empty) single-threaded,
/// `seconds` each.
pub fn run(seconds: f64, domains: &[String]) -> Report {
    let budget = Duration::from_secs_f64(seconds.max(0.01));
    let mut report = Report::default();
    let wanted = |d: &str| domains.is_empty() || domains.iter().any(|x| x == d);
    if wanted("babyai") {
        babyai(budget, &mut report);
    }
    if wanted("minibehavior") {
        household(budget, &mut report);
    }
    if wanted("tabletop") {
        tabletop(budget, &mut report);
    }
    report
}

/// BabyAI: env steps, expert demos, datasets, states, abduction.
fn babyai(budget: Duration, report: &mut Report) {
    // Env steps: a fixed stream of random actions on Pickup layouts, reset every 30 steps.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let stream: Vec<Action> = (0..4096)
        .map(|_| Action::ALL[rng.random_range(0..7)])
        .collect();
    for (task, rules) in [
        (Task::Pickup, RuleSet::Abil),
        (Task::Unlock, RuleSet::Abil),
        (Task::Pickup, RuleSet::Minigrid),
    ] {
        let initial = tasks::generate(task, Variant::Basic, rules, &mut rng).world;
        report.rows.push(Row {
            what: format!("env steps, {} ({} rules)", task.name(), rules.name()),
            value: steps_per_s::<crate::babyai::BabyAi>(budget, &initial, &stream),
            unit: "steps/s",
            note: "random actions, a world copy every 30 steps".into(),
        });
    }

    // Expert demos: generation of layout + BFS plan + replay, per task and variant.
    for task in Task::ALL {
        for &variant in task.variants() {
            let cfg = GenConfig::new(task, variant, 0, 0);
            let mut planner = Planner::new();
            let mut i = 0u64;
            let mut steps = 0usize;
            let (n, secs) = time_loop(budget, || {
                let d = generate_one(&cfg, demo_seed(0, i), &mut planner)
                    .expect("the expert solves the paper's tasks");
                steps += d.len();
                i += 1;
                1
            });
            report.rows.push(Row {
                what: format!("expert demos, {}-{}", task.name(), variant.name()),
                value: n as f64 / secs,
                unit: "demos/s",
                note: format!("mean length {:.2}", steps as f64 / n as f64),
            });
        }
    }

    // Dataset format: size and load time of 1000 Pickup demos.
    let cfg = GenConfig::new(Task::Pickup, Variant::Basic, 1000, 0);
    if let Ok(ds) = crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()) {
        let bytes = ds.to_bytes();
        report.rows.push(Row {
            what: "dataset size, 1000 pickup demos".into(),
            value: bytes.len() as f64 / 1024.0,
            unit: "KiB",
            note: "initial level + actions per demo".into(),
        });
        let (n, secs) = time_loop(budget, || {
            black_box(
                <Dataset<crate::babyai::BabyAi>>::from_bytes(&bytes, "bench")
                    .map(|d| d.demos.len())
                    .unwrap_or(0),
            );
            1
        });
        report.rows.push(Row {
            what: "dataset load, 1000 pickup demos".into(),
            value: secs / n as f64 * 1e3,
            unit: "ms",
            note: "decode + replay every demo to check its success flag".into(),
        });
        let (n, secs) = time_loop(budget, || {
            ds.demos
                .iter()
                .map(|d| black_box(d.states()).len() as u64)
                .sum()
        });
        report.rows.push(Row {
            what: "object-centric states rebuilt by replay".into(),
            value: n as f64 / secs,
            unit: "states/s",
            note: "pickup, 28 objects each".into(),
        });
    }
    // Abduction: 1000 Unlock demos, one core, including the replay that rebuilds their states.
    let cfg = GenConfig::new(Task::Unlock, Variant::Basic, 1000, 0);
    if let (Ok(ds), Some(kb)) = (
        crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()),
        crate::catalogue::bundled("kbs/babyai/unlock.kb"),
    ) {
        for perception in [
            crate::abduce::Synthetic::Oracle,
            crate::abduce::Synthetic::Noisy(0.3),
        ] {
            let mut ab = crate::abduce::Abductor::new(&kb).expect("bundled KB");
            let (n, secs) = time_loop(budget, || {
                for i in 0..ds.demos.len() {
                    black_box(
                        crate::abduce::run::one(&mut ab, &ds, i, perception)
                            .outcome
                            .is_ok(),
                    );
                }
                1
            });
            report.rows.push(Row {
                what: format!("abduce 1000 unlock demos ({perception})"),
                value: secs / n as f64,
                unit: "s",
                note: "one core; replay + DP over bindings + labels + grading".into(),
            });
        }
    }
}

/// The tabletop: physics steps per second and the actions behind them (the oracle's own on 100
/// demos per task, replayed), oracle demos per task and variant, the learners' state (the top-down
/// image and every crop), and abduction of 200 demos per task, oracle perception.
fn tabletop(budget: Duration, report: &mut Report) {
    use crate::envs::tabletop::{self as tt, Tabletop};
    for task in tt::Task::ALL {
        let cfg = GenConfig::<Tabletop> {
            task,
            variant: tt::Variant::Basic,
            rules: tt::Rules::Planar,
            count: 100,
            seed: 0,
            fail_prob: 0.0,
        };
        let Ok(ds) = crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()) else {
            continue;
        };
        let (mut physics, mut actions) = (0usize, 0usize);
        let (_, secs) = time_loop(budget, || {
            for d in &ds.demos {
                let mut w = d.initial.clone();
                for &a in &d.actions {
                    physics += w.act(a);
                    actions += 1;
                }
                black_box(&w);
            }
            1
        });
        report.rows.push(Row {
            what: format!("physics steps, {}", task.name()),
            value: physics as f64 / secs,
            unit: "steps/s",
            note: format!(
                "{} objects; {:.0} physics steps per action (settling), {:.1} ms per action",
                ds.demos[0].initial.objects.len(),
                physics as f64 / actions.max(1) as f64,
                1e3 * secs / actions.max(1) as f64
            ),
        });
        let initial = &ds.demos[0].initial;
        let (n, secs) = time_loop(budget, || {
            black_box(Tabletop::observe(initial));
            1
        });
        report.rows.push(Row {
            what: format!("learners' states, {}", task.name()),
            value: n as f64 / secs,
            unit: "states/s",
            note: "top-down image 160 × 320 and a 24 × 24 crop per object".into(),
        });
        if let Some(kb) = crate::catalogue::task(Tabletop::NAME, task.name())
            .ok()
            .and_then(|t| crate::catalogue::bundled(&t.kb))
            && let Ok(mut ab) = crate::abduce::Abductor::new(&kb)
        {
            let (secs, ok) = oracle_abduction(&mut ab, &ds);
            report.rows.push(Row {
                what: format!("abduce 1000 demos, {}", task.name()),
                value: secs * 1000.0 / ds.demos.len() as f64,
                unit: "s",
                note: format!("one core, oracle perception, {ok}/100 fit; from 100 demos"),
            });
        }
    }
    for task in tt::Task::ALL {
        for &variant in Tabletop::variants(task) {
            let cfg = GenConfig::<Tabletop> {
                task,
                variant,
                rules: tt::Rules::Planar,
                count: 0,
                seed: 0,
                fail_prob: 0.0,
            };
            let (mut i, mut steps) = (0u64, 0usize);
            let (n, secs) = time_loop(budget, || {
                if let Ok(d) = generate_one(&cfg, demo_seed(0, i), &mut ()) {
                    steps += d.len();
                }
                i += 1;
                1
            });
            report.rows.push(Row {
                what: format!("oracle demos, {}-{}", task.name(), variant.name()),
                value: n as f64 / secs,
                unit: "demos/s",
                note: format!(
                    "one core; mean length {:.2}; layouts redrawn until solved in the cap",
                    steps as f64 / n as f64
                ),
            });
        }
    }
}

/// The household domain: env steps per task (random actions), expert demos per task and
/// variant, and abduction of 200 demos per task, oracle perception, reported per 1000.
fn household(budget: Duration, report: &mut Report) {
    use crate::envs::minibehavior::{self as mb, MiniBehavior};
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let stream: Vec<mb::Action> = (0..4096)
        .map(|_| mb::Action::ALL[rng.random_range(0..15)])
        .collect();
    for task in mb::Task::PAPER {
        let Ok(initial) = mb::generate::generate(task, mb::Variant::Basic, &mut rng) else {
            continue;
        };
        report.rows.push(Row {
            what: format!("env steps, {}", task.name()),
            value: steps_per_s::<MiniBehavior>(budget, &initial, &stream),
            unit: "steps/s",
            note: "random actions of the 15, a world copy every 30 steps".into(),
        });
    }
    for task in mb::Task::ALL {
        for &variant in MiniBehavior::variants(task) {
            let cfg = GenConfig::<MiniBehavior> {
                task,
                variant,
                rules: mb::Rules::Abil,
                count: 0,
                seed: 0,
                fail_prob: 0.0,
            };
            let mut planner = mb::expert::Planner::new();
            let (mut i, mut steps) = (0u64, 0usize);
            let (n, secs) = time_loop(budget, || {
                if let Ok(d) = generate_one(&cfg, demo_seed(0, i), &mut planner) {
                    steps += d.len();
                }
                i += 1;
                1
            });
            report.rows.push(Row {
                what: format!("expert demos, {}-{}", task.name(), variant.name()),
                value: n as f64 / secs,
                unit: "demos/s",
                note: format!(
                    "mean length {:.2}, layouts redrawn until solvable",
                    steps as f64 / n as f64
                ),
            });
            // How often a layout is redrawn: the same draws as `generate` makes for seeds 0..200.
            let dropped: usize = (0..200)
                .filter_map(|i| {
                    let mut rng = ChaCha8Rng::seed_from_u64(demo_seed(0, i));
                    mb::domain::solve(task, variant, &mut rng, &mut planner).map(|r| r.2)
                })
                .sum();
            report.rows.push(Row {
                what: format!("layouts redrawn, {}-{}", task.name(), variant.name()),
                value: dropped as f64 / 200.0,
                unit: "per demo",
                note: "already solved, or a target out of reach (200 demos)".into(),
            });
        }
    }
    for task in mb::Task::PAPER {
        let cfg = GenConfig::<MiniBehavior> {
            task,
            variant: mb::Variant::Basic,
            rules: mb::Rules::Abil,
            count: 200,
            seed: 0,
            fail_prob: 0.0,
        };
        let kb = crate::catalogue::task(MiniBehavior::NAME, task.name())
            .ok()
            .and_then(|t| crate::catalogue::bundled(&t.kb));
        let (Ok(ds), Some(kb)) = (
            crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()),
            kb,
        ) else {
            continue;
        };
        let Ok(mut ab) = crate::abduce::Abductor::new(&kb) else {
            continue;
        };
        let (secs, ok) = oracle_abduction(&mut ab, &ds);
        report.rows.push(Row {
            what: format!("abduce 1000 {} demos (oracle)", task.name()),
            value: secs * 1000.0 / ds.demos.len() as f64,
            unit: "s",
            note: format!(
                "one core, measured on {} demos ({ok} fitted)",
                ds.demos.len()
            ),
        });
    }
}

/// Abduction of every demo of `ds` with the env's truth as perception, once: seconds taken and
/// how many demos fitted.
fn oracle_abduction<D: crate::domain::Domain>(
    ab: &mut crate::abduce::Abductor,
    ds: &crate::demos::Dataset<D>,
) -> (f64, usize) {
    let t0 = Instant::now();
    let ok = (0..ds.demos.len())
        .filter(|&i| {
            crate::abduce::run::one(ab, ds, i, crate::abduce::Synthetic::Oracle)
                .outcome
                .is_ok()
        })
        .count();
    (t0.elapsed().as_secs_f64(), ok)
}

/// How [`policies`] evaluates each checkpoint.
#[derive(Clone, Copy, Debug)]
pub struct PolicyBench {
    /// Evaluation episodes per agent and variant.
    pub episodes: usize,
    /// How ABIL agents act.
    pub acting: crate::policy::ActAs,
    /// Time each agent on burn's layers too, beside the fused passes.
    pub burn: bool,
    /// The perception's accuracy forced to A with this kind of noise, drawn from each
    /// checkpoint's seed as `abil table --grounding-acc` draws it at acting time (Table 5).
    pub grounding: Option<(f64, crate::eval::table::GroundingNoise)>,
}

/// Time per evaluation episode of every agent in a folder of checkpoints (`<task>-seed<k>`
/// folders, as `abil table --checkpoints` writes them, of any domain), on the evaluation layouts
/// the table used for that seed (`k + 1`), one thread, acting as the domain's manifest says
/// (`[acting] avoid_repeats`) and as `opts` says. The success count is printed beside, so a row
/// can be checked against its table.
pub fn policies(root: &std::path::Path, opts: &PolicyBench) -> Result<Report, String> {
    let mut dirs: Vec<_> = std::fs::read_dir(root)
        .map_err(|e| format!("{}: {e}", root.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    let mut report = Report::default();
    policies_of::<crate::babyai::BabyAi>(&dirs, opts, &mut report)?;
    policies_of::<crate::envs::minibehavior::MiniBehavior>(&dirs, opts, &mut report)?;
    policies_of::<crate::envs::tabletop::Tabletop>(&dirs, opts, &mut report)?;
    if report.rows.is_empty() {
        return Err(format!(
            "{}: no `<task>-seed<k>` checkpoint folders (abil table … --checkpoints writes them)",
            root.display()
        ));
    }
    Ok(report)
}

/// [`policies`] for the folders whose task is one of `D`'s.
fn policies_of<D: Domain>(
    dirs: &[std::path::PathBuf],
    opts: &PolicyBench,
    report: &mut Report,
) -> Result<(), String> {
    // What the manifest evaluates a model trained on a task on (a zero-shot study's tasks for its
    // training mix), each with its KB and cap.
    let manifest = crate::catalogue::manifest(D::NAME).map_err(|e| e.to_string())?;
    let load = |p: &str| crate::catalogue::kb_file_or_bundled(p).map_err(|e| e.to_string());
    for dir in dirs {
        let name = dir
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let Some((task, seed)) = name
            .rsplit_once("-seed")
            .and_then(|(t, s)| Some((D::task_from_name(t)?, s.parse::<u64>().ok()?)))
        else {
            continue;
        };
        let Some(entry) = manifest.task(D::task_name(task)) else {
            return Err(format!(
                "{}: no task `{}`",
                manifest.file,
                D::task_name(task)
            ));
        };
        let kb = load(&entry.kb)?;
        let mut trained = crate::agent::checkpoint::load(dir, &kb)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        // The perception made wrong as the table made it for this seed (Table 5).
        if let Some((acc, noise)) = opts.grounding {
            trained.tables = crate::eval::table::force_grounding(&trained.tables, acc, noise, seed);
        }
        for e in manifest.evaluations_of(D::task_name(task)) {
            let etask = D::task_from_name(&e.task);
            let variant = etask.and_then(|t| {
                D::variants(t)
                    .iter()
                    .copied()
                    .find(|&v| D::variant_name(v) == e.variant)
            });
            let (Some(etask), Some(variant)) = (etask, variant) else {
                return Err(format!(
                    "{}: unknown task or variant in {e:?}",
                    manifest.file
                ));
            };
            let ekb = load(&e.kb)?;
            let paths: &[bool] = if opts.burn { &[false, true] } else { &[true] };
            for (method, &fused) in crate::policy::Method::ALL
                .into_iter()
                .flat_map(|m| paths.iter().map(move |f| (m, f)))
            {
                // The baselines run with the KB they were trained with, ABIL with the evaluation's.
                let run_kb = if method.is_abil() { &ekb } else { &kb };
                let Ok(mut policy) = crate::policy::from_checkpoint::<D>(&trained, method, run_kb)
                else {
                    continue;
                };
                policy.avoid_repeats(manifest.acting.avoid_repeats);
                policy.set_fused(fused);
                let belief = opts.acting.apply(policy.as_mut(), trained.belief);
                let r = crate::eval::evaluate(
                    policy.as_mut(),
                    etask,
                    variant,
                    opts.episodes,
                    seed + 1,
                    e.eval_cap,
                );
                report.rows.push(Row {
                    what: format!(
                        "{} {} {}{}{} (trained on {}, seed {seed})",
                        D::task_name(etask),
                        D::variant_name(variant),
                        method.name(),
                        if belief.is_some() && method.is_abil() {
                            ", filter"
                        } else {
                            ""
                        },
                        if fused { "" } else { ", burn" },
                        D::task_name(task)
                    ),
                    value: r.seconds_per_episode * 1e3,
                    unit: "ms/episode",
                    note: format!(
                        "success {}/{}, mean score {:.3}",
                        r.successes,
                        r.episodes,
                        r.score / r.episodes.max(1) as f64
                    ),
                });
            }
        }
    }
    Ok(())
}

/// One network kind fitted by one trainer, for `abil bench --train`.
#[derive(Clone, Debug)]
pub struct TrainRow {
    pub network: String,
    pub trainer: &'static str,
    pub steps: usize,
    pub examples: usize,
    pub seconds: f64,
    /// Multiply-adds of one step's matrix products (forward and backward), from the fused pass.
    pub macs_per_step: Option<f64>,
    /// Seconds the machine takes for exactly those products (gemm, one core).
    pub matmul_seconds: Option<f64>,
    /// Seconds the fused passes' own products take for them (their kernel where the CPU has
    /// AVX-512, else gemm), one core.
    pub kernel_seconds: Option<f64>,
}

impl TrainRow {
    pub fn examples_per_s(&self) -> f64 {
        self.examples as f64 / self.seconds.max(1e-9)
    }
    pub fn ms_per_step(&self) -> f64 {
        1e3 * self.seconds / self.steps.max(1) as f64
    }
}

#[derive(Clone, Debug, Default)]
pub struct TrainReport {
    pub demos: usize,
    pub batch: usize,
    pub rows: Vec<TrainRow>,
}

impl TrainReport {
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "Training throughput on one core: Pickup (basic), {} demos, batches of {}, the first \
             steps of each fit; FLOPs are the fused pass's matrix products (2 per multiply-add, \
             forward and backward); the matmul rates are gemm's and the fused passes' own products \
             (their kernel where the CPU has AVX-512) on exactly those shapes, measured in this \
             run.\n\n",
            self.demos, self.batch
        );
        s += "| network | trainer | steps | examples/s | ms/step | MFLOP/step | GFLOP/s | of gemm's rate | of the kernel's rate | vs autodiff |\n";
        s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for r in &self.rows {
            let base = self
                .rows
                .iter()
                .find(|b| b.network == r.network && b.trainer == "autodiff");
            let flops = r.macs_per_step.map(|m| 2.0 * m);
            let rate = flops.map(|f| f / (r.seconds / r.steps.max(1) as f64) / 1e9);
            let rate_of = |secs: Option<f64>| flops.zip(secs).map(|(f, t)| f / t.max(1e-12) / 1e9);
            let share = |peak: Option<f64>| {
                rate.zip(peak).map_or("—".into(), |(a, p)| {
                    format!("{:.0} % of {p:.0}", 100.0 * a / p)
                })
            };
            let opt = |v: Option<f64>, d: usize| v.map_or("—".into(), |v| format!("{v:.d$}"));
            let per_s = (r.examples > 0).then(|| r.examples_per_s());
            s += &format!(
                "| {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} |\n",
                r.network,
                r.trainer,
                r.steps,
                opt(per_s, 0),
                r.ms_per_step(),
                opt(flops.map(|f| f / 1e6), 1),
                opt(rate, 1),
                share(rate_of(r.matmul_seconds)),
                share(rate_of(r.kernel_seconds)),
                base.filter(|b| b.examples > 0 && r.examples > 0)
                    .map_or("—".into(), |b| format!(
                        "{:.1}×",
                        r.examples_per_s() / b.examples_per_s()
                    )),
            );
        }
        s
    }
}

/// `abil bench --train`: every network kind (perception; BC, DT, and the largest ABIL-BC and
/// ABIL-DT module) on real Pickup demos, each fitted for `steps` optimiser steps by burn's
/// autodiff and by the fused passes, one after the other on this thread.
pub fn train(steps: usize, demos: usize, batch: usize) -> Result<TrainReport, String> {
    use crate::learn::behaviour::{
        BehaviourConfig, HeadKind, Trainer, prepare_bc, prepare_modules, time_bc, time_module,
    };
    let hidden = indicatif::ProgressBar::hidden();
    let kb = crate::catalogue::bundled("kbs/babyai/pickup.kb").ok_or("no bundled pickup KB")?;
    let ds = crate::demos::generate(
        &GenConfig::new(Task::Pickup, Variant::Basic, demos, 0),
        &hidden,
    )
    .map_err(|e| e.to_string())?;
    let mut report = TrainReport {
        demos,
        batch,
        rows: Vec::new(),
    };
    // Perception: its rounds of perceive → abduce → update, as `abil table` runs them.
    let pcfg = crate::learn::perception::PerceptionConfig::default();
    let t0 = Instant::now();
    let (_, tables, _) =
        crate::learn::perception::train(&kb, &ds, &pcfg, &hidden).map_err(|e| e.to_string())?;
    report.rows.push(TrainRow {
        network: "perception (with its abduction rounds)".into(),
        trainer: "autodiff",
        steps: pcfg.rounds * pcfg.steps_per_round,
        examples: 0,
        seconds: t0.elapsed().as_secs_f64(),
        macs_per_step: None,
        matmul_seconds: None,
        kernel_seconds: None,
    });
    let mut ab = crate::abduce::Abductor::new(&kb).map_err(|e| e.to_string())?;
    let abductions: Vec<_> = ds
        .demos
        .iter()
        .map(|d| {
            let traj = crate::demos::DemoTrajectory::new(d);
            let perc = crate::agent::tables::TablePerception {
                tables: &tables,
                traj: &traj,
            };
            ab.abduce(&traj, &perc).ok()
        })
        .collect();
    for (name, head, abil) in [
        ("BC", HeadKind::Bc, false),
        ("DT", HeadKind::Dt, false),
        ("ABIL-BC module", HeadKind::Bc, true),
        ("ABIL-DT module", HeadKind::Dt, true),
    ] {
        let mut fused_products = None;
        for trainer in [Trainer::Autodiff, Trainer::Fused] {
            let cfg = BehaviourConfig {
                trainer,
                batch,
                ..BehaviourConfig::default()
            };
            let (label, stats) = if abil {
                let jobs = prepare_modules(&kb, &ds, &abductions, &cfg, head)
                    .map_err(|e| e.to_string())?;
                let job = jobs
                    .into_iter()
                    .max_by_key(|j| j.n_examples())
                    .ok_or("no learned operator")?;
                (
                    format!("{name} ({})", job.op()),
                    time_module(job, &cfg, steps),
                )
            } else {
                (
                    name.to_string(),
                    time_bc(prepare_bc(&kb, &ds, &cfg, head), &cfg, steps),
                )
            };
            if trainer == Trainer::Fused && !stats.products.is_empty() {
                fused_products = Some(stats.products.clone());
            }
            report.rows.push(TrainRow {
                network: label,
                trainer: trainer.name(),
                steps: stats.steps,
                examples: stats.examples,
                seconds: stats.seconds,
                macs_per_step: None,
                matmul_seconds: None,
                kernel_seconds: None,
            });
        }
        if let Some(p) = fused_products {
            let macs = crate::nn::fused::macs(&p) as f64;
            let secs = crate::nn::fused::time_products(&p, 20);
            let kernel = crate::nn::fused::time_products_mm(&p, 20);
            let n = report.rows.len();
            for r in &mut report.rows[n - 2..] {
                r.macs_per_step = Some(macs);
                r.matmul_seconds = Some(secs);
                r.kernel_seconds = Some(kernel);
            }
        }
    }
    Ok(report)
}
