//! `abil abduce`: abduce pseudo-labels and segmentations for a dataset with a synthetic
//! perception, graded against the env's ground truth.

use super::{progress_bar, show_progress};
use abil::demos::Dataset;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct AbduceArgs {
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

pub fn run(a: &AbduceArgs) -> Result<()> {
    let kb = abil::catalogue::load_kb(&a.kb)?;
    // The KB names its domain; the dataset must be of it.
    match kb.domain.as_str() {
        "minibehavior" => run_in::<abil::envs::minibehavior::MiniBehavior>(a, &kb),
        _ => run_in::<abil::babyai::BabyAi>(a, &kb),
    }
}

fn run_in<D: abil::domain::Domain>(a: &AbduceArgs, kb: &abil::kb::KnowledgeBase) -> Result<()> {
    let ds = <Dataset<D>>::load(&a.demos)?;
    let bar = progress_bar(show_progress(a.quiet), ds.demos.len() as u64);
    let t0 = Instant::now();
    let results = abil::abduce::run::all(kb, &ds, a.perception, &bar)?;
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
