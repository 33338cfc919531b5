//! The demonstration inspector: a dataset's demos, each abduced with the editor's KB and a chosen
//! perception; the grid at step t with a scrubber; the segmentation coloured by operator; the
//! atoms × time table of perceived probability, abduced label and ground truth with disagreements
//! marked (the grounding errors); demos sortable by fit cost and errors. Re-abducing after a KB
//! edit is one click.

use super::jobs::{Job, Progress, progress_ui};
use super::widgets::{GridView, Timeline, palette};
use crate::abduce::inspect::{Inspection, NO_LABEL, inspect};
use crate::abduce::{Abductor, Synthetic, SyntheticPerception};
use crate::demos::{Dataset, GenConfig};
use crate::envs::babyai::trajectory::BabyAiTrajectory;
use crate::envs::babyai::{Task, Variant, World};
use crate::kb::KnowledgeBase;
use crate::learn::perception::TablePerception;
use egui::{Align2, Color32, FontId, Rect, Sense, Stroke, pos2, vec2};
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
    pub dataset: Option<Arc<Dataset>>,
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
    gen_job: Option<Job<Dataset>>,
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
    pub fn set_dataset(&mut self, ds: Dataset, label: String) {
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
        let ds = <Dataset>::load(path).map_err(|e| e.to_string())?;
        self.set_dataset(ds, path.display().to_string());
        Ok(())
    }

    /// Generates `count` demos of `task` (basic variant, seed 0) in the background, saved under the
    /// data folder for next time.
    pub fn generate(&mut self, task: Task, count: usize) {
        let cfg = GenConfig::new(task, Variant::Basic, count, 0);
        let path = self
            .data_dir
            .join(format!("{}-basic-{count}.abd", task.name()));
        self.dataset_path = path.display().to_string();
        self.gen_job = Some(Job::spawn(
            format!("generating {count} {} demos", task.name()),
            count as u64,
            move |p: &Progress| {
                let bar = indicatif::ProgressBar::hidden();
                let ds = crate::demos::generate(&cfg, &bar).map_err(|e| e.to_string())?;
                for _ in 0..count {
                    p.inc();
                }
                if p.cancelled() {
                    return Err("cancelled".into());
                }
                let _ = ds.save(&path);
                Ok(ds)
            },
        ));
        self.started = true;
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

    /// Abduces every demo with `kb` in the background.
    pub fn abduce(&mut self, kb: KnowledgeBase) {
        let Some(ds) = self.dataset.clone() else {
            self.error = Some("load or generate a dataset first".into());
            return;
        };
        let choice = self.perception;
        let noise = self.noise;
        let ckpt = PathBuf::from(self.checkpoint.trim());
        let n = ds.demos.len() as u64;
        self.error = None;
        self.abduce_job = Some(Job::spawn(
            format!("abducing {n} demos with {}", kb.name),
            n,
            move |p: &Progress| abduce_all(kb, &ds, choice, noise, &ckpt, p),
        ));
    }

    /// Finishes background jobs (call every frame).
    pub fn poll(&mut self) {
        if let Some(r) = self.gen_job.as_mut().and_then(Job::poll) {
            self.gen_job = None;
            self.accept_dataset(r);
        }
        if let Some(r) = self.abduce_job.as_mut().and_then(Job::poll) {
            self.abduce_job = None;
            self.accept_results(r);
        }
    }

    /// Waits for running jobs (tests).
    pub fn wait(&mut self) {
        if let Some(j) = self.gen_job.take() {
            self.accept_dataset(j.wait());
        }
        if let Some(j) = self.abduce_job.take() {
            self.accept_results(j.wait());
        }
    }

    fn accept_dataset(&mut self, r: Result<Dataset, String>) {
        match r {
            Ok(ds) => {
                let label = self.dataset_path.clone();
                self.set_dataset(ds, label);
            }
            Err(e) => self.error = Some(e),
        }
    }

    fn accept_results(&mut self, r: Result<Abduced, String>) {
        match r {
            Ok(res) => {
                let first = self.results.is_none();
                self.results = Some(res);
                self.stale = false;
                self.resort();
                // A first abduction opens on the worst demo.
                if first && let Some(&i) = self.order.first() {
                    self.select(i);
                }
            }
            Err(e) => self.error = Some(e),
        }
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

    fn controls(
        &mut self,
        ui: &mut egui::Ui,
        editor_kb: Option<&KnowledgeBase>,
        editor_label: &str,
    ) {
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("Dataset:");
            ui.add(egui::TextEdit::singleline(&mut self.dataset_path).desired_width(220.0))
                .labelled_by(l.id);
            if ui
                .add_enabled(!self.busy(), egui::Button::new("Load"))
                .clicked()
            {
                let p = PathBuf::from(self.dataset_path.trim());
                if let Err(e) = self.load(&p) {
                    self.error = Some(e);
                }
            }
            egui::ComboBox::from_id_salt("gen-task")
                .selected_text(self.gen_task.name())
                .show_ui(ui, |ui| {
                    for t in Task::ALL {
                        ui.selectable_value(&mut self.gen_task, t, t.name());
                    }
                });
            ui.add(
                egui::DragValue::new(&mut self.gen_count)
                    .range(1..=5000)
                    .suffix(" demos"),
            );
            if ui
                .add_enabled(!self.busy(), egui::Button::new("Generate"))
                .clicked()
            {
                self.generate(self.gen_task, self.gen_count);
            }
            ui.separator();
            ui.label("Perception:");
            egui::ComboBox::from_id_salt("perception")
                .selected_text(match self.perception {
                    PerceptionChoice::Oracle => "oracle",
                    PerceptionChoice::Noisy => "noisy",
                    PerceptionChoice::Uniform => "uniform",
                    PerceptionChoice::Checkpoint => "checkpoint",
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.perception, PerceptionChoice::Oracle, "oracle");
                    ui.selectable_value(&mut self.perception, PerceptionChoice::Noisy, "noisy");
                    ui.selectable_value(&mut self.perception, PerceptionChoice::Uniform, "uniform");
                    ui.selectable_value(
                        &mut self.perception,
                        PerceptionChoice::Checkpoint,
                        "checkpoint",
                    );
                });
            match self.perception {
                PerceptionChoice::Noisy => {
                    ui.add(egui::Slider::new(&mut self.noise, 0.0..=0.5).text("flip rate"));
                }
                PerceptionChoice::Checkpoint => {
                    ui.add(egui::TextEdit::singleline(&mut self.checkpoint).desired_width(220.0));
                }
                _ => {}
            }
            ui.separator();
            let can = editor_kb.is_some() && self.dataset.is_some() && !self.busy();
            let text = if self.results.is_some() {
                "Re-abduce"
            } else {
                "Abduce"
            };
            if ui
                .add_enabled(can, egui::Button::new(text))
                .on_hover_text(format!(
                    "Abduce every demo with the editor's KB ({editor_label})"
                ))
                .on_disabled_hover_text("Needs a dataset and a valid KB in the editor")
                .clicked()
                && let Some(kb) = editor_kb
            {
                self.abduce(kb.clone());
            }
            if editor_kb.is_none() {
                ui.colored_label(
                    Color32::from_rgb(220, 80, 80),
                    "the editor's KB has problems",
                );
            } else if self.stale {
                ui.colored_label(
                    Color32::from_rgb(200, 160, 40),
                    "KB edited since this abduction",
                );
            }
        });
        let mut cancel = false;
        if let Some(j) = &self.gen_job {
            cancel |= progress_ui(ui, j);
        }
        if let Some(j) = &self.abduce_job {
            cancel |= progress_ui(ui, j);
        }
        if cancel {
            self.gen_job = None;
            self.abduce_job = None;
            self.error = Some("cancelled".into());
        }
    }

    fn demo_list(&mut self, ui: &mut egui::Ui, ds: &Dataset) {
        ui.strong(format!(
            "{} demos · {}",
            ds.demos.len(),
            ds.header.task.name()
        ));
        let Some((_, res)) = &self.results else {
            ui.label("Press Abduce to fit the demos to the KB.");
            for i in 0..ds.demos.len().min(200) {
                if ui
                    .selectable_label(
                        self.selected == i,
                        format!("#{i}  ({} steps)", ds.demos[i].len()),
                    )
                    .clicked()
                {
                    self.select(i);
                }
            }
            return;
        };
        let fitted = res.iter().filter(|r| r.misfit.is_none()).count();
        let perr: usize = res.iter().map(|r| r.perception_errors).sum();
        let lerr: usize = res.iter().map(|r| r.label_errors).sum();
        let total = res.len();
        ui.label(format!(
            "fitted {fitted}/{total}; perception errors {perr}; label errors {lerr}"
        ));
        ui.horizontal(|ui| {
            ui.label("Sort:");
            let before = self.sort;
            ui.selectable_value(&mut self.sort, SortKey::Index, "#");
            ui.selectable_value(&mut self.sort, SortKey::Cost, "fit cost");
            ui.selectable_value(
                &mut self.sort,
                SortKey::PerceptionErrors,
                "perception errors",
            );
            ui.selectable_value(&mut self.sort, SortKey::LabelErrors, "label errors");
            if self.sort != before {
                self.resort();
            }
        });
        if self.order.len() != total {
            self.resort();
        }
        let Some((_, res)) = &self.results else {
            return;
        };
        let row_h = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
        let order = self.order.clone();
        let mut pick = None;
        egui::ScrollArea::vertical().show_rows(ui, row_h, order.len(), |ui, range| {
            for &i in &order[range] {
                let r = &res[i];
                let text = match &r.misfit {
                    Some(_) => format!("#{i:<4} misfit"),
                    None => format!(
                        "#{i:<4} cost {:>6.3}  perc {:>3}  label {:>3}",
                        r.cost, r.perception_errors, r.label_errors
                    ),
                };
                if ui
                    .selectable_label(self.selected == i, egui::RichText::new(text).monospace())
                    .clicked()
                {
                    pick = Some(i);
                }
            }
        });
        if let Some(i) = pick {
            self.select(i);
        }
    }

    fn demo_view(&mut self, ui: &mut egui::Ui, ds: &Dataset) {
        let Some(demo) = ds.demos.get(self.selected) else {
            return;
        };
        if self
            .worlds
            .as_ref()
            .is_none_or(|(i, _)| *i != self.selected)
        {
            self.worlds = Some((self.selected, demo.replay()));
        }
        let n = demo.len() + 1;
        ui.horizontal(|ui| {
            ui.heading(format!("Demo #{}", self.selected));
            ui.label(format!(
                "{} · {} actions · {}",
                demo.mission.text(),
                demo.len(),
                if demo.success { "success" } else { "failed" }
            ));
        });
        let mut t = self.t;
        self.timeline.ui(ui, &mut t, n);
        self.t = t;
        ui.horizontal(|ui| {
            if let Some((_, worlds)) = &self.worlds {
                let w = &worlds[self.t.min(worlds.len() - 1)];
                self.grid.show(ui, (self.selected as u64, self.t), w, 260.0);
            }
            ui.vertical(|ui| {
                let action = demo.actions.get(self.t).map_or("—", |a| a.name());
                ui.label(format!(
                    "step {} / {} · next action: {action}",
                    self.t,
                    n - 1
                ));
                if let Some((kb, res)) = &self.results
                    && let Some(r) = res.get(self.selected)
                {
                    match &r.misfit {
                        Some(m) => {
                            ui.colored_label(
                                Color32::from_rgb(220, 80, 80),
                                format!("misfit: {m}"),
                            );
                        }
                        None => {
                            ui.label(format!(
                                "fit cost {:.3} · perception errors {} · label errors {}",
                                r.cost, r.perception_errors, r.label_errors
                            ));
                            if let Some(&node) = r.nodes.get(self.t) {
                                ui.label(format!("node: {}", kb.nodes[node].name));
                            }
                            if let Some(&e) = r.ops.get(self.t) {
                                ui.label(format!("operator: {}", kb.edges[e].label()));
                            }
                            let vars: Vec<String> = kb
                                .vars
                                .iter()
                                .zip(&r.binding)
                                .filter(|(_, o)| **o != crate::abduce::UNBOUND)
                                .map(|((v, _), &o)| {
                                    format!(
                                        "{v} = {}",
                                        demo.object_names().get(o).cloned().unwrap_or_default()
                                    )
                                })
                                .collect();
                            if !vars.is_empty() {
                                ui.label(format!("binding: {}", vars.join(", ")));
                            }
                        }
                    }
                }
            });
        });
        let Some((kb, res)) = &self.results else {
            return;
        };
        let Some(r) = res.get(self.selected) else {
            return;
        };
        if let Some(t) = segmentation_bar(ui, kb, r, self.t) {
            self.t = t;
        }
        if let Some(t) = atom_table(ui, r, self.t) {
            self.t = t;
        }
        step_table(ui, r, self.t);
    }
}

