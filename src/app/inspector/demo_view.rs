//! The inspector's view of one demo: the grid at step t with the timeline scrubber, the fit
//! (cost, errors, node, operator, variable binding) at that step, the segmentation coloured by
//! operator, the atoms × time table, and the pseudo-labels at step t as text.

use super::Inspector;
use super::atom_table::atom_table;
use crate::abduce::inspect::{Inspection, NO_LABEL};
use crate::app::widgets::palette;
use crate::demos::Dataset;
use crate::domain::Domain;
use crate::kb::KnowledgeBase;
use egui::{Color32, Rect, Sense, Stroke, pos2, vec2};

impl<D: Domain> Inspector<D> {
    pub(super) fn demo_view(&mut self, ui: &mut egui::Ui, ds: &Dataset<D>) {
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
                D::mission_text(&demo.mission),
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
                // The objects the KB's variables are bound to, outlined.
                let bound: Vec<usize> = self
                    .results
                    .as_ref()
                    .and_then(|(_, res)| res.get(self.selected))
                    .map(|r| {
                        r.binding
                            .iter()
                            .copied()
                            .filter(|&o| o != crate::abduce::UNBOUND)
                            .collect()
                    })
                    .unwrap_or_default();
                self.grid.arrow = demo.actions.get(self.t).and_then(|&a| D::action_arrow(a));
                self.grid
                    .show::<D>(ui, (self.selected as u64, self.t), w, 260.0, &bound);
            }
            ui.vertical(|ui| {
                let action = demo.actions.get(self.t).map_or("—", |&a| D::action_name(a));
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
        if !r.nodes.is_empty() {
            ui.label("The KB at this step (click a node to seek to its next visit):");
            let lit = crate::app::kb_view::Lit {
                node: r.nodes.get(self.t).copied(),
                edge: r.ops.get(self.t).copied(),
                visited: visited(kb.nodes.len(), &r.nodes[..=self.t.min(r.nodes.len() - 1)]),
                belief: Vec::new(),
            };
            if let Some(n) = crate::app::kb_view::kb_graph(ui, kb, &lit, (110.0, 320.0))
                && let Some(t) = crate::app::kb_view::seek_node(&r.nodes, n, self.t + 1)
            {
                self.t = t;
                self.timeline.playing = false;
            }
        }
        if let Some(t) = segmentation_bar(ui, kb, r, self.t) {
            self.t = t;
        }
        if let Some(t) = atom_table(ui, r, self.t) {
            self.t = t;
        }
        step_table(ui, r, self.t);
    }
}

/// Which of `n` nodes occur in `nodes`.
pub(crate) fn visited(n: usize, nodes: &[usize]) -> Vec<bool> {
    let mut v = vec![false; n];
    for &k in nodes {
        if let Some(x) = v.get_mut(k) {
            *x = true;
        }
    }
    v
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
