//! The table and its two primitives on rapier2d. The world is plain data (objects and their
//! planar poses); each action builds a fresh physics world from it, acts, steps until everything
//! is at rest and reads the poses back, so the same world and action give the same poses bit for
//! bit (rapier's `enhanced-determinism`, one thread).
//!
//! Seen from above, without gravity: the table's friction is linear and angular damping, items
//! (blocks, pieces) are dynamic bodies that push each other apart, containers (bowls, zones, the
//! box, a kit's holes) are regions that collide with nothing, and the table's edges are walls.

use super::object::{Kind, Object, to_local, to_world};
use rapier2d::prelude::*;

/// CLIPort's workspace in metres: `x ∈ [0.25, 0.75]`, `y ∈ [−0.5, 0.5]`.
pub const BOUNDS: [[f32; 2]; 2] = [[0.25, 0.75], [-0.5, 0.5]];
/// Physics steps of one second.
const HZ: f32 = 60.0;
/// The spatula's advance per physics step (0.15 m/s).
const PUSH_STEP: f32 = 0.0025;
/// The spatula's half length across the push and half thickness along it.
pub const SPATULA: [f32; 2] = [0.02, 0.005];
/// Physics steps allowed to come to rest after an action.
const MAX_SETTLE: usize = 600;

/// One action. `PickPlace`: suction at `pick` lifts the item under it (the topmost, the last in
/// the object list), which is put down so that the grasped point lands on `place` with the item
/// turned by `yaw`; a pick on no item does nothing. `Push`: a spatula across the direction of the
/// push sweeps from 2 cm behind `from` to 5 cm short of `to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    PickPlace {
        pick: [f32; 2],
        place: [f32; 2],
        yaw: f32,
    },
    Push {
        from: [f32; 2],
        to: [f32; 2],
    },
}

// Actions are compared bit for bit (no NaN is ever built: poses are finite).
impl Eq for Action {}

impl Action {
    pub const NAMES: [&'static str; 2] = ["pick-place", "push"];
    pub fn name(self) -> &'static str {
        Action::NAMES[self.code() as usize]
    }
    pub fn code(self) -> u8 {
        match self {
            Action::PickPlace { .. } => 0,
            Action::Push { .. } => 1,
        }
    }
    /// The numbers after the code: pick, place and yaw, or the push's two ends.
    pub fn values(self) -> Vec<f32> {
        match self {
            Action::PickPlace { pick, place, yaw } => {
                vec![pick[0], pick[1], place[0], place[1], yaw]
            }
            Action::Push { from, to } => vec![from[0], from[1], to[0], to[1]],
        }
    }
    pub fn from_values(code: u8, v: &[f32]) -> Option<Action> {
        match (code, v) {
            (0, &[a, b, c, d, e]) => Some(Action::PickPlace {
                pick: [a, b],
                place: [c, d],
                yaw: e,
            }),
            (1, &[a, b, c, d]) => Some(Action::Push {
                from: [a, b],
                to: [c, d],
            }),
            _ => None,
        }
    }
    /// How many numbers a learner regresses for an action: [`Action::learner_values`]' width.
    pub const LEARNER_VALUES: usize = 6;
    /// What a learner regresses: pick and place `(x, y)` and the turn as `(cos, sin)` (no jump at
    /// ±π), or the push's two ends.
    pub fn learner_values(self) -> Vec<f32> {
        match self {
            Action::PickPlace { pick, place, yaw } => {
                vec![pick[0], pick[1], place[0], place[1], yaw.cos(), yaw.sin()]
            }
            Action::Push { from, to } => vec![from[0], from[1], to[0], to[1]],
        }
    }
    /// The action of `self`'s kind from regressed numbers ([`Action::learner_values`]' layout;
    /// missing ones zero, a turn of zero length none).
    pub fn with_learner_values(self, v: &[f32]) -> Action {
        let at = |i: usize| v.get(i).copied().unwrap_or(0.0);
        match self {
            Action::PickPlace { .. } => {
                let (c, s) = (at(4), at(5));
                Action::PickPlace {
                    pick: [at(0), at(1)],
                    place: [at(2), at(3)],
                    yaw: if c == 0.0 && s == 0.0 {
                        0.0
                    } else {
                        s.atan2(c)
                    },
                }
            }
            Action::Push { .. } => Action::Push {
                from: [at(0), at(1)],
                to: [at(2), at(3)],
            },
        }
    }
    pub fn arity(code: u8) -> Option<usize> {
        match code {
            0 => Some(5),
            1 => Some(4),
            _ => None,
        }
    }
}

