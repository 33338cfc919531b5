//! `abil kb`: validate knowledge bases, print one, or export it as Graphviz DOT.

use super::write_output;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum KbCommand {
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

pub fn run(cmd: KbCommand) -> Result<()> {
    match cmd {
        KbCommand::Check { files } => {
            let mut failed = 0;
            for f in &files {
                if f.extension().is_some_and(|e| e == "toml") {
                    match check_manifest(f) {
                        Ok(line) => println!("{}: ok ({line})", f.display()),
                        Err(e) => {
                            failed += 1;
                            eprintln!("{e:#}");
                        }
                    }
                    continue;
                }
                match abil::catalogue::load_kb(f) {
                    Ok(kb) => println!(
                        "{}: ok ({} nodes, {} edges, plan: {})",
                        f.display(),
                        kb.nodes.len(),
                        kb.edges.len(),
                        kb.plan(kb.start_index(), 0)
                            .map_or("none".into(), |p| p.operators(&kb).join(" → "))
                    ),
                    Err(e) => {
                        failed += 1;
                        eprintln!("{e}");
                    }
                }
            }
            if failed > 0 {
                bail!(
                    "{failed} of {} KB and manifest files have errors",
                    files.len()
                );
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
                    let rebind = if e.rebind.is_empty() {
                        String::new()
                    } else {
                        let vars: Vec<&str> = e.rebind.iter().map(|(v, _)| v.as_str()).collect();
                        format!(" rebind {}", vars.join(", "))
                    };
                    s += &format!(
                        "  edge {} -> {}: {} {how}{rebind}\n",
                        e.from.0,
                        e.to.0,
                        e.label()
                    );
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

/// A manifest file: it parses, and every KB it names loads.
fn check_manifest(f: &std::path::Path) -> Result<String> {
    let text = std::fs::read_to_string(f).with_context(|| format!("{}", f.display()))?;
    let m = abil::domain::manifest::Manifest::parse(&text, &f.display().to_string())?;
    let mut kbs: Vec<String> = m.tasks.iter().map(|t| t.kb.clone()).collect();
    for x in &m.experiments {
        for job in m.jobs(x, &[]).map_err(anyhow::Error::msg)? {
            kbs.extend(job.evals.into_iter().map(|e| e.kb));
        }
    }
    kbs.sort();
    kbs.dedup();
    for kb in kbs {
        abil::catalogue::load_kb(std::path::Path::new(&kb))
            .with_context(|| format!("{}: a KB it names", m.file))?;
    }
    Ok(format!(
        "{} tasks, {} experiments",
        m.tasks.len(),
        m.experiments.len()
    ))
}
