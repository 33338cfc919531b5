//! The editor's graph canvas: nodes drawn at the positions stored in the file (start and goal
//! nodes tinted, each condition wrapped under its node), edges as arrows labelled with their
//! operator (parallel ones fanned out), problems in red; and its interaction: select by clicking,
//! drag nodes to move them (one undo step per drag), drag the background to pan, connect two nodes
//! with a new edge, fit the view, delete with the Delete key.

use super::KbEditor;
use crate::app::kb_doc::{Item, Statement};
use crate::app::widgets::clip;
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Vec2, pos2, vec2};

const NODE_H: f32 = 34.0;

fn node_width(name: &str) -> f32 {
    (name.len() as f32 * 7.5 + 24.0).max(80.0)
}

impl KbEditor {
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

    pub(super) fn canvas(&mut self, ui: &mut egui::Ui) {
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
}
