//! MiniGrid's world objects and the rules that live on them (`can_overlap`, `can_pickup`, `toggle`),
//! after Farama MiniGrid's `WorldObj` subclasses. The two rule sets differ only here.

use serde::{Deserialize, Serialize};

/// Which dynamics an env follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RuleSet {
    /// The authors' variant (PDSketch/ABIL's gym_minigrid copy): keys can be walked over, doors never,
    /// even when open. The default for the paper's tasks.
    #[default]
    Abil,
    /// Upstream Farama MiniGrid 3.x: open doors can be walked through, keys block.
    Minigrid,
}

impl RuleSet {
    pub fn name(self) -> &'static str {
        match self {
            RuleSet::Abil => "abil",
            RuleSet::Minigrid => "minigrid",
        }
    }
}

impl std::str::FromStr for RuleSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "abil" => Ok(RuleSet::Abil),
            "minigrid" => Ok(RuleSet::Minigrid),
            _ => Err(format!(
                "unknown rule set `{s}` (expected `abil` or `minigrid`)"
            )),
        }
    }
}

/// Object types with MiniGrid's `OBJECT_TO_IDX` codes. `unseen` (0), `empty` (1) and `agent` (10) are
/// encodings, not objects, and have no variant here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum ObjType {
    Wall = 2,
    Floor = 3,
    Door = 4,
    Key = 5,
    Ball = 6,
    Box = 7,
    Goal = 8,
    Lava = 9,
}

impl ObjType {
    pub const ALL: [ObjType; 8] = [
        ObjType::Wall,
        ObjType::Floor,
        ObjType::Door,
        ObjType::Key,
        ObjType::Ball,
        ObjType::Box,
        ObjType::Goal,
        ObjType::Lava,
    ];
    /// The pickable shapes the paper's generators draw from.
    pub const SHAPES: [ObjType; 3] = [ObjType::Key, ObjType::Ball, ObjType::Box];

    /// MiniGrid's `OBJECT_TO_IDX`.
    pub fn idx(self) -> u8 {
        self as u8
    }
    pub fn from_idx(idx: u8) -> Option<ObjType> {
        ObjType::ALL.into_iter().find(|t| t.idx() == idx)
    }
    pub fn name(self) -> &'static str {
        match self {
            ObjType::Wall => "wall",
            ObjType::Floor => "floor",
            ObjType::Door => "door",
            ObjType::Key => "key",
            ObjType::Ball => "ball",
            ObjType::Box => "box",
            ObjType::Goal => "goal",
            ObjType::Lava => "lava",
        }
    }
    pub fn from_name(name: &str) -> Option<ObjType> {
        ObjType::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The six MiniGrid colours with their `COLOR_TO_IDX` codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum Colour {
    Red = 0,
    Green = 1,
    Blue = 2,
    Purple = 3,
    Yellow = 4,
    Grey = 5,
}

impl Colour {
    /// In `COLOR_TO_IDX` order.
    pub const ALL: [Colour; 6] = [
        Colour::Red,
        Colour::Green,
        Colour::Blue,
        Colour::Purple,
        Colour::Yellow,
        Colour::Grey,
    ];
    /// MiniGrid's `COLOR_NAMES` (sorted by name): the order random colour draws index into.
    pub const SAMPLING_ORDER: [Colour; 6] = [
        Colour::Blue,
        Colour::Green,
        Colour::Grey,
        Colour::Purple,
        Colour::Red,
        Colour::Yellow,
    ];

    pub fn idx(self) -> u8 {
        self as u8
    }
    pub fn from_idx(idx: u8) -> Option<Colour> {
        Colour::ALL.get(idx as usize).copied()
    }
    pub fn name(self) -> &'static str {
        match self {
            Colour::Red => "red",
            Colour::Green => "green",
            Colour::Blue => "blue",
            Colour::Purple => "purple",
            Colour::Yellow => "yellow",
            Colour::Grey => "grey",
        }
    }
    pub fn from_name(name: &str) -> Option<Colour> {
        Colour::ALL.into_iter().find(|c| c.name() == name)
    }
    /// MiniGrid's `COLORS` RGB values.
    pub fn rgb(self) -> [u8; 3] {
        match self {
            Colour::Red => [255, 0, 0],
            Colour::Green => [0, 255, 0],
            Colour::Blue => [0, 0, 255],
            Colour::Purple => [112, 39, 195],
            Colour::Yellow => [255, 255, 0],
            Colour::Grey => [100, 100, 100],
        }
    }
}

