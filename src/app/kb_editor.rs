//! The KB editor: the state machine drawn as a graph (nodes at the positions stored in the file),
//! a side panel to edit the selected node or edge, live validation with `abil kb check`'s
//! diagnostics, undo/redo, atomic saves, and an autosaved draft so an unsaved edit survives a
//! crash or a quit.

use super::kb_doc::{Item, KbDoc, Statement};
use crate::kb::{Diagnostic, KnowledgeBase};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Vec2, pos2, vec2};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const NODE_H: f32 = 34.0;

/// What the draft file holds: the edited source and the file it belongs to.
#[derive(Serialize, Deserialize)]
struct Draft {
    path: Option<PathBuf>,
    label: String,
    source: String,
}

/// An action waiting for the user to confirm that unsaved edits may be discarded.
#[derive(Clone, Debug)]
enum Pending {
    Open {
        label: String,
        path: Option<PathBuf>,
        source: String,
    },
}

pub struct KbEditor {
    /// Where Save writes (None: never saved; Save asks for a path).
    pub path: Option<PathBuf>,
    /// Shown in the title: the file, or the bundled KB's name.
    pub label: String,
    pub doc: KbDoc,
    saved: KbDoc,
    undo: Vec<KbDoc>,
    redo: Vec<KbDoc>,
    pub selected: Option<Item>,
    /// Diagnostics of the current document, with what each points at.
    pub diagnostics: Vec<(Diagnostic, Item)>,
    /// The KB when the document is valid.
    pub kb: Option<KnowledgeBase>,
    /// One undo step per text-editing session, not per keystroke.
    coalescing: bool,
    dragging: bool,
    offset: Vec2,
    scale: f32,
    fit_pending: bool,
    connect_from: Option<usize>,
    pending: Option<Pending>,
    pub save_as: String,
    pub status: String,
    draft_path: Option<PathBuf>,
    last_draft: Option<String>,
    /// Set once a draft from an earlier session was restored (shown as a banner).
    pub restored_draft: bool,
    open_path: String,
}

fn node_width(name: &str) -> f32 {
    (name.len() as f32 * 7.5 + 24.0).max(80.0)
}

impl KbEditor {
    /// An editor on `source`; `draft_path` is where unsaved edits are autosaved (a draft found
    /// there from an earlier session is restored instead).
    pub fn new(
        label: &str,
        path: Option<PathBuf>,
        source: &str,
        draft_path: Option<PathBuf>,
    ) -> KbEditor {
        let doc = KbDoc::parse(source);
        let mut ed = KbEditor {
            path,
            label: label.to_string(),
            saved: doc.clone(),
            doc,
            undo: Vec::new(),
            redo: Vec::new(),
            selected: None,
            diagnostics: Vec::new(),
            kb: None,
            coalescing: false,
            dragging: false,
            offset: vec2(40.0, 60.0),
            scale: 1.0,
            fit_pending: true,
            connect_from: None,
            pending: None,
            save_as: String::new(),
            status: String::new(),
            draft_path,
            last_draft: None,
            restored_draft: false,
            open_path: String::new(),
        };
        ed.restore_draft();
        ed.revalidate();
        ed
    }

    fn restore_draft(&mut self) {
        let Some(p) = &self.draft_path else { return };
        let Ok(text) = std::fs::read_to_string(p) else {
            return;
        };
        let Ok(d) = serde_json::from_str::<Draft>(&text) else {
            return;
        };
        self.label = d.label;
        self.saved = match &d.path {
            Some(f) => std::fs::read_to_string(f)
                .map(|s| KbDoc::parse(&s))
                .unwrap_or_default(),
            None => KbDoc::default(),
        };
        self.path = d.path;
        self.doc = KbDoc::parse(&d.source);
        self.last_draft = Some(d.source);
        self.restored_draft = true;
        self.status = "restored the unsaved draft of the last session".into();
    }

