//! A second domain, written as a newcomer would (ARCHITECTURE.md, "Adding a domain"): a 1-D
//! corridor with a key and a door, two tasks, a KB each, in this file only. It goes through the
//! generic code unchanged: parallel generation, the dataset file format, KB validation against its
//! own spec, and abduction graded against its truth.

use abil::abduce::Synthetic;
use abil::abduce::run::{all, summarise};
use abil::demos::{DemoTrajectory, GenConfig, generate};
use abil::domain::codec::{CodecError, Reader};
use abil::domain::{
    Domain, DomainSpec, Episode, GenError, Generated, LegTruth, PredicateSpec, RgbaImage,
};
use abil::policy::{Decision, Policy};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

const KEY: usize = 0;
const DOOR: usize = 1;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Task {
    /// Walk to the door.
    Reach,
    /// Fetch the key, walk to the door, open it.
    Unlock,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Variant {
    Short,
    Long,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
struct NoRules;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Act {
    Left,
    Right,
    Pickup,
    Toggle,
}
const ACTS: [Act; 4] = [Act::Left, Act::Right, Act::Pickup, Act::Toggle];
const ACT_NAMES: [&str; 4] = ["left", "right", "pickup", "toggle"];

#[derive(Clone, Debug, PartialEq)]
struct World {
    len: u8,
    agent: u8,
    /// `None` while carried.
    key: Option<u8>,
    door: u8,
    open: bool,
}

/// What the learners see: the agent's cell and whether it carries, then each object as (id, type
/// 0 = key / 1 = door, open 0/1, cell, or 255 when carried).
#[derive(Clone, Debug, PartialEq)]
struct State {
    agent: u8,
    holding: bool,
    objects: Vec<[u8; 4]>,
}

#[derive(Clone, Debug, PartialEq)]
struct Corridor;

fn act_index(a: Act) -> usize {
    ACTS.iter().position(|&b| b == a).unwrap()
}

impl Domain for Corridor {
    const NAME: &'static str = "corridor";
    type Task = Task;
    type Variant = Variant;
    type Rules = NoRules;
    type Mission = Task;
    type World = World;
    type Action = Act;
    type State = State;
    type Expert = ();

    fn spec() -> DomainSpec {
        DomainSpec {
            name: "corridor",
            predicates: vec![
                PredicateSpec::learned("is-key", 1, vec![true, false]),
                PredicateSpec::learned("is-door", 1, vec![true, false]),
                PredicateSpec::learned("is-open", 1, vec![true, true]),
                PredicateSpec::given("at", 1),
                PredicateSpec::given("holding", 1),
                PredicateSpec::given("hands-free", 0),
            ],
            sorts: vec![],
            actions: ACT_NAMES.to_vec(),
            // The agent's cell and whether it carries; objects' (type, open) and cell.
            scene: abil::domain::SceneSpec {
                agent_dim: 2,
                part_values: vec![2, 2],
                pose_dim: 1,
                crop: None,
                part_encoding: Vec::new(),
            },
            action_values: 0,
        }
    }
    fn tasks() -> &'static [Task] {
        &[Task::Reach, Task::Unlock]
    }
    fn task_name(t: Task) -> &'static str {
        match t {
            Task::Reach => "reach",
            Task::Unlock => "unlock",
        }
    }
    fn variant_name(v: Variant) -> &'static str {
        match v {
            Variant::Short => "short",
            Variant::Long => "long",
        }
    }
    fn variants(_: Task) -> &'static [Variant] {
        &[Variant::Short, Variant::Long]
    }
    fn step(w: &mut World, a: Act) {
        match a {
            Act::Left => w.agent = w.agent.saturating_sub(1),
            Act::Right => w.agent = (w.agent + 1).min(w.len - 1),
            Act::Pickup if w.key == Some(w.agent) => w.key = None,
            Act::Toggle if w.key.is_none() && w.agent == w.door => w.open = true,
            _ => {}
        }
    }
    fn success(m: &Task, w: &World) -> bool {
        match m {
            Task::Reach => w.agent == w.door,
            Task::Unlock => w.open,
        }
    }
    fn action_name(a: Act) -> &'static str {
        ACT_NAMES[act_index(a)]
    }
    fn mission_params(_: &Task) -> Vec<(String, String)> {
        Vec::new()
    }
    fn object_names(_: &World) -> Vec<String> {
        vec!["key:0".into(), "door:0".into()]
    }
    fn overlay(w: &World) -> abil::domain::Overlay {
        abil::domain::Overlay {
            objects: vec![(DOOR, [w.door as f32, 0.0, 1.0, 1.0])],
            agent: Some(([w.agent as f32 + 0.5, 0.5], 0.3)),
        }
    }
    fn render(w: &World) -> RgbaImage {
        let mut img = RgbaImage::new(w.len as u32, 1, [0, 0, 0, 255]);
        img.set(w.door as u32, 0, [200, 200, 0, 255]);
        img.set(w.agent as u32, 0, [255, 0, 0, 255]);
        img
    }
    fn observe(w: &World) -> State {
        State {
            agent: w.agent,
            holding: w.key.is_none(),
            objects: vec![
                [KEY as u8, 0, 0, w.key.unwrap_or(255)],
                [DOOR as u8, 1, w.open as u8, w.door],
            ],
        }
    }
    fn scene(s: &State) -> abil::domain::Scene {
        abil::domain::Scene {
            agent: vec![s.agent as f32, s.holding as u8 as f32],
            objects: s
                .objects
                .iter()
                .map(|o| abil::domain::SceneObject {
                    id: o[0] as u32,
                    parts: vec![o[1] as u16, o[2] as u16],
                    pose: vec![if o[3] == 255 { -1.0 } else { o[3] as f32 }],
                    crop: None,
                    scenery: false,
                })
                .collect(),
        }
    }
    fn object_ids(s: &State) -> Vec<usize> {
        s.objects.iter().map(|o| o[0] as usize).collect()
    }
    fn truth(s: &State, pred: u16, slots: &[usize]) -> bool {
        let o = slots.first().and_then(|&i| s.objects.get(i));
        match pred {
            0 => o.is_some_and(|o| o[1] == 0),
            1 => o.is_some_and(|o| o[1] == 1),
            2 => o.is_some_and(|o| o[2] == 1),
            3 => o.is_some_and(|o| o[3] == s.agent),
            4 => o.is_some_and(|o| o[3] == 255),
            5 => !s.holding,
            _ => false,
        }
    }
    fn level(
        task: Task,
        variant: Variant,
        _: NoRules,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Episode<Corridor> {
        let len = if variant == Variant::Short { 6 } else { 12 };
        let agent = rng.random_range(0..len);
        let door = (agent + rng.random_range(1..len)) % len;
        let key = (0..len).find(|&c| c != agent && c != door).unwrap();
        Episode {
            world: World {
                len,
                agent,
                key: Some(key),
                door,
                open: false,
            },
            mission: task,
        }
    }
    fn expert() {}
    fn generate(
        task: Task,
        variant: Variant,
        rules: NoRules,
        _fail_prob: f64,
        seed: u64,
        _: &mut (),
    ) -> Result<Generated<Corridor>, GenError> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let ep = Corridor::level(task, variant, rules, &mut rng);
        let mut w = ep.world;
        let key = w.key.unwrap_or(0);
        let door = w.door;
        let initial = w.clone();
        let mut actions = Vec::new();
        let mut legs = Vec::new();
        let walk = |w: &mut World, to: u8, actions: &mut Vec<Act>| {
            while w.agent != to {
                let a = if to < w.agent { Act::Left } else { Act::Right };
                Corridor::step(w, a);
                actions.push(a);
            }
        };
        if task == Task::Unlock {
            walk(&mut w, key, &mut actions);
            Corridor::step(&mut w, Act::Pickup);
            actions.push(Act::Pickup);
            legs.push(LegTruth {
                end: actions.len() as u16,
                target: KEY as u16,
                acted_on: KEY as u16,
                terminal: true,
            });
        }
        walk(&mut w, door, &mut actions);
        if task == Task::Unlock {
            Corridor::step(&mut w, Act::Toggle);
            actions.push(Act::Toggle);
        }
        legs.push(LegTruth {
            end: actions.len() as u16,
            target: DOOR as u16,
            acted_on: DOOR as u16,
            terminal: task == Task::Unlock,
        });
        Ok(Generated {
            success: Corridor::success(&task, &w),
            mission: task,
            initial,
            actions,
            legs,
        })
    }
    fn expert_plan(task: Task, ep: &Episode<Corridor>, _: &mut ()) -> Option<Vec<Act>> {
        let mut w = ep.world.clone();
        let mut actions = Vec::new();
        let mut walk_then = |to: u8, then: Option<Act>| {
            while w.agent != to {
                let a = if to < w.agent { Act::Left } else { Act::Right };
                Corridor::step(&mut w, a);
                actions.push(a);
            }
            if let Some(a) = then {
                Corridor::step(&mut w, a);
                actions.push(a);
            }
        };
        if task == Task::Unlock {
            walk_then(ep.world.key?, Some(Act::Pickup));
            walk_then(ep.world.door, Some(Act::Toggle));
        } else {
            walk_then(ep.world.door, None);
        }
        Some(actions)
    }
    fn encode_mission(m: &Task, out: &mut Vec<u8>) {
        out.push(*m as u8);
    }
    fn decode_mission(r: &mut Reader, label: &dyn Fn(&str) -> String) -> Result<Task, CodecError> {
        match r.u8(&|| label("mission"))? {
            0 => Ok(Task::Reach),
            1 => Ok(Task::Unlock),
            b => Err(CodecError::Corrupt(format!("mission {b}"))),
        }
    }
    fn encode_world(w: &World, out: &mut Vec<u8>) {
        out.extend_from_slice(&[w.len, w.agent, w.key.unwrap_or(255), w.door, w.open as u8]);
    }
    fn decode_world(
        r: &mut Reader,
        _: NoRules,
        label: &dyn Fn(&str) -> String,
    ) -> Result<World, CodecError> {
        let b = r.take(5, &|| label("corridor"))?;
        Ok(World {
            len: b[0],
            agent: b[1],
            key: (b[2] != 255).then_some(b[2]),
            door: b[3],
            open: b[4] != 0,
        })
    }
    fn action_code(a: Act) -> u8 {
        act_index(a) as u8
    }
    fn action_from_code(c: u8) -> Option<Act> {
        ACTS.get(c as usize).copied()
    }
}

