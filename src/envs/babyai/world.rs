//! The grid world: cells, the agent, and `step`, a short dispatch over the rules on the objects.

use super::object::{Obj, ObjId, ObjType, RuleSet, Toggled};
use serde::{Deserialize, Serialize};

/// A cell coordinate: `x` is the column, `y` the row, origin top-left, `y` grows downward.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Pos {
    pub x: i32,
    pub y: i32,
}

impl Pos {
    pub const fn new(x: i32, y: i32) -> Pos {
        Pos { x, y }
    }
    pub fn step(self, dir: Dir) -> Pos {
        let (dx, dy) = dir.vec();
        Pos::new(self.x + dx, self.y + dy)
    }
    /// Manhattan distance.
    pub fn manhattan(self, other: Pos) -> i32 {
        (self.x - other.x).abs() + (self.y - other.y).abs()
    }
}

/// Facing direction: 0 east, 1 south, 2 west, 3 north (MiniGrid's `DIR_TO_VEC` order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Dir(pub u8);

impl Dir {
    pub fn vec(self) -> (i32, i32) {
        match self.0 & 3 {
            0 => (1, 0),
            1 => (0, 1),
            2 => (-1, 0),
            _ => (0, -1),
        }
    }
    pub fn left(self) -> Dir {
        Dir((self.0 + 3) % 4)
    }
    pub fn right(self) -> Dir {
        Dir((self.0 + 1) % 4)
    }
}

/// The action alphabet. Codes follow the authors' `MiniGridEnv.Actions` (upstream MiniGrid has the
/// same codes 0–5 and `done` = 6, see [`Action::from_minigrid_id`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[repr(u8)]
pub enum Action {
    Left = 0,
    Right = 1,
    Forward = 2,
    Pickup = 3,
    /// The paper's `place`.
    Drop = 4,
    Toggle = 5,
    /// The authors' extra action; same effect as `toggle`.
    ToggleTool = 6,
    Done = 7,
}

impl Action {
    pub const ALL: [Action; 8] = [
        Action::Left,
        Action::Right,
        Action::Forward,
        Action::Pickup,
        Action::Drop,
        Action::Toggle,
        Action::ToggleTool,
        Action::Done,
    ];
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<Action> {
        Action::ALL.get(code as usize).copied()
    }
    /// Upstream MiniGrid's ids: left 0, right 1, forward 2, pickup 3, drop 4, toggle 5, done 6.
    pub fn from_minigrid_id(id: u8) -> Option<Action> {
        match id {
            0..=5 => Action::from_code(id),
            6 => Some(Action::Done),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Action::Left => "left",
            Action::Right => "right",
            Action::Forward => "forward",
            Action::Pickup => "pickup",
            Action::Drop => "drop",
            Action::Toggle => "toggle",
            Action::ToggleTool => "toggle-tool",
            Action::Done => "done",
        }
    }
    /// Accepts our names and the paper's aliases (`lturn`, `rturn`, `place`).
    pub fn from_name(name: &str) -> Option<Action> {
        match name {
            "lturn" => Some(Action::Left),
            "rturn" => Some(Action::Right),
            "place" => Some(Action::Drop),
            "toggle_tool" => Some(Action::ToggleTool),
            _ => Action::ALL.into_iter().find(|a| a.name() == name),
        }
    }
}

/// What one step did, in Gymnasium's terms.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StepOutcome {
    /// `1 − 0.9·t/T` on reaching a goal tile (T = `max_steps`), else 0.
    pub reward: f64,
    /// Reached a goal or lava tile.
    pub terminated: bool,
    /// `step_count >= max_steps` (never when the world has no step limit).
    pub truncated: bool,
}

/// A grid world with one agent. Cells hold at most one object; the agent is not a grid object.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct World {
    pub width: i32,
    pub height: i32,
    /// Row-major: `cells[y * width + x]`.
    cells: Vec<Option<Obj>>,
    pub agent_pos: Pos,
    pub agent_dir: Dir,
    pub carrying: Option<Obj>,
    pub rules: RuleSet,
    pub step_count: u32,
    /// Truncation limit; `None` for no limit (the authors' tasks stop at 30 actions in evaluation).
    pub max_steps: Option<u32>,
    /// Number of distinct object ids (ids are `0..n_ids`).
    n_ids: u16,
}

impl World {
    /// An empty world with no objects.
    pub fn empty(width: i32, height: i32, rules: RuleSet) -> World {
        World {
            width,
            height,
            cells: vec![None; (width.max(0) * height.max(0)) as usize],
            agent_pos: Pos::default(),
            agent_dir: Dir(0),
            carrying: None,
            rules,
            step_count: 0,
            max_steps: None,
            n_ids: 0,
        }
    }

