//! Experiments as data, end to end: a manifest's experiment (a table over tasks, or a transfer
//! study) run for each data budget, and the typed report written as Markdown, CSV and JSON from
//! one struct. `abil table <experiment>` is a thin layer over [`run`].

use crate::domain::Domain;
use crate::domain::manifest::{Experiment, Manifest};
use crate::eval::table::{Protocol, TableConfig, TaskReport};
use crate::kb::KnowledgeBase;
use serde::Serialize;

/// Why an experiment could not run.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("{0}")]
    Config(String),
    #[error("{0}")]
    Kb(String),
    /// The manifest names a task or variant the domain does not have.
    #[error("{task}: {message}")]
    Protocol { task: String, message: String },
    #[error("{task}: {error}")]
    Run {
        task: String,
        #[source]
        error: Box<crate::eval::table::TableError>,
    },
}

/// One data budget's reports.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct BudgetRun {
    pub demos: usize,
    pub reports: Vec<TaskReport>,
}

/// What `abil table` writes: the configuration and every budget's reports.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct TableDoc {
    pub config: TableConfig,
    pub runs: Vec<BudgetRun>,
}

impl TableConfig {
    /// Checks the ranges a user can get wrong on the command line.
    pub fn validate(&self) -> Result<(), PipelineError> {
        if let Some(acc) = self.forced_grounding
            && !(0.0..=1.0).contains(&acc)
        {
            return Err(PipelineError::Config(format!(
                "--grounding-acc {acc} is not within [0, 1]"
            )));
        }
        let w = self.perception.goal_weight;
        if !(w >= 0.0 && w.is_finite()) {
            return Err(PipelineError::Config(format!(
                "--goal-weight {w} must be a finite number ≥ 0"
            )));
        }
        if self.perception.crops && self.perception.whole_code {
            return Err(PipelineError::Config(
                "--perception crops reads images, not codes: it takes no --perception-code".into(),
            ));
        }
        if self.perception.crops
            && self.forced_grounding.is_some()
            && self.grounding_noise == crate::eval::table::GroundingNoise::Code
        {
            return Err(PipelineError::Config(
                "--grounding-noise code corrupts the code table's entries, which --perception \
                 crops does not read; use --grounding-noise reading"
                    .into(),
            ));
        }
        if self.seeds.is_empty() || self.methods.is_empty() {
            return Err(PipelineError::Config(
                "at least one seed and one method are needed".into(),
            ));
        }
        Ok(())
    }
}

/// Progress steps of one training run: one per perception round, per epoch of each network (ABIL
/// fits one module per learned operator name), per evaluation; times the seeds.
pub fn progress_steps(train_kb: &KnowledgeBase, evals: usize, cfg: &TableConfig) -> u64 {
    let mut ops: Vec<&str> = train_kb
        .edges
        .iter()
        .filter(|e| e.is_learned())
        .map(|e| e.op.as_str())
        .collect();
    ops.sort_unstable();
    ops.dedup();
    let per_seed = cfg.perception.rounds
        + crate::eval::table::crop_rounds(cfg)
        + cfg
            .methods
            .iter()
            .map(|m| {
                let nets = if m.is_abil() { ops.len() } else { 1 };
                nets * cfg.behaviour.epochs_of(m.head(), m.is_abil())
            })
            .sum::<usize>()
        + evals;
    (per_seed * cfg.seeds.len()) as u64
}

/// What [`run`] reports as it goes.
pub trait Observer {
    /// A progress bar for one training run of `steps` steps.
    fn bar(&mut self, steps: u64) -> indicatif::ProgressBar;
    /// One training run finished.
    fn done(&mut self, report: &TaskReport, demos: usize);
}

/// Runs experiment `x` of `m` (a manifest of domain `D`) for each budget (demos per task);
/// `cfg.tasks` keeps those of its tasks (empty: all). `load_kb` reads a KB by path (a file, or the
/// bundled one).
pub fn run<D: Domain>(
    m: &Manifest,
    x: &Experiment,
    cfg: &TableConfig,
    budgets: &[usize],
    load_kb: &dyn Fn(&str) -> Result<KnowledgeBase, String>,
    observer: &mut dyn Observer,
) -> Result<TableDoc, PipelineError> {
    cfg.validate()?;
    if m.domain != D::NAME {
        return Err(PipelineError::Config(format!(
            "{}: the manifest is for domain `{}`, not `{}`",
            m.file,
            m.domain,
            D::NAME
        )));
    }
    let jobs = m.jobs(x, &cfg.tasks).map_err(PipelineError::Config)?;
    let mut cfg = cfg.clone();
    let mut runs = Vec::new();
    for &budget in budgets {
        cfg.demos = budget;
        let mut reports = Vec::new();
        for job in &jobs {
            let kbs: Vec<KnowledgeBase> = std::iter::once(&job.train_kb)
                .chain(job.evals.iter().map(|e| &e.kb))
                .map(|p| load_kb(p))
                .collect::<Result<_, _>>()
                .map_err(PipelineError::Kb)?;
            let proto =
                Protocol::<D>::of_job(job, &kbs, cfg.forced_grounding).map_err(|message| {
                    PipelineError::Protocol {
                        task: job.train.clone(),
                        message,
                    }
                })?;
            let bar = observer.bar(progress_steps(&kbs[0], job.evals.len(), &cfg));
            let r = crate::eval::table::run(&proto, &cfg, &bar).map_err(|error| {
                PipelineError::Run {
                    task: job.train.clone(),
                    error: Box::new(error),
                }
            })?;
            bar.finish_and_clear();
            observer.done(&r, budget);
            reports.push(r);
        }
        runs.push(BudgetRun {
            demos: budget,
            reports,
        });
    }
    // The configuration as it ran last (`demos` the last budget).
    Ok(TableDoc { config: cfg, runs })
}

