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

/// How an object's discrete parts (BabyAI's `(type, colour, state)`) index the embeddings and the
/// perception tables: part `k` has `rows[k]` embedding rows, at least 16 and one more than the
/// values the domain gives it; the last row of each is "unknown". A code is the parts in mixed
/// radix, part 0 most significant (BabyAI: `(type · 16 + colour) · 16 + state`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CodeLayout {
    pub rows: Vec<usize>,
}

impl CodeLayout {
    /// The layout for parts with these numbers of values.
    pub fn of(part_values: &[usize]) -> CodeLayout {
        CodeLayout {
            rows: part_values.iter().map(|&v| (v + 1).max(16)).collect(),
        }
    }
    /// How many codes there are.
    pub fn n_codes(&self) -> usize {
        self.rows.iter().product()
    }
    /// The code of these part values (a value past its part's range reads as unknown).
    pub fn index(&self, parts: impl IntoIterator<Item = usize>) -> usize {
        let mut parts = parts.into_iter();
        self.rows.iter().fold(0, |code, &rows| {
            code * rows + parts.next().unwrap_or(rows - 1).min(rows - 1)
        })
    }
    /// The code whose every part is unknown.
    pub fn unknown(&self) -> usize {
        self.index(self.rows.iter().map(|&r| r - 1))
    }
    /// Every part's "unknown" row: training teaches it that no learned predicate holds
    /// ([`crate::learn::perception`]); afterwards every part value the demos never showed is
    /// given its embedding ([`PerceptionNet::forget_unseen`]), so an unseen type reads as unknown
    /// instead of as whatever its random initial embedding says.
    pub fn unknown_row(&self, part: usize) -> usize {
        self.rows[part] - 1
    }
    /// Stride of part `k` in a code.
    fn stride(&self, k: usize) -> usize {
        self.rows[k + 1..].iter().product()
    }
}

/// Embedding width of each code part.
const PART_DIM: usize = 16;

/// Which values of each code part the training data showed (`seen[k][value]`).
pub type SeenParts = Vec<Vec<bool>>;

#[derive(Module, Debug)]
pub struct PerceptionNet {
    /// One embedding per code part.
    embeds: Vec<Embedding>,
    /// One linear head per code part, each with a logit per unary predicate.
    unary: Vec<Linear>,
    /// The authors' variant instead of the parts: one embedding row per whole code and one
    /// linear head, so every predicate reads the whole (type, colour, state) code and a code the
    /// demos never showed keeps its random row.
    whole: Option<(Embedding, Linear)>,
    nextto: Mlp,
}

