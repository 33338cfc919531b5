//! The Decision Transformer's layers (burn's post-norm encoder and decoder layers with one head),
//! forward and backward over row-major buffers, in the conventions of `layers`.

use super::Params;
use super::layers::{Cursor, Linear, add_into};

/// Layer normalisation over rows of `d` (burn's: biased variance, ε inside the root).
#[derive(Clone, Copy, Debug)]
pub struct LayerNorm {
    gamma: usize,
    beta: usize,
    d: usize,
    eps: f32,
}

#[derive(Default, Clone)]
pub struct NormCache {
    xhat: Vec<f32>,
    rstd: Vec<f32>,
    pub out: Vec<f32>,
}

impl LayerNorm {
    pub fn take(c: &mut Cursor, d: usize) -> LayerNorm {
        LayerNorm {
            gamma: c.take(&[d]),
            beta: c.take(&[d]),
            d,
            eps: 1e-5,
        }
    }
    pub fn forward(&self, p: &Params, x: &[f32], c: &mut NormCache) {
        let d = self.d;
        let (gamma, beta) = (&p.values[self.gamma], &p.values[self.beta]);
        c.xhat.clear();
        c.rstd.clear();
        c.out.clear();
        for row in x.chunks_exact(d) {
            let mean = row.iter().sum::<f32>() / d as f32;
            let var = row.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / d as f32;
            let rstd = 1.0 / (var + self.eps).sqrt();
            c.rstd.push(rstd);
            for j in 0..d {
                let xh = (row[j] - mean) * rstd;
                c.xhat.push(xh);
                c.out.push(xh * gamma[j] + beta[j]);
            }
        }
    }
    /// The input's gradient from the output's.
    pub fn backward(&self, (p, g): (&Params, &mut Params), c: &NormCache, dy: &[f32]) -> Vec<f32> {
        let d = self.d;
        let gamma = &p.values[self.gamma];
        let mut dx = Vec::with_capacity(dy.len());
        let mut dgamma = vec![0.0; d];
        let mut dbeta = vec![0.0; d];
        for (r, dyr) in dy.chunks_exact(d).enumerate() {
            let xh = &c.xhat[r * d..(r + 1) * d];
            let mut m1 = 0.0;
            let mut m2 = 0.0;
            for j in 0..d {
                let dxh = dyr[j] * gamma[j];
                m1 += dxh;
                m2 += dxh * xh[j];
                dgamma[j] += dyr[j] * xh[j];
                dbeta[j] += dyr[j];
            }
            m1 /= d as f32;
            m2 /= d as f32;
            let rstd = c.rstd[r];
            for j in 0..d {
                dx.push((dyr[j] * gamma[j] - m1 - xh[j] * m2) * rstd);
            }
        }
        add_into(&mut g.values[self.gamma], &dgamma);
        add_into(&mut g.values[self.beta], &dbeta);
        dx
    }
}

/// One-head attention as burn's `MultiHeadAttention` with one head: `softmax(Q Kᵀ/√d) V` through
/// the output projection, `causal` masking the keys after each query.
#[derive(Clone, Copy, Debug)]
pub struct Attention {
    q: Linear,
    k: Linear,
    v: Linear,
    o: Linear,
    d: usize,
}

#[derive(Default, Clone)]
pub struct AttnCache {
    b: usize,
    t: usize,
    s: usize,
    causal: bool,
    qv: Vec<f32>,
    kv: Vec<f32>,
    vv: Vec<f32>,
    /// Weights `[b, t, s]`.
    w: Vec<f32>,
    ctx: Vec<f32>,
    pub out: Vec<f32>,
}

