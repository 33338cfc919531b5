//! One training run of a table, in any domain: demos, perception by abduction, behaviour modules,
//! the BC and DT baselines, evaluation — for every seed and evaluated variant; and the Markdown
//! table beside the paper's numbers (which come from the domain's manifest).

use super::{EvalResult, evaluate, mean_std};
use crate::abduce::Abductor;
use crate::demos::{DemoTrajectory, GenConfig, generate};
use crate::domain::Domain;
use crate::domain::manifest::PaperRow;
use crate::kb::KnowledgeBase;
use crate::learn::behaviour::{
    Baseline, BcJob, BehaviourConfig, HeadKind, Module, ModuleJob, fit_bc_stats, fit_module_stats,
    prepare_bc, prepare_modules,
};
use crate::learn::perception::{PerceptionConfig, TablePerception, grounding, train};
use crate::policy::{AbilPolicy, BcPolicy};
use serde::Serialize;

pub use crate::policy::Method;

/// A method's column in [`paper`]'s rows.
fn paper_column(m: Method) -> usize {
    match m {
        Method::Bc => 0,
        Method::Dt => 1,
        Method::AbilBc => 3,
        Method::AbilDt => 4,
    }
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TableConfig {
    /// Which methods to train and evaluate.
    pub methods: Vec<Method>,
    pub demos: usize,
    pub episodes: usize,
    pub seeds: Vec<u64>,
    pub perception: PerceptionConfig,
    pub behaviour: BehaviourConfig,
    /// Only these of the experiment's tasks (empty: all of them).
    pub tasks: Vec<String>,
    /// Force the perception's accuracy to this value before abduction and acting.
    pub forced_grounding: Option<f64>,
    /// How a forced accuracy is applied.
    pub grounding_noise: GroundingNoise,
    /// Where the forced errors act.
    pub grounding_noise_in: NoiseScope,
    /// Save perception, modules and baseline weights (burnpack) under this folder.
    pub checkpoints: Option<std::path::PathBuf>,
    /// Every policy avoids an action already taken from the same state ([`crate::policy::Tried`];
    /// the manifest's `[acting]`).
    #[serde(default, skip_serializing_if = "is_false")]
    pub avoid_repeats: bool,
    /// How ABIL policies pick their node and binding: on a belief kept over the episode
    /// ([`crate::policy::belief`], the protocols' default) or greedily per step (the paper's
    /// get_op; a report without the field acted so: it was written before the option).
    #[serde(default, skip_serializing_if = "is_greedy")]
    pub acting: crate::policy::Acting,
    /// Set from outside to stop the run at its next phase (the workbench's Cancel): it then
    /// returns [`TableError::Cancelled`] and writes nothing.
    #[serde(skip)]
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// Reports of runs that act as the authors do keep the layout they had before the option.
fn is_false(b: &bool) -> bool {
    !*b
}

fn is_greedy(a: &crate::policy::Acting) -> bool {
    *a == crate::policy::Acting::Greedy
}

impl TableConfig {
    /// The paper's protocol: 1000 demos, 100 episodes, 3 seeds.
    pub fn full() -> TableConfig {
        TableConfig {
            methods: Method::ALL.to_vec(),
            demos: 1000,
            episodes: 100,
            seeds: vec![0, 1, 2],
            perception: PerceptionConfig::default(),
            behaviour: BehaviourConfig::default(),
            tasks: Vec::new(),
            forced_grounding: None,
            grounding_noise: GroundingNoise::Reading,
            grounding_noise_in: NoiseScope::Both,
            checkpoints: None,
            avoid_repeats: false,
            acting: crate::policy::Acting::Filter,
            cancel: None,
        }
    }
    /// Small enough for tests and CI.
    pub fn quick() -> TableConfig {
        TableConfig {
            methods: Method::ALL.to_vec(),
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
                dt_epochs: 40,
                abil_dt_epochs: 25,
                ..BehaviourConfig::default()
            },
            tasks: Vec::new(),
            forced_grounding: None,
            grounding_noise: GroundingNoise::Reading,
            grounding_noise_in: NoiseScope::Both,
            checkpoints: None,
            avoid_repeats: false,
            acting: crate::policy::Acting::Filter,
            cancel: None,
        }
    }
}

impl TableConfig {
    /// The protocol a domain's manifest asks for: the quick one or the full one with its
    /// `[training]` epochs and DT warm-up, and its `[acting]` either way.
    pub fn of_manifest(m: &crate::domain::manifest::Manifest, quick: bool) -> TableConfig {
        let mut c = if quick {
            TableConfig::quick()
        } else {
            let mut c = TableConfig::full();
            let t = &m.training;
            let b = &mut c.behaviour;
            b.epochs = t.epochs.unwrap_or(b.epochs);
            b.dt_epochs = t.dt_epochs.unwrap_or(b.dt_epochs);
            b.abil_dt_epochs = t.abil_dt_epochs.unwrap_or(b.abil_dt_epochs);
            b.dt_warmup = t.dt_warmup.unwrap_or(b.dt_warmup);
            c
        };
        c.behaviour.lr = m.training.lr.unwrap_or(c.behaviour.lr);
        c.avoid_repeats = m.acting.avoid_repeats;
        c
    }
}

/// One method on one task and variant over the seeds.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Cell {
    pub task: String,
    pub variant: String,
    pub method: Method,
    pub mean: f64,
    pub std: f64,
    pub seconds_per_episode: f64,
    pub per_seed: Vec<f64>,
    /// The paper's number for this cell, from the manifest (at the forced accuracy when the
    /// grounding is forced); `None` where it reports none.
    pub paper: Option<f64>,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TaskReport {
    /// The training task.
    pub task: String,
    pub cells: Vec<Cell>,
    /// Grounding accuracy per seed on held-out demos.
    pub grounding: Vec<f64>,
    /// Per seed, the accuracy of each task-relevant learned predicate.
    pub grounding_per_predicate: Vec<Vec<(String, f64)>>,
    /// Per seed: fingerprints of the trained weights (perception, then each method's networks in
    /// `methods` order, modules by operator).
    pub weights: Vec<Vec<u64>>,
    pub train_seconds: f64,
    /// Wall time by phase over the seeds: demos, perception (rounds of abduction and fitting), the
    /// abduction the modules train on, behaviour fitting (two threads), evaluation.
    pub phase_seconds: PhaseSeconds,
    /// The loss curve of every fit, per seed: the perception (one point per round) and each
    /// network (one per epoch). Absent from reports written before curves were kept.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fits: Vec<FitCurve>,
    /// Per seed, with `--acting filter`: the reading error the belief assumed, estimated from
    /// the acting perception's own readings on the training demos.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reading_error: Vec<f32>,
    /// Per seed, with `--acting filter`: the share of readings wrong in a way that stays put,
    /// estimated from the KB's one-of groups on the same readings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub persistent_error: Vec<f32>,
    /// The matrix product the fits ran on ([`crate::nn::fused::matmul`]): `avx512` or `gemm`.
    /// Weights come back bit for bit only on the same. Empty in reports written before it was kept.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub matmul: String,
}

/// One fit's training loss.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct FitCurve {
    pub seed: u64,
    /// `perception`, a baseline's method (`BC`, `DT`), or a method and operator (`ABIL-BC goto`).
    pub fit: String,
    /// Mean loss per epoch (per round for the perception).
    pub losses: Vec<f32>,
}

