//! The household grid: cells with three layers, each layer one furniture slot and one object slot;
//! multi-cell furniture, 1×1 objects, walls and open doors; the agent; the 15 primitive actions
//! with the authors' exact preconditions and effects; the automatic state updates after every
//! step; and the relations the tasks read (`onTop` by slot order, `inside` as a pointer,
//! `nextto` by bounding boxes, `atSameLocation` by shared cells).

use super::catalogue::{Colour, Kind, ability, accepts};
use serde::{Deserialize, Serialize};

/// An index into `World::objects`.
pub type ObjId = u16;

/// What a grid slot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Slot {
    #[default]
    Empty,
    Wall,
    /// An open door between rooms (passable; not one of the env's object instances).
    Door,
    Obj(ObjId),
}

impl Slot {
    pub fn is_empty(self) -> bool {
        self == Slot::Empty
    }
    pub fn obj(self) -> Option<ObjId> {
        match self {
            Slot::Obj(id) => Some(id),
            _ => None,
        }
    }
}

/// One layer of a cell: its furniture slot and its object slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Layer {
    pub furniture: Slot,
    pub object: Slot,
}

/// A cell: layers 0 (bottom), 1 (middle), 2 (top).
pub type Cell = [Layer; 3];

/// A cell coordinate, `x` the column and `y` the row from the top-left wall corner.
pub type Pos = [i16; 2];

/// Where a carried object is (`cur_pos == (-1, -1)`).
pub const CARRIED: Pos = [-1, -1];

/// Facing direction, MiniGrid's order: 0 east (+x), 1 south (+y), 2 west, 3 north.
pub fn dir_vec(dir: u8) -> [i16; 2] {
    [[1, 0], [0, 1], [-1, 0], [0, -1]][(dir & 3) as usize]
}

/// `nextto`'s geometry: two boxes (top-left cell and size) are edge-adjacent, a gap of exactly
/// one along one axis while overlapping on the other.
pub fn boxes_touch(p1: Pos, s1: [i16; 2], p2: Pos, s2: [i16; 2]) -> bool {
    let (l1, b1, r1, t1) = (p1[0], p1[1], p1[0] + s1[0] - 1, p1[1] + s1[1] - 1);
    let (l2, b2, r2, t2) = (p2[0], p2[1], p2[0] + s2[0] - 1, p2[1] + s2[1] - 1);
    (l1 <= r2 && l2 <= r1 && (b2 - t1 == 1 || b1 - t2 == 1))
        || (t1 >= b2 && t2 >= b1 && (l1 - r2 == 1 || l2 - r1 == 1))
}

/// One object instance (the env's `obj_instances`, in their order).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Obj {
    pub kind: Kind,
    pub colour: Colour,
    /// Top-left cell (furniture) or cell (objects); [`CARRIED`] while carried.
    pub pos: Pos,
    /// The values of its abilities (`ability::*` bits; only those its kind has are ever set).
    pub states: u8,
    /// The `inside` pointer: set by `drop_in` (or a task), cleared by `pickup`.
    pub inside_of: Option<ObjId>,
}

impl Obj {
    pub fn new(kind: Kind, pos: Pos) -> Obj {
        Obj {
            kind,
            colour: kind.info().colour,
            pos,
            states: 0,
            inside_of: None,
        }
    }
    pub fn get(&self, a: u8) -> bool {
        self.states & a != 0
    }
    pub fn set(&mut self, a: u8, v: bool) {
        if v {
            self.states |= a;
        } else {
            self.states &= !a;
        }
    }
    pub fn is_furniture(&self) -> bool {
        self.kind.is_furniture()
    }
    pub fn carried(&self) -> bool {
        self.pos == CARRIED
    }
    /// Width and height in cells (1×1 for objects).
    pub fn size(&self) -> [i16; 2] {
        match self.kind.info().furniture {
            Some(f) => [f.width as i16, f.height as i16],
            None => [1, 1],
        }
    }
    /// The cells it covers (furniture: its whole footprint; a carried object: [`CARRIED`]).
    pub fn cells(&self) -> impl Iterator<Item = Pos> + '_ {
        let [w, h] = if self.is_furniture() {
            self.size()
        } else {
            [1, 1]
        };
        // The footprint's order is the authors' `all_pos`: column by column.
        (0..w).flat_map(move |dx| (0..h).map(move |dy| [self.pos[0] + dx, self.pos[1] + dy]))
    }
}

/// A room of the `RoomGrid` (walls included).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Room {
    pub top: Pos,
    pub size: [i16; 2],
}

