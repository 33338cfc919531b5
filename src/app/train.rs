//! Training from the window: the same pipeline as `abil table` (`pipeline::run` for the
//! experiment's domain) on one task of a manifest experiment, with the chosen methods, demos, seed
//! and quick or full protocol, and optionally the KB open in the editor (saved or not) in place of
//! the task's file. It runs as a background job with the phase it is in and Cancel; a finished run
//! writes the same report and checkpoints as the CLI, atomically, under
//! `<runs>/train-<experiment>-<task>-<n>/` (where the dashboard looks), and a cancelled one
//! writes nothing.

use super::jobs::{Job, Progress};
use crate::domain::manifest::{Design, Experiment, Manifest};
use crate::eval::table::TableConfig;
use crate::kb::KnowledgeBase;
use crate::pipeline::{Observer, TableDoc};
use crate::policy::Method;
use egui::Color32;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// How a domain runs an experiment: [`crate::pipeline::run`] for that domain.
pub type TrainFn = fn(
    &Manifest,
    &Experiment,
    &TableConfig,
    &[usize],
    &dyn Fn(&str) -> Result<KnowledgeBase, String>,
    &mut dyn Observer,
) -> Result<TableDoc, crate::pipeline::PipelineError>;

/// A finished run: where its report went, and the task and seed its checkpoints are named by.
#[derive(Clone, Debug)]
pub struct Finished {
    pub dir: PathBuf,
    pub domain: String,
    pub task: String,
    pub seed: u64,
}

pub struct TrainPanel {
    /// The experiment (a name from the manifests) and its task.
    pub experiment: String,
    pub task: String,
    pub methods: Vec<Method>,
    pub demos: usize,
    pub seed: u64,
    pub quick: bool,
    /// Train with the editor's KB instead of the task's file.
    pub use_editor_kb: bool,
    runs_dir: PathBuf,
    job: Option<Job<Finished>>,
    /// The running job's progress bar (its position, length and phase).
    bar: Arc<Mutex<Option<indicatif::ProgressBar>>>,
    /// The last run that finished (the dashboard and the rollout viewer pick it up).
    pub finished: Option<Finished>,
    pub error: Option<String>,
}

/// The pipeline's observer inside a workbench job: hands each run's bar to the UI.
struct Shared(Arc<Mutex<Option<indicatif::ProgressBar>>>);

impl Observer for Shared {
    fn bar(&mut self, steps: u64) -> indicatif::ProgressBar {
        let b = indicatif::ProgressBar::hidden();
        b.set_length(steps);
        if let Ok(mut slot) = self.0.lock() {
            *slot = Some(b.clone());
        }
        b
    }
    fn done(&mut self, _: &crate::eval::table::TaskReport, _: usize) {}
}

impl TrainPanel {
    pub fn new(runs_dir: PathBuf) -> TrainPanel {
        TrainPanel {
            experiment: "babyai".into(),
            task: "pickup".into(),
            methods: vec![Method::AbilBc, Method::Bc],
            demos: 100,
            seed: 0,
            quick: true,
            use_editor_kb: false,
            runs_dir,
            job: None,
            bar: Arc::new(Mutex::new(None)),
            finished: None,
            error: None,
        }
    }

    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// The tasks of the chosen experiment (its trained ones).
    fn tasks(manifest: &Manifest, x: &Experiment) -> Vec<String> {
        match &x.design {
            Design::Each(t) if t.is_empty() => {
                manifest.tasks.iter().map(|t| t.name.clone()).collect()
            }
            Design::Each(t) => t.clone(),
            Design::Transfer { train, .. } => vec![train.clone()],
        }
    }

