//! Checkpoints of a trained ABIL agent and its baselines: one folder with `perception.bpk`,
//! `bc.bpk`, `module-<operator>.bpk` (ABIL-BC) and, where DT heads were trained, `dt.bpk` and
//! `dt-module-<operator>.bpk` (ABIL-DT), all burnpack. The shapes come from the KB, so loading
//! needs the KB the agent was trained with; a missing or mismatched file is an error naming it.
//! `checkpoint.json` says the folder's format version and the KB it was trained with (name and
//! fingerprint), so loading with another KB is an error naming both.

use super::modules::{
    BaselineHead, HeadKind, Module, ModuleHead, baseline_config, kb_actions, net_config,
};
use super::tables::{Heads, Tables};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::nn::perception::PerceptionNet;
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
    /// How the run that wrote the folder had its ABIL agents act: on a belief with these
    /// errors, or greedily (`None`, and every folder written before the record).
    pub belief: Option<BeliefErrors>,
}

/// The errors a belief assumes of the perception's readings (`abil table --acting filter`
/// estimates them from the training demos, without labels).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BeliefErrors {
    /// The probability that one reading is wrong.
    pub reading_error: f32,
    /// The probability that a reading is wrong in every state (errors that stay put).
    pub persistent_error: f32,
}

/// The format [`save`] writes and [`load`] reads.
pub const FORMAT: u32 = 1;
const MANIFEST: &str = "checkpoint.json";

/// What a checkpoint folder says of itself.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub format: u32,
    /// The KB the agent was trained with: its name and [`KnowledgeBase::fingerprint`].
    pub kb: String,
    pub kb_fingerprint: String,
    pub domain: String,
    /// The perception embeds whole object codes (the authors' variant) instead of their parts.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub perception_whole_code: bool,
    /// Where the perception reads crops (`crops.bpk`): their side and the predicate of each
    /// logit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crops: Option<CropsManifest>,
    /// How the run had its ABIL agents act, where on a belief ([`Trained::belief`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub belief: Option<BeliefErrors>,
}

/// The crop perception's shape, in a checkpoint's manifest.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CropsManifest {
    pub side: usize,
    pub heads: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error(transparent)]
    Kb(#[from] super::tables::HeadsError),
    #[error(
        "{}: trained with KB `{trained}` (fingerprint {trained_fingerprint}), not with the KB \
         given, `{given}` (fingerprint {given_fingerprint}); load it with the KB it was trained with",
        dir.display()
    )]
    KbMismatch {
        dir: PathBuf,
        trained: String,
        trained_fingerprint: String,
        given: String,
        given_fingerprint: String,
    },
}

fn file_err(path: &Path, e: impl std::fmt::Debug) -> CheckpointError {
    CheckpointError::File {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    }
}

/// The crop perception's weights, where there is one.
const CROPS_FILE: &str = "crops.bpk";

/// The KB's source beside the networks ([`save`] writes it).
pub const KB_FILE: &str = "kb.kb";

/// What [`save`] writes: the perception, every method's networks.
pub struct Nets<'a> {
    pub perception: &'a PerceptionNet,
    /// The crop perception, where the unary predicates read crops: its net, the predicate of
    /// each logit, and the crops' side.
    pub crops: Option<(&'a crate::nn::crops::CropNet, &'a [u16], usize)>,
    /// Modules of ABIL-BC and of ABIL-DT (either may be empty).
    pub modules: &'a [Module],
    pub baselines: &'a [&'a BaselineHead],
    /// How the run's ABIL agents acted, where on a belief.
    pub belief: Option<BeliefErrors>,
}

fn module_file(m: &Module) -> String {
    match m.net {
        ModuleHead::Bc(_) => format!("module-{}.bpk", m.op),
        ModuleHead::Dt(_) => format!("dt-module-{}.bpk", m.op),
    }
}

