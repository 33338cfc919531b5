//! Abduction on the household experts' demos: with the env's truth as perception every demo is
//! segmented as the expert did it and every pseudo-label is right; with a noisy perception the
//! labels are more often right than the perception.

use abil::abduce::Synthetic;
use abil::abduce::run::{all, summarise};
use abil::demos::{Dataset, GenConfig, generate};
use abil::envs::minibehavior::{MiniBehavior, Rules, Task, Variant};
use std::path::Path;

fn kb(task: Task) -> abil::kb::KnowledgeBase {
    abil::catalogue::load_kb(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("kbs/minibehavior/{}.kb", task.name())),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", task.name()))
}

fn demos(task: Task, variant: Variant, n: usize) -> Dataset<MiniBehavior> {
    let cfg = GenConfig {
        task,
        variant,
        rules: Rules::Abil,
        count: n,
        seed: 5,
        fail_prob: 0.0,
    };
    generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap()
}

const TASKS: [Task; 13] = Task::PAPER;

#[test]
fn oracle_abduction_is_exact_on_every_task() {
    for task in TASKS {
        for variant in [Variant::Basic, Variant::Gen] {
            let kb = kb(task);
            let ds = demos(task, variant, 60);
            let results = all(
                &kb,
                &ds,
                Synthetic::Oracle,
                &indicatif::ProgressBar::hidden(),
            )
            .unwrap();
            for r in &results {
                if let Err(e) = &r.outcome {
                    panic!("{} {variant:?} demo {}: {e}", task.name(), r.index);
                }
            }
            let s = summarise(&results);
            assert_eq!(s.misfits, 0, "{}", task.name());
            assert_eq!(
                s.segmentation_accuracy,
                1.0,
                "{} {variant:?}: {s:?}",
                task.name()
            );
            assert_eq!(s.label_accuracy, 1.0, "{} {variant:?}: {s:?}", task.name());
            assert!(s.graded_steps > 0 && s.labels > 0);
        }
    }
}

#[test]
fn noisy_abduction_beats_its_perception() {
    for task in TASKS {
        let kb = kb(task);
        let ds = demos(task, Variant::Basic, 40);
        let results = all(
            &kb,
            &ds,
            Synthetic::Noisy(0.3),
            &indicatif::ProgressBar::hidden(),
        )
        .unwrap();
        let s = summarise(&results);
        assert!(
            s.label_accuracy > s.perception_accuracy,
            "{}: labels {:.3} vs perception {:.3}",
            task.name(),
            s.label_accuracy,
            s.perception_accuracy
        );
    }
}

#[test]
fn datasets_are_deterministic_and_survive_save_and_load() {
    let a = demos(Task::SortingBooks, Variant::Gen, 30);
    let b = demos(Task::SortingBooks, Variant::Gen, 30);
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("books.abd");
    a.save(&path).unwrap();
    let back = Dataset::<MiniBehavior>::load(&path).unwrap();
    assert_eq!(back, a);
    // A household file is not a BabyAI one.
    assert!(Dataset::<abil::babyai::BabyAi>::load(&path).is_err());
    // Every demo succeeds, and ends at the first step where the goal holds.
    for d in &a.demos {
        assert!(d.success);
        let mut w = d.initial.clone();
        for (t, &act) in d.actions.iter().enumerate() {
            assert!(
                !abil::envs::minibehavior::tasks::success(Task::SortingBooks, &w),
                "t={t}"
            );
            w.step(act);
        }
        assert!(abil::envs::minibehavior::tasks::success(
            Task::SortingBooks,
            &w
        ));
    }
}

#[test]
fn a_long_household_demo_records_to_rerun_with_its_inspection() {
    let ds = demos(Task::OrganizingFileCabinet, Variant::Basic, 2);
    let kb = kb(Task::OrganizingFileCabinet);
    let demo = &ds.demos[0];
    let traj = abil::demos::DemoTrajectory::new(demo);
    let perc = abil::abduce::SyntheticPerception {
        kind: Synthetic::Oracle,
        traj: &traj,
        seed: demo.seed,
    };
    let mut ab = abil::abduce::Abductor::new(&kb).unwrap();
    let ins = abil::abduce::inspect::inspect(&mut ab, &traj, &perc);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fc.rrd");
    let rec = abil::record::to_file("abil-test", &path).unwrap();
    abil::record::demo(&rec, demo, Some(&kb), Some(&ins)).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(
        demo.actions.len() > 40 && size > 10_000,
        "{} steps, {size} bytes",
        demo.actions.len()
    );
}

