//! `abil table`: run an experiment of a domain's manifest end to end (demos, perception,
//! behaviour, evaluation): a paper table or a zero-shot study, with budgets and imperfect
//! grounding; writes Markdown, CSV and JSON.

use super::{Choice, load_kb, progress_bar, show_progress};
use anyhow::Result;
use clap::builder::{PossibleValue, TypedValueParser};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct TableArgs {
    /// Which experiment of the domains' manifests (`kbs/<domain>/manifest.toml`): babyai (Table 1),
    /// babyai-zeroshot (Table 4, BabyAI part), minibehavior (Table 2), minibehavior-zeroshot
    /// (Table 4, household part), minibehavior-packages-zeroshot (Table 6), tabletop (Table 3:
    /// mean total reward), tabletop-zeroshot (Table 4, tabletop part).
    #[arg(value_parser = ExperimentName)]
    which: String,
    /// Fewer demos, episodes and seeds (for tests and CI).
    #[arg(long)]
    quick: bool,
    /// Only these of the experiment's tasks (comma-separated).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<String>,
    /// Override the number of training demos.
    #[arg(long)]
    demos: Option<usize>,
    /// Override the number of evaluation episodes per seed.
    #[arg(long)]
    episodes: Option<usize>,
    /// Override the seeds (comma-separated).
    #[arg(long, value_delimiter = ',')]
    seeds: Vec<u64>,
    /// Only these methods (comma-separated: bc, dt, abil-bc, abil-dt).
    #[arg(long, value_delimiter = ',', value_parser = parse_method)]
    methods: Vec<abil::eval::table::Method>,
    /// Data-budget sweep: train with each of these demo counts (comma-separated).
    #[arg(long, value_delimiter = ',')]
    budgets: Vec<usize>,
    /// Imperfect grounding: force the perception's accuracy to this value (Table 5: 1, 0.9, 0.75, 0.5).
    #[arg(long, value_parser = super::parse_accuracy)]
    grounding_acc: Option<f64>,
    /// How --grounding-acc makes the perception wrong: `reading` (each atom in each state, the
    /// default) or `code` (each object code's entry, then wrong in every state).
    #[arg(long, value_parser = Choice::<GroundingNoise>::new("grounding noise"), requires = "grounding_acc")]
    grounding_noise: Option<GroundingNoise>,
    /// Where --grounding-acc's errors act: `learning` (the segmentation the modules learn from),
    /// `acting` (operator selection and binding at run time) or `both` (the default).
    #[arg(long, value_parser = Choice::<NoiseScope>::new("scope"), requires = "grounding_acc")]
    grounding_noise_in: Option<NoiseScope>,
    /// Weight of the perception's goal-consistency loss (the KB's goal evaluated fuzzily on the
    /// network at every step of a demo; 0, the default, leaves it to abduction's labels).
    #[arg(long)]
    goal_weight: Option<f64>,
    /// How behaviour networks are fitted: `fused` (hand-written passes, the default) or
    /// `autodiff` (burn's tape, the path before them; kept for the speed comparison).
    #[arg(long, value_parser = Choice::<Trainer>::new("trainer"))]
    trainer: Option<Trainer>,
    /// Optimiser steps over which the DT heads' learning rate rises linearly from 0 (DT and
    /// ABIL-DT alike; default: the manifest's `[training] dt_warmup`, else 0, a constant rate).
    #[arg(long, value_name = "STEPS")]
    dt_warmup: Option<usize>,
    /// Whether every policy, back in a state it has acted from, takes its best action not yet
    /// taken there (`avoid`) or its argmax again (`repeat`, the authors'); default: the
    /// manifest's `[acting] avoid_repeats`.
    #[arg(long, value_parser = Choice::<Repeats>::new("repeats"))]
    repeats: Option<Repeats>,
    /// How ABIL policies pick their node and binding: `filter` (on a belief over the KB's state
    /// kept over the episode, the baseline acting where it is flat, a binding is doubted or a
    /// choice would go round a loop; the default) or `greedy` (from each step's readings alone,
    /// the paper's get_op)
    #[arg(long, value_parser = Choice::<ActingArg>::new("acting"))]
    acting: Option<ActingArg>,
    /// What each learned predicate of the perception reads of an object: `parts` (only the part
    /// of its code the predicate is about, the default) or `whole` (one embedding of the whole
    /// code, as the authors' perception)
    #[arg(long, value_parser = Choice::<PerceptionCode>::new("perception-code"))]
    perception_code: Option<PerceptionCode>,
    /// What the perception's unary predicates read of an object: `code` (its discrete parts,
    /// the default) or `crops` (its image crop, through a small CNN trained by abduction; for
    /// domains whose scenes have crops, the tabletop)
    #[arg(long, value_parser = Choice::<PerceptionInput>::new("perception"))]
    perception: Option<PerceptionInput>,
    /// Merge these reports (`table.json` of runs of this experiment, e.g. one task, seed or
    /// some of the methods per process) into one, joining one run's methods and pooling each
    /// task's seeds, instead of training. `FILE:bc,abil-bc` takes only those methods from FILE.
    #[arg(long, num_args = 1.., value_name = "TABLE_JSON[:METHODS]")]
    merge: Vec<PathBuf>,
    /// Save the trained weights (burnpack) under OUT_DIR/checkpoints.
    #[arg(long)]
    checkpoints: bool,
    /// Write the report as Markdown, CSV and JSON under this folder [default: runs/table-<WHICH>].
    #[arg(long)]
    out_dir: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

/// An experiment name, checked against the manifests when parsed.
#[derive(Clone)]
struct ExperimentName;

fn experiment_names() -> Vec<String> {
    abil::catalogue::manifests()
        .map(|ms| {
            ms.iter()
                .flat_map(|m| m.experiments.iter().map(|x| x.name.clone()))
                .collect()
        })
        .unwrap_or_default()
}

impl TypedValueParser for ExperimentName {
    type Value = String;
    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> std::result::Result<String, clap::Error> {
        let check = |s: &str| -> std::result::Result<String, String> {
            // A broken manifest is reported with its place when the table runs.
            let names = experiment_names();
            if names.is_empty() || names.iter().any(|n| n == s) {
                Ok(s.to_string())
            } else {
                Err(format!("unknown table `{s}` ({})", names.join(", ")))
            }
        };
        check.parse_ref(cmd, arg, value)
    }
    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        let names = experiment_names();
        Some(Box::new(names.into_iter().map(|n| {
            PossibleValue::new(&*Box::leak(n.into_boxed_str()))
        })))
    }
}