/// A value's JSON spelling (`pickup`, `basic`, `ABIL-BC`): what the CSV and the JSON share.
fn word(v: &impl Serialize) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => String::new(),
    }
}

impl TableDoc {
    /// Writes `table.md`, `table.csv` and `table.json` under `dir`, each atomically (what
    /// `abil table` and the workbench's Train section leave behind).
    pub fn write(&self, dir: &std::path::Path) -> Result<(), String> {
        let json = self.to_json().map_err(|e| e.to_string())?;
        for (name, text) in [
            ("table.md", self.to_markdown()),
            ("table.csv", self.to_csv()),
            ("table.json", json),
        ] {
            let p = dir.join(name);
            crate::fsio::write_atomic(&p, text.as_bytes())
                .map_err(|e| format!("{}: {e}", p.display()))?;
        }
        Ok(())
    }

    /// Every budget's table beside the paper's numbers (a heading per budget when there are
    /// several).
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        for run in &self.runs {
            if self.runs.len() > 1 {
                md += &format!("\n### {} demos\n\n", run.demos);
            }
            md += &crate::eval::table::markdown(&run.reports);
        }
        md += &self.episode_times();
        md
    }

    /// Mean time per evaluation episode of each method over every cell, one line.
    fn episode_times(&self) -> String {
        let mut parts = Vec::new();
        for m in crate::policy::Method::ALL {
            let secs: Vec<f64> = self
                .runs
                .iter()
                .flat_map(|r| &r.reports)
                .flat_map(|r| &r.cells)
                .filter(|c| c.method == m)
                .map(|c| c.seconds_per_episode)
                .collect();
            if !secs.is_empty() {
                let mean = secs.iter().sum::<f64>() / secs.len() as f64;
                parts.push(format!("{} {:.2} ms", m.name(), mean * 1e3));
            }
        }
        if parts.is_empty() {
            return String::new();
        }
        format!(
            "\nTime per evaluation episode, mean over the cells: {}.\n",
            parts.join(", ")
        )
    }

    /// One row per budget, training task, evaluated task, variant and method.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from(
            "demos,train_task,task,variant,method,mean,std,grounding,seconds_per_episode\n",
        );
        for run in &self.runs {
            for r in &run.reports {
                let g = r.grounding.iter().sum::<f64>() / r.grounding.len().max(1) as f64;
                for c in &r.cells {
                    csv += &format!(
                        "{},{},{},{},{},{:.4},{:.4},{g:.4},{:.6}\n",
                        run.demos,
                        word(&r.task),
                        word(&c.task),
                        word(&c.variant),
                        word(&c.method),
                        c.mean,
                        c.std,
                        c.seconds_per_episode
                    );
                }
            }
        }
        csv
    }

    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self)
    }
}

impl TableDoc {
    /// Documents of one experiment run in several processes (a task or a seed each) as one: the
    /// reports of each budget and training task pooled over their seeds (each cell's mean and
    /// spread recomputed from the pooled per-seed rates), in the order of `order` (training task
    /// names; others after them). The runs must share methods, episodes and the forced grounding.
    pub fn merge(docs: Vec<TableDoc>, order: &[String]) -> Result<TableDoc, PipelineError> {
        let mut it = docs.into_iter();
        let mut out = it
            .next()
            .ok_or_else(|| PipelineError::Config("nothing to merge".into()))?;
        for doc in it {
            let (a, b) = (&out.config, &doc.config);
            if a.methods != b.methods
                || a.episodes != b.episodes
                || a.forced_grounding != b.forced_grounding
            {
                return Err(PipelineError::Config(
                    "the reports differ in methods, episodes or forced grounding".into(),
                ));
            }
            for s in &doc.config.seeds {
                if !out.config.seeds.contains(s) {
                    out.config.seeds.push(*s);
                }
            }
            for t in &doc.config.tasks {
                if !out.config.tasks.contains(t) {
                    out.config.tasks.push(t.clone());
                }
            }
            for run in doc.runs {
                match out.runs.iter_mut().find(|r| r.demos == run.demos) {
                    None => out.runs.push(run),
                    Some(into) => {
                        for r in run.reports {
                            match into.reports.iter_mut().find(|x| x.task == r.task) {
                                None => into.reports.push(r),
                                Some(x) => pool(x, r),
                            }
                        }
                    }
                }
            }
        }
        out.config.seeds.sort_unstable();
        out.runs.sort_by_key(|r| r.demos);
        let rank = |t: &str| order.iter().position(|o| o == t).unwrap_or(order.len());
        for run in &mut out.runs {
            run.reports.sort_by_key(|r| rank(&r.task));
        }
        Ok(out)
    }
}

