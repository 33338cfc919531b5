//! Behaviour networks. `BcNet`: the BC baseline, an NLM over the scene with the mission's goal
//! tokens, over the task's whole action set. `ModuleNet`: one ABIL behaviour module, a scene NLM
//! beside an NLM over the operator's bound objects, over the operator's action subset. `DtNet` and
//! `ModuleDtNet` put the same state encoders under a small Decision Transformer ([`DtHead`]).

use super::{Nlm, matrix};
use burn::config::Config;
use burn::nn::attention::generate_autoregressive_mask;
use burn::nn::transformer::{
    TransformerDecoder, TransformerDecoderConfig, TransformerDecoderInput, TransformerEncoder,
    TransformerEncoderConfig, TransformerEncoderInput,
};
use burn::nn::{Embedding, EmbeddingConfig, Linear, LinearConfig};
use burn::prelude::*;

/// The shape of a behaviour network: the widths of its scene (from the domain's scene spec), its
/// action set and, for the baselines, the mission's goal tokens.
#[derive(Config, Debug)]
pub struct BehaviourNetConfig {
    /// Width of the agent vector.
    pub agent_dim: usize,
    /// Width of one object row (discrete parts, then pose).
    pub item_dim: usize,
    pub n_actions: usize,
    /// Goal-token vocabulary of the baselines (token 0 is "none").
    #[config(default = 0)]
    pub n_tokens: usize,
    /// Goal tokens per mission (the baselines').
    #[config(default = 2)]
    pub goal_tokens: usize,
    /// Dropout of the DT heads.
    #[config(default = 0.0)]
    pub dropout: f64,
    /// Continuous numbers regressed beside the action logits (a pick and a place pose): the head
    /// gives `n_actions + action_values` outputs.
    #[config(default = 0)]
    pub action_values: usize,
}

impl BehaviourNetConfig {
    /// The head's width: the action logits, then the regressed numbers.
    pub fn n_outputs(&self) -> usize {
        self.n_actions + self.action_values
    }
}

impl BehaviourNetConfig {
    pub fn init_bc(&self, device: &Device) -> BcNet {
        BcNet::new(self, device)
    }
    pub fn init_dt(&self, device: &Device) -> DtNet {
        DtNet::new(self, device)
    }
    pub fn init_module(&self, device: &Device) -> ModuleNet {
        ModuleNet::new(self, device)
    }
    pub fn init_module_dt(&self, device: &Device) -> ModuleDtNet {
        ModuleDtNet::new(self, device)
    }
}
/// Width of one goal token's embedding. A mission has `goal_tokens` of them (one per mission
/// parameter of the KB, at least the authors' two), so the nets take that count.
const TOKEN_DIM: usize = 32;

/// A batch of scenes: robot `[B, agent_dim]`, objects `[B, N, item_dim]` (padded by repeating an
/// object, which leaves max and min unchanged).
pub struct SceneBatch {
    pub robot: Tensor<2>,
    pub items: Tensor<3>,
}

#[derive(Module, Debug)]
pub struct BcNet {
    tokens: Embedding,
    nlm: Nlm,
    head: Linear,
}

impl BcNet {
    fn new(c: &BehaviourNetConfig, device: &Device) -> BcNet {
        BcNet {
            tokens: EmbeddingConfig::new(c.n_tokens + 1, TOKEN_DIM).init(device),
            nlm: Nlm::new(
                c.agent_dim + c.goal_tokens * TOKEN_DIM,
                c.item_dim,
                128,
                64,
                256,
                device,
            ),
            head: LinearConfig::new(128, c.n_outputs()).init(device),
        }
    }
    /// `goal: [B, goal_tokens]` token ids → `[B, n_actions]` logits.
    pub fn forward(&self, scene: SceneBatch, goal: Tensor<2, Int>) -> Tensor<2> {
        let b = scene.robot.dims()[0];
        let g = self.tokens.forward(goal).reshape([b as i64, -1]);
        let nullary = Tensor::cat(vec![scene.robot, g], 1);
        self.head.forward(self.nlm.forward(nullary, scene.items))
    }
}

#[derive(Module, Debug)]
pub struct ModuleNet {
    scene: Nlm,
    objects: Nlm,
    head: Linear,
    /// The mission's goal tokens, read by the scene encoder, where the config has a vocabulary
    /// (a module that regresses a place must know which one the mission means; one whose
    /// arguments are its targets needs none, and has none).
    tokens: Option<Embedding>,
}

