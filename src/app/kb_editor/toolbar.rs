//! The editor's toolbar: the title with its unsaved mark, opening a bundled KB or a file, Save and
//! Save as, undo/redo, adding, connecting and deleting nodes and edges, fitting the view, the
//! validity summary and status line, and the keyboard shortcuts (undo, redo, save).

use super::KbEditor;
use crate::app::kb_doc::Item;
use egui::{Color32, pos2};
use std::path::{Path, PathBuf};

impl KbEditor {
    pub(super) fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let title = format!("{}{}", self.label, if self.is_dirty() { " ●" } else { "" });
            ui.strong(title);
            ui.separator();
            egui::ComboBox::from_id_salt("open-bundled")
                .selected_text("Open bundled KB")
                .show_ui(ui, |ui| {
                    for (p, text) in crate::catalogue::BUNDLED {
                        if ui.selectable_label(false, p).clicked() {
                            let path = Path::new(p);
                            let on_disk = path.exists().then(|| path.to_path_buf());
                            self.request_open(p, on_disk, text.to_string());
                        }
                    }
                });
            let l = ui.label("File:");
            ui.add(egui::TextEdit::singleline(&mut self.open_path).desired_width(160.0))
                .labelled_by(l.id);
            if ui.button("Open").clicked() {
                let p = PathBuf::from(self.open_path.trim());
                if let Err(e) = self.open_file(&p) {
                    self.status = e;
                }
            }
            ui.separator();
            if ui
                .add_enabled(
                    self.is_dirty() || self.path.is_none(),
                    egui::Button::new("Save"),
                )
                .clicked()
            {
                let target =
                    (!self.save_as.trim().is_empty()).then(|| PathBuf::from(self.save_as.trim()));
                if let Err(e) = self.save_to(target.as_deref()) {
                    self.status = e;
                }
            }
            let l = ui.label("Save as:");
            ui.add(
                egui::TextEdit::singleline(&mut self.save_as)
                    .desired_width(160.0)
                    .hint_text("path.kb"),
            )
            .labelled_by(l.id);
            ui.separator();
            if ui
                .add_enabled(self.can_undo(), egui::Button::new("Undo"))
                .clicked()
            {
                self.undo();
            }
            if ui
                .add_enabled(self.can_redo(), egui::Button::new("Redo"))
                .clicked()
            {
                self.redo();
            }
            ui.separator();
            if ui.button("Add node").clicked() {
                let c = (pos2(300.0, 200.0) - self.offset) / self.scale;
                let mut at = 0;
                self.edit(|d| at = d.add_node([c.x.round(), c.y.round()]));
                self.selected = Some(Item::Node(at));
            }
            let conn = match self.connect_from {
                Some(_) => "Connect: click the target…",
                None => "Connect",
            };
            if ui
                .add_enabled(
                    matches!(self.selected, Some(Item::Node(_))),
                    egui::Button::new(conn),
                )
                .on_hover_text(
                    "Select a node, press Connect, then click the node the new edge goes to",
                )
                .clicked()
            {
                self.connect_from = match self.selected {
                    Some(Item::Node(i)) => Some(i),
                    _ => None,
                };
            }
            if ui
                .add_enabled(self.selected.is_some(), egui::Button::new("Delete"))
                .clicked()
            {
                self.delete_selected();
            }
            if ui.button("Fit").clicked() {
                self.fit_pending = true;
            }
            ui.separator();
            if self.diagnostics.is_empty() {
                ui.colored_label(Color32::from_rgb(80, 170, 80), "✔ valid");
            } else {
                ui.colored_label(
                    Color32::from_rgb(220, 80, 80),
                    format!("{} problem(s)", self.diagnostics.len()),
                );
            }
            if !self.status.is_empty() {
                ui.weak(&self.status);
            }
        });
        let i = ui.input(|i| {
            (
                i.modifiers.command && i.key_pressed(egui::Key::Z) && !i.modifiers.shift,
                i.modifiers.command
                    && (i.key_pressed(egui::Key::Y)
                        || (i.modifiers.shift && i.key_pressed(egui::Key::Z))),
                i.modifiers.command && i.key_pressed(egui::Key::S),
            )
        });
        if ui.memory(|m| m.focused().is_none()) {
            if i.0 {
                self.undo();
            }
            if i.1 {
                self.redo();
            }
        }
        if i.2 {
            let _ = self.save_to(None).map_err(|e| self.status = e);
        }
    }
}
