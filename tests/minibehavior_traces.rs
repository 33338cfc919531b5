//! The household world against the ABIL authors' own Mini-BEHAVIOR environment: 280 traces
//! recorded from their code (13 tasks × Basic/Gen × 10 seeds, and the file-cabinet task with the
//! patched expert; `tests/fixtures/minibehavior/README.md`). Each trace's `initial` is loaded, its
//! relations checked, and every action replayed: the agent, what it carries, whether the action
//! had an effect, what is in reach, `done`, and every object's position, layer, states, `inside`
//! pointer and relations must equal the recording at every step.

use abil::envs::minibehavior::level::{LevelJson, states_map};
use abil::envs::minibehavior::tasks::{self, Task};
use abil::envs::minibehavior::{Action, ObjId, World};
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};

#[derive(Deserialize)]
struct Record {
    task: String,
    variant: String,
    seed: u64,
    #[serde(deserialize_with = "initial")]
    initial: Initial,
    actions: Vec<String>,
    steps: Vec<Step>,
    success: bool,
}

struct Initial {
    level: LevelJson,
    objects: Vec<View>,
    done: bool,
}

/// A trace's `initial`: the level, and the same objects with their recorded relations.
fn initial<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Initial, D::Error> {
    use serde::de::Error;
    let v = serde_json::Value::deserialize(d)?;
    Ok(Initial {
        level: serde_json::from_value(v.clone()).map_err(D::Error::custom)?,
        objects: serde_json::from_value(v["objects"].clone()).map_err(D::Error::custom)?,
        done: v["done"].as_bool().unwrap_or(false),
    })
}

/// The seven fields a trace records per object.
#[derive(Clone, Debug, Deserialize, PartialEq)]
struct View {
    name: String,
    pos: [i16; 2],
    level: Option<usize>,
    states: BTreeMap<String, bool>,
    inside_of: Option<String>,
    on_top_of: BTreeSet<String>,
    at_same_location: BTreeSet<String>,
    next_to: BTreeSet<String>,
}

#[derive(Deserialize)]
struct Agent {
    pos: [i16; 2],
    dir: u8,
    carrying: Vec<String>,
}

#[derive(Deserialize)]
struct Step {
    t: usize,
    action: String,
    action_effective: bool,
    agent: Agent,
    changed: Vec<View>,
    in_reach: BTreeSet<String>,
    done: bool,
}

fn view(w: &World, names: &[String], id: ObjId) -> View {
    let o = &w.objects[id as usize];
    let others = || (0..w.objects.len() as ObjId).filter(move |&j| j != id);
    let set = |f: &dyn Fn(ObjId) -> bool| -> BTreeSet<String> {
        others()
            .filter(|&j| f(j))
            .map(|j| names[j as usize].clone())
            .collect()
    };
    View {
        name: names[id as usize].clone(),
        pos: o.pos,
        level: w.level(id),
        states: states_map(w, id),
        inside_of: o.inside_of.map(|c| names[c as usize].clone()),
        on_top_of: set(&|j| w.on_top(id, j)),
        at_same_location: set(&|j| w.at_same_location(id, j)),
        // The recorder leaves carried objects out on both sides.
        next_to: if o.carried() {
            BTreeSet::new()
        } else {
            set(&|j| !w.objects[j as usize].carried() && w.next_to(id, j))
        },
    }
}

/// The learners' state (one item per object, relations from positions and layers alone) agrees
/// with the world's relations (from the cells' slots).
fn same_relations(w: &World, at: &str, errs: &mut Vec<String>) {
    use abil::envs::minibehavior::MbState;
    let s = MbState::of(w);
    let n = w.objects.len();
    for a in 0..n {
        for b in 0..n {
            let (ia, ib) = (a as ObjId, b as ObjId);
            let pairs = [
                ("ontop", s.on_top(a, b), w.on_top(ia, ib)),
                ("inside", s.inside(a, b), w.inside(ia, ib)),
                (
                    "same-location",
                    s.same_location(a, b),
                    a != b && w.at_same_location(ia, ib),
                ),
                (
                    "nextto",
                    s.next_to(a, b),
                    !w.objects[a].carried() && !w.objects[b].carried() && w.next_to(ia, ib),
                ),
            ];
            for (name, got, want) in pairs {
                if got != want {
                    errs.push(format!(
                        "{at}: state {name}({a}, {b}) = {got}, world says {want}"
                    ));
                }
            }
        }
        let facing = !w.objects[a].carried() && w.objects[a].cells().any(|c| c == w.front());
        if s.facing(a) != facing {
            errs.push(format!("{at}: state facing({a}) = {}", s.facing(a)));
        }
    }
}

