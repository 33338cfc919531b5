//! `abil env`: render a state, replay actions on a level, write a generated level.

use super::{parse_actions, write_output};
use abil::babyai::level::Level;
use abil::babyai::render::{TILE, render};
use abil::babyai::state::ObjectState;
use abil::babyai::{RuleSet, Task, Variant, World, tasks};
use abil::demos::Dataset;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum EnvCommand {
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
pub struct StateSource {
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

pub fn run(cmd: EnvCommand) -> Result<()> {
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
    let ds = <Dataset<abil::babyai::BabyAi>>::load(file)?;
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
