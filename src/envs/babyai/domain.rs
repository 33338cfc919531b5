//! BabyAI as an implementation of the generic `Domain` interface: generation of a demo from its
//! seed (the expert's legs, decoys, the optimal plan, the legs' ground truth) and the dataset
//! encoding of missions, levels and actions.

use super::expert::{Leg, LegGoal, Match, Planner, legs_for};
use super::level::Level;
use super::state::object_names;
use super::tasks::{self, Episode};
use super::{Action, Dir, Mission, Obj, ObjType, RuleSet, Task, Variant, World};
use crate::domain::codec::{CodecError, Reader};
use crate::domain::{Domain, DomainSpec, GenError, Generated, LegTruth, Overlay, RgbaImage};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Layouts tried per demo before giving up (the paper's tasks need a handful at most).
const MAX_LAYOUTS: usize = 1000;

/// The predicates by index (`DomainSpec::predicates`' order), built once.
static PREDICATES: std::sync::LazyLock<Vec<super::Predicate>> = std::sync::LazyLock::new(|| {
    super::state::predicates()
        .into_iter()
        .map(|(p, _)| p)
        .collect()
});

/// The BabyAI-style gridworld, as a [`Domain`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BabyAi;

/// The legs the expert follows for `task` in `ep` (Unlock fetches the door's key first; Put carries
/// either object to the other, chosen by `rng`).
pub fn expert_legs(task: Task, ep: &Episode, rng: &mut ChaCha8Rng) -> Vec<Leg> {
    match (task, ep.mission) {
        (Task::Unlock, Mission::Open { colour }) => {
            let mut legs = vec![Leg {
                goal: LegGoal::Face(Match::of(ObjType::Key, colour)),
                then: Some(Action::Pickup),
            }];
            legs.extend(legs_for(&ep.mission));
            legs
        }
        (_, Mission::Put { a, b }) if rng.random_bool(0.5) => {
            legs_for(&Mission::Put { a: b, b: a })
        }
        (_, m) => legs_for(&m),
    }
}

/// Legs that head for a wrong object: a random object that does not satisfy the mission (any
/// object when none is wrong). Put picks an object up and puts it straight back.
fn decoy_legs(task: Task, ep: &Episode, rng: &mut ChaCha8Rng) -> Vec<Leg> {
    let w = &ep.world;
    let pick = |rng: &mut ChaCha8Rng, ok: &dyn Fn(&Obj) -> bool, wrong: &dyn Fn(&Obj) -> bool| {
        let all: Vec<_> = w
            .grid_objects()
            .filter(|(_, o)| ok(o))
            .map(|(p, o)| (p, *o))
            .collect();
        let wrong_ones: Vec<_> = all.iter().copied().filter(|(_, o)| wrong(o)).collect();
        let pool = if wrong_ones.is_empty() {
            all
        } else {
            wrong_ones
        };
        pool.get(rng.random_range(0..pool.len().max(1))).copied()
    };
    let not_wall = |o: &Obj| o.kind != ObjType::Wall;
    let target = |o: &Obj| match ep.mission {
        Mission::Goto { kind, colour } | Mission::Pickup { kind, colour } => {
            o.kind == kind && o.colour == colour
        }
        Mission::Open { colour } => o.colour == colour,
        Mission::Put { .. } => false,
    };
    match (task, ep.mission) {
        (Task::Unlock, Mission::Open { colour }) => {
            let key = pick(rng, &|o| o.kind == ObjType::Key, &|o| o.colour != colour);
            let mut legs = key
                .map(|(_, k)| {
                    vec![Leg {
                        goal: LegGoal::Face(Match::id(k.id)),
                        then: Some(Action::Pickup),
                    }]
                })
                .unwrap_or_default();
            legs.extend(legs_for(&ep.mission));
            legs
        }
        (_, Mission::Put { a, .. }) => match pick(rng, &|o| o.kind == a, &|_| true) {
            Some((p, o)) => vec![
                Leg {
                    goal: LegGoal::Face(Match::id(o.id)),
                    then: Some(Action::Pickup),
                },
                Leg {
                    goal: LegGoal::FaceEmptyAt(p),
                    then: Some(Action::Drop),
                },
            ],
            None => Vec::new(),
        },
        (_, Mission::Open { .. }) => match pick(rng, &|o| o.kind == ObjType::Door, &|o| !target(o))
        {
            Some((_, d)) => vec![Leg {
                goal: LegGoal::Face(Match::id(d.id)),
                then: Some(Action::Toggle),
            }],
            None => Vec::new(),
        },
        (_, m) => match pick(rng, &not_wall, &|o| !target(o)) {
            Some((_, o)) => {
                let then = matches!(m, Mission::Pickup { .. }).then_some(Action::Pickup);
                vec![Leg {
                    goal: LegGoal::Face(Match::id(o.id)),
                    then,
                }]
            }
            None => Vec::new(),
        },
    }
}

/// What a leg aimed at, read off the world at its last pose (`w` before its terminal action).
fn leg_truth(leg: &Leg, w: &World, end: usize, terminal: bool) -> LegTruth {
    let front = w.front_pos();
    let faced = w.get(front).map(|o| o.id);
    let held = w.carrying.map(|o| o.id);
    let (target, acted_on) = match leg.goal {
        LegGoal::Face(_) => (faced, faced),
        LegGoal::FaceEmptyNextTo(m) => {
            let next = [0u8, 1, 2, 3]
                .iter()
                .filter_map(|&d| w.get(front.step(Dir(d))))
                .filter(|o| m.accepts(o))
                .map(|o| o.id)
                .min();
            (next, held)
        }
        LegGoal::FaceEmptyAt(_) => (held, held),
    };
    LegTruth {
        end: end as u16,
        target: target.unwrap_or(u16::MAX),
        acted_on: acted_on.unwrap_or(u16::MAX),
        terminal,
    }
}

impl Domain for BabyAi {
    const NAME: &'static str = "babyai";
    type Task = Task;
    type Variant = Variant;
    type Rules = RuleSet;
    type Mission = Mission;
    type World = World;
    type Action = Action;
    type State = super::ObjectState;
    type Expert = Planner;

    fn spec() -> DomainSpec {
        super::state::domain_spec()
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
        task.variants()
    }
    fn paper_mean_length(task: Task) -> Option<f64> {
        task.paper_mean_length()
    }
    fn step(world: &mut World, action: Action) {
        world.step(action);
    }
    fn success(mission: &Mission, world: &World) -> bool {
        mission.holds(world)
    }
    fn action_name(action: Action) -> &'static str {
        action.name()
    }
    fn mission_params(mission: &Mission) -> Vec<(String, String)> {
        mission.owned_params()
    }
    fn object_names(world: &World) -> Vec<String> {
        object_names(world)
    }
    fn render(world: &World) -> RgbaImage {
        super::render::render(world, super::render::TILE)
    }
    /// Every object but the walls, one tile each; the agent at its tile's centre.
    fn overlay(w: &World) -> Overlay {
        let t = super::render::TILE as f32;
        Overlay {
            objects: w
                .grid_objects()
                .filter(|(_, o)| o.kind != ObjType::Wall)
                .map(|(p, o)| (o.id as usize, [p.x as f32 * t, p.y as f32 * t, t, t]))
                .collect(),
            agent: Some((
                [
                    (w.agent_pos.x as f32 + 0.5) * t,
                    (w.agent_pos.y as f32 + 0.5) * t,
                ],
                t * 0.3,
            )),
        }
    }
    fn mission_text(mission: &Mission) -> String {
        mission.text()
    }
    fn observe(world: &World) -> super::ObjectState {
        super::ObjectState::of(world)
    }
    /// Agent `(x, y, dir, carried code)`; each object its `(type, colour, state)` code and `(x, y)`
    /// (a carried one at (−1, −1)).
    fn scene(s: &super::ObjectState) -> crate::domain::Scene {
        crate::domain::Scene {
            agent: [
                s.robot[0],
                s.robot[1],
                s.robot[2],
                s.holding[0] as i32,
                s.holding[1] as i32,
                s.holding[2] as i32,
            ]
            .map(|v| v as f32)
            .to_vec(),
            objects: s
                .objects
                .iter()
                .map(|o| crate::domain::SceneObject {
                    id: o.id as u32,
                    parts: o.code.iter().map(|&c| c as u16).collect(),
                    pose: o.pos.iter().map(|&p| p as f32).collect(),
                    crop: None,
                    scenery: o.kind() == Some(ObjType::Wall),
                })
                .collect(),
        }
    }
    fn object_ids(state: &super::ObjectState) -> Vec<usize> {
        state.objects.iter().map(|o| o.id as usize).collect()
    }
    fn truth(state: &super::ObjectState, pred: u16, slots: &[usize]) -> bool {
        PREDICATES[pred as usize].holds(state, slots)
    }
    /// The layout the reading noise has always hashed (the paper's Table 5 runs keep their draws):
    /// the robot's pose, the carried code packed, each object's id with its code packed, its cell.
    fn noise_hash(mut h: u64, s: &super::ObjectState) -> u64 {
        use crate::domain::mix;
        let packed = |c: [u8; 3]| u32::from_le_bytes([c[0], c[1], c[2], 0]) as u64;
        for &r in &s.robot {
            h = mix(h, r as u32 as u64);
        }
        h = mix(h, packed(s.holding));
        for o in &s.objects {
            h = mix(h, (o.id as u64) << 32 | packed(o.code));
            h = mix(h, (o.pos[0] as u32 as u64) << 32 | o.pos[1] as u32 as u64);
        }
        h
    }
    fn level(task: Task, variant: Variant, rules: RuleSet, rng: &mut ChaCha8Rng) -> Episode {
        tasks::generate(task, variant, rules, rng)
    }
    fn expert() -> Planner {
        Planner::new()
    }
    /// Planned by BFS over the world from its first state; Put's choice of which object to carry
    /// is drawn from a fixed seed.
    fn expert_plan(task: Task, ep: &Episode, planner: &mut Planner) -> Option<Vec<Action>> {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let legs = expert_legs(task, ep, &mut rng);
        planner.plan(&ep.world, &legs)
    }
    /// Success is the mission predicate after each step; the demo stops at the first step where it
    /// holds.
    fn generate(
        task: Task,
        variant: Variant,
        rules: RuleSet,
        fail_prob: f64,
        seed: u64,
        planner: &mut Planner,
    ) -> Result<Generated<BabyAi>, GenError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let fail = fail_prob > 0.0 && rng.random_bool(fail_prob);
        for _ in 0..MAX_LAYOUTS {
            let ep = tasks::generate(task, variant, rules, &mut rng);
            if ep.mission.holds(&ep.world) {
                continue;
            }
            let legs = if fail {
                decoy_legs(task, &ep, &mut rng)
            } else {
                expert_legs(task, &ep, &mut rng)
            };
            if legs.is_empty() {
                continue;
            }
            let Some(plan) = planner.plan(&ep.world, &legs) else {
                continue;
            };
            let legs_plan = legs;
            let mut w = ep.world.clone();
            let mut actions = Vec::with_capacity(plan.len());
            let mut success = false;
            let mut legs = Vec::with_capacity(legs_plan.len());
            let mut leg_i = 0;
            for a in plan {
                let before = w.clone();
                w.step(a);
                actions.push(a);
                // A leg ends with its terminal action, or (no terminal) where the plan ends.
                if let Some(leg) = legs_plan.get(leg_i) {
                    let ends = match leg.then {
                        Some(t) => a == t,
                        None => false,
                    };
                    if ends {
                        legs.push(leg_truth(leg, &before, actions.len(), true));
                        leg_i += 1;
                    }
                }
                if ep.mission.holds(&w) {
                    success = true;
                    break;
                }
            }
            if let Some(leg) = legs_plan.get(leg_i)
                && leg.then.is_none()
            {
                legs.push(leg_truth(leg, &w, actions.len(), false));
            }
            if !fail && !success {
                return Err(GenError::ExpertFailed {
                    task: task.name(),
                    seed,
                });
            }
            if actions.is_empty() {
                continue;
            }
            return Ok(Generated {
                mission: ep.mission,
                initial: ep.world,
                actions,
                success,
                legs,
            });
        }
        Err(GenError::Unsolvable {
            task: task.name(),
            seed,
            tries: MAX_LAYOUTS,
        })
    }

    fn encode_mission(mission: &Mission, out: &mut Vec<u8>) {
        out.extend_from_slice(&mission.to_bytes());
    }
    fn decode_mission(
        r: &mut Reader,
        label: &dyn Fn(&str) -> String,
    ) -> Result<Mission, CodecError> {
        let mb: [u8; 4] = r
            .take(4, &|| label("mission"))?
            .try_into()
            .unwrap_or_default();
        Mission::from_bytes(mb)
            .ok_or_else(|| CodecError::Corrupt(format!("invalid mission bytes {mb:?}")))
    }

    /// `u8 width · u8 height · u8 agent x · u8 agent y · u8 agent dir · [u8; 3] carried (0,0,0 =
    /// none) · u32 max_steps (0 = none) · u16 n · n × [x, y, type, colour, state] (non-empty
    /// cells, row-major) · u16 m · m × [x, y, type, colour, state] (box contents)`.
    fn encode_world(w: &World, out: &mut Vec<u8>) {
        out.extend_from_slice(&[
            w.width as u8,
            w.height as u8,
            w.agent_pos.x as u8,
            w.agent_pos.y as u8,
            w.agent_dir.0,
        ]);
        out.extend_from_slice(&w.carrying.map_or([0, 0, 0], |c| c.encode()));
        out.extend_from_slice(&w.max_steps.unwrap_or(0).to_le_bytes());
        let cells: Vec<_> = w.grid_objects().collect();
        out.extend_from_slice(&(cells.len() as u16).to_le_bytes());
        for (p, o) in &cells {
            let [t, c, s] = o.encode();
            out.extend_from_slice(&[p.x as u8, p.y as u8, t, c, s]);
        }
        let level = Level::from_world(w);
        out.extend_from_slice(&(level.box_contents.len() as u16).to_le_bytes());
        for bc in &level.box_contents {
            out.extend_from_slice(&bc.map(|v| v as u8));
        }
    }
    fn decode_world(
        r: &mut Reader,
        rules: RuleSet,
        label: &dyn Fn(&str) -> String,
    ) -> Result<World, CodecError> {
        let corrupt = CodecError::Corrupt;
        let dims = r.take(5, &|| label("level size and agent"))?;
        let (width, height, ax, ay, dir) = (dims[0], dims[1], dims[2], dims[3], dims[4]);
        let carried: [u8; 3] = r
            .take(3, &|| label("carried object"))?
            .try_into()
            .unwrap_or_default();
        let max_steps = r.u32(&|| label("max steps"))?;
        let n = r.u16(&|| label("cell count"))? as usize;
        let mut grid = vec![vec![[1u8, 0, 0]; height as usize]; width as usize];
        for k in 0..n {
            let c = r.take(5, &|| label("cells"))?;
            let (x, y) = (c[0] as usize, c[1] as usize);
            if x >= width as usize || y >= height as usize {
                return Err(corrupt(format!(
                    "cell {k} at ({x}, {y}) outside the {width}×{height} grid"
                )));
            }
            grid[x][y] = [c[2], c[3], c[4]];
        }
        let m = r.u16(&|| label("box contents count"))? as usize;
        let mut box_contents = Vec::with_capacity(m);
        for _ in 0..m {
            let c = r.take(5, &|| label("box contents"))?;
            box_contents.push([c[0], c[1], c[2], c[3], c[4]].map(i32::from));
        }
        let level = Level {
            width: width as i32,
            height: height as i32,
            grid,
            agent_pos: [ax as i32, ay as i32],
            agent_dir: dir,
            carrying: (carried != [0, 0, 0]).then_some(carried),
            max_steps: (max_steps != 0).then_some(max_steps),
            rules: Some(rules),
            box_contents,
            mission: None,
        };
        level.to_world(rules, "").map_err(|e| {
            corrupt(match e {
                super::LevelError::Invalid { place, message, .. } => {
                    format!("invalid level: at `{place}`: {message}")
                }
                e => format!("invalid level: {e}"),
            })
        })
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
    fn the_scene_is_the_authors_layout_of_the_object_centric_state() {
        // Robot (x, y, dir, carried code), objects (type, colour, state, x, y); walls are scenery.
        let scene = BabyAi::spec().scene;
        assert_eq!(6, scene.agent_dim);
        assert_eq!(5, scene.item_dim());
        let cfg = crate::demos::GenConfig::new(Task::Put, Variant::Gen, 5, 3);
        let ds = crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap();
        for d in &ds.demos {
            for s in d.states() {
                let sc = BabyAi::scene(&s);
                scene.validate(&sc).unwrap();
                let robot: Vec<f32> = [s.robot[0], s.robot[1], s.robot[2]]
                    .into_iter()
                    .chain(s.holding.map(i32::from))
                    .map(|v| v as f32)
                    .collect();
                assert_eq!(robot, sc.agent);
                assert_eq!(s.objects.len(), sc.objects.len());
                for (o, so) in s.objects.iter().zip(&sc.objects) {
                    assert_eq!(o.id as u32, so.id);
                    assert_eq!(o.code.map(u16::from).to_vec(), so.parts);
                    assert_eq!(o.pos.map(|p| p as f32).to_vec(), so.pose);
                    assert_eq!(o.kind() == Some(ObjType::Wall), so.scenery);
                }
            }
        }
    }
}
