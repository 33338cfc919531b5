//! The paper's six BabyAI tasks (the authors' 7×7 single-room variants, not the registered BabyAI
//! levels), their generators in basic and generalisation variants, the zero-shot training mix, and
//! missions as parameters with their success predicates.

use super::object::{Colour, DoorState, Obj, ObjType, RuleSet};
use super::world::{Dir, Pos, World};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Room size including the outer wall ring (interior `1..=5 × 1..=5`).
pub const GRID_SIZE: i32 = 7;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    GotoSingle,
    Goto,
    Pickup,
    Open,
    Put,
    Unlock,
    /// The zero-shot training mix: half pickup, half open-with-the-key-in-hand; policies trained on it
    /// are evaluated on `unlock`.
    Zeroshot,
}

impl std::str::FromStr for Task {
    type Err = String;
    fn from_str(s: &str) -> Result<Task, String> {
        Task::from_name(s).ok_or_else(|| {
            let names: Vec<_> = Task::ALL.iter().map(|t| t.name()).collect();
            format!("unknown task `{s}` (expected one of: {})", names.join(", "))
        })
    }
}

impl std::str::FromStr for Variant {
    type Err = String;
    fn from_str(s: &str) -> Result<Variant, String> {
        Variant::from_name(s)
            .ok_or_else(|| format!("unknown variant `{s}` (expected basic or gen)"))
    }
}

impl Task {
    /// The paper's six tasks, in Table 1 order.
    pub const PAPER: [Task; 6] = [
        Task::GotoSingle,
        Task::Goto,
        Task::Pickup,
        Task::Open,
        Task::Put,
        Task::Unlock,
    ];
    pub const ALL: [Task; 7] = [
        Task::GotoSingle,
        Task::Goto,
        Task::Pickup,
        Task::Open,
        Task::Put,
        Task::Unlock,
        Task::Zeroshot,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Task::GotoSingle => "gotosingle",
            Task::Goto => "goto",
            Task::Pickup => "pickup",
            Task::Open => "open",
            Task::Put => "put",
            Task::Unlock => "unlock",
            Task::Zeroshot => "zeroshot",
        }
    }
    pub fn from_name(name: &str) -> Option<Task> {
        Task::ALL.into_iter().find(|t| t.name() == name)
    }
    /// The variants the paper evaluates this task in.
    pub fn variants(self) -> &'static [Variant] {
        match self {
            Task::GotoSingle | Task::Zeroshot => &[Variant::Basic],
            _ => &[Variant::Basic, Variant::Gen],
        }
    }
    /// Average expert demo length printed in the paper's Table 1.
    pub fn paper_mean_length(self) -> Option<f64> {
        match self {
            Task::GotoSingle | Task::Goto => Some(3.0),
            Task::Pickup => Some(4.0),
            Task::Open => Some(6.0),
            Task::Put => Some(9.0),
            Task::Unlock => Some(10.0),
            Task::Zeroshot => None,
        }
    }
    pub fn code(self) -> u8 {
        Task::ALL.iter().position(|&t| t == self).unwrap_or(0) as u8
    }
    pub fn from_code(c: u8) -> Option<Task> {
        Task::ALL.get(c as usize).copied()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Training and basic evaluation.
    Basic,
    /// Generalisation: more objects or doors (Goto/Pickup/Open 4 → 8, Put +1 key, Unlock 2 → 3 pairs).
    Gen,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Basic => "basic",
            Variant::Gen => "gen",
        }
    }
    pub fn from_name(name: &str) -> Option<Variant> {
        match name {
            "basic" => Some(Variant::Basic),
            "gen" | "generalisation" | "generalization" => Some(Variant::Gen),
            _ => None,
        }
    }
}

/// A mission: the goal predicate with its parameters (the KB's `?T`, `?C`). Success is the predicate
/// evaluated on the state after each step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "goal", rename_all = "kebab-case")]
pub enum Mission {
    /// Face an object of this type and colour.
    Goto { kind: ObjType, colour: Colour },
    /// Carry an object of this type and colour.
    Pickup { kind: ObjType, colour: Colour },
    /// Some door of this colour is open.
    Open { colour: Colour },
    /// Some object of type `a` is 4-adjacent to some object of type `b` (colours ignored).
    Put { a: ObjType, b: ObjType },
}

