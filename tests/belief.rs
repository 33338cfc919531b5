//! Acting on a belief over the KB's state (`--acting filter`) on a trained Pickup agent: with
//! exact readings it decides as the greedy policy does, step for step; one wrong reading of the
//! target's colour turns the greedy policy to another object and leaves the filter's binding
//! where it was; a binding doubted under errors that stay put, and a choice made again from a
//! state (repeats not avoided), are the baseline's to act on; the baseline acting for it picks up
//! no object the belief rules out.

use abil::domain::Domain;
use abil::envs::babyai::BabyAi;
use abil::policy::{AbilPolicy, Acting, Decision, Policy};
use std::process::Command;

/// A quick Pickup run's checkpoint (ABIL-BC and BC).
fn trained(dir: &std::path::Path) -> (abil::kb::KnowledgeBase, abil::agent::checkpoint::Trained) {
    let o = Command::new(env!("CARGO_BIN_EXE_abil"))
        .args([
            "table",
            "babyai",
            "--quick",
            "--tasks",
            "pickup",
            "--methods",
        ])
        .args(["abil-bc,bc", "--checkpoints", "-q", "--out-dir"])
        .arg(dir)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let kb = abil::catalogue::bundled("kbs/babyai/pickup.kb").unwrap();
    let t = abil::agent::checkpoint::load(&dir.join("checkpoints/pickup-seed0"), &kb).unwrap();
    (kb, t)
}

/// The perception table's column of the mission's colour predicate, and the table's width.
fn colour_column(
    kb: &abil::kb::KnowledgeBase,
    t: &abil::agent::checkpoint::Trained,
    mission: &<BabyAi as Domain>::Mission,
) -> (usize, usize) {
    let params = BabyAi::mission_params(mission);
    let colour = &params.iter().find(|(k, _)| k == "C").unwrap().1;
    let pred = kb.spec.predicate(&format!("is-{colour}")).unwrap().0 as u16;
    let heads = &t.tables.heads.unary;
    (heads.iter().position(|&p| p == pred).unwrap(), heads.len())
}

/// The perception table's column of a colour predicate other than the mission's.
fn other_colour_column(
    kb: &abil::kb::KnowledgeBase,
    t: &abil::agent::checkpoint::Trained,
    mission: &<BabyAi as Domain>::Mission,
) -> usize {
    let params = BabyAi::mission_params(mission);
    let colour = &params.iter().find(|(k, _)| k == "C").unwrap().1;
    let other = if colour == "grey" { "red" } else { "grey" };
    let pred = kb.spec.predicate(&format!("is-{other}")).unwrap().0 as u16;
    let heads = &t.tables.heads.unary;
    heads.iter().position(|&p| p == pred).unwrap()
}

fn same(a: &Decision<BabyAi>, b: &Decision<BabyAi>) -> bool {
    (&a.node, &a.operator, &a.objects, a.action) == (&b.node, &b.operator, &b.objects, b.action)
}

