//! Rendering a world to an RGBA image, in MiniGrid's visual style: shapes drawn per tile from
//! normalised coordinates (`fill_coords` with point-in-shape tests).

use super::object::{DoorState, Obj, ObjType};
use super::world::World;
use crate::domain::RgbaImage;

/// Default tile size in pixels.
pub const TILE: u32 = 32;

const BLACK: [u8; 3] = [0, 0, 0];
const GRID_LINE: [u8; 3] = [60, 60, 60];

/// Renders the whole grid, the agent and what it carries (drawn small in the agent's tile).
pub fn render(world: &World, tile: u32) -> RgbaImage {
    let tile = tile.max(8);
    let mut img = RgbaImage::new(
        world.width as u32 * tile,
        world.height as u32 * tile,
        [0, 0, 0, 255],
    );
    for (p, o) in world.grid_objects() {
        draw_tile(
            &mut img,
            p.x as u32 * tile,
            p.y as u32 * tile,
            tile,
            |u, v| shade_object(o, u, v),
        );
    }
    let (ax, ay) = (
        world.agent_pos.x as u32 * tile,
        world.agent_pos.y as u32 * tile,
    );
    let dir = world.agent_dir.0;
    draw_tile(&mut img, ax, ay, tile, |u, v| {
        // Rotate (u, v) so the triangle points along the facing direction.
        let (ru, rv) = match dir {
            0 => (u, v),
            1 => (v, 1.0 - u),
            2 => (1.0 - u, 1.0 - v),
            _ => (1.0 - v, u),
        };
        in_triangle((ru, rv), (0.12, 0.19), (0.87, 0.50), (0.12, 0.81)).then_some([255, 0, 0])
    });
    if let Some(c) = world.carrying {
        // A half-size icon in the tile's top-left corner.
        draw_tile(&mut img, ax, ay, tile, |u, v| {
            (u < 0.5 && v < 0.5)
                .then(|| shade_object(&c, u * 2.0, v * 2.0))
                .flatten()
        });
    }
    // Grid lines.
    for y in 0..img.height {
        for x in 0..img.width {
            if x % tile == 0 || y % tile == 0 {
                let [r, g, b] = GRID_LINE;
                img.set(x, y, [r, g, b, 255]);
            }
        }
    }
    img
}

/// Calls `shade(u, v)` with pixel centres in `[0, 1)²` for one tile; `None` keeps the pixel.
fn draw_tile(
    img: &mut RgbaImage,
    x0: u32,
    y0: u32,
    tile: u32,
    shade: impl Fn(f32, f32) -> Option<[u8; 3]>,
) {
    for dy in 0..tile {
        for dx in 0..tile {
            let (u, v) = (
                (dx as f32 + 0.5) / tile as f32,
                (dy as f32 + 0.5) / tile as f32,
            );
            if let Some([r, g, b]) = shade(u, v) {
                img.set(x0 + dx, y0 + dy, [r, g, b, 255]);
            }
        }
    }
}

fn in_rect(u: f32, v: f32, u0: f32, u1: f32, v0: f32, v1: f32) -> bool {
    u >= u0 && u <= u1 && v >= v0 && v <= v1
}
fn in_circle(u: f32, v: f32, cu: f32, cv: f32, r: f32) -> bool {
    (u - cu).powi(2) + (v - cv).powi(2) <= r * r
}
fn in_triangle(p: (f32, f32), a: (f32, f32), b: (f32, f32), c: (f32, f32)) -> bool {
    let s = |p: (f32, f32), q: (f32, f32), r: (f32, f32)| {
        (p.0 - r.0) * (q.1 - r.1) - (q.0 - r.0) * (p.1 - r.1)
    };
    let (d1, d2, d3) = (s(p, a, b), s(p, b, c), s(p, c, a));
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}
fn dim(c: [u8; 3], f: f32) -> [u8; 3] {
    c.map(|x| (x as f32 * f) as u8)
}