/// `--grounding-noise`, for [`abil::eval::table::GroundingNoise`].
#[derive(Clone, Copy, ValueEnum)]
pub(super) enum GroundingNoise {
    Reading,
    Code,
}

impl From<GroundingNoise> for abil::eval::table::GroundingNoise {
    fn from(n: GroundingNoise) -> Self {
        match n {
            GroundingNoise::Reading => Self::Reading,
            GroundingNoise::Code => Self::Code,
        }
    }
}

/// `--repeats`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Repeats {
    Avoid,
    Repeat,
}

/// `--perception-code`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PerceptionCode {
    Parts,
    Whole,
}

/// `--perception`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PerceptionInput {
    Code,
    Crops,
}

/// `--acting`, for [`abil::policy::Acting`].
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ActingArg {
    Greedy,
    Filter,
}

/// `--trainer`, for [`abil::learn::behaviour::Trainer`].
#[derive(Clone, Copy, ValueEnum)]
enum Trainer {
    Fused,
    Autodiff,
}

impl From<Trainer> for abil::learn::behaviour::Trainer {
    fn from(t: Trainer) -> Self {
        match t {
            Trainer::Fused => Self::Fused,
            Trainer::Autodiff => Self::Autodiff,
        }
    }
}

/// `--grounding-noise-in`, for [`abil::eval::table::NoiseScope`].
#[derive(Clone, Copy, ValueEnum)]
enum NoiseScope {
    Learning,
    Acting,
    Both,
}

