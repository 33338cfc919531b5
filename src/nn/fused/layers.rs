//! The layers, forward and backward over row-major buffers. Each forward keeps what its backward
//! needs in a cache; a backward adds its parameters' gradients into `g` and returns (or adds to) the
//! gradient of its input. ReLU masks are read off the post-ReLU values (`y > 0` exactly where the
//! pre-activation is).

use super::{Params, mm};

/// Hands out parameter slots in the module's visiting order, checking each shape.
pub struct Cursor<'a> {
    shapes: &'a [Vec<usize>],
    next: usize,
    mismatch: bool,
}

impl<'a> Cursor<'a> {
    pub fn new(shapes: &'a [Vec<usize>]) -> Cursor<'a> {
        Cursor {
            shapes,
            next: 0,
            mismatch: false,
        }
    }
    fn take(&mut self, shape: &[usize]) -> usize {
        let i = self.next;
        if self.shapes.get(i).map(Vec::as_slice) != Some(shape) {
            self.mismatch = true;
        }
        self.next += 1;
        i.min(self.shapes.len().saturating_sub(1))
    }
    /// Every parameter was taken, each with the shape asked for.
    pub fn matched(&self) -> bool {
        !self.mismatch && self.next == self.shapes.len()
    }
}

fn relu_in_place(v: &mut [f32]) {
    for x in v {
        *x = x.max(0.0);
    }
}

/// `d *= (y > 0)`.
fn relu_back(d: &mut [f32], y: &[f32]) {
    for (d, &y) in d.iter_mut().zip(y) {
        if y <= 0.0 {
            *d = 0.0;
        }
    }
}

fn add_into(a: &mut [f32], b: &[f32]) {
    for (a, &b) in a.iter_mut().zip(b) {
        *a += b;
    }
}

/// `y = x W + b`, `W: [din, dout]`.
#[derive(Clone, Copy, Debug)]
pub struct Linear {
    w: usize,
    b: usize,
    pub din: usize,
    pub dout: usize,
}

impl Linear {
    pub fn take(c: &mut Cursor, din: usize, dout: usize) -> Linear {
        let w = c.take(&[din, dout]);
        let b = c.take(&[dout]);
        Linear { w, b, din, dout }
    }
    /// `x: [r, din]` → `y: [r, dout]`.
    pub fn forward(&self, p: &Params, x: &[f32], r: usize, y: &mut Vec<f32>) {
        y.clear();
        for _ in 0..r {
            y.extend_from_slice(&p.values[self.b]);
        }
        mm(
            y,
            x,
            &p.values[self.w],
            (r, self.din, self.dout),
            false,
            false,
            true,
        );
    }
    /// Adds `dW = xᵀ dy`, `db = Σ dy` to `g`; with `dx`, sets it to `dy Wᵀ` (`add`: adds).
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        x: &[f32],
        dy: &[f32],
        r: usize,
        dx: Option<(&mut Vec<f32>, bool)>,
    ) {
        mm(
            &mut g.values[self.w],
            x,
            dy,
            (self.din, r, self.dout),
            true,
            false,
            true,
        );
        let gb = &mut g.values[self.b];
        for row in dy.chunks_exact(self.dout).take(r) {
            add_into(gb, row);
        }
        if let Some((dx, add)) = dx {
            if !add {
                dx.clear();
                dx.resize(r * self.din, 0.0);
            }
            mm(
                dx,
                dy,
                &p.values[self.w],
                (r, self.dout, self.din),
                false,
                true,
                add,
            );
        }
    }
}

/// A token table `[rows, dim]`.
#[derive(Clone, Copy, Debug)]
pub struct Embedding {
    w: usize,
    pub rows: usize,
    pub dim: usize,
}

impl Embedding {
    pub fn take(c: &mut Cursor, rows: usize, dim: usize) -> Embedding {
        Embedding {
            w: c.take(&[rows, dim]),
            rows,
            dim,
        }
    }
    pub fn row<'p>(&self, p: &'p Params, token: usize) -> &'p [f32] {
        let t = token.min(self.rows - 1);
        &p.values[self.w][t * self.dim..(t + 1) * self.dim]
    }
    pub fn add_grad(&self, g: &mut Params, token: usize, d: &[f32]) {
        let t = token.min(self.rows - 1);
        add_into(&mut g.values[self.w][t * self.dim..(t + 1) * self.dim], d);
    }
}