#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct PhaseSeconds {
    pub demos: f64,
    pub perception: f64,
    pub segmentation: f64,
    pub behaviour: f64,
    pub evaluation: f64,
}

/// What to train on and what to evaluate: usually one task and its KB; for zero-shot, the training
/// task with its KB and the evaluated tasks with theirs (the modules are shared by operator name).
pub struct Protocol<'k, D: Domain> {
    pub train_task: D::Task,
    /// The variant the training demos come from.
    pub train_variant: D::Variant,
    pub train_kb: &'k KnowledgeBase,
    pub evals: Vec<EvalSpec<'k, D>>,
}

/// One evaluation of a [`Protocol`].
pub struct EvalSpec<'k, D: Domain> {
    pub task: D::Task,
    pub variant: D::Variant,
    /// The KB the ABIL policy runs.
    pub kb: &'k KnowledgeBase,
    /// The evaluation episode's action limit.
    pub cap: usize,
    /// The paper's numbers to print beside the cells.
    pub paper: Option<PaperRow>,
}

impl<'k, D: Domain> Protocol<'k, D> {
    /// A manifest's job with its KBs loaded: `kbs[0]` the training KB, `kbs[1 + k]` the KB of
    /// evaluation `k`; the paper's rows at `accuracy` when the grounding is forced. A task or
    /// variant name the domain does not have is an error naming it.
    pub fn of_job(
        job: &crate::domain::manifest::Job,
        kbs: &'k [KnowledgeBase],
        accuracy: Option<f64>,
    ) -> Result<Protocol<'k, D>, String> {
        let task = |n: &str| {
            D::task_from_name(n).ok_or_else(|| {
                let names: Vec<_> = D::tasks().iter().map(|&t| D::task_name(t)).collect();
                format!(
                    "{} has no task `{n}` (it has: {})",
                    D::NAME,
                    names.join(", ")
                )
            })
        };
        let variant = |t: D::Task, n: &str| {
            D::variants(t)
                .iter()
                .copied()
                .find(|&v| D::variant_name(v) == n)
                .ok_or_else(|| format!("{} has no variant `{n}`", D::task_name(t)))
        };
        Ok(Protocol {
            train_task: task(&job.train)?,
            train_variant: {
                let t = task(&job.train)?;
                match &job.train_variant {
                    Some(v) => variant(t, v)?,
                    None => D::variants(t)[0],
                }
            },
            train_kb: &kbs[0],
            evals: job
                .evals
                .iter()
                .zip(&kbs[1..])
                .map(|(e, kb)| {
                    let t = task(&e.task)?;
                    Ok(EvalSpec {
                        task: t,
                        variant: variant(t, &e.variant)?,
                        kb,
                        cap: e.eval_cap,
                        paper: e.paper_row(accuracy),
                    })
                })
                .collect::<Result<_, String>>()?,
        })
    }
}