const UNLOCK_KB: &str = "kb corridor-unlock
domain corridor
vars k d
predicate is-key/1 learned static
predicate is-door/1 learned static
predicate is-open/1 learned
predicate at/1 given
predicate holding/1 given
predicate hands-free/0 given
constraint exactly-one(is-key, is-door)
node start   : hands-free & forall o. !is-open(o)
node at-key  : hands-free & at(k) & is-key(k) & forall o. !is-open(o)
node has-key : holding(k) & is-key(k) & forall o. !is-open(o)
node at-door : holding(k) & at(d) & is-door(d) & forall o. !is-open(o)
node goal    : is-open(d) & is-door(d)
edge start -> at-key    : goto(k) learned [left, right]
edge at-key -> has-key  : pickup(k) primitive pickup
edge has-key -> at-door : goto(d) learned [left, right]
edge at-door -> goal    : toggle(d) primitive toggle  add is-open(d)
start start
goal goal
";

const REACH_KB: &str = "kb corridor-reach
domain corridor
vars d
predicate is-door/1 learned static
predicate at/1 given
node start : true
node goal  : at(d) & is-door(d)
edge start -> goal : goto(d) learned [left, right]
start start
goal goal
";

fn dataset(task: Task, variant: Variant) -> abil::demos::Dataset<Corridor> {
    let cfg = GenConfig::<Corridor>::with_rules(task, variant, NoRules, 40, 7);
    generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap()
}

