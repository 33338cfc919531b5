//! `abil`: the command line over the ABIL Workbench core. Every job is a subcommand (one module
//! each under `cli/`); with none, `abil` opens the workbench.

mod cli;

use clap::Parser;
use cli::{Cli, Command};

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::gui::run(&cli::gui::GuiArgs::default()),
        Some(Command::Gui(args)) => cli::gui::run(&args),
        Some(Command::Record(cmd)) => cli::record::run(cmd),
        Some(Command::Demos(args)) => cli::demos::run(&args),
        Some(Command::Env(cmd)) => cli::env::run(cmd),
        Some(Command::Kb(cmd)) => cli::kb::run(cmd),
        Some(Command::Abduce(args)) => cli::abduce::run(&args),
        Some(Command::Ground(args)) => cli::ground::run(&args),
        Some(Command::Table(args)) => cli::table::run(&args),
        Some(Command::Bench(args)) => cli::bench::run(&args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