    /// Starts the run in the background. `run` is the experiment's domain's pipeline;
    /// `editor_kb` the editor's KB, used for the task's KB when `use_editor_kb` is set.
    pub fn start(&mut self, run: TrainFn, editor_kb: Option<KnowledgeBase>) {
        self.error = None;
        let (manifest, x) = match crate::catalogue::experiment(&self.experiment) {
            Ok(v) => v,
            Err(e) => {
                self.error = Some(e.to_string());
                return;
            }
        };
        let mut cfg = TableConfig::of_manifest(&manifest, self.quick);
        cfg.tasks = vec![self.task.clone()];
        cfg.methods = self.methods.clone();
        cfg.demos = self.demos;
        cfg.seeds = vec![self.seed];
        if let Err(e) = cfg.validate() {
            self.error = Some(e.to_string());
            return;
        }
        let editor_kb = if self.use_editor_kb {
            match editor_kb {
                Some(kb) => Some(kb),
                None => {
                    self.error = Some("the editor's KB has problems; fix it or untick it".into());
                    return;
                }
            }
        } else {
            None
        };
        let task_kb = manifest.task(&self.task).map(|t| t.kb.clone());
        let dir = next_dir(
            &self.runs_dir,
            &format!("train-{}-{}", self.experiment, self.task),
        );
        cfg.checkpoints = Some(dir.join("checkpoints"));
        let bar = self.bar.clone();
        if let Ok(mut b) = bar.lock() {
            *b = None;
        }
        let (domain, task, seed) = (manifest.domain.clone(), self.task.clone(), self.seed);
        let label = format!(
            "training {} on {} ({} demos{}{})",
            self.methods
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", "),
            self.task,
            self.demos,
            if self.quick { ", quick" } else { "" },
            if editor_kb.is_some() {
                ", the editor's KB"
            } else {
                ""
            },
        );
        self.job = Some(Job::spawn(label, 1, move |p: &Progress| {
            // Cancel reaches the pipeline at its next phase.
            let mut cfg = cfg;
            cfg.cancel = Some(p.cancel_flag());
            let load = |path: &str| -> Result<KnowledgeBase, String> {
                match (&editor_kb, &task_kb) {
                    (Some(kb), Some(t)) if t == path => Ok(kb.clone()),
                    _ => crate::catalogue::kb_file_or_bundled(path).map_err(|e| e.to_string()),
                }
            };
            let r = run(&manifest, &x, &cfg, &[cfg.demos], &load, &mut Shared(bar));
            let doc = r.map_err(|e| e.to_string())?;
            doc.write(&dir)?;
            p.inc();
            Ok(Finished {
                dir,
                domain,
                task,
                seed,
            })
        }));
    }

    /// Takes a finished job in; returns the run when one just finished.
    pub fn poll(&mut self) -> Option<Finished> {
        let r = self.job.as_mut().and_then(Job::poll)?;
        self.job = None;
        self.accept(r)
    }

    /// Waits for the running job (tests).
    pub fn wait(&mut self) -> Option<Finished> {
        let j = self.job.take()?;
        let r = j.wait();
        self.accept(r)
    }

    fn accept(&mut self, r: Result<Finished, String>) -> Option<Finished> {
        match r {
            Ok(f) => {
                self.finished = Some(f.clone());
                Some(f)
            }
            Err(e) => {
                self.error = Some(e);
                None
            }
        }
    }

    pub fn cancel(&self) {
        if let Some(j) = &self.job {
            j.cancel();
        }
    }

    /// The panel; `run_for(domain)` gives a domain's pipeline, `editor_kb` the editor's KB and
    /// `editor_label` its file and whether it has unsaved edits.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        run_for: &dyn Fn(&str) -> Option<TrainFn>,
        editor_kb: Option<&KnowledgeBase>,
        editor_label: &str,
    ) {
        let manifests = crate::catalogue::manifests().unwrap_or_default();
        ui.horizontal_wrapped(|ui| {
            ui.label("experiment:");
            egui::ComboBox::from_id_salt("train-experiment")
                .selected_text(&self.experiment)
                .show_ui(ui, |ui| {
                    for m in &manifests {
                        for x in &m.experiments {
                            ui.selectable_value(&mut self.experiment, x.name.clone(), &x.name);
                        }
                    }
                });
            let found = manifests.iter().find_map(|m| {
                m.experiments
                    .iter()
                    .find(|x| x.name == self.experiment)
                    .map(|x| (m, x))
            });
            let tasks = found.map(|(m, x)| Self::tasks(m, x)).unwrap_or_default();
            if !tasks.contains(&self.task)
                && let Some(t) = tasks.first()
            {
                self.task = t.clone();
            }
            ui.label("task:");
            egui::ComboBox::from_id_salt("train-task")
                .selected_text(&self.task)
                .show_ui(ui, |ui| {
                    for t in &tasks {
                        ui.selectable_value(&mut self.task, t.clone(), t);
                    }
                });
            for m in Method::ALL {
                let mut on = self.methods.contains(&m);
                if ui.checkbox(&mut on, m.name()).changed() {
                    self.methods.retain(|&x| x != m);
                    if on {
                        self.methods.push(m);
                        self.methods
                            .sort_by_key(|x| Method::ALL.iter().position(|y| y == x));
                    }
                }
            }
            ui.add(
                egui::DragValue::new(&mut self.demos)
                    .range(10..=5000)
                    .suffix(" demos"),
            );
            ui.add(egui::DragValue::new(&mut self.seed).prefix("seed "));
            ui.checkbox(&mut self.quick, "quick");
            let kb_text = match editor_kb {
                Some(_) => format!("the editor's KB ({editor_label})"),
                None => "the editor's KB (it has problems)".to_string(),
            };
            ui.checkbox(&mut self.use_editor_kb, kb_text);
            let domain = found.map(|(m, _)| m.domain.clone()).unwrap_or_default();
            let run = run_for(&domain);
            if ui
                .add_enabled(
                    !self.busy() && run.is_some() && !self.methods.is_empty(),
                    egui::Button::new("Train"),
                )
                .clicked()
                && let Some(run) = run
            {
                self.start(run, editor_kb.cloned());
            }
        });
        if let Some(j) = &self.job {
            let bar = self.bar.lock().ok().and_then(|b| b.clone());
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(&j.label);
                let (pos, len, msg) = bar.map_or((0, 1, String::new()), |b| {
                    (b.position(), b.length().unwrap_or(1).max(1), b.message())
                });
                ui.add(
                    egui::ProgressBar::new(pos as f32 / len as f32)
                        .desired_width(420.0)
                        .text(msg),
                );
                if ui.button("Cancel").clicked() {
                    j.cancel();
                }
            });
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(100));
        }
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(220, 80, 80), e);
        } else if let Some(f) = &self.finished {
            ui.label(format!(
                "finished: {} (report and checkpoints; the rollout viewer now offers them)",
                f.dir.display()
            ));
        }
    }
}

/// `<parent>/<stem>-<n>` for the first `n` not taken.
fn next_dir(parent: &Path, stem: &str) -> PathBuf {
    (1..)
        .map(|n| parent.join(format!("{stem}-{n}")))
        .find(|p| !p.exists())
        .expect("some n is free")
}
