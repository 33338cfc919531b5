//! The inspector's controls: the dataset path with Load, generating a dataset (task and count),
//! the perception to abduce with (and its flip rate or checkpoint folder), Abduce / Re-abduce with
//! the editor's KB and whether that KB is invalid or edited since, and the jobs' progress bars
//! with their cancel button.

use super::{Inspector, PerceptionChoice};
use crate::app::jobs::progress_ui;
use crate::domain::Domain;
use crate::kb::KnowledgeBase;
use egui::Color32;
use std::path::PathBuf;

impl<D: Domain> Inspector<D> {
    pub(super) fn controls(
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
                .selected_text(D::task_name(self.gen_task))
                .show_ui(ui, |ui| {
                    for &t in D::tasks() {
                        ui.selectable_value(&mut self.gen_task, t, D::task_name(t));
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
                .on_disabled_hover_text(format!(
                    "Needs a dataset and a valid {} KB in the editor",
                    D::NAME
                ))
                .clicked()
                && let Some(kb) = editor_kb
            {
                self.abduce(kb.clone());
            }
            if editor_kb.is_none() {
                ui.colored_label(
                    Color32::from_rgb(220, 80, 80),
                    format!("no valid {} KB in the editor", D::NAME),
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
}
