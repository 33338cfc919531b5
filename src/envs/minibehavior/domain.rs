//! Mini-BEHAVIOR as an implementation of the generic `Domain` interface: demos from their seed
//! (a layout redrawn until the expert solves it), the learners' state and scene, predicates'
//! truth, rendering, and the dataset encoding of tasks, levels and actions.

use super::catalogue::{Colour, Kind};
use super::expert::Planner;
use super::state::{MbState, Pred, domain_spec, predicates};
use super::tasks::{self, Task, Variant};
use super::world::{Action, CARRIED, ObjId, Room, World};
use crate::domain::codec::{CodecError, Reader};
use crate::domain::{
    Domain, DomainSpec, Episode, GenError, Generated, LegTruth, Overlay, RgbaImage, Scene,
    SceneObject,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Layouts drawn per demo before giving up.
const MAX_LAYOUTS: usize = 200;

/// The household gridworld, as a [`Domain`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MiniBehavior;

/// The rule set. `Abil` is the ABIL authors' copy of Mini-BEHAVIOR as their traces show it,
/// quirks included (every sliceable object sliced at reset, `inside` only by `drop_in` or a task,
/// furniture `onTop` of the objects in its top-left cell); the README says what an upstream-faithful
/// rule set would change.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rules {
    #[default]
    Abil,
}

static PREDICATES: std::sync::LazyLock<Vec<Pred>> =
    std::sync::LazyLock::new(|| predicates().into_iter().map(|(p, _)| p).collect());

/// A layout of `task` the expert solves, its plan, and how many layouts were drawn and dropped
/// before it (already solved, or a sub-goal out of reach).
pub fn solve(
    task: Task,
    variant: Variant,
    rng: &mut ChaCha8Rng,
    planner: &mut Planner,
) -> Option<(World, super::expert::Plan, usize)> {
    (0..MAX_LAYOUTS).find_map(|tries| {
        let w = super::generate::generate(task, variant, rng).ok()?;
        if tasks::success(task, &w) {
            return None;
        }
        planner.plan(task, &w).map(|plan| (w, plan, tries))
    })
}

impl Domain for MiniBehavior {
    const NAME: &'static str = "minibehavior";
    type Task = Task;
    type Variant = Variant;
    type Rules = Rules;
    type Mission = Task;
    type World = World;
    type Action = Action;
    type State = MbState;
    type Expert = Planner;

