//! BabyAI's behaviour is pinned across refactors: the same seeds give byte-identical datasets and
//! the same quick table (every cell, grounding accuracy and weight fingerprint; timings aside) as
//! the run saved in `tests/fixtures/babyai/` before the domain interface was introduced.

use std::path::Path;
use std::process::Command;

fn abil(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_abil"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/babyai")
        .join(name)
}

/// The report without wall-clock timings (every key that names seconds) and without the paper's
/// numbers (the manifest's data, added to the cells after the saved runs).
fn without_timings(v: serde_json::Value) -> serde_json::Value {
    match v {
        serde_json::Value::Object(m) => serde_json::Value::Object(
            m.into_iter()
                // Loss curves came after the saved runs (two runs of one seed keep equal ones:
                // tests/learning.rs), and so did the product a report's fits ran on (`matmul`:
                // the fused run's test checks the CPU itself).
                .filter(|(k, _)| {
                    !k.contains("seconds") && k != "paper" && k != "fits" && k != "matmul"
                })
                .map(|(k, v)| (k, without_timings(v)))
                .collect(),
        ),
        serde_json::Value::Array(a) => {
            serde_json::Value::Array(a.into_iter().map(without_timings).collect())
        }
        v => v,
    }
}

#[test]
fn datasets_are_byte_identical_to_the_saved_ones() {
    let dir = tempfile::tempdir().unwrap();
    for (args, file) in [
        (
            vec![
                "--task",
                "pickup",
                "--variant",
                "basic",
                "--count",
                "40",
                "--seed",
                "3",
            ],
            "pickup-basic-40-seed3.abd",
        ),
        (
            vec![
                "--task",
                "put",
                "--variant",
                "gen",
                "--count",
                "40",
                "--seed",
                "5",
                "--fail-prob",
                "0.4",
            ],
            "put-gen-40-seed5-fail0.4.abd",
        ),
    ] {
        let out = dir.path().join(file);
        let mut a = vec!["demos"];
        a.extend(args);
        a.extend(["-q", "-o", out.to_str().unwrap()]);
        abil(&a);
        assert!(
            std::fs::read(&out).unwrap() == std::fs::read(fixture(file)).unwrap(),
            "{file} differs from the saved dataset"
        );
    }
}

/// The quick table with `trainer`, against its saved run.
fn quick_table_matches(trainer: &str, saved: &str) {
    let dir = tempfile::tempdir().unwrap();
    abil(&[
        "table",
        "babyai",
        "--quick",
        "--tasks",
        "pickup,put",
        "--demos",
        "120",
        "--episodes",
        "20",
        "--trainer",
        trainer,
        // As the saved runs acted (they were made before acting on a belief was the default).
        "--acting",
        "greedy",
        "-q",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]);
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let now = without_timings(read(&dir.path().join("table.json")));
    let saved = without_timings(read(&fixture(saved)));
    assert!(now["runs"].as_array().is_some_and(|r| !r.is_empty()));
    assert_eq!(
        now, saved,
        "the quick table with the {trainer} trainer changed"
    );
}

/// burn's autodiff trainer, the path before the fused passes: bit for bit the run saved before the
/// domain interface.
#[test]
fn the_quick_table_on_pickup_and_put_matches_the_saved_run() {
    quick_table_matches("autodiff", "quick-pickup-put.table.json");
}

/// The fused trainer (the default): its own saved run, fingerprints included. Its weights differ
/// from autodiff's in the last bits (the same function and gradients, summed in another order),
/// so its cells may differ by an episode or two at this size.
/// The saved run was made with `nn::fused`'s AVX-512 kernel; without AVX-512 the products go
/// through gemm, whose other summation order gives other last bits, so the comparison is skipped.
#[test]
fn the_quick_table_with_the_fused_trainer_matches_its_saved_run() {
    #[cfg(target_arch = "x86_64")]
    let avx512 = std::arch::is_x86_feature_detected!("avx512f");
    #[cfg(not(target_arch = "x86_64"))]
    let avx512 = false;
    if !avx512 {
        eprintln!("skipped: the saved fused run needs the AVX-512 kernel");
        return;
    }
    quick_table_matches("fused", "quick-pickup-put.fused.table.json");
}
