//! `abil record`: Rerun recordings (`.rrd`) of a demo, a dataset's abduction, or policy rollouts.

use super::{Choice, load_kb};
use abil::demos::Dataset;
use abil::domain::Domain;
use abil::policy::Method;
use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RecordSource {
    /// The dataset file.
    #[arg(long)]
    demos: PathBuf,
    /// The KB (a file, or a bundled path such as kbs/babyai/pickup.kb); default: the dataset's task's.
    #[arg(long)]
    kb: Option<String>,
    /// oracle, uniform, or noisy:P.
    #[arg(long, default_value = "noisy:0.3")]
    perception: abil::abduce::Synthetic,
    /// The .rrd file to write (default under recordings/).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum RecordCommand {
    /// One demo with its abduced pseudo-labels, perception and ground truth per atom.
    Demo {
        #[command(flatten)]
        src: RecordSource,
        /// Which demo of the dataset.
        #[arg(long, default_value_t = 0)]
        demo: usize,
    },
    /// The first COUNT demos of a dataset with their abduction, on the `episode` timeline.
    Abduction {
        #[command(flatten)]
        src: RecordSource,
        #[arg(long, default_value_t = 20)]
        count: usize,
    },
    /// Policy rollouts (the expert, or ABIL-BC, ABIL-DT, BC or DT from a checkpoint folder).
    Rollout {
        /// A task of any domain (babyai: pickup, …; minibehavior: sorting-books, …; tabletop:
        /// place-red-in-green, …).
        #[arg(long)]
        task: String,
        #[arg(long, default_value = "basic")]
        variant: String,
        /// expert, abil (ABIL-BC), abil-dt, bc or dt.
        #[arg(long, default_value = "expert", ignore_case = true,
              value_parser = Choice::<Agent>::new("agent"))]
        agent: Agent,
        /// Checkpoint folder for the learned agents (`abil table <domain> --checkpoints` writes them).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value_t = 3)]
        episodes: usize,
        /// ABIL agents act on a belief over the KB's state (logged as `kb/belief/<node>`), with
        /// the errors --reading-error and --persistent-error give, or else those the
        /// checkpoint's run estimated. Without --filter or --greedy an agent acts as the run
        /// that wrote its checkpoint had it act.
        #[arg(long, conflicts_with = "greedy")]
        filter: bool,
        /// ABIL agents act greedily (the paper's get_op).
        #[arg(long)]
        greedy: bool,
        /// With --filter: readings taken to be wrong with this probability; default: the
        /// checkpoint's, else one in a thousand.
        #[arg(long, requires = "filter", value_parser = super::parse_probability)]
        reading_error: Option<f32>,
        /// With --filter: readings taken to be wrong in every state with this probability
        /// (errors that stay put); default: the checkpoint's, else 0.
        #[arg(long, requires = "filter", value_parser = super::parse_probability)]
        persistent_error: Option<f32>,
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
}

/// `--agent`: the expert, or a learned method from a checkpoint.
#[derive(Clone, Copy, ValueEnum)]
pub enum Agent {
    Expert,
    Abil,
    // The same as `abil` (the method's own name), accepted but not listed.
    #[value(hide = true)]
    AbilBc,
    AbilDt,
    Bc,
    Dt,
}

impl Agent {
    /// The name as given (in the file name and the summary line).
    fn name(self) -> &'static str {
        match self {
            Agent::Expert => "expert",
            Agent::Abil => "abil",
            Agent::AbilBc => "abil-bc",
            Agent::AbilDt => "abil-dt",
            Agent::Bc => "bc",
            Agent::Dt => "dt",
        }
    }
    /// The learned method, or none for the expert.
    fn method(self) -> Option<Method> {
        match self {
            Agent::Expert => None,
            Agent::Abil | Agent::AbilBc => Some(Method::AbilBc),
            Agent::AbilDt => Some(Method::AbilDt),
            Agent::Bc => Some(Method::Bc),
            Agent::Dt => Some(Method::Dt),
        }
    }
}

fn dataset_kb<D: abil::domain::Domain>(
    kb: &Option<String>,
    ds: &Dataset<D>,
) -> Result<abil::kb::KnowledgeBase> {
    let path = match kb {
        Some(p) => p.clone(),
        None => abil::catalogue::task(D::NAME, D::task_name(ds.header.task))?.kb,
    };
    load_kb(&path)
}

