//! The editor's side panel: the fields of the selected node (name, condition, position) or edge
//! (endpoints, operator, behaviour, effects), each edit undoable; the diagnostics of what is
//! selected; the list of all problems (click one to select what it points at) or, when the KB is
//! valid, its plan from the start; and the source as the printer writes it.

use super::KbEditor;
use crate::app::kb_doc::Item;
use egui::{Color32, Sense};

impl KbEditor {
    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        let names: Vec<String> = self.doc.nodes().map(|n| n.name.clone()).collect();
        match self.selected {
            Some(Item::Node(i)) => {
                ui.heading("Node");
                let Some(n) = self.doc.nodes().nth(i).cloned() else {
                    return;
                };
                let mut name = n.name.clone();
                let l = ui.label("Name");
                let r = ui
                    .add(egui::TextEdit::singleline(&mut name))
                    .labelled_by(l.id);
                if r.changed() && !name.trim().is_empty() {
                    let new = name.trim().to_string();
                    self.edit_coalesced(|d| d.rename_node(i, &new));
                }
                if r.lost_focus() {
                    self.coalescing = false;
                }
                let mut cond = n.condition.clone();
                let l = ui.label("Condition");
                let r = ui
                    .add(
                        egui::TextEdit::multiline(&mut cond)
                            .code_editor()
                            .desired_rows(3)
                            .desired_width(f32::INFINITY),
                    )
                    .labelled_by(l.id);
                if r.changed() {
                    self.edit_coalesced(|d| {
                        if let Some(n) = d.node_mut(i) {
                            n.condition = cond.replace('\n', " ");
                        }
                    });
                }
                if r.lost_focus() {
                    self.coalescing = false;
                }
                ui.horizontal(|ui| {
                    let mut p = n.pos;
                    ui.label("Position");
                    let a = ui.add(egui::DragValue::new(&mut p[0]).prefix("x "));
                    let b = ui.add(egui::DragValue::new(&mut p[1]).prefix("y "));
                    if a.changed() || b.changed() {
                        self.edit_coalesced(|d| {
                            if let Some(n) = d.node_mut(i) {
                                n.pos = p;
                            }
                        });
                    }
                    if a.drag_stopped() || b.drag_stopped() || a.lost_focus() || b.lost_focus() {
                        self.coalescing = false;
                    }
                });
                self.item_diagnostics(ui, Item::Node(i));
            }
            Some(Item::Edge(i)) => {
                ui.heading("Edge");
                let Some(e) = self.doc.edges().nth(i).cloned() else {
                    return;
                };
                for (label, current, is_from) in [("From", &e.from, true), ("To", &e.to, false)] {
                    let mut choice = current.clone();
                    egui::ComboBox::from_label(label)
                        .selected_text(choice.clone())
                        .show_ui(ui, |ui| {
                            for n in &names {
                                ui.selectable_value(&mut choice, n.clone(), n);
                            }
                        });
                    if choice != *current {
                        self.edit(|d| {
                            if let Some(x) = d.edge_mut(i) {
                                if is_from {
                                    x.from = choice;
                                } else {
                                    x.to = choice;
                                }
                            }
                        });
                    }
                }
                let fields: [(&str, String, usize); 3] = [
                    ("Operator", e.operator.clone(), 0),
                    ("Behaviour", e.behaviour.clone(), 1),
                    ("Effects", e.effects.clone(), 2),
                ];
                for (label, mut value, k) in fields {
                    let l = ui.label(label);
                    let r = ui
                        .add(
                            egui::TextEdit::singleline(&mut value)
                                .code_editor()
                                .desired_width(f32::INFINITY),
                        )
                        .labelled_by(l.id);
                    if r.changed() {
                        self.edit_coalesced(|d| {
                            if let Some(x) = d.edge_mut(i) {
                                match k {
                                    0 => x.operator = value,
                                    1 => x.behaviour = value,
                                    _ => x.effects = value,
                                }
                            }
                        });
                    }
                    if r.lost_focus() {
                        self.coalescing = false;
                    }
                }
                ui.weak("Behaviour: `learned [actions…]` (a trained module) or `primitive ACTION`. Effects: `add atom, …  del atom, …`.");
                self.item_diagnostics(ui, Item::Edge(i));
            }
            _ => {
                ui.heading(&self.label);
                ui.label("Click a node or an edge to edit it; drag nodes to move them; drag the background to pan.");
            }
        }
        ui.separator();
        if self.diagnostics.is_empty() {
            ui.colored_label(
                Color32::from_rgb(80, 170, 80),
                "No problems: the KB is valid.",
            );
            if let Some(kb) = &self.kb
                && let Some(plan) = kb.plan(kb.start_index(), 0)
            {
                ui.label(format!("Plan from the start: {}", plan.describe(kb)));
            }
        } else {
            ui.strong(format!("Problems ({})", self.diagnostics.len()));
            let mut go = None;
            for (d, item) in &self.diagnostics {
                let text = format!("{}:{}: {}", self.label, d.loc, d.message);
                if ui
                    .add(
                        egui::Label::new(
                            egui::RichText::new(text).color(Color32::from_rgb(220, 80, 80)),
                        )
                        .sense(Sense::click()),
                    )
                    .on_hover_text("Select what this points at")
                    .clicked()
                {
                    go = Some(*item);
                }
            }
            if let Some(item) = go.filter(|i| *i != Item::Other) {
                self.selected = Some(item);
            }
        }
        egui::CollapsingHeader::new("Source").show(ui, |ui| {
            let mut src = self.doc.source();
            ui.add(
                egui::TextEdit::multiline(&mut src)
                    .code_editor()
                    .interactive(false)
                    .desired_width(f32::INFINITY),
            );
        });
    }

    fn item_diagnostics(&self, ui: &mut egui::Ui, item: Item) {
        for d in self.diags_for(item) {
            ui.colored_label(Color32::from_rgb(220, 80, 80), format!("⚠ {d}"));
        }
    }
}
