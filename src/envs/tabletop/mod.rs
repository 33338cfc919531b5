//! The CLIPort-style tabletop on rapier2d (`environments-digest.md` §5): CLIPort's table in
//! metres, blocks, bowls, zones, the packing box, a kit board with shaped holes and the 20 kitting
//! shapes as 2D silhouettes; a pick-and-place and a push primitive, each settled by physics; the
//! six tasks with CLIPort's metrics (`pose`, `zone`), partial reward and done rule; the
//! farthest-first oracle; the top-down image and each object's crop.
//!
//! What a 2D table loses next to PyBullet: stacking and heights (an item put down on another
//! pushes it aside instead), bowl rims and box walls (containers are regions), failed grasps and
//! the robot's kinematics. The learner sees crops and poses, as ABIL's does.

pub mod domain;
pub mod expert;
pub mod object;
pub mod render;
pub mod state;
pub mod tasks;
pub mod world;

pub use domain::{Rules, Tabletop};
pub use object::{Colour, Kind, Object, Shape};
pub use tasks::{Mission, Task, Variant};
pub use world::{Action, World};