/// A door's state with MiniGrid's `STATE_TO_IDX` codes. Other objects always encode state 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum DoorState {
    Open = 0,
    #[default]
    Closed = 1,
    Locked = 2,
}

impl DoorState {
    pub fn from_idx(idx: u8) -> Option<DoorState> {
        match idx {
            0 => Some(DoorState::Open),
            1 => Some(DoorState::Closed),
            2 => Some(DoorState::Locked),
            _ => None,
        }
    }
}

/// Stable identity of an object within one episode (survives pickup and drop). Assigned in row-major
/// scan order of the initial grid, then box contents, then the carried object.
pub type ObjId = u16;

/// What a box holds (MiniGrid's `Box.contains`); revealed in its cell when the box is toggled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Contents {
    pub kind: ObjType,
    pub colour: Colour,
    pub door: DoorState,
    pub id: ObjId,
}

/// One world object. Small and `Copy` so grids clone cheaply and the hot loop never allocates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Obj {
    pub kind: ObjType,
    pub colour: Colour,
    /// Only meaningful for doors.
    pub door: DoorState,
    pub id: ObjId,
    /// Only meaningful for boxes.
    pub contains: Option<Contents>,
}

/// What toggling an object did to its cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Toggled {
    /// Nothing happened (walls, keys, a locked door without its key …).
    Nothing,
    /// The object changed in place (a door opened, closed or was unlocked).
    Changed,
    /// The object is replaced by this (a box by its contents: `None` leaves the cell empty).
    ReplacedBy(Option<Obj>),
}

impl Obj {
    /// A fresh object; its id is assigned when it is put into a `World`.
    pub fn new(kind: ObjType, colour: Colour) -> Obj {
        Obj {
            kind,
            colour,
            door: DoorState::Closed,
            id: 0,
            contains: None,
        }
    }
    pub fn door(colour: Colour, state: DoorState) -> Obj {
        Obj {
            door: state,
            ..Obj::new(ObjType::Door, colour)
        }
    }
    pub fn wall() -> Obj {
        Obj::new(ObjType::Wall, Colour::Grey)
    }

    /// MiniGrid's 3-channel encoding `(type, colour, state)`.
    pub fn encode(&self) -> [u8; 3] {
        let state = if self.kind == ObjType::Door {
            self.door as u8
        } else {
            0
        };
        [self.kind.idx(), self.colour.idx(), state]
    }

    /// Decodes `(type, colour, state)`; `None` for codes that are not an object (unseen, empty, agent,
    /// out of range). A non-door with a non-zero state is accepted (MiniGrid ignores it).
    pub fn decode(code: [u8; 3]) -> Option<Obj> {
        let kind = ObjType::from_idx(code[0])?;
        let colour = Colour::from_idx(code[1])?;
        let mut obj = Obj::new(kind, colour);
        if kind == ObjType::Door {
            obj.door = DoorState::from_idx(code[2])?;
        }
        Some(obj)
    }

    pub fn is_open(&self) -> bool {
        self.kind == ObjType::Door && self.door == DoorState::Open
    }

    /// Whether the agent may stand on this object's cell.
    pub fn can_overlap(&self, rules: RuleSet) -> bool {
        match self.kind {
            ObjType::Floor | ObjType::Goal | ObjType::Lava => true,
            ObjType::Door => rules == RuleSet::Minigrid && self.door == DoorState::Open,
            ObjType::Key => rules == RuleSet::Abil,
            ObjType::Wall | ObjType::Ball | ObjType::Box => false,
        }
    }

    pub fn can_pickup(&self) -> bool {
        matches!(self.kind, ObjType::Key | ObjType::Ball | ObjType::Box)
    }

