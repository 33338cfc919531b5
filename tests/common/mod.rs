//! Helpers the learning tests share.

use std::path::Path;

/// Runs `abil table ARGS -q --out-dir OUT` from the crate root (one process per run: burn's flex
/// RNG is process-global) and reads the `table.json` it writes.
#[allow(dead_code)] // not every test file that shares these helpers trains
pub fn table(args: &[&str], out: &Path) -> serde_json::Value {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_abil"))
        .args(["table"])
        .args(args)
        .args(["-q", "--out-dir", out.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("table.json")).unwrap()).unwrap()
}

/// The success rate of `method` on `variant` in the first report of a `table.json`.
pub fn cell(doc: &serde_json::Value, variant: &str, method: &str) -> f64 {
    doc["runs"][0]["reports"][0]["cells"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["variant"] == variant && c["method"] == method)
        .unwrap_or_else(|| panic!("no {method} cell for {variant}"))["mean"]
        .as_f64()
        .unwrap()
}
