//! Learning end to end, through the binary (one process per run: burn's flex RNG is process-global,
//! so seeded runs that must match live in their own processes).

use std::path::Path;
use std::process::Command;

mod common;
use common::{cell, table};

#[test]
fn quick_training_on_pickup_reaches_its_stated_success_and_grounding() {
    let dir = tempfile::tempdir().unwrap();
    let doc = table(
        &["babyai", "--quick", "--tasks", "pickup", "--checkpoints"],
        dir.path(),
    );
    let grounding = doc["runs"][0]["reports"][0]["grounding"][0]
        .as_f64()
        .unwrap();
    assert!(grounding >= 0.98, "grounding accuracy {grounding}");
    let abil = cell(&doc, "basic", "ABIL-BC");
    assert!(
        abil >= 0.6,
        "ABIL-BC success {abil} on pickup basic (500 demos, 40 epochs)"
    );
    let abil_gen = cell(&doc, "gen", "ABIL-BC");
    assert!(abil_gen >= 0.5, "ABIL-BC success {abil_gen} on pickup gen");
    let abil_dt = cell(&doc, "basic", "ABIL-DT");
    assert!(
        abil_dt >= 0.6,
        "ABIL-DT success {abil_dt} on pickup basic (500 demos, 25 epochs)"
    );
    let abil_dt_gen = cell(&doc, "gen", "ABIL-DT");
    assert!(
        abil_dt_gen >= 0.5,
        "ABIL-DT success {abil_dt_gen} on pickup gen"
    );
    // ABIL's margin over the baselines on the generalisation variant, as in the paper.
    for base in ["BC", "DT"] {
        let b = cell(&doc, "gen", base);
        assert!(
            abil_gen > b + 0.2,
            "ABIL-BC {abil_gen} vs {base} {b} on pickup gen"
        );
    }

    // The checkpoint reproduces the report: the same 40 evaluation episodes (seed 0 + 1), replayed
    // from the saved weights by `abil record rollout`, succeed exactly as often.
    let ckpt = dir.path().join("checkpoints/pickup-seed0");
    for (agent, method) in [
        ("abil", "ABIL-BC"),
        ("abil-dt", "ABIL-DT"),
        ("bc", "BC"),
        ("dt", "DT"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_abil"))
            .args([
                "record", "rollout", "--task", "pickup", "--agent", agent, "--seed", "1",
            ])
            .args([
                "--episodes",
                "40",
                "--checkpoint",
                ckpt.to_str().unwrap(),
                "-o",
            ])
            .arg(dir.path().join(format!("{agent}.rrd")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let expected = (cell(&doc, "basic", method) * 40.0).round() as usize;
        let said = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(
            said.contains(&format!("{agent}: {expected}/40 episodes succeeded")),
            "{method}: report says {expected}/40, the checkpoint: {said}"
        );
    }

    // The folder says which KB trained it: loading it with another is an error naming both.
    let pickup = abil::catalogue::bundled("kbs/babyai/pickup.kb").unwrap();
    let put = abil::catalogue::bundled("kbs/babyai/put.kb").unwrap();
    assert!(abil::agent::checkpoint::load(&ckpt, &pickup).is_ok());
    let err = abil::agent::checkpoint::load(&ckpt, &put)
        .err()
        .expect("another KB must not load")
        .to_string();
    assert!(
        err.contains(&format!("`{}`", pickup.name))
            && err.contains(&format!("`{}`", put.name))
            && err.contains(&pickup.fingerprint())
            && err.contains(&put.fingerprint()),
        "{err}"
    );
    let m = abil::agent::checkpoint::manifest(&ckpt).unwrap();
    assert_eq!(m.format, abil::agent::checkpoint::FORMAT);
    std::fs::remove_file(ckpt.join("checkpoint.json")).unwrap();
    let err = abil::agent::checkpoint::load(&ckpt, &pickup)
        .err()
        .expect("a folder without its manifest must not load")
        .to_string();
    assert!(err.contains("checkpoint.json"), "{err}");
}

#[test]
fn the_same_seed_gives_identical_weights_and_reports() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let args = [
        "babyai",
        "--tasks",
        "pickup",
        "--demos",
        "60",
        "--episodes",
        "10",
        "--seeds",
        "4",
        "--checkpoints",
    ];
    let ra = table(&args, a.path());
    let rb = table(&args, b.path());
    for method in ["BC", "DT", "ABIL-BC", "ABIL-DT"] {
        for variant in ["basic", "gen"] {
            assert_eq!(cell(&ra, variant, method), cell(&rb, variant, method));
        }
    }
    assert_eq!(
        ra["runs"][0]["reports"][0]["grounding"],
        rb["runs"][0]["reports"][0]["grounding"]
    );
    // Fingerprints of every trained network's weights (burnpack files also hold parameter ids,
    // which differ between processes, so the weights are compared by value).
    let wa = &ra["runs"][0]["reports"][0]["weights"];
    assert_eq!(
        wa.as_array().unwrap()[0].as_array().unwrap().len(),
        5,
        "perception, BC, DT, ABIL-BC's and ABIL-DT's goto modules"
    );
    assert_eq!(wa, &rb["runs"][0]["reports"][0]["weights"]);
    for f in [
        "perception.bpk",
        "bc.bpk",
        "dt.bpk",
        "module-goto.bpk",
        "dt-module-goto.bpk",
    ] {
        assert!(
            std::fs::metadata(a.path().join("checkpoints/pickup-seed4").join(f))
                .unwrap()
                .len()
                > 1000
        );
    }
}

#[test]
fn zero_shot_unlock_runs_with_modules_from_the_training_mix() {
    let dir = tempfile::tempdir().unwrap();
    let doc = table(
        &[
            "babyai-zeroshot",
            "--demos",
            "100",
            "--episodes",
            "10",
            "--methods",
            "abil-bc,abil-dt",
            // Greedily: acting on a belief would train BC and DT as ABIL's fallbacks, and this
            // checkpoint is to have no baselines.
            "--acting",
            "greedy",
            "--checkpoints",
        ],
        dir.path(),
    );
    let cells = doc["runs"][0]["reports"][0]["cells"].as_array().unwrap();
    assert!(
        cells
            .iter()
            .any(|c| c["task"] == "unlock" && c["method"] == "ABIL-BC")
    );
    assert!(
        cells
            .iter()
            .any(|c| c["task"] == "unlock" && c["method"] == "ABIL-DT")
    );
    // On the mix's open half the agent starts holding the key: in `has-obj`, one of the KB's two
    // goals, with the episode going on. The policy goes on from there to the mission's door
    // (checkpoints without the baselines load; their BC and DT are reported missing).
    use abil::envs::babyai::state::ObjectState;
    use abil::envs::babyai::{Mission, Task, Variant};
    use abil::policy::Method;
    let kb = abil::catalogue::bundled("kbs/babyai/zeroshot-unlock.kb").unwrap();
    let trained =
        abil::agent::checkpoint::load(&dir.path().join("checkpoints/zeroshot-seed0"), &kb).unwrap();
    assert!(
        abil::policy::from_checkpoint::<abil::babyai::BabyAi>(&trained, Method::Bc, &kb).is_err()
    );
    let mut open_halves = 0;
    for i in 0..20 {
        let ep = abil::eval::episode::<abil::babyai::BabyAi>(Task::Zeroshot, Variant::Basic, 1, i);
        let Mission::Open { colour } = ep.mission else {
            continue;
        };
        open_halves += 1;
        let s = ObjectState::of(&ep.world);
        for method in [Method::AbilBc, Method::AbilDt] {
            let mut policy =
                abil::policy::from_checkpoint::<abil::babyai::BabyAi>(&trained, method, &kb)
                    .unwrap();
            let d = policy.act(&s, &ep.mission);
            assert_eq!(d.node.as_deref(), Some("has-obj"), "episode {i}");
            assert_eq!(d.operator.as_deref(), Some("goto(d)"), "episode {i}");
            let door = s
                .objects
                .iter()
                .find(|o| o.id as usize == d.objects[0])
                .unwrap();
            assert_eq!(door.kind(), Some(abil::envs::babyai::ObjType::Door));
            assert_eq!(door.code[1], colour.idx(), "episode {i}");
        }
    }
    assert!(open_halves > 3, "{open_halves} open halves in 20 episodes");
}

/// A DT policy reads the step before (its window), and `reset` forgets it: the same state after
/// another one gets other action probabilities than at an episode's start.
#[test]
fn a_dt_policy_reads_its_history_and_reset_forgets_it() {
    use abil::agent::modules::{BaselineHead, baseline_config, kb_actions};
    use abil::envs::babyai::state::ObjectState;
    use abil::envs::babyai::{Task, Variant};
    use abil::policy::{BcPolicy, Policy};
    let kb = abil::catalogue::bundled("kbs/babyai/pickup.kb").unwrap();
    let device = abil::nn::inference_device();
    let actions = kb_actions(&kb);
    let net = baseline_config(&kb, actions.len()).init_dt(&device);
    let mut bc = BcPolicy::new(&kb, BaselineHead::Dt(net), actions);
    let policy: &mut dyn Policy<abil::babyai::BabyAi> = &mut bc;
    let ep = abil::eval::episode::<abil::babyai::BabyAi>(Task::Pickup, Variant::Basic, 0, 0);
    let mut w = ep.world.clone();
    let s0 = ObjectState::of(&w);
    let first = policy.act(&s0, &ep.mission);
    w.step(first.action.unwrap());
    let s1 = ObjectState::of(&w);
    let with_history = policy.act(&s1, &ep.mission).probs;
    policy.reset();
    let fresh = policy.act(&s1, &ep.mission).probs;
    assert_ne!(with_history, fresh);
    policy.reset();
    assert_eq!(policy.act(&s1, &ep.mission).probs, fresh);
}

#[test]
fn a_zero_shot_study_added_to_the_manifest_runs_without_code() {
    // A user's copy of the BabyAI manifest with one more experiment, as data: train on Pickup,
    // evaluate on Goto with Pickup's KB (the same operators).
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(root.join("kbs/babyai/manifest.toml")).unwrap();
    text += r#"
[[experiment]]
name = "pickup-to-goto"
about = "train on Pickup, evaluate on Goto with Pickup's KB"
train = "pickup"
eval = [{ task = "goto", variant = "basic", kb = "pickup.kb" }]
"#;
    std::fs::create_dir_all(dir.path().join("kbs/babyai")).unwrap();
    std::fs::write(dir.path().join("kbs/babyai/manifest.toml"), text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_abil"))
        .args([
            "table",
            "pickup-to-goto",
            "--quick",
            "--demos",
            "40",
            "--episodes",
            "5",
            "--methods",
            "abil-bc",
            "-q",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("runs/table-pickup-to-goto/table.json")).unwrap(),
    )
    .unwrap();
    let report = &doc["runs"][0]["reports"][0];
    assert_eq!(report["task"], "pickup");
    let cells = report["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 1);
    assert_eq!(cells[0]["task"], "goto");
    assert_eq!(cells[0]["variant"], "basic");
    // Unknown experiments list the manifest's, the new one included.
    let o = Command::new(env!("CARGO_BIN_EXE_abil"))
        .args(["table", "nope"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("pickup-to-goto"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