/// Why a training run of a table failed.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error(transparent)]
    Gen(#[from] crate::domain::GenError),
    #[error(transparent)]
    Learn(#[from] crate::learn::LearnError),
    #[error(transparent)]
    Abduce(#[from] crate::abduce::AbduceError),
    #[error(transparent)]
    Checkpoint(#[from] crate::agent::checkpoint::CheckpointError),
    #[error("--perception crops: the {domain} domain's scenes have no image crops")]
    NoCrops { domain: String },
    #[error("cancelled")]
    Cancelled,
}

/// How `--grounding-acc A` makes the perception wrong (the paper does not say how it injected
/// its errors).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum GroundingNoise {
    /// Each reading of a learned atom in a state is wrong with probability 1 − A, independently
    /// per state and atom ([`ReadingNoise`](crate::learn::perception::ReadingNoise)).
    Reading,
    /// Each perception table entry (a predicate of one object code, `nextto` of one pair of
    /// positions) is wrong with probability 1 − A, and then wrong in every state.
    Code,
}

/// Where forced grounding errors act: on the segmentation the behaviour modules learn from, on
/// the operator selection and binding at run time, or on both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum NoiseScope {
    Learning,
    Acting,
    Both,
}

impl NoiseScope {
    fn learning(self) -> bool {
        self != NoiseScope::Acting
    }
    fn acting(self) -> bool {
        self != NoiseScope::Learning
    }
}

/// Salt of the forced-grounding draws, so they are not the training seed's own stream.
const NOISE_SALT: u64 = 0xbad_9e0;

/// `tables` with their accuracy forced to `accuracy` in the way `kind` says, deterministically
/// from `seed` (the paper's imperfect-grounding study, Table 5).
pub fn force_grounding(
    tables: &crate::learn::perception::Tables,
    accuracy: f64,
    kind: GroundingNoise,
    seed: u64,
) -> crate::learn::perception::Tables {
    let mut t = tables.clone();
    match kind {
        GroundingNoise::Code => corrupt(&mut t, accuracy, seed),
        GroundingNoise::Reading => {
            t.noise = Some(crate::learn::perception::ReadingNoise {
                flip: (1.0 - accuracy).clamp(0.0, 1.0),
                seed: seed ^ NOISE_SALT,
            })
        }
    }
    t
}

/// Flips each perception table entry to the other side of 0.5 with probability `1 − accuracy`
/// (the paper's imperfect-grounding study, Table 5), deterministically from `seed`.
pub fn corrupt(tables: &mut crate::learn::perception::Tables, accuracy: f64, seed: u64) {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ NOISE_SALT);
    for p in tables.unary.iter_mut().chain(tables.nextto.iter_mut()) {
        if rng.random_bool((1.0 - accuracy).clamp(0.0, 1.0)) {
            *p = 1.0 - *p;
        }
    }
}

/// Seconds since `t`, and `t` reset.
fn lap(t: &mut std::time::Instant) -> f64 {
    let s = t.elapsed().as_secs_f64();
    *t = std::time::Instant::now();
    s
}