/// `record demo` in the dataset's domain.
fn record_demo<D: abil::domain::Domain>(
    src: &RecordSource,
    ds: &Dataset<D>,
    i: usize,
    out: &dyn Fn(&Option<PathBuf>, String) -> PathBuf,
) -> Result<(PathBuf, rerun::RecordingStream)> {
    let kb = dataset_kb(&src.kb, ds)?;
    let demo = ds.demos.get(i).with_context(|| {
        format!(
            "{}: no demo {i} (the dataset has {})",
            src.demos.display(),
            ds.demos.len()
        )
    })?;
    let path = out(
        &src.output,
        format!(
            "demo-{}-{}-{i}.rrd",
            D::task_name(ds.header.task),
            D::variant_name(ds.header.variant)
        ),
    );
    let rec = abil::record::to_file("abil-demo", &path)?;
    let mut ab = abil::abduce::Abductor::new(&kb)?;
    record_inspected(&rec, &mut ab, demo, src.perception)?;
    Ok((path, rec))
}

/// Where a recording goes: `-o`, else `recordings/<default>`.
fn out(o: &Option<PathBuf>, default: String) -> PathBuf {
    o.clone()
        .unwrap_or_else(|| PathBuf::from("recordings").join(default))
}

pub fn run(cmd: RecordCommand) -> Result<()> {
    use abil::abduce::Abductor;
    let (path, rec) = match cmd {
        RecordCommand::Demo { src, demo: i } => {
            // A dataset names its domain in its header.
            match <Dataset<abil::babyai::BabyAi>>::load(&src.demos) {
                Ok(ds) => record_demo(&src, &ds, i, &out)?,
                Err(e) => match <Dataset<abil::envs::minibehavior::MiniBehavior>>::load(&src.demos)
                {
                    Ok(ds) => record_demo(&src, &ds, i, &out)?,
                    Err(_) => match <Dataset<abil::envs::tabletop::Tabletop>>::load(&src.demos) {
                        Ok(ds) => record_demo(&src, &ds, i, &out)?,
                        Err(_) => return Err(e.into()),
                    },
                },
            }
        }
        RecordCommand::Abduction { src, count } => {
            let ds = <Dataset<abil::babyai::BabyAi>>::load(&src.demos)?;
            let kb = dataset_kb(&src.kb, &ds)?;
            let path = out(
                &src.output,
                format!(
                    "abduction-{}-{}.rrd",
                    ds.header.task.name(),
                    ds.header.variant.name()
                ),
            );
            let rec = abil::record::to_file("abil-abduction", &path)?;
            let mut ab = Abductor::new(&kb)?;
            for (i, demo) in ds.demos.iter().take(count).enumerate() {
                rec.set_time_sequence("episode", i as i64);
                record_inspected(&rec, &mut ab, demo, src.perception)?;
            }
            (path, rec)
        }
        RecordCommand::Rollout {
            task,
            variant,
            agent,
            checkpoint,
            seed,
            episodes,
            filter,
            greedy,
            reading_error,
            persistent_error,
            output,
        } => {
            let r = RolloutArgs {
                task: &task,
                variant: &variant,
                agent,
                checkpoint: checkpoint.as_deref(),
                seed,
                episodes,
                acting: abil::policy::ActAs::of_flags(
                    greedy,
                    filter,
                    reading_error,
                    persistent_error,
                ),
                output: &output,
            };
            let task = task.as_str();
            // Task names are distinct across the domains: the one that has it records.
            if abil::babyai::BabyAi::task_from_name(task).is_some() {
                record_rollouts::<abil::babyai::BabyAi>(&r)?
            } else if abil::envs::minibehavior::MiniBehavior::task_from_name(task).is_some() {
                record_rollouts::<abil::envs::minibehavior::MiniBehavior>(&r)?
            } else if abil::envs::tabletop::Tabletop::task_from_name(task).is_some() {
                record_rollouts::<abil::envs::tabletop::Tabletop>(&r)?
            } else {
                anyhow::bail!(
                    "unknown task `{task}` (babyai: {}; minibehavior: {}; tabletop: {})",
                    names::<abil::babyai::BabyAi>(),
                    names::<abil::envs::minibehavior::MiniBehavior>(),
                    names::<abil::envs::tabletop::Tabletop>()
                )
            }
        }
    };
    rec.flush_blocking()?;
    drop(rec);
    println!(
        "wrote {} (open it with `rerun {}`)",
        path.display(),
        path.display()
    );
    Ok(())
}