/// The 15 primitive actions, numbered as `MiniBehaviorEnv.Actions`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    Left,
    Right,
    Forward,
    Toggle,
    Open,
    Close,
    Slice,
    Cook,
    DropIn,
    /// `pickup_k`: the object on layer k of the front cell.
    Pickup(u8),
    /// `drop_k`: the carried object onto layer k of the front cell.
    Drop(u8),
}

impl Action {
    pub const ALL: [Action; 15] = [
        Action::Left,
        Action::Right,
        Action::Forward,
        Action::Toggle,
        Action::Open,
        Action::Close,
        Action::Slice,
        Action::Cook,
        Action::DropIn,
        Action::Pickup(0),
        Action::Pickup(1),
        Action::Pickup(2),
        Action::Drop(0),
        Action::Drop(1),
        Action::Drop(2),
    ];
    pub fn code(self) -> u8 {
        match self {
            Action::Left => 0,
            Action::Right => 1,
            Action::Forward => 2,
            Action::Toggle => 3,
            Action::Open => 4,
            Action::Close => 5,
            Action::Slice => 6,
            Action::Cook => 7,
            Action::DropIn => 8,
            Action::Pickup(k) => 9 + k.min(2),
            Action::Drop(k) => 12 + k.min(2),
        }
    }
    pub fn from_code(c: u8) -> Option<Action> {
        Action::ALL.get(c as usize).copied()
    }
    /// The env's action name (`pickup_0`, `drop_in`, …).
    pub fn name(self) -> &'static str {
        [
            "left", "right", "forward", "toggle", "open", "close", "slice", "cook", "drop_in",
            "pickup_0", "pickup_1", "pickup_2", "drop_0", "drop_1", "drop_2",
        ][self.code() as usize]
    }
    pub fn from_name(s: &str) -> Option<Action> {
        Action::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// The whole world state.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct World {
    pub width: i16,
    pub height: i16,
    pub rooms: Vec<Room>,
    /// Row-major, `width × height`.
    pub cells: Vec<Cell>,
    pub objects: Vec<Obj>,
    /// The doors between rooms (their cells hold [`Slot::Door`] on every layer).
    pub doors: Vec<Pos>,
    pub agent: Pos,
    pub dir: u8,
    pub carrying: Option<ObjId>,
}

/// What an action did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepOutcome {
    /// The env's `action_done`: false when the action had no effect.
    pub effective: bool,
}

impl World {
    /// An empty grid of one room per `rooms` entry, walls drawn around each room.
    pub fn new(width: i16, height: i16, rooms: Vec<Room>) -> World {
        let mut w = World {
            width,
            height,
            rooms,
            cells: vec![Cell::default(); (width as usize) * (height as usize)],
            objects: Vec::new(),
            doors: Vec::new(),
            agent: [1, 1],
            dir: 0,
            carrying: None,
        };
        for r in w.rooms.clone() {
            let [x0, y0] = r.top;
            let [sw, sh] = r.size;
            for x in x0..x0 + sw {
                w.set_furniture_all([x, y0], Slot::Wall);
                w.set_furniture_all([x, y0 + sh - 1], Slot::Wall);
            }
            for y in y0..y0 + sh {
                w.set_furniture_all([x0, y], Slot::Wall);
                w.set_furniture_all([x0 + sw - 1, y], Slot::Wall);
            }
        }
        w
    }

    pub fn in_bounds(&self, p: Pos) -> bool {
        p[0] >= 0 && p[1] >= 0 && p[0] < self.width && p[1] < self.height
    }
    fn index(&self, p: Pos) -> usize {
        p[1] as usize * self.width as usize + p[0] as usize
    }
    /// The cell at `p` (an empty cell outside the grid).
    pub fn cell(&self, p: Pos) -> Cell {
        if self.in_bounds(p) {
            self.cells[self.index(p)]
        } else {
            Cell::default()
        }
    }
    pub fn cell_mut(&mut self, p: Pos) -> &mut Cell {
        let i = self.index(p);
        &mut self.cells[i]
    }
    fn set_furniture_all(&mut self, p: Pos, s: Slot) {
        for l in self.cell_mut(p) {
            l.furniture = s;
        }
    }
    /// Whether the agent may step onto `p`: every slot of it empty, an open door, or walkable
    /// furniture (a bed); walls and every other furniture or object block.
    pub fn walkable(&self, p: Pos) -> bool {
        self.in_bounds(p)
            && self.cell(p).iter().all(|l| {
                [l.furniture, l.object].into_iter().all(|s| match s {
                    Slot::Empty | Slot::Door => true,
                    Slot::Wall => false,
                    Slot::Obj(id) => self.objects[id as usize].kind.info().walkable,
                })
            })
    }

