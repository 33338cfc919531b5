//! What the learners see: one item per object (furniture with its footprint, not one item per
//! cell and layer as the authors' state has: a cabinet is one item here, 18 there), plus the open
//! doors; stable `type_k` names; the domain's predicates with the exact truth of each on a state
//! (given ones are inputs, learned ones are for grading).

use super::catalogue::{Kind, N_TYPE_INDICES, ability};
use super::world::{CARRIED, ObjId, Pos, World, dir_vec};
use crate::domain::{DomainSpec, PartEncoding, PredicateSpec, SceneSpec};

/// One object as the learners' state holds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Item {
    pub kind: Kind,
    pub colour: u8,
    /// Top-left cell; [`CARRIED`] while carried.
    pub pos: Pos,
    /// The object slot's layer; -1 for furniture, doors and a carried object.
    pub level: i8,
    pub states: u8,
    pub inside_of: Option<ObjId>,
}

impl Item {
    pub fn size(&self) -> [i16; 2] {
        match self.kind.info().furniture {
            Some(f) if self.kind != Kind::Door => [f.width as i16, f.height as i16],
            _ => [1, 1],
        }
    }
    pub fn covers(&self, p: Pos) -> bool {
        if self.pos == CARRIED {
            return p == CARRIED;
        }
        let [w, h] = self.size();
        p[0] >= self.pos[0]
            && p[1] >= self.pos[1]
            && p[0] < self.pos[0] + w
            && p[1] < self.pos[1] + h
    }
    /// Its highest slot in a cell's order `[f0, o0, f1, o1, f2, o2]`.
    fn highest_slot(&self) -> i32 {
        match self.kind.info().furniture {
            Some(f) => 2 * (7 - f.layers.leading_zeros() as i32),
            None => 2 * self.level as i32 + 1,
        }
    }
}

/// The state at one step: the agent and every object (the env's instances in order, then the
/// doors).
#[derive(Clone, Debug, PartialEq)]
pub struct MbState {
    pub agent: Pos,
    pub dir: u8,
    pub carrying: Option<ObjId>,
    pub items: Vec<Item>,
    /// The layers of the front cell that `drop_k` would put an object on (bit k = layer k): the
    /// env's `Drop.drop_dims` there, which depends on walls and stacks the items alone do not
    /// tell.
    pub front_drops: u8,
    /// `drop_in` at the front cell would put an object in (the env's `DropIn.drop_dims` there is
    /// not empty): a sink cell already holding a plant takes no other.
    pub front_takes_in: bool,
}

impl MbState {
    pub fn of(w: &World) -> MbState {
        let mut items: Vec<Item> = w
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| Item {
                kind: o.kind,
                colour: o.colour.index(),
                pos: o.pos,
                level: w.level(i as ObjId).map_or(-1, |l| l as i8),
                states: o.states,
                inside_of: o.inside_of,
            })
            .collect();
        items.extend(w.doors.iter().map(|&pos| Item {
            kind: Kind::Door,
            colour: Kind::Door.info().colour.index(),
            pos,
            level: -1,
            states: 0,
            inside_of: None,
        }));
        let front_drops = w
            .drop_levels(w.front())
            .into_iter()
            .fold(0u8, |bits, l| bits | 1 << l);
        MbState {
            agent: w.agent,
            dir: w.dir,
            carrying: w.carrying,
            items,
            front_drops,
            front_takes_in: !w.drop_in_levels(w.front()).is_empty(),
        }
    }
    pub fn front(&self) -> Pos {
        let d = dir_vec(self.dir);
        [self.agent[0] + d[0], self.agent[1] + d[1]]
    }
    fn carried(&self, o: usize) -> bool {
        self.items[o].pos == CARRIED
    }
    /// `onTop(a, b)` from the items alone: `b` covers `a`'s cell and `a`'s highest slot there is
    /// above `b`'s.
    pub fn on_top(&self, a: usize, b: usize) -> bool {
        let (ia, ib) = (&self.items[a], &self.items[b]);
        a != b
            && !self.carried(a)
            && ia.kind != Kind::Door
            && ib.kind != Kind::Door
            && ib.covers(ia.pos)
            && ia.highest_slot() > ib.highest_slot()
    }
    pub fn inside(&self, a: usize, b: usize) -> bool {
        a != b && self.items[a].inside_of == Some(b as ObjId)
    }
    /// `atsamelocation`: shared cells (doors have no footprint, so never).
    pub fn same_location(&self, a: usize, b: usize) -> bool {
        let (ia, ib) = (&self.items[a], &self.items[b]);
        if a == b || ia.kind == Kind::Door || ib.kind == Kind::Door {
            return false;
        }
        let [w, h] = ia.size();
        (0..w).any(|dx| (0..h).any(|dy| ib.covers([ia.pos[0] + dx, ia.pos[1] + dy])))
    }
    /// `nextto`: bounding boxes edge-adjacent; carried objects next to nothing.
    pub fn next_to(&self, a: usize, b: usize) -> bool {
        let (ia, ib) = (&self.items[a], &self.items[b]);
        if a == b || self.carried(a) || self.carried(b) {
            return false;
        }
        super::world::boxes_touch(ia.pos, ia.size(), ib.pos, ib.size())
    }

    /// The agent faces it: it covers the front cell (and is not carried).
    pub fn facing(&self, o: usize) -> bool {
        !self.carried(o) && self.items[o].covers(self.front())
    }
    /// The learners' state code: the abilities' values as bits.
    pub fn code(&self, o: usize) -> [u16; 3] {
        let i = &self.items[o];
        [i.kind.info().index as u16, i.colour as u16, i.states as u16]
    }
}

