//! Rerun recordings read back with the SDK's own decoder: the expected entities, one grid per step,
//! the label lanes and the blueprint.

use abil::BabyAiTrajectory;
use abil::abduce::inspect::inspect;
use abil::abduce::{Abductor, Synthetic, SyntheticPerception};
use abil::babyai::{Task, Variant};
use abil::demos::{GenConfig, generate};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Entity path → distinct `step` values, for the recording store; and whether a blueprint came along.
fn read_back(path: &Path) -> (BTreeMap<String, BTreeSet<i64>>, bool, Vec<String>) {
    let mut f = std::fs::File::open(path).unwrap();
    let stores =
        rerun::ChunkStore::from_rrd_reader(&rerun::ChunkStoreConfig::DEFAULT, &mut f).unwrap();
    let mut entities: BTreeMap<String, BTreeSet<i64>> = BTreeMap::new();
    let mut blueprint = false;
    let mut states = Vec::new();
    for (id, store) in &stores {
        if id.kind() == rerun::StoreKind::Blueprint {
            blueprint = true;
            continue;
        }
        for chunk in store.iter_physical_chunks() {
            let name = chunk.entity_path().to_string();
            let steps = entities.entry(name.clone()).or_default();
            for (tl, col) in chunk.timelines() {
                if tl.as_str() == "step" {
                    steps.extend(col.times_raw().iter().copied());
                }
            }
            if name == "/kb/operator" {
                for batch in chunk.iter_component::<rerun::components::Text>(
                    rerun::StateChange::descriptor_state().component,
                ) {
                    states.extend(batch.iter().map(|t| t.as_str().to_string()));
                }
            }
        }
    }
    (entities, blueprint, states)
}

#[test]
fn demo_recording_has_grid_kb_lanes_and_atoms_per_step() {
    let ds = generate(
        &GenConfig::new(Task::Pickup, Variant::Basic, 3, 4),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let kb = abil::catalogue::bundled("kbs/babyai/pickup.kb").unwrap();
    let demo = &ds.demos[0];
    let traj = BabyAiTrajectory::new(demo);
    let perc = SyntheticPerception {
        kind: Synthetic::Noisy(0.2),
        traj: &traj,
        seed: demo.seed,
    };
    let ins = inspect(&mut Abductor::new(&kb).unwrap(), &traj, &perc);
    assert!(ins.misfit.is_none());

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/demo.rrd");
    let rec = abil::record::to_file("abil-test", &path).unwrap();
    abil::record::demo(&rec, demo, Some(&kb), Some(&ins)).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);

    let (entities, blueprint, ops) = read_back(&path);
    assert!(blueprint, "the blueprint travels in the file");
    let n = demo.len() + 1;
    let steps_of = |e: &str| entities.get(e).map_or(0, BTreeSet::len);
    assert_eq!(steps_of("/world/grid"), n, "{entities:?}");
    assert_eq!(steps_of("/world/robot"), n);
    assert_eq!(steps_of("/kb/node"), n);
    assert_eq!(steps_of("/kb/operator"), n - 1);
    assert_eq!(steps_of("/actions"), n - 1);
    // The segmentation as lane values: goto(o) then pickup(o).
    assert_eq!(ops.first().map(String::as_str), Some("goto(o)"));
    assert_eq!(ops.last().map(String::as_str), Some("pickup(o)"));
    // Every atom of the inspection has its three series, over every step.
    for row in &ins.atoms {
        let base = format!(
            "/atoms/{}",
            row.name
                .replace(['(', ')'], "/")
                .replace(':', "_")
                .replace(", ", "/")
                .trim_end_matches('/')
        );
        assert_eq!(
            steps_of(&format!("{base}/perceived")),
            n,
            "{base} in {:?}",
            entities.keys().collect::<Vec<_>>()
        );
        assert_eq!(steps_of(&format!("{base}/truth")), n, "{base}");
        assert!(steps_of(&format!("{base}/label")) > 0, "{base}");
    }
    assert!(entities.keys().any(|e| e.starts_with("/labels/")));
}

/// `abil ARGS…`, its output.
fn abil<S: AsRef<std::ffi::OsStr>>(args: impl IntoIterator<Item = S>) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_abil"))
        .args(args)
        .output()
        .unwrap()
}

