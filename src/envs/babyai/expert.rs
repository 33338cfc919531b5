//! Optimal, deterministic experts: breadth-first search over (x, y, dir, leg, held object) with the
//! actions forward, left, right and one terminal action per leg (pickup, toggle, drop). All actions
//! cost 1, so BFS over the product of the legs is optimal for the whole plan (the side from which the
//! key is picked up matters for the way to the door). Successors are expanded in a fixed order with
//! FIFO tie-breaking, so plans are a function of the layout alone.

use super::object::{Colour, DoorState, Obj, ObjId, ObjType};
use super::tasks::Mission;
use super::world::{Action, Dir, Pos, World};

/// Which objects a leg aims at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Match {
    pub kind: Option<ObjType>,
    pub colour: Option<Colour>,
    /// A specific object (decoy legs of failing demos).
    pub id: Option<ObjId>,
    /// Only doors that are not open (opening an open door would close it).
    pub not_open: bool,
}

impl Match {
    pub fn any() -> Match {
        Match {
            kind: None,
            colour: None,
            id: None,
            not_open: false,
        }
    }
    pub fn of(kind: ObjType, colour: Colour) -> Match {
        Match {
            kind: Some(kind),
            colour: Some(colour),
            ..Match::any()
        }
    }
    pub fn kind(kind: ObjType) -> Match {
        Match {
            kind: Some(kind),
            ..Match::any()
        }
    }
    pub fn id(id: ObjId) -> Match {
        Match {
            id: Some(id),
            ..Match::any()
        }
    }
    pub fn accepts(&self, o: &Obj) -> bool {
        self.kind.is_none_or(|k| k == o.kind)
            && self.colour.is_none_or(|c| c == o.colour)
            && self.id.is_none_or(|i| i == o.id)
            && !(self.not_open && o.door == DoorState::Open && o.kind == ObjType::Door)
    }
}

/// One leg of a plan: reach a pose satisfying `goal`, then do `then` (if any).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leg {
    pub goal: LegGoal,
    pub then: Option<Action>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegGoal {
    /// The front cell holds a matching object.
    Face(Match),
    /// The front cell is empty and 4-adjacent to a matching object (where to drop for a put).
    FaceEmptyNextTo(Match),
    /// The front cell is this cell and it is empty (putting an object straight back).
    FaceEmptyAt(Pos),
}

/// The legs that solve a mission.
pub fn legs_for(mission: &Mission) -> Vec<Leg> {
    match *mission {
        Mission::Goto { kind, colour } => vec![Leg {
            goal: LegGoal::Face(Match::of(kind, colour)),
            then: None,
        }],
        Mission::Pickup { kind, colour } => {
            vec![Leg {
                goal: LegGoal::Face(Match::of(kind, colour)),
                then: Some(Action::Pickup),
            }]
        }
        Mission::Open { colour } => {
            let door = Match {
                not_open: true,
                ..Match::of(ObjType::Door, colour)
            };
            vec![Leg {
                goal: LegGoal::Face(door),
                then: Some(Action::Toggle),
            }]
        }
        Mission::Put { a, b } => vec![
            Leg {
                goal: LegGoal::Face(Match::kind(a)),
                then: Some(Action::Pickup),
            },
            Leg {
                goal: LegGoal::FaceEmptyNextTo(Match::kind(b)),
                then: Some(Action::Drop),
            },
        ],
    }
}

/// Reusable BFS buffers (one per thread), so planning does not allocate per demo.
#[derive(Default)]
pub struct Planner {
    stamp: Vec<u32>,
    parent: Vec<(u32, Action)>,
    queue: Vec<u32>,
    epoch: u32,
    /// States expanded by the last call (for benchmarks).
    pub expanded: usize,
}

const NONE_HELD: usize = 0;

impl Planner {
    pub fn new() -> Planner {
        Planner::default()
    }