#[test]
fn the_corridor_generates_saves_and_loads_through_the_generic_dataset_code() {
    let ds = dataset(Task::Unlock, Variant::Long);
    assert_eq!(ds.header.domain, "corridor");
    assert!(ds.demos.iter().all(|d| d.success && d.replayed_success()));
    // Same seed, same demos (generation is a function of its config, not of the thread count).
    assert_eq!(ds, dataset(Task::Unlock, Variant::Long));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("unlock.abd");
    ds.save(&path).unwrap();
    let back = abil::demos::Dataset::<Corridor>::load(&path).unwrap();
    assert_eq!(back, ds);
    // A BabyAI reader refuses it by its header, naming the file.
    let err = abil::demos::Dataset::<abil::babyai::BabyAi>::load(&path).unwrap_err();
    assert!(err.to_string().contains("unlock.abd"), "{err}");
    // A truncated file names what was being read.
    let bytes = std::fs::read(&path).unwrap();
    let cut = abil::demos::Dataset::<Corridor>::from_bytes(&bytes[..bytes.len() - 20], "cut.abd")
        .unwrap_err()
        .to_string();
    assert!(cut.starts_with("cut.abd:"), "{cut}");
    let traj = DemoTrajectory::new(&ds.demos[0]);
    assert_eq!(traj.states.len(), ds.demos[0].len() + 1);
    // Every state's scene has the shape the spec gives the networks.
    for s in &traj.states {
        Corridor::spec()
            .scene
            .validate(&Corridor::scene(s))
            .unwrap();
    }
    assert_eq!(Corridor::render(&ds.demos[0].initial).width, 12);
}