/// The expert on two episodes of `task`, recorded to `path` (which must succeed, both episodes
/// too); what the recording holds.
fn expert_rollouts(
    task: &str,
    path: &Path,
) -> (BTreeMap<String, BTreeSet<i64>>, bool, Vec<String>) {
    let mut args: Vec<std::ffi::OsString> =
        ["record", "rollout", "--task", task, "--episodes", "2", "-o"]
            .iter()
            .map(Into::into)
            .collect();
    args.push(path.into());
    let out = abil(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("2/2 episodes succeeded"), "{stderr}");
    read_back(path)
}

/// `abil ARGS…` fails, saying `what`.
fn fails_saying(args: &[&str], what: &str) {
    let bad = abil(args);
    assert!(!bad.status.success());
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(stderr.contains(what), "{stderr}");
}

#[test]
fn rollout_recording_covers_every_episode() {
    let dir = tempfile::tempdir().unwrap();
    let (entities, blueprint, ops) = expert_rollouts("unlock", &dir.path().join("rollout.rrd"));
    assert!(blueprint);
    assert!(entities.contains_key("/world/grid") && entities.contains_key("/summary"));
    assert!(ops.iter().all(|o| o == "expert"), "{ops:?}");
    fails_saying(
        &["record", "rollout", "--task", "unlock", "--agent", "abil"],
        "--checkpoint",
    );
}

#[test]
fn a_tabletop_rollout_recording_has_its_pick_and_place_arrows() {
    // `record rollout` plays any domain's task: the oracle on Placing red in green.
    let dir = tempfile::tempdir().unwrap();
    let (entities, _, _) = expert_rollouts("place-red-in-green", &dir.path().join("table.rrd"));
    assert!(
        entities.contains_key("/world/action"),
        "{:?}",
        entities.keys().collect::<Vec<_>>()
    );
    fails_saying(
        &[
            "record",
            "rollout",
            "--task",
            "place-red-in-green",
            "--variant",
            "gen",
        ],
        "has no variant `gen` (it has: basic)",
    );
}

#[test]
fn bad_record_and_gui_arguments_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let ds = dir.path().join("p.abd");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_abil"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let out = run(&[
        "demos",
        "--task",
        "pickup",
        "--variant",
        "basic",
        "--count",
        "3",
        "-o",
        ds.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = run(&[
        "record",
        "demo",
        "--demos",
        ds.to_str().unwrap(),
        "--demo",
        "7",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no demo 7 (the dataset has 3)"), "{err}");
    let out = run(&["gui", "--tab", "nowhere"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown tab `nowhere`"));
    // A good one writes its file where asked.
    let out = run(&[
        "record",
        "abduction",
        "--demos",
        ds.to_str().unwrap(),
        "-o",
        "a.rrd",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("a.rrd").metadata().unwrap().len() > 1000);
}

#[test]
fn a_tabletop_demo_records_each_pick_and_place_as_an_arrow() {
    use abil::envs::tabletop::{Rules, Tabletop, Task, Variant};
    let cfg = GenConfig::<Tabletop> {
        task: Task::PlaceRedInGreen,
        variant: Variant::Basic,
        rules: Rules::Planar,
        count: 4,
        seed: 2,
        fail_prob: 0.0,
    };
    let ds = generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap();
    let demo = ds.demos.iter().max_by_key(|d| d.len()).unwrap();
    let kb = abil::catalogue::bundled("kbs/tabletop/place-red-in-green.kb").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("table.rrd");
    let rec = abil::record::to_file("abil-test", &path).unwrap();
    abil::record::demo(&rec, demo, Some(&kb), None).unwrap();
    rec.flush_blocking().unwrap();
    drop(rec);
    let (entities, _, _) = read_back(&path);
    let steps_of = |e: &str| entities.get(e).map_or(0, BTreeSet::len);
    assert_eq!(steps_of("/world/grid"), demo.len() + 1);
    // An arrow per action, and the clear at the last state.
    assert_eq!(steps_of("/world/action"), demo.len() + 1, "{entities:?}");
    // Every object's crop at every step.
    let n = demo.initial.objects.len();
    let crops: Vec<_> = entities
        .keys()
        .filter(|e| e.starts_with("/crops/"))
        .collect();
    assert_eq!(crops.len(), n, "{crops:?}");
    assert!(crops.iter().all(|e| steps_of(e) == demo.len() + 1));
}