    /// MiniGrid's `toggle`, with the agent carrying `carrying`. Same in both rule sets: a locked door
    /// opens only with a key of its colour (the key stays in hand), an unlocked door flips, a box is
    /// replaced by its contents.
    pub fn toggle(&mut self, carrying: Option<&Obj>) -> Toggled {
        match self.kind {
            ObjType::Door => match self.door {
                DoorState::Locked => {
                    let has_key =
                        carrying.is_some_and(|c| c.kind == ObjType::Key && c.colour == self.colour);
                    if has_key {
                        self.door = DoorState::Open;
                        Toggled::Changed
                    } else {
                        Toggled::Nothing
                    }
                }
                DoorState::Open => {
                    self.door = DoorState::Closed;
                    Toggled::Changed
                }
                DoorState::Closed => {
                    self.door = DoorState::Open;
                    Toggled::Changed
                }
            },
            ObjType::Box => Toggled::ReplacedBy(self.contains.map(|c| Obj {
                kind: c.kind,
                colour: c.colour,
                door: c.door,
                id: c.id,
                contains: None,
            })),
            _ => Toggled::Nothing,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_round_trips_for_every_object_code() {
        for kind in ObjType::ALL {
            for colour in Colour::ALL {
                let states: &[u8] = if kind == ObjType::Door {
                    &[0, 1, 2]
                } else {
                    &[0]
                };
                for &s in states {
                    let code = [kind.idx(), colour.idx(), s];
                    assert_eq!(Obj::decode(code).unwrap().encode(), code);
                }
            }
        }
        assert!(Obj::decode([1, 0, 0]).is_none(), "empty is not an object");
        assert!(Obj::decode([10, 0, 0]).is_none(), "agent is not an object");
        assert!(
            Obj::decode([4, 0, 3]).is_none(),
            "door state 3 does not exist"
        );
    }

    #[test]
    fn keys_are_walkable_only_under_abil_rules() {
        let key = Obj::new(ObjType::Key, Colour::Red);
        assert!(key.can_overlap(RuleSet::Abil));
        assert!(!key.can_overlap(RuleSet::Minigrid));
    }

    #[test]
    fn open_doors_are_walkable_only_under_minigrid_rules() {
        let open = Obj::door(Colour::Red, DoorState::Open);
        assert!(open.can_overlap(RuleSet::Minigrid));
        assert!(!open.can_overlap(RuleSet::Abil));
        for rules in [RuleSet::Abil, RuleSet::Minigrid] {
            assert!(!Obj::door(Colour::Red, DoorState::Closed).can_overlap(rules));
            assert!(!Obj::door(Colour::Red, DoorState::Locked).can_overlap(rules));
        }
    }

    #[test]
    fn locked_door_opens_only_with_a_key_of_its_colour() {
        let mut door = Obj::door(Colour::Blue, DoorState::Locked);
        let wrong = Obj::new(ObjType::Key, Colour::Red);
        let ball = Obj::new(ObjType::Ball, Colour::Blue);
        assert_eq!(door.toggle(None), Toggled::Nothing);
        assert_eq!(door.toggle(Some(&wrong)), Toggled::Nothing);
        assert_eq!(door.toggle(Some(&ball)), Toggled::Nothing);
        assert_eq!(door.door, DoorState::Locked);
        let right = Obj::new(ObjType::Key, Colour::Blue);
        assert_eq!(door.toggle(Some(&right)), Toggled::Changed);
        assert_eq!(door.door, DoorState::Open);
    }

    #[test]
    fn unlocked_door_toggle_flips_open_and_closed() {
        let mut door = Obj::door(Colour::Green, DoorState::Closed);
        door.toggle(None);
        assert!(door.is_open());
        door.toggle(None);
        assert_eq!(door.door, DoorState::Closed);
    }

    #[test]
    fn toggling_a_box_reveals_its_contents() {
        let mut bx = Obj::new(ObjType::Box, Colour::Purple);
        assert_eq!(bx.toggle(None), Toggled::ReplacedBy(None));
        bx.contains = Some(Contents {
            kind: ObjType::Key,
            colour: Colour::Yellow,
            door: DoorState::Closed,
            id: 7,
        });
        match bx.toggle(None) {
            Toggled::ReplacedBy(Some(o)) => {
                assert_eq!((o.kind, o.colour, o.id), (ObjType::Key, Colour::Yellow, 7))
            }
            other => panic!("expected the key, got {other:?}"),
        }
    }
}