    fn spec() -> DomainSpec {
        domain_spec()
    }
    fn tasks() -> &'static [Task] {
        &Task::ALL
    }
    fn task_name(task: Task) -> &'static str {
        task.name()
    }
    fn variant_name(variant: Variant) -> &'static str {
        variant.name()
    }
    fn variants(task: Task) -> &'static [Variant] {
        if Task::PAPER.contains(&task) {
            &Variant::ALL
        } else {
            &[Variant::Basic]
        }
    }
    fn paper_mean_length(task: Task) -> Option<f64> {
        task.paper_length()
    }
    fn step(world: &mut World, action: Action) {
        world.step(action);
    }
    fn success(task: &Task, world: &World) -> bool {
        tasks::success(*task, world)
    }
    fn action_name(action: Action) -> &'static str {
        action.name()
    }
    fn mission_params(_: &Task) -> Vec<(String, String)> {
        Vec::new()
    }
    /// The env's `type_k` names, then `door_k` for the doors.
    fn object_names(world: &World) -> Vec<String> {
        let mut n = world.names();
        n.extend((0..world.doors.len()).map(|k| format!("door_{k}")));
        n
    }
    fn render(world: &World) -> RgbaImage {
        super::render::render(world)
    }
    fn overlay(world: &World) -> Overlay {
        super::render::overlay(world)
    }
    fn mission_text(task: &Task) -> String {
        task.name().replace('-', " ")
    }
    fn observe(world: &World) -> MbState {
        MbState::of(world)
    }
    fn scene(s: &MbState) -> Scene {
        let d = super::world::dir_vec(s.dir);
        Scene {
            agent: vec![
                s.agent[0] as f32,
                s.agent[1] as f32,
                d[0] as f32,
                d[1] as f32,
            ],
            objects: s
                .items
                .iter()
                .enumerate()
                .map(|(i, it)| {
                    let [w, h] = it.size();
                    let carried = it.pos == CARRIED;
                    SceneObject {
                        id: i as u32,
                        parts: s.code(i).to_vec(),
                        pose: vec![
                            it.pos[0] as f32,
                            it.pos[1] as f32,
                            if carried { -1.0 } else { it.level as f32 },
                            w as f32,
                            h as f32,
                        ],
                        crop: None,
                        scenery: false,
                    }
                })
                .collect(),
        }
    }
    fn object_ids(state: &MbState) -> Vec<usize> {
        (0..state.items.len()).collect()
    }
    fn truth(state: &MbState, pred: u16, slots: &[usize]) -> bool {
        PREDICATES
            .get(pred as usize)
            .is_some_and(|p| p.holds(state, slots))
    }

    fn level(
        task: Task,
        variant: Variant,
        _rules: Rules,
        rng: &mut ChaCha8Rng,
    ) -> Episode<MiniBehavior> {
        loop {
            if let Ok(world) = super::generate::generate(task, variant, rng) {
                return Episode {
                    world,
                    mission: task,
                };
            }
        }
    }

    fn expert() -> Planner {
        Planner::new()
    }
    fn expert_plan(
        task: Task,
        ep: &Episode<MiniBehavior>,
        planner: &mut Planner,
    ) -> Option<Vec<Action>> {
        planner.plan(task, &ep.world).map(|p| p.actions)
    }

    /// A layout the expert solves (redrawn otherwise), the expert's actions up to the first step
    /// where the goal holds. A decoy (probability `fail_prob`) walks to face a random object and
    /// stops there.
    fn generate(
        task: Task,
        variant: Variant,
        _rules: Rules,
        fail_prob: f64,
        seed: u64,
        planner: &mut Planner,
    ) -> Result<Generated<MiniBehavior>, GenError> {
        if !(0.0..=1.0).contains(&fail_prob) {
            return Err(GenError::FailProb(fail_prob));
        }
        if !Self::variants(task).contains(&variant) {
            return Err(GenError::NoSuchVariant {
                task: task.name(),
                variant: variant.name(),
                available: "basic".into(),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let fail = fail_prob > 0.0 && rng.random_bool(fail_prob);
        let (initial, plan, _) =
            solve(task, variant, &mut rng, planner).ok_or(GenError::Unsolvable {
                task: task.name(),
                seed,
                tries: MAX_LAYOUTS,
            })?;
        let mut w = initial.clone();
        let mut actions = Vec::new();
        let mut legs: Vec<LegTruth> = Vec::new();
        let mut success = false;
        if fail {
            // Walk the expert's first leg's path towards a random other object instead.
            let o = rng.random_range(0..initial.objects.len()) as ObjId;
            let short = plan
                .legs
                .first()
                .map_or(0, |l| l.end as usize)
                .saturating_sub(1);
            for &a in plan.actions.iter().take(short.max(1)) {
                w.step(a);
                actions.push(a);
            }
            legs.push(LegTruth {
                end: actions.len() as u16,
                target: o,
                acted_on: o,
                terminal: false,
            });
        } else {
            for (t, &a) in plan.actions.iter().enumerate() {
                w.step(a);
                actions.push(a);
                if tasks::success(task, &w) {
                    success = true;
                    let _ = t;
                    break;
                }
            }
            legs = plan
                .legs
                .iter()
                .copied()
                .filter(|l| (l.end as usize) <= actions.len())
                .collect();
            if !success {
                return Err(GenError::ExpertFailed {
                    task: task.name(),
                    seed,
                });
            }
        }
        Ok(Generated {
            mission: task,
            initial,
            actions,
            success,
            legs,
        })
    }

    fn encode_mission(task: &Task, out: &mut Vec<u8>) {
        out.push(Task::ALL.iter().position(|t| t == task).unwrap_or(0) as u8);
    }
    fn decode_mission(r: &mut Reader, label: &dyn Fn(&str) -> String) -> Result<Task, CodecError> {
        let c = r.u8(&|| label("task"))?;
        Task::ALL
            .get(c as usize)
            .copied()
            .ok_or_else(|| CodecError::Corrupt(format!("task code {c} is not a household task")))
    }

    /// `u8 width · u8 height · u8 rooms · rooms × [x, y, w, h] · u8 doors · doors × [x, y] ·
    /// [x, y, dir] agent · u16 carried (0xffff = none) · u16 n · n × [kind, colour, x, y, layer,
    /// states, inside (u16, 0xffff = none)]` (coordinates as i8: −1 is carried).
    fn encode_world(w: &World, out: &mut Vec<u8>) {
        out.extend_from_slice(&[w.width as u8, w.height as u8, w.rooms.len() as u8]);
        for r in &w.rooms {
            out.extend_from_slice(&[
                r.top[0] as u8,
                r.top[1] as u8,
                r.size[0] as u8,
                r.size[1] as u8,
            ]);
        }
        out.push(w.doors.len() as u8);
        for d in &w.doors {
            out.extend_from_slice(&[d[0] as u8, d[1] as u8]);
        }
        out.extend_from_slice(&[w.agent[0] as u8, w.agent[1] as u8, w.dir]);
        out.extend_from_slice(&w.carrying.unwrap_or(u16::MAX).to_le_bytes());
        out.extend_from_slice(&(w.objects.len() as u16).to_le_bytes());
        for (i, o) in w.objects.iter().enumerate() {
            let kind = Kind::ALL.iter().position(|&k| k == o.kind).unwrap_or(0) as u8;
            let level = w.level(i as ObjId).map_or(u8::MAX, |l| l as u8);
            out.extend_from_slice(&[
                kind,
                o.colour.index(),
                o.pos[0] as i8 as u8,
                o.pos[1] as i8 as u8,
                level,
                o.states,
            ]);
            out.extend_from_slice(&o.inside_of.unwrap_or(u16::MAX).to_le_bytes());
        }
    }
    fn decode_world(
        r: &mut Reader,
        _rules: Rules,
        label: &dyn Fn(&str) -> String,
    ) -> Result<World, CodecError> {
        let corrupt = |m: String| CodecError::Corrupt(m);
        let h = r.take(3, &|| label("grid size"))?;
        let (width, height, n_rooms) = (h[0] as i16, h[1] as i16, h[2]);
        if width == 0 || height == 0 || width > 64 || height > 64 {
            return Err(corrupt(format!(
                "grid size {width}×{height} is not within 1..=64"
            )));
        }
        let mut rooms = Vec::new();
        for _ in 0..n_rooms {
            let b = r.take(4, &|| label("rooms"))?;
            rooms.push(Room {
                top: [b[0] as i16, b[1] as i16],
                size: [b[2] as i16, b[3] as i16],
            });
        }
        let inside = |x: i16, y: i16| x >= 0 && y >= 0 && x < width && y < height;
        let mut w = World::new(width, height, rooms);
        let n_doors = r.u8(&|| label("doors"))?;
        for _ in 0..n_doors {
            let b = r.take(2, &|| label("doors"))?;
            if !inside(b[0] as i16, b[1] as i16) {
                return Err(corrupt(format!(
                    "door at ({}, {}) outside the grid",
                    b[0], b[1]
                )));
            }
            w.put_door([b[0] as i16, b[1] as i16]);
        }
        let a = r.take(3, &|| label("agent"))?;
        if !inside(a[0] as i16, a[1] as i16) || a[2] > 3 {
            return Err(corrupt(format!(
                "agent ({}, {}) dir {} invalid",
                a[0], a[1], a[2]
            )));
        }
        w.agent = [a[0] as i16, a[1] as i16];
        w.dir = a[2];
        let carrying = r.u16(&|| label("carried object"))?;
        let n = r.u16(&|| label("object count"))? as usize;
        let mut placed = Vec::with_capacity(n);
        for k in 0..n {
            let b = r.take(6, &|| label("objects"))?;
            let inside_of = r.u16(&|| label("objects"))?;
            let kind = *Kind::ALL
                .get(b[0] as usize)
                .ok_or_else(|| corrupt(format!("object {k}: kind code {} unknown", b[0])))?;
            let colour = *Colour::ALL
                .get(b[1] as usize)
                .ok_or_else(|| corrupt(format!("object {k}: colour code {} unknown", b[1])))?;
            let pos = [b[2] as i8 as i16, b[3] as i8 as i16];
            if pos != CARRIED && !inside(pos[0], pos[1]) {
                return Err(corrupt(format!("object {k} at {pos:?} outside the grid")));
            }
            if pos != CARRIED && !kind.is_furniture() && b[4] > 2 {
                return Err(corrupt(format!("object {k}: layer {} is not 0..=2", b[4])));
            }
            let id = w.add(kind);
            let o = &mut w.objects[id as usize];
            o.colour = colour;
            o.states = b[5] & kind.info().abilities;
            o.inside_of = (inside_of != u16::MAX).then_some(inside_of);
            placed.push((id, pos, b[4] as usize));
        }
        for &(id, pos, level) in &placed {
            if let Some(c) = w.objects[id as usize].inside_of
                && c as usize >= n
            {
                return Err(corrupt(format!("object {id}: inside object {c} of {n}")));
            }
            if pos != CARRIED {
                w.put(id, pos, level);
            }
        }
        w.carrying = match carrying {
            u16::MAX => None,
            c if (c as usize) < n && w.objects[c as usize].pos == CARRIED => Some(c),
            c => {
                return Err(corrupt(format!(
                    "carried object {c} is not a carried object"
                )));
            }
        };
        Ok(w)
    }
    fn action_code(action: Action) -> u8 {
        action.code()
    }
    fn action_from_code(code: u8) -> Option<Action> {
        Action::from_code(code)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_gives_a_successful_demo_that_encodes_and_decodes() {
        let mut planner = Planner::new();
        for task in Task::ALL {
            for &v in MiniBehavior::variants(task) {
                let g = MiniBehavior::generate(task, v, Rules::Abil, 0.0, 7, &mut planner)
                    .unwrap_or_else(|e| panic!("{task:?} {v:?}: {e}"));
                assert!(g.success, "{task:?}");
                let mut w = g.initial.clone();
                for &a in &g.actions {
                    w.step(a);
                }
                assert!(tasks::success(task, &w));
                let mut bytes = Vec::new();
                MiniBehavior::encode_world(&g.initial, &mut bytes);
                let back =
                    MiniBehavior::decode_world(&mut Reader::new(&bytes, 0), Rules::Abil, &|s| {
                        s.into()
                    })
                    .unwrap();
                assert_eq!(back, g.initial, "{task:?}");
            }
        }
    }
}
