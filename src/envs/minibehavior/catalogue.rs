//! The object catalogue of Mini-BEHAVIOR as the ABIL authors' copy ships it: every type the 13
//! tasks use, its index in `OBJECT_TO_IDX`, its default colour, its furniture footprint (size,
//! the layers it fills, the layers `drop_in` may use), whether it can be walked over, its
//! abilities (the absolute states it has) and the actions it accepts (`object_actions.json`).

use serde::{Deserialize, Serialize};

/// The 14 colours, numbered as `COLOR_TO_IDX`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Colour {
    Red,
    Green,
    Blue,
    Purple,
    Yellow,
    Grey,
    Orange,
    White,
    LGreen,
    Brown,
    Pink,
    LBlue,
    Tan,
    Black,
}

impl Colour {
    pub const ALL: [Colour; 14] = [
        Colour::Red,
        Colour::Green,
        Colour::Blue,
        Colour::Purple,
        Colour::Yellow,
        Colour::Grey,
        Colour::Orange,
        Colour::White,
        Colour::LGreen,
        Colour::Brown,
        Colour::Pink,
        Colour::LBlue,
        Colour::Tan,
        Colour::Black,
    ];
    pub fn index(self) -> u8 {
        self as u8
    }
    pub fn name(self) -> &'static str {
        [
            "red", "green", "blue", "purple", "yellow", "grey", "orange", "white", "l_green",
            "brown", "pink", "l_blue", "tan", "black",
        ][self as usize]
    }
    pub fn from_name(s: &str) -> Option<Colour> {
        Colour::ALL.into_iter().find(|c| c.name() == s)
    }
    /// The upstream `COLORS` table.
    pub fn rgb(self) -> [u8; 3] {
        [
            [128, 0, 32],
            [0, 255, 0],
            [0, 0, 255],
            [112, 39, 195],
            [255, 255, 0],
            [100, 100, 100],
            [255, 165, 0],
            [255, 255, 255],
            [46, 139, 87],
            [101, 67, 33],
            [255, 192, 203],
            [48, 132, 158],
            [176, 142, 103],
            [0, 0, 0],
        ][self as usize]
    }
}

/// An object's absolute states (its abilities), one bit each, in the traces' key order.
pub mod ability {
    pub const COOKED: u8 = 1 << 0;
    pub const DUSTY: u8 = 1 << 1;
    pub const FROZEN: u8 = 1 << 2;
    pub const OPEN: u8 = 1 << 3;
    pub const SLICED: u8 = 1 << 4;
    pub const SOAKED: u8 = 1 << 5;
    pub const STAINED: u8 = 1 << 6;
    pub const TOGGLED_ON: u8 = 1 << 7;
    /// The state keys as `object_properties.json` names them, bit by bit.
    pub const KEYS: [&str; 8] = [
        "cookable",
        "dustyable",
        "freezable",
        "openable",
        "sliceable",
        "soakable",
        "stainable",
        "toggleable",
    ];
}

/// The actions an object accepts (`object_actions.json`), one bit each.
pub mod accepts {
    pub const PICKUP: u8 = 1 << 0;
    pub const DROP: u8 = 1 << 1;
    pub const DROP_IN: u8 = 1 << 2;
    pub const TOGGLE: u8 = 1 << 3;
    pub const OPEN: u8 = 1 << 4;
    pub const CLOSE: u8 = 1 << 5;
    pub const SLICE: u8 = 1 << 6;
    pub const COOK: u8 = 1 << 7;
    /// What every small object accepts.
    pub const CARRY: u8 = PICKUP | DROP | DROP_IN;
}

/// A multi-cell furniture piece's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Footprint {
    pub width: u8,
    pub height: u8,
    /// The layers it fills in each of its cells (bit k = layer k).
    pub layers: u8,
    /// The layers `drop_in` may put an object on (bit k = layer k).
    pub contains: u8,
}

/// What the catalogue says about one type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KindInfo {
    pub name: &'static str,
    /// Index in `OBJECT_TO_IDX` (the type part of the learners' features).
    pub index: u8,
    pub colour: Colour,
    pub furniture: Option<Footprint>,
    /// The agent may walk over it (bed; open doors).
    pub walkable: bool,
    /// Abilities (`ability::*` bits).
    pub abilities: u8,
    /// Accepted actions (`accepts::*` bits).
    pub accepts: u8,
    /// A cleaning tool (`cleaningTool` property: rag, towel).
    pub cleaning_tool: bool,
}

macro_rules! kinds {
    ($( $variant:ident $name:literal $index:literal $colour:ident
        $furn:tt walk=$walk:literal ab=[$($ab:ident)*] acc=[$($acc:ident)*] tool=$tool:literal; )*) => {
        /// Every type the tasks use, plus `Wall` and `Door`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum Kind { $($variant,)* }

        impl Kind {
            pub const ALL: &'static [Kind] = &[$(Kind::$variant,)*];
            pub fn info(self) -> &'static KindInfo {
                match self { $(Kind::$variant => &KindInfo {
                    name: $name,
                    index: $index,
                    colour: Colour::$colour,
                    furniture: kinds!(@furn $furn),
                    walkable: $walk,
                    abilities: 0 $(| ability::$ab)*,
                    accepts: 0 $(| accepts::$acc)*,
                    cleaning_tool: $tool,
                },)* }
            }
        }
    };
    (@furn -) => { None };
    (@furn ($w:literal x $h:literal layers $l:literal contains $c:literal)) => {
        Some(Footprint { width: $w, height: $h, layers: $l, contains: $c })
    };
}