#[test]
fn the_corridor_kbs_validate_against_its_own_spec_and_not_against_babyai() {
    let domains = [Corridor::spec()];
    for text in [UNLOCK_KB, REACH_KB] {
        abil::kb::KnowledgeBase::from_source(text, "corridor.kb", &domains)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    let err = abil::catalogue::parse_kb(UNLOCK_KB, "corridor.kb").unwrap_err();
    assert!(
        err.to_string()
            .contains("unknown domain `corridor` (known: babyai, minibehavior, tabletop)"),
        "{err}"
    );
}

#[test]
fn abduction_recovers_the_corridor_s_segmentation_and_labels() {
    let domains = [Corridor::spec()];
    for (task, text) in [(Task::Unlock, UNLOCK_KB), (Task::Reach, REACH_KB)] {
        let kb = abil::kb::KnowledgeBase::from_source(text, "corridor.kb", &domains).unwrap();
        for variant in [Variant::Short, Variant::Long] {
            let ds = dataset(task, variant);
            for perception in [Synthetic::Oracle, Synthetic::Noisy(0.2)] {
                let results = all(&kb, &ds, perception, &indicatif::ProgressBar::hidden()).unwrap();
                let s = summarise(&results);
                assert_eq!(s.misfits, 0, "{task:?} {variant:?} {perception:?}");
                assert!(s.graded(), "{task:?} {variant:?}");
                assert_eq!(
                    s.segmentation_accuracy, 1.0,
                    "{task:?} {variant:?} {perception:?}"
                );
                if task == Task::Unlock {
                    assert!(s.labels > 0);
                    assert!(
                        s.label_accuracy >= 0.99,
                        "{task:?} {variant:?} {perception:?}: labels {}",
                        s.label_accuracy
                    );
                }
            }
        }
    }
}

/// Reads the corridor's state as a learner would (object slots, not the world): fetch the key if
/// the mission needs it, then walk to the door and open it.
struct Scripted;

impl Policy<Corridor> for Scripted {
    fn act(&mut self, s: &State, mission: &Task) -> Decision<Corridor> {
        let key = s.objects.iter().find(|o| o[1] == 0).map(|o| o[3]);
        let door = s.objects.iter().find(|o| o[1] == 1).map_or(0, |o| o[3]);
        let target = match (mission, key) {
            (Task::Unlock, Some(k)) if k != 255 => k,
            _ => door,
        };
        let action = if s.agent == target {
            if target == door {
                Act::Toggle
            } else {
                Act::Pickup
            }
        } else if target < s.agent {
            Act::Left
        } else {
            Act::Right
        };
        Decision {
            action: Some(action),
            ..Decision::default()
        }
    }
}

struct AlwaysLeft;

impl Policy<Corridor> for AlwaysLeft {
    fn act(&mut self, _: &State, _: &Task) -> Decision<Corridor> {
        Decision {
            action: Some(Act::Left),
            ..Decision::default()
        }
    }
}

#[test]
fn the_generic_evaluation_runs_corridor_policies() {
    use abil::eval::{episode, evaluate, rollout};
    let good = evaluate::<Corridor>(&mut Scripted, Task::Unlock, Variant::Long, 30, 1, 30);
    assert_eq!(good.successes, 30);
    // Too short a cap fails the long corridor; a policy that ignores the state fails often.
    let capped = evaluate::<Corridor>(&mut Scripted, Task::Unlock, Variant::Long, 30, 1, 2);
    assert!(capped.successes < 30);
    let left = evaluate::<Corridor>(&mut AlwaysLeft, Task::Reach, Variant::Long, 30, 1, 30);
    assert!(left.successes < good.successes, "{}", left.successes);
    // The same seed and index give the same layout; a rollout keeps every world.
    let ep = episode::<Corridor>(Task::Unlock, Variant::Short, 3, 4);
    assert_eq!(
        ep.world,
        episode::<Corridor>(Task::Unlock, Variant::Short, 3, 4).world
    );
    let r = rollout::<Corridor>(&mut Scripted, &ep, 30);
    assert!(r.success);
    assert_eq!(r.worlds.len(), r.decisions.len() + 1);
    // The domain's expert plan (what the workbench's rollout viewer plays) reaches the goal too.
    let plan = Corridor::expert_plan(Task::Unlock, &ep, &mut ()).unwrap();
    let expert = rollout::<Corridor>(&mut abil::policy::ExpertPolicy::new(plan), &ep, 30);
    assert!(expert.success && expert.decisions.len() > 2);

    // The Rerun logger takes the corridor's pictures, overlay, names and actions as they are.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("corridor.rrd");
    let rec = abil::record::to_file("abil-test", &path).unwrap();
    abil::record::rollout(&rec, &r, &[]).unwrap();
    let ds = dataset(Task::Unlock, Variant::Short);
    abil::record::demo(&rec, &ds.demos[0], None, None).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);
    let mut f = std::fs::File::open(&path).unwrap();
    let stores =
        rerun::ChunkStore::from_rrd_reader(&rerun::ChunkStoreConfig::DEFAULT, &mut f).unwrap();
    let entities: std::collections::BTreeSet<String> = stores
        .values()
        .flat_map(|s| {
            s.iter_physical_chunks()
                .map(|c| c.entity_path().to_string())
                .collect::<Vec<_>>()
        })
        .collect();
    for e in [
        "/world/grid",
        "/world/objects",
        "/world/robot",
        "/actions",
        "/summary",
    ] {
        assert!(entities.contains(e), "{e} in {entities:?}");
    }
}

