//! Tasks and experiments as data: one manifest per domain (`kbs/<domain>/manifest.toml`) names
//! its tasks (generator, KB file, variants, evaluation cap) and its experiments (a table over
//! tasks, or a transfer study: one training task and the tasks it is evaluated on). Generic: a
//! task is a name the domain's generator knows; nothing here names a domain.

use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

/// A manifest that could not be used: the file, the place (line:column) and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct ManifestError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// The paper's numbers for one row, in the method columns BC, DT, PDSketch, ABIL-BC, ABIL-DT
/// (`nan` where the paper reports none).
pub type PaperRow = [f64; 5];

/// The paper's row for a task's variant at a forced grounding accuracy (the imperfect-grounding
/// study).
#[derive(Clone, Debug, PartialEq)]
pub struct PaperAtAccuracy {
    pub accuracy: f64,
    pub variant: String,
    pub row: PaperRow,
}

/// One task of a domain.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskEntry {
    /// The domain's generator of that name.
    pub name: String,
    /// The KB file, as a path from the crate root (`kbs/<domain>/<file>`).
    pub kb: String,
    pub variants: Vec<String>,
    /// Variants only a transfer experiment trains or evaluates on (`zero_shot_variants`: a split
    /// of the task's colours), not evaluated with the task's own table.
    pub zero_shot_variants: Vec<String>,
    /// The evaluation episode's action limit.
    pub eval_cap: usize,
    /// The paper's numbers per variant (`paper = { basic = [...], gen = [...] }`).
    pub paper: Vec<(String, PaperRow)>,
    /// The paper's numbers at forced grounding accuracies (`[[task.paper_at_accuracy]]`).
    pub paper_at_accuracy: Vec<PaperAtAccuracy>,
}

/// One evaluation of a transfer study: a task's variant, run with a KB.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalEntry {
    pub task: String,
    pub variant: String,
    /// The KB the policy runs (the task's own unless the manifest says another).
    pub kb: String,
    pub eval_cap: usize,
    /// The paper's numbers for this evaluation (a transfer entry's `paper`, else the task's row
    /// for the variant).
    pub paper: Option<PaperRow>,
    /// The paper's numbers for it at forced grounding accuracies.
    pub paper_at_accuracy: Vec<(f64, PaperRow)>,
}

impl EvalEntry {
    /// The paper's row to compare with: at `accuracy` when the grounding is forced (none when the
    /// paper did not run that accuracy), else the plain row.
    pub fn paper_row(&self, accuracy: Option<f64>) -> Option<PaperRow> {
        match accuracy {
            None => self.paper,
            Some(a) => self
                .paper_at_accuracy
                .iter()
                .find(|(x, _)| (x - a).abs() < 1e-9)
                .map(|(_, r)| *r),
        }
    }
}

/// What an experiment trains and evaluates.
#[derive(Clone, Debug, PartialEq)]
pub enum Design {
    /// Each task trained on its own demos, evaluated on its own variants with its own KB.
    Each(Vec<String>),
    /// One training task (with its KB; its first variant unless `train_variant` names another),
    /// evaluated on other tasks or variants: zero-shot transfer.
    Transfer {
        train: String,
        train_variant: Option<String>,
        eval: Vec<EvalEntry>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    pub name: String,
    pub about: String,
    pub design: Design,
}

/// How the domain's policies act where it differs from the authors' protocol (`[acting]`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Acting {
    /// Every method's policy takes, in a state it has acted from before in the episode, its best
    /// action not yet taken there ([`crate::policy::Tried`]) instead of the argmax.
    #[serde(default)]
    pub avoid_repeats: bool,
}

/// The domain's training protocol where it differs from the defaults (the authors train
/// Mini-BEHAVIOR's networks for 50 epochs, BabyAI's for 80).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Training {
    /// Epochs of BC and ABIL-BC.
    pub epochs: Option<usize>,
    /// Epochs of the DT baseline.
    pub dt_epochs: Option<usize>,
    /// Epochs of ABIL-DT.
    pub abil_dt_epochs: Option<usize>,
    /// AdamW's learning rate, every method alike (the quick protocol too).
    pub lr: Option<f64>,
    /// Optimiser steps over which the DT heads' learning rate rises linearly from 0 (the DT
    /// baseline and ABIL-DT alike; the full protocol only; none when absent).
    pub dt_warmup: Option<usize>,
}

