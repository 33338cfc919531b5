//! The perception f: one object-level binary classifier per learned predicate. Unary predicates
//! read an embedding of the object's `(type, colour, state)` code (the authors' `IntEmbedding` with
//! a linear head per predicate); `nextto` reads the two poses through a small MLP.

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

#[derive(Module, Debug)]
pub struct PerceptionNet {
    embed: Embedding,
    unary: Linear,
    nextto: Mlp,
}

impl PerceptionNet {
    /// `n_unary` learned unary predicates share the embedding; each has one logit.
    pub fn new(n_unary: usize, device: &Device) -> PerceptionNet {
        PerceptionNet {
            embed: EmbeddingConfig::new(N_CODES, 32).init(device),
            unary: LinearConfig::new(32, n_unary.max(1)).init(device),
            nextto: Mlp::new(4, 16, 1, device),
        }
    }
    /// `codes: [M]` embedding indices → `[M, n_unary]` logits.
    pub fn unary_logits(&self, codes: Tensor<1, Int>) -> Tensor<2> {
        let m = codes.dims()[0];
        let e = self
            .embed
            .forward(codes.reshape([m as i64, 1]))
            .reshape([m as i64, 32]);
        self.unary.forward(e)
    }
    /// `poses: [M, 4]` as (x1, y1, x2, y2) → `[M, 1]` logits.
    pub fn nextto_logits(&self, poses: Tensor<2>) -> Tensor<2> {
        self.nextto.forward(poses)
    }
}