fn in_reach(w: &World, names: &[String]) -> BTreeSet<String> {
    (0..w.objects.len() as ObjId)
        .filter(|&i| w.in_reach(i))
        .map(|i| names[i as usize].clone())
        .collect()
}

/// Every difference between the world and the recording of one trace.
fn replay(r: &Record) -> Vec<String> {
    let tag = format!("{} {} seed {}", r.task, r.variant, r.seed);
    let mut errs = Vec::new();
    let mut w = match r.initial.level.to_world() {
        Ok(w) => w,
        Err(e) => return vec![format!("{tag}: initial: {e}")],
    };
    let Some(task) = Task::from_code_key(&r.task) else {
        return vec![format!("{tag}: unknown task key")];
    };
    let names = w.names();
    let mut expected: BTreeMap<String, View> = r
        .initial
        .objects
        .iter()
        .map(|v| (v.name.clone(), v.clone()))
        .collect();
    let compare =
        |w: &World, expected: &BTreeMap<String, View>, at: &str, errs: &mut Vec<String>| {
            for id in 0..w.objects.len() as ObjId {
                let got = view(w, &names, id);
                match expected.get(&got.name) {
                    Some(want) if *want == got => {}
                    Some(want) => errs.push(format!(
                        "{tag} {at}: {}:\n  want {want:?}\n  got  {got:?}",
                        got.name
                    )),
                    None => errs.push(format!("{tag} {at}: {} not in the trace", got.name)),
                }
            }
        };
    compare(&w, &expected, "initial", &mut errs);
    if tasks::success(task, &w) != r.initial.done {
        errs.push(format!("{tag} initial: done {} expected", r.initial.done));
    }
    let mut reached = r.initial.done;
    for (s, name) in r.steps.iter().zip(&r.actions) {
        let at = format!("t={} {}", s.t, s.action);
        assert_eq!(&s.action, name);
        let Some(a) = Action::from_name(name) else {
            errs.push(format!("{tag} {at}: unknown action"));
            break;
        };
        let out = w.step(a);
        if out.effective != s.action_effective {
            errs.push(format!(
                "{tag} {at}: effective {} expected {}",
                out.effective, s.action_effective
            ));
        }
        let carrying: Vec<String> = w
            .carrying
            .map(|c| names[c as usize].clone())
            .into_iter()
            .collect();
        if w.agent != s.agent.pos || w.dir != s.agent.dir || carrying != s.agent.carrying {
            errs.push(format!(
                "{tag} {at}: agent {:?} dir {} carrying {carrying:?}, expected {:?} dir {} carrying {:?}",
                w.agent, w.dir, s.agent.pos, s.agent.dir, s.agent.carrying
            ));
        }
        for c in &s.changed {
            expected.insert(c.name.clone(), c.clone());
        }
        compare(&w, &expected, &at, &mut errs);
        same_relations(&w, &format!("{tag} {at}"), &mut errs);
        let reach = in_reach(&w, &names);
        if reach != s.in_reach {
            errs.push(format!(
                "{tag} {at}: in reach {reach:?}, expected {:?}",
                s.in_reach
            ));
        }
        let done = tasks::success(task, &w);
        if done != s.done {
            errs.push(format!("{tag} {at}: done {done}, expected {}", s.done));
        }
        reached |= done;
        if errs.len() > 20 {
            break;
        }
    }
    if reached != r.success {
        errs.push(format!("{tag}: success {reached}, expected {}", r.success));
    }
    errs
}