/// A module's goal-token embedding and its scene encoder's nullary width.
fn module_tokens(c: &BehaviourNetConfig, device: &Device) -> (Option<Embedding>, usize) {
    if c.n_tokens == 0 {
        return (None, c.agent_dim);
    }
    (
        Some(EmbeddingConfig::new(c.n_tokens + 1, TOKEN_DIM).init(device)),
        c.agent_dim + c.goal_tokens * TOKEN_DIM,
    )
}

/// The scene encoder's nullary input: the agent vector, then the goal tokens' embeddings when the
/// module reads them.
fn module_nullary(tokens: &Option<Embedding>, robot: Tensor<2>, goal: Tensor<2, Int>) -> Tensor<2> {
    match tokens {
        None => robot,
        Some(t) => {
            let b = robot.dims()[0];
            let g = t.forward(goal).reshape([b as i64, -1]);
            Tensor::cat(vec![robot, g], 1)
        }
    }
}

impl ModuleNet {
    fn new(c: &BehaviourNetConfig, device: &Device) -> ModuleNet {
        let (tokens, d0) = module_tokens(c, device);
        ModuleNet {
            scene: Nlm::new(d0, c.item_dim, 96, 64, 256, device),
            objects: Nlm::new(c.agent_dim, c.item_dim, 32, 32, 128, device),
            head: LinearConfig::new(96 + 32, c.n_outputs()).init(device),
            tokens,
        }
    }
    /// `bound: [B, K, item_dim]`, the operator's argument objects, `goal: [B, goal_tokens]` (read
    /// only by a module with a vocabulary) → `[B, n_outputs]`.
    pub fn forward(&self, scene: SceneBatch, bound: Tensor<3>, goal: Tensor<2, Int>) -> Tensor<2> {
        let g = module_nullary(&self.tokens, scene.robot.clone(), goal);
        let s = self.scene.forward(g, scene.items);
        let o = self.objects.forward(scene.robot, bound);
        self.head.forward(Tensor::cat(vec![s, o], 1))
    }
}

/// Forgets, in every object encoder of a behaviour network, the object-row columns training never
/// saw non-zero ([`Nlm::forget_unused`]).
pub trait ForgetUnused: Sized {
    fn forget_unused(self, unused: &[bool]) -> Self;
}

fn forget(nlm: Nlm, unused: &[bool]) -> Nlm {
    let d0 = nlm.nullary_width(unused.len());
    nlm.forget_unused(d0, unused)
}

impl ForgetUnused for BcNet {
    fn forget_unused(self, unused: &[bool]) -> Self {
        BcNet {
            nlm: forget(self.nlm, unused),
            ..self
        }
    }
}

impl ForgetUnused for ModuleNet {
    fn forget_unused(self, unused: &[bool]) -> Self {
        ModuleNet {
            scene: forget(self.scene, unused),
            objects: forget(self.objects, unused),
            ..self
        }
    }
}

impl ForgetUnused for DtNet {
    fn forget_unused(self, unused: &[bool]) -> Self {
        DtNet {
            nlm: forget(self.nlm, unused),
            ..self
        }
    }
}

impl ForgetUnused for ModuleDtNet {
    fn forget_unused(self, unused: &[bool]) -> Self {
        ModuleDtNet {
            scene: forget(self.scene, unused),
            objects: forget(self.objects, unused),
            ..self
        }
    }
}

/// A scene batch from flat feature rows: `b` robot rows and `b × n` object rows, their widths
/// read off the lengths.
pub fn scene_batch(
    robot: Vec<f32>,
    items: Vec<f32>,
    b: usize,
    n: usize,
    device: &Device,
) -> SceneBatch {
    let agent_dim = robot.len() / b.max(1);
    let item_dim = items.len() / (b * n).max(1);
    SceneBatch {
        robot: matrix(robot, b, agent_dim, device),
        items: super::cube(items, b, n, item_dim, device),
    }
}

/// Width of the Decision Transformer (the state embedding each encoder gives).
pub const DT_MODEL: usize = 128;
/// Steps of history the Decision Transformer sees (the authors' context length).
pub const DT_CONTEXT: usize = 2;

/// The Decision-Transformer head (digest §5.2): one encoder layer over the window's state
/// embeddings, one decoder layer over `[START, a_{t−1}, …]` that cross-attends to all of them,
/// d_model 128, one head, feed-forward 64, causal masks, no positional encoding, and a linear
/// readout per decoder position.
#[derive(Module, Debug)]
pub struct DtHead {
    encoder: TransformerEncoder,
    decoder: TransformerDecoder,
    /// Action tokens: 0 = START, `a + 1` for action `a`.
    tokens: Embedding,
    out: Linear,
}

