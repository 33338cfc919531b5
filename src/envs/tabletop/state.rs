//! What the learners see of the table: per object its kind, colour and shape codes, its pose in
//! CLIPort's 10-number layout `(x, y, z, quaternion, dims)` and its 24 × 24 crop; the domain's
//! predicates (colours and shapes learned; `item`, `container` and `in` given, exact geometry)
//! with the exact truth of each.

use super::object::{COLOUR_NAMES, Colour, Kind, Object, SHAPE_NAMES, Shape};
use super::tasks::placed_in;
use super::world::World;
use crate::domain::{DomainSpec, PartEncoding, PredicateSpec, RgbaImage, SceneSpec};

/// The state at one step: the objects as they lie and each one's crop of the top-down image.
#[derive(Clone, Debug, PartialEq)]
pub struct TtState {
    pub objects: Vec<Object>,
    pub crops: Vec<RgbaImage>,
}

impl TtState {
    pub fn of(w: &World) -> TtState {
        let img = super::render::render(w);
        TtState {
            objects: w.objects.clone(),
            crops: w
                .objects
                .iter()
                .map(|o| super::render::crop(&img, o))
                .collect(),
        }
    }
    /// `(kind, colour, shape)` codes: the colour `0` for the kit's board and holes, which have
    /// none; the shape `0` for no shape, else its index plus one.
    pub fn code(o: &Object) -> [u16; 3] {
        let colour = match o.kind {
            Kind::Board | Kind::Hole(_) => 0,
            _ => o.colour.index() as u16 + 1,
        };
        [
            o.kind.code() as u16,
            colour,
            o.kind.shape().map_or(0, |s| s.0 as u16 + 1),
        ]
    }
    /// CLIPort's pose vector: position (z the kind's half height), the yaw as a quaternion about
    /// z, and the size.
    pub fn pose(o: &Object) -> Vec<f32> {
        let h = o.kind.height();
        let (s, c) = (o.pose[2] / 2.0).sin_cos();
        let (w, d) = match o.kind {
            Kind::Bowl => (2.0 * o.half[0], 2.0 * o.half[0]),
            _ => (2.0 * o.half[0], 2.0 * o.half[1]),
        };
        vec![o.pose[0], o.pose[1], h / 2.0, 0.0, 0.0, s, c, w, d, h]
    }
}

/// A predicate of the domain and how its truth is read off a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pred {
    Colour(Colour),
    Shape(Shape),
    Item,
    Container,
    In,
}

pub fn predicates() -> Vec<(Pred, PredicateSpec)> {
    let mut v = Vec::new();
    for (k, name) in COLOUR_NAMES.iter().enumerate() {
        v.push((
            Pred::Colour(Colour::ALL[k]),
            PredicateSpec::learned(format!("is-{name}"), 1, vec![false, true, false]),
        ));
    }
    for (k, name) in SHAPE_NAMES.iter().enumerate() {
        v.push((
            Pred::Shape(Shape(k as u8)),
            PredicateSpec::learned(format!("is-{name}"), 1, vec![false, false, true]),
        ));
    }
    v.push((Pred::Item, PredicateSpec::given("item", 1)));
    v.push((Pred::Container, PredicateSpec::given("container", 1)));
    v.push((Pred::In, PredicateSpec::given("in", 2)));
    v
}

impl Pred {
    pub fn holds(self, s: &TtState, args: &[usize]) -> bool {
        let a = |k: usize| args.get(k).and_then(|&o| s.objects.get(o));
        match (self, a(0), a(1)) {
            (Pred::Colour(c), Some(o), _) => {
                !matches!(o.kind, Kind::Board | Kind::Hole(_)) && o.colour == c
            }
            (Pred::Shape(sh), Some(o), _) => o.kind.shape() == Some(sh),
            (Pred::Item, Some(o), _) => o.kind.is_item(),
            (Pred::Container, Some(o), _) => o.kind.is_container(),
            (Pred::In, Some(o), Some(c)) => placed_in(o, c),
            _ => false,
        }
    }
}

/// No agent on the table; objects `(kind, colour, shape)` codes, the 10-number pose and a crop.
pub fn scene_spec() -> SceneSpec {
    SceneSpec {
        agent_dim: 1,
        part_values: vec![8, Colour::ALL.len() + 1, Shape::COUNT + 1],
        pose_dim: 10,
        crop: Some((super::render::CROP, super::render::CROP)),
        part_encoding: vec![
            PartEncoding::OneHot,
            PartEncoding::OneHot,
            PartEncoding::OneHot,
        ],
    }
}

pub fn domain_spec() -> DomainSpec {
    DomainSpec {
        name: "tabletop",
        predicates: predicates().into_iter().map(|(_, s)| s).collect(),
        sorts: vec![
            ("colour", COLOUR_NAMES.to_vec()),
            ("shape", SHAPE_NAMES.to_vec()),
        ],
        actions: super::world::Action::NAMES.to_vec(),
        scene: scene_spec(),
        action_values: super::world::Action::LEARNER_VALUES,
    }
}
