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
    /// The KB (a file, or a bundled path); default: the one the domain's manifest gives the
    /// dataset's task.
    #[arg(long)]
    kb: Option<String>,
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
    // A dataset names its domain in its header.
    match <Dataset<abil::babyai::BabyAi>>::load(&a.demos) {
        Ok(ds) => run_in(a, &ds),
        Err(e) => match <Dataset<abil::envs::minibehavior::MiniBehavior>>::load(&a.demos) {
            Ok(ds) => run_in(a, &ds),
            Err(_) => match <Dataset<abil::envs::tabletop::Tabletop>>::load(&a.demos) {
                Ok(ds) => run_in(a, &ds),
                Err(_) => Err(e.into()),
            },
        },
    }
}

fn run_in<D: abil::domain::Domain>(a: &AbduceArgs, ds: &Dataset<D>) -> Result<()> {
    let kb_path = match &a.kb {
        Some(p) => p.clone(),
        None => abil::catalogue::task(D::NAME, D::task_name(ds.header.task))?.kb,
    };
    let kb = &super::load_kb(&kb_path)?;
    if kb.domain != D::NAME {
        anyhow::bail!(
            "{kb_path} is a `{}` KB, but {} holds `{}` demos",
            kb.domain,
            a.demos.display(),
            D::NAME
        );
    }
    let bar = progress_bar(show_progress(a.quiet), ds.demos.len() as u64);
    let t0 = Instant::now();
    let results = abil::abduce::run::all(kb, ds, a.perception, &bar)?;
    let secs = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let s = abil::abduce::run::summarise(&results);
    let nothing_graded = || {
        anyhow::anyhow!(
            "nothing could be graded: {} of {} demos fit no path of {} (see the misfits), so there \
             is no segmentation or label to check",
            s.misfits,
            s.demos,
            kb_path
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
        kb_path,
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