impl Mission {
    /// The task predicate on a world.
    pub fn holds(&self, w: &World) -> bool {
        match *self {
            Mission::Goto { kind, colour } => w
                .get(w.front_pos())
                .is_some_and(|o| o.kind == kind && o.colour == colour),
            Mission::Pickup { kind, colour } => w
                .carrying
                .is_some_and(|o| o.kind == kind && o.colour == colour),
            Mission::Open { colour } => w
                .grid_objects()
                .any(|(_, o)| o.is_open() && o.colour == colour),
            Mission::Put { a, b } => w.grid_objects().any(|(pa, oa)| {
                oa.kind == a
                    && w.grid_objects()
                        .any(|(pb, ob)| ob.kind == b && pa.manhattan(pb) == 1)
            }),
        }
    }

    /// The mission parameters by name, as the KB reads them (`T` goal type, `C` goal colour,
    /// `A`/`B` the two types of a put).
    pub fn params(&self) -> Vec<(&'static str, &'static str)> {
        match *self {
            Mission::Goto { kind, colour } | Mission::Pickup { kind, colour } => {
                vec![("T", kind.name()), ("C", colour.name())]
            }
            Mission::Open { colour } => vec![("T", ObjType::Door.name()), ("C", colour.name())],
            Mission::Put { a, b } => vec![("A", a.name()), ("B", b.name())],
        }
    }