fn abduce_all(
    kb: KnowledgeBase,
    ds: &Dataset,
    choice: PerceptionChoice,
    noise: f32,
    ckpt: &std::path::Path,
    p: &Progress,
) -> Result<Abduced, String> {
    let tables = match choice {
        PerceptionChoice::Checkpoint => Some(
            crate::learn::checkpoint::load(ckpt, &kb)
                .map_err(|e| e.to_string())?
                .tables,
        ),
        _ => None,
    };
    let kind = match choice {
        PerceptionChoice::Oracle => Synthetic::Oracle,
        PerceptionChoice::Uniform => Synthetic::Uniform,
        _ => Synthetic::Noisy(noise),
    };
    let mut out = Vec::with_capacity(ds.demos.len());
    {
        let mut ab = Abductor::new(&kb)?;
        for d in &ds.demos {
            if p.cancelled() {
                return Err("cancelled".into());
            }
            let traj = BabyAiTrajectory::new(d);
            let ins = match &tables {
                Some(t) => inspect(
                    &mut ab,
                    &traj,
                    &TablePerception {
                        tables: t,
                        traj: &traj,
                    },
                ),
                None => inspect(
                    &mut ab,
                    &traj,
                    &SyntheticPerception {
                        kind,
                        traj: &traj,
                        seed: d.seed,
                    },
                ),
            };
            out.push(ins);
            p.inc();
        }
    }
    Ok((kb, out))
}

