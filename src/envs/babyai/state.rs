//! The object-centric state the learners see (as in the paper and the authors' code), the predicates
//! the env knows, and their exact truth values: *given* ones are inputs to every learner, *learned*
//! ones are what perception must recover (their truth here is for grading only).

use super::object::{Colour, ObjId, ObjType};
use super::world::{Pos, World};
use crate::domain::PredicateSpec;
use serde::{Deserialize, Serialize};

/// Position of a carried object in the state (the authors' `(-1, -1)`).
pub const CARRIED: [i32; 2] = [-1, -1];

/// One object as the learners see it: `(type, colour, state)` codes and a position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectFeature {
    pub id: ObjId,
    /// MiniGrid's `(type, colour, state)`.
    pub code: [u8; 3],
    /// `(x, y)`, or [`CARRIED`].
    pub pos: [i32; 2],
}

impl ObjectFeature {
    pub fn kind(&self) -> Option<ObjType> {
        ObjType::from_idx(self.code[0])
    }
    pub fn is_carried(&self) -> bool {
        self.pos == CARRIED
    }
}

/// The state at one step: robot `(x, y, dir)`, the carried object's code (or `(0, 0, 0)`), and one
/// entry per object (walls included), ordered by id.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectState {
    pub robot: [i32; 3],
    pub holding: [u8; 3],
    pub objects: Vec<ObjectFeature>,
}

impl ObjectState {
    pub fn of(world: &World) -> ObjectState {
        let mut objects: Vec<ObjectFeature> = world
            .grid_objects()
            .map(|(p, o)| ObjectFeature {
                id: o.id,
                code: o.encode(),
                pos: [p.x, p.y],
            })
            .chain(world.carrying.map(|o| ObjectFeature {
                id: o.id,
                code: o.encode(),
                pos: CARRIED,
            }))
            .collect();
        objects.sort_unstable_by_key(|o| o.id);
        ObjectState {
            robot: [
                world.agent_pos.x,
                world.agent_pos.y,
                world.agent_dir.0 as i32,
            ],
            holding: world.carrying.map_or([0, 0, 0], |o| o.encode()),
            objects,
        }
    }

    /// The cell the robot faces.
    pub fn front(&self) -> [i32; 2] {
        let (dx, dy) = super::world::Dir(self.robot[2] as u8).vec();
        [self.robot[0] + dx, self.robot[1] + dy]
    }
}

/// Stable object names for one episode, `type:k` (k counts objects of that type in id order), as the
/// authors name them (`wall:0`, `key:1`, …). Indexed by id.
pub fn object_names(world: &World) -> Vec<String> {
    let mut kinds: Vec<Option<ObjType>> = vec![None; world.n_ids()];
    for (_, o) in world.grid_objects() {
        kinds[o.id as usize] = Some(o.kind);
        if let Some(c) = o.contains {
            kinds[c.id as usize] = Some(c.kind);
        }
    }
    if let Some(c) = world.carrying {
        kinds[c.id as usize] = Some(c.kind);
    }
    let mut counts = [0usize; 16];
    kinds
        .iter()
        .map(|k| match k {
            Some(k) => {
                let n = counts[k.idx() as usize];
                counts[k.idx() as usize] += 1;
                format!("{}:{n}", k.name())
            }
            None => "unknown".to_string(),
        })
        .collect()
}

/// The BabyAI predicates. Arguments are indices into `ObjectState::objects`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Predicate {
    IsColour(Colour),
    IsType(ObjType),
    IsOpen,
    /// The two objects are 4-adjacent (Manhattan 1) on the grid.
    NextTo,
    Facing,
    Holding,
    HandsFree,
    /// Pose equality: the robot stands on the object's cell (keys can be walked over).
    RobotAt,
    /// Adjacency, exact from the grid (the given twin of the learned `nextto`).
    Adjacent,
    /// The cell the robot faces is empty and 4-adjacent to the object (where a put drops).
    FacingAdjacent,
    Pickable,
    Toggleable,
}

const LEARNED_TYPES: [ObjType; 5] = [
    ObjType::Key,
    ObjType::Ball,
    ObjType::Box,
    ObjType::Door,
    ObjType::Wall,
];

