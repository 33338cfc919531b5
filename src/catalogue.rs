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
pub const BUNDLED: [(&str, &str); 26] = [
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
    (
        "kbs/minibehavior/installing-a-printer.kb",
        include_str!("../kbs/minibehavior/installing-a-printer.kb"),
    ),
    (
        "kbs/minibehavior/opening-packages.kb",
        include_str!("../kbs/minibehavior/opening-packages.kb"),
    ),
    (
        "kbs/minibehavior/making-tea.kb",
        include_str!("../kbs/minibehavior/making-tea.kb"),
    ),
    (
        "kbs/minibehavior/moving-boxes-to-storage.kb",
        include_str!("../kbs/minibehavior/moving-boxes-to-storage.kb"),
    ),
    (
        "kbs/minibehavior/cleaning-a-car.kb",
        include_str!("../kbs/minibehavior/cleaning-a-car.kb"),
    ),
    (
        "kbs/minibehavior/throwing-away-leftovers.kb",
        include_str!("../kbs/minibehavior/throwing-away-leftovers.kb"),
    ),
    (
        "kbs/minibehavior/putting-away-dishes.kb",
        include_str!("../kbs/minibehavior/putting-away-dishes.kb"),
    ),
    (
        "kbs/minibehavior/sorting-books.kb",
        include_str!("../kbs/minibehavior/sorting-books.kb"),
    ),
    (
        "kbs/minibehavior/laying-wood-floors.kb",
        include_str!("../kbs/minibehavior/laying-wood-floors.kb"),
    ),
    (
        "kbs/minibehavior/watering-houseplants.kb",
        include_str!("../kbs/minibehavior/watering-houseplants.kb"),
    ),
    (
        "kbs/minibehavior/cleaning-shoes.kb",
        include_str!("../kbs/minibehavior/cleaning-shoes.kb"),
    ),
    (
        "kbs/minibehavior/collect-misplaced-items.kb",
        include_str!("../kbs/minibehavior/collect-misplaced-items.kb"),
    ),
    (
        "kbs/minibehavior/organizing-file-cabinet.kb",
        include_str!("../kbs/minibehavior/organizing-file-cabinet.kb"),
    ),
    (
        "kbs/tabletop/packing-5shapes.kb",
        include_str!("../kbs/tabletop/packing-5shapes.kb"),
    ),
    (
        "kbs/tabletop/packing-20shapes.kb",
        include_str!("../kbs/tabletop/packing-20shapes.kb"),
    ),
    (
        "kbs/tabletop/place-red-in-green.kb",
        include_str!("../kbs/tabletop/place-red-in-green.kb"),
    ),
    (
        "kbs/tabletop/blocks-in-bowls.kb",
        include_str!("../kbs/tabletop/blocks-in-bowls.kb"),
    ),
    (
        "kbs/tabletop/separating-20piles.kb",
        include_str!("../kbs/tabletop/separating-20piles.kb"),
    ),
    (
        "kbs/tabletop/assembling-kits.kb",
        include_str!("../kbs/tabletop/assembling-kits.kb"),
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
pub const MANIFESTS: [(&str, &str); 3] = [
    (
        "kbs/babyai/manifest.toml",
        include_str!("../kbs/babyai/manifest.toml"),
    ),
    (
        "kbs/minibehavior/manifest.toml",
        include_str!("../kbs/minibehavior/manifest.toml"),
    ),
    (
        "kbs/tabletop/manifest.toml",
        include_str!("../kbs/tabletop/manifest.toml"),
    ),
];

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

/// What the catalogue does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CatalogueError {
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error("no manifest for domain `{domain}` (have: {})", .have.join(", "))]
    NoDomain { domain: String, have: Vec<String> },
    #[error("unknown experiment `{name}` (available: {})", .available.join(", "))]
    NoExperiment {
        name: String,
        available: Vec<String>,
    },
    #[error("{file}: no task `{name}` (have: {})", .have.join(", "))]
    NoTask {
        file: String,
        name: String,
        have: Vec<String>,
    },
}

/// A domain's manifest.
pub fn manifest(domain: &str) -> Result<Manifest, CatalogueError> {
    let all = manifests()?;
    let have: Vec<String> = all.iter().map(|m| m.domain.clone()).collect();
    all.into_iter()
        .find(|m| m.domain == domain)
        .ok_or_else(|| CatalogueError::NoDomain {
            domain: domain.to_string(),
            have,
        })
}

/// An experiment by name, with the manifest it is in; an unknown name lists every experiment.
pub fn experiment(name: &str) -> Result<(Manifest, Experiment), CatalogueError> {
    let mut available = Vec::new();
    for m in manifests()? {
        if let Some(x) = m.experiment(name) {
            let x = x.clone();
            return Ok((m, x));
        }
        available.extend(m.experiments.iter().map(|x| x.name.clone()));
    }
    Err(CatalogueError::NoExperiment {
        name: name.to_string(),
        available,
    })
}

/// A task of a domain, from its manifest.
pub fn task(domain: &str, name: &str) -> Result<TaskEntry, CatalogueError> {
    let m = manifest(domain)?;
    m.task(name).cloned().ok_or_else(|| CatalogueError::NoTask {
        file: m.file.clone(),
        name: name.to_string(),
        have: m.tasks.iter().map(|t| t.name.clone()).collect(),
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
        let e = super::experiment("nope").unwrap_err().to_string();
        assert!(
            e.contains("unknown experiment `nope`") && e.contains("babyai-zeroshot"),
            "{e}"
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
