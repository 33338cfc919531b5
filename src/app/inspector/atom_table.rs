//! The atoms × time table of a demo's inspection: per atom and step the perceived probability,
//! the abduced label and the ground truth, with the disagreements (the grounding errors) framed
//! in red; only the columns around the current step are drawn. Click a column to seek.

use crate::abduce::inspect::{Inspection, NO_LABEL};
use egui::{Align2, Color32, FontId, Rect, Sense, Stroke, pos2, vec2};

const NAME_W: f32 = 170.0;
const MIN_CELL_W: f32 = 16.0;
const CELL_H: f32 = 16.0;

/// Atoms × time around step `t`: fill = perceived probability (dark → blue), inner dot = abduced
/// label (green true, grey false, none), bottom bar = truth (white true), red frame = a
/// disagreement. Only the visible columns are drawn, so long demos cost what short ones do.
pub(super) fn atom_table(ui: &mut egui::Ui, r: &Inspection, t: usize) -> Option<usize> {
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