    /// Whether nothing at all is in the cell (no furniture, object, wall or door on any layer).
    pub fn is_empty(&self, p: Pos) -> bool {
        self.cell(p)
            .iter()
            .all(|l| l.furniture.is_empty() && l.object.is_empty())
    }

    /// Adds an object to the instances (not yet on the grid).
    pub fn add(&mut self, kind: Kind) -> ObjId {
        self.objects.push(Obj::new(kind, CARRIED));
        (self.objects.len() - 1) as ObjId
    }
    /// `put_obj`: furniture into every cell of its footprint on every layer it fills; an object
    /// into the object slot of layer `level` of `p`.
    pub fn put(&mut self, id: ObjId, p: Pos, level: usize) {
        self.objects[id as usize].pos = p;
        let o = self.objects[id as usize].clone();
        match o.kind.info().furniture {
            Some(f) => {
                let cells: Vec<Pos> = o.cells().collect();
                for c in cells {
                    for (k, l) in self.cell_mut(c).iter_mut().enumerate() {
                        if f.layers & (1 << k) != 0 {
                            l.furniture = Slot::Obj(id);
                        }
                    }
                }
            }
            None => self.cell_mut(p)[level].object = Slot::Obj(id),
        }
    }
    /// An open door at `p` (replacing the wall there).
    pub fn put_door(&mut self, p: Pos) {
        self.set_furniture_all(p, Slot::Door);
        self.doors.push(p);
    }

    /// The cell in front of the agent.
    pub fn front(&self) -> Pos {
        let d = dir_vec(self.dir);
        [self.agent[0] + d[0], self.agent[1] + d[1]]
    }

    /// The layer of a (non-carried) object: the index of its object slot in its cell.
    pub fn level(&self, id: ObjId) -> Option<usize> {
        let o = &self.objects[id as usize];
        if o.is_furniture() || o.carried() {
            return None;
        }
        self.cell(o.pos)
            .iter()
            .position(|l| l.object == Slot::Obj(id))
    }

    /// The index of an object by its env name (`plate_2`).
    pub fn names(&self) -> Vec<String> {
        let mut counts = std::collections::HashMap::<Kind, usize>::new();
        self.objects
            .iter()
            .map(|o| {
                let k = counts.entry(o.kind).or_default();
                *k += 1;
                format!("{}_{}", o.kind.name(), *k - 1)
            })
            .collect()
    }

    /// The room holding `p`, by index (the first room whose interior or wall covers it).
    pub fn room_of(&self, p: Pos) -> Option<usize> {
        // `room_from_pos`: rooms are tiled every `size - 1` cells (walls shared).
        self.rooms.iter().position(|r| {
            p[0] >= r.top[0]
                && p[1] >= r.top[1]
                && p[0] < r.top[0] + r.size[0] - 1
                && p[1] < r.top[1] + r.size[1] - 1
        })
    }

    // ---- states and relations ------------------------------------------------------------

    /// `inreachofrobot`: carried, or covering the front cell; never while inside a closed
    /// openable container.
    pub fn in_reach(&self, id: ObjId) -> bool {
        let o = &self.objects[id as usize];
        if let Some(c) = o.inside_of {
            let c = &self.objects[c as usize];
            if c.kind.has(ability::OPEN) && !c.get(ability::OPEN) {
                return false;
            }
        }
        if o.carried() {
            return true;
        }
        let f = self.front();
        if o.is_furniture() {
            o.cells().any(|c| c == f)
        } else {
            o.pos == f
        }
    }

    /// `atsamelocation(a, b)`: their cells intersect (a carried object is at (-1, -1)).
    pub fn at_same_location(&self, a: ObjId, b: ObjId) -> bool {
        let (oa, ob) = (&self.objects[a as usize], &self.objects[b as usize]);
        oa.cells().any(|p| ob.cells().any(|q| p == q))
    }

    /// `onTop(a, b)`: `a` is not carried, `b` is in `a`'s (top-left) cell, and `a`'s highest slot
    /// comes after `b`'s highest in the cell's order `[f0, o0, f1, o1, f2, o2]`.
    pub fn on_top(&self, a: ObjId, b: ObjId) -> bool {
        if a == b {
            return false;
        }
        let oa = &self.objects[a as usize];
        if oa.carried() {
            return false;
        }
        let cell = self.cell(oa.pos);
        let highest = |id: ObjId| {
            (0..6)
                .rev()
                .find(|&i| {
                    let l = cell[i / 2];
                    (if i % 2 == 0 { l.furniture } else { l.object }) == Slot::Obj(id)
                })
                .map(|i| i as i32)
        };
        match (highest(a), highest(b)) {
            (Some(ia), Some(ib)) => ia > ib,
            _ => false,
        }
    }