#[test]
fn the_filter_decides_as_greedy_on_exact_readings_and_holds_its_binding_through_one_wrong_one() {
    let dir = tempfile::tempdir().unwrap();
    let (kb, t) = trained(dir.path());
    let modules = t.modules.clone().unwrap();
    let task = BabyAi::task_from_name("pickup").unwrap();
    let variant = BabyAi::variants(task)[0];
    let new = |acting, error| {
        AbilPolicy::new(&kb, t.tables.clone(), modules.clone()).acting(acting, error)
    };

    // Exact readings (the floor of the reading error): the same decision at every step.
    let (mut greedy, mut filter) = (new(Acting::Greedy, 0.0), new(Acting::Filter, 0.0));
    for i in 0..20 {
        let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
        let r = abil::eval::rollout::<BabyAi>(&mut greedy, &ep, 64);
        Policy::<BabyAi>::reset(&mut filter);
        for (t, (w, g)) in r.worlds.iter().zip(&r.decisions).enumerate() {
            let f: Decision<BabyAi> = filter.act(&BabyAi::observe(w), &ep.mission);
            assert!(
                same(g, &f),
                "episode {i}, step {t}: greedy {g:?}, filter {f:?}"
            );
            assert_eq!(f.belief.len(), kb.nodes.len());
            assert!((f.belief.iter().sum::<f32>() - 1.0).abs() < 1e-4);
        }
    }

    // One wrong reading: the target's colour read false for one step, in the middle of going to
    // it (readings wrong one time in ten assumed).
    let mut flipped_greedy = 0;
    for i in 0..40 {
        let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
        let mut greedy = new(Acting::Greedy, 0.0);
        let mut filter = new(Acting::Filter, 0.1);
        Policy::<BabyAi>::reset(&mut filter);
        let mut w = ep.world.clone();
        let (column, n) = colour_column(&kb, &t, &ep.mission);
        for step in 0..6 {
            let s = BabyAi::observe(&w);
            let before: Decision<BabyAi> = filter.act(&s, &ep.mission);
            let Some(a) = before.action else { break };
            if step == 3 && before.operator.as_deref() == Some("goto(o)") {
                // The next state, with the bound object's colour misread in it.
                let mut next = w.clone();
                BabyAi::step(&mut next, a);
                let s2 = BabyAi::observe(&next);
                let scene = BabyAi::scene(&s2);
                let o = scene
                    .objects
                    .iter()
                    .find(|o| o.id as usize == before.objects[0])
                    .unwrap();
                let code = t.tables.code(o);
                let clean_g: Decision<BabyAi> = greedy.act(&s2, &ep.mission);
                for p in [&mut greedy, &mut filter] {
                    let v = &mut p.tables.unary[code * n + column];
                    *v = 1.0 - *v;
                }
                let (g2, f2): (Decision<BabyAi>, Decision<BabyAi>) =
                    (greedy.act(&s2, &ep.mission), filter.act(&s2, &ep.mission));
                if g2.objects != clean_g.objects || g2.node != clean_g.node {
                    flipped_greedy += 1;
                }
                assert_eq!(
                    f2.objects, before.objects,
                    "episode {i}: the filter kept its object through one wrong reading"
                );
                break;
            }
            BabyAi::step(&mut w, a);
        }
    }
    // The reading error comes back from the perception's own readings, without labels: the
    // states of a few episodes (one goes round in circles: its repeated states count once) read
    // with each reading wrong one time in five, then with whole table entries wrong (errors that
    // stay put, which agree with themselves: invisible).
    let states: Vec<Vec<_>> = (0..10)
        .map(|i| {
            let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
            let r = abil::eval::rollout::<BabyAi>(&mut new(Acting::Greedy, 0.0), &ep, 64);
            r.worlds.iter().map(BabyAi::observe).collect()
        })
        .collect();
    let estimate = |kind| {
        let tables = abil::eval::table::force_grounding(&t.tables, 0.8, kind, 0);
        abil::policy::belief::estimate_reading_error::<BabyAi>(
            &kb,
            &tables,
            states.clone().into_iter(),
        )
    };
    let reading = estimate(abil::eval::table::GroundingNoise::Reading);
    assert!(
        (reading - 0.2).abs() < 0.03,
        "estimated {reading} for readings wrong at 0.2"
    );
    let code = estimate(abil::eval::table::GroundingNoise::Code);
    assert!(code < 0.01, "errors that stay put read as none: {code}");
    let clean = abil::policy::belief::estimate_reading_error::<BabyAi>(
        &kb,
        &t.tables,
        states.clone().into_iter(),
    );
    assert!(clean < 0.01, "{clean}");
    // What stays put comes back from the KB's one-of groups (one colour, one type): the same
    // readings, with the reading error taken out.
    let persistent = |kind, reading| {
        let tables = abil::eval::table::force_grounding(&t.tables, 0.8, kind, 0);
        abil::policy::belief::estimate_persistent_error::<BabyAi>(
            &kb,
            &tables,
            states.clone().into_iter(),
            reading,
        )
    };
    let p = persistent(abil::eval::table::GroundingNoise::Code, code);
    assert!(
        (p - 0.2).abs() < 0.07,
        "estimated {p} for entries wrong at 0.2"
    );
    let p = persistent(abil::eval::table::GroundingNoise::Reading, reading);
    assert!(
        p < 0.03,
        "readings wrong independently leave nothing that stays put: {p}"
    );
    let p = abil::policy::belief::estimate_persistent_error::<BabyAi>(
        &kb,
        &t.tables,
        states.into_iter(),
        clean,
    );
    assert!(p < 0.01, "{p}");

    assert!(
        flipped_greedy > 0,
        "the wrong reading turns the greedy policy away somewhere (else the test shows nothing)"
    );
}