/// Max and min over the `n` objects of each of `b` scenes (`x: [b, n, d]`), with the slots that
/// gave them (the first one on ties; the gradient goes there).
fn max_min(x: &[f32], b: usize, n: usize, d: usize, out: &mut MaxMin) {
    out.max.clear();
    out.min.clear();
    out.arg_max.clear();
    out.arg_min.clear();
    for s in 0..b {
        let scene = &x[s * n * d..(s + 1) * n * d];
        out.max.extend_from_slice(&scene[..d]);
        out.min.extend_from_slice(&scene[..d]);
        out.arg_max.extend(std::iter::repeat_n(0u32, d));
        out.arg_min.extend(std::iter::repeat_n(0u32, d));
        let (mx, mn) = (
            &mut out.max[s * d..(s + 1) * d],
            &mut out.min[s * d..(s + 1) * d],
        );
        let (amx, amn) = (
            &mut out.arg_max[s * d..(s + 1) * d],
            &mut out.arg_min[s * d..(s + 1) * d],
        );
        for k in 1..n {
            let row = &scene[k * d..(k + 1) * d];
            for j in 0..d {
                if row[j] > mx[j] {
                    mx[j] = row[j];
                    amx[j] = k as u32;
                }
                if row[j] < mn[j] {
                    mn[j] = row[j];
                    amn[j] = k as u32;
                }
            }
        }
    }
}

#[derive(Default, Clone)]
struct MaxMin {
    max: Vec<f32>,
    min: Vec<f32>,
    arg_max: Vec<u32>,
    arg_min: Vec<u32>,
}

/// `[a | b | c]` row by row.
fn concat3(a: &[f32], b: &[f32], c: &[f32], rows: usize, out: &mut Vec<f32>) {
    let (da, db, dc) = (a.len() / rows, b.len() / rows, c.len() / rows);
    out.clear();
    for r in 0..rows {
        out.extend_from_slice(&a[r * da..(r + 1) * da]);
        out.extend_from_slice(&b[r * db..(r + 1) * db]);
        out.extend_from_slice(&c[r * dc..(r + 1) * dc]);
    }
}

/// The depth-2 NLM of `nn::Nlm`: layer 1's nullary MLP on `[g, max x, min x]` and unary MLP on
/// `[g, x_n]` (its first rows applied once per scene), both ReLU'd; layer 2's MLP on
/// `[g₁, max x₁, min x₁]`, ReLU'd.
#[derive(Clone, Copy, Debug)]
pub struct Nlm {
    n1: Linear,
    n2: Linear,
    u1: Linear,
    u2: Linear,
    m1: Linear,
    m2: Linear,
    d0: usize,
    d1: usize,
    pub o0: usize,
    o1: usize,
    hidden: usize,
}

/// What an NLM's backward needs from its forward.
#[derive(Default, Clone)]
pub struct NlmCache {
    b: usize,
    n: usize,
    mm0: MaxMin,
    gin: Vec<f32>,
    h1: Vec<f32>,
    g1: Vec<f32>,
    hu: Vec<f32>,
    x1: Vec<f32>,
    mm1: MaxMin,
    in2: Vec<f32>,
    h2: Vec<f32>,
    /// The output `[b, o0]`.
    pub out: Vec<f32>,
    // Scratch.
    hg: Vec<f32>,
}

impl Nlm {
    pub fn take(
        c: &mut Cursor,
        (d0, d1): (usize, usize),
        (o0, o1): (usize, usize),
        hidden: usize,
    ) -> Nlm {
        Nlm {
            n1: Linear::take(c, d0 + 2 * d1, hidden),
            n2: Linear::take(c, hidden, o0),
            u1: Linear::take(c, d0 + d1, hidden),
            u2: Linear::take(c, hidden, o1),
            m1: Linear::take(c, o0 + 2 * o1, hidden),
            m2: Linear::take(c, hidden, o0),
            d0,
            d1,
            o0,
            o1,
            hidden,
        }
    }

    /// `g: [b, d0]`, `x: [b, n, d1]` → `cache.out: [b, o0]`.
    pub fn forward(
        &self,
        p: &Params,
        g: &[f32],
        x: &[f32],
        (b, n): (usize, usize),
        c: &mut NlmCache,
    ) {
        let (d0, d1, h) = (self.d0, self.d1, self.hidden);
        c.b = b;
        c.n = n;
        // Layer 1, nullary.
        max_min(x, b, n, d1, &mut c.mm0);
        concat3(g, &c.mm0.max, &c.mm0.min, b, &mut c.gin);
        self.n1.forward(p, &c.gin, b, &mut c.h1);
        relu_in_place(&mut c.h1);
        self.n2.forward(p, &c.h1, b, &mut c.g1);
        relu_in_place(&mut c.g1);
        // Layer 1, unary: [g; x_n] W = g W[..d0] (once per scene) + x_n W[d0..].
        let w = &p.values[self.u1.w];
        c.hg.clear();
        for _ in 0..b {
            c.hg.extend_from_slice(&p.values[self.u1.b]);
        }
        mm(&mut c.hg, g, &w[..d0 * h], (b, d0, h), false, false, true);
        c.hu.clear();
        c.hu.resize(b * n * h, 0.0);
        mm(
            &mut c.hu,
            x,
            &w[d0 * h..],
            (b * n, d1, h),
            false,
            false,
            false,
        );
        for s in 0..b {
            let hg = &c.hg[s * h..(s + 1) * h];
            for k in 0..n {
                let row = &mut c.hu[(s * n + k) * h..(s * n + k + 1) * h];
                for (v, &a) in row.iter_mut().zip(hg) {
                    *v = (*v + a).max(0.0);
                }
            }
        }
        self.u2.forward(p, &c.hu, b * n, &mut c.x1);
        relu_in_place(&mut c.x1);
        // Layer 2.
        max_min(&c.x1, b, n, self.o1, &mut c.mm1);
        concat3(&c.g1, &c.mm1.max, &c.mm1.min, b, &mut c.in2);
        self.m1.forward(p, &c.in2, b, &mut c.h2);
        relu_in_place(&mut c.h2);
        self.m2.forward(p, &c.h2, b, &mut c.out);
        relu_in_place(&mut c.out);
    }