    /// The shortest action sequence that completes every leg in order, or `None` if there is none.
    /// The world itself is not changed. Passability follows the world's rule set; lava is avoided.
    pub fn plan(&mut self, world: &World, legs: &[Leg]) -> Option<Vec<Action>> {
        if legs.is_empty() {
            return Some(Vec::new());
        }
        let (w, h) = (world.width as usize, world.height as usize);
        // held: 0 = nothing picked up during the plan, i + 1 = object with id i.
        let n_held = world.n_ids() + 1;
        let n_states = legs.len() * n_held * h * w * 4;
        if self.stamp.len() < n_states {
            self.stamp.resize(n_states, 0);
            self.parent.resize(n_states, (0, Action::Done));
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
        let encode = |leg: usize, held: usize, p: Pos, d: Dir| -> u32 {
            ((((leg * n_held + held) * h + p.y as usize) * w + p.x as usize) * 4 + d.0 as usize)
                as u32
        };
        let decode = |s: u32| -> (usize, usize, Pos, Dir) {
            let s = s as usize;
            let d = s % 4;
            let x = (s / 4) % w;
            let y = (s / 4 / w) % h;
            let held = (s / 4 / w / h) % n_held;
            let leg = s / 4 / w / h / n_held;
            (leg, held, Pos::new(x as i32, y as i32), Dir(d as u8))
        };
        // The object in a cell once the plan has picked up `held`.
        let cell = |p: Pos, held: usize| -> Option<&Obj> {
            world
                .get(p)
                .filter(|o| held == NONE_HELD || o.id as usize != held - 1)
        };
        let passable = |p: Pos, held: usize| -> bool {
            world.in_bounds(p)
                && cell(p, held)
                    .is_none_or(|o| o.kind != ObjType::Lava && o.can_overlap(world.rules))
        };
        let satisfied = |goal: &LegGoal, p: Pos, d: Dir, held: usize| -> bool {
            let front = p.step(d);
            match goal {
                LegGoal::Face(m) => cell(front, held).is_some_and(|o| m.accepts(o)),
                LegGoal::FaceEmptyNextTo(m) => {
                    world.in_bounds(front)
                        && cell(front, held).is_none()
                        && [Dir(0), Dir(1), Dir(2), Dir(3)]
                            .iter()
                            .any(|&nd| cell(front.step(nd), held).is_some_and(|o| m.accepts(o)))
                }
                LegGoal::FaceEmptyAt(c) => front == *c && cell(front, held).is_none(),
            }
        };

        self.queue.clear();
        self.expanded = 0;
        let start = encode(0, NONE_HELD, world.agent_pos, world.agent_dir);
        self.stamp[start as usize] = self.epoch;
        self.queue.push(start);
        let mut head = 0;
        // The last state and the terminal action that completes the final leg.
        let mut goal_state: Option<(u32, Option<Action>)> = None;
        'search: while head < self.queue.len() {
            let s = self.queue[head];
            head += 1;
            self.expanded += 1;
            let (leg, held, p, d) = decode(s);
            let mut succ: [(u32, Action); 4] = [(u32::MAX, Action::Done); 4];
            let mut n = 0;
            if satisfied(&legs[leg].goal, p, d, held) {
                match legs[leg].then {
                    None => {
                        goal_state = Some((s, None));
                        break 'search;
                    }
                    Some(act) => {
                        let new_held = if act == Action::Pickup {
                            cell(p.step(d), held).map_or(held, |o| o.id as usize + 1)
                        } else {
                            held
                        };
                        if leg + 1 == legs.len() {
                            goal_state = Some((s, Some(act)));
                            break 'search;
                        }
                        succ[n] = (encode(leg + 1, new_held, p, d), act);
                        n += 1;
                    }
                }
            }
            let fwd = p.step(d);
            if passable(fwd, held) {
                succ[n] = (encode(leg, held, fwd, d), Action::Forward);
                n += 1;
            }
            succ[n] = (encode(leg, held, p, d.left()), Action::Left);
            n += 1;
            succ[n] = (encode(leg, held, p, d.right()), Action::Right);
            n += 1;
            for &(t, a) in &succ[..n] {
                let ti = t as usize;
                if self.stamp[ti] != self.epoch {
                    self.stamp[ti] = self.epoch;
                    self.parent[ti] = (s, a);
                    self.queue.push(t);
                }
            }
        }
        let (mut cur, last) = goal_state?;
        let mut actions: Vec<Action> = last.into_iter().collect();
        while cur != start {
            let (from, a) = self.parent[cur as usize];
            actions.push(a);
            cur = from;
        }
        actions.reverse();
        Some(actions)
    }
}
