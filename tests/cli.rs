//! End to end through the `abil` binary.

use std::path::Path;
use std::process::{Command, Output};

fn abil(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_abil"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}
fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn demos_then_info_reports_the_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(
        &[
            "demos",
            "--task",
            "unlock",
            "--variant",
            "gen",
            "--count",
            "200",
            "--seed",
            "3",
            "-o",
            "u.abd",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("| unlock | gen | 200 | 100.0% |"),
        "{}",
        stdout(&o)
    );
    let o = abil(&["demos", "info", "u.abd"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("unlock (gen)")
            && out.contains("200 (seed 3")
            && out.contains("100.0% (200/200)"),
        "{out}"
    );
    assert!(out.contains("(paper: 10)"), "{out}");
}

#[test]
fn all_tasks_generate_into_the_out_dir() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(&["demos", "--count", "20", "--out-dir", "d"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let files = std::fs::read_dir(dir.path().join("d")).unwrap().count();
    assert_eq!(
        files, 12,
        "six tasks × variants (gotosingle basic only) + the zero-shot mix"
    );
}

#[test]
fn a_corrupt_dataset_is_a_clear_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.abd"), b"ABILDEMO\x01\x00\xff").unwrap();
    let o = abil(&["demos", "info", "bad.abd"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.starts_with("error: bad.abd: truncated"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn wrong_flags_and_values_are_explained() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(&["demos", "--task", "fly"], dir.path());
    assert!(!o.status.success());
    assert!(stderr(&o).contains("unknown task `fly`"), "{}", stderr(&o));
    let o = abil(
        &[
            "demos",
            "--task",
            "gotosingle",
            "--variant",
            "gen",
            "--count",
            "1",
        ],
        dir.path(),
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("gotosingle has no gen variant"),
        "{}",
        stderr(&o)
    );
    let o = abil(
        &[
            "demos",
            "--fail-prob",
            "1.5",
            "--task",
            "open",
            "--variant",
            "basic",
        ],
        dir.path(),
    );
    assert!(stderr(&o).contains("not within [0, 1]"), "{}", stderr(&o));
    // Closed choices are named with the bad value and the valid ones, before anything runs.
    let fresh = tempfile::tempdir().unwrap();
    for (args, says) in [
        (
            &["demos", "--variant", "gem"][..],
            "unknown variant `gem` (basic, gen, seen, novel, both)",
        ),
        (
            &["gui", "--tab", "nowhere"][..],
            "unknown tab `nowhere` (kb, demos, rollouts, dashboard)",
        ),
        (
            &["table", "nope"][..],
            "unknown table `nope` (babyai, babyai-zeroshot, minibehavior, minibehavior-zeroshot, minibehavior-packages-zeroshot, tabletop, tabletop-zeroshot)",
        ),
        (
            &[
                "table",
                "babyai",
                "--grounding-acc",
                "0.5",
                "--grounding-noise",
                "x",
            ][..],
            "unknown grounding noise `x` (reading, code)",
        ),
        (
            &[
                "table",
                "babyai",
                "--grounding-acc",
                "0.5",
                "--grounding-noise-in",
                "x",
            ][..],
            "unknown scope `x` (learning, acting, both)",
        ),
        (
            &["table", "babyai", "--methods", "bc,xx"][..],
            "unknown method `xx` (bc, dt, abil-bc, abil-dt)",
        ),
        (
            &["record", "rollout", "--task", "pickup", "--agent", "robot"][..],
            "unknown agent `robot` (expert, abil, abil-dt, bc, dt)",
        ),
    ] {
        let o = abil(args, fresh.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read_dir(fresh.path()).unwrap().count(),
        0,
        "a bad value writes nothing"
    );
    // Spellings accepted before the choices were closed still are: the variant's long names, the
    // agent's method names in any case.
    let o = abil(
        &[
            "demos",
            "--task",
            "open",
            "--variant",
            "generalisation",
            "--count",
            "2",
            "-o",
            "g.abd",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("| open | gen | 2 |"), "{}", stdout(&o));
    for agent in ["abil-bc", "BC", "Abil-DT"] {
        let o = abil(
            &["record", "rollout", "--task", "pickup", "--agent", agent],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(1), "{agent}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--checkpoint DIR is needed for"),
            "{agent}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn help_lists_the_subcommands_and_the_closed_choices() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(&["--help"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let commands: Vec<String> = stdout(&o)
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert_eq!(
        commands,
        [
            "demos", "env", "kb", "abduce", "ground", "bench", "table", "gui", "record", "help"
        ],
        "{}",
        stdout(&o)
    );
    for (args, values) in [
        (
            &["demos", "--help"][..],
            "[possible values: basic, gen, seen, novel, both]",
        ),
        (
            &["gui", "--help"][..],
            "[possible values: kb, demos, rollouts, dashboard]",
        ),
        (
            &["table", "--help"][..],
            "[possible values: babyai, babyai-zeroshot, minibehavior, minibehavior-zeroshot, minibehavior-packages-zeroshot, tabletop, tabletop-zeroshot]",
        ),
        (&["table", "--help"][..], "[possible values: reading, code]"),
        (
            &["table", "--help"][..],
            "[possible values: learning, acting, both]",
        ),
        (
            &["record", "rollout", "--help"][..],
            "[possible values: expert, abil, abil-dt, bc, dt]",
        ),
    ] {
        let o = abil(args, dir.path());
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).contains(values), "{args:?}: {}", stdout(&o));
    }
}

#[test]
fn level_render_and_replay_work_together() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(
        &[
            "env", "level", "--task", "pickup", "--seed", "4", "-o", "lvl.json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("mission: pick up the"));
    let o = abil(
        &["env", "render", "--level", "lvl.json", "-o", "lvl.png"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let png = std::fs::read(dir.path().join("lvl.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let o = abil(
        &[
            "env",
            "replay",
            "--level",
            "lvl.json",
            "--actions",
            "left,forward,2,rturn",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["steps"].as_array().unwrap().len(), 4);
    assert_eq!(doc["states"].as_array().unwrap().len(), 5);
    assert_eq!(
        doc["steps"][0]["agent_dir"], 3,
        "left from east faces north"
    );
    let o = abil(
        &[
            "env",
            "replay",
            "--level",
            "lvl.json",
            "--actions",
            "left,jump",
        ],
        dir.path(),
    );
    assert!(
        stderr(&o).contains("action 1: unknown action `jump`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_demo_step_renders_and_a_bad_index_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    assert!(
        abil(
            &[
                "demos",
                "--task",
                "open",
                "--variant",
                "basic",
                "--count",
                "5",
                "-o",
                "o.abd"
            ],
            dir.path()
        )
        .status
        .success()
    );
    let o = abil(
        &[
            "env", "render", "--demos", "o.abd", "--demo", "2", "--step", "1", "-o", "s.png",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = abil(
        &[
            "env", "render", "--demos", "o.abd", "--demo", "9", "-o", "s.png",
        ],
        dir.path(),
    );
    assert!(
        stderr(&o).contains("demo 9 does not exist (5 demos)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_malformed_level_names_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("l.json"),
        "{\n  \"grid\": [[[2, 5, 0]],\n  oops\n}",
    )
    .unwrap();
    let o = abil(&["env", "render", "--level", "l.json"], dir.path());
    assert!(!o.status.success());
    assert!(stderr(&o).contains("l.json:3:"), "{}", stderr(&o));
}

#[test]
fn kb_check_passes_on_the_bundled_kbs_and_locates_errors() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files: Vec<String> = std::fs::read_dir(root.join("kbs/babyai"))
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .collect();
    let mut args = vec!["kb", "check"];
    args.extend(files.iter().map(String::as_str));
    let o = abil(&args, root);
    assert!(o.status.success(), "{}", stderr(&o));
    // Seven KBs and the manifest (which loads every KB it names).
    assert_eq!(stdout(&o).matches(": ok (").count(), 8);
    assert!(
        stdout(&o).contains("manifest.toml: ok (7 tasks, 2 experiments)"),
        "{}",
        stdout(&o)
    );
    let o = abil(&["kb", "check", "tests/kbs/broken/dangling-edge.kb"], root);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("tests/kbs/broken/dangling-edge.kb:14:17: error: edge toggle(d): target node `nowhere` does not exist"), "{}", stderr(&o));
}

#[test]
fn kb_show_prints_the_machine_and_exports_dot() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = abil(&["kb", "show", "kbs/babyai/unlock.kb"], root);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("plan 1: start -goto(k)-> at-key -pickup(k)-> has-key -goto(d)-> at-door -toggle(d)-> goal"), "{}", stdout(&o));
    let dir = tempfile::tempdir().unwrap();
    let dot = dir.path().join("u.dot");
    let o = abil(
        &[
            "kb",
            "show",
            "kbs/babyai/unlock.kb",
            "--dot",
            "-o",
            dot.to_str().unwrap(),
        ],
        root,
    );
    assert!(o.status.success());
    assert!(
        std::fs::read_to_string(dot)
            .unwrap()
            .starts_with("digraph \"unlock\"")
    );
}

#[test]
fn abduce_prints_accuracies_against_the_truth() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let ds = dir.path().join("p.abd");
    assert!(
        abil(
            &[
                "demos",
                "--task",
                "pickup",
                "--variant",
                "basic",
                "--count",
                "100",
                "-o",
                ds.to_str().unwrap()
            ],
            root
        )
        .status
        .success()
    );
    let o = abil(
        &[
            "abduce",
            "--kb",
            "kbs/babyai/pickup.kb",
            "--demos",
            ds.to_str().unwrap(),
            "--perception",
            "noisy:0.3",
            "--json",
        ],
        root,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(s["demos"], 100);
    assert!(s["label_accuracy"].as_f64().unwrap() > s["perception_accuracy"].as_f64().unwrap());
    let o = abil(
        &[
            "abduce",
            "--kb",
            "kbs/babyai/pickup.kb",
            "--demos",
            ds.to_str().unwrap(),
            "--perception",
            "psychic",
        ],
        root,
    );
    assert!(
        stderr(&o).contains("unknown perception `psychic`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bench_train_compares_both_trainers_on_every_network_kind() {
    let dir = tempfile::tempdir().unwrap();
    let o = abil(
        &[
            "bench",
            "--train",
            "--train-steps",
            "3",
            "--train-demos",
            "40",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for network in ["BC", "DT", "ABIL-BC module", "ABIL-DT module"] {
        for trainer in ["autodiff", "fused"] {
            assert!(
                out.lines().any(|l| l.starts_with(&format!("| {network}"))
                    && l.contains(&format!("| {trainer} | 3 |"))),
                "no {network} row for {trainer} with 3 steps in:\n{out}"
            );
        }
    }
    // The fused rows carry the FLOPs of their products and the ratio to autodiff.
    let fused_bc = out.lines().find(|l| l.starts_with("| BC | fused")).unwrap();
    assert!(
        fused_bc.contains("45.9") && fused_bc.ends_with("× |"),
        "{fused_bc}"
    );
}

#[test]
fn ground_grades_on_the_same_task_or_says_why_not() {
    let dir = tempfile::tempdir().unwrap();
    for task in ["place-red-in-green", "packing-5shapes"] {
        let o = abil(
            &[
                "demos",
                "--domain",
                "tabletop",
                "--task",
                task,
                "--variant",
                "basic",
                "--count",
                "3",
                "-q",
                "-o",
                &format!("{task}.abd"),
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = abil(
        &[
            "ground",
            "--demos",
            "place-red-in-green.abd",
            "--held-out",
            "packing-5shapes.abd",
            "-q",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("packing-5shapes.abd holds packing-5shapes demos"),
        "{}",
        stderr(&o)
    );
    let o = abil(
        &[
            "ground",
            "--demos",
            "place-red-in-green.abd",
            "--held-out",
            "place-red-in-green.abd",
            "--rounds",
            "1",
            "--steps",
            "5",
            "-q",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("| is-red |"), "{}", stdout(&o));
}
