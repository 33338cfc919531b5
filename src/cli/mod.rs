//! The `abil` command line: the parser, one module per subcommand (its `clap` types and its `run`),
//! and the helpers they share. Thin: it parses, calls the library and prints.

pub mod abduce;
pub mod bench;
pub mod demos;
pub mod env;
pub mod ground;
pub mod gui;
pub mod kb;
pub mod record;
pub mod table;

use anyhow::{Context, Result};
use clap::builder::{PossibleValue, TypedValueParser};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::marker::PhantomData;
use std::path::Path;

#[derive(Parser)]
#[command(
    name = "abil",
    version,
    about = "ABIL Workbench: neuro-symbolic abductive imitation learning"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Generate expert demonstration datasets, or summarise one (`abil demos info FILE`).
    Demos(demos::DemosArgs),
    /// Environment tools: render a state, replay actions, write a level.
    #[command(subcommand)]
    Env(env::EnvCommand),
    /// Knowledge bases: validate, print, export.
    #[command(subcommand)]
    Kb(kb::KbCommand),
    /// Abduce pseudo-labels and segmentations for a dataset with a synthetic perception, graded
    /// against the env's ground truth.
    Abduce(abduce::AbduceArgs),
    /// Train a perception from a dataset's demos by abduction alone and print its grounding
    /// accuracy per predicate on held-out demos (a CNN on crops where the domain has them).
    Ground(ground::GroundArgs),
    /// Measure env steps/s, expert demos/s, dataset size and load time, abduction speed; prints a table.
    Bench(bench::BenchArgs),
    /// Reproduce a paper table end to end (demos, perception, behaviour, evaluation).
    Table(table::TableArgs),
    /// Open the workbench window (also what `abil` with no subcommand does).
    Gui(gui::GuiArgs),
    /// Write Rerun recordings (`.rrd`) of a demo, a dataset's abduction, or policy rollouts.
    #[command(subcommand)]
    Record(record::RecordCommand),
}

/// The value parser of a closed choice (a [`ValueEnum`]): `--help` lists the possible values, and a
/// bad one is named with them, `unknown WHAT `VALUE` (a, b, c)`. Honours `ignore_case` on the arg;
/// hidden values (aliases kept for compatibility) are accepted but not listed.
#[derive(Clone)]
pub struct Choice<E> {
    what: &'static str,
    _values: PhantomData<E>,
}

impl<E> Choice<E> {
    pub fn new(what: &'static str) -> Self {
        Choice {
            what,
            _values: PhantomData,
        }
    }
}

impl<E: ValueEnum + Clone + Send + Sync + 'static> TypedValueParser for Choice<E> {
    type Value = E;
    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> std::result::Result<E, clap::Error> {
        let what = self.what;
        let ignore_case = arg.is_some_and(|a| a.is_ignore_case_set());
        let parse = move |s: &str| {
            E::from_str(s, ignore_case).map_err(|_| {
                let names: Vec<String> = E::value_variants()
                    .iter()
                    .filter_map(E::to_possible_value)
                    .filter(|v| !v.is_hide_set())
                    .map(|v| v.get_name().to_string())
                    .collect();
                format!("unknown {what} `{s}` ({})", names.join(", "))
            })
        };
        parse.parse_ref(cmd, arg, value)
    }
    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            E::value_variants().iter().filter_map(E::to_possible_value),
        ))
    }
}

/// `--grounding-acc`'s parser: an accuracy, a number in [0, 1].
pub fn parse_accuracy(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(a) if (0.0..=1.0).contains(&a) => Ok(a),
        _ => Err(format!("`{s}` is not an accuracy (a number from 0 to 1)")),
    }
}

/// A probability flag's parser (`--reading-error`): a number in [0, 1].
pub fn parse_probability(s: &str) -> std::result::Result<f32, String> {
    match s.parse::<f32>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!("`{s}` is not a probability (a number from 0 to 1)")),
    }
}

/// Progress bars are drawn only on a terminal, and not with `--quiet`.
pub fn show_progress(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A bar of `len` steps where `show`, else a hidden one.
pub fn progress_bar(show: bool, len: u64) -> indicatif::ProgressBar {
    if show {
        indicatif::ProgressBar::new(len)
    } else {
        indicatif::ProgressBar::hidden()
    }
}

/// Writes `text` to `output`, or to standard output without one.
pub fn write_output(output: Option<&Path>, text: &str) -> Result<()> {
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

/// A KB file, or a bundled one by its path (`kbs/babyai/pickup.kb`) when no such file exists.
pub fn load_kb(path: &str) -> Result<abil::kb::KnowledgeBase> {
    abil::catalogue::kb_file_or_bundled(path).map_err(|e| {
        if Path::new(path).exists() {
            e.into()
        } else {
            anyhow::anyhow!("no KB at {path}")
        }
    })
}

/// Actions separated by commas or spaces: names or MiniGrid action ids 0–6.
pub fn parse_actions(s: &str) -> Result<Vec<abil::babyai::Action>> {
    use abil::babyai::Action;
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
