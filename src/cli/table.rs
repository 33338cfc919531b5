//! `abil table`: reproduce a paper table end to end (demos, perception, behaviour, evaluation),
//! Table 1 or the zero-shot protocol, with budgets and imperfect grounding; writes Markdown, CSV
//! and JSON.

use super::{Choice, load_kb, progress_bar, show_progress};
use abil::babyai::{Task, Variant};
use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct TableArgs {
    /// Which table: babyai (Table 1) or babyai-zeroshot (Table 4, BabyAI part).
    #[arg(value_parser = Choice::<Which>::new("table"))]
    which: Which,
    /// Fewer demos, episodes and seeds (for tests and CI).
    #[arg(long)]
    quick: bool,
    /// Only these tasks (comma-separated).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<Task>,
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
    #[arg(long)]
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
    /// Save the trained weights (burnpack) under OUT_DIR/checkpoints.
    #[arg(long)]
    checkpoints: bool,
    /// Write the report as Markdown, CSV and JSON under this folder.
    #[arg(long, default_value = "runs/table-babyai")]
    out_dir: PathBuf,
    #[arg(long, short)]
    quiet: bool,
}

/// The table to reproduce.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Which {
    Babyai,
    BabyaiZeroshot,
}

/// `--grounding-noise`, for [`abil::eval::table::GroundingNoise`].
#[derive(Clone, Copy, ValueEnum)]
enum GroundingNoise {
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

pub fn run(a: &TableArgs) -> Result<()> {
    use abil::eval::table::{Protocol, TableConfig, markdown, run};
    let zeroshot = a.which == Which::BabyaiZeroshot;
    let mut cfg = if a.quick {
        TableConfig::quick()
    } else {
        TableConfig::full()
    };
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
    if let Some(acc) = a.grounding_acc {
        if !(0.0..=1.0).contains(&acc) {
            bail!("--grounding-acc {acc} is not within [0, 1]");
        }
        cfg.forced_grounding = Some(acc);
    }
    if let Some(n) = a.grounding_noise {
        cfg.grounding_noise = n.into();
    }
    if let Some(n) = a.grounding_noise_in {
        cfg.grounding_noise_in = n.into();
    }
    if let Some(w) = a.goal_weight {
        if !(w >= 0.0 && w.is_finite()) {
            bail!("--goal-weight {w} must be a finite number ≥ 0");
        }
        cfg.perception.goal_weight = w;
    }
    if a.checkpoints {
        cfg.checkpoints = Some(a.out_dir.join("checkpoints"));
        if cfg.forced_grounding.is_some() {
            eprintln!(
                "note: the checkpoints hold the trained perception without the forced grounding \
                 errors; `bench --policies` on them replays the agents with clean perception"
            );
        }
    }
    let budgets = if a.budgets.is_empty() {
        vec![cfg.demos]
    } else {
        a.budgets.clone()
    };
    let t0 = Instant::now();
    let show = show_progress(a.quiet);
    let mut md = String::new();
    let mut all = Vec::new();
    for &budget in &budgets {
        cfg.demos = budget;
        let mut reports = Vec::new();
        // (training task, its KB, [(evaluated task, variant, the KB the policy runs)])
        #[allow(clippy::type_complexity)]
        let jobs: Vec<(Task, String, Vec<(Task, Variant, String)>)> = if zeroshot {
            vec![(
                Task::Zeroshot,
                "kbs/babyai/zeroshot-unlock.kb".into(),
                vec![
                    (
                        Task::Zeroshot,
                        Variant::Basic,
                        "kbs/babyai/zeroshot-unlock.kb".into(),
                    ),
                    (Task::Unlock, Variant::Basic, "kbs/babyai/unlock.kb".into()),
                ],
            )]
        } else {
            cfg.tasks
                .iter()
                .map(|&t| {
                    let kb = abil::eval::task_kb_path(t);
                    (
                        t,
                        kb.clone(),
                        t.variants().iter().map(|&v| (t, v, kb.clone())).collect(),
                    )
                })
                .collect()
        };
        for (task, train_kb, evals) in jobs {
            let train_kb = load_kb(&train_kb)?;
            let eval_kbs: Vec<abil::kb::KnowledgeBase> = evals
                .iter()
                .map(|(_, _, k)| load_kb(k))
                .collect::<Result<_>>()?;
            let proto = Protocol {
                train_task: task,
                train_kb: &train_kb,
                evals: evals
                    .iter()
                    .zip(&eval_kbs)
                    .map(|((t, v, _), k)| (*t, *v, k))
                    .collect(),
            };
            // One step per perception round, per epoch of each network (ABIL fits one module per
            // learned operator name), per evaluation.
            let modules = {
                let mut ops: Vec<&str> = train_kb
                    .edges
                    .iter()
                    .filter(|e| e.is_learned())
                    .map(|e| e.op.as_str())
                    .collect();
                ops.sort_unstable();
                ops.dedup();
                ops.len()
            };
            let per_seed = cfg.perception.rounds
                + cfg
                    .methods
                    .iter()
                    .map(|m| {
                        let nets = if m.is_abil() { modules } else { 1 };
                        nets * cfg.behaviour.epochs_of(m.head(), m.is_abil())
                    })
                    .sum::<usize>()
                + proto.evals.len();
            let bar = progress_bar(show, (per_seed * cfg.seeds.len()) as u64);
            let r = run(&proto, &cfg, &bar).map_err(anyhow::Error::msg)?;
            bar.finish_and_clear();
            eprintln!(
                "{} ({budget} demos): trained and evaluated in {:.0} s",
                task.name(),
                r.train_seconds
            );
            reports.push(r);
        }
        if budgets.len() > 1 {
            md += &format!("\n### {budget} demos\n\n");
        }
        md += &markdown(&reports, cfg.forced_grounding);
        all.push(serde_json::json!({ "demos": budget, "reports": reports }));
    }
    print!("{md}");
    println!("total wall time: {:.0} s", t0.elapsed().as_secs_f64());
    let json = serde_json::to_string_pretty(&serde_json::json!({ "config": cfg, "runs": all }))?;
    let mut csv = String::from(
        "demos,train_task,task,variant,method,mean,std,grounding,seconds_per_episode\n",
    );
    for run in &all {
        let budget = run["demos"].as_u64().unwrap_or(0);
        for r in run["reports"].as_array().into_iter().flatten() {
            let g = r["grounding"].as_array().map_or(0.0, |g| {
                g.iter().filter_map(|x| x.as_f64()).sum::<f64>() / g.len().max(1) as f64
            });
            for c in r["cells"].as_array().into_iter().flatten() {
                csv += &format!(
                    "{budget},{},{},{},{},{:.4},{:.4},{g:.4},{:.6}\n",
                    r["task"].as_str().unwrap_or(""),
                    c["task"].as_str().unwrap_or(""),
                    c["variant"].as_str().unwrap_or(""),
                    c["method"].as_str().unwrap_or(""),
                    c["mean"].as_f64().unwrap_or(0.0),
                    c["std"].as_f64().unwrap_or(0.0),
                    c["seconds_per_episode"].as_f64().unwrap_or(0.0)
                );
            }
        }
    }
    abil::fsio_write(&a.out_dir.join("table.md"), md.as_bytes())?;
    abil::fsio_write(&a.out_dir.join("table.csv"), csv.as_bytes())?;
    abil::fsio_write(&a.out_dir.join("table.json"), json.as_bytes())?;
    eprintln!("wrote {}/table.{{md,csv,json}}", a.out_dir.display());
    Ok(())
}
