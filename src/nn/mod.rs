//! burn modules: the Neural Logic Machine encoder, the perception (one object-level classifier per
//! learned predicate), and the behaviour heads. The backend is chosen here, in one place.
//! Architecture invariant: modules see tensors and configs only; nothing here knows a KB or a task.

pub mod crops;
pub mod fused;
pub mod perception;
pub mod policy;

use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

/// The training device: burn's pure-Rust CPU backend with autodiff. The one place a backend is
/// named (a GPU backend would be chosen here behind a feature).
///
/// With the `gpu-wgpu` feature, `ABIL_DEVICE=wgpu` trains on the default wgpu adapter instead;
/// trained networks come back to the CPU (see [`inference_device`]) for readout and rollouts, which
/// are small batches where a GPU only adds latency.
pub fn device() -> Device {
    #[cfg(feature = "gpu-wgpu")]
    if std::env::var("ABIL_DEVICE").as_deref() == Ok("wgpu") {
        return Device::wgpu(burn::prelude::DeviceKind::DefaultDevice).autodiff();
    }
    Device::flex().autodiff()
}

/// Where trained networks run: the CPU.
pub fn inference_device() -> Device {
    Device::flex()
}

/// Seeds burn's weight initialisation. Flex keeps its RNG process-global, so seeded runs that must
/// match belong in separate processes (the tests spawn the binary).
pub fn seed(device: &Device, seed: u64) {
    device.seed(seed);
}

/// Linear → ReLU → Linear (Jacinle's `MLPLayer`).
#[derive(Module, Debug)]
pub struct Mlp {
    l1: Linear,
    l2: Linear,
}

impl Mlp {
    pub fn new(d_in: usize, d_hidden: usize, d_out: usize, device: &Device) -> Mlp {
        Mlp {
            l1: LinearConfig::new(d_in, d_hidden).init(device),
            l2: LinearConfig::new(d_hidden, d_out).init(device),
        }
    }
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        self.l2.forward(relu(self.l1.forward(x)))
    }
    /// The MLP on `[g; x_n]` for every object `n` (`g: [B, d0]`, `x: [B, N, d1]` → `[B, N, out]`)
    /// without building the broadcast input: `l1`'s rows for `g` are applied once per scene, not
    /// once per object. The same function as `forward` on the concatenation, at a fraction of the
    /// work when `d0` is the larger part (the baselines' goal tokens).
    pub fn forward_broadcast(&self, g: Tensor<2>, x: Tensor<3>) -> Tensor<3> {
        let [b, n, d1] = x.dims();
        let d0 = g.dims()[1];
        let w = self.l1.weight.val();
        let hidden = w.dims()[1];
        let mut hg = g.matmul(w.clone().slice([0..d0]));
        if let Some(bias) = &self.l1.bias {
            hg = hg + bias.val().unsqueeze_dim(0);
        }
        let hx = x
            .reshape([(b * n) as i64, d1 as i64])
            .matmul(w.slice([d0..d0 + d1]))
            .reshape([b as i64, n as i64, hidden as i64]);
        self.l2.forward(relu(hx + hg.unsqueeze_dim(1)))
    }
}

/// An [`Mlp`]'s weights as plain numbers, for evaluating one row at a time without tensors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MlpWeights {
    /// `[d_in, hidden]` row-major, then `[hidden]`.
    pub w1: Vec<f32>,
    pub b1: Vec<f32>,
    /// `[hidden, d_out]` row-major, then `[d_out]`.
    pub w2: Vec<f32>,
    pub b2: Vec<f32>,
}

impl MlpWeights {
    /// The MLP on one input row (`x.len()` = `d_in`).
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
        let hidden = self.b1.len();
        let mut h = self.b1.clone();
        for (i, &xi) in x.iter().enumerate() {
            for (j, hj) in h.iter_mut().enumerate() {
                *hj += xi * self.w1[i * hidden + j];
            }
        }
        let d_out = self.b2.len();
        let mut y = self.b2.clone();
        for (j, &hj) in h.iter().enumerate() {
            let hj = hj.max(0.0);
            for (k, yk) in y.iter_mut().enumerate() {
                *yk += hj * self.w2[j * d_out + k];
            }
        }
        y
    }
}

impl Mlp {
    /// The weights read out (a missing bias reads as zeros).
    pub fn weights(&self) -> MlpWeights {
        let bias = |l: &Linear| {
            l.bias
                .as_ref()
                .map_or_else(|| vec![0.0; l.weight.val().dims()[1]], |b| to_vec(b.val()))
        };
        MlpWeights {
            w1: to_vec(self.l1.weight.val()),
            b1: bias(&self.l1),
            w2: to_vec(self.l2.weight.val()),
            b2: bias(&self.l2),
        }
    }
}

/// One NLM layer with nullary and unary groups (breadth 1): the nullary input is the global vector
/// with the max and min over objects, the unary input each object with the global vector.
#[derive(Module, Debug)]
pub struct NlmLayer {
    nullary: Mlp,
    unary: Mlp,
}

impl NlmLayer {
    pub fn new(
        d0: usize,
        d1: usize,
        o0: usize,
        o1: usize,
        hidden: usize,
        device: &Device,
    ) -> NlmLayer {
        NlmLayer {
            nullary: Mlp::new(d0 + 2 * d1, hidden, o0, device),
            unary: Mlp::new(d0 + d1, hidden, o1, device),
        }
    }
    /// `g: [B, d0]`, `x: [B, N, d1]` → `([B, o0], [B, N, o1])`.
    pub fn forward(&self, g: Tensor<2>, x: Tensor<3>) -> (Tensor<2>, Tensor<3>) {
        let b = x.dims()[0];
        let mx = x.clone().max_dim(1).reshape([b as i64, -1]);
        let mn = x.clone().min_dim(1).reshape([b as i64, -1]);
        let g_in = Tensor::cat(vec![g.clone(), mx, mn], 1);
        (
            relu(self.nullary.forward(g_in)),
            relu(self.unary.forward_broadcast(g, x)),
        )
    }
}

