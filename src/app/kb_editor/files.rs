//! The editor's files: the autosaved draft (restored on start, rewritten after every edit,
//! removed once the document matches its file again), atomic saves, opening another KB, and the
//! “discard unsaved changes?” question an open asks first when there are unsaved edits.

use super::{KbEditor, Pending};
use crate::app::kb_doc::KbDoc;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What the draft file holds: the edited source and the file it belongs to.
#[derive(Serialize, Deserialize)]
struct Draft {
    path: Option<PathBuf>,
    label: String,
    source: String,
}

impl KbEditor {
    pub(super) fn restore_draft(&mut self) {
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

    /// Writes (or removes) the draft so that it always matches the unsaved document.
    pub(super) fn autosave(&mut self) {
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

    /// The “discard unsaved changes?” question for a pending open.
    pub(super) fn confirm_dialog(&mut self, ctx: &egui::Context) {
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