    pub fn is_dirty(&self) -> bool {
        self.doc != self.saved
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    fn revalidate(&mut self) {
        let (kb, diags) = self.doc.validate(&self.label);
        self.kb = kb;
        self.diagnostics = diags;
    }

    /// Writes (or removes) the draft so that it always matches the unsaved document.
    fn autosave(&mut self) {
        let Some(p) = self.draft_path.clone() else {
            return;
        };
        if self.is_dirty() {
            let source = self.doc.source();
            if self.last_draft.as_deref() != Some(&source) {
                let d = Draft {
                    path: self.path.clone(),
                    label: self.label.clone(),
                    source: source.clone(),
                };
                if let Ok(json) = serde_json::to_vec_pretty(&d)
                    && crate::fsio::write_atomic(&p, &json).is_ok()
                {
                    self.last_draft = Some(source);
                }
            }
        } else if self.last_draft.take().is_some() || p.exists() {
            let _ = std::fs::remove_file(&p);
        }
    }

    /// Applies one undoable edit.
    pub fn edit(&mut self, f: impl FnOnce(&mut KbDoc)) {
        self.undo.push(self.doc.clone());
        self.redo.clear();
        f(&mut self.doc);
        self.changed();
    }

    /// Applies an edit that joins the current undo step (typing, dragging).
    fn edit_coalesced(&mut self, f: impl FnOnce(&mut KbDoc)) {
        if !self.coalescing {
            self.undo.push(self.doc.clone());
            self.redo.clear();
            self.coalescing = true;
        }
        f(&mut self.doc);
        self.changed();
    }

    fn changed(&mut self) {
        self.revalidate();
        self.autosave();
        self.clamp_selection();
    }

    fn clamp_selection(&mut self) {
        self.selected = match self.selected {
            Some(Item::Node(i)) if i >= self.doc.node_count() => None,
            Some(Item::Edge(i)) if i >= self.doc.edge_count() => None,
            s => s,
        };
    }

    pub fn undo(&mut self) {
        if let Some(prev) = self.undo.pop() {
            self.redo.push(std::mem::replace(&mut self.doc, prev));
            self.coalescing = false;
            self.changed();
        }
    }

    pub fn redo(&mut self) {
        if let Some(next) = self.redo.pop() {
            self.undo.push(std::mem::replace(&mut self.doc, next));
            self.coalescing = false;
            self.changed();
        }
    }

    /// Saves atomically to `path` (or the current path) and drops the draft.
    pub fn save_to(&mut self, path: Option<&Path>) -> Result<PathBuf, String> {
        let path = path
            .map(Path::to_path_buf)
            .or_else(|| self.path.clone())
            .ok_or("no file to save to: give a path under “Save as”")?;
        crate::fsio::write_atomic(&path, self.doc.source().as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        self.saved = self.doc.clone();
        self.label = path.display().to_string();
        self.path = Some(path.clone());
        self.autosave();
        self.status = format!("saved {}", path.display());
        Ok(path)
    }

    /// Opens another KB, replacing the document (no confirmation: see [`Self::request_open`]).
    pub fn open(&mut self, label: &str, path: Option<PathBuf>, source: &str) {
        self.doc = KbDoc::parse(source);
        self.saved = self.doc.clone();
        self.path = path;
        self.label = label.to_string();
        self.undo.clear();
        self.redo.clear();
        self.selected = None;
        self.connect_from = None;
        self.fit_pending = true;
        self.restored_draft = false;
        self.changed();
        self.status = format!("opened {label}");
    }

    /// Opens another KB, first asking to discard unsaved edits if there are any.
    pub fn request_open(&mut self, label: &str, path: Option<PathBuf>, source: String) {
        if self.is_dirty() {
            self.pending = Some(Pending::Open {
                label: label.to_string(),
                path,
                source,
            });
        } else {
            self.open(label, path, &source);
        }
    }

    /// Whether a “discard unsaved changes?” question is open.
    pub fn confirming(&self) -> bool {
        self.pending.is_some()
    }

    pub fn open_file(&mut self, path: &Path) -> Result<(), String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        self.request_open(&path.display().to_string(), Some(path.to_path_buf()), text);
        Ok(())
    }

    fn starts_goals(&self) -> (Vec<String>, Vec<String>) {
        let mut starts = Vec::new();
        let mut goals = Vec::new();
        for s in &self.doc.statements {
            if let Statement::Text(t) = s {
                let t = t.trim();
                let list = |r: &str| {
                    r.split(',')
                        .map(|x| x.trim().to_string())
                        .collect::<Vec<_>>()
                };
                if let Some(r) = t.strip_prefix("start ") {
                    starts.extend(list(r));
                } else if let Some(r) = t.strip_prefix("goal ") {
                    goals.extend(list(r));
                }
            }
        }
        (starts, goals)
    }

    fn diags_for(&self, item: Item) -> Vec<String> {
        self.diagnostics
            .iter()
            .filter(|(_, i)| *i == item)
            .map(|(d, _)| format!("{}: {}", d.loc, d.message))
            .collect()
    }

    /// The whole editor.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.toolbar(ui);
        if self.restored_draft {
            ui.colored_label(
                Color32::from_rgb(200, 160, 40),
                "Restored unsaved edits from the last session (the draft is kept until you save).",
            );
        }
        egui::Panel::right("kb-side")
            .default_size(340.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
            });
        egui::CentralPanel::default().show(ui, |ui| self.canvas(ui));
        self.confirm_dialog(ui.ctx());
    }

    fn toolbar(&mut self, ui: &mut egui::Ui) {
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

    pub fn delete_selected(&mut self) {
        match self.selected.take() {
            Some(Item::Node(i)) => self.edit(|d| d.delete_node(i)),
            Some(Item::Edge(i)) => self.edit(|d| d.delete_edge(i)),
            _ => {}
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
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
                && let Some(plan) = kb.plan(kb.start_index(), 1)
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

    fn fit(&mut self, area: Rect) {
        let nodes: Vec<_> = self.doc.nodes().cloned().collect();
        if nodes.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (pos2(f32::MAX, f32::MAX), pos2(f32::MIN, f32::MIN));
        for n in &nodes {
            // The node and the condition text under it.
            lo = lo.min(pos2(n.pos[0] - 60.0, n.pos[1]));
            hi = hi.max(pos2(
                n.pos[0] + node_width(&n.name) + 60.0,
                n.pos[1] + NODE_H + 30.0,
            ));
        }
        let ext = (hi - lo).max(vec2(1.0, 1.0));
        let margin = 40.0;
        let avail = (area.size() - vec2(2.0 * margin, 2.0 * margin)).max(vec2(50.0, 50.0));
        self.scale = (avail.x / ext.x).min(avail.y / ext.y).clamp(0.3, 1.5);
        let used = ext * self.scale;
        self.offset = (area.min.to_vec2() + (area.size() - used) / 2.0) - lo.to_vec2() * self.scale;
    }

    fn to_screen(&self, p: [f32; 2]) -> Pos2 {
        pos2(p[0], p[1]) * self.scale + self.offset
    }

    fn canvas(&mut self, ui: &mut egui::Ui) {
        let (bg, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
        let area = bg.rect;
        if self.fit_pending && area.width() > 10.0 {
            self.fit(area);
            self.fit_pending = false;
        }
        painter.rect_filled(area, 0.0, ui.visuals().extreme_bg_color);
        if bg.dragged() {
            self.offset += bg.drag_delta();
        }
        if bg.clicked() {
            self.selected = None;
            self.connect_from = None;
        }
        let (starts, goals) = self.starts_goals();
        let nodes: Vec<_> = self.doc.nodes().cloned().collect();
        let rects: Vec<Rect> = nodes
            .iter()
            .map(|n| {
                Rect::from_min_size(
                    self.to_screen(n.pos),
                    vec2(node_width(&n.name), NODE_H) * self.scale.max(0.6),
                )
            })
            .collect();
        let text = ui.visuals().text_color();
        // Edges first, under the nodes.
        let edges: Vec<_> = self.doc.edges().cloned().collect();
        let mut clicked_edge = None;
        for (k, e) in edges.iter().enumerate() {
            let (Some(a), Some(b)) = (
                nodes.iter().position(|n| n.name == e.from),
                nodes.iter().position(|n| n.name == e.to),
            ) else {
                continue;
            };
            let selected = self.selected == Some(Item::Edge(k));
            let bad = !self.diags_for(Item::Edge(k)).is_empty();
            let colour = if bad {
                Color32::from_rgb(220, 80, 80)
            } else if selected {
                Color32::from_rgb(90, 160, 255)
            } else {
                Color32::GRAY
            };
            // Parallel edges between the same pair fan out.
            let twin = edges[..k]
                .iter()
                .filter(|x| {
                    (x.from == e.from && x.to == e.to) || (x.from == e.to && x.to == e.from)
                })
                .count() as f32;
            let (pa, pb) = (rects[a].center(), rects[b].center());
            let dir = (pb - pa).normalized();
            let normal = vec2(-dir.y, dir.x) * (twin * 16.0);
            let start = clip(rects[a], pa, pb) + normal;
            let end = clip(rects[b], pb, pa) + normal;
            let stroke = Stroke::new(if selected { 2.5 } else { 1.5 }, colour);
            painter.line_segment([start, end], stroke);
            let tip = end;
            let back = tip - dir * 10.0;
            let side = vec2(-dir.y, dir.x) * 5.0;
            painter.add(egui::Shape::convex_polygon(
                vec![tip, back + side, back - side],
                colour,
                Stroke::NONE,
            ));
            let mid = start + (end - start) * 0.5 + vec2(-dir.y, dir.x) * 9.0;
            let label = painter.text(
                mid,
                Align2::CENTER_CENTER,
                &e.operator,
                FontId::proportional(12.0),
                if bad { colour } else { text },
            );
            let r = ui.interact(label.expand(3.0), ui.id().with(("edge", k)), Sense::click());
            r.widget_info(|| {
                egui::WidgetInfo::labeled(
                    egui::WidgetType::Button,
                    true,
                    format!("edge {}", e.operator),
                )
            });
            if r.clicked() {
                clicked_edge = Some(k);
            }
        }
        if let Some(k) = clicked_edge {
            self.selected = Some(Item::Edge(k));
            self.connect_from = None;
        }
        let mut clicked_node = None;
        let mut drag: Option<(usize, Vec2)> = None;
        let mut drag_end = false;
        for (i, (n, rect)) in nodes.iter().zip(&rects).enumerate() {
            let r = ui.interact(*rect, ui.id().with(("node", i)), Sense::click_and_drag());
            r.widget_info(|| {
                egui::WidgetInfo::labeled(
                    egui::WidgetType::Button,
                    true,
                    format!("node {}", n.name),
                )
            });
            if r.clicked() {
                clicked_node = Some(i);
            }
            if r.dragged() {
                drag = Some((i, r.drag_delta()));
            }
            if r.drag_stopped() {
                drag_end = true;
            }
            let selected = self.selected == Some(Item::Node(i));
            let bad = !self.diags_for(Item::Node(i)).is_empty();
            let fill = if goals.contains(&n.name) {
                Color32::from_rgb(96, 80, 30)
            } else if starts.contains(&n.name) {
                Color32::from_rgb(30, 80, 50)
            } else {
                ui.visuals().widgets.inactive.bg_fill
            };
            let border = if bad {
                Stroke::new(2.5, Color32::from_rgb(220, 80, 80))
            } else if selected {
                Stroke::new(2.5, Color32::from_rgb(90, 160, 255))
            } else if self.connect_from == Some(i) {
                Stroke::new(2.5, Color32::from_rgb(250, 200, 60))
            } else {
                Stroke::new(1.0, Color32::GRAY)
            };
            painter.rect(*rect, 6.0, fill, border, egui::StrokeKind::Inside);
            painter.text(
                rect.center(),
                Align2::CENTER_CENTER,
                &n.name,
                FontId::proportional(13.0),
                text,
            );
            // The condition under the node, small and wrapped.
            let wrap = (rect.width() + 120.0 * self.scale).max(140.0);
            let galley = painter.layout(
                n.condition.clone(),
                FontId::proportional((10.5 * self.scale.sqrt()).clamp(8.0, 12.0)),
                ui.visuals().weak_text_color(),
                wrap,
            );
            let at = pos2(rect.center().x - galley.size().x / 2.0, rect.bottom() + 3.0);
            painter.galley(at, galley, Color32::PLACEHOLDER);
            r.on_hover_text(&n.condition);
        }
        if let Some((i, delta)) = drag {
            let s = self.scale;
            self.dragging = true;
            self.edit_coalesced(|d| {
                if let Some(n) = d.node_mut(i) {
                    n.pos = [n.pos[0] + delta.x / s, n.pos[1] + delta.y / s];
                }
            });
        }
        if drag_end && self.dragging {
            self.dragging = false;
            self.coalescing = false;
            // Round positions once a drag ends, so files stay tidy.
            for i in 0..self.doc.node_count() {
                if let Some(n) = self.doc.node_mut(i) {
                    n.pos = [n.pos[0].round(), n.pos[1].round()];
                }
            }
            self.changed();
        }
        if let Some(i) = clicked_node {
            match self.connect_from.take() {
                Some(from) => {
                    let (f, t) = (nodes[from].name.clone(), nodes[i].name.clone());
                    let mut at = 0;
                    self.edit(|d| at = d.add_edge(&f, &t));
                    self.selected = Some(Item::Edge(at));
                }
                None => self.selected = Some(Item::Node(i)),
            }
        }
        if self.is_dirty() || self.connect_from.is_some() {
            let hint = if self.connect_from.is_some() {
                "Click the node the new edge goes to (Esc to cancel)"
            } else {
                ""
            };
            painter.text(
                area.left_bottom() + vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                hint,
                FontId::proportional(12.0),
                text,
            );
        }
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.connect_from = None;
        }
        if ui.memory(|m| m.focused().is_none()) && ui.input(|i| i.key_pressed(egui::Key::Delete)) {
            self.delete_selected();
        }
    }

    /// The “discard unsaved changes?” question for a pending open.
    fn confirm_dialog(&mut self, ctx: &egui::Context) {
        let Some(p) = self.pending.clone() else {
            return;
        };
        let mut close = false;
        egui::Modal::new(egui::Id::new("kb-discard")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("{} has unsaved edits. Discard them?", self.label));
            ui.horizontal(|ui| {
                if ui.button("Discard and continue").clicked() {
                    let Pending::Open {
                        label,
                        path,
                        source,
                    } = &p;
                    self.open(label, path.clone(), source);
                    close = true;
                }
                if ui.button("Cancel").clicked() {
                    close = true;
                }
            });
        });
        if close {
            self.pending = None;
        }
    }
}

/// Where the segment from `from` (the centre of `r`) towards `to` leaves `r`.
fn clip(r: Rect, from: Pos2, to: Pos2) -> Pos2 {
    let d = to - from;
    let tx = if d.x.abs() > 1e-3 {
        (r.width() / 2.0) / d.x.abs()
    } else {
        f32::MAX
    };
    let ty = if d.y.abs() > 1e-3 {
        (r.height() / 2.0) / d.y.abs()
    } else {
        f32::MAX
    };
    from + d * tx.min(ty).min(1.0)
}
