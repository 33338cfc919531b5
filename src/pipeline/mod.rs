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
        md += &self.matmul_line();
        md
    }

    /// The matrix products the fits ran on, where the reports say: weights come back bit for bit
    /// only on the same ([`crate::nn::fused::matmul`]).
    fn matmul_line(&self) -> String {
        let kinds = matmul_kinds(
            self.runs
                .iter()
                .flat_map(|r| &r.reports)
                .map(|r| r.matmul.as_str()),
        );
        if kinds.is_empty() {
            return String::new();
        }
        format!(
            "\nMatrix products: {} (`avx512` and `gemm` round differently: the weights come back \
             bit for bit only on the same; `ABIL_KERNEL=gemm` forces gemm).\n",
            kinds.join(", ")
        )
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
    /// Documents of one experiment run in several processes (a task, a seed or some of the
    /// methods each) as one. First, reports of the same tasks, seeds and budgets with disjoint
    /// methods are joined into one with all their methods ([`TableDoc::join`]); then the reports
    /// of each budget and training task are pooled over their seeds (each cell's mean and spread
    /// recomputed from the pooled per-seed rates), in the order of `order` (training task names;
    /// others after them). Pooled runs must share methods, episodes and the forced grounding.
    pub fn merge(docs: Vec<TableDoc>, order: &[String]) -> Result<TableDoc, PipelineError> {
        // Every report's methods in one order (its weights with them), so that reports with the
        // same methods pool whatever order each was run or joined in.
        let mut docs = docs;
        for d in &mut docs {
            d.canonical()?;
        }
        let mut joined: Vec<TableDoc> = Vec::new();
        for doc in docs {
            let budgets = |x: &TableDoc| {
                x.runs
                    .iter()
                    .map(|r| {
                        let mut tasks: Vec<&str> =
                            r.reports.iter().map(|t| t.task.as_str()).collect();
                        tasks.sort_unstable();
                        (r.demos, tasks.join(","))
                    })
                    .collect::<Vec<_>>()
            };
            let same_run = |d: &TableDoc| {
                d.config.seeds == doc.config.seeds
                    && budgets(d) == budgets(&doc)
                    && !d
                        .config
                        .methods
                        .iter()
                        .any(|m| doc.config.methods.contains(m))
            };
            match joined.iter_mut().find(|d| same_run(d)) {
                Some(into) => into.join(doc)?,
                None => joined.push(doc),
            }
        }
        let mut it = joined.into_iter();
        let mut out = it
            .next()
            .ok_or_else(|| PipelineError::Config("nothing to merge".into()))?;
        for doc in it {
            let (a, b) = (&out.config, &doc.config);
            if a.methods != b.methods {
                let names = |c: &TableConfig| {
                    c.methods
                        .iter()
                        .map(|m| m.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                return Err(PipelineError::Config(format!(
                    "the reports differ in methods ({} against {}): one run's reports are joined \
                     only where their methods do not overlap (FILE:METHODS takes some of a \
                     report's), and seeds are pooled only with the same methods",
                    names(a),
                    names(b)
                )));
            }
            if a.episodes != b.episodes || a.forced_grounding != b.forced_grounding {
                return Err(PipelineError::Config(
                    "the reports differ in episodes or forced grounding".into(),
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

impl TableDoc {
    /// `other`'s methods added to this document's: the two are one run (the same tasks, seeds,
    /// budgets, episodes, grounding and acting, and the same perception, checked by its weights'
    /// fingerprint) whose methods were trained in two processes. Each training setting that only
    /// some heads use (the BC heads' epochs; the DT heads' epochs, dropout and warm-up) is taken
    /// from the document that trained those heads; the shared ones must agree.
    pub fn join(&mut self, other: TableDoc) -> Result<(), PipelineError> {
        use crate::policy::Method;
        let bad = |what: &str| {
            Err(PipelineError::Config(format!(
                "the reports to join differ in {what}: they are not one run's methods"
            )))
        };
        let (a, b) = (&self.config, &other.config);
        if a.episodes != b.episodes
            || a.forced_grounding != b.forced_grounding
            || a.grounding_noise != b.grounding_noise
            || a.grounding_noise_in != b.grounding_noise_in
            || a.avoid_repeats != b.avoid_repeats
            || a.acting != b.acting
        {
            return bad("episodes, forced grounding or acting");
        }
        if serde_json::to_string(&a.perception).ok() != serde_json::to_string(&b.perception).ok() {
            return bad("the perception's settings");
        }
        let (x, y) = (&a.behaviour, &b.behaviour);
        if x.batch != y.batch || x.lr != y.lr || x.seed != y.seed || x.trainer != y.trainer {
            return bad("batch, learning rate, seed or trainer");
        }
        let uses = |c: &TableConfig, f: &dyn Fn(Method) -> bool| c.methods.iter().any(|&m| f(m));
        let bc = |m: Method| m.head() == Method::Bc.head();
        let dt = |m: Method| m == Method::Dt;
        let abil_dt = |m: Method| m == Method::AbilDt;
        let any_dt = |m: Method| m.head() == Method::Dt.head();
        let mut beh = x.clone();
        if uses(b, &bc) {
            if uses(a, &bc) && x.epochs != y.epochs {
                return bad("the BC heads' epochs");
            }
            beh.epochs = y.epochs;
        }
        if uses(b, &dt) {
            (beh.dt_epochs, beh.dt_dropout) = (y.dt_epochs, y.dt_dropout);
        }
        if uses(b, &abil_dt) {
            (beh.abil_dt_epochs, beh.abil_dt_dropout) = (y.abil_dt_epochs, y.abil_dt_dropout);
        }
        if uses(b, &any_dt) {
            if uses(a, &any_dt) && x.dt_warmup != y.dt_warmup {
                return bad("the DT heads' warm-up");
            }
            beh.dt_warmup = y.dt_warmup;
        }
        if a.acting == crate::policy::Acting::Filter {
            // Acting on the belief, ABIL's fallback is the same run's baseline of its head.
            for c in [a, b] {
                let alone = c.methods.iter().any(|&m| {
                    m.is_abil()
                        && !c
                            .methods
                            .iter()
                            .any(|&x| !x.is_abil() && x.head() == m.head())
                });
                if alone {
                    return bad(
                        "an ABIL head acting on the belief without its baseline (its fallback)",
                    );
                }
            }
        }
        let nets = self.perception_nets();
        self.config.behaviour = beh;
        self.config
            .methods
            .extend(other.config.methods.iter().copied());
        for run in other.runs {
            let Some(into) = self.runs.iter_mut().find(|r| r.demos == run.demos) else {
                return bad("budgets");
            };
            for r in run.reports {
                let Some(x) = into.reports.iter_mut().find(|x| x.task == r.task) else {
                    return bad("tasks");
                };
                let perception = |w: &[Vec<u64>]| {
                    w.iter()
                        .map(|s| s.iter().take(nets).copied().collect::<Vec<_>>())
                        .collect::<Vec<_>>()
                };
                if perception(&x.weights) != perception(&r.weights) || x.grounding != r.grounding {
                    return bad(&format!("the perception trained on `{}`", r.task));
                }
                x.cells.extend(r.cells);
                for (into, w) in x.weights.iter_mut().zip(r.weights) {
                    into.extend(w.into_iter().skip(nets));
                }
                x.fits
                    .extend(r.fits.into_iter().filter(|f| f.fit != "perception"));
                x.fits
                    .sort_by(|a, b| (a.seed, &a.fit).cmp(&(b.seed, &b.fit)));
                x.train_seconds += r.train_seconds;
                x.phase_seconds.behaviour += r.phase_seconds.behaviour;
                x.phase_seconds.evaluation += r.phase_seconds.evaluation;
            }
        }
        self.canonical()
    }

    /// Fingerprints at the head of each seed's weights that are the perception's (its network,
    /// and the crop CNN where it reads crops).
    fn perception_nets(&self) -> usize {
        1 + usize::from(self.config.perception.crops)
    }

    /// Only `keep`'s methods left: the others' cells, loss curves and network fingerprints
    /// dropped (`--merge FILE:METHODS`).
    pub fn retain_methods(&mut self, keep: &[crate::policy::Method]) -> Result<(), PipelineError> {
        let missing: Vec<&str> = keep
            .iter()
            .filter(|m| !self.config.methods.contains(m))
            .map(|m| m.name())
            .collect();
        if !missing.is_empty() {
            return Err(PipelineError::Config(format!(
                "the report has no {} (it has {})",
                missing.join(", "),
                self.config
                    .methods
                    .iter()
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let order: Vec<_> = self
            .config
            .methods
            .iter()
            .copied()
            .filter(|m| keep.contains(m))
            .collect();
        self.reorder(&order)
    }

    /// The methods in the order of [`crate::policy::Method::ALL`], each seed's network
    /// fingerprints with them (reports are written in the order `--methods` gave).
    pub fn canonical(&mut self) -> Result<(), PipelineError> {
        let order: Vec<_> = crate::policy::Method::ALL
            .into_iter()
            .filter(|m| self.config.methods.contains(m))
            .collect();
        if order == self.config.methods {
            return Ok(());
        }
        self.reorder(&order)
    }

    /// The methods `order` (a subset of this report's, in any order): cells and loss curves of
    /// the others dropped, each seed's network fingerprints taken method by method in `order`.
    fn reorder(&mut self, order: &[crate::policy::Method]) -> Result<(), PipelineError> {
        let nets = self.perception_nets();
        let methods = self.config.methods.clone();
        for run in &mut self.runs {
            for r in &mut run.reports {
                for (k, &seed) in self.config.seeds.iter().enumerate() {
                    let Some(w) = r.weights.get(k) else { continue };
                    let (head, parts) = split_weights(&methods, nets, r, seed, w)?;
                    let mut kept = head;
                    for m in order {
                        let i = methods.iter().position(|x| x == m).unwrap_or(usize::MAX);
                        kept.extend(parts.get(i).into_iter().flatten());
                    }
                    r.weights[k] = kept;
                }
                r.cells.retain(|c| order.contains(&c.method));
                r.fits
                    .retain(|f| f.fit == "perception" || order.iter().any(|&m| fit_of(&f.fit, m)));
            }
        }
        self.config.methods = order.to_vec();
        Ok(())
    }
}

/// Whether the loss curve `fit` is one of `m`'s networks (`BC`, or `ABIL-BC goto`).
fn fit_of(fit: &str, m: crate::policy::Method) -> bool {
    if m.is_abil() {
        fit.strip_prefix(m.name())
            .is_some_and(|r| r.starts_with(' '))
    } else {
        fit == m.name()
    }
}

/// One seed's network fingerprints `w` of report `r` told apart: the perception's (`nets` of
/// them), then each of `methods`' in that order, counted from their loss curves (one per
/// network) and checked against the fingerprints.
fn split_weights(
    methods: &[crate::policy::Method],
    nets: usize,
    r: &TaskReport,
    seed: u64,
    w: &[u64],
) -> Result<(Vec<u64>, Vec<Vec<u64>>), PipelineError> {
    let counts: Vec<usize> = methods
        .iter()
        .map(|&m| {
            r.fits
                .iter()
                .filter(|f| f.seed == seed && fit_of(&f.fit, m))
                .count()
        })
        .collect();
    let total = nets + counts.iter().sum::<usize>();
    if total != w.len() {
        return Err(PipelineError::Config(format!(
            "`{}`, seed {seed}: {} network fingerprints for {total} loss curves; the weights \
             cannot be told apart by method",
            r.task,
            w.len()
        )));
    }
    let mut at = nets;
    let parts = counts
        .iter()
        .map(|&n| {
            at += n;
            w[at - n..at].to_vec()
        })
        .collect();
    Ok((w[..nets].to_vec(), parts))
}

/// The matrix products named by reports' `matmul` fields (each one, or several joined by `+`
/// where seeds were pooled), each once, sorted.
fn matmul_kinds<'a>(fields: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut kinds: Vec<&str> = fields
        .flat_map(|m| m.split('+'))
        .filter(|k| !k.is_empty())
        .collect();
    kinds.sort_unstable();
    kinds.dedup();
    kinds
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
    // Seeds fitted on different products: say both.
    into.matmul = matmul_kinds([into.matmul.as_str(), r.matmul.as_str()].into_iter()).join("+");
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
                    matmul: "gemm".into(),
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
        assert!(m.to_markdown().contains("Matrix products: gemm ("));
        // Seeds fitted on the two products: the pooled report says both.
        let mut fast = doc("fetch", 2, 0.0);
        fast.runs[0].reports[0].matmul = "avx512".into();
        let both = TableDoc::merge(vec![doc("fetch", 0, 0.5), fast], &order).unwrap();
        assert_eq!(both.runs[0].reports[0].matmul, "avx512+gemm");
        let mut other = doc("walk", 2, 0.1);
        other.config.episodes += 1;
        assert!(TableDoc::merge(vec![doc("walk", 0, 0.2), other], &order).is_err());
    }

    /// `doc`, trained with `methods` (one cell and one network fingerprint each after the
    /// perception's).
    fn doc_of(task: &str, seed: u64, methods: &[Method], warmup: usize) -> TableDoc {
        let mut d = doc(task, seed, 0.0);
        d.config.methods = methods.to_vec();
        d.config.behaviour.dt_warmup = warmup;
        let r = &mut d.runs[0].reports[0];
        let cell = r.cells[0].clone();
        r.cells = methods
            .iter()
            .map(|&m| Cell {
                method: m,
                ..cell.clone()
            })
            .collect();
        r.weights[0].extend(methods.iter().map(|&m| m as u64 + 100));
        r.fits = std::iter::once("perception")
            .map(String::from)
            .chain(methods.iter().map(|m| match m.is_abil() {
                true => format!("{} goto", m.name()),
                false => m.name().to_string(),
            }))
            .map(|fit| crate::eval::table::FitCurve {
                seed,
                fit,
                losses: vec![1.0],
            })
            .collect();
        d
    }

    #[test]
    fn reports_of_one_run_s_methods_are_joined_then_pooled() {
        let (bc, dt) = ([Method::Bc, Method::AbilBc], [Method::Dt, Method::AbilDt]);
        let order = ["walk".to_string()];
        let docs = vec![
            doc_of("walk", 0, &bc, 0),
            doc_of("walk", 1, &dt, 2000),
            doc_of("walk", 0, &dt, 2000),
            doc_of("walk", 1, &bc, 0),
        ];
        let m = TableDoc::merge(docs, &order).unwrap();
        assert_eq!(m.config.seeds, vec![0, 1]);
        assert_eq!(
            m.config.behaviour.dt_warmup, 2000,
            "from the reports with DT heads"
        );
        let walk = &m.runs[0].reports[0];
        assert_eq!(
            walk.cells.len(),
            4,
            "one cell per method, both seeds pooled in each"
        );
        assert!(walk.cells.iter().all(|c| c.per_seed.len() == 2));
        // The perception's fingerprint once, then each method's networks in `methods` order.
        let ids = |ms: &[Method]| ms.iter().map(|&m| m as u64 + 100).collect::<Vec<_>>();
        let seed0: Vec<u64> = std::iter::once(0).chain(ids(&Method::ALL)).collect();
        assert_eq!(walk.weights[0], seed0);
        assert_eq!(
            m.config.methods,
            Method::ALL,
            "one order, whatever the pieces'"
        );
        let perception = walk.fits.iter().filter(|f| f.fit == "perception").count();
        assert_eq!(perception, 2, "one perception curve per seed");
        // Not one run: another perception, or two warm-ups for DT heads.
        let mut other = doc_of("walk", 0, &dt, 2000);
        other.runs[0].reports[0].weights[0][0] = 7;
        let e = TableDoc::merge(vec![doc_of("walk", 0, &bc, 0), other], &order).unwrap_err();
        assert!(e.to_string().contains("perception"), "{e}");
        let two = vec![
            doc_of("walk", 0, &[Method::Dt], 2000),
            doc_of("walk", 0, &[Method::AbilDt], 0),
        ];
        let e = TableDoc::merge(two, &order).unwrap_err();
        assert!(e.to_string().contains("warm-up"), "{e}");
        // A report of all four keeps the BC heads only; then the DT heads join from another.
        let mut all = doc_of("walk", 0, &Method::ALL, 0);
        all.retain_methods(&bc).unwrap();
        assert_eq!(all.config.methods, bc);
        let walk = &all.runs[0].reports[0];
        assert_eq!(walk.weights[0], [vec![0], ids(&bc)].concat());
        assert!(walk.fits.iter().all(|f| f.fit != "DT"));
        let m = TableDoc::merge(vec![doc_of("walk", 0, &dt, 2000), all], &order).unwrap();
        assert_eq!(m.runs[0].reports[0].weights[0], seed0);
        // A report run with `--methods abil-bc,bc` pools with one run with `bc,abil-bc`.
        let mut rev = doc_of("walk", 0, &[Method::AbilBc, Method::Bc], 0);
        rev.canonical().unwrap();
        assert_eq!(rev.config.methods, bc);
        assert_eq!(
            rev.runs[0].reports[0].weights[0],
            [vec![0], ids(&bc)].concat()
        );
        let e = doc_of("walk", 0, &bc, 0).retain_methods(&dt).unwrap_err();
        assert!(e.to_string().contains("has no DT, ABIL-DT"), "{e}");
    }
}