impl Attention {
    pub fn take(c: &mut Cursor, d: usize) -> Attention {
        Attention {
            q: Linear::take(c, d, d),
            k: Linear::take(c, d, d),
            v: Linear::take(c, d, d),
            o: Linear::take(c, d, d),
            d,
        }
    }
    /// `query: [b, t, d]`, `memory: [b, s, d]` → `cache.out: [b, t, d]`.
    pub fn forward(
        &self,
        p: &Params,
        query: &[f32],
        memory: &[f32],
        (b, t, s): (usize, usize, usize),
        causal: bool,
        c: &mut AttnCache,
    ) {
        let d = self.d;
        (c.b, c.t, c.s, c.causal) = (b, t, s, causal);
        self.q.forward(p, query, b * t, &mut c.qv);
        self.k.forward(p, memory, b * s, &mut c.kv);
        self.v.forward(p, memory, b * s, &mut c.vv);
        let scale = 1.0 / (d as f32).sqrt();
        c.w.clear();
        c.w.resize(b * t * s, 0.0);
        c.ctx.clear();
        c.ctx.resize(b * t * d, 0.0);
        for e in 0..b {
            for i in 0..t {
                let qi = &c.qv[(e * t + i) * d..(e * t + i + 1) * d];
                let keys = if causal { (i + 1).min(s) } else { s };
                let w = &mut c.w[(e * t + i) * s..(e * t + i + 1) * s];
                let mut max = f32::MIN;
                for (j, wj) in w.iter_mut().enumerate().take(keys) {
                    let kj = &c.kv[(e * s + j) * d..(e * s + j + 1) * d];
                    *wj = qi.iter().zip(kj).map(|(a, b)| a * b).sum::<f32>() * scale;
                    max = max.max(*wj);
                }
                let mut z = 0.0;
                for wj in w.iter_mut().take(keys) {
                    *wj = (*wj - max).exp();
                    z += *wj;
                }
                let ctx = &mut c.ctx[(e * t + i) * d..(e * t + i + 1) * d];
                for (j, wj) in w.iter_mut().enumerate().take(keys) {
                    *wj /= z;
                    let vj = &c.vv[(e * s + j) * d..(e * s + j + 1) * d];
                    for (x, &v) in ctx.iter_mut().zip(vj) {
                        *x += *wj * v;
                    }
                }
            }
        }
        self.o.forward(p, &c.ctx, b * t, &mut c.out);
    }
    /// From `dout`: the gradients of the query input and of the memory.
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        c: &AttnCache,
        query: &[f32],
        memory: &[f32],
        dout: &[f32],
    ) -> (Vec<f32>, Vec<f32>) {
        let (b, t, s, d) = (c.b, c.t, c.s, self.d);
        let mut dctx = Vec::new();
        self.o
            .backward((p, g), &c.ctx, dout, b * t, Some((&mut dctx, false)));
        let scale = 1.0 / (d as f32).sqrt();
        let mut dq = vec![0.0; b * t * d];
        let mut dk = vec![0.0; b * s * d];
        let mut dv = vec![0.0; b * s * d];
        let mut dw = vec![0.0; s];
        for e in 0..b {
            for i in 0..t {
                let keys = if c.causal { (i + 1).min(s) } else { s };
                let w = &c.w[(e * t + i) * s..(e * t + i + 1) * s];
                let dci = &dctx[(e * t + i) * d..(e * t + i + 1) * d];
                let mut dot = 0.0;
                for j in 0..keys {
                    let vj = &c.vv[(e * s + j) * d..(e * s + j + 1) * d];
                    dw[j] = dci.iter().zip(vj).map(|(a, b)| a * b).sum::<f32>();
                    dot += dw[j] * w[j];
                    let dvj = &mut dv[(e * s + j) * d..(e * s + j + 1) * d];
                    for (x, &a) in dvj.iter_mut().zip(dci) {
                        *x += w[j] * a;
                    }
                }
                let qi = &c.qv[(e * t + i) * d..(e * t + i + 1) * d];
                for j in 0..keys {
                    let ds = w[j] * (dw[j] - dot) * scale;
                    let kj = &c.kv[(e * s + j) * d..(e * s + j + 1) * d];
                    let dqi = &mut dq[(e * t + i) * d..(e * t + i + 1) * d];
                    for (x, &k) in dqi.iter_mut().zip(kj) {
                        *x += ds * k;
                    }
                    let dkj = &mut dk[(e * s + j) * d..(e * s + j + 1) * d];
                    for (x, &q) in dkj.iter_mut().zip(qi) {
                        *x += ds * q;
                    }
                }
            }
        }
        let mut dquery = Vec::new();
        self.q
            .backward((p, g), query, &dq, b * t, Some((&mut dquery, false)));
        let mut dmem = Vec::new();
        self.k
            .backward((p, g), memory, &dk, b * s, Some((&mut dmem, false)));
        self.v
            .backward((p, g), memory, &dv, b * s, Some((&mut dmem, true)));
        (dquery, dmem)
    }
}