/// With errors that stay put, a binding whose colour the belief doubts (its objects read as
/// another colour) is the baseline's to act on, and so is one read as the mission's colour and
/// another at once (even odds) while a primitive (`pickup`) takes it; the same readings with no
/// such errors assumed, or even odds where no primitive takes the object, leave the KB acting.
#[test]
fn a_doubtful_binding_under_errors_that_stay_put_gives_way_to_the_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let (kb, t) = trained(dir.path());
    let task = BabyAi::task_from_name("pickup").unwrap();
    let variant = BabyAi::variants(task)[0];
    let bc = || abil::policy::BcPolicy::new(&kb, t.bc.clone().unwrap(), t.bc_actions.clone());
    let (mut doubted, mut checked) = (0, 0);
    for i in 0..20 {
        let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
        let s = BabyAi::observe(&ep.world);
        let scene = BabyAi::scene(&s);
        let (column, n) = colour_column(&kb, &t, &ep.mission);
        // Every object of the mission's colour read as another colour, in every state.
        let other = other_colour_column(&kb, &t, &ep.mission);
        let mut tables = t.tables.clone();
        for o in scene.objects.iter().filter(|o| !o.scenery) {
            let code = t.tables.code(o);
            if t.tables.unary[code * n + column] > 0.5 {
                tables.unary[code * n + column] = 0.0;
                tables.unary[code * n + other] = 1.0;
            }
        }
        let policy = |persistent| {
            AbilPolicy::new(&kb, tables.clone(), t.modules.clone().unwrap())
                .acting(Acting::Filter, 0.0)
                .persistent_error(persistent)
                .with_fallback(Some(bc()))
        };
        let mut staying = policy(0.2);
        let d: Decision<BabyAi> = staying.act(&s, &ep.mission);
        let b: Decision<BabyAi> = bc().act(&s, &ep.mission);
        checked += 1;
        if d.operator.as_deref() == Some("fallback (doubtful binding)") {
            doubted += 1;
            assert_eq!(d.action, b.action, "episode {i}: the baseline's action");
        }
        let d: Decision<BabyAi> = policy(abil::policy::belief::MIN_ERROR).act(&s, &ep.mission);
        assert!(
            !d.operator.is_some_and(|o| o.starts_with("fallback")),
            "episode {i}: no errors that stay put, the KB acts"
        );
        // Read as the mission's colour and another at once: even odds, nothing favours the
        // other, but a primitive (`pickup`, irreversible) takes the bound object: still the
        // baseline's.
        let mut tables = tables.clone();
        for o in scene.objects.iter().filter(|o| !o.scenery) {
            let code = t.tables.code(o);
            if t.tables.unary[code * n + column] > 0.5 {
                tables.unary[code * n + column] = 1.0;
            }
        }
        let mut both = AbilPolicy::new(&kb, tables.clone(), t.modules.clone().unwrap())
            .acting(Acting::Filter, 0.0)
            .persistent_error(0.2)
            .with_fallback(Some(bc()));
        let d: Decision<BabyAi> = both.act(&s, &ep.mission);
        assert_eq!(
            d.operator.as_deref(),
            Some("fallback (doubtful binding)"),
            "episode {i}: two colours read, one the mission's, a pickup ahead"
        );
        // The same readings where no primitive takes the object (the pickup made a learned
        // operator, as a pick-and-place is): the KB acts on even odds.
        let mut soft = kb.clone();
        for e in &mut soft.edges {
            if let abil::kb::Behaviour::Primitive { action, loc } = &e.behaviour {
                e.behaviour = abil::kb::Behaviour::Learned {
                    actions: vec![(action.clone(), *loc)],
                    loc: *loc,
                    steps: Default::default(),
                };
            }
        }
        let mut kb_acts = AbilPolicy::new(&soft, tables.clone(), t.modules.clone().unwrap())
            .acting(Acting::Filter, 0.0)
            .persistent_error(0.2)
            .with_fallback(Some(bc()));
        let d: Decision<BabyAi> = kb_acts.act(&s, &ep.mission);
        assert!(
            !d.operator
                .as_deref()
                .is_some_and(|o| o.starts_with("fallback")),
            "episode {i}: two colours read, no primitive ahead: the KB acts ({:?})",
            d.operator
        );
    }
    assert_eq!(
        doubted, checked,
        "no object reads of the mission's colour: every binding doubted"
    );
}

