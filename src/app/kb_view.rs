//! The KB's state machine drawn read-only, laid out as the editor lays it out (each node at the
//! position stored in the file): the node a demo or an agent is in and the edge it is executing
//! lit, the nodes visited so far tinted. The inspector and the rollout viewer show it under their
//! picture; clicking a node asks to seek to the steps spent in it.

use crate::kb::KnowledgeBase;
use egui::{Align2, Color32, FontId, Rect, Sense, Stroke, vec2};

/// What to light up: the current node and edge (indices into the KB) and which nodes were
/// visited up to now.
#[derive(Clone, Debug, Default)]
pub struct Lit {
    pub node: Option<usize>,
    pub edge: Option<usize>,
    pub visited: Vec<bool>,
    /// The agent's belief over the nodes, when it keeps one (a bar under each node).
    pub belief: Vec<f32>,
}

/// The colour of belief (bars under the nodes, the belief lane).
pub const BELIEF: Color32 = Color32::from_rgb(90, 200, 230);

const NODE_H: f32 = 22.0;
const LIT: Color32 = Color32::from_rgb(255, 210, 70);

fn node_w(name: &str) -> f32 {
    name.len() as f32 * 7.0 + 16.0
}

/// Draws `kb` across the available width, as tall as its layout needs at that width (between
/// `min_height` and `max_height` points); returns the node clicked, if any.
pub fn kb_graph(
    ui: &mut egui::Ui,
    kb: &KnowledgeBase,
    lit: &Lit,
    (min_height, max_height): (f32, f32),
) -> Option<usize> {
    if kb.nodes.is_empty() {
        return None;
    }
    // Stored positions (a row for nodes without one), fitted into the strip.
    let raw: Vec<[f32; 2]> = kb
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| n.pos.unwrap_or([i as f32 * 200.0, 0.0]))
        .collect();
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for (p, n) in raw.iter().zip(&kb.nodes) {
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
        hi = [hi[0].max(p[0] + node_w(&n.name)), hi[1].max(p[1] + NODE_H)];
    }
    let margin = 12.0;
    let ext = vec2((hi[0] - lo[0]).max(1.0), (hi[1] - lo[1]).max(1.0));
    let width = ui.available_width().clamp(200.0, 1100.0);
    let by_width = ((width - 2.0 * margin) / ext.x).min(1.0);
    let height = (ext.y * by_width + 2.0 * margin).clamp(min_height, max_height);
    let (area, _) = ui.allocate_exact_size(vec2(width, height), Sense::hover());
    let painter = ui.painter_at(area);
    painter.rect_filled(area, 4.0, ui.visuals().extreme_bg_color);
    let scale = by_width.min((area.height() - 2.0 * margin) / ext.y);
    let used = ext * scale;
    let origin = area.min + (area.size() - used) / 2.0;
    // Node boxes keep their text size; only the layout shrinks.
    let rects: Vec<Rect> = raw
        .iter()
        .zip(&kb.nodes)
        .map(|(p, n)| {
            let c = origin
                + vec2(
                    (p[0] - lo[0]) * scale + node_w(&n.name) * scale / 2.0,
                    (p[1] - lo[1]) * scale + NODE_H * scale / 2.0,
                );
            Rect::from_center_size(c, vec2(node_w(&n.name), NODE_H))
        })
        .collect();
    let weak = ui.visuals().weak_text_color();
    let font = FontId::proportional(11.0);
    // Edges first, parallel ones fanned out.
    for (k, e) in kb.edges.iter().enumerate() {
        let (Some(a), Some(b)) = (kb.node_index(&e.from.0), kb.node_index(&e.to.0)) else {
            continue;
        };
        let twin = kb.edges[..k]
            .iter()
            .filter(|x| x.from.0 == e.from.0 && x.to.0 == e.to.0)
            .count() as f32;
        let (pa, pb) = (rects[a].center(), rects[b].center());
        let dir = (pb - pa).normalized();
        let normal = vec2(-dir.y, dir.x) * (twin * 9.0);
        let start = super::widgets::clip(rects[a], pa, pb) + normal;
        let end = super::widgets::clip(rects[b], pb, pa) + normal;
        let on = lit.edge == Some(k);
        let stroke = if on {
            Stroke::new(2.5, LIT)
        } else {
            Stroke::new(1.0, weak)
        };
        painter.line_segment([start, end], stroke);
        painter.arrow(end - dir * 8.0, dir * 8.0, stroke);
        if on {
            painter.text(
                start + (end - start) / 2.0 - vec2(0.0, 8.0),
                Align2::CENTER_BOTTOM,
                e.label(),
                font.clone(),
                LIT,
            );
        }
    }
    let mut clicked = None;
    for (i, (r, n)) in rects.iter().zip(&kb.nodes).enumerate() {
        let id = ui.id().with(("kb-node", i));
        let resp = ui
            .interact(*r, id, Sense::click())
            .on_hover_text(match lit.belief.get(i) {
                Some(b) => format!("{}: {}\nbelief {b:.3}", n.name, n.condition),
                None => format!("{}: {}", n.name, n.condition),
            });
        resp.widget_info(|| {
            egui::WidgetInfo::labeled(egui::WidgetType::Button, true, format!("node {}", n.name))
        });
        if resp.clicked() {
            clicked = Some(i);
        }
        let fill = if lit.node == Some(i) {
            LIT
        } else if lit.visited.get(i).copied().unwrap_or(false) {
            Color32::from_rgb(70, 95, 130)
        } else {
            ui.visuals().widgets.inactive.bg_fill
        };
        painter.rect_filled(*r, 4.0, fill);
        if let Some(&b) = lit.belief.get(i) {
            let bar = Rect::from_min_size(
                r.left_bottom() + vec2(0.0, 1.0),
                vec2(r.width() * b.clamp(0.0, 1.0), 3.0),
            );
            painter.rect_filled(bar, 1.0, BELIEF);
        }
        let named = |list: &[(String, _)]| list.iter().any(|(x, _)| *x == n.name);
        if named(&kb.goals) || named(&kb.starts) {
            painter.rect_stroke(
                *r,
                4.0,
                Stroke::new(1.5, ui.visuals().strong_text_color()),
                egui::StrokeKind::Inside,
            );
        }
        let text = if lit.node == Some(i) {
            Color32::BLACK
        } else {
            ui.visuals().strong_text_color()
        };
        painter.text(
            r.center(),
            Align2::CENTER_CENTER,
            &n.name,
            font.clone(),
            text,
        );
    }
    clicked
}

/// The first step at or after `from` (else the first at all) whose state is in node `node`.
pub fn seek_node(nodes: &[usize], node: usize, from: usize) -> Option<usize> {
    nodes
        .iter()
        .enumerate()
        .skip(from)
        .find(|&(_, &n)| n == node)
        .or_else(|| nodes.iter().enumerate().find(|&(_, &n)| n == node))
        .map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    #[test]
    fn seeking_a_node_goes_to_its_next_visit_then_wraps() {
        let nodes = [0, 0, 1, 1, 2, 1];
        assert_eq!(super::seek_node(&nodes, 1, 0), Some(2));
        assert_eq!(super::seek_node(&nodes, 1, 4), Some(5));
        assert_eq!(super::seek_node(&nodes, 0, 3), Some(0));
        assert_eq!(super::seek_node(&nodes, 7, 0), None);
    }
}
