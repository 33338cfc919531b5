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
}
