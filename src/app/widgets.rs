//! Small pieces the panels share: a domain's rendered world (a texture cached per state, with
//! chosen objects outlined), a play/step timeline, colours for operators.

use crate::domain::Domain;
use egui::{Color32, Stroke, TextureHandle, TextureOptions};

/// A world drawn by its domain's renderer once per (owner, step) and kept as a texture.
#[derive(Default)]
pub struct GridView {
    key: Option<(u64, usize)>,
    tex: Option<TextureHandle>,
    /// Screen points per picture pixel, and the picture's corner, as last shown.
    placed: Option<(f32, egui::Pos2)>,
    /// The next action's reach (`Domain::action_arrow`, picture pixels), drawn over the picture.
    pub arrow: Option<([f32; 2], [f32; 2])>,
}

impl GridView {
    /// Shows `world` at most `side` pixels on its longer edge, the objects in `outlined` (ids)
    /// framed; `key` identifies the state so the texture is rebuilt only when the state changes.
    pub fn show<D: Domain>(
        &mut self,
        ui: &mut egui::Ui,
        key: (u64, usize),
        world: &D::World,
        side: f32,
        outlined: &[usize],
    ) -> egui::Response {
        if self.key != Some(key) || self.tex.is_none() {
            let img = D::render(world);
            let color = egui::ColorImage::from_rgba_unmultiplied(
                [img.width as usize, img.height as usize],
                &img.pixels,
            );
            match &mut self.tex {
                Some(t) => t.set(color, TextureOptions::NEAREST),
                None => {
                    self.tex = Some(
                        ui.ctx()
                            .load_texture("grid", color, TextureOptions::NEAREST),
                    )
                }
            }
            self.key = Some(key);
        }
        let tex = self.tex.as_ref().expect("set above");
        let [w, h] = tex.size();
        let s = side / w.max(h) as f32;
        let resp = ui.add(
            egui::Image::new((tex.id(), egui::vec2(w as f32 * s, h as f32 * s)))
                .sense(egui::Sense::click()),
        );
        self.placed = Some((s, resp.rect.min));
        if let Some((a, b)) = self.arrow {
            let origin = resp.rect.min;
            let from = origin + egui::vec2(a[0] * s, a[1] * s);
            let to = origin + egui::vec2(b[0] * s, b[1] * s);
            ui.painter_at(resp.rect).arrow(
                from,
                to - from,
                Stroke::new(2.5, Color32::from_rgb(250, 250, 250)),
            );
        }
        if !outlined.is_empty() {
            let origin = resp.rect.min;
            let painter = ui.painter_at(resp.rect);
            for (id, [x, y, bw, bh]) in D::overlay(world).objects {
                if outlined.contains(&id) {
                    let r = egui::Rect::from_min_size(
                        origin + egui::vec2(x * s, y * s),
                        egui::vec2(bw * s, bh * s),
                    );
                    painter.rect_stroke(
                        r.shrink(1.0),
                        2.0,
                        Stroke::new(2.5, Color32::from_rgb(255, 230, 60)),
                        egui::StrokeKind::Inside,
                    );
                }
            }
        }
        resp
    }
}

impl GridView {
    /// The object of `world` (its id, by the domain's overlay boxes) under the screen point `pos`
    /// of the picture last shown; the smallest box wins (an item on a table).
    pub fn object_at<D: Domain>(&self, world: &D::World, pos: egui::Pos2) -> Option<usize> {
        let (s, origin) = self.placed?;
        let p = (pos - origin) / s;
        D::overlay(world)
            .objects
            .into_iter()
            .filter(|(_, [x, y, w, h])| p.x >= *x && p.y >= *y && p.x < x + w && p.y < y + h)
            .min_by(|a, b| (a.1[2] * a.1[3]).total_cmp(&(b.1[2] * b.1[3])))
            .map(|(id, _)| id)
    }
}

/// Where the segment from `from` (the centre of `r`) towards `to` leaves `r`: where an edge of
/// a graph drawing meets its node's box.
pub fn clip(r: egui::Rect, from: egui::Pos2, to: egui::Pos2) -> egui::Pos2 {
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

/// A step scrubber with play/pause and single steps. `t` is in `0..n`. Returns true if `t`
/// changed.
pub struct Timeline {
    pub playing: bool,
    last: f64,
    /// Steps per second while playing.
    pub speed: f32,
    restart: bool,
}

impl Default for Timeline {
    fn default() -> Timeline {
        Timeline {
            playing: false,
            last: 0.0,
            speed: 4.0,
            restart: false,
        }
    }
}

impl Timeline {
    /// Starts playing; the first step comes one period after the next frame.
    pub fn play(&mut self) {
        self.playing = true;
        self.restart = true;
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, t: &mut usize, n: usize) -> bool {
        let before = *t;
        let last = n.saturating_sub(1);
        if self.restart {
            self.restart = false;
            self.last = ui.input(|i| i.time);
        }
        ui.horizontal(|ui| {
            if ui.button("⏮").on_hover_text("First step").clicked() {
                *t = 0;
            }
            if ui.button("◀").on_hover_text("Step back").clicked() {
                *t = t.saturating_sub(1);
            }
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.button(play).clicked() {
                self.playing = !self.playing;
                if self.playing && *t >= last {
                    *t = 0;
                }
                self.last = ui.input(|i| i.time);
            }
            if ui.button("▶").on_hover_text("Step forward").clicked() {
                *t = (*t + 1).min(last);
            }
            if ui.button("⏭").on_hover_text("Last step").clicked() {
                *t = last;
            }
            let mut v = *t;
            ui.add(egui::Slider::new(&mut v, 0..=last).text("step"));
            *t = v;
        });
        if self.playing {
            let now = ui.input(|i| i.time);
            if now - self.last >= 1.0 / self.speed as f64 {
                self.last = now;
                if *t < last {
                    *t += 1;
                } else {
                    self.playing = false;
                }
            }
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f32(1.0 / self.speed));
        }
        *t = (*t).min(last);
        *t != before
    }
}

/// A distinct, stable colour per index (operators in the segmentation bar).
pub fn palette(i: usize) -> Color32 {
    const P: [Color32; 12] = [
        Color32::from_rgb(86, 150, 220),
        Color32::from_rgb(230, 150, 60),
        Color32::from_rgb(110, 190, 100),
        Color32::from_rgb(200, 90, 160),
        Color32::from_rgb(160, 130, 220),
        Color32::from_rgb(220, 200, 80),
        Color32::from_rgb(90, 200, 200),
        Color32::from_rgb(200, 110, 90),
        Color32::from_rgb(150, 150, 150),
        Color32::from_rgb(40, 120, 90),
        Color32::from_rgb(240, 120, 170),
        Color32::from_rgb(120, 90, 40),
    ];
    P[i % P.len()]
}
