//! Abduction on expert demos: exact with an oracle perception, correcting a noisy one, and honest
//! about demos the KB cannot explain.

use abil::BabyAiTrajectory;
use abil::abduce::run::{self, summarise};
use abil::abduce::{Abductor, Synthetic, SyntheticPerception};
use abil::babyai::{Task, Variant};
use abil::demos::{Dataset, GenConfig, generate};
use abil::kb::KnowledgeBase;
use std::path::Path;

fn kb(name: &str) -> KnowledgeBase {
    abil::catalogue::load_kb(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("kbs/babyai/{name}.kb")),
    )
    .unwrap()
}

fn demos(task: Task, variant: Variant, n: usize, fail: f64) -> Dataset<abil::babyai::BabyAi> {
    let mut cfg = GenConfig::new(task, variant, n, 21);
    cfg.fail_prob = fail;
    generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap()
}

const CASES: [(Task, Variant, &str); 12] = [
    (Task::GotoSingle, Variant::Basic, "gotosingle"),
    (Task::Goto, Variant::Basic, "goto"),
    (Task::Goto, Variant::Gen, "goto"),
    (Task::Pickup, Variant::Basic, "pickup"),
    (Task::Pickup, Variant::Gen, "pickup"),
    (Task::Open, Variant::Basic, "open"),
    (Task::Open, Variant::Gen, "open"),
    (Task::Put, Variant::Basic, "put"),
    (Task::Put, Variant::Gen, "put"),
    (Task::Unlock, Variant::Basic, "unlock"),
    (Task::Unlock, Variant::Gen, "unlock"),
    (Task::Zeroshot, Variant::Basic, "zeroshot-unlock"),
];

#[test]
fn with_oracle_perception_abduction_reproduces_segmentation_and_labels_exactly() {
    for (task, variant, name) in CASES {
        let ds = demos(task, variant, 1000, 0.0);
        let results = run::all(
            &kb(name),
            &ds,
            Synthetic::Oracle,
            &indicatif::ProgressBar::hidden(),
        )
        .unwrap();
        let s = summarise(&results);
        assert_eq!(s.misfits, 0, "{task:?} {variant:?}");
        assert_eq!(s.segmentation_accuracy, 1.0, "{task:?} {variant:?}");
        assert_eq!(s.label_accuracy, 1.0, "{task:?} {variant:?}");
        assert!(s.labels > 10_000, "{task:?}: only {} labels", s.labels);
        assert_eq!(s.cost_max, 0.0);
    }
}

#[test]
fn with_noisy_perception_pseudo_labels_beat_the_perception_on_every_task() {
    for (task, variant, name) in CASES {
        let ds = demos(task, variant, 300, 0.0);
        let results = run::all(
            &kb(name),
            &ds,
            Synthetic::Noisy(0.3),
            &indicatif::ProgressBar::hidden(),
        )
        .unwrap();
        let s = summarise(&results);
        assert!(
            (s.perception_accuracy - 0.7).abs() < 0.02,
            "{task:?}: perception {}",
            s.perception_accuracy
        );
        assert!(
            s.label_accuracy > s.perception_accuracy + 0.15,
            "{task:?} {variant:?}: labels {} vs perception {}",
            s.label_accuracy,
            s.perception_accuracy
        );
        assert_eq!(s.misfits, 0);
    }
}

#[test]
fn segment_boundaries_sit_on_the_primitive_actions() {
    let ds = demos(Task::Unlock, Variant::Gen, 100, 0.0);
    let kb = kb("unlock");
    let mut ab = Abductor::new(&kb).unwrap();
    for d in &ds.demos {
        let traj = BabyAiTrajectory::new(d);
        let a = ab
            .abduce(
                &traj,
                &SyntheticPerception {
                    kind: Synthetic::Noisy(0.3),
                    traj: &traj,
                    seed: d.seed,
                },
            )
            .unwrap();
        let names: Vec<String> = a.ops.iter().map(|&e| kb.edges[e].label()).collect();
        for (t, act) in d.actions.iter().enumerate() {
            let expected = match act.name() {
                "pickup" => "pickup(k)",
                "toggle" => "toggle(d)",
                _ => {
                    if d.actions[..t].iter().any(|a| a.name() == "pickup") {
                        "goto(d)"
                    } else {
                        "goto(k)"
                    }
                }
            };
            assert_eq!(names[t], expected, "step {t} of {:?}", d.actions);
        }
        assert_eq!(*a.nodes.last().unwrap(), kb.node_index("goal").unwrap());
        assert_eq!(a.goal.iter().filter(|g| **g).count(), 1);
        assert!(*a.goal.last().unwrap());
    }
}

#[test]
fn a_demo_the_kb_cannot_explain_is_a_misfit_with_a_reason() {
    // Pickup demos against the Open KB: there is no pickup edge.
    let ds = demos(Task::Pickup, Variant::Basic, 50, 0.0);
    let results = run::all(
        &kb("open"),
        &ds,
        Synthetic::Oracle,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let s = summarise(&results);
    assert_eq!(s.misfits, 50);
    let why = results[0].outcome.as_ref().unwrap_err().to_string();
    assert!(
        why.contains("no path through the KB explains the demo") && why.contains("step"),
        "{why}"
    );
}

#[test]
fn a_failed_demo_gets_all_false_goal_labels_and_stops_short_of_the_goal() {
    let ds = demos(Task::Pickup, Variant::Basic, 200, 1.0);
    let kb = kb("pickup");
    let mut ab = Abductor::new(&kb).unwrap();
    let goal = kb.node_index("goal").unwrap();
    let mut failed = 0;
    for d in ds.demos.iter().filter(|d| !d.success) {
        failed += 1;
        let traj = BabyAiTrajectory::new(d);
        let a = ab
            .abduce(
                &traj,
                &SyntheticPerception {
                    kind: Synthetic::Oracle,
                    traj: &traj,
                    seed: 0,
                },
            )
            .unwrap();
        assert!(a.goal.iter().all(|g| !g));
        assert_eq!(a.goal.len(), d.len() + 1);
        if a.segmented {
            assert_ne!(*a.nodes.last().unwrap(), goal);
        } else {
            // Picking up the wrong object follows no path short of the goal: goal labels only.
            assert!(a.labels.is_empty() && a.ops.is_empty());
        }
    }
    assert!(failed > 150, "{failed} failed demos");
}

#[test]
fn abduction_is_deterministic() {
    let ds = demos(Task::Put, Variant::Gen, 50, 0.0);
    let kb = kb("put");
    let a = run::all(
        &kb,
        &ds,
        Synthetic::Noisy(0.3),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let b = run::all(
        &kb,
        &ds,
        Synthetic::Noisy(0.3),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.outcome, y.outcome);
    }
}
