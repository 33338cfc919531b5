//! The top-down colour image (CLIPort's 3.125 mm/px: 160 px across `x`, 320 px along `y`, row 0
//! at `y = −0.5`, flat shading in each object's colour) and each object's 24 × 24 crop, cut from
//! it with CLIPort's box (the pose ± 0.75 of the object's size) and resized by nearest sampling.

use super::object::{Kind, Object};
use super::world::{BOUNDS, World};
use crate::domain::{Overlay, RgbaImage};

pub const PIXEL: f32 = 0.003125;
pub const WIDTH: u32 = 160;
pub const HEIGHT: u32 = 320;
pub const CROP: u32 = 24;

const TABLE: [u8; 4] = [70, 70, 76, 255];
const BOARD: [u8; 4] = [125, 125, 130, 255];
const HOLE: [u8; 4] = [35, 35, 38, 255];

/// The pixel `(col, row)` whose square holds the table point `p` (it may lie outside the image).
pub fn pixel_of(p: [f32; 2]) -> [i32; 2] {
    [
        ((p[0] - BOUNDS[0][0]) / PIXEL).floor() as i32,
        ((p[1] - BOUNDS[1][0]) / PIXEL).floor() as i32,
    ]
}

/// The table point `p` in the picture's pixel coordinates (fractional).
pub fn picture_point(p: [f32; 2]) -> [f32; 2] {
    [(p[0] - BOUNDS[0][0]) / PIXEL, (p[1] - BOUNDS[1][0]) / PIXEL]
}

/// The table point at the centre of pixel `(col, row)`.
pub fn point_of(col: u32, row: u32) -> [f32; 2] {
    [
        BOUNDS[0][0] + (col as f32 + 0.5) * PIXEL,
        BOUNDS[1][0] + (row as f32 + 0.5) * PIXEL,
    ]
}

fn fill(o: &Object) -> [u8; 4] {
    match o.kind {
        Kind::Board => BOARD,
        Kind::Hole(_) => HOLE,
        _ => {
            let [r, g, b] = o.colour.rgb();
            [r, g, b, 255]
        }
    }
}

/// Drawing order: the board, then containers, then items (the list's order within each).
fn layer(k: Kind) -> u8 {
    match k {
        Kind::Board => 0,
        Kind::Zone | Kind::Box | Kind::Hole(_) => 1,
        Kind::Bowl => 2,
        _ => 3,
    }
}

pub fn render(w: &World) -> RgbaImage {
    let mut img = RgbaImage::new(WIDTH, HEIGHT, TABLE);
    let mut order: Vec<&Object> = w.objects.iter().collect();
    order.sort_by_key(|o| layer(o.kind));
    for o in order {
        let r = o.radius();
        let lo = pixel_of([o.pose[0] - r, o.pose[1] - r]);
        let hi = pixel_of([o.pose[0] + r, o.pose[1] + r]);
        let c = fill(o);
        for row in lo[1].max(0)..=hi[1].min(HEIGHT as i32 - 1) {
            for col in lo[0].max(0)..=hi[0].min(WIDTH as i32 - 1) {
                let p = point_of(col as u32, row as u32);
                if o.contains(p) {
                    // A bowl is drawn as a ring with a lighter floor, so what lies in it shows.
                    let c = if o.kind == Kind::Bowl {
                        let d = ((p[0] - o.pose[0]).powi(2) + (p[1] - o.pose[1]).powi(2)).sqrt();
                        if d < o.half[0] - 0.008 {
                            [c[0] / 2 + 64, c[1] / 2 + 64, c[2] / 2 + 64, 255]
                        } else {
                            c
                        }
                    } else {
                        c
                    };
                    img.set(col as u32, row as u32, c);
                }
            }
        }
    }
    img
}

/// The object's crop box on the table: its pose ± 0.75 of its size (`[x0, y0, x1, y1]`).
pub fn crop_box(o: &Object) -> [f32; 4] {
    let (hx, hy) = match o.kind {
        Kind::Bowl => (o.half[0], o.half[0]),
        _ => (o.half[0], o.half[1]),
    };
    [
        o.pose[0] - 1.5 * hx,
        o.pose[1] - 1.5 * hy,
        o.pose[0] + 1.5 * hx,
        o.pose[1] + 1.5 * hy,
    ]
}

/// A `CROP × CROP` crop of `img` over `o`'s box (pixels off the table read as the table).
pub fn crop(img: &RgbaImage, o: &Object) -> RgbaImage {
    let [x0, y0, x1, y1] = crop_box(o);
    let mut out = RgbaImage::new(CROP, CROP, TABLE);
    for r in 0..CROP {
        for c in 0..CROP {
            let p = [
                x0 + (c as f32 + 0.5) / CROP as f32 * (x1 - x0),
                y0 + (r as f32 + 0.5) / CROP as f32 * (y1 - y0),
            ];
            let [px, py] = pixel_of(p);
            if px >= 0 && py >= 0 && (px as u32) < WIDTH && (py as u32) < HEIGHT {
                out.set(c, r, img.get(px as u32, py as u32));
            }
        }
    }
    out
}

pub fn overlay(w: &World) -> Overlay {
    Overlay {
        objects: w
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.kind != Kind::Board)
            .map(|(i, o)| {
                let r = o.radius();
                let x = (o.pose[0] - r - BOUNDS[0][0]) / PIXEL;
                let y = (o.pose[1] - r - BOUNDS[1][0]) / PIXEL;
                (i, [x, y, 2.0 * r / PIXEL, 2.0 * r / PIXEL])
            })
            .collect(),
        agent: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::tabletop::object::Colour;

    #[test]
    fn a_block_is_drawn_where_its_pose_says_and_its_crop_centres_it() {
        let o = Object {
            kind: Kind::Block,
            colour: Colour::Red,
            half: [0.02, 0.02],
            pose: [0.5, 0.0, 0.0],
        };
        let w = World { objects: vec![o] };
        let img = render(&w);
        assert_eq!((img.width, img.height), (WIDTH, HEIGHT));
        let [c, r] = pixel_of([0.5, 0.0]);
        assert_eq!(img.get(c as u32, r as u32), [255, 87, 89, 255]);
        assert_eq!(img.get(0, 0), TABLE);
        // 2.5 cm off its centre is table.
        let [c, r] = pixel_of([0.525, 0.0]);
        assert_eq!(img.get(c as u32, r as u32), TABLE);
        let k = crop(&img, &o);
        assert_eq!(k.get(12, 12), [255, 87, 89, 255]);
        // The crop's corner is 3 cm off in x and y: table.
        assert_eq!(k.get(0, 0), TABLE);
    }
}