/// A domain predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pred {
    /// `is-<type>`: learned from the type part.
    Type(Kind),
    /// `is-furniture`.
    Furniture,
    /// `is-tool`: a cleaning tool (rag, towel).
    Tool,
    /// `is-reading`: a book or a hardback.
    Reading,
    /// `is-collect`: the things Collect misplaced items gathers (gym shoe, necklace, notebook,
    /// sock): a task role, learned like a type.
    Collect,
    /// An ability's value (`is-open`, `is-toggled-on`, …): learned from the state part.
    State(u8),
    Facing,
    Holding,
    HandsFree,
    OnTop,
    Inside,
    SameLocation,
    NextTo,
    /// The cell in front of the agent is next to the object: what dropping there would make the
    /// dropped object (`nextto` after `drop_0`).
    FrontNextTo,
    /// The object lies at level 0, 1 or 2 of its cell (`at-low`, `at-mid`, `at-top`): the level
    /// `pickup_k` reaches (the authors' `item-height`).
    Level(i8),
    /// The cell in front of the agent has room at level 0, 1 or 2 (`front-free-low`, `-mid`,
    /// `-top`): `drop_k` there puts the carried object down (a shelf cell already holding a book
    /// does not take another).
    FrontFree(i8),
    /// The furniture in front of the agent has room inside at that cell (`front-free-in`):
    /// `drop_in` there puts the carried object in.
    FrontFreeIn,
}

/// The predicate's name in KBs.
pub fn type_predicate(kind: Kind) -> String {
    format!("is-{}", kind.name().replace('_', "-"))
}

const STATE_PREDICATES: [(&str, u8); 7] = [
    ("is-cooked", ability::COOKED),
    ("is-dusty", ability::DUSTY),
    ("is-frozen", ability::FROZEN),
    ("is-open", ability::OPEN),
    ("is-sliced", ability::SLICED),
    ("is-soaked", ability::SOAKED),
    ("is-stained", ability::STAINED),
];

/// Every predicate with its spec, in the spec's order.
pub fn predicates() -> Vec<(Pred, PredicateSpec)> {
    let ty = vec![true, false, false];
    let st = vec![false, false, true];
    let mut v: Vec<(Pred, PredicateSpec)> = Kind::ALL
        .iter()
        .filter(|&&k| k != Kind::Wall)
        .map(|&k| {
            (
                Pred::Type(k),
                PredicateSpec::learned(type_predicate(k), 1, ty.clone()),
            )
        })
        .collect();
    v.push((
        Pred::Furniture,
        PredicateSpec::learned("is-furniture", 1, ty.clone()),
    ));
    v.push((Pred::Tool, PredicateSpec::learned("is-tool", 1, ty.clone())));
    v.push((
        Pred::Reading,
        PredicateSpec::learned("is-reading", 1, ty.clone()),
    ));
    v.push((Pred::Collect, PredicateSpec::learned("is-collect", 1, ty)));
    for (name, bit) in STATE_PREDICATES {
        v.push((
            Pred::State(bit),
            PredicateSpec::learned(name, 1, st.clone()),
        ));
    }
    v.push((
        Pred::State(ability::TOGGLED_ON),
        PredicateSpec::learned("is-toggled-on", 1, st),
    ));
    v.push((Pred::Facing, PredicateSpec::given("facing", 1)));
    v.push((Pred::Holding, PredicateSpec::given("holding", 1)));
    v.push((Pred::HandsFree, PredicateSpec::given("hands-free", 0)));
    v.push((Pred::OnTop, PredicateSpec::given("ontop", 2)));
    v.push((Pred::Inside, PredicateSpec::given("inside", 2)));
    v.push((Pred::SameLocation, PredicateSpec::given("same-location", 2)));
    v.push((Pred::NextTo, PredicateSpec::given("nextto", 2)));
    v.push((Pred::FrontNextTo, PredicateSpec::given("front-nextto", 1)));
    for (k, name) in ["at-low", "at-mid", "at-top"].into_iter().enumerate() {
        v.push((Pred::Level(k as i8), PredicateSpec::given(name, 1)));
    }
    for (k, name) in ["front-free-low", "front-free-mid", "front-free-top"]
        .into_iter()
        .enumerate()
    {
        v.push((Pred::FrontFree(k as i8), PredicateSpec::given(name, 0)));
    }
    v.push((Pred::FrontFreeIn, PredicateSpec::given("front-free-in", 0)));
    v
}

