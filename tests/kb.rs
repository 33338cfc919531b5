//! Knowledge bases: the bundled ones validate and plan as expected; each broken file under
//! `tests/kbs/broken/` yields its error kind at its place (the file's first line says which).

use abil::kb::{DiagnosticKind, KnowledgeBase};
use std::path::Path;

fn load(path: &str) -> KnowledgeBase {
    abil::catalogue::load_kb(Path::new(env!("CARGO_MANIFEST_DIR")).join(path).as_path())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn expect_broken(name: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/kbs/broken")
        .join(format!("{name}.kb"));
    let text = std::fs::read_to_string(&path).unwrap();
    let expect = text
        .lines()
        .next()
        .unwrap()
        .trim_start_matches("# expect: ");
    let (kind, loc) = expect.split_once(" at ").unwrap();
    let err = abil::catalogue::parse_kb(&text, &format!("{name}.kb"))
        .expect_err("a broken KB must not load");
    let found: Vec<String> = err
        .diagnostics
        .iter()
        .map(|d| {
            format!(
                "{} at {}",
                serde_json::to_value(d.kind).unwrap().as_str().unwrap(),
                d.loc
            )
        })
        .collect();
    assert!(
        found.contains(&format!("{kind} at {loc}")),
        "{name}: expected {kind} at {loc}, got {found:?}"
    );
    let rendered = err.to_string();
    assert!(rendered.starts_with(&format!("{name}.kb:")), "{rendered}");
}

macro_rules! broken {
    ($($test:ident => $file:literal),* $(,)?) => {
        $(#[test] fn $test() { expect_broken($file); })*
    };
}

broken! {
    a_syntax_error_is_located => "syntax",
    an_unknown_predicate_is_located => "unknown-predicate",
    a_predicate_with_the_wrong_arity_is_located => "arity",
    an_unbound_variable_is_located => "unbound-variable",
    a_dangling_edge_is_located => "dangling-edge",
    an_unreachable_goal_is_reported_at_the_start => "goal-unreachable",
    an_edge_whose_effects_miss_its_target_is_located => "effects-mismatch",
    a_learned_operator_without_actions_is_located => "empty-action-subset",
    an_unknown_action_is_located => "unknown-action",
    an_unknown_domain_is_located => "unknown-domain",
    an_unknown_mission_parameter_is_located => "unknown-param",
    foreach_in_a_node_condition_is_located => "foreach",
    a_learned_given_mismatch_is_located => "kind-mismatch",
    an_effect_on_a_static_predicate_is_located => "static-effect",
    a_name_declared_twice_is_located => "duplicate-name",
    an_unknown_goal_node_is_located => "unknown-node",
    an_out_of_range_threshold_is_located_at_its_line => "threshold",
}

#[test]
fn every_broken_file_has_a_test() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/kbs/broken");
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), 17);
}

#[test]
fn a_malformed_file_never_panics() {
    // Every prefix of a real KB either loads or yields diagnostics.
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/babyai/put.kb"))
            .unwrap();
    for cut in (0..text.len()).step_by(7) {
        if text.is_char_boundary(cut) {
            let _ = abil::catalogue::parse_kb(&text[..cut], "cut.kb");
        }
    }
}

#[test]
fn plans_from_start_are_the_expected_operator_sequences() {
    let cases: [(&str, &[&str]); 6] = [
        ("gotosingle", &["goto(o)"]),
        ("goto", &["goto(o)"]),
        ("pickup", &["goto(o)", "pickup(o)"]),
        ("open", &["goto(d)", "toggle(d)"]),
        (
            "put",
            &["goto(a)", "pickup(a)", "goto-next-to(b)", "place(a)"],
        ),
        ("unlock", &["goto(k)", "pickup(k)", "goto(d)", "toggle(d)"]),
    ];
    for (name, ops) in cases {
        let kb = load(&format!("kbs/babyai/{name}.kb"));
        let plan = kb.plan(kb.start_index(), 1).unwrap();
        assert_eq!(plan.operators(&kb), ops, "{name}");
    }
    // Put is "a or b": the other branch carries the box to the ball.
    let kb = load("kbs/babyai/put.kb");
    let plans: Vec<Vec<String>> = kb
        .all_plans(kb.start_index())
        .iter()
        .map(|p| p.operators(&kb))
        .collect();
    assert_eq!(plans.len(), 2);
    assert_eq!(
        plans[1],
        ["goto(b)", "pickup(b)", "goto-next-to(a)", "place(b)"]
    );
    // The zero-shot mix starts either at the beginning or with the key in hand.
    let kb = load("kbs/babyai/zeroshot-unlock.kb");
    let from_key = kb.plan(kb.node_index("has-obj").unwrap(), 1).unwrap();
    assert_eq!(
        from_key.goal,
        kb.node_index("has-obj").unwrap(),
        "already a goal"
    );
    let to_door: Vec<_> = kb
        .all_plans(kb.node_index("has-obj").unwrap())
        .iter()
        .map(|p| p.operators(&kb))
        .collect();
    assert!(to_door.contains(&vec!["goto(d)".to_string(), "toggle(d)".to_string()]));
    // While the episode goes on past that goal, the way on is to the door.
    let onward = kb
        .plan_onward(kb.node_index("has-obj").unwrap(), 1)
        .unwrap();
    assert_eq!(onward.operators(&kb), ["goto(d)", "toggle(d)"]);
    assert_eq!(onward.goal, kb.node_index("opened").unwrap());
    assert!(
        kb.plan_onward(kb.node_index("opened").unwrap(), 1)
            .is_none()
    );
}

