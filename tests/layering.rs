//! The layering, as tidy tests (after rust-analyzer's): reads `src/` and fails when
//! - a module below the GUI and the Rerun logger imports egui, eframe, egui_plot or rerun;
//! - a generic module names a concrete domain in any spelling (`envs::babyai`, `"babyai"`,
//!   `BabyAi`, for every folder under `src/envs/`);
//! - a backend (`Device::flex`, `Device::wgpu`, `burn::backend`) is named outside `nn`;
//! - a task name of a bundled manifest appears as a string in generic code;
//! - the policies (`policy/`) or a trained agent's artefacts (`agent/`) import the training code
//!   (`learn`): acting needs no trainer.
//!
//! Composition roots may name everything: the CLI (`main.rs`, `cli/`), the catalogue of bundled
//! domains and tasks (`catalogue.rs`), the workbench (`app/`, but for its generic panels: the
//! inspector, the rollout viewer and their widgets) and the benchmarks (`bench.rs`).
//! Code under `#[cfg(test)]` is not read. Lines of comments are not read.
//!
//! `DEBT` lists the places that still break a rule, each with the rule: a fixed place must leave the
//! list (the test fails on a stale entry), a new violation fails at once.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Rule {
    GuiBelowGui,
    DomainInGenericCode,
    BackendOutsideNn,
    TaskNameInGenericCode,
    TrainingCodeInActing,
}

/// Known violations still to remove (rule, file under `src/`). Shrinks; never grows.
/// `eval::table` is the BabyAI tables' orchestrator (paper numbers, tasks).
const DEBT: &[(Rule, &str)] = &[];

/// Files (relative to `src/`, `/`-separated) of the composition roots.
fn is_root(rel: &str) -> bool {
    rel == "main.rs"
        || rel == "catalogue.rs"
        || rel == "bench.rs"
        || rel.starts_with("cli/")
        || (rel.starts_with("app/") && !is_generic_panel(rel))
        || rel == "lib.rs"
}

/// The workbench's panels that are written once for every domain (`app/domains.rs` lists the
/// domains they are shown for).
fn is_generic_panel(rel: &str) -> bool {
    rel.starts_with("app/inspector/")
        || rel == "app/rollout.rs"
        || rel == "app/widgets.rs"
        || rel == "app/kb_view.rs"
}

fn is_gui_layer(rel: &str) -> bool {
    rel.starts_with("app/")
        || rel.starts_with("record/")
        || rel == "main.rs"
        || rel.starts_with("cli/")
}

/// Every `.rs` file under `src`, with its path relative to `src` (`/`-separated).
fn rs_files_rel(src: &Path) -> Vec<(String, PathBuf)> {
    let mut files = Vec::new();
    rs_files(src, &mut files);
    files
        .into_iter()
        .map(|f| {
            let rel = f
                .strip_prefix(src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, f)
        })
        .collect()
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The code a rule reads: everything before the first `#[cfg(test)]`, without comment lines and
/// without trailing `//` comments outside strings (roughly: a `//` after the last quote).
fn code_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if t.starts_with("//") {
            continue;
        }
        let last_quote = line.rfind('"').map_or(0, |q| q + 1);
        let code = match line[last_quote..].find("//") {
            Some(c) => &line[..last_quote + c],
            None => line,
        };
        out.push((i + 1, code.to_string()));
    }
    out
}