    /// An empty `size × size` room surrounded by walls.
    pub fn walled_room(size: i32, rules: RuleSet) -> World {
        let mut w = World::empty(size, size, rules);
        for i in 0..size {
            for p in [
                Pos::new(i, 0),
                Pos::new(i, size - 1),
                Pos::new(0, i),
                Pos::new(size - 1, i),
            ] {
                w.put(p, Obj::wall());
            }
        }
        w
    }

    pub fn in_bounds(&self, p: Pos) -> bool {
        p.x >= 0 && p.y >= 0 && p.x < self.width && p.y < self.height
    }
    fn index(&self, p: Pos) -> Option<usize> {
        self.in_bounds(p).then(|| (p.y * self.width + p.x) as usize)
    }
    /// The object at `p` (`None` for an empty or out-of-bounds cell).
    pub fn get(&self, p: Pos) -> Option<&Obj> {
        self.index(p).and_then(|i| self.cells[i].as_ref())
    }
    fn get_mut(&mut self, p: Pos) -> Option<&mut Obj> {
        self.index(p).and_then(move |i| self.cells[i].as_mut())
    }
    /// Sets a cell (ids are assigned by [`World::assign_ids`] once the layout is built).
    pub fn put(&mut self, p: Pos, obj: Obj) {
        if let Some(i) = self.index(p) {
            self.cells[i] = Some(obj);
        }
    }
    pub fn clear(&mut self, p: Pos) {
        if let Some(i) = self.index(p) {
            self.cells[i] = None;
        }
    }
    pub fn is_empty_cell(&self, p: Pos) -> bool {
        self.in_bounds(p) && self.get(p).is_none()
    }

    /// Gives every object its stable id: row-major scan of the grid, then box contents in the same
    /// order, then the carried object. Deterministic from the layout alone, so a level saved and loaded
    /// again has the same ids.
    pub fn assign_ids(&mut self) {
        let mut next: u16 = 0;
        for cell in self.cells.iter_mut().flatten() {
            cell.id = next;
            next += 1;
        }
        for cell in self.cells.iter_mut().flatten() {
            if let Some(c) = cell.contains.as_mut() {
                c.id = next;
                next += 1;
            }
        }
        if let Some(c) = self.carrying.as_mut() {
            c.id = next;
            next += 1;
        }
        self.n_ids = next;
    }

    /// Ids run over `0..n_ids()`.
    pub fn n_ids(&self) -> usize {
        self.n_ids as usize
    }

    pub fn front_pos(&self) -> Pos {
        self.agent_pos.step(self.agent_dir)
    }

    /// Objects on the grid with their positions, in row-major order.
    pub fn grid_objects(&self) -> impl Iterator<Item = (Pos, &Obj)> + '_ {
        let w = self.width;
        self.cells.iter().enumerate().filter_map(move |(i, c)| {
            c.as_ref()
                .map(|o| (Pos::new(i as i32 % w, i as i32 / w), o))
        })
    }

    /// Where object `id` is: `Some(Some(pos))` on the grid, `Some(None)` carried, `None` gone.
    pub fn locate(&self, id: ObjId) -> Option<Option<Pos>> {
        if self.carrying.is_some_and(|c| c.id == id) {
            return Some(None);
        }
        self.grid_objects()
            .find(|(_, o)| o.id == id)
            .map(|(p, _)| Some(p))
    }

    /// MiniGrid's `Grid.encode()`: `[x][y] = [type, colour, state]`, empty cells `(1, 0, 0)`, without
    /// the agent.
    pub fn encode(&self) -> Vec<Vec<[u8; 3]>> {
        (0..self.width)
            .map(|x| {
                (0..self.height)
                    .map(|y| self.get(Pos::new(x, y)).map_or([1, 0, 0], Obj::encode))
                    .collect()
            })
            .collect()
    }

    /// One environment step. Reads the front cell before acting, as MiniGrid does.
    pub fn step(&mut self, action: Action) -> StepOutcome {
        self.step_count += 1;
        let mut out = StepOutcome::default();
        let fwd = self.front_pos();
        match action {
            Action::Left => self.agent_dir = self.agent_dir.left(),
            Action::Right => self.agent_dir = self.agent_dir.right(),
            Action::Forward => {
                if self.in_bounds(fwd) {
                    let fwd_cell = self.get(fwd).copied();
                    if fwd_cell.is_none_or(|o| o.can_overlap(self.rules)) {
                        self.agent_pos = fwd;
                    }
                    match fwd_cell.map(|o| o.kind) {
                        Some(ObjType::Goal) => {
                            out.terminated = true;
                            out.reward = self.goal_reward();
                        }
                        Some(ObjType::Lava) => out.terminated = true,
                        _ => {}
                    }
                }
            }
            Action::Pickup => {
                if self.carrying.is_none() && self.get(fwd).is_some_and(Obj::can_pickup) {
                    self.carrying = self.get(fwd).copied();
                    self.clear(fwd);
                }
            }
            Action::Drop => {
                if self.carrying.is_some() && self.is_empty_cell(fwd) {
                    let obj = self.carrying.take();
                    if let Some(obj) = obj {
                        self.put(fwd, obj);
                    }
                }
            }
            Action::Toggle | Action::ToggleTool => {
                let carrying = self.carrying;
                if let Some(obj) = self.get_mut(fwd) {
                    match obj.toggle(carrying.as_ref()) {
                        Toggled::Nothing | Toggled::Changed => {}
                        Toggled::ReplacedBy(Some(o)) => self.put(fwd, o),
                        Toggled::ReplacedBy(None) => self.clear(fwd),
                    }
                }
            }
            Action::Done => {}
        }
        out.truncated = self.max_steps.is_some_and(|m| self.step_count >= m);
        out
    }

    fn goal_reward(&self) -> f64 {
        let max = self.max_steps.unwrap_or(100) as f64;
        1.0 - 0.9 * (self.step_count as f64 / max)
    }
}