    /// `inside(a, b)`: the pointer.
    pub fn inside(&self, a: ObjId, b: ObjId) -> bool {
        a != b && self.objects[a as usize].inside_of == Some(b)
    }

    /// `nextto(a, b)`: their bounding boxes (from `pos`, as the authors compute them, carried
    /// objects at (-1, -1)) touch along an edge with a gap of exactly one cell.
    pub fn next_to(&self, a: ObjId, b: ObjId) -> bool {
        let (oa, ob) = (&self.objects[a as usize], &self.objects[b as usize]);
        a != b && boxes_touch(oa.pos, oa.size(), ob.pos, ob.size())
    }

    /// `freezable`: inside an electric refrigerator.
    fn frozen(&self, id: ObjId) -> bool {
        self.objects[id as usize]
            .inside_of
            .is_some_and(|c| self.objects[c as usize].kind == Kind::ElectricRefrigerator)
    }

    /// `update_states`: the automatic rules, as they settle after one pass of the authors' lazy
    /// reads. Soaked (not reversible): sharing a cell with a toggled-on sink. Then stained (not
    /// reversible the other way): cleared by sharing a cell with a soaked cleaning tool; dusty:
    /// cleared by sharing a cell with any cleaning tool. Frozen: inside a refrigerator.
    pub fn update_states(&mut self) {
        let n = self.objects.len() as ObjId;
        let water: Vec<ObjId> = (0..n)
            .filter(|&i| {
                let o = &self.objects[i as usize];
                matches!(o.kind, Kind::Sink | Kind::Teapot)
                    && o.kind.has(ability::TOGGLED_ON)
                    && o.get(ability::TOGGLED_ON)
            })
            .collect();
        for i in 0..n {
            if self.objects[i as usize].kind.has(ability::SOAKED)
                && water.iter().any(|&w| self.at_same_location(i, w))
            {
                self.objects[i as usize].set(ability::SOAKED, true);
            }
        }
        let tools: Vec<ObjId> = (0..n)
            .filter(|&i| self.objects[i as usize].kind.info().cleaning_tool)
            .collect();
        for i in 0..n {
            let kind = self.objects[i as usize].kind;
            if kind.has(ability::STAINED)
                && tools.iter().any(|&t| {
                    self.objects[t as usize].get(ability::SOAKED) && self.at_same_location(i, t)
                })
            {
                self.objects[i as usize].set(ability::STAINED, false);
            }
            if kind.has(ability::DUSTY) && tools.iter().any(|&t| self.at_same_location(i, t)) {
                self.objects[i as usize].set(ability::DUSTY, false);
            }
            if kind.has(ability::FROZEN) {
                let f = self.frozen(i);
                self.objects[i as usize].set(ability::FROZEN, f);
            }
        }
    }

    // ---- actions -------------------------------------------------------------------------

    /// `BaseAction.can`: the object accepts the action and is in reach.
    fn can(&self, id: ObjId, action: u8) -> bool {
        self.objects[id as usize].kind.accepts(action) && self.in_reach(id)
    }

    /// `Drop.drop_dims`: layers of `p` with neither furniture nor object, whose layer below holds
    /// something (the floor counts for layer 0).
    pub fn drop_levels(&self, p: Pos) -> Vec<usize> {
        let cell = self.cell(p);
        (0..3)
            .filter(|&i| {
                let free = cell[i].furniture.is_empty() && cell[i].object.is_empty();
                let below =
                    i == 0 || !cell[i - 1].furniture.is_empty() || !cell[i - 1].object.is_empty();
                free && below
            })
            .collect()
    }

    /// `DropIn.drop_dims`: layers of `p` whose object slot is free, whose furniture may contain
    /// that layer (and is open, when it opens), and whose layer below holds an object (layer 0
    /// always qualifies).
    pub fn drop_in_levels(&self, p: Pos) -> Vec<usize> {
        let cell = self.cell(p);
        (0..3)
            .filter(|&i| {
                let Slot::Obj(f) = cell[i].furniture else {
                    return false;
                };
                let fo = &self.objects[f as usize];
                let contains = fo
                    .kind
                    .info()
                    .furniture
                    .is_some_and(|fp| fp.contains & (1 << i) != 0);
                let open = !fo.kind.has(ability::OPEN) || fo.get(ability::OPEN);
                let below = i == 0 || !cell[i - 1].object.is_empty();
                cell[i].object.is_empty() && contains && open && below
            })
            .collect()
    }

