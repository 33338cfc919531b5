//! A world to RGBA, top view in MiniGrid's look: a dark floor with grid lines, grey walls, open
//! doors, each furniture piece one outlined block over its footprint in its colour, the objects
//! of a cell as three small tiles stacked bottom (layer 0) to top (layer 2) so stacks stay
//! visible, state marks (open, on, dirty), and the agent as a red triangle.

use super::catalogue::{Kind, ability};
use super::world::{Slot, World};
use crate::domain::{Overlay, RgbaImage};

/// Pixels per cell.
pub const TILE: u32 = 24;

/// A colour per object type for small objects (their env colour is white for all of them):
/// spread over hues by the type index.
pub fn kind_rgb(kind: Kind) -> [u8; 3] {
    if kind.is_furniture() {
        return kind.info().colour.rgb();
    }
    let h = (kind.info().index as f32 * 0.618_034).fract() * 6.0;
    let (i, f) = (h.floor() as i32, h.fract());
    let (v, lo) = (235.0, 90.0);
    let (a, b) = (lo + (v - lo) * f, v - (v - lo) * f);
    let rgb = match i {
        0 => [v, a, lo],
        1 => [b, v, lo],
        2 => [lo, v, a],
        3 => [lo, b, v],
        4 => [a, lo, v],
        _ => [v, lo, b],
    };
    rgb.map(|c| c as u8)
}

fn fill(img: &mut RgbaImage, x0: u32, y0: u32, w: u32, h: u32, c: [u8; 3]) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            img.set(x, y, [c[0], c[1], c[2], 255]);
        }
    }
}

fn outline(img: &mut RgbaImage, x0: u32, y0: u32, w: u32, h: u32, c: [u8; 3]) {
    fill(img, x0, y0, w, 1, c);
    fill(img, x0, y0 + h - 1, w, 1, c);
    fill(img, x0, y0, 1, h, c);
    fill(img, x0 + w - 1, y0, 1, h, c);
}

pub fn render(w: &World) -> RgbaImage {
    let t = TILE;
    let mut img = RgbaImage::new(w.width as u32 * t, w.height as u32 * t, [0, 0, 0, 255]);
    for y in 0..w.height {
        for x in 0..w.width {
            let (px, py) = (x as u32 * t, y as u32 * t);
            outline(&mut img, px, py, t, t, [40, 40, 40]);
            match w.cell([x, y])[0].furniture {
                Slot::Wall => fill(&mut img, px, py, t, t, [100, 100, 100]),
                Slot::Door => {
                    fill(&mut img, px, py, t, t, [60, 60, 20]);
                    outline(&mut img, px + 2, py + 2, t - 4, t - 4, [255, 255, 0]);
                }
                _ => {}
            }
        }
    }
    // Furniture: a block over the footprint, darker where it is low.
    for o in w
        .objects
        .iter()
        .filter(|o| o.is_furniture() && !o.carried())
    {
        let [fw, fh] = o.size();
        let (px, py) = (o.pos[0] as u32 * t, o.pos[1] as u32 * t);
        let (pw, ph) = (fw as u32 * t, fh as u32 * t);
        let c = kind_rgb(o.kind).map(|v| (v as u32 * 3 / 5) as u8);
        fill(&mut img, px + 1, py + 1, pw - 2, ph - 2, c);
        outline(&mut img, px + 1, py + 1, pw - 2, ph - 2, kind_rgb(o.kind));
        if o.get(ability::OPEN) {
            outline(&mut img, px + 3, py + 3, pw - 6, ph - 6, [255, 255, 255]);
        }
        if o.get(ability::TOGGLED_ON) {
            fill(&mut img, px + pw - 8, py + 3, 5, 5, [255, 220, 0]);
        }
        if o.get(ability::DUSTY) || o.get(ability::STAINED) {
            fill(&mut img, px + 3, py + 3, 5, 5, [150, 110, 60]);
        }
    }
    // Objects: three slots per cell, layer 0 at the bottom.
    let slot = t / 3;
    for (i, o) in w.objects.iter().enumerate() {
        let Some(level) = w.level(i as u16) else {
            continue;
        };
        let px = o.pos[0] as u32 * t + slot / 2;
        let py = o.pos[1] as u32 * t + (2 - level as u32) * slot;
        let c = kind_rgb(o.kind);
        fill(&mut img, px + 1, py + 1, t - slot - 2, slot - 2, c);
        if o.get(ability::OPEN) || o.get(ability::TOGGLED_ON) || o.get(ability::SOAKED) {
            fill(
                &mut img,
                px + t - slot - 4,
                py + 1,
                3,
                slot - 2,
                [255, 255, 255],
            );
        }
        if o.get(ability::DUSTY) || o.get(ability::STAINED) {
            fill(&mut img, px + 1, py + 1, 3, slot - 2, [110, 70, 30]);
        }
    }
    // The agent: a triangle pointing its way (a small square of what it carries at its centre).
    let (cx, cy) = (
        w.agent[0] as f32 * t as f32 + t as f32 / 2.0,
        w.agent[1] as f32 * t as f32 + t as f32 / 2.0,
    );
    let d = super::world::dir_vec(w.dir);
    let (dx, dy) = (d[0] as f32, d[1] as f32);
    let r = t as f32 * 0.42;
    for py in 0..t {
        for px in 0..t {
            let x = w.agent[0] as f32 * t as f32 + px as f32 + 0.5 - cx;
            let y = w.agent[1] as f32 * t as f32 + py as f32 + 0.5 - cy;
            // Along the facing axis u in [-r, r], half-width shrinking toward the tip.
            let u = x * dx + y * dy;
            let v = -x * dy + y * dx;
            if u >= -r * 0.7 && u <= r && v.abs() <= (r - u) * 0.55 {
                img.set(
                    w.agent[0] as u32 * t + px,
                    w.agent[1] as u32 * t + py,
                    [255, 0, 0, 255],
                );
            }
        }
    }
    if let Some(c) = w.carrying {
        let k = kind_rgb(w.objects[c as usize].kind);
        fill(&mut img, cx as u32 - 3, cy as u32 - 3, 6, 6, k);
    }
    img
}