/// Exact GELU, `x Φ(x)`.
fn gelu(x: f32) -> f32 {
    0.5 * x * (1.0 + libm::erff(x * std::f32::consts::FRAC_1_SQRT_2))
}

fn gelu_grad(x: f32) -> f32 {
    let cdf = 0.5 * (1.0 + libm::erff(x * std::f32::consts::FRAC_1_SQRT_2));
    let pdf = (-0.5 * x * x).exp() * 0.398_942_3;
    cdf + x * pdf
}

/// Position-wise feed-forward: Linear → GELU → Linear.
#[derive(Clone, Copy, Debug)]
pub struct FeedForward {
    inner: Linear,
    outer: Linear,
}

#[derive(Default, Clone)]
pub struct FfCache {
    pre: Vec<f32>,
    act: Vec<f32>,
    pub out: Vec<f32>,
}

impl FeedForward {
    pub fn take(c: &mut Cursor, d: usize, ff: usize) -> FeedForward {
        FeedForward {
            inner: Linear::take(c, d, ff),
            outer: Linear::take(c, ff, d),
        }
    }
    pub fn forward(&self, p: &Params, x: &[f32], r: usize, c: &mut FfCache) {
        self.inner.forward(p, x, r, &mut c.pre);
        c.act.clear();
        c.act.extend(c.pre.iter().map(|&v| gelu(v)));
        self.outer.forward(p, &c.act, r, &mut c.out);
    }
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        c: &FfCache,
        x: &[f32],
        dy: &[f32],
        r: usize,
    ) -> Vec<f32> {
        let mut da = Vec::new();
        self.outer
            .backward((p, g), &c.act, dy, r, Some((&mut da, false)));
        for (d, &u) in da.iter_mut().zip(&c.pre) {
            *d *= gelu_grad(u);
        }
        let mut dx = Vec::new();
        self.inner
            .backward((p, g), x, &da, r, Some((&mut dx, false)));
        dx
    }
}

fn sum(a: &[f32], b: &[f32]) -> Vec<f32> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

/// burn's post-norm `TransformerEncoderLayer`: `x₁ = LN₁(x + attn(x))`, `y = LN₂(x₁ + ff(x₁))`,
/// causal self-attention.
#[derive(Clone, Copy, Debug)]
pub struct EncoderLayer {
    attn: Attention,
    ff: FeedForward,
    norm_1: LayerNorm,
    norm_2: LayerNorm,
}

#[derive(Default, Clone)]
pub struct EncCache {
    attn: AttnCache,
    n1: NormCache,
    ff: FfCache,
    pub n2: NormCache,
}