impl From<NoiseScope> for abil::eval::table::NoiseScope {
    fn from(s: NoiseScope) -> Self {
        match s {
            NoiseScope::Learning => Self::Learning,
            NoiseScope::Acting => Self::Acting,
            NoiseScope::Both => Self::Both,
        }
    }
}

fn parse_method(s: &str) -> std::result::Result<abil::eval::table::Method, String> {
    abil::eval::table::Method::from_name(s)
        .ok_or_else(|| format!("unknown method `{s}` (bc, dt, abil-bc, abil-dt)"))
}

/// Prints one line per finished training run and draws its progress bar.
struct Console {
    show: bool,
}

impl abil::pipeline::Observer for Console {
    fn bar(&mut self, steps: u64) -> indicatif::ProgressBar {
        let bar = progress_bar(self.show, steps);
        // The phase, or the fit running and its last epoch's loss.
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed:>4} [{bar:30}] {pos}/{len} {wide_msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar
    }
    fn done(&mut self, r: &abil::eval::table::TaskReport, demos: usize) {
        eprintln!(
            "{} ({demos} demos): trained and evaluated in {:.0} s",
            r.task, r.train_seconds
        );
    }
}

type RunArgs<'a> = (
    &'a abil::domain::manifest::Manifest,
    &'a abil::domain::manifest::Experiment,
    &'a abil::eval::table::TableConfig,
    &'a [usize],
    &'a dyn Fn(&str) -> std::result::Result<abil::kb::KnowledgeBase, String>,
);

/// The experiment run in domain `D`.
fn run_in<D: abil::domain::Domain>(
    (manifest, experiment, cfg, budgets, load): RunArgs,
    console: &mut Console,
) -> Result<abil::pipeline::TableDoc> {
    Ok(abil::pipeline::run::<D>(
        manifest, experiment, cfg, budgets, load, console,
    )?)
}

/// Writes `doc` as Markdown, CSV and JSON under `out_dir`.
fn write(doc: &abil::pipeline::TableDoc, out_dir: &std::path::Path) -> Result<()> {
    doc.write(out_dir).map_err(anyhow::Error::msg)?;
    eprintln!("wrote {}/table.{{md,csv,json}}", out_dir.display());
    Ok(())
}

/// One `--merge` argument: a report's path, and the methods to take from it where it ends in
/// `:METHODS` (a path whose tail after its last `:` is not a list of methods is taken whole).
fn merge_arg(arg: &std::path::Path) -> Result<(PathBuf, Option<Vec<abil::eval::table::Method>>)> {
    let s = arg.to_string_lossy();
    let Some((path, tail)) = s.rsplit_once(':') else {
        return Ok((arg.to_path_buf(), None));
    };
    if arg.exists() || !std::path::Path::new(path).exists() {
        return Ok((arg.to_path_buf(), None));
    }
    let methods = tail
        .split(',')
        .map(parse_method)
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| anyhow::anyhow!("--merge {s}: {e}"))?;
    Ok((PathBuf::from(path), Some(methods)))
}

/// `--merge`: the reports read, their methods joined and their seeds pooled, written in the
/// experiment's task order.
fn merge(a: &TableArgs, experiment: &abil::domain::manifest::Experiment) -> Result<()> {
    use anyhow::Context;
    let docs = a
        .merge
        .iter()
        .map(|arg| -> Result<abil::pipeline::TableDoc> {
            let (p, keep) = merge_arg(arg)?;
            let text =
                std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
            let mut doc: abil::pipeline::TableDoc = serde_json::from_str(&text)
                .with_context(|| format!("{}: not a report `abil table` wrote", p.display()))?;
            if let Some(keep) = keep {
                doc.retain_methods(&keep)
                    .with_context(|| format!("{}", p.display()))?;
            }
            Ok(doc)
        })
        .collect::<Result<Vec<_>>>()?;
    let order: Vec<String> = match &experiment.design {
        abil::domain::manifest::Design::Each(tasks) => tasks.clone(),
        abil::domain::manifest::Design::Transfer { train, .. } => vec![train.clone()],
    };
    let doc = abil::pipeline::TableDoc::merge(docs, &order)?;
    print!("{}", doc.to_markdown());
    let out_dir = a
        .out_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("runs/table-{}", a.which)));
    write(&doc, &out_dir)
}