/// Every object's box (furniture its footprint, objects their layer's slot) and the agent.
pub fn overlay(w: &World) -> Overlay {
    let t = TILE as f32;
    let mut objects = Vec::new();
    for (i, o) in w.objects.iter().enumerate() {
        if o.carried() {
            continue;
        }
        if o.is_furniture() {
            let [fw, fh] = o.size();
            objects.push((
                i,
                [
                    o.pos[0] as f32 * t,
                    o.pos[1] as f32 * t,
                    fw as f32 * t,
                    fh as f32 * t,
                ],
            ));
        } else if let Some(level) = w.level(i as u16) {
            let s = t / 3.0;
            objects.push((
                i,
                [
                    o.pos[0] as f32 * t,
                    o.pos[1] as f32 * t + (2 - level) as f32 * s,
                    t,
                    s,
                ],
            ));
        }
    }
    Overlay {
        objects,
        agent: Some((
            [(w.agent[0] as f32 + 0.5) * t, (w.agent[1] as f32 + 0.5) * t],
            t * 0.4,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::minibehavior::{Task, Variant, generate::generate};
    use rand::SeedableRng;

    #[test]
    fn furniture_objects_walls_and_the_agent_are_drawn() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let w = generate(Task::ThrowingAwayLeftovers, Variant::Basic, &mut rng).unwrap();
        let img = render(&w);
        assert_eq!((img.width, img.height), (10 * TILE, 10 * TILE));
        let at = |x: i16, y: i16| img.get(x as u32 * TILE + TILE / 2, y as u32 * TILE + TILE / 2);
        assert_eq!(at(0, 0), [100, 100, 100, 255]);
        assert_eq!(at(w.agent[0], w.agent[1]), [255, 0, 0, 255]);
        // A hamburger's tile (top slot of its cell) has its type's colour.
        let h = w
            .objects
            .iter()
            .find(|o| o.kind == Kind::Hamburger)
            .unwrap();
        let c = kind_rgb(Kind::Hamburger);
        let px = img.get(
            h.pos[0] as u32 * TILE + TILE / 2,
            h.pos[1] as u32 * TILE + 3,
        );
        assert_eq!(px, [c[0], c[1], c[2], 255]);
    }
}