/// The segmentation: one block per step, coloured by the operator executing. Click to seek.
fn segmentation_bar(
    ui: &mut egui::Ui,
    kb: &KnowledgeBase,
    r: &Inspection,
    t: usize,
) -> Option<usize> {
    if r.ops.is_empty() {
        return None;
    }
    ui.label("Segmentation (operator per step):");
    let width = ui.available_width().min(900.0);
    let (rect, resp) = ui.allocate_exact_size(vec2(width, 18.0), Sense::click());
    let p = ui.painter_at(rect);
    let w = rect.width() / r.ops.len() as f32;
    let mut ops: Vec<usize> = Vec::new();
    for (k, &e) in r.ops.iter().enumerate() {
        let name = &kb.edges[e].op;
        let idx = kb.edges.iter().position(|x| x.op == *name).unwrap_or(e);
        if !ops.contains(&idx) {
            ops.push(idx);
        }
        let x = rect.left() + k as f32 * w;
        p.rect_filled(
            Rect::from_min_max(pos2(x, rect.top()), pos2(x + w.max(1.0), rect.bottom())),
            0.0,
            palette(idx),
        );
    }
    let x = rect.left() + (t.min(r.ops.len()) as f32 + 0.5) * w;
    p.line_segment(
        [pos2(x, rect.top()), pos2(x, rect.bottom())],
        Stroke::new(2.0, Color32::WHITE),
    );
    ui.horizontal_wrapped(|ui| {
        for &i in &ops {
            ui.colored_label(palette(i), format!("■ {}", kb.edges[i].op));
        }
    });
    resp.interact_pointer_pos()
        .filter(|_| resp.clicked())
        .map(|pos| (((pos.x - rect.left()) / w) as usize).min(r.ops.len()))
}