/// Logs one demo with its inspection: abduced with `ab` under a synthetic perception.
fn record_inspected<D: abil::domain::Domain>(
    rec: &rerun::RecordingStream,
    ab: &mut abil::abduce::Abductor,
    demo: &abil::demos::Demo<D>,
    perception: abil::abduce::Synthetic,
) -> Result<()> {
    let traj = abil::demos::DemoTrajectory::new(demo);
    let perc = abil::abduce::SyntheticPerception {
        kind: perception,
        traj: &traj,
        seed: demo.seed,
    };
    let ins = abil::abduce::inspect::inspect(ab, &traj, &perc);
    abil::record::demo(rec, demo, Some(ab.kb), Some(&ins))?;
    Ok(())
}

/// `record rollout`'s arguments, for [`record_rollouts`].
struct RolloutArgs<'a> {
    task: &'a str,
    variant: &'a str,
    agent: Agent,
    checkpoint: Option<&'a Path>,
    seed: u64,
    episodes: usize,
    acting: abil::policy::ActAs,
    output: &'a Option<PathBuf>,
}

/// A domain's task names, for an error.
fn names<D: Domain>() -> String {
    D::tasks()
        .iter()
        .map(|&t| D::task_name(t))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `record rollout` in the domain that has the task.
fn record_rollouts<D: Domain>(a: &RolloutArgs) -> Result<(PathBuf, rerun::RecordingStream)> {
    use abil::policy::{ExpertPolicy, Policy};
    let task = D::task_from_name(a.task).context("checked by the caller")?;
    // The variant's long names too, as `abil demos` takes them.
    let wanted = match a.variant {
        "generalisation" | "generalization" => "gen",
        v => v,
    };
    let variant = D::variants(task)
        .iter()
        .copied()
        .find(|&v| D::variant_name(v) == wanted)
        .with_context(|| {
            format!(
                "task `{}` has no variant `{}` (it has: {})",
                a.task,
                a.variant,
                D::variants(task)
                    .iter()
                    .map(|&v| D::variant_name(v))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })?;
    let agent_name = a.agent.name();
    let path = out(
        a.output,
        format!(
            "rollout-{agent_name}-{}-{}-s{}.rrd",
            a.task, a.variant, a.seed
        ),
    );
    let entry = abil::catalogue::task(&D::spec().name, a.task)?;
    let kb = load_kb(&entry.kb)?;
    let method = a.agent.method();
    let trained = match method {
        None => None,
        Some(m) => {
            let dir = a
                .checkpoint
                .with_context(|| format!("--checkpoint DIR is needed for {}", m.name()))?;
            Some(abil::agent::checkpoint::load(dir, &kb)?)
        }
    };
    let rec = abil::record::to_file("abil-rollout", &path)?;
    let node_names: Vec<String> = kb.nodes.iter().map(|n| n.name.clone()).collect();
    let mut successes = 0;
    let mut expert = D::expert();
    for i in 0..a.episodes {
        let ep = abil::eval::episode::<D>(task, variant, a.seed, i);
        let mut policy: Box<dyn Policy<D> + '_> = match (&trained, method) {
            (Some(t), Some(m)) => abil::policy::from_checkpoint(t, m, &kb).map_err(|e| {
                anyhow::anyhow!("{}: {e}", a.checkpoint.unwrap_or(Path::new("")).display())
            })?,
            _ => Box::new(ExpertPolicy::new(
                D::expert_plan(task, &ep, &mut expert).unwrap_or_default(),
            )),
        };
        if let Some(t) = &trained {
            a.acting.apply(policy.as_mut(), t.belief);
        }
        let r = abil::eval::rollout(policy.as_mut(), &ep, entry.eval_cap);
        successes += r.success as usize;
        rec.set_time_sequence("episode", i as i64);
        abil::record::rollout(&rec, &r, &node_names)?;
    }
    eprintln!(
        "{agent_name}: {successes}/{} episodes succeeded",
        a.episodes
    );
    Ok((path, rec))
}
