//! Checkpoints of a trained ABIL agent and its BC baseline: one folder with `perception.bpk`,
//! `bc.bpk` and `module-<operator>.bpk` (burnpack). The shapes come from the KB, so loading needs
//! the KB the agent was trained with; a missing or mismatched file is an error naming it.

use super::behaviour::{Module, kb_actions, token_vocab};
use super::perception::{Heads, Tables};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::perception::PerceptionNet;
use crate::nn::policy::{BcNet, ModuleNet};
use burn::module::Module as _;
use burn::prelude::*;
use std::path::{Path, PathBuf};

/// A trained agent, ready for `AbilPolicy` and `BcPolicy`.
pub struct Trained {
    pub tables: Tables,
    pub modules: Vec<Module>,
    pub bc: BcNet,
    pub bc_actions: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    #[error("{0}")]
    Kb(String),
}

fn file_err(path: &Path, e: impl std::fmt::Debug) -> CheckpointError {
    CheckpointError::File {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    }
}

/// Writes the perception, the modules and the baseline under `dir` (created if needed).
pub fn save(
    dir: &Path,
    perception: &PerceptionNet,
    modules: &[Module],
    bc: &BcNet,
) -> Result<(), CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let p = dir.join("perception.bpk");
    perception
        .clone()
        .save_file(&p)
        .map_err(|e| file_err(&p, e))?;
    let p = dir.join("bc.bpk");
    bc.clone().save_file(&p).map_err(|e| file_err(&p, e))?;
    for m in modules {
        let p = dir.join(format!("module-{}.bpk", m.op));
        m.net.clone().save_file(&p).map_err(|e| file_err(&p, e))?;
    }
    Ok(())
}

/// Learned operator names and their action subsets, as the trainer builds modules.
fn learned_ops(kb: &KnowledgeBase) -> Vec<(String, Vec<String>)> {
    let mut ops: Vec<(String, Vec<String>)> = Vec::new();
    for e in &kb.edges {
        if let Behaviour::Learned { actions, .. } = &e.behaviour
            && !ops.iter().any(|(op, _)| *op == e.op)
        {
            ops.push((
                e.op.clone(),
                actions.iter().map(|(a, _)| a.clone()).collect(),
            ));
        }
    }
    ops
}

/// Loads what [`save`] wrote, for `kb`.
pub fn load(dir: &Path, kb: &KnowledgeBase) -> Result<Trained, CheckpointError> {
    if !dir.is_dir() {
        return Err(file_err(dir, "not a checkpoint folder"));
    }
    let device = Device::flex();
    let heads = Heads::of(kb).map_err(CheckpointError::Kb)?;
    let p = dir.join("perception.bpk");
    let pnet = PerceptionNet::new(heads.unary.len(), &device)
        .try_load_file(&p)
        .map_err(|e| file_err(&p, e))?;
    let tables = Tables::of(&pnet, &heads, &device);
    let bc_actions = kb_actions(kb);
    let p = dir.join("bc.bpk");
    let bc = BcNet::new(token_vocab(kb).len(), bc_actions.len(), &device)
        .try_load_file(&p)
        .map_err(|e| file_err(&p, e))?;
    let mut modules = Vec::new();
    for (op, actions) in learned_ops(kb) {
        let p = dir.join(format!("module-{op}.bpk"));
        let net = ModuleNet::new(actions.len(), &device)
            .try_load_file(&p)
            .map_err(|e| file_err(&p, e))?;
        modules.push(Module { op, actions, net });
    }
    Ok(Trained {
        tables,
        modules,
        bc,
        bc_actions,
    })
}
