//! The demonstration inspector: a dataset's demos, each abduced with the editor's KB and a chosen
//! perception; the grid at step t with a scrubber; the segmentation coloured by operator; the
//! atoms × time table of perceived probability, abduced label and ground truth with disagreements
//! marked (the grounding errors); demos sortable by fit cost and errors. Re-abducing after a KB
//! edit is one click.

mod atom_table;
mod background;
mod controls;
mod demo_list;
mod demo_view;

use super::jobs::Job;
use super::widgets::{GridView, Timeline};
use crate::abduce::inspect::Inspection;
use crate::demos::Dataset;
use crate::envs::babyai::{Task, World};
use crate::kb::KnowledgeBase;
use egui::Color32;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PerceptionChoice {
    Oracle,
    Noisy,
    Uniform,
    /// Tables read from a trained checkpoint folder.
    Checkpoint,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKey {
    Index,
    Cost,
    PerceptionErrors,
    LabelErrors,
}

type Abduced = (KnowledgeBase, Vec<Inspection>);

pub struct Inspector {
    pub dataset_path: String,
    pub dataset: Option<Arc<Dataset<crate::babyai::BabyAi>>>,
    pub perception: PerceptionChoice,
    pub noise: f32,
    pub checkpoint: String,
    /// The KB the current results were computed with, and one inspection per demo.
    pub results: Option<Abduced>,
    pub selected: usize,
    pub t: usize,
    pub sort: SortKey,
    order: Vec<usize>,
    pub timeline: Timeline,
    grid: GridView,
    worlds: Option<(usize, Vec<World>)>,
    gen_job: Option<Job<Dataset<crate::babyai::BabyAi>>>,
    abduce_job: Option<Job<Abduced>>,
    pub error: Option<String>,
    pub gen_task: Task,
    pub gen_count: usize,
    /// Where a generated default dataset is kept.
    pub data_dir: PathBuf,
    /// Set when the inspector has looked for (or started generating) its default dataset.
    started: bool,
    /// Set when results are older than the KB in the editor.
    pub stale: bool,
    /// A dataset's first abduction starts by itself.
    auto_abduced: bool,
}

impl Inspector {
    pub fn new(data_dir: PathBuf) -> Inspector {
        Inspector {
            dataset_path: String::new(),
            dataset: None,
            perception: PerceptionChoice::Noisy,
            noise: 0.3,
            checkpoint: "runs/table-babyai/checkpoints/pickup-seed0".into(),
            results: None,
            selected: 0,
            t: 0,
            sort: SortKey::PerceptionErrors,
            order: Vec::new(),
            timeline: Timeline::default(),
            grid: GridView::default(),
            worlds: None,
            gen_job: None,
            abduce_job: None,
            error: None,
            gen_task: Task::Pickup,
            gen_count: 100,
            data_dir,
            started: false,
            stale: false,
            auto_abduced: false,
        }
    }

    pub fn busy(&self) -> bool {
        self.gen_job.is_some() || self.abduce_job.is_some()
    }

    /// Uses `ds` (already loaded) and forgets old results.
    pub fn set_dataset(&mut self, ds: Dataset<crate::babyai::BabyAi>, label: String) {
        self.dataset = Some(Arc::new(ds));
        self.dataset_path = label;
        self.results = None;
        self.selected = 0;
        self.t = 0;
        self.worlds = None;
        self.started = true;
        self.auto_abduced = false;
    }

    pub fn load(&mut self, path: &std::path::Path) -> Result<(), String> {
        let ds = <Dataset<crate::babyai::BabyAi>>::load(path).map_err(|e| e.to_string())?;
        self.set_dataset(ds, path.display().to_string());
        Ok(())
    }

    /// The default dataset on first use: an existing small one, else a fresh one.
    pub fn ensure_default(&mut self) {
        if self.started || self.dataset.is_some() {
            return;
        }
        self.started = true;
        let path = self.data_dir.join(format!(
            "{}-basic-{}.abd",
            self.gen_task.name(),
            self.gen_count
        ));
        if path.exists() && self.load(&path).is_ok() {
            return;
        }
        self.generate(self.gen_task, self.gen_count);
    }

    fn resort(&mut self) {
        let Some((_, res)) = &self.results else {
            return;
        };
        let mut order: Vec<usize> = (0..res.len()).collect();
        let key = |i: usize| -> f32 {
            let r = &res[i];
            match self.sort {
                SortKey::Index => i as f32,
                SortKey::Cost => -(if r.cost.is_nan() { f32::MAX } else { r.cost }),
                SortKey::PerceptionErrors => -(r.perception_errors as f32),
                SortKey::LabelErrors => -(r.label_errors as f32),
            }
        };
        order.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
        self.order = order;
    }

    /// Demo indices in the list's current order (worst first unless sorted by index).
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    pub fn select(&mut self, i: usize) {
        if self.selected != i {
            self.selected = i;
            self.t = 0;
            self.worlds = None;
        }
    }

    pub fn current(&self) -> Option<&Inspection> {
        self.results
            .as_ref()
            .and_then(|(_, r)| r.get(self.selected))
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, editor_kb: Option<&KnowledgeBase>, editor_label: &str) {
        self.poll();
        self.ensure_default();
        if !self.auto_abduced
            && self.results.is_none()
            && self.dataset.is_some()
            && !self.busy()
            && let Some(kb) = editor_kb
        {
            self.auto_abduced = true;
            self.abduce(kb.clone());
        }
        self.controls(ui, editor_kb, editor_label);
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(220, 80, 80), e);
        }
        let Some(ds) = self.dataset.clone() else {
            ui.label("No dataset yet.");
            return;
        };
        egui::Panel::left("demo-list")
            .default_size(260.0)
            .resizable(true)
            .show(ui, |ui| self.demo_list(ui, &ds));
        egui::CentralPanel::default().show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.demo_view(ui, &ds));
        });
    }
}
