//! The composition root of the bundled data: the domains this build knows (their specs, from
//! `envs`) and the knowledge bases that ship in `kbs/`. Everything below takes a `DomainSpec` or a
//! resolved `KnowledgeBase` it is given; only this module, the CLI and the workbench list domains.

use crate::domain::DomainSpec;
use crate::kb::{KbError, KnowledgeBase};
use std::path::Path;

/// Every domain a KB may name.
pub fn domains() -> Vec<DomainSpec> {
    crate::envs::specs()
}

/// The KBs that ship with the program (`kbs/`), by path: the embedded defaults.
pub const BUNDLED: [(&str, &str); 7] = [
    (
        "kbs/babyai/gotosingle.kb",
        include_str!("../kbs/babyai/gotosingle.kb"),
    ),
    ("kbs/babyai/goto.kb", include_str!("../kbs/babyai/goto.kb")),
    (
        "kbs/babyai/pickup.kb",
        include_str!("../kbs/babyai/pickup.kb"),
    ),
    ("kbs/babyai/open.kb", include_str!("../kbs/babyai/open.kb")),
    ("kbs/babyai/put.kb", include_str!("../kbs/babyai/put.kb")),
    (
        "kbs/babyai/unlock.kb",
        include_str!("../kbs/babyai/unlock.kb"),
    ),
    (
        "kbs/babyai/zeroshot-unlock.kb",
        include_str!("../kbs/babyai/zeroshot-unlock.kb"),
    ),
];

/// Parses and validates KB source against the known domains; `file` names it in diagnostics.
pub fn parse_kb(text: &str, file: &str) -> Result<KnowledgeBase, KbError> {
    KnowledgeBase::from_source(text, file, &domains())
}

/// Reads, parses and validates a KB file against the known domains.
pub fn load_kb(path: &Path) -> Result<KnowledgeBase, KbError> {
    KnowledgeBase::load(path, &domains())
}

/// A bundled KB by its path under `kbs/` (e.g. `kbs/babyai/unlock.kb`).
pub fn bundled(path: &str) -> Option<KnowledgeBase> {
    BUNDLED
        .iter()
        .find(|(p, _)| *p == path)
        .and_then(|(p, text)| parse_kb(text, p).ok())
}

/// A KB file, or if there is none at `path`, the bundled KB of that name.
pub fn kb_file_or_bundled(path: &str) -> Result<KnowledgeBase, KbError> {
    match load_kb(Path::new(path)) {
        Ok(kb) => Ok(kb),
        Err(e) if Path::new(path).exists() => Err(e),
        Err(e) => bundled(path).ok_or(e),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_bundled_kb_is_valid() {
        for (p, text) in super::BUNDLED {
            if let Err(e) = super::parse_kb(text, p) {
                panic!("{e}");
            }
        }
    }
}
