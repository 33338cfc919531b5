//! `abil gui` (and `abil` with no subcommand): open the workbench window.

use super::Choice;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Args, Default)]
pub struct GuiArgs {
    /// Open this KB file instead of the bundled Pickup KB.
    #[arg(long)]
    kb: Option<PathBuf>,
    /// The panel to show first: kb, demos, rollouts or dashboard.
    #[arg(long, default_value = "kb", value_parser = Choice::<Tab>::new("tab"))]
    tab: Tab,
    /// The folder the dashboard reads reports from (`table.csv` up to two levels down)
    /// [default: runs].
    #[arg(long)]
    runs: Option<PathBuf>,
    /// Start the dashboard's Train run (its defaults: BabyAI Pickup, ABIL-BC and BC, 100 demos,
    /// quick) as the window opens.
    #[arg(long)]
    train: bool,
    /// Compare the dashboard's report with this one (a `table.csv` under --runs, or its folder).
    #[arg(long)]
    compare: Option<PathBuf>,
    /// The rollout viewer's ABIL agents act on a belief over the KB's state (its lane shown).
    /// Without --filter or --greedy they act as the run that wrote the checkpoint had them act.
    #[arg(long, conflicts_with = "greedy")]
    filter: bool,
    /// The rollout viewer's ABIL agents act greedily (the paper's get_op).
    #[arg(long)]
    greedy: bool,
    /// A checkpoint folder for the rollout viewer (`<task>-seed<k>`, as `abil table
    /// --checkpoints` writes): its agent plays that task.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
}

/// `--tab`: the workbench's panels.
#[derive(Clone, Copy, Default, ValueEnum)]
enum Tab {
    #[default]
    Kb,
    Demos,
    Rollouts,
    Dashboard,
}

impl From<Tab> for abil::app::Tab {
    fn from(t: Tab) -> abil::app::Tab {
        match t {
            Tab::Kb => abil::app::Tab::Kb,
            Tab::Demos => abil::app::Tab::Demos,
            Tab::Rollouts => abil::app::Tab::Rollouts,
            Tab::Dashboard => abil::app::Tab::Dashboard,
        }
    }
}

pub fn run(a: &GuiArgs) -> Result<()> {
    let mut opts = abil::app::Options::from_env();
    opts.kb = a.kb.clone();
    if let Some(r) = &a.runs {
        opts.runs_dir = r.clone();
    }
    let launch = abil::app::Launch {
        train: a.train,
        compare: a.compare.clone(),
        acting: match (a.filter, a.greedy) {
            (true, _) => Some(abil::policy::Acting::Filter),
            (_, true) => Some(abil::policy::Acting::Greedy),
            _ => None,
        },
        checkpoint: a.checkpoint.clone(),
    };
    abil::app::run(opts, a.tab.into(), launch).map_err(anyhow::Error::msg)
}
