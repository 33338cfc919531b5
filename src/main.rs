//! `abil`: the command line over the ABIL Workbench core. Every job is a subcommand; with none,
//! `abil` will open the workbench (until it exists, it prints help).

use abil::babyai::level::Level;
use abil::babyai::render::{TILE, render};
use abil::babyai::state::ObjectState;
use abil::babyai::{Action, RuleSet, Task, Variant, World, tasks};
use abil::demos::{Dataset, GenConfig};
use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "abil",
    version,
    about = "ABIL Workbench: neuro-symbolic abductive imitation learning"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Generate expert demonstration datasets, or summarise one (`abil demos info FILE`).
    Demos(DemosArgs),
    /// Environment tools: render a state, replay actions, write a level.
    #[command(subcommand)]
    Env(EnvCommand),
    /// Knowledge bases: validate, print, export.
    #[command(subcommand)]
    Kb(KbCommand),
    /// Abduce pseudo-labels and segmentations for a dataset with a synthetic perception, graded
    /// against the env's ground truth.
    Abduce(AbduceArgs),
    /// Measure env steps/s, expert demos/s, dataset size and load time, abduction speed; prints a table.
    Bench(BenchArgs),
    /// Reproduce a paper table end to end (demos, perception, behaviour, evaluation).
    Table(TableArgs),
    /// Open the workbench window (also what `abil` with no subcommand does).
    Gui(GuiArgs),
    /// Write Rerun recordings (`.rrd`) of a demo, a dataset's abduction, or policy rollouts.
    #[command(subcommand)]
    Record(RecordCommand),
}

#[derive(Args)]
struct GuiArgs {
    /// Open this KB file instead of the bundled Pickup KB.
    #[arg(long)]
    kb: Option<PathBuf>,
    /// The panel to show first: kb, demos, rollouts or dashboard.
    #[arg(long, default_value = "kb")]
    tab: String,
}