impl EncoderLayer {
    pub fn take(c: &mut Cursor, d: usize, ff: usize) -> EncoderLayer {
        EncoderLayer {
            attn: Attention::take(c, d),
            ff: FeedForward::take(c, d, ff),
            norm_1: LayerNorm::take(c, d),
            norm_2: LayerNorm::take(c, d),
        }
    }
    pub fn forward(&self, p: &Params, x: &[f32], (b, t): (usize, usize), c: &mut EncCache) {
        self.attn.forward(p, x, x, (b, t, t), true, &mut c.attn);
        self.norm_1.forward(p, &sum(x, &c.attn.out), &mut c.n1);
        self.ff.forward(p, &c.n1.out, b * t, &mut c.ff);
        self.norm_2
            .forward(p, &sum(&c.n1.out, &c.ff.out), &mut c.n2);
    }
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        c: &EncCache,
        x: &[f32],
        dy: &[f32],
    ) -> Vec<f32> {
        let r = x.len() / self.norm_1.d;
        let dr2 = self.norm_2.backward((p, g), &c.n2, dy);
        let dff = self.ff.backward((p, g), &c.ff, &c.n1.out, &dr2, r);
        let dx1 = sum(&dr2, &dff);
        let dr1 = self.norm_1.backward((p, g), &c.n1, &dx1);
        let (dq, dm) = self.attn.backward((p, g), &c.attn, x, x, &dr1);
        dr1.iter()
            .zip(&dq)
            .zip(&dm)
            .map(|((a, b), c)| a + b + c)
            .collect()
    }
}

/// burn's post-norm `TransformerDecoderLayer`: causal self-attention (`LN₁`), cross-attention to
/// the memory without a mask (`LN₂`), feed-forward (`LN₃`).
#[derive(Clone, Copy, Debug)]
pub struct DecoderLayer {
    cross: Attention,
    own: Attention,
    ff: FeedForward,
    norm_1: LayerNorm,
    norm_2: LayerNorm,
    norm_3: LayerNorm,
}

#[derive(Default, Clone)]
pub struct DecCache {
    own: AttnCache,
    n1: NormCache,
    cross: AttnCache,
    n2: NormCache,
    ff: FfCache,
    pub n3: NormCache,
}

impl DecoderLayer {
    pub fn take(c: &mut Cursor, d: usize, ff: usize) -> DecoderLayer {
        DecoderLayer {
            cross: Attention::take(c, d),
            own: Attention::take(c, d),
            ff: FeedForward::take(c, d, ff),
            norm_1: LayerNorm::take(c, d),
            norm_2: LayerNorm::take(c, d),
            norm_3: LayerNorm::take(c, d),
        }
    }
    pub fn forward(
        &self,
        p: &Params,
        target: &[f32],
        memory: &[f32],
        (b, t): (usize, usize),
        c: &mut DecCache,
    ) {
        self.own
            .forward(p, target, target, (b, t, t), true, &mut c.own);
        self.norm_1.forward(p, &sum(target, &c.own.out), &mut c.n1);
        self.cross
            .forward(p, &c.n1.out, memory, (b, t, t), false, &mut c.cross);
        self.norm_2
            .forward(p, &sum(&c.n1.out, &c.cross.out), &mut c.n2);
        self.ff.forward(p, &c.n2.out, b * t, &mut c.ff);
        self.norm_3
            .forward(p, &sum(&c.n2.out, &c.ff.out), &mut c.n3);
    }
    /// From the output's gradient: the target's and the memory's.
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        c: &DecCache,
        target: &[f32],
        memory: &[f32],
        dy: &[f32],
    ) -> (Vec<f32>, Vec<f32>) {
        let r = target.len() / self.norm_1.d;
        let dr3 = self.norm_3.backward((p, g), &c.n3, dy);
        let dff = self.ff.backward((p, g), &c.ff, &c.n2.out, &dr3, r);
        let dy2 = sum(&dr3, &dff);
        let dr2 = self.norm_2.backward((p, g), &c.n2, &dy2);
        let (dq, dmem) = self
            .cross
            .backward((p, g), &c.cross, &c.n1.out, memory, &dr2);
        let dy1 = sum(&dr2, &dq);
        let dr1 = self.norm_1.backward((p, g), &c.n1, &dy1);
        let (dq, dk) = self.own.backward((p, g), &c.own, target, target, &dr1);
        let dt = dr1
            .iter()
            .zip(&dq)
            .zip(&dk)
            .map(|((a, b), c)| a + b + c)
            .collect();
        (dt, dmem)
    }
}
