//! The BabyAI-style gridworld: MiniGrid's objects and rules (two rule sets), levels in MiniGrid's
//! encoding, the paper's six tasks, the object-centric state, rendering, and optimal experts.

pub mod domain;
pub mod expert;
pub mod level;
pub mod object;
pub mod render;
pub mod state;
pub mod tasks;
pub mod world;

pub use domain::BabyAi;
pub use level::{Level, LevelError};
pub use object::{Colour, DoorState, Obj, ObjId, ObjType, RuleSet};
pub use state::{ObjectFeature, ObjectState, Predicate};
pub use tasks::{Episode, Mission, Task, Variant};
pub use world::{Action, Dir, Pos, StepOutcome, World};
