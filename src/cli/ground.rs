//! `abil ground`: train a perception from a dataset's demos by abduction alone and print its
//! grounding accuracy per predicate on held-out demos: from each object's crop where the domain's
//! learners see one (the tabletop), else from its parts' codes.

use super::{progress_bar, show_progress};
use abil::demos::Dataset;
use abil::domain::Domain;
use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct GroundArgs {
    /// The training demos (a dataset file; no labels are read from it).
    #[arg(long)]
    demos: PathBuf,
    /// Held-out demos of the same task to grade on (another seed: `abil demos --seed 99`).
    #[arg(long)]
    held_out: PathBuf,
    /// The KB (a file, or a bundled path); default: the one the domain's manifest gives the task.
    #[arg(long)]
    kb: Option<String>,
    /// Perceive–abduce–update rounds.
    #[arg(long, default_value_t = 3)]
    rounds: usize,
    /// Optimiser steps per round.
    #[arg(long, default_value_t = 200)]
    steps: usize,
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: &GroundArgs) -> Result<()> {
    // A dataset names its domain in its header.
    match Dataset::<abil::envs::tabletop::Tabletop>::load(&a.demos) {
        Ok(ds) => run_in(a, &ds),
        Err(e) => match Dataset::<abil::envs::minibehavior::MiniBehavior>::load(&a.demos) {
            Ok(ds) => run_in(a, &ds),
            Err(_) => match Dataset::<abil::babyai::BabyAi>::load(&a.demos) {
                Ok(ds) => run_in(a, &ds),
                Err(_) => Err(e.into()),
            },
        },
    }
}

fn run_in<D: Domain>(a: &GroundArgs, ds: &Dataset<D>) -> Result<()> {
    let held = Dataset::<D>::load(&a.held_out)?;
    if held.header.task != ds.header.task {
        bail!(
            "{} holds {} demos, {} holds {}: grade on the same task",
            a.held_out.display(),
            D::task_name(held.header.task),
            a.demos.display(),
            D::task_name(ds.header.task)
        );
    }
    let kb_path = match &a.kb {
        Some(p) => p.clone(),
        None => abil::catalogue::task(D::NAME, D::task_name(ds.header.task))?.kb,
    };
    let kb = super::load_kb(&kb_path)?;
    if kb.domain != D::NAME {
        bail!(
            "{kb_path} is a `{}` KB, but {} holds `{}` demos",
            kb.domain,
            a.demos.display(),
            D::NAME
        );
    }
    let bar = progress_bar(show_progress(a.quiet), a.rounds as u64);
    let t0 = Instant::now();
    let crops = abil::learn::crops::CropConfig {
        rounds: a.rounds,
        steps_per_round: a.steps,
        ..Default::default()
    };
    let (what, g) = match abil::learn::crops::train(&kb, ds, &crops, &bar)? {
        Some((p, _)) => (
            "a CNN on each object's crop",
            abil::learn::crops::grounding(&p, &kb, &held),
        ),
        None => {
            let cfg = abil::learn::perception::PerceptionConfig {
                rounds: a.rounds,
                steps_per_round: a.steps,
                ..Default::default()
            };
            let (_, tables, _) = abil::learn::perception::train(&kb, ds, &cfg, &bar)?;
            (
                "embeddings of each object's parts",
                abil::learn::perception::grounding(&tables, &kb, &held),
            )
        }
    };
    bar.finish_and_clear();
    println!(
        "perception from {what}, trained by abduction with {kb_path} on {} demos ({} rounds), graded on {} held-out demos, {:.1} s",
        ds.demos.len(),
        a.rounds,
        held.demos.len(),
        t0.elapsed().as_secs_f64()
    );
    println!("| predicate | grounding accuracy |");
    println!("|---|---:|");
    for (p, acc) in &g.per_predicate {
        println!("| {p} | {acc:.3} |");
    }
    println!("| all ({} readings) | {:.3} |", g.checked, g.accuracy);
    Ok(())
}
