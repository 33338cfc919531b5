//! Checkpoints of a trained ABIL agent and its baselines: one folder with `perception.bpk`,
//! `bc.bpk`, `module-<operator>.bpk` (ABIL-BC) and, where DT heads were trained, `dt.bpk` and
//! `dt-module-<operator>.bpk` (ABIL-DT), all burnpack. The shapes come from the KB, so loading
//! needs the KB the agent was trained with; a missing or mismatched file is an error naming it.

use super::behaviour::{BaselineHead, HeadKind, Module, ModuleHead, kb_actions, token_vocab};
use super::perception::{Heads, Tables};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::perception::PerceptionNet;
use crate::nn::policy::{BcNet, DtNet, ModuleDtNet, ModuleNet};
use burn::module::Module as _;
use std::path::{Path, PathBuf};

/// A trained agent, ready for `AbilPolicy` and `BcPolicy`.
pub struct Trained {
    pub tables: Tables,
    /// ABIL-BC's modules, if the folder has them.
    pub modules: Option<Vec<Module>>,
    /// ABIL-DT's modules, if the folder has them.
    pub dt_modules: Option<Vec<Module>>,
    /// The BC baseline, if the folder has it.
    pub bc: Option<BaselineHead>,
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
    let device = crate::nn::inference_device();
    let heads = Heads::of(kb).map_err(CheckpointError::Kb)?;
    let p = dir.join("perception.bpk");
    let pnet = PerceptionNet::new(heads.unary.len(), &device)
        .try_load_file(&p)
        .map_err(|e| file_err(&p, e))?;
    let tables = Tables::of(&pnet, &heads, &device);
    let bc_actions = kb_actions(kb);
    let n_tokens = token_vocab(kb).len();
    let p = dir.join("bc.bpk");
    let bc = if p.exists() {
        Some(BaselineHead::Bc(
            BcNet::new(n_tokens, bc_actions.len(), &device)
                .try_load_file(&p)
                .map_err(|e| file_err(&p, e))?,
        ))
    } else {
        None
    };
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
    let ops = learned_ops(kb);
    // One family of modules (ABIL-BC's `module-*`, ABIL-DT's `dt-module-*`): absent if none of its
    // files is there (that method was not trained), an error naming the file if only some are.
    let family = |prefix: &str, kind: HeadKind| -> Result<Option<Vec<Module>>, CheckpointError> {
        let paths: Vec<PathBuf> = ops
            .iter()
            .map(|(op, _)| dir.join(format!("{prefix}{op}.bpk")))
            .collect();
        if !ops.is_empty() && paths.iter().all(|p| !p.exists()) {
            return Ok(None);
        }
        ops.iter()
            .zip(&paths)
            .map(|((op, actions), p)| {
                if !p.exists() {
                    return Err(file_err(
                        p,
                        "missing: the folder has the other operators' modules of this method",
                    ));
                }
                let net = match kind {
                    HeadKind::Bc => ModuleHead::Bc(
                        ModuleNet::new(actions.len(), &device)
                            .try_load_file(p)
                            .map_err(|e| file_err(p, e))?,
                    ),
                    HeadKind::Dt => ModuleHead::Dt(
                        ModuleDtNet::new(actions.len(), 0.0, &device)
                            .try_load_file(p)
                            .map_err(|e| file_err(p, e))?,
                    ),
                };
                Ok(Module {
                    op: op.clone(),
                    actions: actions.clone(),
                    net,
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    };
    Ok(Trained {
        tables,
        modules: family("module-", HeadKind::Bc)?,
        dt_modules: family("dt-module-", HeadKind::Dt)?,
        bc,
        dt,
        bc_actions,
    })
}