type Fits = (
    Option<Vec<Module>>,
    Option<Baseline>,
    Option<Vec<Module>>,
    Option<Baseline>,
);

/// The loss curves of a run's fits, from whichever thread ran each.
type Curves = std::sync::Mutex<Vec<FitCurve>>;

/// Keeps a fit's curve under its name (`ABIL-BC <operator>`, `BC` …).
fn keep(curves: &Curves, seed: u64, fit: String, losses: Vec<f32>) {
    curves
        .lock()
        .expect("curves")
        .push(FitCurve { seed, fit, losses });
}

/// Fits one module, keeping its curve.
fn fit_module_curve(
    job: ModuleJob,
    method: Method,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    curves: &Curves,
) -> Module {
    let (m, stats) = fit_module_stats(job, cfg, progress);
    let name = format!("{} {}", method.name(), m.op);
    keep(curves, cfg.seed, name, stats.losses);
    m
}

/// Fits a list of modules in order, keeping each one's curve.
fn fit_modules_curves(
    jobs: Vec<ModuleJob>,
    method: Method,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    curves: &Curves,
) -> Vec<Module> {
    jobs.into_iter()
        .map(|j| fit_module_curve(j, method, cfg, progress, curves))
        .collect()
}

/// Fits a baseline, keeping its curve.
fn fit_bc_curve(
    job: BcJob,
    method: Method,
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    curves: &Curves,
) -> Baseline {
    let (b, stats) = fit_bc_stats(job, cfg, progress);
    keep(curves, cfg.seed, method.name().to_string(), stats.losses);
    b
}

/// Fits every network on two threads from one queue, the most expensive first (longest
/// processing time first), so neither core idles while the other has two fits left. Each fit has
/// its own initial weights and seeded batch order, so the results do not depend on which thread
/// ran what. Without dropout only: dropout draws from flex's process-global RNG.
fn fit_queued(
    jobs: (
        Option<Vec<ModuleJob>>,
        Option<BcJob>,
        Option<Vec<ModuleJob>>,
        Option<BcJob>,
    ),
    cfg: &BehaviourConfig,
    progress: &indicatif::ProgressBar,
    curves: &Curves,
) -> Fits {
    enum Job {
        AbilBc(usize, ModuleJob),
        AbilDt(usize, ModuleJob),
        Bc(BcJob),
        Dt(BcJob),
    }
    enum Done {
        AbilBc(usize, Module),
        AbilDt(usize, Module),
        Bc(Baseline),
        Dt(Baseline),
    }
    let (abil_bc, bc, abil_dt, dt) = jobs;
    let (has_abil_bc, has_abil_dt) = (abil_bc.is_some(), abil_dt.is_some());
    let mut queue: Vec<(f64, Job)> = Vec::new();
    for (i, j) in abil_bc.into_iter().flatten().enumerate() {
        queue.push((j.cost(cfg), Job::AbilBc(i, j)));
    }
    for (i, j) in abil_dt.into_iter().flatten().enumerate() {
        queue.push((j.cost(cfg), Job::AbilDt(i, j)));
    }
    if let Some(j) = bc {
        queue.push((j.cost(cfg), Job::Bc(j)));
    }
    if let Some(j) = dt {
        queue.push((j.cost(cfg), Job::Dt(j)));
    }
    // Cheapest first in the vector, so `pop` takes the most expensive.
    queue.sort_by(|a, b| a.0.total_cmp(&b.0));
    let queue = std::sync::Mutex::new(queue);
    let done = std::sync::Mutex::new(Vec::new());
    let work = || {
        loop {
            let Some((_, job)) = queue.lock().expect("queue").pop() else {
                break;
            };
            let one = |j, m| fit_module_curve(j, m, cfg, progress, curves);
            let d = match job {
                Job::AbilBc(i, j) => Done::AbilBc(i, one(j, Method::AbilBc)),
                Job::AbilDt(i, j) => Done::AbilDt(i, one(j, Method::AbilDt)),
                Job::Bc(j) => Done::Bc(fit_bc_curve(j, Method::Bc, cfg, progress, curves)),
                Job::Dt(j) => Done::Dt(fit_bc_curve(j, Method::Dt, cfg, progress, curves)),
            };
            done.lock().expect("results").push(d);
        }
    };
    std::thread::scope(|sc| {
        let t = sc.spawn(work);
        work();
        t.join().expect("a training thread panicked");
    });
    let mut done = done.into_inner().expect("results");
    done.sort_by_key(|d| match d {
        Done::AbilBc(i, _) | Done::AbilDt(i, _) => *i,
        _ => 0,
    });
    let (mut out_abil_bc, mut out_bc, mut out_abil_dt, mut out_dt) = (
        has_abil_bc.then(Vec::new),
        None,
        has_abil_dt.then(Vec::new),
        None,
    );
    for d in done {
        match d {
            Done::AbilBc(_, m) => out_abil_bc.get_or_insert_with(Vec::new).push(m),
            Done::AbilDt(_, m) => out_abil_dt.get_or_insert_with(Vec::new).push(m),
            Done::Bc(b) => out_bc = Some(b),
            Done::Dt(b) => out_dt = Some(b),
        }
    }
    (out_abil_bc, out_bc, out_abil_dt, out_dt)
}

