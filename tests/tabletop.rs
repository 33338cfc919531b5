//! The tabletop on rapier2d: the oracle solves every task in about the paper's number of steps;
//! datasets are a pure function of their config (any thread count) and survive save and load; with
//! the env's truth as perception abduction segments every demo as the oracle did it and every
//! pseudo-label is right, and with a noisy one the labels beat the perception.

use abil::abduce::Synthetic;
use abil::abduce::run::{all, summarise};
use abil::demos::{Dataset, GenConfig, generate};
use abil::domain::Domain;
use abil::envs::tabletop::{Rules, Tabletop, Task, Variant, tasks};
use std::path::Path;

fn kb(task: Task) -> abil::kb::KnowledgeBase {
    abil::catalogue::load_kb(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("kbs/tabletop/{}.kb", task.name())),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", task.name()))
}

fn demos(task: Task, variant: Variant, n: usize) -> Dataset<Tabletop> {
    let cfg = GenConfig::<Tabletop> {
        task,
        variant,
        rules: Rules::Planar,
        count: n,
        seed: 11,
        fail_prob: 0.0,
    };
    generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap()
}

#[test]
fn the_oracle_reaches_reward_one_in_about_the_papers_number_of_steps() {
    // The paper's average lengths: packing 1, red in green 2, blocks in bowls 2, piles 7, kits 5.
    // Blocks in bowls draws 1..=n_bowls blocks for 1..=3 bowls as CLIPort does, 1.5 on average.
    let expect = |t: Task| match t {
        Task::Packing5Shapes | Task::Packing20Shapes => (1.0, 1.0),
        Task::PlaceRedInGreen => (1.8, 2.2),
        Task::BlocksInBowls => (1.3, 1.7),
        Task::SeparatingPiles => (6.0, 8.5),
        Task::AssemblingKits => (5.0, 5.0),
    };
    for task in Task::ALL {
        for &v in task.variants() {
            let ds = demos(task, v, 100);
            let s = ds.summary();
            assert_eq!(s.success_rate(), 1.0, "{task:?} {v:?}");
            let (lo, hi) = expect(task);
            assert!(
                s.mean_len >= lo && s.mean_len <= hi,
                "{task:?} {v:?}: mean length {} not in [{lo}, {hi}]",
                s.mean_len
            );
            for d in &ds.demos {
                // Every demo stops at the first step where the reward passes 0.99, within the cap.
                let mut w = d.initial.clone();
                assert!(d.actions.len() <= task.max_steps(&d.mission));
                for &a in &d.actions {
                    assert!(!tasks::success(&d.mission, &w));
                    w.step(a);
                }
                assert!(tasks::reward(&d.mission.goal, &w) > 0.99);
            }
        }
    }
}

#[test]
fn datasets_are_deterministic_across_thread_counts_and_survive_save_and_load() {
    let a = demos(Task::SeparatingPiles, Variant::Basic, 12);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| demos(Task::SeparatingPiles, Variant::Basic, 12));
    assert_eq!(a, one);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("piles.abd");
    a.save(&path).unwrap();
    let back = Dataset::<Tabletop>::load(&path).unwrap();
    assert_eq!(back, a);
    // A tabletop file is not a household one, and a damaged one names the file.
    assert!(Dataset::<abil::envs::minibehavior::MiniBehavior>::load(&path).is_err());
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 40);
    std::fs::write(&path, &bytes).unwrap();
    let e = Dataset::<Tabletop>::load(&path).unwrap_err().to_string();
    assert!(e.contains("piles.abd"), "{e}");
}