/// Everything on the table, in a fixed order (an object's index is its id).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct World {
    pub objects: Vec<Object>,
}

impl World {
    /// The item a pick at `p` lifts: the topmost item whose footprint holds `p`.
    pub fn item_at(&self, p: [f32; 2]) -> Option<usize> {
        (0..self.objects.len())
            .rev()
            .find(|&i| self.objects[i].kind.is_item() && self.objects[i].contains(p))
    }

    pub fn step(&mut self, action: Action) {
        self.act(action);
    }

    /// [`World::step`], returning how many physics steps it took (0 for a pick on bare table).
    pub fn act(&mut self, action: Action) -> usize {
        if !action_is_finite(action) {
            return 0;
        }
        match action {
            Action::PickPlace { pick, place, yaw } => {
                let Some(i) = self.item_at(pick) else {
                    return 0;
                };
                let o = &mut self.objects[i];
                let grasp = to_local(o.pose, pick);
                let new_yaw = o.pose[2] + yaw;
                let at = to_world([0.0, 0.0, new_yaw], grasp);
                let r = o.radius();
                o.pose = [
                    clamp(place[0] - at[0], BOUNDS[0], r),
                    clamp(place[1] - at[1], BOUNDS[1], r),
                    wrap(new_yaw),
                ];
                simulate(&mut self.objects, None)
            }
            Action::Push { from, to } => {
                // The spatula stays over the table (a kinematic body goes through walls, and
                // would squeeze blocks through them).
                let c = |p: [f32; 2]| [clamp(p[0], BOUNDS[0], 0.0), clamp(p[1], BOUNDS[1], 0.0)];
                simulate(&mut self.objects, Some((c(from), c(to))))
            }
        }
    }

    /// Lets the physics resolve any overlap (a freshly drawn pile) and come to rest.
    pub fn settle(&mut self) {
        simulate(&mut self.objects, None);
    }
}

fn action_is_finite(a: Action) -> bool {
    a.values().iter().all(|v| v.is_finite())
}

fn clamp(v: f32, range: [f32; 2], margin: f32) -> f32 {
    let (lo, hi) = (range[0] + margin, range[1] - margin);
    if lo > hi {
        (lo + hi) / 2.0
    } else {
        v.clamp(lo, hi)
    }
}

/// An angle in `(−π, π]`.
pub fn wrap(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let w = (a + std::f32::consts::PI).rem_euclid(t) - std::f32::consts::PI;
    if w <= -std::f32::consts::PI { w + t } else { w }
}

fn collider(o: &Object) -> ColliderBuilder {
    let b = match o.kind {
        Kind::Piece(s) => {
            let k = o.half[0] / 0.04;
            let parts: Vec<(Pose, SharedShape)> = s
                .parts()
                .iter()
                .filter_map(|p| {
                    let pts = p.iter().map(|v| Vector::new(v[0] * k, v[1] * k)).collect();
                    SharedShape::convex_polyline(pts).map(|sh| (Pose::translation(0.0, 0.0), sh))
                })
                .collect();
            ColliderBuilder::compound(parts)
        }
        _ => ColliderBuilder::cuboid(o.half[0], o.half[1]),
    };
    b.friction(0.4).restitution(0.0).density(1000.0)
}