impl DtHead {
    pub fn new(n_actions: usize, n_outputs: usize, dropout: f64, device: &Device) -> DtHead {
        DtHead {
            encoder: TransformerEncoderConfig::new(DT_MODEL, 64, 1, 1)
                .with_dropout(dropout)
                .init(device),
            decoder: TransformerDecoderConfig::new(DT_MODEL, 64, 1, 1)
                .with_dropout(dropout)
                .init(device),
            tokens: EmbeddingConfig::new(n_actions + 1, DT_MODEL).init(device),
            out: LinearConfig::new(DT_MODEL, n_outputs).init(device),
        }
    }
    /// `states: [B, T, 128]`, `prev: [B, T]` the action tokens before each step → logits of the
    /// last position, `[B, n_actions]`.
    pub fn forward(&self, states: Tensor<3>, prev: Tensor<2, Int>) -> Tensor<2> {
        let [b, t, _] = states.dims();
        let device = states.device();
        let mask = generate_autoregressive_mask(b, t, &device);
        let memory = self
            .encoder
            .forward(TransformerEncoderInput::new(states).mask_attn(mask.clone()));
        let target = self.tokens.forward(prev);
        let h = self
            .decoder
            .forward(TransformerDecoderInput::new(target, memory).target_mask_attn(mask));
        let last = h
            .slice([0..b, t - 1..t])
            .reshape([b as i64, DT_MODEL as i64]);
        self.out.forward(last)
    }
}

/// The DT baseline: `BcNet`'s state encoder (scene NLM with the goal tokens) under a [`DtHead`].
#[derive(Module, Debug)]
pub struct DtNet {
    tokens: Embedding,
    nlm: Nlm,
    dt: DtHead,
}

impl DtNet {
    fn new(c: &BehaviourNetConfig, device: &Device) -> DtNet {
        DtNet {
            tokens: EmbeddingConfig::new(c.n_tokens + 1, TOKEN_DIM).init(device),
            nlm: Nlm::new(
                c.agent_dim + c.goal_tokens * TOKEN_DIM,
                c.item_dim,
                DT_MODEL,
                64,
                256,
                device,
            ),
            dt: DtHead::new(c.n_actions, c.n_outputs(), c.dropout, device),
        }
    }
    /// `scene`: `B·T` scenes, window-major; `goal: [B·T, goal_tokens]`; `prev: [B, T]` → `[B, n_actions]`.
    pub fn forward(
        &self,
        scene: SceneBatch,
        goal: Tensor<2, Int>,
        prev: Tensor<2, Int>,
    ) -> Tensor<2> {
        let bt = scene.robot.dims()[0];
        let [b, t] = prev.dims();
        let g = self.tokens.forward(goal).reshape([bt as i64, -1]);
        let nullary = Tensor::cat(vec![scene.robot, g], 1);
        let states =
            self.nlm
                .forward(nullary, scene.items)
                .reshape([b as i64, t as i64, DT_MODEL as i64]);
        self.dt.forward(states, prev)
    }
}

/// ABIL-DT's module: `ModuleNet`'s two encoders (scene, bound objects) under a [`DtHead`].
#[derive(Module, Debug)]
pub struct ModuleDtNet {
    scene: Nlm,
    objects: Nlm,
    dt: DtHead,
    /// As [`ModuleNet`]'s.
    tokens: Option<Embedding>,
}

impl ModuleDtNet {
    fn new(c: &BehaviourNetConfig, device: &Device) -> ModuleDtNet {
        let (tokens, d0) = module_tokens(c, device);
        ModuleDtNet {
            tokens,
            scene: Nlm::new(d0, c.item_dim, 96, 64, 256, device),
            objects: Nlm::new(c.agent_dim, c.item_dim, 32, 32, 128, device),
            dt: DtHead::new(c.n_actions, c.n_outputs(), c.dropout, device),
        }
    }
    /// `scene`, `bound: [B·T, K, item_dim]`, `goal: [B·T, goal_tokens]` window-major; `prev: [B,
    /// T]` → `[B, n_outputs]`.
    pub fn forward(
        &self,
        scene: SceneBatch,
        bound: Tensor<3>,
        goal: Tensor<2, Int>,
        prev: Tensor<2, Int>,
    ) -> Tensor<2> {
        let [b, t] = prev.dims();
        let g = module_nullary(&self.tokens, scene.robot.clone(), goal);
        let s = self.scene.forward(g, scene.items);
        let o = self.objects.forward(scene.robot, bound);
        let states = Tensor::cat(vec![s, o], 1).reshape([b as i64, t as i64, DT_MODEL as i64]);
        self.dt.forward(states, prev)
    }
}