#[test]
fn oracle_abduction_is_exact_on_every_task() {
    for task in Task::ALL {
        for &variant in task.variants() {
            let kb = kb(task);
            let ds = demos(task, variant, 40);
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
fn abduction_follows_both_rebound_variables_from_pair_to_pair() {
    // The loop KBs rebind the item and its container together: at every step the bound container
    // is where the oracle puts the bound item, and each new pair starts where the last one ended.
    use abil::demos::DemoTrajectory;
    use abil::domain::Trajectory;
    for task in [
        Task::PlaceRedInGreen,
        Task::BlocksInBowls,
        Task::AssemblingKits,
    ] {
        let kb = kb(task);
        let ds = demos(task, Variant::Basic, 30);
        let results = all(
            &kb,
            &ds,
            Synthetic::Oracle,
            &indicatif::ProgressBar::hidden(),
        )
        .unwrap();
        let inside = Tabletop::spec().predicate("in").unwrap().0 as u16;
        let mut rebound_both = 0;
        for r in &results {
            let a = r.outcome.as_ref().unwrap();
            let demo = &ds.demos[r.index];
            let traj = DemoTrajectory::new(demo);
            let pairs: Vec<Vec<usize>> = (0..demo.actions.len()).map(|t| a.binding_at(t)).collect();
            for (t, b) in pairs.iter().enumerate() {
                assert!(
                    traj.truth(t + 1, inside, &[b[0], b[1]]),
                    "{} demo {} step {t}: item {} is not in container {} after it",
                    task.name(),
                    r.index,
                    b[0],
                    b[1]
                );
            }
            for w in pairs.windows(2) {
                assert!(
                    w[0][0] != w[1][0] && w[0][1] != w[1][1],
                    "{}: {pairs:?}",
                    task.name()
                );
                rebound_both += 1;
            }
            assert!(a.rebinds.iter().all(|x| x.var < 2));
        }
        assert!(
            rebound_both > 0,
            "{}: no demo placed two items",
            task.name()
        );
    }
}

#[test]
fn noisy_abduction_beats_its_perception() {
    for task in Task::ALL {
        let kb = kb(task);
        let ds = demos(task, Variant::Basic, 30);
        let results = all(
            &kb,
            &ds,
            Synthetic::Noisy(0.2),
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
fn every_scene_has_the_specs_shape_with_a_crop_per_object() {
    let spec = Tabletop::spec();
    for task in Task::ALL {
        let ds = demos(task, Variant::Basic, 2);
        let s = Tabletop::scene(&Tabletop::observe(&ds.demos[0].initial));
        spec.scene.validate(&s).unwrap();
        assert!(
            s.objects
                .iter()
                .all(|o| o.crop.as_ref().is_some_and(|c| c.width == 24))
        );
    }
    // A decoy moves an item that is not the goal's and fails.
    let cfg = GenConfig::<Tabletop> {
        task: Task::PlaceRedInGreen,
        variant: Variant::Basic,
        rules: Rules::Planar,
        count: 20,
        seed: 3,
        fail_prob: 1.0,
    };
    let ds = generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap();
    assert!(ds.demos.iter().all(|d| !d.success && d.actions.len() == 1));
}

#[test]
fn an_evaluation_episode_stops_at_its_missions_own_step_cap() {
    use abil::envs::tabletop::Action;
    use abil::policy::ExpertPolicy;
    for i in 0..5 {
        let ep = abil::eval::episode::<Tabletop>(Task::BlocksInBowls, Variant::Basic, 0, i);
        // Picks on bare table do nothing: the episode runs to the cap, blocks + 1, not the 100 asked.
        let junk = Action::PickPlace {
            pick: [0.251, -0.499],
            place: [0.5, 0.0],
            yaw: 0.0,
        };
        let r = abil::eval::rollout(&mut ExpertPolicy::<Tabletop>::new(vec![junk; 50]), &ep, 100);
        assert!(!r.success);
        assert_eq!(r.decisions.len(), ep.mission.goal.items.len() + 1);
        // The oracle's own plan succeeds within it.
        let plan = Tabletop::expert_plan(Task::BlocksInBowls, &ep, &mut ()).unwrap();
        let r = abil::eval::rollout(&mut ExpertPolicy::<Tabletop>::new(plan), &ep, 100);
        assert!(r.success);
    }
}

#[test]
fn a_cnn_on_the_crops_learns_red_and_green_from_abduced_labels_alone() {
    let kb = kb(Task::PlaceRedInGreen);
    let ds = demos(Task::PlaceRedInGreen, Variant::Basic, 150);
    let held = generate(
        &GenConfig::<Tabletop> {
            task: Task::PlaceRedInGreen,
            variant: Variant::Basic,
            rules: Rules::Planar,
            count: 40,
            seed: 99,
            fail_prob: 0.0,
        },
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let (p, rounds) = abil::learn::crops::train(
        &kb,
        &ds,
        &Default::default(),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap()
    .expect("the tabletop's objects have crops");
    assert!(rounds.iter().all(|r| r.demos_fitted == 150 && r.labels > 0));
    let g = abil::learn::crops::grounding(&p, &kb, &held);
    let acc = |name: &str| {
        g.per_predicate
            .iter()
            .find(|(p, _)| p == name)
            .map(|(_, a)| *a)
            .unwrap()
    };
    // No label was read from the demos: the KB's abduction alone named the red blocks and the
    // green bowls, well above reading every object as neither.
    let spec = Tabletop::spec();
    for name in ["is-red", "is-green"] {
        let (pred, _) = spec.predicate(name).unwrap();
        let (mut negatives, mut n) = (0usize, 0usize);
        for d in &held.demos {
            let traj = abil::demos::DemoTrajectory::new(d);
            for t in 0..traj.states.len() {
                for id in 0..d.initial.objects.len() {
                    negatives +=
                        !abil::domain::Trajectory::truth(&traj, t, pred as u16, &[id]) as usize;
                    n += 1;
                }
            }
        }
        let all_false = negatives as f64 / n as f64;
        assert!(
            acc(name) >= 0.9 && acc(name) > all_false + 0.05,
            "{name}: {} against {all_false:.3} for none: {:?}",
            acc(name),
            g.per_predicate
        );
    }
    // A household dataset has no crops: no crop perception.
    let mb = abil::demos::generate(
        &GenConfig::<abil::envs::minibehavior::MiniBehavior> {
            task: abil::envs::minibehavior::Task::InstallingAPrinter,
            variant: abil::envs::minibehavior::Variant::Basic,
            rules: abil::envs::minibehavior::Rules::Abil,
            count: 2,
            seed: 0,
            fail_prob: 0.0,
        },
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let mb_kb = abil::catalogue::bundled("kbs/minibehavior/installing-a-printer.kb").unwrap();
    assert!(
        abil::learn::crops::train(
            &mb_kb,
            &mb,
            &Default::default(),
            &indicatif::ProgressBar::hidden()
        )
        .unwrap()
        .is_none()
    );
}

mod common;

#[test]
fn abil_regresses_pick_and_place_poses_and_packs_the_shape_the_mission_names() {
    // The quick protocol (40 epochs) on 1000 demos, 20 episodes per variant, the code perception
    // from abduced labels. A random pick of the five pieces scores 0.2 at best.
    let dir = tempfile::tempdir().unwrap();
    let doc = common::table(
        &[
            "tabletop",
            "--quick",
            "--tasks",
            "packing-5shapes",
            "--demos",
            "1000",
            "--episodes",
            "20",
        ],
        dir.path(),
    );
    let grounding = doc["runs"][0]["reports"][0]["grounding"][0]
        .as_f64()
        .unwrap();
    assert!(grounding >= 0.95, "grounding accuracy {grounding}");
    let abil = common::cell(&doc, "basic", "ABIL-BC");
    assert!(
        abil >= 0.55,
        "ABIL-BC reward {abil} on packing-5shapes basic"
    );
    let abil_dt = common::cell(&doc, "basic", "ABIL-DT");
    assert!(
        abil_dt >= 0.45,
        "ABIL-DT reward {abil_dt} on packing-5shapes basic"
    );
    let bc = common::cell(&doc, "basic", "BC");
    assert!(abil > bc, "ABIL-BC {abil} vs BC {bc}");
}

#[test]
fn abil_reading_crops_places_red_in_green_and_its_checkpoint_replays_the_report() {
    // `--perception crops`: a CNN on each object's crop, trained by abduction alone, answers the
    // colours for abduction and acting. The quick protocol on 500 demos, 20 episodes (measured:
    // ABIL-BC 1.000, BC 0.283; on 150 demos ABIL-BC has 0.575).
    let dir = tempfile::tempdir().unwrap();
    let doc = common::table(
        &[
            "tabletop",
            "--quick",
            "--tasks",
            "place-red-in-green",
            "--demos",
            "500",
            "--episodes",
            "20",
            "--methods",
            "bc,abil-bc",
            "--perception",
            "crops",
            "--checkpoints",
        ],
        dir.path(),
    );
    let grounding = doc["runs"][0]["reports"][0]["grounding"][0]
        .as_f64()
        .unwrap();
    assert!(grounding >= 0.9, "grounding accuracy {grounding}");
    let abil = common::cell(&doc, "basic", "ABIL-BC");
    let bc = common::cell(&doc, "basic", "BC");
    assert!(abil >= 0.8, "ABIL-BC reward {abil}");
    assert!(abil > bc, "ABIL-BC {abil} vs BC {bc}");

    // The checkpoint keeps the crop net: loaded with the task's KB, it replays the episodes.
    let kb = kb(Task::PlaceRedInGreen);
    let ckpt = dir.path().join("checkpoints/place-red-in-green-seed0");
    assert!(ckpt.join("crops.bpk").exists());
    let trained = abil::agent::checkpoint::load(&ckpt, &kb).unwrap();
    assert!(trained.tables.crops.is_some());
    // As the run had it act: on a belief with the errors it estimated (the protocol's default),
    // recorded in the checkpoint, and the manifest's `[acting]`.
    assert!(trained.belief.is_some(), "the run acted on a belief");
    let mut policy =
        abil::policy::from_checkpoint(&trained, abil::policy::Method::AbilBc, &kb).unwrap();
    let avoid = abil::catalogue::manifest("tabletop")
        .unwrap()
        .acting
        .avoid_repeats;
    policy.avoid_repeats(avoid);
    let r = abil::eval::evaluate::<Tabletop>(
        policy.as_mut(),
        Task::PlaceRedInGreen,
        Variant::Basic,
        20,
        1,
        100,
    );
    assert!(
        (r.mean_score() - abil).abs() < 1e-9,
        "replayed {} against the report's {abil}",
        r.mean_score()
    );
}