#[test]
fn the_bc_baseline_trains_on_corridor_demos_and_acts_in_the_corridor() {
    use abil::learn::behaviour::{BehaviourConfig, HeadKind, fit_bc, prepare_bc};
    use abil::policy::BcPolicy;
    let kb = abil::kb::KnowledgeBase::from_source(UNLOCK_KB, "corridor.kb", &[Corridor::spec()])
        .unwrap();
    let cfg = GenConfig::<Corridor>::with_rules(Task::Unlock, Variant::Short, NoRules, 100, 11);
    let ds = generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap();
    let bcfg = BehaviourConfig {
        epochs: 40,
        lr: 2e-3,
        ..BehaviourConfig::default()
    };
    let hidden = indicatif::ProgressBar::hidden();
    // Untrained (zero epochs) against trained, on the same 60 evaluation episodes.
    let untrained = {
        let (net, actions) = fit_bc(
            prepare_bc(
                &kb,
                &ds,
                &BehaviourConfig {
                    epochs: 0,
                    ..bcfg.clone()
                },
                HeadKind::Bc,
            ),
            &BehaviourConfig {
                epochs: 0,
                ..bcfg.clone()
            },
            &hidden,
        );
        let mut p = BcPolicy::new(&kb, net, actions);
        abil::eval::evaluate::<Corridor>(&mut p, Task::Unlock, Variant::Short, 60, 1, 30)
    };
    let (net, actions) = fit_bc(prepare_bc(&kb, &ds, &bcfg, HeadKind::Bc), &bcfg, &hidden);
    let mut p = BcPolicy::new(&kb, net, actions);
    let trained = abil::eval::evaluate::<Corridor>(&mut p, Task::Unlock, Variant::Short, 60, 1, 30);
    eprintln!(
        "BC on the corridor: {}/60 trained, {}/60 untrained",
        trained.successes, untrained.successes
    );
    assert!(
        trained.successes >= 45 && trained.successes > untrained.successes,
        "BC on the corridor: {}/60 trained, {}/60 untrained",
        trained.successes,
        untrained.successes
    );
    // The DT baseline too: its window carries the previous step's scene and action.
    // (At BC's 2e-3 the transformer does not learn here: 0/60 in a trial run.)
    let dcfg = BehaviourConfig {
        dt_epochs: 40,
        lr: 1e-3,
        ..bcfg.clone()
    };
    let (net, actions) = fit_bc(prepare_bc(&kb, &ds, &dcfg, HeadKind::Dt), &dcfg, &hidden);
    let mut p = BcPolicy::new(&kb, net, actions);
    let dt = abil::eval::evaluate::<Corridor>(&mut p, Task::Unlock, Variant::Short, 60, 1, 30);
    eprintln!("DT on the corridor: {}/60", dt.successes);
    assert!(
        dt.successes >= 45,
        "DT on the corridor: {}/60",
        dt.successes
    );
}

