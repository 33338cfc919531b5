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