/// Every BabyAI predicate with its arity and kind.
pub fn predicates() -> Vec<(Predicate, PredicateSpec)> {
    let mut out = Vec::new();
    let learned = |p: Predicate, name: String, arity| {
        let reads = if arity == 1 {
            p.reads().to_vec()
        } else {
            Vec::new()
        };
        (p, PredicateSpec::learned(name, arity, reads))
    };
    let given = |p: Predicate, name: &str, arity| (p, PredicateSpec::given(name, arity));
    for c in Colour::ALL {
        out.push(learned(
            Predicate::IsColour(c),
            format!("is-{}", c.name()),
            1,
        ));
    }
    for t in LEARNED_TYPES {
        out.push(learned(Predicate::IsType(t), format!("is-{}", t.name()), 1));
    }
    out.push(learned(Predicate::IsOpen, "is-open".into(), 1));
    out.push(learned(Predicate::NextTo, "nextto".into(), 2));
    out.push(given(Predicate::Facing, "facing", 1));
    out.push(given(Predicate::Holding, "holding", 1));
    out.push(given(Predicate::HandsFree, "hands-free", 0));
    out.push(given(Predicate::RobotAt, "robot-at", 1));
    out.push(given(Predicate::Adjacent, "adjacent", 2));
    out.push(given(Predicate::FacingAdjacent, "facing-adjacent", 1));
    out.push(given(Predicate::Pickable, "pickable", 1));
    out.push(given(Predicate::Toggleable, "toggleable", 1));
    out
}

impl Predicate {
    /// Which parts of an object's `(type, colour, state)` code a learned unary predicate is about:
    /// what its classifier may read (PDSketch's `is-red = ??f(item-color)`).
    pub fn reads(self) -> [bool; 3] {
        match self {
            Predicate::IsColour(_) => [false, true, false],
            Predicate::IsType(_) => [true, false, false],
            Predicate::IsOpen => [true, false, true],
            _ => [true; 3],
        }
    }

    pub fn from_name(name: &str) -> Option<Predicate> {
        predicates()
            .into_iter()
            .find(|(_, s)| s.name == name)
            .map(|(p, _)| p)
    }

    /// The exact truth value on a state. `args` index `state.objects`; a wrong count or index is
    /// false.
    pub fn holds(self, s: &ObjectState, args: &[usize]) -> bool {
        let obj = |i: usize| args.get(i).and_then(|&a| s.objects.get(a));
        match self {
            Predicate::IsColour(c) => obj(0).is_some_and(|o| o.code[1] == c.idx()),
            Predicate::IsType(t) => obj(0).is_some_and(|o| o.code[0] == t.idx()),
            Predicate::IsOpen => {
                obj(0).is_some_and(|o| o.code[0] == ObjType::Door.idx() && o.code[2] == 0)
            }
            Predicate::NextTo | Predicate::Adjacent => match (obj(0), obj(1)) {
                (Some(a), Some(b)) => {
                    !a.is_carried()
                        && !b.is_carried()
                        && Pos::new(a.pos[0], a.pos[1]).manhattan(Pos::new(b.pos[0], b.pos[1])) == 1
                }
                _ => false,
            },
            Predicate::Facing => obj(0).is_some_and(|o| o.pos == s.front()),
            Predicate::FacingAdjacent => obj(0).is_some_and(|o| {
                let f = s.front();
                !o.is_carried()
                    && (o.pos[0] - f[0]).abs() + (o.pos[1] - f[1]).abs() == 1
                    && !s.objects.iter().any(|x| x.pos == f)
            }),
            Predicate::Holding => obj(0).is_some_and(|o| o.is_carried()),
            Predicate::HandsFree => s.holding == [0, 0, 0],
            Predicate::RobotAt => obj(0).is_some_and(|o| o.pos == [s.robot[0], s.robot[1]]),
            Predicate::Pickable => obj(0).is_some_and(|o| {
                o.kind()
                    .is_some_and(|k| k != ObjType::Wall && k != ObjType::Door)
            }),
            Predicate::Toggleable => obj(0).is_some_and(|o| o.code[0] == ObjType::Door.idx()),
        }
    }
}