/// Writes the networks under `dir` (created if needed), with a manifest naming `kb`.
pub fn save(dir: &Path, kb: &KnowledgeBase, nets: &Nets) -> Result<(), CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let manifest = Manifest {
        format: FORMAT,
        kb: kb.name.clone(),
        kb_fingerprint: kb.fingerprint(),
        domain: kb.domain.clone(),
        perception_whole_code: nets.perception.is_whole_code(),
        crops: nets.crops.map(|(_, heads, side)| CropsManifest {
            side,
            heads: heads
                .iter()
                .map(|&p| kb.spec.predicates[p as usize].name.clone())
                .collect(),
        }),
        belief: nets.belief,
    };
    let p = dir.join(MANIFEST);
    let json = serde_json::to_string_pretty(&manifest).map_err(|e| file_err(&p, e))?;
    crate::fsio::write_atomic(&p, json.as_bytes()).map_err(|e| file_err(&p, e))?;
    // The KB itself, so the checkpoint can be replayed with the KB it was trained with (one
    // edited in the workbench and never saved, say).
    let p = dir.join(KB_FILE);
    crate::fsio::write_atomic(&p, kb.to_source().as_bytes()).map_err(|e| file_err(&p, e))?;
    let p = dir.join("perception.bpk");
    nets.perception
        .clone()
        .save_file(&p)
        .map_err(|e| file_err(&p, e))?;
    if let Some((net, _, _)) = nets.crops {
        let p = dir.join(CROPS_FILE);
        net.clone().save_file(&p).map_err(|e| file_err(&p, e))?;
    }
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

/// Reads a checkpoint folder's manifest; a missing one or another format is an error naming it.
pub fn manifest(dir: &Path) -> Result<Manifest, CheckpointError> {
    let p = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&p).map_err(|e| CheckpointError::File {
        path: p.clone(),
        message: format!(
            "cannot read ({e}): a checkpoint folder has one since format {FORMAT}; older \
             checkpoints must be trained again (`abil table … --checkpoints`)"
        ),
    })?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| CheckpointError::File {
        path: p.clone(),
        message: format!("not a checkpoint manifest: {e}"),
    })?;
    if m.format != FORMAT {
        return Err(CheckpointError::File {
            path: p,
            message: format!(
                "checkpoint format {}, this build reads format {FORMAT}",
                m.format
            ),
        });
    }
    Ok(m)
}

/// Loads what [`save`] wrote, for `kb` (the KB it was trained with).
pub fn load(dir: &Path, kb: &KnowledgeBase) -> Result<Trained, CheckpointError> {
    if !dir.is_dir() {
        return Err(file_err(dir, "not a checkpoint folder"));
    }
    let manifest = manifest(dir)?;
    if manifest.kb_fingerprint != kb.fingerprint() {
        return Err(CheckpointError::KbMismatch {
            dir: dir.to_path_buf(),
            trained: manifest.kb,
            trained_fingerprint: manifest.kb_fingerprint,
            given: kb.name.clone(),
            given_fingerprint: kb.fingerprint(),
        });
    }
    let device = crate::nn::inference_device();
    let heads = Heads::of(kb)?;
    let p = dir.join("perception.bpk");
    let pnet = PerceptionNet::new(
        heads.unary.len(),
        &heads.layout,
        (heads.pose_dim, manifest.perception_whole_code),
        &device,
    )
    .try_load_file(&p)
    .map_err(|e| file_err(&p, e))?;
    let mut tables = Tables::of(&pnet, &heads, &device);
    if let Some(c) = &manifest.crops {
        let p = dir.join(CROPS_FILE);
        let heads = c
            .heads
            .iter()
            .map(|name| {
                kb.spec
                    .predicate(name)
                    .map(|(i, _)| i as u16)
                    .ok_or_else(|| {
                        file_err(
                            &dir.join(MANIFEST),
                            format!("crop head `{name}` is not a predicate of the domain"),
                        )
                    })
            })
            .collect::<Result<Vec<u16>, _>>()?;
        let net = crate::nn::crops::CropNet::new(c.side, heads.len(), &device)
            .try_load_file(&p)
            .map_err(|e| file_err(&p, e))?;
        tables.crops = Some(super::tables::CropReader::of(&net, &heads, c.side));
    }
    let bc_actions = kb_actions(kb);
    let p = dir.join("bc.bpk");
    let bc = if p.exists() {
        Some(BaselineHead::Bc(
            baseline_config(kb, bc_actions.len())
                .init_bc(&device)
                .try_load_file(&p)
                .map_err(|e| file_err(&p, e))?,
        ))
    } else {
        None
    };
    let p = dir.join("dt.bpk");
    let dt = if p.exists() {
        Some(BaselineHead::Dt(
            baseline_config(kb, bc_actions.len())
                .init_dt(&device)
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
                        net_config(kb, actions.len())
                            .init_module(&device)
                            .try_load_file(p)
                            .map_err(|e| file_err(p, e))?,
                    ),
                    HeadKind::Dt => ModuleHead::Dt(
                        net_config(kb, actions.len())
                            .init_module_dt(&device)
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
        belief: manifest.belief,
    })
}
