//! The perception over image crops (the tabletop's 24 × 24 RGB per object): a small LeNet, two
//! 3 × 3 convolutions with ReLU and 2 × 2 max-pooling, a hidden layer and one logit per learned
//! unary predicate (the authors' `LeNetRGB32`, narrower).

use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

#[derive(Module, Debug)]
pub struct CropNet {
    c1: Conv2d,
    c2: Conv2d,
    pool: MaxPool2d,
    hidden: Linear,
    out: Linear,
}

const C1: usize = 8;
const C2: usize = 16;
const HIDDEN: usize = 64;

/// The side after two (3 × 3 valid convolution, 2 × 2 pooling) stages.
fn reduced(side: usize) -> usize {
    ((side.saturating_sub(2)) / 2).saturating_sub(2) / 2
}

impl CropNet {
    /// A net for square crops of `side` pixels with `heads` logits.
    pub fn new(side: usize, heads: usize, device: &Device) -> CropNet {
        let r = reduced(side).max(1);
        CropNet {
            c1: Conv2dConfig::new([3, C1], [3, 3]).init(device),
            c2: Conv2dConfig::new([C1, C2], [3, 3]).init(device),
            pool: MaxPool2dConfig::new([2, 2]).init(),
            hidden: LinearConfig::new(C2 * r * r, HIDDEN).init(device),
            out: LinearConfig::new(HIDDEN, heads.max(1)).init(device),
        }
    }

    /// `[n, 3, side, side]` crops in `[0, 1]` → `[n, heads]` logits.
    pub fn logits(&self, x: Tensor<4>) -> Tensor<2> {
        let x = self.pool.forward(relu(self.c1.forward(x)));
        let x = self.pool.forward(relu(self.c2.forward(x)));
        let [n, c, h, w] = x.dims();
        let x = x.reshape([n, c * h * w]);
        self.out.forward(relu(self.hidden.forward(x)))
    }
}

/// A trained [`CropNet`] read out as plain weights, for acting: its logits on one crop on the
/// CPU without burn (the same arithmetic, in the same order up to float rounding).
#[derive(Clone, Debug, PartialEq)]
pub struct CropWeights {
    side: usize,
    /// `[out, in, 3, 3]` and `[out]` per convolution.
    convs: [(Vec<f32>, Vec<f32>, usize, usize); 2],
    /// `[d_in, d_out]` row-major, then `[d_out]`.
    hidden: (Vec<f32>, Vec<f32>),
    out: (Vec<f32>, Vec<f32>),
}

impl CropNet {
    /// This net's weights, for [`CropWeights::logits`].
    pub fn weights(&self, side: usize) -> CropWeights {
        let v = |t: Tensor<1>| super::to_vec(t);
        let conv = |c: &Conv2d| {
            let [o, i, _, _] = c.weight.val().dims();
            let b = c.bias.as_ref().map_or(vec![0.0; o], |b| v(b.val()));
            (super::to_vec(c.weight.val()), b, i, o)
        };
        let lin = |l: &Linear| {
            let [_, o] = l.weight.val().dims();
            let b = l.bias.as_ref().map_or(vec![0.0; o], |b| v(b.val()));
            (super::to_vec(l.weight.val()), b)
        };
        CropWeights {
            side,
            convs: [conv(&self.c1), conv(&self.c2)],
            hidden: lin(&self.hidden),
            out: lin(&self.out),
        }
    }
}

impl CropWeights {
    /// The logits of one RGBA crop (`side × side`, 4 bytes a pixel; alpha dropped, as [`batch`]).
    pub fn logits(&self, rgba: &[u8]) -> Vec<f32> {
        let side = self.side;
        let plane = side * side;
        let mut x = vec![0f32; 3 * plane];
        for p in 0..plane.min(rgba.len() / 4) {
            for ch in 0..3 {
                x[ch * plane + p] = rgba[4 * p + ch] as f32 / 255.0;
            }
        }
        let mut h = side;
        for (w, b, cin, cout) in &self.convs {
            let (y, oh) = conv3_relu(&x, h, w, b, *cin, *cout);
            let (z, ph) = pool2(&y, oh, *cout);
            x = z;
            h = ph;
        }
        let dense = |x: &[f32], (w, b): &(Vec<f32>, Vec<f32>), relu: bool| {
            let d_out = b.len();
            let mut y = b.clone();
            for (i, &xi) in x.iter().enumerate() {
                if xi == 0.0 {
                    continue;
                }
                let row = &w[i * d_out..(i + 1) * d_out];
                for (yk, wk) in y.iter_mut().zip(row) {
                    *yk += xi * wk;
                }
            }
            if relu {
                y.iter_mut().for_each(|v| *v = v.max(0.0));
            }
            y
        };
        let hid = dense(&x, &self.hidden, true);
        dense(&hid, &self.out, false)
    }
}