#[test]
fn abil_learns_the_corridor_s_perception_from_abduction_and_acts_through_its_kb() {
    use abil::abduce::Abductor;
    use abil::agent::tables::TablePerception;
    use abil::learn::behaviour::{BehaviourConfig, HeadKind, fit_modules, prepare_modules};
    use abil::learn::perception::{PerceptionConfig, grounding, train};
    use abil::policy::AbilPolicy;
    let kb = abil::kb::KnowledgeBase::from_source(UNLOCK_KB, "corridor.kb", &[Corridor::spec()])
        .unwrap();
    let hidden = indicatif::ProgressBar::hidden();
    let cfg = GenConfig::<Corridor>::with_rules(Task::Unlock, Variant::Short, NoRules, 100, 11);
    let ds = generate(&cfg, &hidden).unwrap();
    // Perception from abduced labels only: the demos carry no predicate labels.
    let (_, tables, rounds) = train(&kb, &ds, &PerceptionConfig::default(), &hidden).unwrap();
    assert!(rounds.iter().all(|r| r.demos_fitted == 100), "{rounds:?}");
    let held_out = dataset(Task::Unlock, Variant::Long);
    let g = grounding(&tables, &kb, &held_out);
    eprintln!(
        "corridor grounding: {:.3} over {} readings {:?}",
        g.accuracy, g.checked, g.per_predicate
    );
    assert!(g.checked > 0 && g.accuracy >= 0.99, "{g:?}");
    // Segment with the learned perception, one module per learned operator, act through the KB,
    // on the longer corridors the demos never showed.
    let mut ab = Abductor::new(&kb).unwrap();
    let abductions: Vec<_> = ds
        .demos
        .iter()
        .map(|d| {
            let traj = DemoTrajectory::new(d);
            ab.abduce(
                &traj,
                &TablePerception {
                    tables: &tables,
                    traj: &traj,
                },
            )
            .ok()
        })
        .collect();
    assert!(
        abductions
            .iter()
            .all(|a| a.as_ref().is_some_and(|a| a.segmented))
    );
    let bcfg = BehaviourConfig {
        epochs: 40,
        lr: 2e-3,
        ..BehaviourConfig::default()
    };
    let modules = fit_modules(
        prepare_modules(&kb, &ds, &abductions, &bcfg, HeadKind::Bc).unwrap(),
        &bcfg,
        &hidden,
    );
    assert_eq!(
        modules.iter().map(|m| m.op.as_str()).collect::<Vec<_>>(),
        vec!["goto"],
        "one module for the learned operator; pickup and toggle are primitive"
    );
    let mut p = AbilPolicy::new(&kb, tables, modules);
    let r = abil::eval::evaluate::<Corridor>(&mut p, Task::Unlock, Variant::Long, 60, 1, 60);
    eprintln!("ABIL-BC on long corridors: {}/60", r.successes);
    assert!(
        r.successes >= 54,
        "ABIL-BC on long corridors: {}/60",
        r.successes
    );
}