#[derive(Args)]
struct RecordSource {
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
enum RecordCommand {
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
        #[arg(long)]
        task: Task,
        #[arg(long, default_value = "basic")]
        variant: Variant,
        /// expert, abil (ABIL-BC), abil-dt, bc or dt.
        #[arg(long, default_value = "expert")]
        agent: String,
        /// Checkpoint folder for the learned agents (`abil table babyai --checkpoints` writes them).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value_t = 3)]
        episodes: usize,
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
}

#[derive(Args)]
struct TableArgs {
    /// Which table: babyai (Table 1) or babyai-zeroshot (Table 4, BabyAI part).
    which: String,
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
    #[arg(long, value_parser = parse_noise, requires = "grounding_acc")]
    grounding_noise: Option<abil::eval::table::GroundingNoise>,
    /// Where --grounding-acc's errors act: `learning` (the segmentation the modules learn from),
    /// `acting` (operator selection and binding at run time) or `both` (the default).
    #[arg(long, value_parser = parse_scope, requires = "grounding_acc")]
    grounding_noise_in: Option<abil::eval::table::NoiseScope>,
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

#[derive(Subcommand)]
enum KbCommand {
    /// Validate KB files; prints every problem as file:line:column.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Print a KB's state machine and its plan from the start, or export it.
    Show {
        file: PathBuf,
        /// Print Graphviz DOT instead.
        #[arg(long)]
        dot: bool,
        /// Write to this file instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

#[derive(Args)]
struct AbduceArgs {
    /// The KB file.
    #[arg(long)]
    kb: PathBuf,
    /// The dataset file.
    #[arg(long)]
    demos: PathBuf,
    /// oracle, uniform, or noisy:P (each learned atom on the wrong side with probability P).
    #[arg(long, default_value = "oracle")]
    perception: abil::abduce::Synthetic,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// List at most this many misfits.
    #[arg(long, default_value_t = 5)]
    show_misfits: usize,
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
struct DemosArgs {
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
    task: String,
    /// basic, gen, or both.
    #[arg(long, default_value = "both")]
    variant: String,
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

#[derive(Subcommand)]
enum EnvCommand {
    /// Render a state to PNG: a generated level, a level file, or a step of a demo.
    Render {
        #[command(flatten)]
        source: StateSource,
        /// Demo step to render (with --demos); default the first.
        #[arg(long, default_value_t = 0)]
        step: usize,
        /// Tile size in pixels.
        #[arg(long, default_value_t = TILE)]
        tile: u32,
        #[arg(short, long, default_value = "state.png")]
        output: PathBuf,
    },
    /// Replay an action list on a level; prints the states as JSON.
    Replay {
        /// Level file (MiniGrid 3-channel encoding, or a MiniGrid trace line's JSON).
        #[arg(long)]
        level: PathBuf,
        /// Actions separated by commas or spaces: names (forward, left, right, pickup, drop, toggle,
        /// toggle-tool, done; aliases lturn, rturn, place) or MiniGrid action ids 0–6.
        #[arg(long)]
        actions: String,
        /// Rule set when the level does not name one.
        #[arg(long, default_value = "minigrid")]
        rules: RuleSet,
        /// Write the JSON here instead of standard output.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Write a generated level of a paper task as JSON (MiniGrid encoding plus the mission).
    Level {
        #[arg(long)]
        task: Task,
        #[arg(long, default_value = "basic")]
        variant: Variant,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

#[derive(Args)]
#[group(required = true, multiple = true)]
struct StateSource {
    /// Generate a level of this task (with --variant and --seed).
    #[arg(long, conflicts_with_all = ["level", "demos"])]
    task: Option<Task>,
    #[arg(long, default_value = "basic", requires = "task")]
    variant: Option<Variant>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A level file.
    #[arg(long, conflicts_with = "demos")]
    level: Option<PathBuf>,
    /// A dataset file (with --demo and --step).
    #[arg(long)]
    demos: Option<PathBuf>,
    /// Demo index in the dataset.
    #[arg(long, default_value_t = 0)]
    demo: usize,
}

#[derive(Args)]
struct BenchArgs {
    /// Seconds spent on each measurement.
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Measure the workbench instead: frame times while scrubbing a long demo in the inspector.
    #[arg(long)]
    gui: bool,
    /// Steps of the demo for --gui.
    #[arg(long, default_value_t = 1000)]
    steps: usize,
    /// Measure the agents instead: time per evaluation episode of every checkpoint under this
    /// folder (`abil table … --checkpoints` writes OUT_DIR/checkpoints).
    #[arg(long, value_name = "DIR")]
    policies: Option<PathBuf>,
    /// Evaluation episodes per agent and variant for --policies.
    #[arg(long, default_value_t = 100)]
    episodes: usize,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None => gui(&GuiArgs {
            kb: None,
            tab: "kb".into(),
        }),
        Some(Command::Gui(args)) => gui(&args),
        Some(Command::Record(cmd)) => record(cmd),
        Some(Command::Demos(args)) => match args.info {
            Some(DemosCommand::Info { files, json }) => demos_info(&files, json),
            None => demos_generate(&args.gen_args),
        },
        Some(Command::Env(cmd)) => env_command(cmd),
        Some(Command::Kb(cmd)) => kb_command(cmd),
        Some(Command::Abduce(args)) => abduce(&args),
        Some(Command::Table(args)) => table(&args),
        Some(Command::Bench(args)) if args.gui => bench_gui(args.steps),
        Some(Command::Bench(BenchArgs {
            policies: Some(dir),
            episodes,
            ..
        })) => abil::bench::policies(&dir, episodes)
            .map(|r| print!("{}", r.to_markdown()))
            .map_err(anyhow::Error::msg),
        Some(Command::Bench(args)) => {
            let report = abil::bench::run(args.seconds);
            print!("{}", report.to_markdown());
            Ok(())
        }
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn parse_task(s: &str) -> Result<Task> {
    s.parse::<Task>().map_err(anyhow::Error::msg)
}

fn demos_generate(a: &GenArgs) -> Result<()> {
    let tasks: Vec<Task> = if a.task == "all" {
        Task::ALL.to_vec()
    } else {
        vec![parse_task(&a.task)?]
    };
    let variants_for = |t: Task| -> Result<Vec<Variant>> {
        match a.variant.as_str() {
            "both" => Ok(t.variants().to_vec()),
            v => {
                let v = Variant::from_name(v)
                    .with_context(|| format!("unknown variant `{v}` (basic, gen, both)"))?;
                if a.task == "all" && !t.variants().contains(&v) {
                    Ok(vec![])
                } else {
                    Ok(vec![v])
                }
            }
        }
    };
    let mut jobs = Vec::new();
    for &t in &tasks {
        for v in variants_for(t)? {
            jobs.push((t, v));
        }
    }
    if a.output.is_some() && jobs.len() != 1 {
        bail!(
            "--output names one file, but this run makes {} datasets: pick one --task and --variant, or use --out-dir",
            jobs.len()
        );
    }
    let show = !a.quiet && std::io::stderr().is_terminal();
    let mut rows = Vec::new();
    for (task, variant) in jobs {
        let cfg = GenConfig {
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
        let bar = if show {
            indicatif::ProgressBar::new(a.count as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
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

fn demos_info(files: &[PathBuf], json: bool) -> Result<()> {
    for f in files {
        let t0 = Instant::now();
        let ds = Dataset::load(f)?;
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

fn parse_actions(s: &str) -> Result<Vec<Action>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .enumerate()
        .map(|(i, tok)| {
            if let Ok(id) = tok.parse::<u8>() {
                Action::from_minigrid_id(id).with_context(|| {
                    format!("action {i}: `{tok}` is not a MiniGrid action id (0–6)")
                })
            } else {
                Action::from_name(tok)
                    .with_context(|| format!("action {i}: unknown action `{tok}`"))
            }
        })
        .collect()
}

fn write_output(output: Option<&Path>, text: &str) -> Result<()> {
    match output {
        Some(p) => {
            abil::fsio_write(p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

fn env_command(cmd: EnvCommand) -> Result<()> {
    match cmd {
        EnvCommand::Render {
            source,
            step,
            tile,
            output,
        } => {
            let world = source_world(&source, step)?;
            let png = render(&world, tile).to_png().context("encoding PNG")?;
            abil::fsio_write(&output, &png)
                .with_context(|| format!("writing {}", output.display()))?;
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        EnvCommand::Replay {
            level,
            actions,
            rules,
            output,
        } => {
            let lvl = Level::load(&level)?;
            let mut world = lvl.to_world(rules, &level.display().to_string())?;
            let actions = parse_actions(&actions)?;
            let mut steps = Vec::new();
            let mut states = vec![ObjectState::of(&world)];
            let mut prev = world.encode();
            let mut ignored = 0;
            for (i, &a) in actions.iter().enumerate() {
                let out = world.step(a);
                let now = world.encode();
                let changed: Vec<[u8; 5]> = (0..world.width as usize)
                    .flat_map(|x| (0..world.height as usize).map(move |y| (x, y)))
                    .filter(|&(x, y)| prev[x][y] != now[x][y])
                    .map(|(x, y)| [x as u8, y as u8, now[x][y][0], now[x][y][1], now[x][y][2]])
                    .collect();
                prev = now;
                states.push(ObjectState::of(&world));
                steps.push(serde_json::json!({
                    "action": a.name(),
                    "agent_pos": [world.agent_pos.x, world.agent_pos.y],
                    "agent_dir": world.agent_dir.0,
                    "carrying": world.carrying.map(|c| c.encode()),
                    "reward": out.reward,
                    "terminated": out.terminated,
                    "truncated": out.truncated,
                    "changed": changed,
                    "success": lvl.mission.map(|m| m.holds(&world)),
                }));
                if out.terminated || out.truncated {
                    ignored = actions.len() - i - 1;
                    break;
                }
            }
            if ignored > 0 {
                eprintln!("note: the episode ended; the last {ignored} actions were not applied");
            }
            let doc = serde_json::json!({ "rules": world.rules, "steps": steps, "states": states });
            write_output(
                output.as_deref(),
                &(serde_json::to_string_pretty(&doc)? + "\n"),
            )
        }
        EnvCommand::Level {
            task,
            variant,
            seed,
            output,
        } => {
            use rand::SeedableRng;
            if !task.variants().contains(&variant) {
                bail!("{} has no {} variant", task.name(), variant.name());
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let ep = tasks::generate(task, variant, RuleSet::Abil, &mut rng);
            let mut lvl = Level::from_world(&ep.world);
            lvl.mission = Some(ep.mission);
            eprintln!("mission: {}", ep.mission.text());
            write_output(output.as_deref(), &lvl.to_json_pretty())
        }
    }
}

fn source_world(src: &StateSource, step: usize) -> Result<World> {
    if let Some(task) = src.task {
        use rand::SeedableRng;
        let variant = src.variant.unwrap_or(Variant::Basic);
        if !task.variants().contains(&variant) {
            bail!("{} has no {} variant", task.name(), variant.name());
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(src.seed);
        return Ok(tasks::generate(task, variant, RuleSet::Abil, &mut rng).world);
    }
    if let Some(level) = &src.level {
        return Ok(Level::load(level)?.to_world(RuleSet::Minigrid, &level.display().to_string())?);
    }
    let Some(file) = &src.demos else {
        bail!("give --task, --level or --demos")
    };
    let ds = Dataset::load(file)?;
    let n = ds.demos.len();
    let demo = ds.demos.get(src.demo).with_context(|| {
        format!(
            "{}: demo {} does not exist ({n} demos)",
            file.display(),
            src.demo
        )
    })?;
    let worlds = demo.replay();
    let len = worlds.len();
    worlds
        .into_iter()
        .nth(step)
        .with_context(|| format!("demo {} has steps 0..={}, not {step}", src.demo, len - 1))
}

fn kb_command(cmd: KbCommand) -> Result<()> {
    match cmd {
        KbCommand::Check { files } => {
            let mut failed = 0;
            for f in &files {
                match abil::catalogue::load_kb(f) {
                    Ok(kb) => println!(
                        "{}: ok ({} nodes, {} edges, plan: {})",
                        f.display(),
                        kb.nodes.len(),
                        kb.edges.len(),
                        kb.plan(kb.start_index(), 1)
                            .map_or("none".into(), |p| p.operators(&kb).join(" → "))
                    ),
                    Err(e) => {
                        failed += 1;
                        eprintln!("{e}");
                    }
                }
            }
            if failed > 0 {
                bail!("{failed} of {} KB files have errors", files.len());
            }
            Ok(())
        }
        KbCommand::Show { file, dot, output } => {
            let kb = abil::catalogue::load_kb(&file)?;
            let text = if dot {
                kb.to_dot()
            } else {
                let mut s = format!(
                    "{} (domain {}): {} nodes, {} edges\n",
                    kb.name,
                    kb.domain,
                    kb.nodes.len(),
                    kb.edges.len()
                );
                for n in &kb.nodes {
                    let i = kb.node_index(&n.name).unwrap_or(0);
                    let tag = match (kb.starts.iter().any(|(x, _)| *x == n.name), kb.is_goal(i)) {
                        (true, true) => " [start, goal]",
                        (true, false) => " [start]",
                        (false, true) => " [goal]",
                        _ => "",
                    };
                    s += &format!("  node {}{tag}: {}\n", n.name, n.condition);
                }
                for e in &kb.edges {
                    let how = e.behaviour.describe();
                    s += &format!("  edge {} -> {}: {} {how}\n", e.from.0, e.to.0, e.label());
                }
                for start in kb.start_indices() {
                    for (i, p) in kb.all_plans(start).iter().enumerate() {
                        s += &format!("  plan {}: {}\n", i + 1, p.describe(&kb));
                    }
                }
                s
            };
            write_output(output.as_deref(), &text)
        }
    }
}

fn abduce(a: &AbduceArgs) -> Result<()> {
    let kb = abil::catalogue::load_kb(&a.kb)?;
    let ds = Dataset::load(&a.demos)?;
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = if show {
        indicatif::ProgressBar::new(ds.demos.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t0 = Instant::now();
    let results =
        abil::abduce::run::all(&kb, &ds, a.perception, &bar).map_err(anyhow::Error::msg)?;
    let secs = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let s = abil::abduce::run::summarise(&results);
    let nothing_graded = || {
        anyhow::anyhow!(
            "nothing could be graded: {} of {} demos fit no path of {} (see the misfits), so there \
             is no segmentation or label to check",
            s.misfits,
            s.demos,
            a.kb.display()
        )
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
        if !s.graded() {
            return Err(nothing_graded());
        }
        return Ok(());
    }
    println!(
        "abduction of {} with {} ({} demos, perception {}), {:.2} s",
        a.demos.display(),
        a.kb.display(),
        s.demos,
        a.perception,
        secs
    );
    println!(
        "| segmentation acc | pseudo-label acc | perception acc (same atoms) | labels | fit cost p50 / p90 / max | misfits |"
    );
    println!("|---:|---:|---:|---:|---:|---:|");
    let acc = |x: f64| {
        if s.graded() {
            format!("{x:.4}")
        } else {
            "—".to_string()
        }
    };
    println!(
        "| {} | {} | {} | {} | {:.3} / {:.3} / {:.3} | {} |",
        acc(s.segmentation_accuracy),
        acc(s.label_accuracy),
        acc(s.perception_accuracy),
        s.labels,
        s.cost_p50,
        s.cost_p90,
        s.cost_max,
        s.misfits
    );
    for r in results
        .iter()
        .filter(|r| r.outcome.is_err())
        .take(a.show_misfits)
    {
        if let Err(m) = &r.outcome {
            println!("misfit: demo {}: {m}", r.index);
        }
    }
    if !s.graded() {
        return Err(nothing_graded());
    }
    Ok(())
}

fn load_kb(path: &str) -> Result<abil::kb::KnowledgeBase> {
    match abil::catalogue::load_kb(Path::new(path)) {
        Ok(kb) => Ok(kb),
        Err(e) if Path::new(path).exists() => Err(e.into()),
        Err(_) => abil::catalogue::bundled(path).with_context(|| format!("no KB at {path}")),
    }
}

fn parse_method(s: &str) -> std::result::Result<abil::eval::table::Method, String> {
    abil::eval::table::Method::from_name(s)
        .ok_or_else(|| format!("unknown method `{s}` (bc, dt, abil-bc, abil-dt)"))
}

fn parse_noise(s: &str) -> std::result::Result<abil::eval::table::GroundingNoise, String> {
    use abil::eval::table::GroundingNoise;
    match s {
        "reading" => Ok(GroundingNoise::Reading),
        "code" => Ok(GroundingNoise::Code),
        _ => Err(format!("unknown grounding noise `{s}` (reading, code)")),
    }
}

fn parse_scope(s: &str) -> std::result::Result<abil::eval::table::NoiseScope, String> {
    use abil::eval::table::NoiseScope;
    match s {
        "learning" => Ok(NoiseScope::Learning),
        "acting" => Ok(NoiseScope::Acting),
        "both" => Ok(NoiseScope::Both),
        _ => Err(format!("unknown scope `{s}` (learning, acting, both)")),
    }
}

fn table(a: &TableArgs) -> Result<()> {
    use abil::eval::table::{Protocol, TableConfig, markdown, run};
    let zeroshot = match a.which.as_str() {
        "babyai" => false,
        "babyai-zeroshot" => true,
        other => bail!("unknown table `{other}` (available: babyai, babyai-zeroshot)"),
    };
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
        cfg.grounding_noise = n;
    }
    if let Some(n) = a.grounding_noise_in {
        cfg.grounding_noise_in = n;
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
    let show = !a.quiet && std::io::stderr().is_terminal();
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
            let bar = if show {
                indicatif::ProgressBar::new((per_seed * cfg.seeds.len()) as u64)
            } else {
                indicatif::ProgressBar::hidden()
            };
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

fn gui(a: &GuiArgs) -> Result<()> {
    let mut opts = abil::app::Options::from_env();
    opts.kb = a.kb.clone();
    let tab = match a.tab.as_str() {
        "kb" => abil::app::Tab::Kb,
        "demos" => abil::app::Tab::Demos,
        "rollouts" => abil::app::Tab::Rollouts,
        "dashboard" => abil::app::Tab::Dashboard,
        t => anyhow::bail!("unknown tab `{t}` (kb, demos, rollouts or dashboard)"),
    };
    abil::app::run(opts, tab).map_err(anyhow::Error::msg)
}

fn bench_gui(steps: usize) -> Result<()> {
    let b = abil::app::bench_scrub(steps, 120).map_err(anyhow::Error::msg)?;
    let times = b.frame_ms;
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
    println!(
        "workbench inspector, a demo of {} states × {} atoms, scrubbing (headless: layout + tessellation, one frame per seek)",
        b.states, b.atoms
    );
    println!("| frames | mean ms | p50 ms | p95 ms | max ms | target |");
    println!("|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {:.2} | {:.2} | {:.2} | {:.2} | ≤ 16 |",
        times.len(),
        times.iter().sum::<f64>() / times.len().max(1) as f64,
        q(0.5),
        q(0.95),
        q(1.0)
    );
    Ok(())
}

fn dataset_kb(kb: &Option<String>, ds: &Dataset) -> Result<abil::kb::KnowledgeBase> {
    let path = match kb {
        Some(p) => p.clone(),
        None => abil::eval::task_kb_path(ds.header.task),
    };
    load_kb(&path)
}

fn record(cmd: RecordCommand) -> Result<()> {
    use abil::abduce::{Abductor, SyntheticPerception, inspect::inspect};
    use abil::babyai::trajectory::BabyAiTrajectory;
    let out = |o: &Option<PathBuf>, default: String| {
        o.clone()
            .unwrap_or_else(|| PathBuf::from("recordings").join(default))
    };
    let (path, rec) = match cmd {
        RecordCommand::Demo { src, demo: i } => {
            let ds = Dataset::load(&src.demos)?;
            let kb = dataset_kb(&src.kb, &ds)?;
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
                    ds.header.task.name(),
                    ds.header.variant.name()
                ),
            );
            let rec = abil::record::to_file("abil-demo", &path)?;
            let traj = BabyAiTrajectory::new(demo);
            let perc = SyntheticPerception {
                kind: src.perception,
                traj: &traj,
                seed: demo.seed,
            };
            let ins = inspect(
                &mut Abductor::new(&kb).map_err(anyhow::Error::msg)?,
                &traj,
                &perc,
            );
            abil::record::demo(&rec, demo, Some(&kb), Some(&ins))?;
            (path, rec)
        }
        RecordCommand::Abduction { src, count } => {
            let ds = Dataset::load(&src.demos)?;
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
            let mut ab = Abductor::new(&kb).map_err(anyhow::Error::msg)?;
            for (i, demo) in ds.demos.iter().take(count).enumerate() {
                rec.set_time_sequence("episode", i as i64);
                let traj = BabyAiTrajectory::new(demo);
                let perc = SyntheticPerception {
                    kind: src.perception,
                    traj: &traj,
                    seed: demo.seed,
                };
                let ins = inspect(&mut ab, &traj, &perc);
                abil::record::demo(&rec, demo, Some(&kb), Some(&ins))?;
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
            output,
        } => {
            use abil::policy::{ExpertPolicy, Policy};
            let path = out(
                &output,
                format!(
                    "rollout-{agent}-{}-{}-s{seed}.rrd",
                    task.name(),
                    variant.name()
                ),
            );
            let kb = load_kb(&abil::eval::task_kb_path(task))?;
            let method = match agent.as_str() {
                "expert" => None,
                "abil" => Some(abil::policy::Method::AbilBc),
                other => Some(abil::policy::Method::from_name(other).with_context(|| {
                    format!("unknown agent `{other}` (expert, abil, abil-dt, bc or dt)")
                })?),
            };
            let trained = match method {
                None => None,
                Some(m) => {
                    let dir = checkpoint
                        .as_ref()
                        .with_context(|| format!("--checkpoint DIR is needed for {}", m.name()))?;
                    Some(abil::learn::checkpoint::load(dir, &kb)?)
                }
            };
            let rec = abil::record::to_file("abil-rollout", &path)?;
            let mut successes = 0;
            for i in 0..episodes {
                let ep = abil::eval::episode(task, variant, seed, i);
                let mut policy: Box<dyn Policy + '_> = match (&trained, method) {
                    (Some(t), Some(m)) => {
                        abil::policy::from_checkpoint(t, m, &kb).map_err(|e| {
                            anyhow::anyhow!(
                                "{}: {e}",
                                checkpoint.as_deref().unwrap_or(Path::new("")).display()
                            )
                        })?
                    }
                    _ => Box::new(ExpertPolicy::new(task, &ep)),
                };
                let r = abil::eval::rollout(policy.as_mut(), &ep);
                successes += r.success as usize;
                rec.set_time_sequence("episode", i as i64);
                abil::record::rollout(&rec, &r)?;
            }
            eprintln!("{agent}: {successes}/{episodes} episodes succeeded");
            (path, rec)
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