fn records(file: &str) -> Vec<Record> {
    let path = format!(
        "{}/tests/fixtures/minibehavior/{file}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .enumerate()
        .map(|(i, l)| serde_json::from_str(l).unwrap_or_else(|e| panic!("{path}:{}: {e}", i + 1)))
        .collect()
}

#[test]
fn every_trace_replays_step_for_step() {
    let mut all = records("traces.jsonl");
    all.extend(records("traces-file-cabinet-patched-expert.jsonl"));
    assert_eq!(all.len(), 280);
    let (mut steps, mut failed) = (0, Vec::new());
    for r in &all {
        steps += r.steps.len();
        let errs = replay(r);
        if !errs.is_empty() {
            failed.push(errs);
        }
    }
    let shown: Vec<String> = failed
        .iter()
        .take(5)
        .flat_map(|e| e.iter().take(4).cloned())
        .collect();
    assert!(
        failed.is_empty(),
        "{} of {} traces differ ({steps} steps); first differences:\n{}",
        failed.len(),
        all.len(),
        shown.join("\n")
    );
    assert!(steps > 8_000, "{steps} steps replayed");
}

/// `front-free-k` and `front-free-in`, given atoms read from the state, tell before each of the
/// authors' `drop_k` and `drop_in` with something in hand whether their env put the object down
/// (or in): a shelf cell that already holds a book takes no other, nor a sink cell with a plant.
#[test]
fn front_free_tells_whether_the_authors_drop_puts_the_object_down() {
    use abil::envs::minibehavior::MbState;
    use abil::envs::minibehavior::state::Pred;
    let mut all = records("traces.jsonl");
    all.extend(records("traces-file-cabinet-patched-expert.jsonl"));
    let (mut checked, mut refused, mut wrong) = (0, 0, Vec::new());
    for r in &all {
        let mut w = r.initial.level.to_world().unwrap();
        for (s, name) in r.steps.iter().zip(&r.actions) {
            let a = Action::from_name(name).unwrap();
            let pred = match a {
                Action::Drop(k) => Some((Pred::FrontFree(k as i8), format!("front-free-{k}"))),
                Action::DropIn => Some((Pred::FrontFreeIn, "front-free-in".to_string())),
                _ => None,
            };
            if let (Some((pred, k)), Some(_)) = (pred, w.carrying) {
                let free = pred.holds(&MbState::of(&w), &[]);
                checked += 1;
                refused += usize::from(!s.action_effective);
                if free != s.action_effective {
                    wrong.push(format!(
                        "{} {} seed {} t={}: {k} {free}, the drop effective {}",
                        r.task, r.variant, r.seed, s.t, s.action_effective
                    ));
                }
            }
            w.step(a);
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {checked} drops:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
    assert!(checked > 300, "{checked} drops with something in hand");
    assert!(refused > 0, "no drop refused: the test shows one side only");
    eprintln!("{checked} drops checked, {refused} of them refused by the env");
}

#[test]
fn a_level_survives_json_round_trip() {
    for r in records("traces.jsonl").iter().step_by(7) {
        let w = r.initial.level.to_world().unwrap();
        let text = abil::envs::minibehavior::level::to_json(&w);
        let back = abil::envs::minibehavior::level::from_json(&text).unwrap();
        assert_eq!(w, back, "{} {} seed {}", r.task, r.variant, r.seed);
    }
}

/// Each object's cell as kind names slot by slot (`[f0, o0, f1, o1, f2, o2]`, furniture named
/// by kind), its `inside` pointer and its states: what a generator must reproduce.
fn signature(w: &World, others: bool) -> Vec<String> {
    use abil::envs::minibehavior::Slot;
    let names = w.names();
    let kind = |s: Slot| match s {
        Slot::Empty => "-".to_string(),
        Slot::Wall => "wall".to_string(),
        Slot::Door => "door".to_string(),
        Slot::Obj(id) => {
            let o = &w.objects[id as usize];
            if o.is_furniture() {
                o.kind.name().to_string()
            } else {
                "obj".to_string()
            }
        }
    };
    (0..w.objects.len() as ObjId)
        .map(|id| {
            let o = &w.objects[id as usize];
            let obj = |s: Slot| match s {
                Slot::Obj(j) if j == id => "self".to_string(),
                Slot::Obj(_) if !others => "-".to_string(),
                s => kind(s),
            };
            let cell: Vec<String> = w
                .cell(o.pos)
                .iter()
                .flat_map(|l| [kind(l.furniture), obj(l.object)])
                .collect();
            let cell = if o.is_furniture() {
                String::new()
            } else {
                cell.join(",")
            };
            format!(
                "{} {} level {:?} in [{cell}] inside {:?} {:?}",
                names[id as usize],
                o.colour.name(),
                w.level(id),
                o.inside_of.map(|c| w.objects[c as usize].kind.name()),
                states_map(w, id)
            )
        })
        .collect()
}

#[test]
fn generated_layouts_have_the_authors_structure() {
    use abil::envs::minibehavior::generate::generate;
    use abil::envs::minibehavior::tasks::Variant;
    use rand::SeedableRng;
    let mut seen = BTreeMap::<(String, String), BTreeSet<Vec<String>>>::new();
    let mut masked = BTreeMap::<(String, String), BTreeSet<Vec<String>>>::new();
    for r in records("traces.jsonl") {
        let w = r.initial.level.to_world().unwrap();
        let key = (r.task.clone(), r.variant.clone());
        seen.entry(key.clone())
            .or_default()
            .insert(signature(&w, true));
        masked.entry(key).or_default().insert(signature(&w, false));
    }
    let (mut lines, mut rare) = (0, 0);
    for ((key, variant), sigs) in &seen {
        let msigs = &masked[&(key.clone(), variant.clone())];
        let task = Task::from_code_key(key).unwrap();
        let v = if variant == "Gen" {
            Variant::Gen
        } else {
            Variant::Basic
        };
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let w = generate(task, v, &mut rng).unwrap();
            // Furniture may stand anywhere, so compare object by object with some trace's: the
            // object's own place always, its neighbours in the cell nearly always (ten traces
            // per variant do not show every stacking, e.g. the Gen rag under the gym shoe).
            for (i, (line, mline)) in signature(&w, true)
                .iter()
                .zip(signature(&w, false))
                .enumerate()
            {
                assert!(
                    msigs.iter().any(|s| s.get(i) == Some(&mline)),
                    "{key} {variant} seed {seed}: {mline}\n  traces have: {:?}",
                    msigs.iter().map(|s| s.get(i)).collect::<BTreeSet<_>>()
                );
                lines += 1;
                rare += usize::from(!sigs.iter().any(|s| s.get(i) == Some(line)));
            }
            assert_eq!(w.objects.len(), sigs.iter().next().unwrap().len());
            assert!(
                w.is_empty(w.front()) && w.is_empty(w.agent),
                "{key} seed {seed}"
            );
            // Furniture inside its room, never on a wall.
            for o in &w.objects {
                for p in o.cells().filter(|_| !o.carried()) {
                    assert!(p[0] > 0 && p[1] > 0 && p[0] < w.width - 1 && p[1] < w.height - 1);
                }
            }
        }
    }
    assert!(
        rare * 50 < lines,
        "{rare} of {lines} objects stacked unlike any trace"
    );
}

/// Our expert on the authors' own layouts (the traces' `initial`): it solves every one of them
/// whose targets can be reached, including those the authors' depth-limited expert gave up on,
/// and where both solve, its demos are not longer on average. Prints the comparison per task
/// (`cargo test --test minibehavior_traces -- --nocapture experts`).
#[test]
fn our_experts_on_the_authors_layouts() {
    use abil::envs::minibehavior::expert::Planner;
    let mut planner = Planner::new();
    let mut by_task =
        BTreeMap::<(String, String), (usize, usize, usize, usize, usize, usize)>::new();
    for r in records("traces.jsonl") {
        let task = Task::from_code_key(&r.task).unwrap();
        let w = r.initial.level.to_world().unwrap();
        let e = by_task
            .entry((r.task.clone(), r.variant.clone()))
            .or_default();
        e.0 += 1;
        let ours = planner.plan(task, &w).map(|p| {
            // Up to the first step where the goal holds, as a demo is cut.
            let mut w = w.clone();
            let mut n = 0;
            for a in p.actions {
                w.step(a);
                n += 1;
                if tasks::success(task, &w) {
                    break;
                }
            }
            n
        });
        if ours.is_some() {
            e.1 += 1;
        }
        if r.success {
            e.2 += 1;
            let n = ours.unwrap_or_else(|| {
                panic!(
                    "{} {} seed {}: the authors' expert solves it, ours does not",
                    r.task, r.variant, r.seed
                )
            });
            e.3 += n;
            e.4 += r.steps.len();
            e.5 += 1;
        }
    }
    println!(
        "| task | variant | layouts | ours solves | theirs solves | mean len ours / theirs (both solve) |"
    );
    println!("|---|---|---:|---:|---:|---:|");
    let (mut ours_total, mut theirs_total) = (0, 0);
    for ((task, variant), (n, ours, theirs, lo, lt, both)) in &by_task {
        let mean = |x: usize| {
            if *both > 0 {
                format!("{:.1}", x as f64 / *both as f64)
            } else {
                "–".into()
            }
        };
        println!(
            "| {task} | {variant} | {n} | {ours} | {theirs} | {} / {} |",
            mean(*lo),
            mean(*lt)
        );
        ours_total += lo;
        theirs_total += lt;
    }
    assert!(
        ours_total <= theirs_total,
        "ours {ours_total} steps, theirs {theirs_total}"
    );
}