    /// Gradients from `dout: [b, o0]`; with `want_dg`, returns the gradient of `g` (`x` is data).
    pub fn backward(
        &self,
        (p, g): (&Params, &mut Params),
        c: &NlmCache,
        g_in: &[f32],
        x: &[f32],
        dout: &[f32],
        want_dg: bool,
    ) -> Option<Vec<f32>> {
        let (b, n) = (c.b, c.n);
        let (d0, o0, o1, h) = (self.d0, self.o0, self.o1, self.hidden);
        let mut d = dout.to_vec();
        relu_back(&mut d, &c.out);
        let mut dh2 = Vec::new();
        self.m2
            .backward((p, g), &c.h2, &d, b, Some((&mut dh2, false)));
        relu_back(&mut dh2, &c.h2);
        let mut din2 = Vec::new();
        self.m1
            .backward((p, g), &c.in2, &dh2, b, Some((&mut din2, false)));
        // Split [g₁ | max x₁ | min x₁]; route the pooled gradients to their slots.
        let w2 = o0 + 2 * o1;
        let mut dg1 = vec![0.0; b * o0];
        let mut dx1 = vec![0.0; b * n * o1];
        for s in 0..b {
            let row = &din2[s * w2..(s + 1) * w2];
            dg1[s * o0..(s + 1) * o0].copy_from_slice(&row[..o0]);
            for j in 0..o1 {
                let kx = c.mm1.arg_max[s * o1 + j] as usize;
                dx1[(s * n + kx) * o1 + j] += row[o0 + j];
                let kn = c.mm1.arg_min[s * o1 + j] as usize;
                dx1[(s * n + kn) * o1 + j] += row[o0 + o1 + j];
            }
        }
        // Layer 1, unary.
        relu_back(&mut dx1, &c.x1);
        let mut dhu = Vec::new();
        self.u2
            .backward((p, g), &c.hu, &dx1, b * n, Some((&mut dhu, false)));
        relu_back(&mut dhu, &c.hu);
        let mut dhg = vec![0.0; b * h];
        for s in 0..b {
            let acc = &mut dhg[s * h..(s + 1) * h];
            for k in 0..n {
                add_into(acc, &dhu[(s * n + k) * h..(s * n + k + 1) * h]);
            }
        }
        {
            let gw = &mut g.values[self.u1.w];
            mm(&mut gw[..d0 * h], g_in, &dhg, (d0, b, h), true, false, true);
            mm(
                &mut gw[d0 * h..],
                x,
                &dhu,
                (self.d1, b * n, h),
                true,
                false,
                true,
            );
            let gb = &mut g.values[self.u1.b];
            for row in dhg.chunks_exact(h) {
                add_into(gb, row);
            }
        }
        // Layer 1, nullary.
        relu_back(&mut dg1, &c.g1);
        let mut dh1 = Vec::new();
        self.n2
            .backward((p, g), &c.h1, &dg1, b, Some((&mut dh1, false)));
        relu_back(&mut dh1, &c.h1);
        if !want_dg {
            self.n1.backward((p, g), &c.gin, &dh1, b, None);
            return None;
        }
        let mut dgin = Vec::new();
        self.n1
            .backward((p, g), &c.gin, &dh1, b, Some((&mut dgin, false)));
        let gin_w = d0 + 2 * self.d1;
        let mut dg = vec![0.0; b * d0];
        for s in 0..b {
            dg[s * d0..(s + 1) * d0].copy_from_slice(&dgin[s * gin_w..s * gin_w + d0]);
        }
        mm(
            &mut dg,
            &dhg,
            &p.values[self.u1.w][..d0 * h],
            (b, h, d0),
            false,
            true,
            true,
        );
        Some(dg)
    }
}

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