const BOTH_ORDERS: &str = "
kb both
domain babyai
vars a b
predicate holding/1 given
predicate facing/1 given
node start : true
node did-a : holding(a)
node did-b : facing(b)
node goal : true
edge start -> did-a : first-a(a) learned [forward]
edge start -> did-b : first-b(b) learned [forward]
edge did-a -> goal : then-b(b) learned [left]
edge did-b -> goal : then-a(a) learned [right]
start start
goal goal
";

#[test]
fn both_orders_give_two_plans_and_the_first_written_wins_ties() {
    let kb = abil::catalogue::parse_kb(BOTH_ORDERS, "both.kb").unwrap();
    let plans: Vec<_> = kb.all_plans(0).iter().map(|p| p.operators(&kb)).collect();
    assert_eq!(
        plans,
        vec![
            vec!["first-a(a)", "then-b(b)"],
            vec!["first-b(b)", "then-a(a)"]
        ]
    );
    assert_eq!(
        kb.plan(0, 1).unwrap().operators(&kb),
        ["first-a(a)", "then-b(b)"]
    );
}

const REPEAT: &str = "
kb throw-all
domain babyai
vars h
predicate holding/1 given
predicate hands-free/0 given
node start : hands-free
node carrying : holding(h)
node thrown : hands-free
edge start -> carrying : fetch(h) learned [forward, left, right]
edge carrying -> thrown : throw(h) primitive drop
edge thrown -> start : next(h) learned [left] rebind h
start start
goal thrown
";

#[test]
fn repetition_unrolls_the_loop_once_per_further_object() {
    let kb = abil::catalogue::parse_kb(REPEAT, "repeat.kb").unwrap();
    assert_eq!(
        kb.plan(0, 1).unwrap().operators(&kb),
        ["fetch(h)", "throw(h)"]
    );
    assert_eq!(
        kb.plan(0, 3).unwrap().operators(&kb),
        [
            "fetch(h)", "throw(h)", "next(h)", "fetch(h)", "throw(h)", "next(h)", "fetch(h)",
            "throw(h)"
        ]
    );
    // As often as it takes (acting): the shortest way to a goal, rebinding edges included.
    assert_eq!(
        kb.plan(0, 0).unwrap().operators(&kb),
        ["fetch(h)", "throw(h)"]
    );
    let mb = abil::catalogue::load_kb(std::path::Path::new("kbs/minibehavior/sorting-books.kb"))
        .unwrap();
    assert!(kb_plan_is_none_without_repetition(&mb));
    assert_eq!(
        mb.plan(mb.start_index(), 0).unwrap().operators(&mb),
        ["goto(b)", "pick-floor(b)", "goto(s)", "shelve(b, s)"]
    );
}

/// A KB whose start leaves only by a rebinding edge has no plan with the loop done once.
fn kb_plan_is_none_without_repetition(kb: &abil::kb::KnowledgeBase) -> bool {
    kb.plan(kb.start_index(), 1).is_none()
}

#[test]
fn printing_and_parsing_again_gives_the_same_kb() {
    for name in [
        "gotosingle",
        "goto",
        "pickup",
        "open",
        "put",
        "unlock",
        "zeroshot-unlock",
    ] {
        let kb = load(&format!("kbs/babyai/{name}.kb"));
        let src = kb.to_source();
        let again = abil::catalogue::parse_kb(&src, "printed.kb")
            .unwrap_or_else(|e| panic!("{name}: {e}\n{src}"));
        assert_eq!(again.to_source(), src, "{name}");
        assert_eq!(again.nodes.len(), kb.nodes.len());
        let dot = kb.to_dot();
        assert!(
            dot.starts_with("digraph") && dot.matches(" -> ").count() == kb.edges.len(),
            "{name}"
        );
    }
}

#[test]
fn diagnostics_of_a_file_are_all_reported_in_order() {
    let text = BOTH_ORDERS
        .replace("holding(a)", "holding(z)")
        .replace("learned [left]", "learned []");
    let err = abil::catalogue::parse_kb(&text, "two.kb").unwrap_err();
    let kinds: Vec<DiagnosticKind> = err.diagnostics.iter().map(|d| d.kind).collect();
    assert_eq!(
        kinds,
        [
            DiagnosticKind::UnboundVariable,
            DiagnosticKind::EmptyActionSubset
        ]
    );
}

#[test]
fn a_tabletop_loop_has_a_once_operator_and_an_instant_choice_that_print_back() {
    let kb = load("kbs/tabletop/place-red-in-green.kb");
    let describe = |op: &str| {
        kb.edges
            .iter()
            .find(|e| e.op == op)
            .map(|e| e.behaviour.describe())
            .unwrap()
    };
    assert_eq!(describe("place"), "learned once [pick-place]");
    assert_eq!(describe("next"), "instant");
    // Printed and parsed again, the KB is the same.
    let again =
        abil::catalogue::parse_kb(&kb.to_source(), "again.kb").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.edges.len(), kb.edges.len());
    for (a, b) in kb.edges.iter().zip(&again.edges) {
        assert_eq!(a.behaviour.describe(), b.behaviour.describe());
    }
    // `instant` takes no action list; an empty list on a learned operator is still an error.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("kbs/tabletop/place-red-in-green.kb"),
    )
    .unwrap()
    .replace("next(b, c) instant", "next(b, c) learned []");
    let err = abil::catalogue::parse_kb(&text, "t.kb").unwrap_err();
    assert!(
        err.diagnostics
            .iter()
            .any(|d| d.kind == DiagnosticKind::EmptyActionSubset),
        "{err}"
    );
}