impl PerceptionNet {
    /// `n_unary` learned unary predicates share the embeddings; each has one logit. The pairwise
    /// head reads two poses of `pose_dim` numbers each.
    /// With `whole`, one embedding of the whole code instead of one per part.
    pub fn new(
        n_unary: usize,
        layout: &CodeLayout,
        (pose_dim, whole): (usize, bool),
        device: &Device,
    ) -> PerceptionNet {
        if whole {
            return PerceptionNet {
                embeds: Vec::new(),
                unary: Vec::new(),
                whole: Some((
                    EmbeddingConfig::new(layout.n_codes(), PART_DIM).init(device),
                    LinearConfig::new(PART_DIM, n_unary.max(1)).init(device),
                )),
                nextto: Mlp::new(2 * pose_dim.max(1), 16, 1, device),
            };
        }
        let embeds = layout
            .rows
            .iter()
            .map(|&rows| EmbeddingConfig::new(rows, PART_DIM).init(device))
            .collect();
        let unary = layout
            .rows
            .iter()
            .map(|_| LinearConfig::new(PART_DIM, n_unary.max(1)).init(device))
            .collect();
        PerceptionNet {
            embeds,
            unary,
            whole: None,
            nextto: Mlp::new(2 * pose_dim.max(1), 16, 1, device),
        }
    }
    /// `codes: [M]` (of `layout`) → `[M, n_unary]` logits; column `j` reads the code parts
    /// `reads[j]` says (all of them where it says nothing).
    pub fn unary_logits(
        &self,
        codes: Tensor<1, Int>,
        reads: &[Vec<bool>],
        layout: &CodeLayout,
    ) -> Tensor<2> {
        let m = codes.dims()[0] as i64;
        if let Some((embed, head)) = &self.whole {
            return head.forward(
                embed
                    .forward(codes.reshape([m, 1]))
                    .reshape([m, PART_DIM as i64]),
            );
        }
        let device = codes.device();
        let n = reads.len().max(1);
        let part = |k: usize| {
            let mask: Vec<f32> = (0..n)
                .map(|j| {
                    reads
                        .get(j)
                        .map_or(true, |r| r.get(k).copied().unwrap_or(true))
                        as u8 as f32
                })
                .collect();
            let mask = Tensor::<2>::from_data(TensorData::new(mask, [1, n]), &device);
            let idx = codes
                .clone()
                .div_scalar(layout.stride(k) as i64)
                .remainder_scalar(layout.rows[k] as i64);
            self.unary[k].forward(
                self.embeds[k]
                    .forward(idx.reshape([m, 1]))
                    .reshape([m, PART_DIM as i64]),
            ) * mask
        };
        let mut out = part(0);
        for k in 1..self.embeds.len() {
            out = out + part(k);
        }
        out
    }
    /// Gives every part value `seen` marks false the embedding of its part's unknown row.
    pub fn forget_unseen(self, seen: &SeenParts) -> PerceptionNet {
        let forget = |e: Embedding, seen: &[bool]| {
            let weight = e.weight.map(|w| {
                let device = w.device();
                let [rows, cols] = w.dims();
                let mut v = super::to_vec(w);
                let unknown = (rows - 1) * cols;
                let row: Vec<f32> = v[unknown..unknown + cols].to_vec();
                for (r, _) in seen.iter().enumerate().take(rows).filter(|(_, s)| !**s) {
                    v[r * cols..(r + 1) * cols].copy_from_slice(&row);
                }
                Tensor::from_data(TensorData::new(v, [rows, cols]), &device)
            });
            Embedding { weight }
        };
        PerceptionNet {
            embeds: self
                .embeds
                .into_iter()
                .enumerate()
                .map(|(k, e)| forget(e, seen.get(k).map_or(&[][..], Vec::as_slice)))
                .collect(),
            ..self
        }
    }
    /// Whether this is the whole-code variant.
    pub fn is_whole_code(&self) -> bool {
        self.whole.is_some()
    }
    /// The pairwise head's weights, for reading one pair at a time.
    pub fn nextto_weights(&self) -> super::MlpWeights {
        self.nextto.weights()
    }
    /// `poses: [M, 2·pose_dim]`, two poses per row (BabyAI: x1, y1, x2, y2) → `[M, 1]` logits.
    pub fn nextto_logits(&self, poses: Tensor<2>) -> Tensor<2> {
        self.nextto.forward(poses)
    }
}

#[cfg(test)]
mod tests {
    use super::{CodeLayout, PerceptionNet};
    use burn::prelude::*;

    #[test]
    fn parts_read_only_their_part_and_the_whole_code_reads_everything() {
        // Two parts (type, colour); one predicate that reads the colour only.
        let layout = CodeLayout::of(&[3, 3]);
        let device = crate::nn::inference_device();
        let reads = vec![vec![false, true]];
        // Two codes of the same colour and different types.
        let codes = [layout.index([0, 2]), layout.index([1, 2])];
        let logits = |net: &PerceptionNet| {
            let c = Tensor::<1, Int>::from_data(
                TensorData::new(codes.iter().map(|&c| c as i64).collect::<Vec<_>>(), [2]),
                &device,
            );
            crate::nn::to_vec(net.unary_logits(c, &reads, &layout))
        };
        let parts = PerceptionNet::new(1, &layout, (2, false), &device);
        let whole = PerceptionNet::new(1, &layout, (2, true), &device);
        assert!(!parts.is_whole_code() && whole.is_whole_code());
        let p = logits(&parts);
        assert_eq!(p.len(), 2);
        assert_eq!(
            p[0], p[1],
            "the colour reads the colour: the type does not move it"
        );
        let w = logits(&whole);
        assert_eq!(w.len(), 2);
        assert_ne!(
            w[0], w[1],
            "one row per whole code: another type is another row"
        );
    }

    #[test]
    fn a_layout_numbers_codes_in_mixed_radix_with_an_unknown_row_per_part() {
        // BabyAI's (type, colour, state): 11, 6 and 3 values, 16 rows each.
        let babyai = CodeLayout::of(&[11, 6, 3]);
        assert_eq!(babyai.rows, vec![16, 16, 16]);
        assert_eq!(babyai.n_codes(), 4096);
        assert_eq!(babyai.index([5, 0, 2]), (5 * 16) * 16 + 2);
        assert_eq!(babyai.unknown(), (15 * 16 + 15) * 16 + 15);
        // A value past its part's range reads as unknown; a part with many values gets its rows.
        assert_eq!(babyai.index([40, 1, 1]), (15 * 16 + 1) * 16 + 1);
        let wide = CodeLayout::of(&[40, 2]);
        assert_eq!(wide.rows, vec![41, 16]);
        assert_eq!(wide.index([39, 1]), 39 * 16 + 1);
        assert_eq!(wide.unknown_row(0), 40);
    }
}