impl Pred {
    pub fn holds(self, s: &MbState, args: &[usize]) -> bool {
        let a = |k: usize| args.get(k).copied().filter(|&o| o < s.items.len());
        let one = |f: &dyn Fn(usize) -> bool| a(0).is_some_and(f);
        let two = |f: &dyn Fn(usize, usize) -> bool| match (a(0), a(1)) {
            (Some(x), Some(y)) => f(x, y),
            _ => false,
        };
        match self {
            Pred::Type(k) => one(&|o| s.items[o].kind == k),
            Pred::Furniture => one(&|o| s.items[o].kind.is_furniture()),
            Pred::Tool => one(&|o| s.items[o].kind.info().cleaning_tool),
            Pred::Reading => one(&|o| matches!(s.items[o].kind, Kind::Book | Kind::Hardback)),
            Pred::Collect => one(&|o| {
                matches!(
                    s.items[o].kind,
                    Kind::GymShoe | Kind::Necklace | Kind::Notebook | Kind::Sock
                )
            }),
            Pred::State(bit) => one(&|o| s.items[o].states & bit != 0),
            Pred::Facing => one(&|o| s.facing(o)),
            Pred::Holding => one(&|o| s.carrying == Some(o as ObjId)),
            Pred::HandsFree => s.carrying.is_none(),
            Pred::OnTop => two(&|x, y| s.on_top(x, y)),
            Pred::Inside => two(&|x, y| s.inside(x, y)),
            Pred::SameLocation => two(&|x, y| s.same_location(x, y)),
            Pred::NextTo => two(&|x, y| s.next_to(x, y)),
            Pred::Level(k) => one(&|o| !s.carried(o) && s.items[o].level == k),
            Pred::FrontFree(k) => s.front_drops & (1 << k) != 0,
            Pred::FrontFreeIn => s.front_takes_in,
            Pred::FrontNextTo => one(&|o| {
                !s.carried(o)
                    && s.items[o].kind != Kind::Door
                    && super::world::boxes_touch(
                        s.front(),
                        [1, 1],
                        s.items[o].pos,
                        s.items[o].size(),
                    )
            }),
        }
    }
}

/// The scene's shape: agent `(x, y, dx, dy)`; objects `(type, colour, states)` and pose
/// `(x, y, layer, width, height)` (layer −1 for furniture; a carried object at (−1, −1, −1)).
pub fn scene_spec() -> SceneSpec {
    SceneSpec {
        agent_dim: 4,
        part_values: vec![N_TYPE_INDICES, 14, 256],
        pose_dim: 5,
        crop: None,
        // Types and colours as categories, states as flags (the authors embed all three).
        part_encoding: vec![
            PartEncoding::OneHot,
            PartEncoding::OneHot,
            PartEncoding::Bits,
        ],
    }
}

pub fn domain_spec() -> DomainSpec {
    DomainSpec {
        name: "minibehavior",
        predicates: predicates().into_iter().map(|(_, s)| s).collect(),
        sorts: Vec::new(),
        actions: super::world::Action::ALL.iter().map(|a| a.name()).collect(),
        scene: scene_spec(),
        action_values: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predicate_names_are_unique() {
        let p = predicates();
        for (i, (_, a)) in p.iter().enumerate() {
            assert!(
                p[i + 1..].iter().all(|(_, b)| b.name != a.name),
                "{}",
                a.name
            );
        }
        assert!(p.iter().any(|(_, s)| s.name == "is-electric-refrigerator"));
    }
}