#[cfg(test)]
mod tests {
    use super::super::object::{Colour, DoorState};
    use super::*;

    fn room(rules: RuleSet) -> World {
        let mut w = World::walled_room(5, rules);
        w.agent_pos = Pos::new(1, 2);
        w.agent_dir = Dir(0);
        w
    }

    #[test]
    fn forward_into_a_wall_is_a_counted_no_op() {
        let mut w = room(RuleSet::Minigrid);
        w.agent_pos = Pos::new(3, 2);
        let out = w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(3, 2));
        assert_eq!(w.step_count, 1);
        assert!(!out.terminated);
    }

    #[test]
    fn forward_into_closed_or_locked_doors_is_blocked_in_both_rule_sets() {
        for rules in [RuleSet::Abil, RuleSet::Minigrid] {
            for state in [DoorState::Closed, DoorState::Locked] {
                let mut w = room(rules);
                w.put(Pos::new(2, 2), Obj::door(Colour::Red, state));
                w.step(Action::Forward);
                assert_eq!(w.agent_pos, Pos::new(1, 2), "{rules:?} {state:?}");
            }
        }
    }

    #[test]
    fn forward_into_an_open_door_enters_only_under_minigrid_rules() {
        let mut w = room(RuleSet::Minigrid);
        w.put(Pos::new(2, 2), Obj::door(Colour::Red, DoorState::Open));
        w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(2, 2));
        let mut w = room(RuleSet::Abil);
        w.put(Pos::new(2, 2), Obj::door(Colour::Red, DoorState::Open));
        w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(1, 2));
    }

    #[test]
    fn walking_over_a_key_under_abil_rules_leaves_it_in_place() {
        let mut w = room(RuleSet::Abil);
        w.put(Pos::new(2, 2), Obj::new(ObjType::Key, Colour::Red));
        w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(2, 2));
        w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(3, 2));
        assert_eq!(w.get(Pos::new(2, 2)).map(|o| o.kind), Some(ObjType::Key));
        // Under MiniGrid rules the key blocks.
        let mut w = room(RuleSet::Minigrid);
        w.put(Pos::new(2, 2), Obj::new(ObjType::Key, Colour::Red));
        w.step(Action::Forward);
        assert_eq!(w.agent_pos, Pos::new(1, 2));
    }

    #[test]
    fn pickup_takes_the_front_object_and_pickup_while_carrying_does_nothing() {
        let mut w = room(RuleSet::Minigrid);
        w.put(Pos::new(2, 2), Obj::new(ObjType::Ball, Colour::Blue));
        w.assign_ids();
        w.step(Action::Pickup);
        assert_eq!(w.carrying.map(|o| o.kind), Some(ObjType::Ball));
        assert!(w.get(Pos::new(2, 2)).is_none());
        w.put(Pos::new(2, 2), Obj::new(ObjType::Key, Colour::Red));
        w.step(Action::Pickup);
        assert_eq!(w.carrying.map(|o| o.kind), Some(ObjType::Ball));
        assert_eq!(w.get(Pos::new(2, 2)).map(|o| o.kind), Some(ObjType::Key));
    }

    #[test]
    fn pickup_of_walls_doors_and_goals_does_nothing() {
        for obj in [
            Obj::wall(),
            Obj::door(Colour::Red, DoorState::Closed),
            Obj::new(ObjType::Goal, Colour::Green),
        ] {
            let mut w = room(RuleSet::Minigrid);
            w.put(Pos::new(2, 2), obj);
            w.step(Action::Pickup);
            assert!(w.carrying.is_none(), "{obj:?}");
        }
    }

    #[test]
    fn drop_onto_a_non_empty_cell_keeps_the_object_in_hand() {
        for rules in [RuleSet::Abil, RuleSet::Minigrid] {
            let mut w = room(rules);
            w.carrying = Some(Obj::new(ObjType::Ball, Colour::Blue));
            w.put(Pos::new(2, 2), Obj::new(ObjType::Goal, Colour::Green));
            w.step(Action::Drop);
            assert!(w.carrying.is_some());
            w.clear(Pos::new(2, 2));
            w.step(Action::Drop);
            assert!(w.carrying.is_none());
            assert_eq!(w.get(Pos::new(2, 2)).map(|o| o.kind), Some(ObjType::Ball));
        }
    }

    #[test]
    fn toggle_a_locked_door_with_the_right_and_the_wrong_key() {
        for rules in [RuleSet::Abil, RuleSet::Minigrid] {
            for action in [Action::Toggle, Action::ToggleTool] {
                let mut w = room(rules);
                w.put(Pos::new(2, 2), Obj::door(Colour::Red, DoorState::Locked));
                w.carrying = Some(Obj::new(ObjType::Key, Colour::Blue));
                w.step(action);
                assert_eq!(w.get(Pos::new(2, 2)).unwrap().door, DoorState::Locked);
                w.carrying = Some(Obj::new(ObjType::Key, Colour::Red));
                w.step(action);
                assert_eq!(w.get(Pos::new(2, 2)).unwrap().door, DoorState::Open);
                assert!(w.carrying.is_some(), "the key is not consumed");
            }
        }
    }

    #[test]
    fn toggling_a_box_removes_it_or_reveals_what_it_holds() {
        let mut w = room(RuleSet::Minigrid);
        w.put(Pos::new(2, 2), Obj::new(ObjType::Box, Colour::Red));
        w.step(Action::Toggle);
        assert!(w.get(Pos::new(2, 2)).is_none());
        let mut bx = Obj::new(ObjType::Box, Colour::Red);
        bx.contains = Some(super::super::object::Contents {
            kind: ObjType::Ball,
            colour: Colour::Green,
            door: DoorState::Closed,
            id: 0,
        });
        w.put(Pos::new(2, 2), bx);
        w.assign_ids();
        w.step(Action::Toggle);
        let o = w.get(Pos::new(2, 2)).unwrap();
        assert_eq!((o.kind, o.colour), (ObjType::Ball, Colour::Green));
    }

    #[test]
    fn goal_gives_the_time_discounted_reward_and_lava_terminates_without_reward() {
        let mut w = room(RuleSet::Minigrid);
        w.max_steps = Some(10);
        w.put(Pos::new(3, 2), Obj::new(ObjType::Goal, Colour::Green));
        let out = w.step(Action::Forward);
        assert!(!out.terminated);
        let out = w.step(Action::Forward);
        assert!(out.terminated);
        assert_eq!(out.reward, 1.0 - 0.9 * (2.0 / 10.0));
        let mut w = room(RuleSet::Abil);
        w.put(Pos::new(2, 2), Obj::new(ObjType::Lava, Colour::Red));
        let out = w.step(Action::Forward);
        assert!(out.terminated);
        assert_eq!(out.reward, 0.0);
        assert_eq!(w.agent_pos, Pos::new(2, 2));
    }

    #[test]
    fn truncation_happens_at_max_steps() {
        let mut w = room(RuleSet::Minigrid);
        w.max_steps = Some(2);
        assert!(!w.step(Action::Left).truncated);
        assert!(w.step(Action::Left).truncated);
        let mut w = room(RuleSet::Abil);
        for _ in 0..1000 {
            assert!(!w.step(Action::Left).truncated);
        }
    }

    #[test]
    fn ids_follow_row_major_order_then_contents_then_the_carried_object() {
        let mut w = World::empty(3, 2, RuleSet::Abil);
        w.put(Pos::new(2, 0), Obj::new(ObjType::Ball, Colour::Red));
        w.put(Pos::new(0, 1), Obj::new(ObjType::Key, Colour::Red));
        w.carrying = Some(Obj::new(ObjType::Box, Colour::Red));
        w.assign_ids();
        assert_eq!(w.get(Pos::new(2, 0)).unwrap().id, 0);
        assert_eq!(w.get(Pos::new(0, 1)).unwrap().id, 1);
        assert_eq!(w.carrying.unwrap().id, 2);
        assert_eq!(w.n_ids(), 3);
        assert_eq!(w.locate(2), Some(None));
        assert_eq!(w.locate(1), Some(Some(Pos::new(0, 1))));
        assert_eq!(w.locate(9), None);
    }
}