/// A domain's manifest.
#[derive(Clone, Debug, PartialEq)]
pub struct Manifest {
    /// Where it was read from (for messages).
    pub file: String,
    pub domain: String,
    /// The full protocol's training settings (`[training]`).
    pub training: Training,
    /// How policies act (`[acting]`), in the full protocol and the quick one alike.
    pub acting: Acting,
    pub tasks: Vec<TaskEntry>,
    pub experiments: Vec<Experiment>,
}

/// One training run of an experiment: a task with its KB, and what it is evaluated on.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub train: String,
    /// The variant the training demos come from (the task's first when `None`).
    pub train_variant: Option<String>,
    pub train_kb: String,
    pub evals: Vec<EvalEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    domain: String,
    #[serde(default)]
    training: Training,
    #[serde(default)]
    acting: Acting,
    #[serde(default, rename = "task")]
    tasks: Vec<RawTask>,
    #[serde(default, rename = "experiment")]
    experiments: Vec<RawExperiment>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTask {
    name: Spanned<String>,
    kb: String,
    variants: Vec<Spanned<String>>,
    #[serde(default)]
    zero_shot_variants: Vec<Spanned<String>>,
    eval_cap: Spanned<usize>,
    #[serde(default)]
    paper: std::collections::BTreeMap<String, Spanned<Vec<f64>>>,
    #[serde(default)]
    paper_at_accuracy: Vec<RawAtAccuracy>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAtAccuracy {
    accuracy: Spanned<f64>,
    paper: std::collections::BTreeMap<String, Spanned<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExperiment {
    name: Spanned<String>,
    #[serde(default)]
    about: String,
    tasks: Option<Vec<Spanned<String>>>,
    train: Option<Spanned<String>>,
    train_variant: Option<Spanned<String>>,
    eval: Option<Vec<RawEval>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEval {
    task: Spanned<String>,
    variant: Spanned<String>,
    kb: Option<String>,
    paper: Option<Spanned<Vec<f64>>>,
}

/// A row of the paper's numbers: five values in the method columns.
fn paper_row(r: &Spanned<Vec<f64>>) -> Result<PaperRow, String> {
    <PaperRow>::try_from(r.get_ref().as_slice()).map_err(|_| {
        format!(
            "paper numbers need 5 values (BC, DT, PDSketch, ABIL-BC, ABIL-DT; nan for none), not {}",
            r.get_ref().len()
        )
    })
}

/// 1-based line and column of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.chars().rev().take_while(|&c| c != '\n').count() + 1;
    (line, column)
}

impl Manifest {
    /// Parses and validates a manifest. `file` names it in errors and locates its KB files: they
    /// are relative to its folder.
    pub fn parse(text: &str, file: &str) -> Result<Manifest, ManifestError> {
        let err = |span: Range<usize>, message: String| {
            let (line, column) = line_col(text, span.start);
            ManifestError {
                file: file.to_string(),
                line,
                column,
                message,
            }
        };
        let raw: RawManifest = toml::from_str(text)
            .map_err(|e| err(e.span().unwrap_or(0..0), e.message().trim_end().to_string()))?;
        let dir = std::path::Path::new(file)
            .parent()
            .map(|p| p.to_string_lossy().replace('\\', "/"))
            .unwrap_or_default();
        let path = |kb: &str| {
            if dir.is_empty() {
                kb.to_string()
            } else {
                format!("{dir}/{kb}")
            }
        };
        let mut tasks: Vec<TaskEntry> = Vec::new();
        for t in &raw.tasks {
            if tasks.iter().any(|x| x.name == *t.name.get_ref()) {
                return Err(err(
                    t.name.span(),
                    format!("task `{}` is declared twice", t.name.get_ref()),
                ));
            }
            if *t.eval_cap.get_ref() == 0 {
                return Err(err(
                    t.eval_cap.span(),
                    "eval_cap must be at least 1".to_string(),
                ));
            }
            if t.variants.is_empty() {
                return Err(err(
                    t.name.span(),
                    format!("task `{}` has no variants", t.name.get_ref()),
                ));
            }
            let variants: Vec<String> = t.variants.iter().map(|v| v.get_ref().clone()).collect();
            let rows_of = |rows: &std::collections::BTreeMap<String, Spanned<Vec<f64>>>| {
                rows.iter()
                    .map(|(v, r)| {
                        if !variants.contains(v) {
                            return Err(err(
                                r.span(),
                                format!(
                                    "paper numbers for `{v}`, a variant task `{}` does not have \
                                     (it has: {})",
                                    t.name.get_ref(),
                                    variants.join(", ")
                                ),
                            ));
                        }
                        Ok((v.clone(), paper_row(r).map_err(|m| err(r.span(), m))?))
                    })
                    .collect::<Result<Vec<_>, _>>()
            };
            let paper = rows_of(&t.paper)?;
            let mut paper_at_accuracy = Vec::new();
            for a in &t.paper_at_accuracy {
                let acc = *a.accuracy.get_ref();
                if !(0.0..=1.0).contains(&acc) {
                    return Err(err(
                        a.accuracy.span(),
                        format!("accuracy {acc} is not within [0, 1]"),
                    ));
                }
                for (variant, row) in rows_of(&a.paper)? {
                    paper_at_accuracy.push(PaperAtAccuracy {
                        accuracy: acc,
                        variant,
                        row,
                    });
                }
            }
            tasks.push(TaskEntry {
                name: t.name.get_ref().clone(),
                kb: path(&t.kb),
                variants,
                zero_shot_variants: t
                    .zero_shot_variants
                    .iter()
                    .map(|v| v.get_ref().clone())
                    .collect(),
                eval_cap: *t.eval_cap.get_ref(),
                paper,
                paper_at_accuracy,
            });
        }
        let known = |name: &Spanned<String>| -> Result<&TaskEntry, ManifestError> {
            tasks
                .iter()
                .find(|t| t.name == *name.get_ref())
                .ok_or_else(|| {
                    let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
                    err(
                        name.span(),
                        format!(
                            "unknown task `{}` (this manifest's tasks: {})",
                            name.get_ref(),
                            names.join(", ")
                        ),
                    )
                })
        };
        let mut experiments: Vec<Experiment> = Vec::new();
        for x in &raw.experiments {
            let name = x.name.get_ref().clone();
            if experiments.iter().any(|e| e.name == name) {
                return Err(err(
                    x.name.span(),
                    format!("experiment `{name}` is declared twice"),
                ));
            }
            let design = match (&x.tasks, &x.train, &x.eval) {
                (Some(ts), None, None) => {
                    for t in ts {
                        known(t)?;
                    }
                    Design::Each(ts.iter().map(|t| t.get_ref().clone()).collect())
                }
                (None, Some(train), Some(evals)) => {
                    let trained = known(train)?;
                    // A transfer study may use the task's zero-shot variants too.
                    let has = |task: &TaskEntry, v: &Spanned<String>| {
                        if task.variants.contains(v.get_ref())
                            || task.zero_shot_variants.contains(v.get_ref())
                        {
                            return Ok(());
                        }
                        let all: Vec<&str> = task
                            .variants
                            .iter()
                            .chain(&task.zero_shot_variants)
                            .map(String::as_str)
                            .collect();
                        Err(err(
                            v.span(),
                            format!(
                                "task `{}` has no variant `{}` (it has: {})",
                                task.name,
                                v.get_ref(),
                                all.join(", ")
                            ),
                        ))
                    };
                    if let Some(v) = &x.train_variant {
                        has(trained, v)?;
                    }
                    let mut out = Vec::new();
                    for e in evals {
                        let task = known(&e.task)?;
                        has(task, &e.variant)?;
                        let paper = match &e.paper {
                            Some(r) => Some(paper_row(r).map_err(|m| err(r.span(), m))?),
                            None => None,
                        };
                        out.push(EvalEntry {
                            task: task.name.clone(),
                            variant: e.variant.get_ref().clone(),
                            kb: e.kb.as_deref().map_or_else(|| task.kb.clone(), path),
                            eval_cap: task.eval_cap,
                            paper,
                            paper_at_accuracy: Vec::new(),
                        });
                    }
                    Design::Transfer {
                        train: train.get_ref().clone(),
                        train_variant: x.train_variant.as_ref().map(|v| v.get_ref().clone()),
                        eval: out,
                    }
                }
                _ => {
                    return Err(err(
                        x.name.span(),
                        format!(
                            "experiment `{name}` needs either `tasks = [...]` or both `train` and \
                             `eval = [...]`"
                        ),
                    ));
                }
            };
            experiments.push(Experiment {
                name,
                about: x.about.clone(),
                design,
            });
        }
        if let Some(lr) = raw.training.lr
            && !(lr.is_finite() && lr > 0.0)
        {
            return Err(err(
                0..0,
                format!("[training]: lr must be a positive number, not {lr}"),
            ));
        }
        if let Some(bad) = [
            raw.training.epochs,
            raw.training.dt_epochs,
            raw.training.abil_dt_epochs,
        ]
        .into_iter()
        .flatten()
        .find(|&e| e == 0)
        {
            return Err(err(
                0..0,
                format!("[training]: epochs must be at least 1, not {bad}"),
            ));
        }
        Ok(Manifest {
            file: file.to_string(),
            domain: raw.domain,
            training: raw.training,
            acting: raw.acting,
            tasks,
            experiments,
        })
    }

    pub fn task(&self, name: &str) -> Option<&TaskEntry> {
        self.tasks.iter().find(|t| t.name == name)
    }

    pub fn experiment(&self, name: &str) -> Option<&Experiment> {
        self.experiments.iter().find(|e| e.name == name)
    }

    /// What a model trained on `task` is evaluated on: a transfer experiment's evaluations when
    /// one trains on it, else the task's own variants with its own KB.
    pub fn evaluations_of(&self, task: &str) -> Vec<EvalEntry> {
        for x in &self.experiments {
            // A study that trains on another variant is not the task's own training.
            if let Design::Transfer {
                train,
                train_variant: None,
                eval,
            } = &x.design
                && train == task
            {
                return eval.clone();
            }
        }
        self.task(task).map_or_else(Vec::new, |t| {
            t.variants
                .iter()
                .map(|v| EvalEntry {
                    task: t.name.clone(),
                    variant: v.clone(),
                    kb: t.kb.clone(),
                    eval_cap: t.eval_cap,
                    paper: t.paper.iter().find(|(x, _)| x == v).map(|(_, r)| *r),
                    paper_at_accuracy: t
                        .paper_at_accuracy
                        .iter()
                        .filter(|p| p.variant == *v)
                        .map(|p| (p.accuracy, p.row))
                        .collect(),
                })
                .collect()
        })
    }

    /// The training runs of an experiment. `only` (when not empty) keeps the tasks of an `Each`
    /// design it names; a name the experiment does not have is an error listing those it has.
    pub fn jobs(&self, x: &Experiment, only: &[String]) -> Result<Vec<Job>, String> {
        match &x.design {
            Design::Each(tasks) => {
                if let Some(bad) = only.iter().find(|t| !tasks.contains(t)) {
                    return Err(format!(
                        "experiment `{}` has no task `{bad}` (it has: {})",
                        x.name,
                        tasks.join(", ")
                    ));
                }
                Ok(tasks
                    .iter()
                    .filter(|t| only.is_empty() || only.contains(t))
                    .filter_map(|t| self.task(t))
                    .map(|t| Job {
                        train: t.name.clone(),
                        train_variant: None,
                        train_kb: t.kb.clone(),
                        evals: self.evaluations_of(&t.name),
                    })
                    .collect())
            }
            Design::Transfer {
                train,
                train_variant,
                eval,
            } => {
                if !only.is_empty() {
                    return Err(format!(
                        "experiment `{}` trains on `{train}` only; --tasks does not apply",
                        x.name
                    ));
                }
                let t = self.task(train).ok_or("validated")?;
                Ok(vec![Job {
                    train: t.name.clone(),
                    train_variant: train_variant.clone(),
                    train_kb: t.kb.clone(),
                    evals: eval.clone(),
                }])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
domain = "toy"
[[task]]
name = "walk"
kb = "walk.kb"
variants = ["basic", "gen"]
eval_cap = 12
[[task]]
name = "fetch"
kb = "fetch.kb"
variants = ["basic"]
eval_cap = 20
[[experiment]]
name = "toy"
tasks = ["walk", "fetch"]
[[experiment]]
name = "toy-zeroshot"
train = "walk"
eval = [{ task = "fetch", variant = "basic", kb = "other.kb" }]
"#;

    #[test]
    fn a_manifest_gives_jobs_with_kb_paths_from_its_folder() {
        let m = Manifest::parse(OK, "kbs/toy/manifest.toml").unwrap();
        assert_eq!(m.task("walk").unwrap().kb, "kbs/toy/walk.kb");
        let x = m.experiment("toy").unwrap();
        let jobs = m.jobs(x, &["fetch".to_string()]).unwrap();
        assert_eq!(jobs.len(), 1);
        assert_eq!(jobs[0].evals[0].eval_cap, 20);
        assert!(
            m.jobs(x, &["swim".to_string()])
                .unwrap_err()
                .contains("walk, fetch")
        );
        let z = m.jobs(m.experiment("toy-zeroshot").unwrap(), &[]).unwrap();
        assert_eq!(z[0].train_kb, "kbs/toy/walk.kb");
        assert_eq!(z[0].evals[0].kb, "kbs/toy/other.kb");
        // A model trained on the transfer study's task is evaluated as the study says.
        assert_eq!(m.evaluations_of("walk")[0].task, "fetch");
        assert_eq!(m.evaluations_of("fetch")[0].variant, "basic");
    }

    #[test]
    fn errors_name_the_file_and_the_place() {
        let bad = OK.replace(
            r#"tasks = ["walk", "fetch"]"#,
            r#"tasks = ["walk", "swim"]"#,
        );
        let e = Manifest::parse(&bad, "m.toml").unwrap_err();
        assert_eq!((e.line, e.column), (15, 18), "{e}");
        assert!(
            e.to_string()
                .starts_with("m.toml:15:18: unknown task `swim`"),
            "{e}"
        );
        let bad = OK.replace(r#"variant = "basic", kb"#, r#"variant = "gen", kb"#);
        let e = Manifest::parse(&bad, "m.toml").unwrap_err();
        assert!(e.message.contains("no variant `gen`"), "{e}");
        let bad = OK.replace("eval_cap = 12", "eval_cap = 0");
        assert_eq!(Manifest::parse(&bad, "m.toml").unwrap_err().line, 7);
        let bad = OK.replace("eval_cap = 12", "eval_cap = \"x\"");
        let e = Manifest::parse(&bad, "m.toml").unwrap_err();
        assert_eq!(e.line, 7, "{e}");
        let bad = OK.replace("train = \"walk\"\n", "");
        assert!(
            Manifest::parse(&bad, "m.toml")
                .unwrap_err()
                .message
                .contains("needs either")
        );
        let bad = OK.replace("kb = \"walk.kb\"", "kb = \"walk.kb\"\ncolour = 3");
        assert!(
            Manifest::parse(&bad, "m.toml")
                .unwrap_err()
                .message
                .contains("colour")
        );
    }

    #[test]
    fn the_papers_numbers_reach_the_evaluations() {
        let with = OK.replace(
            "eval_cap = 12\n",
            "eval_cap = 12\npaper = { gen = [0.5, nan, nan, 0.75, 0.8] }\n\
             [[task.paper_at_accuracy]]\naccuracy = 0.9\npaper = { gen = [nan, nan, nan, 0.6, 0.7] }\n",
        )
        .replace(
            r#"kb = "other.kb" }"#,
            r#"kb = "other.kb", paper = [0.1, 0.2, 0.3, 0.4, 0.5] }"#,
        );
        let m = Manifest::parse(&with, "m.toml").unwrap();
        let own = m.jobs(m.experiment("toy").unwrap(), &[]).unwrap();
        // `walk` is trained by the transfer study, so its evaluations are the study's.
        assert_eq!(own[0].evals[0].paper_row(None).unwrap()[4], 0.5);
        let evals = m.task("walk").unwrap();
        assert_eq!(evals.paper[0].0, "gen");
        assert_eq!(evals.paper_at_accuracy[0].row[3], 0.6);
        let e = Manifest::parse(&with.replace("0.5, nan, nan, 0.75, 0.8", "0.5"), "m.toml")
            .unwrap_err();
        assert!(e.message.contains("need 5 values"), "{e}");
        assert_eq!(e.line, 8, "{e}");
        let e = Manifest::parse(&with.replace("paper = { gen", "paper = { hard"), "m.toml")
            .unwrap_err();
        assert!(
            e.message.contains("variant task `walk` does not have"),
            "{e}"
        );
        let e = Manifest::parse(&with.replace("accuracy = 0.9", "accuracy = 9.0"), "m.toml")
            .unwrap_err();
        assert!(e.message.contains("not within [0, 1]"), "{e}");
    }

    #[test]
    fn a_dt_warm_up_in_the_manifest_reaches_the_full_protocol_only() {
        use crate::eval::table::TableConfig;
        let with = OK.replace(
            "domain = \"toy\"\n",
            "domain = \"toy\"\n[training]\ndt_warmup = 300\n",
        );
        let m = Manifest::parse(&with, "m.toml").unwrap();
        assert_eq!(TableConfig::of_manifest(&m, false).behaviour.dt_warmup, 300);
        assert_eq!(TableConfig::of_manifest(&m, true).behaviour.dt_warmup, 0);
        let none = Manifest::parse(OK, "m.toml").unwrap();
        assert_eq!(
            TableConfig::of_manifest(&none, false).behaviour.dt_warmup,
            0
        );
        let e = Manifest::parse(&with.replace("300", "\"many\""), "m.toml").unwrap_err();
        assert_eq!(e.line, 4, "{e}");
    }
}