/// Every violation in the tree rooted at `src` (a crate's `src/` folder), as (rule, file, line, text).
fn violations(src: &Path, task_names: &[String]) -> Vec<(Rule, String, usize, String)> {
    let mut domains: Vec<String> = Vec::new();
    if let Ok(rd) = std::fs::read_dir(src.join("envs")) {
        for e in rd {
            let p = e.unwrap().path();
            if p.is_dir() {
                domains.push(p.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    domains.sort();
    let mut out = Vec::new();
    for (rel, f) in rs_files_rel(src) {
        let text = std::fs::read_to_string(&f).unwrap();
        let in_domain = domains
            .iter()
            .any(|d| rel.starts_with(&format!("envs/{d}/")));
        let generic = !is_root(&rel) && !in_domain && rel != "envs/mod.rs";
        for (n, line) in code_lines(&text) {
            let mut hit = |rule: Rule| out.push((rule, rel.clone(), n, line.trim().to_string()));
            if !is_gui_layer(&rel)
                && ["egui", "eframe", "rerun"]
                    .iter()
                    .any(|c| line.contains(&format!("{c}::")) || line.contains(&format!("use {c}")))
            {
                hit(Rule::GuiBelowGui);
            }
            // Any spelling of the domain's name: `envs::babyai`, `"babyai"`, `BabyAiTrajectory`.
            let lower = line.to_lowercase();
            if generic && domains.iter().any(|d| lower.contains(d.as_str())) {
                hit(Rule::DomainInGenericCode);
            }
            if !rel.starts_with("nn/")
                && !rel.starts_with("cli/")
                && rel != "main.rs"
                && ["Device::flex", "Device::wgpu", "burn::backend"]
                    .iter()
                    .any(|b| line.contains(b))
            {
                hit(Rule::BackendOutsideNn);
            }
            if (rel.starts_with("policy/") || rel.starts_with("agent/"))
                && (line.contains("crate::learn") || line.contains("super::learn"))
            {
                hit(Rule::TrainingCodeInActing);
            }
            if generic
                && task_names.iter().any(|t| {
                    line.contains(&format!("\"{t}\"")) || line.contains(&format!("\"{t}-"))
                })
            {
                hit(Rule::TaskNameInGenericCode);
            }
        }
    }
    out
}

/// The task names of every bundled domain: the `.kb` file stems under `kbs/<domain>/`.
fn task_names(root: &Path) -> Vec<String> {
    let mut names = BTreeSet::new();
    for d in std::fs::read_dir(root.join("kbs")).unwrap() {
        let d = d.unwrap().path();
        if !d.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&d).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == "kb") {
                names.insert(f.file_stem().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    names.into_iter().collect()
}

#[test]
fn the_layering_holds_except_for_the_listed_debt() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = violations(&root.join("src"), &task_names(root));
    let debt: BTreeSet<(Rule, &str)> = DEBT.iter().copied().collect();
    let new: Vec<String> = found
        .iter()
        .filter(|(r, f, _, _)| !debt.contains(&(*r, f.as_str())))
        .map(|(r, f, n, l)| format!("src/{f}:{n}: {r:?}: {l}"))
        .collect();
    assert!(new.is_empty(), "layering violations:\n{}", new.join("\n"));
    let stale: Vec<String> = debt
        .iter()
        .filter(|(r, f)| !found.iter().any(|(r2, f2, _, _)| r2 == r && f2 == f))
        .map(|(r, f)| format!("{r:?} src/{f}"))
        .collect();
    assert!(
        stale.is_empty(),
        "fixed, so remove from DEBT in tests/layering.rs:\n{}",
        stale.join("\n")
    );
}

#[test]
fn a_planted_violation_of_each_rule_is_found() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    let write = |rel: &str, text: &str| {
        let p = src.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    write("envs/mod.rs", "pub mod toy;\n");
    write("envs/toy/mod.rs", "pub struct World;\n");
    write(
        "app/mod.rs",
        "use egui::Ui;\nuse crate::envs::toy::World;\n",
    );
    write(
        "policy/mod.rs",
        "// envs::toy in a comment is fine\nuse crate::envs::toy::World;\nfn f() -> &'static str { \"walk\" }\n",
    );
    write(
        "learn/mod.rs",
        "use eframe::App;\nfn d() { let _ = Device::flex(); }\n",
    );
    write("agent/mod.rs", "use crate::learn::perception::train;\n");
    write("nn/mod.rs", "fn d() { let _ = Device::flex(); }\n");
    write(
        "eval/mod.rs",
        "fn ok() {}\n#[cfg(test)]\nmod tests { use crate::envs::toy::World; }\n",
    );
    let mut found: Vec<(Rule, String, usize)> = violations(src, &["walk".to_string()])
        .into_iter()
        .map(|(r, f, n, _)| (r, f, n))
        .collect();
    found.sort();
    assert_eq!(
        found,
        vec![
            (Rule::GuiBelowGui, "learn/mod.rs".to_string(), 1),
            (Rule::DomainInGenericCode, "policy/mod.rs".to_string(), 2),
            (Rule::BackendOutsideNn, "learn/mod.rs".to_string(), 2),
            (Rule::TaskNameInGenericCode, "policy/mod.rs".to_string(), 3),
            (Rule::TrainingCodeInActing, "agent/mod.rs".to_string(), 1),
        ]
    );
}

/// What each top-level module imports (`crate::m` outside tests and comments), from `src`.
fn module_imports(src: &Path) -> std::collections::BTreeMap<String, BTreeSet<String>> {
    let mut out: std::collections::BTreeMap<String, BTreeSet<String>> = Default::default();
    for (rel, f) in rs_files_rel(src) {
        let module = rel
            .split('/')
            .next()
            .unwrap()
            .trim_end_matches(".rs")
            .to_string();
        if module == "main" || module == "lib" || module == "cli" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let entry = out.entry(module.clone()).or_default();
        for (_, line) in code_lines(&text) {
            let mut rest = line.as_str();
            while let Some(i) = rest.find("crate::") {
                rest = &rest[i + "crate::".len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                    .collect();
                if !name.is_empty() && name != module {
                    entry.insert(name);
                }
            }
        }
    }
    out
}

#[test]
fn the_dependency_table_in_architecture_md_is_true() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let section = doc
        .split("## Module dependencies")
        .nth(1)
        .expect("ARCHITECTURE.md has a `## Module dependencies` section");
    let mut table: std::collections::BTreeMap<String, BTreeSet<String>> = Default::default();
    for line in section.lines().skip_while(|l| !l.starts_with("| `")) {
        let Some(row) = line.strip_prefix("| `") else {
            break;
        };
        let (module, rest) = row.split_once('`').unwrap();
        let imports = rest.trim_matches(|c| c == ' ' || c == '|');
        table.insert(
            module.to_string(),
            imports
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty() && *s != "—")
                .map(String::from)
                .collect(),
        );
    }
    let actual = module_imports(&root.join("src"));
    let mut wrong = Vec::new();
    for (m, imports) in &actual {
        match table.get(m) {
            None => wrong.push(format!("`{m}` is not in the table")),
            Some(t) if t != imports => {
                let add: Vec<_> = imports.difference(t).collect();
                let drop: Vec<_> = t.difference(imports).collect();
                wrong.push(format!(
                    "`{m}`: imports {add:?} not listed, lists {drop:?} not imported"
                ));
            }
            _ => {}
        }
    }
    for m in table.keys().filter(|m| !actual.contains_key(*m)) {
        wrong.push(format!("`{m}` is in the table but not in src/"));
    }
    assert!(
        wrong.is_empty(),
        "ARCHITECTURE.md's dependency table:\n{}",
        wrong.join("\n")
    );
}