/// Builds the physics world from `objects`, sweeps the spatula along `push` if any, steps until
/// every item is at rest (or [`MAX_SETTLE`] steps after the sweep) and writes the poses back;
/// returns the physics steps taken.
fn simulate(objects: &mut [Object], push: Option<([f32; 2], [f32; 2])>) -> usize {
    let mut w = PhysicsWorld::new();
    w.gravity = Vector::ZERO;
    w.integration_parameters.dt = 1.0 / HZ;
    let [[x0, x1], [y0, y1]] = BOUNDS;
    let (cx, cy, hx, hy, t) = (
        (x0 + x1) / 2.0,
        (y0 + y1) / 2.0,
        (x1 - x0) / 2.0,
        (y1 - y0) / 2.0,
        0.05,
    );
    for (x, y, a, b) in [
        (cx, y0 - t, hx + 2.0 * t, t),
        (cx, y1 + t, hx + 2.0 * t, t),
        (x0 - t, cy, t, hy + 2.0 * t),
        (x1 + t, cy, t, hy + 2.0 * t),
    ] {
        w.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(x, y)),
            ColliderBuilder::cuboid(a, b),
        );
    }
    let mut bodies = Vec::new();
    for (i, o) in objects.iter().enumerate() {
        if !o.kind.is_item() {
            continue;
        }
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(o.pose[0], o.pose[1]))
            .rotation(o.pose[2])
            .linear_damping(6.0)
            .angular_damping(6.0);
        let (h, _) = w.insert(body, collider(o));
        bodies.push((i, h));
    }
    // The spatula's path: from 2 cm behind `from` to 5 cm short of `to`.
    let sweep = push.and_then(|(from, to)| {
        let d = [to[0] - from[0], to[1] - from[1]];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if len < 1e-6 {
            return None;
        }
        let u = [d[0] / len, d[1] / len];
        let start = [from[0] - 0.02 * u[0], from[1] - 0.02 * u[1]];
        let travel = len + 0.02 - 0.05;
        if travel <= 0.0 {
            return None;
        }
        let angle = u[1].atan2(u[0]);
        let (h, _) = w.insert(
            RigidBodyBuilder::kinematic_position_based()
                .translation(Vector::new(start[0], start[1]))
                .rotation(angle),
            ColliderBuilder::cuboid(SPATULA[1], SPATULA[0]).friction(0.4),
        );
        Some((h, start, u, angle, (travel / PUSH_STEP).ceil() as usize))
    });
    let sweep_steps = sweep.map_or(0, |s| s.4);
    let mut last = poses(&w, &bodies);
    let mut taken = 0;
    for k in 0..sweep_steps + MAX_SETTLE {
        if let Some((h, start, u, angle, n)) = sweep
            && k < n
        {
            let s = ((k + 1) as f32 * PUSH_STEP).min(n as f32 * PUSH_STEP);
            let p = Vector::new(start[0] + s * u[0], start[1] + s * u[1]);
            w.bodies[h].set_next_kinematic_position(Pose::new(p, angle));
        }
        w.step();
        taken += 1;
        // At rest when no item moved this step (rapier corrects overlaps without leaving the
        // correction in the velocities, so the velocities alone would stop too early).
        let now = poses(&w, &bodies);
        let still = now.iter().zip(&last).all(|(a, b)| {
            (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6 && (a[2] - b[2]).abs() < 1e-5
        });
        last = now;
        if k + 1 >= sweep_steps && still {
            break;
        }
    }
    for (i, h) in bodies {
        let b = &w.bodies[h];
        let p = b.translation();
        objects[i].pose = [p.x, p.y, wrap(b.rotation().angle())];
    }
    taken
}

