//! The KB editor: the state machine drawn as a graph (nodes at the positions stored in the file),
//! a side panel to edit the selected node or edge, live validation with `abil kb check`'s
//! diagnostics, undo/redo, atomic saves, and an autosaved draft so an unsaved edit survives a
//! crash or a quit.

mod canvas;
mod files;
mod side_panel;
mod toolbar;

use super::kb_doc::{Item, KbDoc};
use crate::kb::{Diagnostic, KnowledgeBase};
use egui::{Color32, Vec2, vec2};
use std::path::PathBuf;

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

    pub fn delete_selected(&mut self) {
        match self.selected.take() {
            Some(Item::Node(i)) => self.edit(|d| d.delete_node(i)),
            Some(Item::Edge(i)) => self.edit(|d| d.delete_edge(i)),
            _ => {}
        }
    }
}
