//! The perception alone: trained on demos without labels, it grounds what the demos show and reads
//! an object part they never show as unknown.

use abil::babyai::state::ObjectState;
use abil::babyai::{ObjType, Task, Variant};
use abil::demos::{GenConfig, generate};
use abil::learn::perception::{PerceptionConfig, train};
use std::path::Path;

#[test]
fn a_type_the_demos_never_show_satisfies_no_learned_type_predicate() {
    let kb =
        abil::catalogue::load_kb(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/put.kb"))
            .unwrap();
    // Put's training scenes hold a ball and a box, never a key; its generalisation scenes add one.
    let ds = generate(
        &GenConfig::new(Task::Put, Variant::Basic, 150, 3),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    assert!(ds.demos.iter().all(|d| {
        abil::BabyAiTrajectory::new(d)
            .states
            .iter()
            .all(|s| s.objects.iter().all(|o| o.kind() != Some(ObjType::Key)))
    }));
    let (_, tables, _) = train(
        &kb,
        &ds,
        &PerceptionConfig::default(),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let domain = abil::babyai::state::domain_spec();
    let pred = |name: &str| domain.predicate(name).unwrap().0 as u16;
    let mut keys = 0;
    for i in 0..20 {
        let ep = abil::eval::episode::<abil::babyai::BabyAi>(Task::Put, Variant::Gen, 5, i);
        let s = ObjectState::of(&ep.world);
        let scene = <abil::babyai::BabyAi as abil::domain::Domain>::scene(&s);
        for (slot, o) in s.objects.iter().enumerate() {
            let p =
                |name: &str| tables.prob::<abil::babyai::BabyAi>(&s, &scene, pred(name), &[slot]);
            match o.kind() {
                Some(ObjType::Key) => {
                    keys += 1;
                    for t in ["is-ball", "is-box", "is-key", "is-door", "is-wall"] {
                        assert!(p(t) < 0.5, "{t}(key) = {} in episode {i}", p(t));
                    }
                }
                // Ball and box are told apart (possibly the other way round: the KB and the
                // expert are symmetric in the two), and neither reads as the unseen key.
                Some(ObjType::Ball | ObjType::Box) => {
                    assert!((p("is-ball") > 0.5) != (p("is-box") > 0.5), "episode {i}");
                    assert!(p("is-key") < 0.5, "is-key(ball or box) in episode {i}");
                }
                _ => {}
            }
        }
    }
    assert_eq!(keys, 20, "every generalisation scene has one key");
}

#[test]
fn the_goal_evaluated_on_a_trained_perception_is_consistent_with_the_demos() {
    use abil::BabyAiTrajectory;
    use abil::domain::Trajectory;
    use abil::learn::goal;
    let kb = abil::catalogue::load_kb(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/pickup.kb"),
    )
    .unwrap();
    let ds = generate(
        &GenConfig::new(Task::Pickup, Variant::Basic, 80, 4),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let (net, tables, _) = train(
        &kb,
        &ds,
        &PerceptionConfig::default(),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let trajs: Vec<BabyAiTrajectory> = ds.demos.iter().map(BabyAiTrajectory::new).collect();
    let goals = goal::prepare(&kb, &trajs, &tables);
    assert_eq!(goals.len(), trajs.len(), "every pickup goal compiles");
    // At the last step the goal's best binding is the object the expert holds.
    let domain = abil::babyai::state::domain_spec();
    let holding = domain.predicate("holding").unwrap().0 as u16;
    for g in &goals {
        let traj = &trajs[g.traj];
        let last = traj.n_states() - 1;
        let ids = goal::binding_at(g, last).expect("a binding at every step");
        assert!(
            traj.truth(last, holding, &ids),
            "demo {} binds {ids:?}",
            g.traj
        );
    }
    // The trained network satisfies the goal where the demos do; a fresh one does not.
    let device = abil::nn::device();
    let heads = abil::learn::perception::Heads::of(&kb).unwrap();
    let learned = domain.learned_mask();
    let all: Vec<usize> = (0..goals.len()).collect();
    let value = |net: &abil::nn::perception::PerceptionNet| {
        let l = goal::loss(net, &heads, &goals, &all, &trajs, &learned, &device).unwrap();
        abil::nn::to_vec(l)[0]
    };
    let trained = value(&net);
    let fresh = value(&abil::nn::perception::PerceptionNet::new(
        heads.unary.len(),
        &heads.layout,
        (heads.pose_dim, false),
        &device,
    ));
    eprintln!("goal loss: trained {trained}, fresh {fresh}");
    assert!(trained.is_finite() && fresh.is_finite());
    assert!(
        trained < 0.5 * fresh,
        "goal loss trained {trained} vs fresh {fresh}"
    );
}

#[test]
fn a_forced_grounding_accuracy_is_the_accuracy_measured_on_held_out_states() {
    use abil::eval::table::corrupt;
    use abil::learn::perception::{ReadingNoise, grounding};
    let kb = abil::catalogue::load_kb(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/pickup.kb"),
    )
    .unwrap();
    let hidden = indicatif::ProgressBar::hidden();
    let ds = generate(
        &GenConfig::new(Task::Pickup, Variant::Basic, 80, 5),
        &hidden,
    )
    .unwrap();
    let held_out = generate(
        &GenConfig::new(Task::Pickup, Variant::Basic, 60, 1005),
        &hidden,
    )
    .unwrap();
    let (_, clean, _) = train(&kb, &ds, &PerceptionConfig::default(), &hidden).unwrap();
    let base = grounding(&clean, &kb, &held_out);
    assert!(base.accuracy > 0.98, "clean grounding {}", base.accuracy);
    for acc in [0.9, 0.75, 0.5] {
        let mut noisy = clean.clone();
        noisy.noise = Some(ReadingNoise {
            flip: 1.0 - acc,
            seed: 7,
        });
        let g = grounding(&noisy, &kb, &held_out);
        // Thousands of readings (every object of every state), each flipped independently.
        assert!(g.checked > 2000, "{} readings", g.checked);
        assert!(
            (g.accuracy - acc * base.accuracy - (1.0 - acc) * (1.0 - base.accuracy)).abs() < 0.03,
            "reading noise {acc}: measured {}",
            g.accuracy
        );
        // Deterministic: the same tables read the same state the same way.
        assert_eq!(grounding(&noisy, &kb, &held_out).accuracy, g.accuracy);
        // Per-code noise makes whole table entries wrong; its accuracy is A only on average
        // over seeds, so here only: it is wrong somewhere and not everywhere for A < 1.
        let mut coded = clean.clone();
        corrupt(&mut coded, acc, 3);
        let c = grounding(&coded, &kb, &held_out).accuracy;
        assert!(
            c < base.accuracy && c > 0.0,
            "code noise {acc}: measured {c}"
        );
    }
    let mut none = clean.clone();
    none.noise = Some(ReadingNoise { flip: 0.0, seed: 7 });
    assert_eq!(grounding(&none, &kb, &held_out).accuracy, base.accuracy);
}
