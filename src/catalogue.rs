//! The composition root of the bundled data: the domains this build knows (their specs, from
//! `envs`) and the knowledge bases that ship in `kbs/`. Everything below takes a `DomainSpec` or a
//! resolved `KnowledgeBase` it is given; only this module, the CLI and the workbench list domains.

use crate::domain::DomainSpec;
use crate::domain::manifest::{Experiment, Manifest, ManifestError, TaskEntry};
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

/// Each domain's manifest of tasks and experiments, by path: the embedded defaults.
pub const MANIFESTS: [(&str, &str); 1] = [(
    "kbs/babyai/manifest.toml",
    include_str!("../kbs/babyai/manifest.toml"),
)];

/// Every domain's manifest: the file at its path when there is one (so an edit takes effect
/// without a rebuild), else the embedded copy.
pub fn manifests() -> Result<Vec<Manifest>, ManifestError> {
    MANIFESTS
        .iter()
        .map(|(path, text)| match std::fs::read_to_string(path) {
            Ok(t) => Manifest::parse(&t, path),
            Err(_) => Manifest::parse(text, path),
        })
        .collect()
}

/// A domain's manifest.
pub fn manifest(domain: &str) -> Result<Manifest, String> {
    let all = manifests().map_err(|e| e.to_string())?;
    let names: Vec<String> = all.iter().map(|m| m.domain.clone()).collect();
    all.into_iter().find(|m| m.domain == domain).ok_or_else(|| {
        format!(
            "no manifest for domain `{domain}` (have: {})",
            names.join(", ")
        )
    })
}

/// An experiment by name, with the manifest it is in; an unknown name lists every experiment.
pub fn experiment(name: &str) -> Result<(Manifest, Experiment), String> {
    let all = manifests().map_err(|e| e.to_string())?;
    let mut names = Vec::new();
    for m in all {
        if let Some(x) = m.experiment(name) {
            let x = x.clone();
            return Ok((m, x));
        }
        names.extend(m.experiments.iter().map(|x| x.name.clone()));
    }
    Err(format!(
        "unknown experiment `{name}` (available: {})",
        names.join(", ")
    ))
}

/// A task of a domain, from its manifest.
pub fn task(domain: &str, name: &str) -> Result<TaskEntry, String> {
    let m = manifest(domain)?;
    m.task(name).cloned().ok_or_else(|| {
        let names: Vec<&str> = m.tasks.iter().map(|t| t.name.as_str()).collect();
        format!("{}: no task `{name}` (have: {})", m.file, names.join(", "))
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_manifest_is_valid_and_its_kbs_are_bundled() {
        for m in super::manifests().unwrap() {
            for t in &m.tasks {
                assert!(super::bundled(&t.kb).is_some(), "{}: {}", m.file, t.kb);
            }
            for x in &m.experiments {
                for job in m.jobs(x, &[]).unwrap() {
                    for e in &job.evals {
                        assert!(super::bundled(&e.kb).is_some(), "{}: {}", m.file, e.kb);
                    }
                }
            }
        }
        assert!(
            super::experiment("nope")
                .unwrap_err()
                .contains("babyai-zeroshot")
        );
    }

    #[test]
    fn every_bundled_kb_is_valid() {
        for (p, text) in super::BUNDLED {
            if let Err(e) = super::parse_kb(text, p) {
                panic!("{e}");
            }
        }
    }
}
