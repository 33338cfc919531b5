//! Helpers the learning tests share.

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