/// Repeats not avoided (the authors' argmax), a choice the KB made from a state, made again from
/// it, would go round the same loop: that step is the baseline's, and the baseline, back in a state
/// at a loop, does not take the same action there again. With repeats avoided the policy leaves
/// loops itself, and the baseline never takes a step for that.
#[test]
fn without_avoiding_repeats_a_choice_made_again_from_a_state_is_the_baselines() {
    let dir = tempfile::tempdir().unwrap();
    let (kb, t) = trained(dir.path());
    let task = BabyAi::task_from_name("pickup").unwrap();
    let variant = BabyAi::variants(task)[0];
    let tables = abil::eval::table::force_grounding(
        &t.tables,
        0.75,
        abil::eval::table::GroundingNoise::Reading,
        0,
    );
    let policy = |avoid| {
        let bc = abil::policy::BcPolicy::new(&kb, t.bc.clone().unwrap(), t.bc_actions.clone())
            .avoiding_repeats(avoid);
        AbilPolicy::new(&kb, tables.clone(), t.modules.clone().unwrap())
            .acting(Acting::Filter, 0.25)
            .avoiding_repeats(avoid)
            .with_fallback(Some(bc))
    };
    let loop_step = |d: &Decision<BabyAi>| d.operator.as_deref() == Some("fallback (loop)");
    let t_actions = t.bc_actions.len();
    let (mut repeating, mut avoiding) = (policy(false), policy(true));
    let mut loops = 0;
    for i in 0..40 {
        let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
        let r = abil::eval::rollout::<BabyAi>(&mut repeating, &ep, 30);
        // The KB's last choice in each state, by the state's hash.
        let mut chosen = std::collections::HashMap::new();
        // The baseline's actions at loops, per state, since it last took over.
        let mut at_loops: std::collections::HashMap<u64, Vec<String>> = Default::default();
        for (t, (w, d)) in r.worlds.iter().zip(&r.decisions).enumerate() {
            let key = BabyAi::noise_hash(0, &BabyAi::observe(w));
            let choice = (d.node.clone(), d.operator.clone(), d.objects.clone());
            let fallback = d
                .operator
                .as_deref()
                .is_some_and(|o| o.starts_with("fallback"));
            if !fallback {
                at_loops.clear();
            }
            if loop_step(d) {
                loops += 1;
                assert!(
                    chosen.contains_key(&key),
                    "episode {i}, step {t}: the baseline took a step for a loop in a new state"
                );
                // Its own argmax can be stuck too (forward into a wall leaves the state as it
                // was): back in a state at a loop, it takes an action not yet taken there.
                let taken = at_loops.entry(key).or_default();
                let a = format!("{:?}", d.action);
                if taken.len() < t_actions {
                    assert!(
                        !taken.contains(&a),
                        "episode {i}, step {t}: the baseline repeated {a} at a loop in a state"
                    );
                }
                taken.push(a);
            } else if !fallback {
                assert_ne!(
                    chosen.get(&key),
                    Some(&choice),
                    "episode {i}, step {t}: the KB made the same choice again from this state"
                );
                chosen.insert(key, choice);
            }
        }
        let r = abil::eval::rollout::<BabyAi>(&mut avoiding, &ep, 30);
        assert!(
            !r.decisions.iter().any(loop_step),
            "episode {i}: repeats avoided, no loop is left to the baseline"
        );
    }
    assert!(
        loops > 0,
        "some episode comes back to a choice (else the test shows nothing)"
    );
}

/// The baseline acting for the filter (at a loop, repeats not avoided) does not take the KB's
/// irreversible primitive where the belief says the object it would act on is not the one the
/// KB is after and another is: on exact readings, every pickup the baseline makes picks up the
/// mission's object, and some step shows the veto (the baseline's own first choice a pickup, the
/// action taken another).
#[test]
fn the_baseline_acting_for_the_filter_picks_up_no_object_the_belief_rules_out() {
    let dir = tempfile::tempdir().unwrap();
    let (kb, t) = trained(dir.path());
    let task = BabyAi::task_from_name("pickup").unwrap();
    let bc = abil::policy::BcPolicy::new(&kb, t.bc.clone().unwrap(), t.bc_actions.clone());
    let mut policy = AbilPolicy::new(&kb, t.tables.clone(), t.modules.clone().unwrap())
        .acting(Acting::Filter, abil::policy::belief::MIN_ERROR)
        .avoiding_repeats(false)
        .with_fallback(Some(bc));
    let (mut fallback_pickups, mut vetoed) = (0, 0);
    for &variant in BabyAi::variants(task) {
        for i in 0..40 {
            let ep = abil::eval::episode::<BabyAi>(task, variant, 1, i);
            let r = abil::eval::rollout::<BabyAi>(&mut policy, &ep, 30);
            for (t, d) in r.decisions.iter().enumerate() {
                if !d
                    .operator
                    .as_deref()
                    .is_some_and(|o| o.starts_with("fallback"))
                {
                    continue;
                }
                let first = d
                    .probs
                    .iter()
                    .fold(None::<&(String, f32)>, |b, p| match b {
                        Some(q) if q.1 >= p.1 => Some(q),
                        _ => Some(p),
                    })
                    .map(|p| p.0.as_str());
                let pickup = d.action.is_some_and(|a| BabyAi::action_name(a) == "pickup");
                if first == Some("pickup") && !pickup {
                    vetoed += 1;
                }
                let picked = r.worlds[t].carrying.is_none()
                    && r.worlds.get(t + 1).is_some_and(|w| w.carrying.is_some());
                if pickup && picked {
                    fallback_pickups += 1;
                    assert!(
                        BabyAi::success(&r.mission, &r.worlds[t + 1]),
                        "episode {i} ({}), step {t}: the baseline picked up an object the \
                         belief ruled out",
                        BabyAi::variant_name(variant)
                    );
                }
            }
        }
    }
    assert!(
        vetoed > 0,
        "some step shows the veto (else the test shows nothing); {fallback_pickups} pickups"
    );
}