/// A valid 3 × 3 convolution of `[cin, h, h]` with ReLU: `[cout, h − 2, h − 2]`.
fn conv3_relu(
    x: &[f32],
    h: usize,
    w: &[f32],
    b: &[f32],
    cin: usize,
    cout: usize,
) -> (Vec<f32>, usize) {
    let oh = h.saturating_sub(2);
    let mut y = vec![0f32; cout * oh * oh];
    for o in 0..cout {
        let out = &mut y[o * oh * oh..(o + 1) * oh * oh];
        out.iter_mut().for_each(|v| *v = b[o]);
        for i in 0..cin {
            let src = &x[i * h * h..(i + 1) * h * h];
            for ky in 0..3 {
                for kx in 0..3 {
                    let k = w[((o * cin + i) * 3 + ky) * 3 + kx];
                    for r in 0..oh {
                        let row = &src[(r + ky) * h + kx..(r + ky) * h + kx + oh];
                        for (v, s) in out[r * oh..(r + 1) * oh].iter_mut().zip(row) {
                            *v += k * s;
                        }
                    }
                }
            }
        }
        out.iter_mut().for_each(|v| *v = v.max(0.0));
    }
    (y, oh)
}

/// 2 × 2 max-pooling, stride 2, floor: `[c, h, h]` → `[c, h / 2, h / 2]`.
fn pool2(x: &[f32], h: usize, c: usize) -> (Vec<f32>, usize) {
    let ph = h / 2;
    let mut y = vec![0f32; c * ph * ph];
    for ch in 0..c {
        for r in 0..ph {
            for q in 0..ph {
                let at = |dr: usize, dq: usize| x[ch * h * h + (2 * r + dr) * h + 2 * q + dq];
                y[(ch * ph + r) * ph + q] = at(0, 0).max(at(0, 1)).max(at(1, 0)).max(at(1, 1));
            }
        }
    }
    (y, ph)
}

/// A batch of RGBA crops (`side × side`, row-major, 4 bytes a pixel) as a `[n, 3, side, side]`
/// tensor in `[0, 1]` (alpha dropped).
pub fn batch(crops: &[&[u8]], side: usize, device: &Device) -> Tensor<4> {
    let plane = side * side;
    let mut v = vec![0f32; crops.len() * 3 * plane];
    for (i, px) in crops.iter().enumerate() {
        for p in 0..plane.min(px.len() / 4) {
            for ch in 0..3 {
                v[(i * 3 + ch) * plane + p] = px[4 * p + ch] as f32 / 255.0;
            }
        }
    }
    Tensor::from_data(TensorData::new(v, [crops.len(), 3, side, side]), device)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batch_of_crops_gives_a_logit_per_head() {
        let device = crate::nn::inference_device();
        let net = CropNet::new(24, 5, &device);
        let red = vec![[255u8, 0, 0, 255]; 24 * 24].concat();
        let x = batch(&[&red, &red], 24, &device);
        assert_eq!(x.dims(), [2, 3, 24, 24]);
        assert_eq!(net.logits(x).dims(), [2, 5]);
    }

    #[test]
    fn the_read_out_weights_give_the_nets_own_logits() {
        let device = crate::nn::inference_device();
        let net = CropNet::new(24, 4, &device);
        let w = net.weights(24);
        let crops: Vec<Vec<u8>> = (0..3u32)
            .map(|k| {
                (0..24 * 24 * 4)
                    .map(|i| ((i as u32 * 37 + k * 101) % 251) as u8)
                    .collect()
            })
            .collect();
        let refs: Vec<&[u8]> = crops.iter().map(|c| &c[..]).collect();
        let z = crate::nn::to_vec(net.logits(batch(&refs, 24, &device)));
        for (k, c) in crops.iter().enumerate() {
            let mine = w.logits(c);
            for (a, b) in mine.iter().zip(&z[k * 4..(k + 1) * 4]) {
                assert!(
                    (a - b).abs() < 1e-4,
                    "{mine:?} against {:?}",
                    &z[k * 4..(k + 1) * 4]
                );
            }
        }
    }
}