    /// [`Mission::params`] as owned pairs, the form KBs are compiled with.
    pub fn owned_params(&self) -> Vec<(String, String)> {
        self.params()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    /// The instruction in words, as BabyAI would phrase it.
    pub fn text(&self) -> String {
        match *self {
            Mission::Goto { kind, colour } => {
                format!("go to the {} {}", colour.name(), kind.name())
            }
            Mission::Pickup { kind, colour } => {
                format!("pick up the {} {}", colour.name(), kind.name())
            }
            Mission::Open { colour } => format!("open the {} door", colour.name()),
            Mission::Put { a, b } => format!("put a {} next to a {}", a.name(), b.name()),
        }
    }

    /// Four bytes for the dataset format.
    pub fn to_bytes(&self) -> [u8; 4] {
        match *self {
            Mission::Goto { kind, colour } => [0, kind.idx(), colour.idx(), 0],
            Mission::Pickup { kind, colour } => [1, kind.idx(), colour.idx(), 0],
            Mission::Open { colour } => [2, 0, colour.idx(), 0],
            Mission::Put { a, b } => [3, a.idx(), 0, b.idx()],
        }
    }
    pub fn from_bytes(b: [u8; 4]) -> Option<Mission> {
        let kind = ObjType::from_idx(b[1]);
        let colour = Colour::from_idx(b[2]);
        match b[0] {
            0 => Some(Mission::Goto {
                kind: kind?,
                colour: colour?,
            }),
            1 => Some(Mission::Pickup {
                kind: kind?,
                colour: colour?,
            }),
            2 => Some(Mission::Open { colour: colour? }),
            3 => Some(Mission::Put {
                a: kind?,
                b: ObjType::from_idx(b[3])?,
            }),
            _ => None,
        }
    }
}

/// A freshly generated episode: the initial world and its mission.
pub type Episode = crate::domain::Episode<super::BabyAi>;

fn random_colour(rng: &mut impl RngExt) -> Colour {
    Colour::SAMPLING_ORDER[rng.random_range(0..6)]
}
fn random_shape(rng: &mut impl RngExt) -> ObjType {
    ObjType::SHAPES[rng.random_range(0..3)]
}
fn random_interior(rng: &mut impl RngExt) -> Pos {
    Pos::new(
        rng.random_range(1..GRID_SIZE - 1),
        rng.random_range(1..GRID_SIZE - 1),
    )
}

/// MiniGrid's `place_obj`: a uniform interior cell that is empty, not the agent's and not excluded.
fn place(rng: &mut impl RngExt, w: &mut World, obj: Obj, excluded: &[Pos]) -> Pos {
    loop {
        let p = random_interior(rng);
        if w.get(p).is_none() && p != w.agent_pos && !excluded.contains(&p) {
            w.put(p, obj);
            return p;
        }
    }
}

/// A door on the outer wall: side uniform of 4, offset uniform in 1..=5, never two in one slot.
fn place_door(rng: &mut impl RngExt, w: &mut World, door: Obj) -> Pos {
    loop {
        let side = rng.random_range(0..4);
        let off = rng.random_range(1..GRID_SIZE - 1);
        let p = match side {
            0 => Pos::new(GRID_SIZE - 1, off),
            1 => Pos::new(off, GRID_SIZE - 1),
            2 => Pos::new(0, off),
            _ => Pos::new(off, 0),
        };
        if w.get(p).is_some_and(|o| o.kind == ObjType::Wall) {
            w.put(p, door);
            return p;
        }
    }
}

fn room_with_agent_at_centre(rules: RuleSet) -> World {
    let mut w = World::walled_room(GRID_SIZE, rules);
    w.agent_pos = Pos::new(3, 3);
    w.agent_dir = Dir(0);
    w
}

fn room_with_agent_anywhere(rng: &mut impl RngExt, rules: RuleSet) -> World {
    let mut w = World::walled_room(GRID_SIZE, rules);
    w.agent_pos = random_interior(rng);
    w.agent_dir = Dir(rng.random_range(0..4));
    w
}

/// Draws `n` random shapes of random colours into the room; returns them in placement order.
fn scatter(rng: &mut impl RngExt, w: &mut World, n: usize, excluded: &[Pos]) -> Vec<Obj> {
    (0..n)
        .map(|_| {
            let obj = Obj::new(random_shape(rng), random_colour(rng));
            place(rng, w, obj, excluded);
            obj
        })
        .collect()
}

/// Generates one layout of `task`. Layouts the expert cannot solve are rejected by the caller
/// (`demos::generate`), which draws again from the same stream.
pub fn generate(task: Task, variant: Variant, rules: RuleSet, rng: &mut impl RngExt) -> Episode {
    let is_gen = variant == Variant::Gen;
    let faced = Pos::new(4, 3);
    let (mut world, mission) = match task {
        Task::GotoSingle => {
            let mut w = room_with_agent_at_centre(rules);
            let objs = scatter(rng, &mut w, 1, &[faced]);
            let m = Mission::Goto {
                kind: objs[0].kind,
                colour: objs[0].colour,
            };
            (w, m)
        }
        Task::Goto | Task::Pickup => {
            let mut w = room_with_agent_at_centre(rules);
            let n = if is_gen { 8 } else { 4 };
            // Goto excludes the faced cell (the mission would hold at t = 0); Pickup does not.
            let excluded: &[Pos] = if task == Task::Goto { &[faced] } else { &[] };
            let objs = scatter(rng, &mut w, n, excluded);
            let g = objs[rng.random_range(0..n)];
            let m = if task == Task::Goto {
                Mission::Goto {
                    kind: g.kind,
                    colour: g.colour,
                }
            } else {
                Mission::Pickup {
                    kind: g.kind,
                    colour: g.colour,
                }
            };
            (w, m)
        }
        Task::Open => {
            let mut w = room_with_agent_at_centre(rules);
            let n = if is_gen { 8 } else { 4 };
            let colours: Vec<Colour> = (0..n).map(|_| random_colour(rng)).collect();
            for &c in &colours {
                place_door(rng, &mut w, Obj::door(c, DoorState::Closed));
            }
            let m = Mission::Open {
                colour: colours[rng.random_range(0..n)],
            };
            (w, m)
        }
        Task::Put => {
            let mut w = room_with_agent_at_centre(rules);
            loop {
                let mut trial = w.clone();
                let ball = Obj::new(ObjType::Ball, random_colour(rng));
                let pa = place(rng, &mut trial, ball, &[]);
                let bx = Obj::new(ObjType::Box, random_colour(rng));
                let pb = place(rng, &mut trial, bx, &[]);
                if pa.manhattan(pb) != 1 {
                    if is_gen {
                        let key = Obj::new(ObjType::Key, random_colour(rng));
                        place(rng, &mut trial, key, &[]);
                    }
                    w = trial;
                    break;
                }
            }
            (
                w,
                Mission::Put {
                    a: ObjType::Ball,
                    b: ObjType::Box,
                },
            )
        }
        Task::Unlock => {
            let mut w = room_with_agent_anywhere(rng, rules);
            let n = if is_gen { 3 } else { 2 };
            let colours = distinct_colours(rng, n);
            for &c in &colours {
                place_door(rng, &mut w, Obj::door(c, DoorState::Locked));
                place(rng, &mut w, Obj::new(ObjType::Key, c), &[]);
            }
            (w, Mission::Open { colour: colours[0] })
        }
        Task::Zeroshot => {
            let mut w = room_with_agent_anywhere(rng, rules);
            if rng.random_bool(0.5) {
                // Pickup half: two objects of two distinct shapes.
                let first = random_shape(rng);
                let second = loop {
                    let s = random_shape(rng);
                    if s != first {
                        break s;
                    }
                };
                let objs: Vec<Obj> = [first, second]
                    .into_iter()
                    .map(|k| {
                        let o = Obj::new(k, random_colour(rng));
                        place(rng, &mut w, o, &[]);
                        o
                    })
                    .collect();
                let g = objs[rng.random_range(0..2)];
                (
                    w,
                    Mission::Pickup {
                        kind: g.kind,
                        colour: g.colour,
                    },
                )
            } else {
                // Open half: two locked doors, the agent already holds the key of the first.
                let colours = distinct_colours(rng, 2);
                for &c in &colours {
                    place_door(rng, &mut w, Obj::door(c, DoorState::Locked));
                }
                w.carrying = Some(Obj::new(ObjType::Key, colours[0]));
                (w, Mission::Open { colour: colours[0] })
            }
        }
    };
    world.assign_ids();
    Episode { world, mission }
}

/// `random.sample(COLOR_NAMES, n)`: `n` distinct colours.
fn distinct_colours(rng: &mut impl RngExt, n: usize) -> Vec<Colour> {
    let mut pool = Colour::SAMPLING_ORDER.to_vec();
    (0..n)
        .map(|_| pool.remove(rng.random_range(0..pool.len())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn count(w: &World, kind: ObjType) -> usize {
        w.grid_objects().filter(|(_, o)| o.kind == kind).count()
            + usize::from(w.carrying.is_some_and(|c| c.kind == kind))
    }

    #[test]
    fn generators_place_the_paper_object_counts() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200 {
            let shapes = |w: &World| ObjType::SHAPES.iter().map(|&k| count(w, k)).sum::<usize>();
            let e = generate(Task::Pickup, Variant::Basic, RuleSet::Abil, &mut rng);
            assert_eq!(shapes(&e.world), 4);
            let e = generate(Task::Goto, Variant::Gen, RuleSet::Abil, &mut rng);
            assert_eq!(shapes(&e.world), 8);
            assert!(
                e.world.get(Pos::new(4, 3)).is_none(),
                "goto keeps the faced cell free"
            );
            let e = generate(Task::Open, Variant::Gen, RuleSet::Abil, &mut rng);
            assert_eq!(count(&e.world, ObjType::Door), 8);
            assert_eq!(count(&e.world, ObjType::Wall), 24 - 8);
            let e = generate(Task::Unlock, Variant::Gen, RuleSet::Abil, &mut rng);
            assert_eq!(
                (
                    count(&e.world, ObjType::Door),
                    count(&e.world, ObjType::Key)
                ),
                (3, 3)
            );
            let e = generate(Task::Put, Variant::Gen, RuleSet::Abil, &mut rng);
            assert_eq!(shapes(&e.world), 3);
            assert!(!e.mission.holds(&e.world), "ball and box start apart");
            let e = generate(Task::GotoSingle, Variant::Basic, RuleSet::Abil, &mut rng);
            assert_eq!(shapes(&e.world), 1);
            assert_eq!(e.world.agent_pos, Pos::new(3, 3));
        }
    }

    #[test]
    fn unlock_doors_are_locked_with_distinct_colours_and_matching_keys() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..200 {
            let e = generate(Task::Unlock, Variant::Basic, RuleSet::Abil, &mut rng);
            let doors: Vec<Obj> = e
                .world
                .grid_objects()
                .filter(|(_, o)| o.kind == ObjType::Door)
                .map(|(_, o)| *o)
                .collect();
            assert!(doors.iter().all(|d| d.door == DoorState::Locked));
            assert_ne!(doors[0].colour, doors[1].colour);
            for d in &doors {
                assert!(
                    e.world
                        .grid_objects()
                        .any(|(_, o)| o.kind == ObjType::Key && o.colour == d.colour)
                );
            }
            assert!(
                e.world.get(e.world.agent_pos).is_none(),
                "no key under the agent"
            );
        }
    }

    #[test]
    fn zeroshot_mix_is_about_half_pickup_and_half_open_with_key_in_hand() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut opens = 0;
        for _ in 0..1000 {
            let e = generate(Task::Zeroshot, Variant::Basic, RuleSet::Abil, &mut rng);
            if let Mission::Open { colour } = e.mission {
                opens += 1;
                let key = e
                    .world
                    .carrying
                    .expect("the open half starts with the key in hand");
                assert_eq!((key.kind, key.colour), (ObjType::Key, colour));
            }
        }
        assert!(
            (400..600).contains(&opens),
            "{opens} open episodes out of 1000"
        );
    }

    #[test]
    fn missions_round_trip_through_bytes() {
        for m in [
            Mission::Goto {
                kind: ObjType::Ball,
                colour: Colour::Red,
            },
            Mission::Pickup {
                kind: ObjType::Key,
                colour: Colour::Grey,
            },
            Mission::Open {
                colour: Colour::Yellow,
            },
            Mission::Put {
                a: ObjType::Ball,
                b: ObjType::Box,
            },
        ] {
            assert_eq!(Mission::from_bytes(m.to_bytes()), Some(m));
        }
        assert_eq!(Mission::from_bytes([9, 0, 0, 0]), None);
    }
}