/// Rounds of the crop perception's training per seed (`--perception crops`), for progress bars.
pub fn crop_rounds(cfg: &TableConfig) -> usize {
    if cfg.perception.crops {
        crate::learn::crops::CropConfig::default().rounds
    } else {
        0
    }
}

pub fn run<D: Domain>(
    proto: &Protocol<D>,
    cfg: &TableConfig,
    progress: &indicatif::ProgressBar,
) -> Result<TaskReport, TableError> {
    let t0 = std::time::Instant::now();
    let kb = proto.train_kb;
    let task = proto.train_task;
    let has = |m: Method| cfg.methods.contains(&m);
    // results[k][method] per seed.
    let mut results: Vec<Vec<Vec<EvalResult>>> =
        vec![vec![Vec::new(); Method::ALL.len()]; proto.evals.len()];
    let mut ground = Vec::new();
    let mut ground_per = Vec::new();
    let mut weights = Vec::new();
    let mut phases = PhaseSeconds::default();
    let curves: Curves = std::sync::Mutex::new(Vec::new());
    let mut reading_errors = Vec::new();
    let mut persistent_errors = Vec::new();
    // Between phases: stop when asked to, and say what comes next.
    let phase = |what: String| -> Result<(), TableError> {
        if cfg
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Err(TableError::Cancelled);
        }
        progress.set_message(what);
        Ok(())
    };
    for &seed in &cfg.seeds {
        phase(format!("seed {seed}: demos"))?;
        let mut lap_t = std::time::Instant::now();
        let hidden = indicatif::ProgressBar::hidden();
        // Demos come from the training variant (the task's first unless a study names another),
        // in the default rules.
        let train_variant = proto.train_variant;
        let demos_of = |count, seed| {
            GenConfig::<D>::with_rules(task, train_variant, D::Rules::default(), count, seed)
        };
        let ds = generate(&demos_of(cfg.demos, seed), &hidden)?;
        let held_out = generate(&demos_of(100, seed + 1000), &hidden)?;
        phases.demos += lap(&mut lap_t);
        phase(format!("seed {seed}: perception"))?;
        let pcfg = PerceptionConfig {
            seed,
            ..cfg.perception.clone()
        };
        let (pnet, mut tables, rounds) = train(kb, &ds, &pcfg, progress)?;
        let losses = rounds.iter().map(|r| r.final_loss).collect();
        keep(&curves, seed, "perception".into(), losses);
        // Reading crops: a CNN, trained by abduction too, answers the unary predicates.
        let crops = if pcfg.crops {
            let ccfg = crate::learn::crops::CropConfig {
                seed,
                ..Default::default()
            };
            let Some((cp, rounds)) = crate::learn::crops::train(kb, &ds, &ccfg, progress)? else {
                return Err(TableError::NoCrops {
                    domain: kb.domain.clone(),
                });
            };
            keep(
                &curves,
                seed,
                "perception (crops)".into(),
                rounds.iter().map(|r| r.final_loss).collect(),
            );
            tables.crops = Some(crate::agent::tables::CropReader::of(
                &cp.net, &cp.heads, cp.side,
            ));
            Some(cp)
        } else {
            None
        };
        let forced = cfg
            .forced_grounding
            .map(|acc| force_grounding(&tables, acc, cfg.grounding_noise, seed));
        // The forced accuracy is what is measured; where its errors act is the scope's choice.
        let g = grounding(forced.as_ref().unwrap_or(&tables), kb, &held_out);
        let in_scope = |on: bool| forced.as_ref().filter(|_| on).unwrap_or(&tables);
        let learn_tables = in_scope(cfg.grounding_noise_in.learning());
        let act_tables = in_scope(cfg.grounding_noise_in.acting());
        ground.push(g.accuracy);
        ground_per.push(g.per_predicate);
        phases.perception += lap(&mut lap_t);
        // The belief's reading error, from the acting perception's own readings on the training
        // demos (no labels).
        let reading_error = match cfg.acting {
            crate::policy::Acting::Filter => crate::policy::belief::estimate_reading_error::<D>(
                kb,
                act_tables,
                ds.demos.iter().take(100).map(|d| d.states()),
            ),
            crate::policy::Acting::Greedy => crate::policy::belief::MIN_ERROR,
        };
        // And what of it stays put, from the KB's one-of groups (one colour, one type).
        let persistent_error = match cfg.acting {
            crate::policy::Acting::Filter => crate::policy::belief::estimate_persistent_error::<D>(
                kb,
                act_tables,
                ds.demos.iter().take(100).map(|d| d.states()),
                reading_error,
            ),
            crate::policy::Acting::Greedy => crate::policy::belief::MIN_ERROR,
        };
        if cfg.acting == crate::policy::Acting::Filter {
            reading_errors.push(reading_error);
            persistent_errors.push(persistent_error);
        }
        phase(format!("seed {seed}: abduction"))?;
        let abductions: Vec<_> = if has(Method::AbilBc) || has(Method::AbilDt) {
            let mut ab = Abductor::new(kb)?;
            ds.demos
                .iter()
                .map(|d| {
                    let traj = DemoTrajectory::new(d);
                    ab.abduce(
                        &traj,
                        &TablePerception {
                            tables: learn_tables,
                            traj: &traj,
                        },
                    )
                    .ok()
                })
                .collect()
        } else {
            Vec::new()
        };
        phases.segmentation += lap(&mut lap_t);
        phase(format!("seed {seed}: behaviour fits"))?;
        let bcfg = BehaviourConfig {
            seed,
            ..cfg.behaviour.clone()
        };
        // Initialise in order (seeded), then fit. Dropout draws from flex's process-global RNG,
        // so with dropout the DT fits run in order on one thread and the BC fits on the other
        // (the draws keep their order and the weights are the same run to run); without it,
        // `fit_queued` shares every fit out over both.
        let jobs_for = |head| -> Result<_, TableError> {
            Ok(match (has(Method::AbilBc), has(Method::AbilDt), head) {
                (true, _, HeadKind::Bc) | (_, true, HeadKind::Dt) => {
                    Some(prepare_modules(kb, &ds, &abductions, &bcfg, head)?)
                }
                _ => None,
            })
        };
        let abil_bc_jobs = jobs_for(HeadKind::Bc)?;
        // Acting on a belief over readings no better than chance, with errors that stay put (a
        // binding the belief doubts), or without avoiding repeats (a choice made again from a
        // state it was made from), the baseline acts instead: it is trained for that even where
        // its own column is not asked for.
        let fallback_needed = |m: Method| {
            cfg.acting == crate::policy::Acting::Filter
                && (reading_error >= crate::policy::FLAT_ERROR
                    || persistent_error >= crate::policy::PERSISTENT_FLOOR
                    || !cfg.avoid_repeats)
                && has(m)
        };
        let bc_job = (has(Method::Bc) || fallback_needed(Method::AbilBc))
            .then(|| prepare_bc(kb, &ds, &bcfg, HeadKind::Bc));
        let abil_dt_jobs = jobs_for(HeadKind::Dt)?;
        let dt_job = (has(Method::Dt) || fallback_needed(Method::AbilDt))
            .then(|| prepare_bc(kb, &ds, &bcfg, HeadKind::Dt));
        let dropout = bcfg.dt_dropout > 0.0 || bcfg.abil_dt_dropout > 0.0;
        let fit_abil =
            |j: Option<_>, m| j.map(|j| fit_modules_curves(j, m, &bcfg, progress, &curves));
        let fit_base = |j: Option<_>, m| j.map(|j| fit_bc_curve(j, m, &bcfg, progress, &curves));
        let (abil_bc, bc, abil_dt, dt) = std::thread::scope(|sc| {
            if dropout {
                let t = sc.spawn(|| {
                    (
                        fit_abil(abil_dt_jobs, Method::AbilDt),
                        fit_base(dt_job, Method::Dt),
                    )
                });
                let (abil_bc, bc) = (
                    fit_abil(abil_bc_jobs, Method::AbilBc),
                    fit_base(bc_job, Method::Bc),
                );
                let (abil_dt, dt) = t.join().expect("DT training panicked");
                (abil_bc, bc, abil_dt, dt)
            } else {
                fit_queued(
                    (abil_bc_jobs, bc_job, abil_dt_jobs, dt_job),
                    &bcfg,
                    progress,
                    &curves,
                )
            }
        });
        phases.behaviour += lap(&mut lap_t);
        phase(format!("seed {seed}: evaluation"))?;
        let modules: Vec<_> = abil_bc
            .iter()
            .chain(abil_dt.iter())
            .flatten()
            .cloned()
            .collect();
        if let Some(dir) = &cfg.checkpoints {
            let dir = dir.join(format!("{}-seed{seed}", D::task_name(task)));
            use burn::module::Module as _;
            let baselines: Vec<_> = bc.iter().chain(dt.iter()).map(|(n, _)| n).collect();
            crate::agent::checkpoint::save(
                &dir,
                kb,
                &crate::agent::checkpoint::Nets {
                    perception: &pnet.valid(),
                    crops: crops.as_ref().map(|c| (&c.net, &c.heads[..], c.side)),
                    modules: &modules,
                    baselines: &baselines,
                    belief: (cfg.acting == crate::policy::Acting::Filter).then_some(
                        crate::agent::checkpoint::BeliefErrors {
                            reading_error,
                            persistent_error,
                        },
                    ),
                },
            )?;
        }
        let mut w = vec![crate::nn::fingerprint(&pnet)];
        w.extend(crops.as_ref().map(|c| crate::nn::fingerprint(&c.net)));
        for m in &cfg.methods {
            match m {
                Method::Bc => w.extend(bc.iter().map(|(n, _)| n.fingerprint())),
                Method::Dt => w.extend(dt.iter().map(|(n, _)| n.fingerprint())),
                Method::AbilBc => w.extend(abil_bc.iter().flatten().map(|m| m.net.fingerprint())),
                Method::AbilDt => w.extend(abil_dt.iter().flatten().map(|m| m.net.fingerprint())),
            }
        }
        weights.push(w);
        let baseline = |net: Option<(crate::agent::modules::BaselineHead, Vec<String>)>| {
            net.map(|(net, actions)| {
                BcPolicy::new(kb, net, actions).avoiding_repeats(cfg.avoid_repeats)
            })
        };
        let fallback = |net: &Option<crate::learn::behaviour::Baseline>| {
            net.as_ref().map(|(net, actions)| {
                BcPolicy::new(kb, net.clone(), actions.clone()).avoiding_repeats(cfg.avoid_repeats)
            })
        };
        let (bc_fallback, dt_fallback) = (fallback(&bc), fallback(&dt));
        let (mut bc_policy, mut dt_policy) = (baseline(bc), baseline(dt));
        for (k, e) in proto.evals.iter().enumerate() {
            let (etask, variant, ekb, cap) = (e.task, e.variant, e.kb, e.cap);
            for (mi, m) in Method::ALL.into_iter().enumerate().filter(|&(_, m)| has(m)) {
                let abil_policy = |mods: &Option<Vec<crate::agent::modules::Module>>,
                                   head: HeadKind| {
                    let fallback = match head {
                        HeadKind::Bc => &bc_fallback,
                        HeadKind::Dt => &dt_fallback,
                    };
                    mods.as_ref().map(|mods| {
                        AbilPolicy::new(ekb, act_tables.clone(), mods.clone())
                            .avoiding_repeats(cfg.avoid_repeats)
                            .acting(cfg.acting, reading_error)
                            .persistent_error(persistent_error)
                            .with_fallback(fallback.clone())
                    })
                };
                let r = match m {
                    Method::Bc => bc_policy
                        .as_mut()
                        .map(|p| evaluate::<D>(p, etask, variant, cfg.episodes, seed + 1, cap)),
                    Method::Dt => dt_policy
                        .as_mut()
                        .map(|p| evaluate::<D>(p, etask, variant, cfg.episodes, seed + 1, cap)),
                    Method::AbilBc => abil_policy(&abil_bc, HeadKind::Bc).map(|mut p| {
                        evaluate::<D>(&mut p, etask, variant, cfg.episodes, seed + 1, cap)
                    }),
                    Method::AbilDt => abil_policy(&abil_dt, HeadKind::Dt).map(|mut p| {
                        evaluate::<D>(&mut p, etask, variant, cfg.episodes, seed + 1, cap)
                    }),
                };
                if let Some(r) = r {
                    results[k][mi].push(r);
                }
            }
            progress.inc(1);
        }
        phases.evaluation += lap(&mut lap_t);
    }
    let mut cells = Vec::new();
    for (k, e) in proto.evals.iter().enumerate() {
        for (mi, method) in Method::ALL.into_iter().enumerate() {
            let res = &results[k][mi];
            if res.is_empty() {
                continue;
            }
            let rates: Vec<f64> = res.iter().map(EvalResult::mean_score).collect();
            let (mean, std) = mean_std(&rates);
            let secs = res.iter().map(|r| r.seconds_per_episode).sum::<f64>() / res.len() as f64;
            cells.push(Cell {
                task: D::task_name(e.task).to_string(),
                variant: D::variant_name(e.variant).to_string(),
                method,
                mean,
                std,
                seconds_per_episode: secs,
                per_seed: rates,
                paper: e
                    .paper
                    .map(|p| p[paper_column(method)])
                    .filter(|v| v.is_finite()),
            });
        }
    }
    Ok(TaskReport {
        task: D::task_name(task).to_string(),
        cells,
        grounding: ground,
        grounding_per_predicate: ground_per,
        weights,
        train_seconds: t0.elapsed().as_secs_f64(),
        phase_seconds: phases,
        fits: {
            // Two threads fit in either order: sort each seed's curves into a fixed order.
            let mut c = curves.into_inner().expect("curves");
            c.sort_by(|a, b| (a.seed, &a.fit).cmp(&(b.seed, &b.fit)));
            c
        },
        reading_error: reading_errors,
        persistent_error: persistent_errors,
        matmul: crate::nn::fused::matmul().to_string(),
    })
}

