//! The tabletop's things: Ravens' 11 colours, 2D silhouettes of the 20 kitting shapes (each
//! written as convex parts, which are also its colliders), and the objects on the table with their
//! footprints.

use serde::{Deserialize, Serialize};
use std::f32::consts::{PI, TAU};

/// Ravens' colour table (`cliport.utils.COLORS`), in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Colour {
    Blue,
    Red,
    Green,
    Orange,
    Yellow,
    Purple,
    Pink,
    Cyan,
    Brown,
    White,
    Gray,
}

impl Colour {
    pub const ALL: [Colour; 11] = [
        Colour::Blue,
        Colour::Red,
        Colour::Green,
        Colour::Orange,
        Colour::Yellow,
        Colour::Purple,
        Colour::Pink,
        Colour::Cyan,
        Colour::Brown,
        Colour::White,
        Colour::Gray,
    ];
    /// CLIPort's `TRAIN_COLORS`.
    pub const TRAIN: [Colour; 7] = [
        Colour::Blue,
        Colour::Red,
        Colour::Green,
        Colour::Yellow,
        Colour::Brown,
        Colour::Gray,
        Colour::Cyan,
    ];
    /// CLIPort's `EVAL_COLORS` (four of them never seen in training).
    pub const EVAL: [Colour; 7] = [
        Colour::Blue,
        Colour::Red,
        Colour::Green,
        Colour::Orange,
        Colour::Purple,
        Colour::Pink,
        Colour::White,
    ];

    pub fn index(self) -> usize {
        self as usize
    }
    pub fn from_index(i: usize) -> Option<Colour> {
        Colour::ALL.get(i).copied()
    }
    pub fn name(self) -> &'static str {
        COLOUR_NAMES[self as usize]
    }
    /// Ravens' RGB for the colour.
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Colour::Blue => [78, 121, 167],
            Colour::Red => [255, 87, 89],
            Colour::Green => [89, 169, 79],
            Colour::Orange => [242, 142, 43],
            Colour::Yellow => [237, 201, 72],
            Colour::Purple => [176, 122, 161],
            Colour::Pink => [255, 157, 167],
            Colour::Cyan => [118, 183, 178],
            Colour::Brown => [156, 117, 95],
            Colour::White => [255, 255, 255],
            Colour::Gray => [186, 176, 172],
        }
    }
}

pub const COLOUR_NAMES: [&str; 11] = [
    "blue", "red", "green", "orange", "yellow", "purple", "pink", "cyan", "brown", "white", "gray",
];

/// The 20 kitting shapes, numbered as Ravens' meshes `00`–`19`.
pub const SHAPE_NAMES: [&str; 20] = [
    "letter-r",
    "letter-a",
    "triangle",
    "square",
    "plus",
    "letter-t",
    "diamond",
    "pentagon",
    "rectangle",
    "flower",
    "star",
    "circle",
    "letter-g",
    "letter-v",
    "letter-e",
    "letter-l",
    "ring",
    "hexagon",
    "heart",
    "letter-m",
];

/// A kitting shape: an index into [`SHAPE_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Shape(pub u8);

impl Shape {
    pub const COUNT: usize = 20;
    pub fn name(self) -> &'static str {
        SHAPE_NAMES[self.0 as usize]
    }
    /// The rotation that maps the silhouette onto itself (Ravens' kitting symmetries); 0 for a
    /// disc or a ring, which any rotation does.
    pub fn symmetry(self) -> f32 {
        match self.0 {
            2 => TAU / 3.0,
            3 | 4 => PI / 2.0,
            6 | 8 => PI,
            7 | 9 | 10 => TAU / 5.0,
            11 | 16 => 0.0,
            17 => PI / 3.0,
            _ => TAU,
        }
    }
    /// The silhouette as convex polygons (counter-clockwise, metres, centred, about 8 cm across).
    pub fn parts(self) -> &'static [Vec<[f32; 2]>] {
        &SHAPE_PARTS.get_or_init(build_shapes)[self.0 as usize]
    }
}

static SHAPE_PARTS: std::sync::OnceLock<Vec<Vec<Vec<[f32; 2]>>>> = std::sync::OnceLock::new();

fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Vec<[f32; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn ngon(cx: f32, cy: f32, r: f32, n: usize, phase: f32) -> Vec<[f32; 2]> {
    (0..n)
        .map(|k| {
            let a = phase + TAU * k as f32 / n as f32;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect()
}

fn build_shapes() -> Vec<Vec<Vec<[f32; 2]>>> {
    let up = PI / 2.0;
    vec![
        // letter R: stem, bowl (top, right, middle bars) and leg.
        vec![
            rect(-0.03, -0.04, -0.01, 0.04),
            rect(-0.01, 0.025, 0.02, 0.04),
            rect(0.01, 0.0, 0.03, 0.04),
            rect(-0.01, 0.0, 0.02, 0.015),
            vec![[-0.005, 0.0], [0.015, -0.04], [0.035, -0.04], [0.01, 0.0]],
        ],
        // letter A: two legs and the bar.
        vec![
            vec![[-0.04, -0.04], [-0.02, -0.04], [0.01, 0.04], [-0.01, 0.04]],
            vec![[0.02, -0.04], [0.04, -0.04], [0.01, 0.04], [-0.01, 0.04]],
            rect(-0.02, -0.012, 0.02, 0.004),
        ],
        vec![vec![[-0.04, -0.035], [0.04, -0.035], [0.0, 0.035]]],
        vec![rect(-0.035, -0.035, 0.035, 0.035)],
        vec![
            rect(-0.04, -0.0125, 0.04, 0.0125),
            rect(-0.0125, -0.04, 0.0125, 0.04),
        ],
        // letter T
        vec![
            rect(-0.04, 0.02, 0.04, 0.04),
            rect(-0.01, -0.04, 0.01, 0.02),
        ],
        vec![vec![[0.0, -0.04], [0.03, 0.0], [0.0, 0.04], [-0.03, 0.0]]],
        vec![ngon(0.0, 0.0, 0.04, 5, up)],
        vec![rect(-0.04, -0.02, 0.04, 0.02)],
        // flower: a heart and five petals
        {
            let mut v = vec![ngon(0.0, 0.0, 0.016, 10, 0.0)];
            for k in 0..5 {
                let a = up + TAU * k as f32 / 5.0;
                v.push(ngon(0.026 * a.cos(), 0.026 * a.sin(), 0.014, 8, 0.0));
            }
            v
        },
        // star: a pentagon and five points
        {
            let inner = ngon(0.0, 0.0, 0.017, 5, up + PI / 5.0);
            let mut v = vec![inner.clone()];
            for k in 0..5 {
                let a = up + TAU * k as f32 / 5.0;
                let tip = [0.04 * a.cos(), 0.04 * a.sin()];
                v.push(vec![inner[k], inner[(k + 4) % 5], tip]);
            }
            v
        },
        vec![ngon(0.0, 0.0, 0.04, 16, 0.0)],
        // letter G
        vec![
            rect(-0.04, -0.04, -0.02, 0.04),
            rect(-0.02, 0.02, 0.04, 0.04),
            rect(-0.02, -0.04, 0.04, -0.02),
            rect(0.02, -0.02, 0.04, 0.005),
            rect(0.0, -0.005, 0.02, 0.005),
        ],
        // letter V
        vec![
            vec![[-0.04, 0.04], [-0.01, -0.04], [0.01, -0.04], [-0.02, 0.04]],
            vec![[0.02, 0.04], [-0.01, -0.04], [0.01, -0.04], [0.04, 0.04]],
        ],
        // letter E
        vec![
            rect(-0.035, -0.04, -0.015, 0.04),
            rect(-0.015, 0.025, 0.035, 0.04),
            rect(-0.015, -0.0075, 0.025, 0.0075),
            rect(-0.015, -0.04, 0.035, -0.025),
        ],
        // letter L
        vec![
            rect(-0.03, -0.04, -0.01, 0.04),
            rect(-0.01, -0.04, 0.03, -0.02),
        ],
        // ring: twelve segments between radii 2.4 and 4 cm
        (0..12)
            .map(|k| {
                let a0 = TAU * k as f32 / 12.0;
                let a1 = TAU * (k + 1) as f32 / 12.0;
                let (ri, ro) = (0.024, 0.04);
                vec![
                    [ri * a0.cos(), ri * a0.sin()],
                    [ro * a0.cos(), ro * a0.sin()],
                    [ro * a1.cos(), ro * a1.sin()],
                    [ri * a1.cos(), ri * a1.sin()],
                ]
            })
            .collect(),
        vec![ngon(0.0, 0.0, 0.04, 6, 0.0)],
        // heart: two lobes and a point
        vec![
            ngon(-0.018, 0.014, 0.021, 10, 0.0),
            ngon(0.018, 0.014, 0.021, 10, 0.0),
            vec![[-0.037, 0.006], [0.0, -0.04], [0.037, 0.006]],
        ],
        // letter M
        vec![
            rect(-0.04, -0.04, -0.022, 0.04),
            rect(0.022, -0.04, 0.04, 0.04),
            vec![[-0.022, 0.04], [-0.022, 0.015], [0.0, -0.012], [0.0, 0.013]],
            vec![[0.022, 0.015], [0.022, 0.04], [0.0, 0.013], [0.0, -0.012]],
        ],
    ]
}

/// What an object is. Items move (they are picked, placed and pushed); containers stay put and
/// are where items go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Kind {
    /// A 4 cm cube.
    Block,
    /// A 1 cm cube (the piles).
    SmallBlock,
    /// A kitting shape.
    Piece(Shape),
    /// A bowl (a disc of radius `half[0]`).
    Bowl,
    /// A square zone marked on the table.
    Zone,
    /// The packing tasks' brown box.
    Box,
    /// A kit board's hole of a shape.
    Hole(Shape),
    /// The kit board itself: scenery under its holes.
    Board,
}

impl Kind {
    pub fn is_item(self) -> bool {
        matches!(self, Kind::Block | Kind::SmallBlock | Kind::Piece(_))
    }
    pub fn is_container(self) -> bool {
        matches!(self, Kind::Bowl | Kind::Zone | Kind::Box | Kind::Hole(_))
    }
    pub fn shape(self) -> Option<Shape> {
        match self {
            Kind::Piece(s) | Kind::Hole(s) => Some(s),
            _ => None,
        }
    }
    /// The height a top-down height map would give it (constant per kind).
    pub fn height(self) -> f32 {
        match self {
            Kind::Block => 0.04,
            Kind::SmallBlock => 0.01,
            Kind::Piece(_) => 0.02,
            Kind::Bowl => 0.06,
            Kind::Box => 0.05,
            Kind::Zone | Kind::Hole(_) | Kind::Board => 0.001,
        }
    }
    /// Stable code for datasets and scenes.
    pub fn code(self) -> u8 {
        match self {
            Kind::Block => 0,
            Kind::SmallBlock => 1,
            Kind::Piece(_) => 2,
            Kind::Bowl => 3,
            Kind::Zone => 4,
            Kind::Box => 5,
            Kind::Hole(_) => 6,
            Kind::Board => 7,
        }
    }
    pub fn from_code(code: u8, shape: u8) -> Option<Kind> {
        let s = (shape < Shape::COUNT as u8).then_some(Shape(shape));
        Some(match code {
            0 => Kind::Block,
            1 => Kind::SmallBlock,
            2 => Kind::Piece(s?),
            3 => Kind::Bowl,
            4 => Kind::Zone,
            5 => Kind::Box,
            6 => Kind::Hole(s?),
            7 => Kind::Board,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Kind::Block => "block",
            Kind::SmallBlock => "small-block",
            Kind::Piece(_) => "piece",
            Kind::Bowl => "bowl",
            Kind::Zone => "zone",
            Kind::Box => "box",
            Kind::Hole(_) => "hole",
            Kind::Board => "board",
        }
    }
}

/// One thing on the table: its kind, colour, half extents (a bowl's radius in `half[0]`) and
/// planar pose `(x, y, yaw)` in metres and radians.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Object {
    pub kind: Kind,
    pub colour: Colour,
    pub half: [f32; 2],
    pub pose: [f32; 3],
}

/// `p` in the frame of a body at `pose`.
pub fn to_local(pose: [f32; 3], p: [f32; 2]) -> [f32; 2] {
    let (s, c) = pose[2].sin_cos();
    let (dx, dy) = (p[0] - pose[0], p[1] - pose[1]);
    [c * dx + s * dy, -s * dx + c * dy]
}

/// A local point of a body at `pose` in the table's frame.
pub fn to_world(pose: [f32; 3], q: [f32; 2]) -> [f32; 2] {
    let (s, c) = pose[2].sin_cos();
    [pose[0] + c * q[0] - s * q[1], pose[1] + s * q[0] + c * q[1]]
}

fn in_convex(poly: &[[f32; 2]], q: [f32; 2]) -> bool {
    (0..poly.len()).all(|i| {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) >= 0.0
    })
}

impl Object {
    /// The turn that leaves the object's silhouette unchanged (0: any turn, a circle or a bowl).
    pub fn symmetry(&self) -> f32 {
        match self.kind {
            Kind::Piece(s) => s.symmetry(),
            Kind::Bowl => 0.0,
            Kind::Block | Kind::SmallBlock => PI / 2.0,
            _ => TAU,
        }
    }

    /// Whether the table point `p` lies on the object's footprint.
    pub fn contains(&self, p: [f32; 2]) -> bool {
        let q = to_local(self.pose, p);
        match self.kind {
            Kind::Bowl => q[0] * q[0] + q[1] * q[1] <= self.half[0] * self.half[0],
            Kind::Piece(s) | Kind::Hole(s) => s.parts().iter().any(|part| in_convex(part, q)),
            _ => q[0].abs() <= self.half[0] && q[1].abs() <= self.half[1],
        }
    }
    /// Radius of a disc around the pose that holds the whole footprint.
    pub fn radius(&self) -> f32 {
        match self.kind {
            Kind::Bowl => self.half[0],
            _ => (self.half[0] * self.half[0] + self.half[1] * self.half[1]).sqrt(),
        }
    }
    /// The metric `zone`'s points: the object's box sampled on a 2 cm grid centred on its pose
    /// (a box under 2 cm is its centre alone), in the table's frame.
    pub fn box_points(&self) -> Vec<[f32; 2]> {
        let axis = |h: f32| {
            let n = (h / 0.01).floor() as i32 / 2;
            (-n..=n).map(|k| k as f32 * 0.02).collect::<Vec<f32>>()
        };
        let (xs, ys) = (axis(self.half[0]), axis(self.half[1]));
        let mut out = Vec::with_capacity(xs.len() * ys.len());
        for &y in &ys {
            for &x in &xs {
                out.push(to_world(self.pose, [x, y]));
            }
        }
        out
    }
    /// The pose's yaw error to `target`'s, modulo the object's symmetry.
    pub fn yaw_error(&self, target: f32) -> f32 {
        let sym = self.symmetry();
        if sym == 0.0 {
            return 0.0;
        }
        let d = (self.pose[2] - target).rem_euclid(sym);
        d.min(sym - d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shape_part_is_convex_and_counter_clockwise_within_its_box() {
        for s in 0..Shape::COUNT as u8 {
            for part in Shape(s).parts() {
                assert!(part.len() >= 3, "{}", Shape(s).name());
                for i in 0..part.len() {
                    let (a, b, c) = (
                        part[i],
                        part[(i + 1) % part.len()],
                        part[(i + 2) % part.len()],
                    );
                    let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
                    assert!(cross > 0.0, "{} is not convex CCW at {i}", Shape(s).name());
                    assert!(a[0].abs() <= 0.0401 && a[1].abs() <= 0.0401);
                }
            }
        }
    }

    #[test]
    fn box_points_and_yaw_error_by_hand() {
        let mut o = Object {
            kind: Kind::Block,
            colour: Colour::Red,
            half: [0.02, 0.02],
            pose: [0.5, 0.0, 0.0],
        };
        // A 4 cm block: -2, 0, +2 cm on each axis.
        assert_eq!(o.box_points().len(), 9);
        o.half = [0.005, 0.005];
        assert_eq!(o.box_points(), vec![[0.5, 0.0]]);
        // A block is square: 80° off is 10° off.
        o.pose[2] = 80f32.to_radians();
        assert!((o.yaw_error(0.0) - 10f32.to_radians()).abs() < 1e-5);
        // A letter has no symmetry.
        o.kind = Kind::Piece(Shape(0));
        assert!((o.yaw_error(0.0) - 80f32.to_radians()).abs() < 1e-5);
        o.kind = Kind::Piece(Shape(11));
        assert_eq!(o.yaw_error(1.0), 0.0);
    }

    #[test]
    fn contains_follows_the_pose() {
        let o = Object {
            kind: Kind::Piece(Shape(15)),
            colour: Colour::Blue,
            half: [0.04, 0.04],
            pose: [0.5, 0.1, PI],
        };
        // The L's foot is at local (+2 cm, -3 cm); turned half round it is at (-2, +3) cm.
        assert!(o.contains([0.48, 0.13]));
        assert!(!o.contains([0.48, 0.07]));
    }
}