/// `r`'s seeds added to `into` (the same training task).
fn pool(into: &mut TaskReport, r: TaskReport) {
    for c in r.cells {
        match into
            .cells
            .iter_mut()
            .find(|x| x.task == c.task && x.variant == c.variant && x.method == c.method)
        {
            None => into.cells.push(c),
            Some(x) => {
                let (n, m) = (x.per_seed.len() as f64, c.per_seed.len() as f64);
                x.seconds_per_episode =
                    (x.seconds_per_episode * n + c.seconds_per_episode * m) / (n + m).max(1.0);
                x.per_seed.extend(c.per_seed);
                (x.mean, x.std) = crate::eval::mean_std(&x.per_seed);
            }
        }
    }
    into.grounding.extend(r.grounding);
    into.grounding_per_predicate
        .extend(r.grounding_per_predicate);
    into.weights.extend(r.weights);
    into.fits.extend(r.fits);
    into.reading_error.extend(r.reading_error);
    into.persistent_error.extend(r.persistent_error);
    into.fits
        .sort_by(|a, b| (a.seed, &a.fit).cmp(&(b.seed, &b.fit)));
    into.train_seconds += r.train_seconds;
    let (p, q) = (&mut into.phase_seconds, r.phase_seconds);
    p.demos += q.demos;
    p.perception += q.perception;
    p.segmentation += q.segmentation;
    p.behaviour += q.behaviour;
    p.evaluation += q.evaluation;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::table::{Cell, PhaseSeconds};
    use crate::policy::Method;

    fn doc(task: &str, seed: u64, rate: f64) -> TableDoc {
        let mut config = TableConfig::quick();
        config.seeds = vec![seed];
        let cell = Cell {
            task: task.into(),
            variant: "basic".into(),
            method: Method::AbilBc,
            mean: rate,
            std: 0.0,
            seconds_per_episode: 0.002,
            per_seed: vec![rate],
            paper: Some(0.9),
        };
        TableDoc {
            config,
            runs: vec![BudgetRun {
                demos: 500,
                reports: vec![TaskReport {
                    task: task.into(),
                    cells: vec![cell],
                    grounding: vec![1.0],
                    grounding_per_predicate: vec![Vec::new()],
                    weights: vec![vec![seed]],
                    train_seconds: 10.0,
                    phase_seconds: PhaseSeconds::default(),
                    fits: vec![crate::eval::table::FitCurve {
                        seed,
                        fit: "BC".into(),
                        losses: vec![1.0, 0.5],
                    }],
                    reading_error: Vec::new(),
                    persistent_error: Vec::new(),
                }],
            }],
        }
    }

    #[test]
    fn merged_reports_pool_each_tasks_seeds_in_the_experiments_order() {
        let order = ["walk".to_string(), "fetch".to_string()];
        let docs = vec![
            doc("fetch", 0, 0.5),
            doc("walk", 0, 0.2),
            doc("fetch", 1, 1.0),
        ];
        let m = TableDoc::merge(docs, &order).unwrap();
        assert_eq!(m.config.seeds, vec![0, 1]);
        let reports = &m.runs[0].reports;
        assert_eq!(reports[0].task, "walk");
        let fetch = &reports[1];
        assert_eq!(fetch.cells[0].per_seed, vec![0.5, 1.0]);
        assert!((fetch.cells[0].mean - 0.75).abs() < 1e-12);
        assert!((fetch.cells[0].std - 0.25).abs() < 1e-12);
        assert_eq!(fetch.weights.len(), 2);
        let seeds: Vec<u64> = fetch.fits.iter().map(|f| f.seed).collect();
        assert_eq!(seeds, vec![0, 1], "each seed's loss curves are kept");
        assert!((fetch.train_seconds - 20.0).abs() < 1e-12);
        // Round trip through the JSON `abil table` writes.
        let back: TableDoc = serde_json::from_str(&m.to_json().unwrap()).unwrap();
        assert_eq!(back.runs[0].reports[1].cells[0].per_seed, vec![0.5, 1.0]);
        assert!(m.to_markdown().contains("ABIL-BC 2.00 ms"));
        let mut other = doc("walk", 2, 0.1);
        other.config.episodes += 1;
        assert!(TableDoc::merge(vec![doc("walk", 0, 0.2), other], &order).is_err());
    }
}