/// The BabyAI domain as a KB sees it.
pub fn domain_spec() -> crate::domain::DomainSpec {
    use super::world::Action;
    crate::domain::DomainSpec {
        name: "babyai",
        predicates: predicates().into_iter().map(|(_, s)| s).collect(),
        sorts: vec![
            ("colour", Colour::ALL.iter().map(|c| c.name()).collect()),
            ("type", vec!["key", "ball", "box", "door"]),
        ],
        actions: Action::ALL.iter().map(|a| a.name()).collect(),
        // Robot (x, y, dir) and the carried object's code; objects' (type, colour, state) codes
        // and (x, y).
        scene: crate::domain::SceneSpec {
            agent_dim: 6,
            part_values: vec![11, 6, 3],
            pose_dim: 2,
            crop: None,
            part_encoding: Vec::new(),
        },
        action_values: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::babyai::object::{DoorState, Obj, RuleSet};
    use crate::envs::babyai::world::{Action, Dir};

    fn world() -> World {
        let mut w = World::walled_room(7, RuleSet::Abil);
        w.put(Pos::new(4, 3), Obj::new(ObjType::Key, Colour::Red));
        w.put(Pos::new(4, 4), Obj::new(ObjType::Ball, Colour::Blue));
        w.put(Pos::new(6, 3), Obj::door(Colour::Red, DoorState::Locked));
        w.agent_pos = Pos::new(3, 3);
        w.agent_dir = Dir(0);
        w.assign_ids();
        w
    }

    fn index_of(s: &ObjectState, kind: ObjType) -> usize {
        s.objects
            .iter()
            .position(|o| o.kind() == Some(kind))
            .unwrap()
    }

    #[test]
    fn the_state_lists_walls_and_puts_the_carried_object_at_minus_one() {
        let mut w = world();
        let s = ObjectState::of(&w);
        assert_eq!(s.objects.len(), 24 + 2); // 23 walls + 1 door + key + ball
        assert_eq!(s.robot, [3, 3, 0]);
        w.step(Action::Pickup);
        let s = ObjectState::of(&w);
        let key = &s.objects[index_of(&s, ObjType::Key)];
        assert_eq!(key.pos, CARRIED);
        assert_eq!(s.holding, [5, 0, 0]);
        // Ids, so order, survive the pickup.
        assert!(s.objects.windows(2).all(|p| p[0].id < p[1].id));
    }

    #[test]
    fn given_and_learned_predicates_follow_the_state() {
        let mut w = world();
        let s = ObjectState::of(&w);
        let (k, b, d) = (
            index_of(&s, ObjType::Key),
            index_of(&s, ObjType::Ball),
            index_of(&s, ObjType::Door),
        );
        assert!(Predicate::Facing.holds(&s, &[k]));
        assert!(!Predicate::Facing.holds(&s, &[b]));
        assert!(Predicate::HandsFree.holds(&s, &[]));
        assert!(Predicate::NextTo.holds(&s, &[k, b]));
        assert!(Predicate::IsColour(Colour::Red).holds(&s, &[k]));
        assert!(Predicate::IsType(ObjType::Door).holds(&s, &[d]));
        assert!(!Predicate::IsOpen.holds(&s, &[d]));
        w.step(Action::Forward); // walk onto the key (abil rules)
        let s = ObjectState::of(&w);
        assert!(Predicate::RobotAt.holds(&s, &[k]));
        assert!(
            !Predicate::Facing.holds(&s, &[k]),
            "standing on the key is not facing it"
        );
        w.step(Action::Left);
        w.step(Action::Left);
        w.step(Action::Pickup); // faces (3,3): empty, nothing happens
        let s = ObjectState::of(&w);
        assert!(Predicate::HandsFree.holds(&s, &[]));
        assert!(!Predicate::NextTo.holds(&s, &[k, k]));
    }

    #[test]
    fn names_are_type_and_index_within_type() {
        let names = object_names(&world());
        assert_eq!(names.iter().filter(|n| n.starts_with("wall:")).count(), 23);
        assert!(names.contains(&"key:0".to_string()) && names.contains(&"door:0".to_string()));
        assert_eq!(predicates().len(), 6 + 5 + 2 + 8);
        assert_eq!(Predicate::from_name("is-open"), Some(Predicate::IsOpen));
    }
}
