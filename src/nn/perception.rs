//! The perception f: one object-level binary classifier per learned predicate. Unary predicates
//! read an embedding of each part of the object's `(type, colour, state)` code, only the parts the
//! domain says the predicate is about (`Predicate::reads`: a colour reads the colour, a type the
//! type, `is-open` the type and the state; PDSketch's `is-red = ??f(item-color)`), with a linear
//! head each; `nextto` reads the two poses through a small MLP.
//!
//! Reading only its part matters for abduction: a label abduction settles on for one object is
//! shared by every object with that part. With one embedding per whole code (the authors'), each
//! (type, colour) pair can settle on its own side of a symmetric KB: Put's "carry a to b or b to a"
//! leaves `is-ball` and `is-box` interchangeable, and a red ball may end up a box while a blue
//! ball stays a ball, so some scenes have two boxes and no ball.

use super::Mlp;
use burn::nn::{Embedding, EmbeddingConfig, Linear, LinearConfig};
use burn::prelude::*;

/// Codes are `(type, colour, state)` with each part below 16.
pub const N_CODES: usize = 16 * 16 * 16;

/// The embedding index of a code.
pub fn code_index(code: [u8; 3]) -> usize {
    let c = code.map(|x| x.min(15) as usize);
    (c[0] * 16 + c[1]) * 16 + c[2]
}

/// Embedding width of each code part.
const PART_DIM: usize = 16;

/// The part value that stands for "never seen in training" (real parts are below 11). Training
/// teaches it that no learned predicate holds ([`crate::learn::perception`]); afterwards every
/// part value the demos never showed is given its embedding ([`PerceptionNet::forget_unseen`]), so
/// an unseen type reads as unknown instead of as whatever its random initial embedding says.
pub const UNKNOWN_PART: u8 = 15;

/// Which values of each code part (type, colour, state) the training data showed.
pub type SeenParts = [[bool; 16]; 3];

#[derive(Module, Debug)]
pub struct PerceptionNet {
    embed_type: Embedding,
    embed_colour: Embedding,
    embed_state: Embedding,
    unary_type: Linear,
    unary_colour: Linear,
    unary_state: Linear,
    nextto: Mlp,
}

impl PerceptionNet {
    /// `n_unary` learned unary predicates share the embedding; each has one logit.
    pub fn new(n_unary: usize, device: &Device) -> PerceptionNet {
        PerceptionNet {
            embed_type: EmbeddingConfig::new(16, PART_DIM).init(device),
            embed_colour: EmbeddingConfig::new(16, PART_DIM).init(device),
            embed_state: EmbeddingConfig::new(16, PART_DIM).init(device),
            unary_type: LinearConfig::new(PART_DIM, n_unary.max(1)).init(device),
            unary_colour: LinearConfig::new(PART_DIM, n_unary.max(1)).init(device),
            unary_state: LinearConfig::new(PART_DIM, n_unary.max(1)).init(device),
            nextto: Mlp::new(4, 16, 1, device),
        }
    }
    /// `codes: [M]` embedding indices → `[M, n_unary]` logits; column `j` reads the code parts
    /// `reads[j]` (type, colour, state).
    pub fn unary_logits(&self, codes: Tensor<1, Int>, reads: &[[bool; 3]]) -> Tensor<2> {
        let m = codes.dims()[0] as i64;
        let device = codes.device();
        let n = reads.len().max(1);
        let part = |e: &Embedding, head: &Linear, idx: Tensor<1, Int>, k: usize| {
            let mask: Vec<f32> = (0..n)
                .map(|j| reads.get(j).map_or(1.0, |r| r[k] as u8 as f32))
                .collect();
            let mask = Tensor::<2>::from_data(TensorData::new(mask, [1, n]), &device);
            head.forward(e.forward(idx.reshape([m, 1])).reshape([m, PART_DIM as i64])) * mask
        };
        let t = part(
            &self.embed_type,
            &self.unary_type,
            codes.clone().div_scalar(256),
            0,
        );
        let c = part(
            &self.embed_colour,
            &self.unary_colour,
            codes.clone().div_scalar(16).remainder_scalar(16),
            1,
        );
        let s = part(
            &self.embed_state,
            &self.unary_state,
            codes.remainder_scalar(16),
            2,
        );
        t + c + s
    }
    /// Gives every part value `seen` marks false the embedding of [`UNKNOWN_PART`].
    pub fn forget_unseen(self, seen: &SeenParts) -> PerceptionNet {
        let forget = |e: Embedding, seen: &[bool; 16]| {
            let weight = e.weight.map(|w| {
                let device = w.device();
                let [rows, cols] = w.dims();
                let mut v = super::to_vec(w);
                let unknown = UNKNOWN_PART as usize * cols;
                let row: Vec<f32> = v[unknown..unknown + cols].to_vec();
                for (r, _) in seen.iter().enumerate().take(rows).filter(|(_, s)| !**s) {
                    v[r * cols..(r + 1) * cols].copy_from_slice(&row);
                }
                Tensor::from_data(TensorData::new(v, [rows, cols]), &device)
            });
            Embedding { weight }
        };
        PerceptionNet {
            embed_type: forget(self.embed_type, &seen[0]),
            embed_colour: forget(self.embed_colour, &seen[1]),
            embed_state: forget(self.embed_state, &seen[2]),
            ..self
        }
    }
    /// `poses: [M, 4]` as (x1, y1, x2, y2) → `[M, 1]` logits.
    pub fn nextto_logits(&self, poses: Tensor<2>) -> Tensor<2> {
        self.nextto.forward(poses)
    }
}