pub fn run(a: &TableArgs) -> Result<()> {
    use abil::eval::table::TableConfig;
    let (manifest, experiment) = abil::catalogue::experiment(&a.which)?;
    if !a.merge.is_empty() {
        return merge(a, &experiment);
    }
    let mut cfg = TableConfig::of_manifest(&manifest, a.quick);
    if let Some(c) = a.perception_code {
        cfg.perception.whole_code = c == PerceptionCode::Whole;
    }
    if let Some(p) = a.perception {
        cfg.perception.crops = p == PerceptionInput::Crops;
    }
    if let Some(x) = a.acting {
        cfg.acting = match x {
            ActingArg::Greedy => abil::policy::Acting::Greedy,
            ActingArg::Filter => abil::policy::Acting::Filter,
        };
    }
    if let Some(r) = a.repeats {
        cfg.avoid_repeats = r == Repeats::Avoid;
    }
    if !a.tasks.is_empty() {
        cfg.tasks = a.tasks.clone();
    }
    if let Some(n) = a.demos {
        cfg.demos = n;
    }
    if !a.methods.is_empty() {
        cfg.methods = a.methods.clone();
    }
    if let Some(n) = a.episodes {
        cfg.episodes = n;
    }
    if !a.seeds.is_empty() {
        cfg.seeds = a.seeds.clone();
    }
    cfg.forced_grounding = a.grounding_acc;
    if let Some(n) = a.grounding_noise {
        cfg.grounding_noise = n.into();
    }
    if let Some(n) = a.grounding_noise_in {
        cfg.grounding_noise_in = n.into();
    }
    if let Some(w) = a.goal_weight {
        cfg.perception.goal_weight = w;
    }
    if let Some(t) = a.trainer {
        cfg.behaviour.trainer = t.into();
    }
    if let Some(w) = a.dt_warmup {
        cfg.behaviour.dt_warmup = w;
    }
    cfg.validate()?;
    let out_dir = a
        .out_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("runs/table-{}", a.which)));
    if a.checkpoints {
        cfg.checkpoints = Some(out_dir.join("checkpoints"));
        if cfg.forced_grounding.is_some() {
            eprintln!(
                "note: the checkpoints hold the trained perception without the forced grounding \
                 errors; `bench --policies DIR --grounding-acc A [--grounding-noise N]` forces \
                 them again, with the same draws"
            );
        }
    }
    let budgets = if a.budgets.is_empty() {
        vec![cfg.demos]
    } else {
        a.budgets.clone()
    };
    let t0 = Instant::now();
    let load = |p: &str| load_kb(p).map_err(|e| format!("{e:#}"));
    let mut console = Console {
        show: show_progress(a.quiet),
    };
    // The one place the pipeline is given a domain type: the manifest names it.
    let args: RunArgs = (&manifest, &experiment, &cfg, &budgets[..], &load);
    let doc = match manifest.domain.as_str() {
        "babyai" => run_in::<abil::babyai::BabyAi>(args, &mut console)?,
        "minibehavior" => run_in::<abil::envs::minibehavior::MiniBehavior>(args, &mut console)?,
        "tabletop" => run_in::<abil::envs::tabletop::Tabletop>(args, &mut console)?,
        other => anyhow::bail!("{}: no learner for domain `{other}`", manifest.file),
    };
    let md = doc.to_markdown();
    print!("{md}");
    println!("total wall time: {:.0} s", t0.elapsed().as_secs_f64());
    write(&doc, &out_dir)
}
