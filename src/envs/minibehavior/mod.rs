//! The Mini-BEHAVIOR-style household gridworld, as the ABIL authors' copy of Mini-BEHAVIOR runs
//! it: rooms, three-layer cells, multi-cell furniture, object states and their automatic
//! updates, the 15 primitive actions, the paper's 13 tasks (Basic and Gen) and zero-shot
//! variants. The reference traces of the authors' own environment replay step for step
//! (`tests/minibehavior_traces.rs`).

pub mod catalogue;
pub mod domain;
pub mod expert;
pub mod generate;
pub mod level;
pub mod render;
pub mod state;
pub mod tasks;
pub mod world;

pub use catalogue::{Colour, Kind};
pub use domain::{MiniBehavior, Rules};
pub use level::{LevelError, LevelJson};
pub use state::MbState;
pub use tasks::{Task, Variant};
pub use world::{Action, Obj, ObjId, Pos, Slot, World};
