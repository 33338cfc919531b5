//! `abil bench`: the throughput table; `--gui`: the workbench's frame times while scrubbing;
//! `--policies DIR`: time per evaluation episode of every checkpointed agent; `--train`: training
//! throughput of every network kind, burn's autodiff against the fused passes.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchArgs {
    /// Seconds spent on each measurement.
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Only these domains' rows (babyai, minibehavior, tabletop; repeat the flag); all by
    /// default.
    #[arg(long, value_parser = ["babyai", "minibehavior", "tabletop"])]
    domain: Vec<String>,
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
    /// With --policies: ABIL agents act on a belief over the KB's state (`--acting filter`), with
    /// the errors --reading-error and --persistent-error give, or else those the checkpoint's run
    /// estimated. Without --filter or --greedy each agent acts as the run that wrote its
    /// checkpoint had it act.
    #[arg(long, conflicts_with = "greedy")]
    filter: bool,
    /// With --policies: ABIL agents act greedily (`--acting greedy`, the paper's get_op).
    #[arg(long)]
    greedy: bool,
    /// With --filter: the probability that one reading is wrong, as the belief assumes it
    /// (`abil table --acting filter` prints the one it estimated); default: the checkpoint's,
    /// else one in a thousand.
    #[arg(long, value_name = "P", requires = "filter", value_parser = super::parse_probability)]
    reading_error: Option<f32>,
    /// With --filter: the probability that a reading is wrong in every state (errors that stay
    /// put), as the table prints it; default: the checkpoint's, else 0.
    #[arg(long, value_name = "P", requires = "filter", value_parser = super::parse_probability)]
    persistent_error: Option<f32>,
    /// With --policies: the perception's accuracy forced to A at acting time, as `abil table
    /// --grounding-acc A` forces it (the same draws for the same seed): Table 5's rows on their
    /// checkpoints.
    #[arg(long, value_name = "A", value_parser = super::parse_accuracy, requires = "policies")]
    grounding_acc: Option<f64>,
    /// How --grounding-acc makes the perception wrong: `reading` (each atom in each state, the
    /// default) or `code` (each object code's entry, then wrong in every state).
    #[arg(long, value_parser = super::Choice::<super::table::GroundingNoise>::new("grounding noise"), requires = "grounding_acc")]
    grounding_noise: Option<super::table::GroundingNoise>,
    /// With --policies: time each agent with its networks on burn's layers too (acting before the
    /// fused forward pass), beside the fused ones.
    #[arg(long)]
    burn: bool,
    /// Measure training instead: examples per second, ms per step and the FLOP rate of every
    /// network kind, burn's autodiff against the fused passes, side by side.
    #[arg(long)]
    train: bool,
    /// Optimiser steps per network and trainer for --train.
    #[arg(long, default_value_t = 150)]
    train_steps: usize,
    /// Demos of the dataset --train fits on.
    #[arg(long, default_value_t = 1000)]
    train_demos: usize,
    /// Batch size for --train (the protocol's is 32).
    #[arg(long, default_value_t = 32)]
    train_batch: usize,
}

pub fn run(args: &BenchArgs) -> Result<()> {
    if args.gui {
        return gui(args.steps);
    }
    if args.train {
        return abil::bench::train(args.train_steps, args.train_demos, args.train_batch)
            .map(|r| print!("{}", r.to_markdown()))
            .map_err(anyhow::Error::msg);
    }
    if let Some(dir) = &args.policies {
        let opts = abil::bench::PolicyBench {
            episodes: args.episodes,
            acting: abil::policy::ActAs::of_flags(
                args.greedy,
                args.filter,
                args.reading_error,
                args.persistent_error,
            ),
            burn: args.burn,
            grounding: args.grounding_acc.map(|a| {
                let noise = args
                    .grounding_noise
                    .unwrap_or(super::table::GroundingNoise::Reading);
                (a, noise.into())
            }),
        };
        return abil::bench::policies(dir, &opts)
            .map(|r| print!("{}", r.to_markdown()))
            .map_err(anyhow::Error::msg);
    }
    let report = abil::bench::run(args.seconds, &args.domain);
    print!("{}", report.to_markdown());
    Ok(())
}

fn gui(steps: usize) -> Result<()> {
    let mut rows = Vec::new();
    for (training, what) in [(false, "idle"), (true, "training in the background")] {
        let b = abil::app::bench_scrub(steps, 120, training).map_err(anyhow::Error::msg)?;
        if rows.is_empty() {
            println!(
                "workbench inspector, a demo of {} states × {} atoms, scrubbing (headless: layout + tessellation, one frame per seek)",
                b.states, b.atoms
            );
        }
        rows.push((what, b.frame_ms));
    }
    println!("| while | frames | mean ms | p50 ms | p95 ms | max ms | target |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (what, times) in rows {
        let mut sorted = times.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
        println!(
            "| {what} | {} | {:.2} | {:.2} | {:.2} | {:.2} | p95 ≤ 16 |",
            times.len(),
            times.iter().sum::<f64>() / times.len().max(1) as f64,
            q(0.5),
            q(0.95),
            q(1.0)
        );
    }
    Ok(())
}
