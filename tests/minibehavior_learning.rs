//! The household domain learned end to end through `abil table` (perception from abduced labels,
//! behaviour modules, the BC baseline), and its checkpoint replaying the report's cells.

use abil::envs::minibehavior::{MiniBehavior, Task, Variant};
use std::path::Path;
use std::process::Command;

mod common;
use common::cell;

#[test]
fn quick_training_on_the_printer_reaches_its_stated_success_and_its_checkpoint_replays_it() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_abil"))
        .args([
            "table",
            "minibehavior",
            "--quick",
            "--tasks",
            "installing-a-printer",
            "--demos",
            "200",
            "--episodes",
            "20",
            "--methods",
            "bc,abil-bc",
            "--checkpoints",
            "-q",
            "--out-dir",
        ])
        .arg(dir.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("table.json")).unwrap())
            .unwrap();
    let grounding = doc["runs"][0]["reports"][0]["grounding"][0]
        .as_f64()
        .unwrap();
    assert!(grounding >= 0.95, "grounding accuracy {grounding}");
    let (abil_basic, abil_gen) = (cell(&doc, "basic", "ABIL-BC"), cell(&doc, "gen", "ABIL-BC"));
    let bc_gen = cell(&doc, "gen", "BC");
    assert!(abil_basic >= 0.6, "ABIL-BC basic {abil_basic}");
    // The unseen distractor (a basket) throws BC off; the KB's binding keeps ABIL on the printer.
    assert!(
        abil_gen >= bc_gen + 0.2,
        "ABIL-BC gen {abil_gen} vs BC gen {bc_gen}"
    );
    // The paper's numbers come from the manifest.
    let paper = doc["runs"][0]["reports"][0]["cells"][0]["paper"].as_f64();
    assert!(paper.is_some_and(|p| p > 0.5), "{paper:?}");

    // The checkpoint, loaded with the task's KB, replays the report's evaluation episodes.
    let kb = abil::catalogue::bundled("kbs/minibehavior/installing-a-printer.kb").unwrap();
    let ckpt = dir.path().join("checkpoints/installing-a-printer-seed0");
    let trained = abil::agent::checkpoint::load(&ckpt, &kb).unwrap();
    // As the table acted: on a belief (the protocol's default), recorded in the checkpoint.
    assert!(trained.belief.is_some(), "the run acted on a belief");
    let avoid = abil::catalogue::manifest("minibehavior")
        .unwrap()
        .acting
        .avoid_repeats;
    assert!(avoid, "the household protocol avoids repeated actions");
    for variant in [Variant::Basic, Variant::Gen] {
        // Each agent as the run had it act (ABIL on its belief, the protocol's default, with the
        // errors the run estimated), and the manifest's `[acting]`.
        let mut policies: Vec<(&str, Box<dyn abil::policy::Policy<MiniBehavior> + '_>)> = vec![
            (
                "ABIL-BC",
                abil::policy::from_checkpoint(&trained, abil::policy::Method::AbilBc, &kb).unwrap(),
            ),
            (
                "BC",
                abil::policy::from_checkpoint(&trained, abil::policy::Method::Bc, &kb).unwrap(),
            ),
        ];
        for (_, p) in &mut policies {
            p.avoid_repeats(avoid);
        }
        for (method, mut policy) in policies {
            let r = abil::eval::evaluate::<MiniBehavior>(
                policy.as_mut(),
                Task::InstallingAPrinter,
                variant,
                20,
                1,
                30,
            );
            let expected = (cell(&doc, variant.name(), method) * 20.0).round() as usize;
            assert_eq!(r.successes, expected, "{method} {variant:?}");
        }
    }
    assert!(Path::new(&ckpt).join("checkpoint.json").exists());

    // The workbench's rollout viewer plays the same checkpoint, with its perception at hand for
    // the picked object and the KB node of every step for the graph.
    let mut viewer = abil::app::rollout::RolloutViewer::<MiniBehavior>::new(
        dir.path().join("recordings"),
        Task::InstallingAPrinter,
    );
    viewer.agent = abil::app::rollout::Agent::Learned(abil::policy::Method::AbilBc);
    viewer.checkpoint = ckpt.display().to_string();
    viewer.run();
    viewer.wait();
    assert!(viewer.error.is_none(), "{:?}", viewer.error);
    assert!(viewer.tables.is_some());
    let r = viewer.rollout.as_ref().unwrap();
    assert!(r.decisions.iter().all(|d| d.node.is_some()));
}
