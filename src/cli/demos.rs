//! `abil demos`: generate expert demonstration datasets, or summarise them (`abil demos info`).

use super::{Choice, progress_bar, show_progress};
use abil::babyai::{RuleSet, Task, Variant};
use abil::demos::{Dataset, GenConfig};
use anyhow::{Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct DemosArgs {
    #[command(subcommand)]
    info: Option<DemosCommand>,
    #[command(flatten)]
    gen_args: GenArgs,
}

#[derive(Subcommand)]
enum DemosCommand {
    /// Print a summary of datasets: task, variant, count, lengths, success, seed.
    Info {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct GenArgs {
    /// Task name (gotosingle, goto, pickup, open, put, unlock, zeroshot) or `all` for every paper task
    /// in every variant plus the zero-shot mix.
    #[arg(long, default_value = "all")]
    task: TaskChoice,
    /// basic, gen, or both.
    #[arg(long, default_value = "both", value_parser = Choice::<VariantChoice>::new("variant"))]
    variant: VariantChoice,
    /// Demos per dataset.
    #[arg(long, default_value_t = 1000)]
    count: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Probability that a demo deliberately heads for a wrong object (0.4 for grounding data).
    #[arg(long, default_value_t = 0.0)]
    fail_prob: f64,
    /// Rule set: abil (the paper's) or minigrid (upstream).
    #[arg(long, default_value = "abil")]
    rules: RuleSet,
    /// Folder for the datasets, named `<task>-<variant>.abd`.
    #[arg(long, default_value = "runs/demos")]
    out_dir: PathBuf,
    /// Output file (only when generating a single dataset).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// No progress bars.
    #[arg(long, short)]
    quiet: bool,
}

/// `--task`: one task (the library's names and message), or `all`.
#[derive(Clone, Copy)]
enum TaskChoice {
    All,
    One(Task),
}

impl std::str::FromStr for TaskChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<TaskChoice, String> {
        match s {
            "all" => Ok(TaskChoice::All),
            _ => s.parse().map(TaskChoice::One),
        }
    }
}

/// `--variant`: one variant, or both.
#[derive(Clone, Copy, ValueEnum)]
enum VariantChoice {
    Basic,
    #[value(alias = "generalisation", alias = "generalization")]
    Gen,
    Both,
}

impl VariantChoice {
    fn variant(self) -> Option<Variant> {
        match self {
            VariantChoice::Basic => Some(Variant::Basic),
            VariantChoice::Gen => Some(Variant::Gen),
            VariantChoice::Both => None,
        }
    }
}

pub fn run(args: &DemosArgs) -> Result<()> {
    match &args.info {
        Some(DemosCommand::Info { files, json }) => info(files, *json),
        None => generate(&args.gen_args),
    }
}

fn generate(a: &GenArgs) -> Result<()> {
    let all = matches!(a.task, TaskChoice::All);
    let tasks: Vec<Task> = match a.task {
        TaskChoice::All => Task::ALL.to_vec(),
        TaskChoice::One(t) => vec![t],
    };
    let variants_for = |t: Task| -> Vec<Variant> {
        match a.variant.variant() {
            None => t.variants().to_vec(),
            Some(v) if all && !t.variants().contains(&v) => vec![],
            Some(v) => vec![v],
        }
    };
    let mut jobs = Vec::new();
    for &t in &tasks {
        for v in variants_for(t) {
            jobs.push((t, v));
        }
    }
    if a.output.is_some() && jobs.len() != 1 {
        bail!(
            "--output names one file, but this run makes {} datasets: pick one --task and --variant, or use --out-dir",
            jobs.len()
        );
    }
    let show = show_progress(a.quiet);
    let mut rows = Vec::new();
    for (task, variant) in jobs {
        let cfg: GenConfig<abil::babyai::BabyAi> = GenConfig {
            task,
            variant,
            rules: a.rules,
            count: a.count,
            seed: a.seed,
            fail_prob: a.fail_prob,
        };
        let path = a.output.clone().unwrap_or_else(|| {
            a.out_dir
                .join(format!("{}-{}.abd", task.name(), variant.name()))
        });
        let bar = progress_bar(show, a.count as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix:>14} [{bar:30}] {pos}/{len} demos ({per_sec}, {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_prefix(format!("{}-{}", task.name(), variant.name()));
        let t0 = Instant::now();
        let ds = abil::demos::generate(&cfg, &bar)?;
        let gen_s = t0.elapsed().as_secs_f64();
        bar.finish_and_clear();
        ds.save(&path)?;
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        rows.push((ds.summary(), path, size, gen_s));
    }
    println!(
        "| task | variant | demos | expert success | mean len | min | max | paper len | file | size | time |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|");
    for (s, path, size, secs) in rows {
        println!(
            "| {} | {} | {} | {:.1}% | {:.2} | {} | {} | {} | {} | {:.0} KiB | {:.1} ms |",
            s.task.name(),
            s.variant.name(),
            s.count,
            100.0 * s.success_rate(),
            s.mean_len,
            s.min_len,
            s.max_len,
            s.paper_mean_len.map_or("–".into(), |l| format!("{l}")),
            path.display(),
            size as f64 / 1024.0,
            secs * 1e3
        );
    }
    Ok(())
}

fn info(files: &[PathBuf], json: bool) -> Result<()> {
    for f in files {
        let t0 = Instant::now();
        let ds = <Dataset<abil::babyai::BabyAi>>::load(f)?;
        let load_ms = t0.elapsed().as_secs_f64() * 1e3;
        let s = ds.summary();
        let size = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        if json {
            println!(
                "{}",
                serde_json::json!({ "file": f, "bytes": size, "load_ms": load_ms, "summary": s })
            );
            continue;
        }
        println!("{}", f.display());
        println!(
            "  task      {} ({}), rules {}",
            s.task.name(),
            s.variant.name(),
            s.rules.name()
        );
        println!(
            "  demos     {} (seed {}, fail probability {})",
            s.count, s.seed, s.fail_prob
        );
        println!(
            "  success   {:.1}% ({}/{})",
            100.0 * s.success_rate(),
            s.successes,
            s.count
        );
        println!(
            "  length    mean {:.2}, min {}, max {}{}",
            s.mean_len,
            s.min_len,
            s.max_len,
            s.paper_mean_len
                .map_or(String::new(), |l| format!(" (paper: {l})"))
        );
        println!(
            "  file      {:.1} KiB, loaded and replayed in {load_ms:.1} ms",
            size as f64 / 1024.0
        );
    }
    Ok(())
}