    /// One primitive action, then the automatic state updates.
    pub fn step(&mut self, action: Action) -> StepOutcome {
        let effective = self.act(action);
        self.update_states();
        StepOutcome { effective }
    }

    fn act(&mut self, action: Action) -> bool {
        let front = self.front();
        match action {
            Action::Left => {
                self.dir = (self.dir + 3) % 4;
                true
            }
            Action::Right => {
                self.dir = (self.dir + 1) % 4;
                true
            }
            Action::Forward => {
                let ok = self.walkable(front);
                if ok {
                    self.agent = front;
                }
                ok
            }
            Action::Pickup(k) => {
                let k = k.min(2) as usize;
                let l = self.cell(front)[k];
                for s in [l.furniture, l.object] {
                    let Slot::Obj(id) = s else { continue };
                    if self.carrying.is_none()
                        && !self.objects[id as usize].carried()
                        && self.can(id, accepts::PICKUP)
                    {
                        self.pickup(id);
                        return true;
                    }
                }
                false
            }
            Action::Drop(_) | Action::DropIn => {
                let Some(id) = self.carrying else {
                    return false;
                };
                let into = action == Action::DropIn;
                let key = if into {
                    accepts::DROP_IN
                } else {
                    accepts::DROP
                };
                if !self.can(id, key) {
                    return false;
                }
                let levels = if into {
                    self.drop_in_levels(front)
                } else {
                    self.drop_levels(front)
                };
                let level = match action {
                    // `np.random.choice` over the options: in practice there is at most one
                    // (containers fill bottom-up); the lowest is taken.
                    Action::DropIn => levels.first().copied(),
                    Action::Drop(k) => levels.iter().copied().find(|&l| l == k as usize),
                    _ => None,
                };
                let Some(level) = level else {
                    return false;
                };
                self.carrying = None;
                self.objects[id as usize].pos = front;
                self.cell_mut(front)[level].object = Slot::Obj(id);
                if into {
                    let f = self.cell(front)[level].furniture.obj();
                    self.objects[id as usize].inside_of = f;
                }
                true
            }
            Action::Toggle | Action::Open | Action::Close | Action::Slice | Action::Cook => {
                let key = match action {
                    Action::Toggle => accepts::TOGGLE,
                    Action::Open => accepts::OPEN,
                    Action::Close => accepts::CLOSE,
                    Action::Slice => accepts::SLICE,
                    _ => accepts::COOK,
                };
                let cell = self.cell(front);
                for l in cell {
                    for s in [l.furniture, l.object] {
                        let Slot::Obj(id) = s else { continue };
                        if self.can(id, key) && self.tool_ready(action) {
                            let o = &mut self.objects[id as usize];
                            match action {
                                Action::Toggle => {
                                    let on = o.get(ability::TOGGLED_ON);
                                    o.set(ability::TOGGLED_ON, !on);
                                }
                                Action::Open => o.set(ability::OPEN, true),
                                Action::Close => o.set(ability::OPEN, false),
                                Action::Slice => o.set(ability::SLICED, true),
                                _ => o.set(ability::COOKED, true),
                            }
                            return true;
                        }
                    }
                }
                false
            }
        }
    }

    /// `slice` needs a knife in hand; `cook` a pan in hand and a toggled-on stove in the agent's
    /// own cell: no task has a pan, so cooking never happens.
    fn tool_ready(&self, action: Action) -> bool {
        match action {
            Action::Slice => self
                .carrying
                .is_some_and(|c| self.objects[c as usize].kind == Kind::Knife),
            Action::Cook => false,
            _ => true,
        }
    }

    /// `Pickup.do`: out of the grid, the objects above it in that cell shift down one layer
    /// (gaps included), and its `inside` pointer is cleared when furniture is on its layer.
    fn pickup(&mut self, id: ObjId) {
        let p = self.objects[id as usize].pos;
        let level = self
            .level(id)
            .expect("a pickable object on the grid has a level");
        let cell = self.cell_mut(p);
        for k in level..2 {
            cell[k].object = cell[k + 1].object;
        }
        cell[2].object = Slot::Empty;
        let furniture = cell[level].furniture;
        let o = &mut self.objects[id as usize];
        o.pos = CARRIED;
        if !furniture.is_empty() {
            o.inside_of = None;
        }
        self.carrying = Some(id);
    }
}

#[cfg(test)]
mod tests;
