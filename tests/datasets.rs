//! Dataset files: deterministic, round-tripping, small, and a damaged file is a clear error naming
//! the file, never a panic.

use abil::babyai::{Task, Variant};
use abil::demos::{Dataset, DatasetError, GenConfig, generate};

fn make(task: Task, variant: Variant, count: usize, seed: u64) -> Dataset<abil::babyai::BabyAi> {
    generate(
        &GenConfig::new(task, variant, count, seed),
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap()
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn the_same_seed_gives_a_byte_identical_file_whatever_the_thread_count() {
    let one = with_threads(1, || make(Task::Unlock, Variant::Gen, 300, 42).to_bytes());
    let two = with_threads(2, || make(Task::Unlock, Variant::Gen, 300, 42).to_bytes());
    assert_eq!(one, two);
    let other = make(Task::Unlock, Variant::Gen, 300, 43).to_bytes();
    assert_ne!(one, other, "another seed gives other demos");
}

#[test]
fn a_saved_dataset_loads_back_equal_with_its_states() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("put.abd");
    let ds = make(Task::Put, Variant::Gen, 200, 1);
    ds.save(&path).unwrap();
    let back = <Dataset<abil::babyai::BabyAi>>::load(&path).unwrap();
    assert_eq!(back, ds);
    for d in &back.demos {
        let states = d.states();
        assert_eq!(states.len(), d.len() + 1);
        assert!(
            states.iter().all(|s| s.objects.len() == 24 + 3),
            "walls + ball + box + key"
        );
        assert_eq!(d.object_names().len(), 27);
    }
}

#[test]
fn a_thousand_demo_dataset_is_small() {
    let bytes = make(Task::Unlock, Variant::Gen, 1000, 0).to_bytes();
    assert!(bytes.len() < 20 * 1024 * 1024);
    assert!(bytes.len() < 400 * 1024, "{} bytes", bytes.len());
}

#[test]
fn every_truncation_of_a_file_is_an_error_naming_the_file() {
    let bytes = make(Task::Pickup, Variant::Basic, 20, 0).to_bytes();
    for cut in 0..bytes.len() {
        let err =
            <Dataset<abil::babyai::BabyAi>>::from_bytes(&bytes[..cut], "runs/x.abd").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("runs/x.abd: "), "cut {cut}: {msg}");
        assert!(
            matches!(
                err,
                DatasetError::Truncated { .. }
                    | DatasetError::Corrupt { .. }
                    | DatasetError::Foreign { .. }
            ),
            "cut {cut}: {msg}"
        );
    }
}

#[test]
fn a_flipped_byte_anywhere_is_detected() {
    let bytes = make(Task::Open, Variant::Basic, 10, 0).to_bytes();
    for i in 0..bytes.len() {
        let mut bad = bytes.clone();
        bad[i] ^= 0x10;
        assert!(
            <Dataset<abil::babyai::BabyAi>>::from_bytes(&bad, "f.abd").is_err(),
            "byte {i} flipped went unnoticed"
        );
    }
}

#[test]
fn a_foreign_file_or_another_version_is_named_as_such() {
    let err =
        <Dataset<abil::babyai::BabyAi>>::from_bytes(b"PK\x03\x04 a zip file", "a.zip").unwrap_err();
    assert!(matches!(err, DatasetError::Foreign { .. }), "{err}");
    assert!(err.to_string().contains("a.zip: not an ABIL dataset"));
    let mut bytes = make(Task::Open, Variant::Basic, 3, 0).to_bytes();
    bytes[8] = 9;
    let err = <Dataset<abil::babyai::BabyAi>>::from_bytes(&bytes, "old.abd").unwrap_err();
    assert!(err.to_string().contains("format version 9"), "{err}");
}