const NAME_W: f32 = 170.0;
const MIN_CELL_W: f32 = 16.0;
const CELL_H: f32 = 16.0;

/// Atoms × time around step `t`: fill = perceived probability (dark → blue), inner dot = abduced
/// label (green true, grey false, none), bottom bar = truth (white true), red frame = a
/// disagreement. Only the visible columns are drawn, so long demos cost what short ones do.
fn atom_table(ui: &mut egui::Ui, r: &Inspection, t: usize) -> Option<usize> {
    ui.label("Atoms over time — fill: perceived P; dot: abduced label (green true, grey false); bar: truth; red frame: disagreement. Click to seek.");
    let width = ui.available_width().max(NAME_W + MIN_CELL_W * 4.0);
    // Short demos get wide cells; long ones show a window of columns around t.
    let cell_w = ((width - NAME_W) / r.n_states as f32).clamp(MIN_CELL_W, 40.0);
    let cols = (((width - NAME_W) / cell_w) as usize)
        .max(1)
        .min(r.n_states);
    let first = t.saturating_sub(cols / 2).min(r.n_states - cols);
    let rows = r.atoms.len();
    let height = (rows as f32 * CELL_H + 18.0).min(360.0);
    let mut seek = None;
    egui::ScrollArea::vertical()
        .id_salt("atoms")
        .max_height(height)
        .show(ui, |ui| {
            let (rect, resp) = ui.allocate_exact_size(
                vec2(NAME_W + cols as f32 * cell_w, rows as f32 * CELL_H + 16.0),
                Sense::click(),
            );
            let p = ui.painter_at(rect);
            let text = ui.visuals().text_color();
            let clip = ui.clip_rect();
            for k in 0..cols {
                let step = first + k;
                if step.is_multiple_of(5) {
                    let x = rect.left() + NAME_W + k as f32 * cell_w;
                    p.text(
                        pos2(x, rect.top()),
                        Align2::LEFT_TOP,
                        step.to_string(),
                        FontId::monospace(9.0),
                        text,
                    );
                }
            }
            for (a, row) in r.atoms.iter().enumerate() {
                let y = rect.top() + 16.0 + a as f32 * CELL_H;
                if y > clip.bottom() || y + CELL_H < clip.top() {
                    continue;
                }
                p.text(
                    pos2(rect.left(), y + CELL_H / 2.0),
                    Align2::LEFT_CENTER,
                    &row.name,
                    FontId::monospace(11.0),
                    text,
                );
                for k in 0..cols {
                    let step = first + k;
                    let c = r.cell(a, step);
                    let x = rect.left() + NAME_W + k as f32 * cell_w;
                    let cell = Rect::from_min_size(pos2(x, y), vec2(cell_w - 1.0, CELL_H - 1.0));
                    let pr = r.prob[c].clamp(0.0, 1.0);
                    let fill = Color32::from_rgb(
                        (30.0 + 20.0 * pr) as u8,
                        (30.0 + 110.0 * pr) as u8,
                        (40.0 + 200.0 * pr) as u8,
                    );
                    p.rect_filled(cell, 1.0, fill);
                    if r.truth[c] {
                        p.rect_filled(
                            Rect::from_min_max(pos2(cell.left(), cell.bottom() - 3.0), cell.max),
                            0.0,
                            Color32::WHITE,
                        );
                    }
                    if r.label[c] != NO_LABEL {
                        let colour = if r.label[c] == 1 {
                            Color32::from_rgb(90, 220, 90)
                        } else {
                            Color32::from_gray(110)
                        };
                        p.circle_filled(cell.center() - vec2(0.0, 1.5), 3.0, colour);
                    }
                    if r.disagrees(a, step) {
                        p.rect_stroke(
                            cell,
                            1.0,
                            Stroke::new(1.5, Color32::from_rgb(240, 60, 60)),
                            egui::StrokeKind::Inside,
                        );
                    }
                }
            }
            let x = rect.left() + NAME_W + (t - first) as f32 * cell_w;
            p.rect_stroke(
                Rect::from_min_max(
                    pos2(x - 1.0, rect.top() + 14.0),
                    pos2(x + cell_w, rect.bottom()),
                ),
                0.0,
                Stroke::new(1.0, Color32::YELLOW),
                egui::StrokeKind::Outside,
            );
            if resp.clicked()
                && let Some(pos) = resp.interact_pointer_pos()
                && pos.x > rect.left() + NAME_W
            {
                seek = Some(
                    (first + ((pos.x - rect.left() - NAME_W) / cell_w) as usize)
                        .min(r.n_states - 1),
                );
            }
        });
    seek
}

/// The pseudo-labels at step t as text, disagreements first.
fn step_table(ui: &mut egui::Ui, r: &Inspection, t: usize) {
    ui.add_space(6.0);
    ui.strong(format!("Pseudo-labels at step {t}"));
    let mut rows: Vec<usize> = (0..r.atoms.len()).collect();
    rows.sort_by_key(|&a| !r.disagrees(a, t));
    egui::Grid::new("step-table").striped(true).show(ui, |ui| {
        ui.strong("atom");
        ui.strong("perceived");
        ui.strong("label");
        ui.strong("truth");
        ui.end_row();
        for a in rows.into_iter().take(60) {
            let c = r.cell(a, t);
            let bad = r.disagrees(a, t);
            let colour = if bad {
                Color32::from_rgb(240, 90, 90)
            } else {
                ui.visuals().text_color()
            };
            ui.colored_label(colour, &r.atoms[a].name);
            ui.colored_label(colour, format!("{:.2}", r.prob[c]));
            ui.colored_label(
                colour,
                match r.label[c] {
                    NO_LABEL => "—",
                    1 => "true",
                    _ => "false",
                },
            );
            ui.colored_label(colour, if r.truth[c] { "true" } else { "false" });
            ui.end_row();
        }
    });
}
