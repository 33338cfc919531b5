//! The tabletop as an implementation of the generic `Domain` interface: demos from their seed (a
//! layout redrawn until the oracle reaches reward 1 within the task's step cap; CLIPort keeps only
//! those), the learners' state and scene, predicates' truth, rendering, and the dataset encoding
//! of missions, layouts and actions (an action carries its poses as `f32`s, bit for bit).

use super::expert;
use super::object::{Colour, Kind, Object};
use super::state::{Pred, TtState, domain_spec, predicates};
use super::tasks::{self, Goal, Metric, Mission, Task, Variant};
use super::world::{Action, World};
use crate::domain::codec::{CodecError, Reader};
use crate::domain::{
    Domain, DomainSpec, Episode, GenError, Generated, LegTruth, Overlay, RgbaImage, Scene,
    SceneObject,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

fn xy(o: &Object) -> [f32; 2] {
    [o.pose[0], o.pose[1]]
}

fn d2(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Layouts drawn per demo before giving up.
const MAX_LAYOUTS: usize = 50;

/// The CLIPort-style tabletop on rapier2d, as a [`Domain`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tabletop;

/// The rule set: one (2D physics at CLIPort's scale).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rules {
    #[default]
    Planar,
}

static PREDICATES: std::sync::LazyLock<Vec<Pred>> =
    std::sync::LazyLock::new(|| predicates().into_iter().map(|(p, _)| p).collect());

/// The oracle's steps from `world` until the mission holds or the task's cap: the actions, each
/// step's leg, and whether it got there.
pub fn oracle_run(
    mission: &Mission,
    world: &World,
    rng: &mut ChaCha8Rng,
) -> (Vec<Action>, Vec<LegTruth>, bool) {
    let mut w = world.clone();
    let (mut actions, mut legs) = (Vec::new(), Vec::new());
    let cap = mission.task.max_steps(mission);
    while actions.len() < cap && !tasks::success(mission, &w) {
        let Some(step) = expert::next(mission, &w, rng) else {
            break;
        };
        w.step(step.action);
        actions.push(step.action);
        legs.push(LegTruth {
            end: actions.len() as u16,
            target: step.item,
            acted_on: step.target,
            terminal: false,
        });
    }
    let ok = tasks::success(mission, &w);
    (actions, legs, ok)
}

impl Domain for Tabletop {
    const NAME: &'static str = "tabletop";
    type Task = Task;
    type Variant = Variant;
    type Rules = Rules;
    type Mission = Mission;
    type World = World;
    type Action = Action;
    type State = TtState;
    type Expert = ();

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
        task.variants()
    }
    fn paper_mean_length(task: Task) -> Option<f64> {
        Some(task.paper_length())
    }
    fn step(world: &mut World, action: Action) {
        world.step(action);
    }
    fn success(mission: &Mission, world: &World) -> bool {
        tasks::success(mission, world)
    }
    /// CLIPort's total reward: the goal's partial reward at the episode's end.
    fn score(mission: &Mission, world: &World) -> f64 {
        tasks::reward(&mission.goal, world) as f64
    }
    fn mission_cap(mission: &Mission) -> Option<usize> {
        Some(mission.task.max_steps(mission))
    }
    fn action_name(action: Action) -> &'static str {
        action.name()
    }
    fn action_values(action: Action) -> Vec<f32> {
        action.learner_values()
    }
    fn with_values(action: Action, values: &[f32]) -> Action {
        action.with_learner_values(values)
    }
    /// A pick and place snapped as the authors snap it, to the nearest object poses: the pick to
    /// the centre of the item under it (else the nearest item), the place to the centre of the
    /// nearest container, and the turn to that container's yaw relative to the item's (a pose is
    /// a position and a yaw), modulo the item's symmetry, the one nearest the regressed turn. So
    /// a learner chooses which item goes to which container; a push stays raw (the piles' pushes
    /// go between objects).
    fn snap(state: &TtState, action: Action) -> Action {
        let Action::PickPlace { pick, place, yaw } = action else {
            return action;
        };
        let objs = &state.objects;
        let nearest = |p: [f32; 2], want: fn(&Object) -> bool| {
            (0..objs.len())
                .filter(|&i| want(&objs[i]))
                .min_by(|&a, &b| d2(xy(&objs[a]), p).total_cmp(&d2(xy(&objs[b]), p)))
        };
        // The item under the point (the topmost), else the nearest.
        let item = (0..objs.len())
            .rev()
            .find(|&i| objs[i].kind.is_item() && objs[i].contains(pick))
            .or_else(|| nearest(pick, |o| o.kind.is_item()));
        let (Some(item), Some(target)) = (item, nearest(place, |o| o.kind.is_container())) else {
            return action;
        };
        let (o, t) = (&objs[item], &objs[target]);
        let sym = o.symmetry();
        let turn = if sym == 0.0 {
            yaw
        } else {
            // The turns that bring the item to the target's yaw: base + k·sym; the nearest.
            let base = t.pose[2] - o.pose[2];
            let k = ((yaw - base) / sym).round();
            super::world::wrap(base + k * sym)
        };
        Action::PickPlace {
            pick: xy(o),
            place: xy(t),
            yaw: turn,
        }
    }
    fn mission_params(m: &Mission) -> Vec<(String, String)> {
        m.params
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect()
    }
    /// `kind_k`, numbered per kind in the list's order (`bowl_0`, `block_1`, `piece_2`).
    fn object_names(world: &World) -> Vec<String> {
        let mut seen: Vec<(&str, usize)> = Vec::new();
        world
            .objects
            .iter()
            .map(|o| {
                let name = o.kind.name();
                let k = match seen.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, c)) => {
                        *c += 1;
                        *c - 1
                    }
                    None => {
                        seen.push((name, 1));
                        0
                    }
                };
                format!("{name}_{k}")
            })
            .collect()
    }
    fn render(world: &World) -> RgbaImage {
        super::render::render(world)
    }
    fn overlay(world: &World) -> Overlay {
        super::render::overlay(world)
    }
    fn action_arrow(action: Action) -> Option<([f32; 2], [f32; 2])> {
        let (a, b) = match action {
            Action::PickPlace { pick, place, .. } => (pick, place),
            Action::Push { from, to } => (from, to),
        };
        Some((
            super::render::picture_point(a),
            super::render::picture_point(b),
        ))
    }
    fn mission_text(m: &Mission) -> String {
        m.text()
    }
    fn observe(world: &World) -> TtState {
        TtState::of(world)
    }
    fn scene(s: &TtState) -> Scene {
        Scene {
            // No agent on the table: a constant, so no network input is empty.
            agent: vec![1.0],
            objects: s
                .objects
                .iter()
                .zip(&s.crops)
                .enumerate()
                .map(|(i, (o, crop))| SceneObject {
                    id: i as u32,
                    parts: TtState::code(o).to_vec(),
                    pose: TtState::pose(o),
                    crop: Some(crop.clone()),
                    scenery: o.kind == Kind::Board,
                })
                .collect(),
        }
    }
    fn object_ids(state: &TtState) -> Vec<usize> {
        (0..state.objects.len()).collect()
    }
    fn truth(state: &TtState, pred: u16, slots: &[usize]) -> bool {
        PREDICATES
            .get(pred as usize)
            .is_some_and(|p| p.holds(state, slots))
    }

    fn level(
        task: Task,
        variant: Variant,
        _rules: Rules,
        rng: &mut ChaCha8Rng,
    ) -> Episode<Tabletop> {
        loop {
            if let Some((world, mission)) = tasks::generate(task, variant, rng) {
                return Episode { world, mission };
            }
        }
    }

    fn expert() {}
    /// The oracle from the episode's first state (its pick points drawn from seed 0).
    fn expert_plan(_task: Task, ep: &Episode<Tabletop>, _: &mut ()) -> Option<Vec<Action>> {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let (actions, _, ok) = oracle_run(&ep.mission, &ep.world, &mut rng);
        ok.then_some(actions)
    }

    /// A layout the oracle solves within the task's cap (redrawn otherwise), and its actions. A
    /// decoy (probability `fail_prob`) instead puts one item that is not the goal's (a goal item
    /// when there is none) down at a random spot, and stops.
    fn generate(
        task: Task,
        variant: Variant,
        _rules: Rules,
        fail_prob: f64,
        seed: u64,
        _: &mut (),
    ) -> Result<Generated<Tabletop>, GenError> {
        if !(0.0..=1.0).contains(&fail_prob) {
            return Err(GenError::FailProb(fail_prob));
        }
        if !task.variants().contains(&variant) {
            return Err(GenError::NoSuchVariant {
                task: task.name(),
                variant: variant.name(),
                available: task
                    .variants()
                    .iter()
                    .map(|v| v.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let fail = fail_prob > 0.0 && rng.random_bool(fail_prob);
        for _ in 0..MAX_LAYOUTS {
            let Some((initial, mission)) = tasks::generate(task, variant, &mut rng) else {
                continue;
            };
            if tasks::success(&mission, &initial) {
                continue;
            }
            if fail {
                let items: Vec<usize> = (0..initial.objects.len())
                    .filter(|&i| initial.objects[i].kind.is_item())
                    .collect();
                let others: Vec<usize> = items
                    .iter()
                    .copied()
                    .filter(|&i| !mission.goal.items.contains(&(i as u16)))
                    .collect();
                let pool = if others.is_empty() { &items } else { &others };
                let i = pool[rng.random_range(0..pool.len())];
                let o = initial.objects[i];
                let [[x0, x1], [y0, y1]] = super::world::BOUNDS;
                let place = [
                    rng.random_range(x0 + 0.05..x1 - 0.05),
                    rng.random_range(y0 + 0.05..y1 - 0.05),
                ];
                let action = Action::PickPlace {
                    pick: [o.pose[0], o.pose[1]],
                    place,
                    yaw: 0.0,
                };
                let mut w = initial.clone();
                w.step(action);
                return Ok(Generated {
                    success: tasks::success(&mission, &w),
                    mission,
                    initial,
                    actions: vec![action],
                    legs: vec![LegTruth {
                        end: 1,
                        target: i as u16,
                        acted_on: i as u16,
                        terminal: false,
                    }],
                });
            }
            let (actions, legs, ok) = oracle_run(&mission, &initial, &mut rng);
            if ok {
                return Ok(Generated {
                    mission,
                    initial,
                    actions,
                    success: true,
                    legs,
                });
            }
        }
        Err(GenError::Unsolvable {
            task: task.name(),
            seed,
            tries: MAX_LAYOUTS,
        })
    }

    /// `u8 task · u8 n · n × [u8 name, u8 length, value] · goal: u16 items · items × u16 ·
    /// u16 targets · targets × u16 · per item [u8 m · m × u16] · u8 metric (0 pose, 1 zone) ·
    /// f32 eps · u8 rotation`.
    fn encode_mission(m: &Mission, out: &mut Vec<u8>) {
        out.push(Task::ALL.iter().position(|&t| t == m.task).unwrap_or(0) as u8);
        out.push(m.params.len() as u8);
        for (k, v) in &m.params {
            out.push(k.as_bytes().first().copied().unwrap_or(b'?'));
            out.push(v.len() as u8);
            out.extend_from_slice(v.as_bytes());
        }
        let g = &m.goal;
        for list in [&g.items, &g.targets] {
            out.extend_from_slice(&(list.len() as u16).to_le_bytes());
            for &i in list.iter() {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
        for m in &g.matches {
            out.push(m.len() as u8);
            for &i in m {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
        let (kind, eps, rot) = match g.metric {
            Metric::Pose { eps, rotation } => (0u8, eps, rotation),
            Metric::Zone => (1, 0.0, false),
        };
        out.push(kind);
        out.extend_from_slice(&eps.to_le_bytes());
        out.push(rot as u8);
    }
    fn decode_mission(
        r: &mut Reader,
        label: &dyn Fn(&str) -> String,
    ) -> Result<Mission, CodecError> {
        let corrupt = |m: String| CodecError::Corrupt(m);
        let c = r.u8(&|| label("task"))?;
        let task = *Task::ALL
            .get(c as usize)
            .ok_or_else(|| corrupt(format!("task code {c} is not a tabletop task")))?;
        let n = r.u8(&|| label("mission parameters"))?;
        let mut params = Vec::new();
        for _ in 0..n {
            let k = r.u8(&|| label("mission parameters"))?;
            let name: &'static str = match k {
                b'S' => "S",
                b'P' => "P",
                b'Q' => "Q",
                b'Z' => "Z",
                b'B' => "B",
                _ => {
                    return Err(corrupt(format!(
                        "mission parameter `{}` unknown",
                        k as char
                    )));
                }
            };
            let len = r.u8(&|| label("mission parameters"))? as usize;
            let v = r.take(len, &|| label("mission parameters"))?;
            let v = std::str::from_utf8(v)
                .ok()
                .filter(|v| {
                    super::object::COLOUR_NAMES.contains(v)
                        || super::object::SHAPE_NAMES.contains(v)
                })
                .ok_or_else(|| {
                    corrupt(format!("mission parameter {name}: not a colour or shape"))
                })?;
            params.push((name, v.to_string()));
        }
        let mut lists = Vec::new();
        for what in ["goal items", "goal targets"] {
            let n = r.u16(&|| label(what))? as usize;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(r.u16(&|| label(what))?);
            }
            lists.push(v);
        }
        let targets = lists.pop().unwrap_or_default();
        let items = lists.pop().unwrap_or_default();
        let mut matches = Vec::with_capacity(items.len());
        for _ in 0..items.len() {
            let m = r.u8(&|| label("goal matches"))? as usize;
            let mut v = Vec::with_capacity(m);
            for _ in 0..m {
                v.push(r.u16(&|| label("goal matches"))?);
            }
            matches.push(v);
        }
        let kind = r.u8(&|| label("goal metric"))?;
        let eps = f32::from_le_bytes(
            r.take(4, &|| label("goal metric"))?
                .try_into()
                .unwrap_or_default(),
        );
        let rotation = r.u8(&|| label("goal metric"))? != 0;
        let metric = match kind {
            0 if eps.is_finite() && eps > 0.0 => Metric::Pose { eps, rotation },
            1 => Metric::Zone,
            _ => return Err(corrupt(format!("goal metric {kind} (eps {eps}) invalid"))),
        };
        Ok(Mission {
            task,
            params,
            goal: Goal {
                items,
                targets,
                matches,
                metric,
            },
        })
    }

    /// `u16 n · n × [u8 kind, u8 shape, u8 colour, f32 half × 2, f32 pose × 3]`.
    fn encode_world(w: &World, out: &mut Vec<u8>) {
        out.extend_from_slice(&(w.objects.len() as u16).to_le_bytes());
        for o in &w.objects {
            out.push(o.kind.code());
            out.push(o.kind.shape().map_or(u8::MAX, |s| s.0));
            out.push(o.colour.index() as u8);
            for v in o.half.iter().chain(&o.pose) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    fn decode_world(
        r: &mut Reader,
        _rules: Rules,
        label: &dyn Fn(&str) -> String,
    ) -> Result<World, CodecError> {
        let n = r.u16(&|| label("object count"))? as usize;
        let mut objects = Vec::with_capacity(n);
        for k in 0..n {
            let b = r.take(3 + 5 * 4, &|| label("objects"))?;
            let kind = Kind::from_code(b[0], b[1]).ok_or_else(|| {
                CodecError::Corrupt(format!("object {k}: kind {} shape {} unknown", b[0], b[1]))
            })?;
            let colour = Colour::from_index(b[2] as usize).ok_or_else(|| {
                CodecError::Corrupt(format!("object {k}: colour code {} unknown", b[2]))
            })?;
            let f: Vec<f32> = b[3..]
                .chunks(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap_or_default()))
                .collect();
            if f.iter().any(|v| !v.is_finite()) || f[0] <= 0.0 || f[1] <= 0.0 {
                return Err(CodecError::Corrupt(format!(
                    "object {k}: size or pose {f:?} invalid"
                )));
            }
            objects.push(Object {
                kind,
                colour,
                half: [f[0], f[1]],
                pose: [f[2], f[3], f[4]],
            });
        }
        Ok(World { objects })
    }
    fn action_code(action: Action) -> u8 {
        action.code()
    }
    fn action_from_code(code: u8) -> Option<Action> {
        Action::from_values(code, &vec![0.0; Action::arity(code)?])
    }
    fn encode_action(action: Action, out: &mut Vec<u8>) {
        out.push(action.code());
        for v in action.values() {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    fn decode_action(r: &mut Reader, label: &dyn Fn(&str) -> String) -> Result<Action, CodecError> {
        let c = r.u8(&|| label("actions"))?;
        let n = Action::arity(c)
            .ok_or_else(|| CodecError::Corrupt(format!("invalid action code {c}")))?;
        let b = r.take(4 * n, &|| label("actions"))?;
        let v: Vec<f32> = b
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(CodecError::Corrupt(format!("action {v:?} is not finite")));
        }
        Action::from_values(c, &v)
            .ok_or_else(|| CodecError::Corrupt(format!("invalid action code {c}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_bytes_are_errors_that_say_what_was_read() {
        let l = |s: &str| format!("demo 0 ({s})");
        // A NaN pose, an unknown action code, and bytes that end mid-action.
        let mut b = vec![0u8];
        for v in [0.5f32, f32::NAN, 0.5, 0.0, 0.0] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let e = Tabletop::decode_action(&mut Reader::new(&b, 0), &l).unwrap_err();
        assert!(
            matches!(&e, CodecError::Corrupt(m) if m.contains("not finite")),
            "{e:?}"
        );
        let e = Tabletop::decode_action(&mut Reader::new(&[9u8], 0), &l).unwrap_err();
        assert_eq!(e, CodecError::Corrupt("invalid action code 9".into()));
        let e = Tabletop::decode_action(&mut Reader::new(&b[..7], 0), &l).unwrap_err();
        assert!(matches!(&e, CodecError::Truncated { what, .. } if what == "demo 0 (actions)"));
        // An object of negative size, and a goal metric that is neither pose nor zone.
        let mut w = Vec::new();
        w.extend_from_slice(&1u16.to_le_bytes());
        w.extend_from_slice(&[0, u8::MAX, 1]);
        for v in [-0.02f32, 0.02, 0.5, 0.0, 0.0] {
            w.extend_from_slice(&v.to_le_bytes());
        }
        let e = Tabletop::decode_world(&mut Reader::new(&w, 0), Rules::Planar, &l).unwrap_err();
        assert!(
            matches!(&e, CodecError::Corrupt(m) if m.contains("object 0")),
            "{e:?}"
        );
        let mut m = Vec::new();
        let g = Tabletop::generate(
            Task::PlaceRedInGreen,
            Variant::Basic,
            Rules::Planar,
            0.0,
            1,
            &mut (),
        )
        .unwrap();
        Tabletop::encode_mission(&g.mission, &mut m);
        let n = m.len();
        m[n - 6] = 7;
        let e = Tabletop::decode_mission(&mut Reader::new(&m, 0), &l).unwrap_err();
        assert!(
            matches!(&e, CodecError::Corrupt(s) if s.contains("goal metric 7")),
            "{e:?}"
        );
    }

    #[test]
    fn regressed_numbers_round_trip_and_snap_to_the_item_and_container_meant() {
        let pp = Action::PickPlace {
            pick: [0.4, -0.1],
            place: [0.6, 0.2],
            yaw: 3.0,
        };
        let back = Tabletop::with_values(pp, &Tabletop::action_values(pp));
        let Action::PickPlace { pick, place, yaw } = back else {
            panic!("{back:?}")
        };
        assert_eq!((pick, place), ([0.4, -0.1], [0.6, 0.2]));
        assert!((yaw - 3.0).abs() < 1e-5, "{yaw}");
        let push = Action::Push {
            from: [0.3, 0.0],
            to: [0.5, 0.1],
        };
        assert_eq!(
            Tabletop::with_values(push, &Tabletop::action_values(push)),
            push
        );
        assert_eq!(Tabletop::spec().action_values, Action::LEARNER_VALUES);
        // A pick near a block and a place near a bowl snap to their centres and the bowl's yaw;
        // a push is left as regressed.
        let g = Tabletop::generate(
            Task::PlaceRedInGreen,
            Variant::Basic,
            Rules::Planar,
            0.0,
            3,
            &mut (),
        )
        .unwrap();
        let s = Tabletop::observe(&g.initial);
        let item = s.objects.iter().find(|o| o.kind.is_item()).unwrap();
        let bowl = s.objects.iter().find(|o| o.kind.is_container()).unwrap();
        let near = |p: [f32; 3]| [p[0] + 0.004, p[1] - 0.003];
        let got = Tabletop::snap(
            &s,
            Action::PickPlace {
                pick: near(item.pose),
                place: near(bowl.pose),
                yaw: 0.5,
            },
        );
        let Action::PickPlace { pick, place, yaw } = got else {
            panic!("{got:?}")
        };
        // Layouts do not overlap: the point 5 mm off a block's centre is on it, and the point
        // 5 mm off a bowl's centre is nearest that bowl.
        assert_eq!(pick, [item.pose[0], item.pose[1]]);
        assert_eq!(place, [bowl.pose[0], bowl.pose[1]]);
        // The turn brings the block to the bowl's yaw modulo the block's quarter turn, the
        // multiple nearest the regressed 0.5.
        let sym = item.symmetry();
        let off = (item.pose[2] + yaw - bowl.pose[2]).rem_euclid(sym);
        assert!(
            off.min(sym - off) < 1e-4,
            "{yaw} {:?} {:?}",
            item.pose,
            bowl.pose
        );
        assert!((yaw - 0.5).abs() <= sym / 2.0 + 1e-4, "{yaw}");
        assert_eq!(Tabletop::snap(&s, push), push);
    }

    #[test]
    fn every_task_gives_a_successful_demo_that_encodes_and_decodes() {
        for task in Task::ALL {
            for &v in task.variants() {
                let g = Tabletop::generate(task, v, Rules::Planar, 0.0, 7, &mut ())
                    .unwrap_or_else(|e| panic!("{task:?} {v:?}: {e}"));
                assert!(g.success, "{task:?}");
                let mut w = g.initial.clone();
                for &a in &g.actions {
                    w.step(a);
                }
                assert!(tasks::success(&g.mission, &w));
                let mut bytes = Vec::new();
                Tabletop::encode_world(&g.initial, &mut bytes);
                Tabletop::encode_mission(&g.mission, &mut bytes);
                for &a in &g.actions {
                    Tabletop::encode_action(a, &mut bytes);
                }
                let mut r = Reader::new(&bytes, 0);
                let l = |s: &str| s.to_string();
                assert_eq!(
                    Tabletop::decode_world(&mut r, Rules::Planar, &l).unwrap(),
                    g.initial
                );
                assert_eq!(Tabletop::decode_mission(&mut r, &l).unwrap(), g.mission);
                for &a in &g.actions {
                    assert_eq!(Tabletop::decode_action(&mut r, &l).unwrap(), a);
                }
                assert_eq!(r.at, bytes.len());
            }
        }
    }
}