fn poses(w: &PhysicsWorld, bodies: &[(usize, RigidBodyHandle)]) -> Vec<[f32; 3]> {
    bodies
        .iter()
        .map(|&(_, h)| {
            let b = &w.bodies[h];
            let p = b.translation();
            [p.x, p.y, b.rotation().angle()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::tabletop::object::{Colour, Shape};

    fn block(x: f32, y: f32) -> Object {
        Object {
            kind: Kind::Block,
            colour: Colour::Red,
            half: [0.02, 0.02],
            pose: [x, y, 0.0],
        }
    }

    #[test]
    fn a_pick_and_place_keeps_the_grasp_offset_and_a_free_item_lands_exactly() {
        let mut w = World {
            objects: vec![block(0.4, 0.0), block(0.6, 0.3)],
        };
        // Grasped 1 cm right of its centre, put down with that point at (0.5, −0.2).
        w.step(Action::PickPlace {
            pick: [0.41, 0.0],
            place: [0.5, -0.2],
            yaw: 0.0,
        });
        let p = w.objects[0].pose;
        assert!(
            (p[0] - 0.49).abs() < 1e-6 && (p[1] + 0.2).abs() < 1e-6,
            "{p:?}"
        );
        assert_eq!(w.objects[1].pose, [0.6, 0.3, 0.0]);
        // A pick on bare table does nothing.
        let before = w.clone();
        w.step(Action::PickPlace {
            pick: [0.3, 0.45],
            place: [0.5, 0.0],
            yaw: 0.0,
        });
        assert_eq!(w, before);
    }

    #[test]
    fn a_placed_item_pushes_the_one_it_lands_on_aside() {
        let mut w = World {
            objects: vec![block(0.4, 0.0), block(0.6, 0.0)],
        };
        w.step(Action::PickPlace {
            pick: [0.4, 0.0],
            place: [0.6, 0.01],
            yaw: 0.0,
        });
        let (a, b) = (w.objects[0].pose, w.objects[1].pose);
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        assert!(d >= 0.039, "still overlapping: {a:?} {b:?}");
    }

    #[test]
    fn the_spatula_pushes_small_blocks_along() {
        let small = |x: f32, y: f32| Object {
            kind: Kind::SmallBlock,
            colour: Colour::Blue,
            half: [0.005, 0.005],
            pose: [x, y, 0.0],
        };
        let mut w = World {
            objects: vec![small(0.4, 0.0), small(0.4, 0.02), small(0.6, 0.3)],
        };
        w.step(Action::Push {
            from: [0.4, 0.0],
            to: [0.6, 0.0],
        });
        for o in &w.objects[..2] {
            // Pushed from x = 0.4 to just in front of the spatula, which stops at 0.55.
            assert!(o.pose[0] > 0.54, "{:?}", o.pose);
        }
        assert_eq!(w.objects[2].pose, [0.6, 0.3, 0.0]);
    }

    #[test]
    fn a_push_into_a_wall_keeps_the_blocks_on_the_table() {
        let mut w = World {
            objects: (0..6)
                .map(|k| Object {
                    kind: Kind::SmallBlock,
                    colour: Colour::Blue,
                    half: [0.005, 0.005],
                    pose: [0.6, -0.01 + 0.004 * k as f32, 0.0],
                })
                .collect(),
        };
        w.step(Action::Push {
            from: [0.55, 0.0],
            to: [1.5, 0.0],
        });
        for o in &w.objects {
            assert!(o.pose[0] <= BOUNDS[0][1] && o.pose[0] > 0.6, "{:?}", o.pose);
        }
    }

    #[test]
    fn the_same_world_and_actions_give_the_same_poses_bit_for_bit() {
        let run = || {
            let mut w = World {
                objects: (0..12)
                    .map(|k| Object {
                        kind: if k % 2 == 0 {
                            Kind::Block
                        } else {
                            Kind::Piece(Shape(k as u8))
                        },
                        colour: Colour::Green,
                        half: if k % 2 == 0 {
                            [0.02, 0.02]
                        } else {
                            [0.04, 0.04]
                        },
                        pose: [
                            0.3 + 0.035 * k as f32,
                            -0.2 + 0.03 * k as f32,
                            0.3 * k as f32,
                        ],
                    })
                    .collect(),
            };
            w.settle();
            w.step(Action::PickPlace {
                pick: w.objects[0].pose[..2].try_into().unwrap(),
                place: [0.5, 0.0],
                yaw: 1.0,
            });
            w.step(Action::Push {
                from: [0.3, 0.3],
                to: [0.6, -0.1],
            });
            w.objects
                .iter()
                .flat_map(|o| o.pose.map(f32::to_bits))
                .collect::<Vec<u32>>()
        };
        let a = run();
        assert_eq!(a, run());
        let b = std::thread::spawn(run).join().unwrap();
        assert_eq!(a, b);
    }
}