/// A depth-2 Neural Logic Machine; its output is the last layer's nullary vector. The last layer
/// has only its nullary MLP: its unary outputs would feed nothing (Jacinle computes them and the
/// models drop them; here they would be half of the network's work).
#[derive(Module, Debug)]
pub struct Nlm {
    l1: NlmLayer,
    l2: Mlp,
}

impl Nlm {
    /// Inputs `(d0, d1)`, outputs `(o0, o1)` of the first layer and `o0` of the second, MLP hidden
    /// width `hidden`.
    pub fn new(d0: usize, d1: usize, o0: usize, o1: usize, hidden: usize, device: &Device) -> Nlm {
        Nlm {
            l1: NlmLayer::new(d0, d1, o0, o1, hidden, device),
            l2: Mlp::new(o0 + 2 * o1, hidden, o0, device),
        }
    }
    pub fn forward(&self, g: Tensor<2>, x: Tensor<3>) -> Tensor<2> {
        let (g, x) = self.l1.forward(g, x);
        let b = x.dims()[0] as i64;
        let mx = x.clone().max_dim(1).reshape([b, -1]);
        let mn = x.min_dim(1).reshape([b, -1]);
        relu(self.l2.forward(Tensor::cat(vec![g, mx, mn], 1)))
    }
}

/// `l` with the input rows `rows` of its weight (`[d_in, d_out]`) set to zero: those inputs then
/// contribute nothing.
fn zero_input_rows(l: Linear, rows: &[usize]) -> Linear {
    if rows.is_empty() {
        return l;
    }
    let weight = l.weight.map(|w| {
        let device = w.device();
        let [d_in, d_out] = w.dims();
        let mut v = to_vec(w);
        for &r in rows.iter().filter(|&&r| r < d_in) {
            v[r * d_out..(r + 1) * d_out].fill(0.0);
        }
        Tensor::from_data(TensorData::new(v, [d_in, d_out]), &device)
    });
    Linear { weight, ..l }
}

impl Nlm {
    /// Forgets the object-row inputs `unused` marks (by column of a `d1`-wide row, `d0` the
    /// nullary width before them): their weights in the first layer become zero, wherever the
    /// column enters (itself in the unary MLP, its max and min in the nullary one). Training
    /// never saw such a column non-zero (a colour the demos never showed, one-hot), so its
    /// weights are their random initial values; zeroed, an unseen value reads as no value, and
    /// nothing changes on what training saw.
    pub fn forget_unused(self, d0: usize, unused: &[bool]) -> Nlm {
        let d1 = unused.len();
        let cols: Vec<usize> = (0..d1).filter(|&j| unused[j]).collect();
        let unary: Vec<usize> = cols.iter().map(|&j| d0 + j).collect();
        let nullary: Vec<usize> = cols.iter().flat_map(|&j| [d0 + j, d0 + d1 + j]).collect();
        let NlmLayer {
            nullary: n,
            unary: u,
        } = self.l1;
        Nlm {
            l1: NlmLayer {
                nullary: Mlp {
                    l1: zero_input_rows(n.l1, &nullary),
                    l2: n.l2,
                },
                unary: Mlp {
                    l1: zero_input_rows(u.l1, &unary),
                    l2: u.l2,
                },
            },
            l2: self.l2,
        }
    }
    /// The width of the nullary input the first layer reads.
    pub fn nullary_width(&self, d1: usize) -> usize {
        self.l1.unary.l1.weight.dims()[0] - d1
    }
}

/// A `[rows, cols]` float tensor from row-major values.
pub fn matrix(values: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values, [rows, cols]), device)
}

/// A `[a, b, c]` float tensor from row-major values.
pub fn cube(values: Vec<f32>, a: usize, b: usize, c: usize, device: &Device) -> Tensor<3> {
    Tensor::from_data(TensorData::new(values, [a, b, c]), device)
}

/// Reads a tensor back as `f32`s.
pub fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .unwrap_or_default()
}

/// FNV-1a over every float parameter, in the module's field order: a fingerprint of the weights
/// for reports and reproducibility checks. Reading the parameters also materialises burn's lazily
/// initialised weights, so calling this right after construction fixes the draw order.
pub fn fingerprint<M: burn::module::Module>(m: &M) -> u64 {
    struct Fnv(u64);
    impl burn::module::ModuleVisitor for Fnv {
        fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
            for v in to_vec(p.val()) {
                for b in v.to_bits().to_le_bytes() {
                    self.0 ^= b as u64;
                    self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    m.visit(&mut h);
    h.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_mlp_s_weights_evaluate_a_row_as_its_tensors_do() {
        let device = inference_device();
        let mlp = Mlp::new(4, 16, 2, &device);
        let x = [0.5f32, -1.0, 3.0, 2.0];
        let want = to_vec(mlp.forward(matrix(x.to_vec(), 1, 4, &device)));
        let got = mlp.weights().forward(&x);
        assert_eq!(want.len(), got.len());
        for (a, b) in want.iter().zip(&got) {
            assert!((a - b).abs() < 1e-4, "{want:?} vs {got:?}");
        }
    }
}