#[test]
fn a_household_perception_learns_from_abduced_labels_alone() {
    use abil::learn::perception::{PerceptionConfig, grounding, train};
    // Installing a printer: the demos carry no predicate labels; the perception is trained from
    // abduction's and graded on Gen layouts with the unseen basket.
    let task = Task::InstallingAPrinter;
    let kb = kb(task);
    let ds = demos(task, Variant::Basic, 100);
    let hidden = indicatif::ProgressBar::hidden();
    let (_, tables, rounds) = train(&kb, &ds, &PerceptionConfig::default(), &hidden).unwrap();
    assert!(rounds.iter().all(|r| r.demos_fitted == 100), "{rounds:?}");
    let held_out = demos(task, Variant::Gen, 40);
    let g = grounding(&tables, &kb, &held_out);
    assert!(g.checked > 1000 && g.accuracy >= 0.99, "{g:?}");
}

#[test]
fn unique_and_closed_constraints_label_the_other_objects_false() {
    // Without them nothing says the table is no shelf, or the shelf no carton.
    for (task, pred, constraint) in [
        (
            Task::SortingBooks,
            "is-shelf",
            "constraint unique(is-shelf)",
        ),
        (
            Task::MovingBoxesToStorage,
            "is-carton",
            "constraint closed(is-carton)",
        ),
    ] {
        let with = kb(task);
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("kbs/minibehavior/{}.kb", task.name())),
        )
        .unwrap();
        assert!(text.contains(constraint), "{}", task.name());
        let without =
            abil::catalogue::parse_kb(&text.replace(constraint, ""), "without.kb").unwrap();
        let ds = demos(task, Variant::Basic, 5);
        let negatives = |kb: &abil::kb::KnowledgeBase| -> usize {
            let p = kb.spec.predicate(pred).unwrap().0 as u16;
            all(
                kb,
                &ds,
                Synthetic::Oracle,
                &indicatif::ProgressBar::hidden(),
            )
            .unwrap()
            .iter()
            .map(|r| {
                r.outcome
                    .as_ref()
                    .unwrap()
                    .labels
                    .iter()
                    .filter(|l| l.pred == p && !l.value && l.weight > 0.0)
                    .count()
            })
            .sum()
        };
        let (n_with, n_without) = (negatives(&with), negatives(&without));
        assert!(
            n_with > n_without,
            "{}: {n_with} negative `{pred}` labels with the constraint, {n_without} without",
            task.name()
        );
    }
}

/// With nothing perceived (0.5 everywhere), what the KB forces wins over what abduction only
/// chose: the witness of "some tool or shoe is not yet in the sink" may be any object, but a shoe
/// set on a tool is a shoe (and so, by `at-most-one`, no tool), and the soap that never moves is
/// neither (the last step's "every tool and shoe is in"). Every such label stands (weight 1);
/// before, the chosen witnesses' labels contradicted the forced ones and both were dropped.
#[test]
fn labels_the_kb_forces_override_the_witnesses_abduction_chose() {
    let kb = kb(Task::CleaningShoes);
    let ds = demos(Task::CleaningShoes, Variant::Basic, 5);
    let pred = |name: &str| kb.spec.predicate(name).unwrap().0 as u16;
    let (shoe, tool) = (pred("is-shoe"), pred("is-tool"));
    let results = all(
        &kb,
        &ds,
        Synthetic::Uniform,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let mut checked = 0;
    for (r, demo) in results.iter().zip(&ds.demos) {
        let traj = abil::demos::DemoTrajectory::new(demo);
        let kind = |l: &abil::abduce::PseudoLabel| {
            let slot = traj.slot_of(l.t as usize, l.args[0] as usize).unwrap();
            let parts = &traj.scenes[l.t as usize].objects[slot].parts;
            *abil::envs::minibehavior::Kind::ALL
                .iter()
                .find(|k| k.info().index as u16 == parts[0])
                .unwrap()
        };
        for l in &r.outcome.as_ref().unwrap().labels {
            if l.pred != shoe && l.pred != tool {
                continue;
            }
            let k = kind(l);
            let truth = match k {
                abil::envs::minibehavior::Kind::Shoe => l.pred == shoe,
                abil::envs::minibehavior::Kind::Towel | abil::envs::minibehavior::Kind::Rag => {
                    l.pred == tool
                }
                _ => false,
            };
            assert_eq!(
                l.weight, 1.0,
                "{k:?}: {} left unlabelled",
                kb.spec.predicates[l.pred as usize].name
            );
            assert_eq!(
                l.value, truth,
                "{k:?}: {}",
                kb.spec.predicates[l.pred as usize].name
            );
            checked += 1;
        }
    }
    assert!(checked > 0);
}
