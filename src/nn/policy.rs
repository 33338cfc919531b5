//! Behaviour networks. `BcNet`: the BC baseline, an NLM over the scene with the mission's goal
//! tokens, over the task's whole action set. `ModuleNet`: one ABIL behaviour module, a scene NLM
//! beside an NLM over the operator's bound objects, over the operator's action subset.

use super::{Nlm, matrix};
use burn::nn::{Embedding, EmbeddingConfig, Linear, LinearConfig};
use burn::prelude::*;

/// Robot features: x, y, dir and the carried object's code.
pub const ROBOT_DIM: usize = 6;
/// Object features: type, colour, state, x, y.
pub const ITEM_DIM: usize = 5;
/// Goal tokens per mission (the authors use two).
pub const GOAL_TOKENS: usize = 2;
const TOKEN_DIM: usize = 32;

/// A batch of scenes: robot `[B, 6]`, objects `[B, N, 5]` (padded by repeating an object, which
/// leaves max and min unchanged).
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
    pub fn new(n_tokens: usize, n_actions: usize, device: &Device) -> BcNet {
        BcNet {
            tokens: EmbeddingConfig::new(n_tokens + 1, TOKEN_DIM).init(device),
            nlm: Nlm::new(
                ROBOT_DIM + GOAL_TOKENS * TOKEN_DIM,
                ITEM_DIM,
                128,
                64,
                256,
                device,
            ),
            head: LinearConfig::new(128, n_actions).init(device),
        }
    }
    /// `goal: [B, 2]` token ids → `[B, n_actions]` logits.
    pub fn forward(&self, scene: SceneBatch, goal: Tensor<2, Int>) -> Tensor<2> {
        let b = scene.robot.dims()[0];
        let g = self
            .tokens
            .forward(goal)
            .reshape([b as i64, (GOAL_TOKENS * TOKEN_DIM) as i64]);
        let nullary = Tensor::cat(vec![scene.robot, g], 1);
        self.head.forward(self.nlm.forward(nullary, scene.items))
    }
}

#[derive(Module, Debug)]
pub struct ModuleNet {
    scene: Nlm,
    objects: Nlm,
    head: Linear,
}

impl ModuleNet {
    pub fn new(n_actions: usize, device: &Device) -> ModuleNet {
        ModuleNet {
            scene: Nlm::new(ROBOT_DIM, ITEM_DIM, 96, 64, 256, device),
            objects: Nlm::new(ROBOT_DIM, ITEM_DIM, 32, 32, 128, device),
            head: LinearConfig::new(96 + 32, n_actions).init(device),
        }
    }
    /// `bound: [B, K, 5]`, the operator's argument objects → `[B, n_actions]` logits.
    pub fn forward(&self, scene: SceneBatch, bound: Tensor<3>) -> Tensor<2> {
        let s = self.scene.forward(scene.robot.clone(), scene.items);
        let o = self.objects.forward(scene.robot, bound);
        self.head.forward(Tensor::cat(vec![s, o], 1))
    }
}

/// A scene batch from flat feature rows.
pub fn scene_batch(
    robot: Vec<f32>,
    items: Vec<f32>,
    b: usize,
    n: usize,
    device: &Device,
) -> SceneBatch {
    SceneBatch {
        robot: matrix(robot, b, ROBOT_DIM, device),
        items: super::cube(items, b, n, ITEM_DIM, device),
    }
}
