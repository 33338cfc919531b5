//! The layers of the scene encoders (linear, embedding, the NLM), forward and backward over
//! row-major buffers; the transformer's are in `transformer`. Each forward keeps what its backward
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
    pub(super) fn take(&mut self, shape: &[usize]) -> usize {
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
    // A select, not a branch, so that it vectorises.
    for (d, &y) in d.iter_mut().zip(y) {
        *d = if y <= 0.0 { 0.0 } else { *d };
    }
}

pub(super) fn add_into(a: &mut [f32], b: &[f32]) {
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
        // Selects, not branches, so that it vectorises.
        for k in 1..n {
            let row = &scene[k * d..(k + 1) * d];
            let k = k as u32;
            let slots = mx
                .iter_mut()
                .zip(amx.iter_mut())
                .zip(mn.iter_mut().zip(amn.iter_mut()));
            for (&v, ((mx, amx), (mn, amn))) in row.iter().zip(slots) {
                let (above, below) = (v > *mx, v < *mn);
                *mx = if above { v } else { *mx };
                *amx = if above { k } else { *amx };
                *mn = if below { v } else { *mn };
                *amn = if below { k } else { *amn };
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