// name, OBJECT_TO_IDX, default colour, footprint (layers/contains as bit masks), walkable,
// abilities, accepted actions, cleaning tool.
kinds! {
    Apple "apple" 2 White - walk=false ab=[COOKED FROZEN SLICED] acc=[CARRY SLICE COOK] tool=false;
    Ashcan "ashcan" 3 Blue (1 x 1 layers 0b111 contains 0b111) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Basket "basket" 7 White - walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Bed "bed" 8 Purple (3 x 2 layers 0b001 contains 0b000) walk=true ab=[DUSTY STAINED] acc=[] tool=false;
    Book "book" 12 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
    Bucket "bucket" 16 LBlue (1 x 2 layers 0b001 contains 0b001) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Cabinet "cabinet" 17 Brown (2 x 3 layers 0b111 contains 0b111) walk=false ab=[DUSTY OPEN STAINED] acc=[OPEN CLOSE] tool=false;
    Car "car" 21 Blue (3 x 2 layers 0b011 contains 0b001) walk=false ab=[DUSTY OPEN STAINED] acc=[OPEN CLOSE] tool=false;
    Carton "carton" 22 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
    Countertop "countertop" 28 Tan (3 x 2 layers 0b001 contains 0b000) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Door "door" 30 Yellow (1 x 1 layers 0b111 contains 0b000) walk=true ab=[] acc=[OPEN CLOSE] tool=false;
    ElectricRefrigerator "electric_refrigerator" 33 LBlue (2 x 3 layers 0b111 contains 0b111) walk=false ab=[DUSTY OPEN STAINED] acc=[OPEN CLOSE] tool=false;
    Folder "folder" 36 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
    GymShoe "gym_shoe" 38 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Hamburger "hamburger" 39 White - walk=false ab=[COOKED FROZEN] acc=[CARRY COOK] tool=false;
    Hammer "hammer" 40 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Knife "knife" 46 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Lemon "lemon" 47 White - walk=false ab=[COOKED FROZEN SLICED] acc=[CARRY SLICE COOK] tool=false;
    Necklace "necklace" 49 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Notebook "notebook" 50 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
    Package "package" 52 White - walk=false ab=[DUSTY OPEN] acc=[CARRY OPEN CLOSE] tool=false;
    Plate "plate" 56 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Plywood "plywood" 57 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Printer "printer" 59 White - walk=false ab=[DUSTY TOGGLED_ON] acc=[CARRY TOGGLE] tool=false;
    Rag "rag" 61 White - walk=false ab=[SOAKED STAINED] acc=[CARRY] tool=true;
    Saw "saw" 64 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Shelf "shelf" 66 Brown (2 x 3 layers 0b011 contains 0b011) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Shoe "shoe" 67 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Sink "sink" 69 Blue (2 x 2 layers 0b001 contains 0b001) walk=false ab=[DUSTY STAINED TOGGLED_ON] acc=[TOGGLE] tool=false;
    Soap "soap" 70 White - walk=false ab=[] acc=[CARRY] tool=false;
    Sock "sock" 71 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Sofa "sofa" 72 Red (3 x 2 layers 0b001 contains 0b000) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Stove "stove" 75 Grey (3 x 2 layers 0b011 contains 0b001) walk=false ab=[DUSTY OPEN STAINED TOGGLED_ON] acc=[TOGGLE OPEN CLOSE] tool=false;
    Table "table" 77 Tan (3 x 2 layers 0b010 contains 0b000) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    TeaBag "tea_bag" 78 White - walk=false ab=[DUSTY SOAKED STAINED] acc=[CARRY] tool=false;
    Teapot "teapot" 79 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Towel "towel" 82 White - walk=false ab=[SOAKED STAINED] acc=[CARRY] tool=true;
    Wall "wall" 84 Grey (1 x 1 layers 0b111 contains 0b000) walk=false ab=[] acc=[] tool=false;
    PotPlant "pot_plant" 87 White - walk=false ab=[SOAKED] acc=[CARRY] tool=false;
    Marker "marker" 88 White - walk=false ab=[DUSTY STAINED] acc=[CARRY] tool=false;
    Chair "chair" 89 Brown (1 x 1 layers 0b011 contains 0b000) walk=false ab=[DUSTY STAINED] acc=[] tool=false;
    Document "document" 90 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
    Hardback "hardback" 95 White - walk=false ab=[DUSTY] acc=[CARRY] tool=false;
}

/// Number of values the type part of a feature takes (`OBJECT_TO_IDX` has 98 entries).
pub const N_TYPE_INDICES: usize = 98;

impl Kind {
    pub fn name(self) -> &'static str {
        self.info().name
    }
    pub fn from_name(s: &str) -> Option<Kind> {
        Kind::ALL.iter().copied().find(|k| k.name() == s)
    }
    pub fn is_furniture(self) -> bool {
        self.info().furniture.is_some()
    }
    pub fn has(self, ability: u8) -> bool {
        self.info().abilities & ability != 0
    }
    pub fn accepts(self, action: u8) -> bool {
        self.info().accepts & action != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_indices_are_unique_and_round_trip() {
        for (i, a) in Kind::ALL.iter().enumerate() {
            assert_eq!(Kind::from_name(a.name()), Some(*a));
            for b in &Kind::ALL[i + 1..] {
                assert_ne!(a.info().index, b.info().index, "{a:?} {b:?}");
            }
            assert!((a.info().index as usize) < N_TYPE_INDICES);
        }
        for c in Colour::ALL {
            assert_eq!(Colour::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn furniture_fills_what_it_may_contain() {
        for k in Kind::ALL {
            if let Some(f) = k.info().furniture {
                assert_eq!(f.contains & !f.layers, 0, "{k:?}");
                assert!(f.layers != 0);
            }
        }
        assert_eq!(Kind::Table.info().furniture.unwrap().layers, 0b010);
        assert!(Kind::Bed.info().walkable && !Kind::Sofa.info().walkable);
    }
}