/// The report as a Markdown table, the paper's numbers (the cells' `paper`) in brackets.
pub fn markdown(reports: &[TaskReport]) -> String {
    let methods: Vec<Method> = Method::ALL
        .into_iter()
        .filter(|m| {
            reports
                .iter()
                .any(|r| r.cells.iter().any(|c| c.method == *m))
        })
        .collect();
    let mut s = String::from("| task | eval |");
    for m in &methods {
        s += &format!(" {} (paper) |", m.name());
    }
    s += " grounding acc | ms/episode ";
    s += &methods
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(" / ");
    s += " |\n|---|---|";
    s += &"---|".repeat(methods.len() + 2);
    s += "\n";
    for r in reports {
        let (g, _) = mean_std(&r.grounding);
        let mut seen: Vec<(&str, &str)> = Vec::new();
        for c in &r.cells {
            if seen.contains(&(&c.task, &c.variant)) {
                continue;
            }
            seen.push((&c.task, &c.variant));
            let cell = |m: Method| {
                r.cells
                    .iter()
                    .find(|x| x.task == c.task && x.variant == c.variant && x.method == m)
            };
            let label = if r.task == c.task {
                c.task.clone()
            } else {
                format!("{} (trained on {})", c.task, r.task)
            };
            s += &format!("| {label} | {} |", c.variant);
            for &m in &methods {
                s += &match cell(m) {
                    Some(x) => {
                        let paper = x.paper.map_or("–".into(), |v| format!("{v:.3}"));
                        format!(" {:.3} ± {:.3} ({paper}) |", x.mean, x.std)
                    }
                    None => " – |".to_string(),
                };
            }
            let ms: Vec<String> = methods
                .iter()
                .map(|&m| {
                    cell(m).map_or("–".into(), |x| {
                        format!("{:.2}", x.seconds_per_episode * 1e3)
                    })
                })
                .collect();
            s += &format!(" {g:.4} | {} |\n", ms.join(" / "));
        }
    }
    let errors: Vec<String> = reports
        .iter()
        .filter(|r| !r.reading_error.is_empty())
        .map(|r| {
            let e: Vec<String> = r.reading_error.iter().map(|e| format!("{e:.3}")).collect();
            let p: Vec<String> = r
                .persistent_error
                .iter()
                .map(|e| format!("{e:.3}"))
                .collect();
            format!(
                "{} {} (staying put {})",
                r.task,
                e.join(" / "),
                p.join(" / ")
            )
        })
        .collect();
    if !errors.is_empty() {
        s += &format!(
            "\nActing on a belief; the reading error it assumed per seed (from the perception's own readings), and the share of readings wrong for good (from the KB's one-of groups): {}.\n",
            errors.join(", ")
        );
    }
    s
}
