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
    /// The domain: babyai (the BabyAI-style gridworld), minibehavior (the household world) or
    /// tabletop (the CLIPort-style table on rapier2d).
    #[arg(long, default_value = "babyai")]
    domain: DomainChoice,
    /// Task name (babyai: gotosingle, goto, pickup, open, put, unlock, zeroshot; minibehavior:
    /// installing-a-printer, …, see `kbs/minibehavior/manifest.toml`; tabletop: packing-5shapes,
    /// …, see `kbs/tabletop/manifest.toml`) or `all` for every task in every variant.
    #[arg(long, default_value = "all")]
    task: String,
    /// basic, gen, both (every variant a task has), or the tabletop's seen / novel colour pairs.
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
    /// Rule set: abil (the paper's) or, in babyai, minigrid (upstream).
    #[arg(long, default_value = "abil")]
    rules: String,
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

#[derive(Clone, Copy, ValueEnum)]
enum DomainChoice {
    Babyai,
    Minibehavior,
    Tabletop,
}

/// `--variant`: one variant, or both.
#[derive(Clone, Copy, ValueEnum)]
enum VariantChoice {
    Basic,
    #[value(alias = "generalisation", alias = "generalization")]
    Gen,
    Seen,
    Novel,
    Both,
}

impl VariantChoice {
    fn name(self) -> Option<&'static str> {
        match self {
            VariantChoice::Basic => Some("basic"),
            VariantChoice::Gen => Some("gen"),
            VariantChoice::Seen => Some("seen"),
            VariantChoice::Novel => Some("novel"),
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
    match a.domain {
        DomainChoice::Babyai => {
            let rules: RuleSet = a.rules.parse().map_err(anyhow::Error::msg)?;
            let tasks = match a.task.as_str() {
                "all" => Task::ALL.to_vec(),
                t => vec![t.parse::<Task>().map_err(anyhow::Error::msg)?],
            };
            let variants = [Variant::Basic, Variant::Gen];
            generate_in::<abil::babyai::BabyAi>(a, &tasks, &variants, rules)
        }
        DomainChoice::Minibehavior => {
            use abil::envs::minibehavior as mb;
            if a.rules != "abil" {
                bail!(
                    "unknown rule set `{}` for minibehavior (it has: abil)",
                    a.rules
                );
            }
            let tasks = match a.task.as_str() {
                "all" => mb::Task::ALL.to_vec(),
                t => vec![mb::Task::from_name(t).ok_or_else(|| {
                    let names: Vec<_> = mb::Task::ALL.iter().map(|t| t.name()).collect();
                    anyhow::anyhow!("unknown task `{t}` (expected one of: {})", names.join(", "))
                })?],
            };
            generate_in::<mb::MiniBehavior>(a, &tasks, &mb::Variant::ALL, mb::Rules::Abil)
        }
        DomainChoice::Tabletop => {
            use abil::envs::tabletop as tt;
            if a.rules != "abil" && a.rules != "planar" {
                bail!(
                    "unknown rule set `{}` for tabletop (it has: planar)",
                    a.rules
                );
            }
            let tasks = match a.task.as_str() {
                "all" => tt::Task::ALL.to_vec(),
                t => vec![tt::Task::from_name(t).ok_or_else(|| {
                    let names: Vec<_> = tt::Task::ALL.iter().map(|t| t.name()).collect();
                    anyhow::anyhow!("unknown task `{t}` (expected one of: {})", names.join(", "))
                })?],
            };
            generate_in::<tt::Tabletop>(a, &tasks, &tt::Variant::ALL, tt::Rules::Planar)
        }
    }
}

/// Generates a dataset per task and variant of one domain, and prints their summaries.
fn generate_in<D: abil::domain::Domain>(
    a: &GenArgs,
    tasks: &[D::Task],
    all_variants: &[D::Variant],
    rules: D::Rules,
) -> Result<()> {
    let all = a.task == "all";
    let mut jobs = Vec::new();
    for &t in tasks {
        for &v in all_variants {
            let wanted = a.variant.name().is_none_or(|n| D::variant_name(v) == n);
            if !wanted {
                continue;
            }
            if !D::variants(t).contains(&v) {
                if all || a.variant.name().is_none() {
                    continue;
                }
                bail!(
                    "{} has no {} variant (it has: {})",
                    D::task_name(t),
                    D::variant_name(v),
                    D::variants(t)
                        .iter()
                        .map(|&v| D::variant_name(v))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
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
        let cfg: GenConfig<D> = GenConfig {
            task,
            variant,
            rules,
            count: a.count,
            seed: a.seed,
            fail_prob: a.fail_prob,
        };
        let name = format!("{}-{}", D::task_name(task), D::variant_name(variant));
        let path = a
            .output
            .clone()
            .unwrap_or_else(|| a.out_dir.join(format!("{name}.abd")));
        let bar = progress_bar(show, a.count as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix:>14} [{bar:30}] {pos}/{len} demos ({per_sec}, {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_prefix(name);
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
            D::task_name(s.task),
            D::variant_name(s.variant),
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
        // A dataset names its domain in its header; try each.
        let s = match <Dataset<abil::babyai::BabyAi>>::load(f) {
            Ok(ds) => {
                let s = ds.summary();
                Summary::of(&s, s.rules.name())
            }
            Err(e) => match <Dataset<abil::envs::minibehavior::MiniBehavior>>::load(f) {
                Ok(ds) => Summary::of(&ds.summary(), "abil"),
                Err(_) => match <Dataset<abil::envs::tabletop::Tabletop>>::load(f) {
                    Ok(ds) => Summary::of(&ds.summary(), "planar"),
                    Err(_) => return Err(e.into()),
                },
            },
        };
        let load_ms = t0.elapsed().as_secs_f64() * 1e3;
        let size = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        if json {
            println!(
                "{}",
                serde_json::json!({ "file": f, "bytes": size, "load_ms": load_ms, "summary": s })
            );
            continue;
        }
        println!("{}", f.display());
        println!("  task      {} ({}), rules {}", s.task, s.variant, s.rules);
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

/// A dataset's summary with its domain's names filled in.
#[derive(serde::Serialize)]
struct Summary {
    task: String,
    variant: String,
    rules: String,
    seed: u64,
    fail_prob: f64,
    count: usize,
    successes: usize,
    mean_len: f64,
    min_len: usize,
    max_len: usize,
    paper_mean_len: Option<f64>,
}

impl Summary {
    fn of<D: abil::domain::Domain>(s: &abil::demos::DatasetSummary<D>, rules: &str) -> Summary {
        Summary {
            task: D::task_name(s.task).to_string(),
            variant: D::variant_name(s.variant).to_string(),
            rules: rules.to_string(),
            seed: s.seed,
            fail_prob: s.fail_prob,
            count: s.count,
            successes: s.successes,
            mean_len: s.mean_len,
            min_len: s.min_len,
            max_len: s.max_len,
            paper_mean_len: s.paper_mean_len,
        }
    }
    fn success_rate(&self) -> f64 {
        self.successes as f64 / self.count.max(1) as f64
    }
}
