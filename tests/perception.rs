//! The perception alone: trained on demos without labels, it grounds what the demos show and reads
//! an object part they never show as unknown.

use abil::babyai::state::ObjectState;
use abil::babyai::{ObjType, Task, Variant};
use abil::demos::{GenConfig, generate};
use abil::kb::KnowledgeBase;
use abil::learn::perception::{PerceptionConfig, train};
use std::path::Path;

#[test]
fn a_type_the_demos_never_show_satisfies_no_learned_type_predicate() {
    let kb = KnowledgeBase::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/put.kb"))
        .unwrap();
    // Put's training scenes hold a ball and a box, never a key; its generalisation scenes add one.
    let ds = generate(
        &GenConfig::new(Task::Put, Variant::Basic, 150, 3),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    assert!(ds.demos.iter().all(|d| {
        abil::babyai::trajectory::BabyAiTrajectory::new(d)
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
    let domain = abil::envs::domain("babyai").unwrap();
    let pred = |name: &str| domain.predicate(name).unwrap().0 as u16;
    let mut keys = 0;
    for i in 0..20 {
        let ep = abil::eval::episode(Task::Put, Variant::Gen, 5, i);
        let s = ObjectState::of(&ep.world);
        for (slot, o) in s.objects.iter().enumerate() {
            let p = |name: &str| tables.prob(&s, pred(name), &[slot]);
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
    use abil::babyai::trajectory::BabyAiTrajectory;
    use abil::envs::Trajectory;
    use abil::learn::goal;
    let kb =
        KnowledgeBase::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/pickup.kb"))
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
    let goals = goal::prepare(&kb, &trajs, &tables).unwrap();
    assert_eq!(goals.len(), trajs.len(), "every pickup goal compiles");
    // At the last step the goal's best binding is the object the expert holds.
    let domain = abil::envs::domain("babyai").unwrap();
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
        &device,
    ));
    eprintln!("goal loss: trained {trained}, fresh {fresh}");
    assert!(trained.is_finite() && fresh.is_finite());
    assert!(
        trained < 0.5 * fresh,
        "goal loss trained {trained} vs fresh {fresh}"
    );
}