/// The colour of pixel `(u, v)` of an object's tile, or `None` for background.
fn shade_object(o: &Obj, u: f32, v: f32) -> Option<[u8; 3]> {
    let c = o.colour.rgb();
    match o.kind {
        ObjType::Wall => Some(c),
        ObjType::Floor => in_rect(u, v, 0.03, 0.97, 0.03, 0.97).then_some(dim(c, 0.5)),
        ObjType::Goal => Some(c),
        ObjType::Lava => {
            // Orange with dark waves.
            let wave = (0..3).any(|i| {
                let y = 0.3 + 0.2 * i as f32 + 0.03 * (u * 20.0).sin();
                (v - y).abs() < 0.03
            });
            Some(if wave { BLACK } else { [255, 128, 0] })
        }
        ObjType::Door => match o.door {
            DoorState::Open => (in_rect(u, v, 0.88, 1.0, 0.0, 1.0)
                && !in_rect(u, v, 0.92, 0.96, 0.04, 0.96))
            .then_some(c),
            DoorState::Closed => {
                let frame = !in_rect(u, v, 0.04, 0.96, 0.04, 0.96);
                let inner =
                    in_rect(u, v, 0.08, 0.92, 0.08, 0.92) && !in_rect(u, v, 0.12, 0.88, 0.12, 0.88);
                let handle = in_circle(u, v, 0.75, 0.5, 0.08);
                Some(if frame || inner || handle { c } else { BLACK })
            }
            DoorState::Locked => {
                let frame = !in_rect(u, v, 0.06, 0.94, 0.06, 0.94);
                let slot = in_rect(u, v, 0.52, 0.75, 0.50, 0.56);
                Some(if frame || slot {
                    c
                } else if in_rect(u, v, 0.06, 0.94, 0.06, 0.94) {
                    dim(c, 0.45)
                } else {
                    BLACK
                })
            }
        },
        ObjType::Key => {
            let shaft = in_rect(u, v, 0.50, 0.63, 0.31, 0.88);
            let teeth =
                in_rect(u, v, 0.38, 0.50, 0.59, 0.66) || in_rect(u, v, 0.38, 0.50, 0.81, 0.88);
            let ring = in_circle(u, v, 0.56, 0.28, 0.19) && !in_circle(u, v, 0.56, 0.28, 0.064);
            (shaft || teeth || ring).then_some(c)
        }
        ObjType::Ball => in_circle(u, v, 0.5, 0.5, 0.31).then_some(c),
        ObjType::Box => {
            let outer = in_rect(u, v, 0.12, 0.88, 0.12, 0.88);
            let inner = in_rect(u, v, 0.18, 0.82, 0.18, 0.82);
            let lid = in_rect(u, v, 0.16, 0.84, 0.47, 0.53);
            (outer && (!inner || lid)).then_some(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::babyai::object::{Colour, RuleSet};
    use crate::envs::babyai::world::{Dir, Pos};

    #[test]
    fn objects_and_the_agent_show_in_their_colours() {
        let mut w = World::walled_room(5, RuleSet::Abil);
        w.put(Pos::new(3, 1), Obj::new(ObjType::Ball, Colour::Blue));
        w.agent_pos = Pos::new(1, 2);
        w.agent_dir = Dir(0);
        let img = render(&w, 32);
        assert_eq!((img.width, img.height), (160, 160));
        assert_eq!(
            img.get(16 + 32 * 3, 16 + 32),
            [0, 0, 255, 255],
            "ball centre is blue"
        );
        assert_eq!(img.get(16, 16), [100, 100, 100, 255], "walls are grey");
        assert_eq!(img.get(32 + 14, 64 + 16), [255, 0, 0, 255], "agent is red");
        assert_eq!(
            img.get(32 * 2 + 16, 32 * 2 + 16),
            [0, 0, 0, 255],
            "floor is black"
        );
        let png = img.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
