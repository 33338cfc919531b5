//! Checkpoints of a trained ABIL agent and its baselines: one folder with `perception.bpk`,
//! `bc.bpk`, `module-<operator>.bpk` (ABIL-BC) and, where DT heads were trained, `dt.bpk` and
//! `dt-module-<operator>.bpk` (ABIL-DT), all burnpack. The shapes come from the KB, so loading
//! needs the KB the agent was trained with; a missing or mismatched file is an error naming it.

use super::behaviour::{BaselineHead, Module, ModuleHead, kb_actions, token_vocab};
use super::perception::{Heads, Tables};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::perception::PerceptionNet;
use crate::nn::policy::{BcNet, DtNet, ModuleDtNet, ModuleNet};
use burn::module::Module as _;
use burn::prelude::*;
use std::path::{Path, PathBuf};

/// A trained agent, ready for `AbilPolicy` and `BcPolicy`.
pub struct Trained {
    pub tables: Tables,
    /// ABIL-BC's modules.
    pub modules: Vec<Module>,
    /// ABIL-DT's modules, if the folder has them.
    pub dt_modules: Option<Vec<Module>>,
    pub bc: BaselineHead,
    /// The DT baseline, if the folder has it.
    pub dt: Option<BaselineHead>,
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

/// What [`save`] writes: the perception, every method's networks.
pub struct Nets<'a> {
    pub perception: &'a PerceptionNet,
    /// Modules of ABIL-BC and of ABIL-DT (either may be empty).
    pub modules: &'a [Module],
    pub baselines: &'a [&'a BaselineHead],
}

fn module_file(m: &Module) -> String {
    match m.net {
        ModuleHead::Bc(_) => format!("module-{}.bpk", m.op),
        ModuleHead::Dt(_) => format!("dt-module-{}.bpk", m.op),
    }
}

/// Writes the networks under `dir` (created if needed).
pub fn save(dir: &Path, nets: &Nets) -> Result<(), CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let p = dir.join("perception.bpk");
    nets.perception
        .clone()
        .save_file(&p)
        .map_err(|e| file_err(&p, e))?;
    for b in nets.baselines {
        let r = match b {
            BaselineHead::Bc(n) => {
                let p = dir.join("bc.bpk");
                n.clone().save_file(&p).map_err(|e| file_err(&p, e))
            }
            BaselineHead::Dt(n) => {
                let p = dir.join("dt.bpk");
                n.clone().save_file(&p).map_err(|e| file_err(&p, e))
            }
        };
        r?;
    }
    for m in nets.modules {
        let p = dir.join(module_file(m));
        let r = match &m.net {
            ModuleHead::Bc(n) => n.clone().save_file(&p),
            ModuleHead::Dt(n) => n.clone().save_file(&p),
        };
        r.map_err(|e| file_err(&p, e))?;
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
    let n_tokens = token_vocab(kb).len();
    let p = dir.join("bc.bpk");
    let bc = BcNet::new(n_tokens, bc_actions.len(), &device)
        .try_load_file(&p)
        .map_err(|e| file_err(&p, e))?;
    let p = dir.join("dt.bpk");
    let dt = if p.exists() {
        Some(BaselineHead::Dt(
            DtNet::new(n_tokens, bc_actions.len(), 0.0, &device)
                .try_load_file(&p)
                .map_err(|e| file_err(&p, e))?,
        ))
    } else {
        None
    };
    let mut modules = Vec::new();
    let mut dt_modules = Vec::new();
    let ops = learned_ops(kb);
    for (op, actions) in &ops {
        let p = dir.join(format!("module-{op}.bpk"));
        let net = ModuleNet::new(actions.len(), &device)
            .try_load_file(&p)
            .map_err(|e| file_err(&p, e))?;
        modules.push(Module {
            op: op.clone(),
            actions: actions.clone(),
            net: ModuleHead::Bc(net),
        });
        let p = dir.join(format!("dt-module-{op}.bpk"));
        if p.exists() {
            let net = ModuleDtNet::new(actions.len(), 0.0, &device)
                .try_load_file(&p)
                .map_err(|e| file_err(&p, e))?;
            dt_modules.push(Module {
                op: op.clone(),
                actions: actions.clone(),
                net: ModuleHead::Dt(net),
            });
        }
    }
    Ok(Trained {
        tables,
        modules,
        dt_modules: (!ops.is_empty() && dt_modules.len() == ops.len()).then_some(dt_modules),
        bc: BaselineHead::Bc(bc),
        dt,
        bc_actions,
    })
}
