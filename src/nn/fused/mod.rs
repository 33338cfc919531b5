//! Behaviour networks trained without a tape: the forward and backward passes of `BcNet`,
//! `ModuleNet`, `DtNet` and `ModuleDtNet` written out by hand over flat `f32` buffers, with one
//! matrix product per layer over the whole batch (every object of every scene at once) and AdamW
//! applied in place. The same functions as the burn modules, on the same initial weights (read from
//! them, written back after training), at a fraction of the per-step cost: burn's autodiff builds a
//! graph of small tensors every step, and at these sizes (batches of 32, layers of 32–256) its
//! per-op work and allocation cost more than the multiplications (README, "Training speed").
//!
//! `tests` checks every net's loss and gradients against burn's autodiff on the same weights.

mod kernel;
mod layers;
mod nets;
mod transformer;

/// Which matrix product the fused passes use on this CPU: `avx512` (the kernel) or `gemm` (no
/// AVX-512, or `ABIL_KERNEL=gemm`). The two round differently, so a report's weights come back bit
/// for bit only where it is the same.
pub fn matmul() -> &'static str {
    if kernel::available() {
        "avx512"
    } else {
        "gemm"
    }
}

pub use nets::{Batch, Caches, FusedNet, NetKind};

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::prelude::*;
use std::cell::RefCell;

/// The shape of one matrix product `[m, k] · [k, n]` with its operands' transposition flags.
pub type Product = (usize, usize, usize, bool, bool);

thread_local! {
    static LOG: RefCell<Option<Vec<Product>>> = const { RefCell::new(None) };
}

/// Runs `f`, returning what it returns and every matrix product [`mm`] computed on this thread
/// meanwhile (for `abil bench --train`'s FLOP counts).
pub fn logging_products<T>(f: impl FnOnce() -> T) -> (T, Vec<Product>) {
    LOG.with(|l| *l.borrow_mut() = Some(Vec::new()));
    let out = f();
    let log = LOG.with(|l| l.borrow_mut().take()).unwrap_or_default();
    (out, log)
}

/// Multiply-adds of a list of products.
pub fn macs(products: &[Product]) -> u64 {
    products
        .iter()
        .map(|&(m, k, n, _, _)| (m * k * n) as u64)
        .sum()
}

/// Seconds gemm (the crate burn's flex multiplies with) takes to compute `products` once each,
/// on this thread (the best of `repeats` runs): the library's rate for exactly these shapes.
pub fn time_products(products: &[Product], repeats: usize) -> f64 {
    time_products_with(products, repeats, mm_gemm)
}

/// As [`time_products`], through [`mm`]: the fused passes' own products (their kernel where the
/// CPU has AVX-512, the transposition of a stored-transposed right operand included).
pub fn time_products_mm(products: &[Product], repeats: usize) -> f64 {
    time_products_with(products, repeats, mm)
}

type MatMul = fn(&mut [f32], &[f32], &[f32], (usize, usize, usize), bool, bool, bool);

fn time_products_with(products: &[Product], repeats: usize, mm: MatMul) -> f64 {
    let size = |&(m, k, n, _, _): &Product| (m * k, k * n, m * n);
    let (a, b, c) = products
        .iter()
        .map(size)
        .fold((0, 0, 0), |x, y| (x.0.max(y.0), x.1.max(y.1), x.2.max(y.2)));
    let a: Vec<f32> = (0..a).map(|i| (i % 7) as f32 * 0.1).collect();
    let b: Vec<f32> = (0..b).map(|i| (i % 5) as f32 * 0.1).collect();
    let mut c = vec![0.0f32; c];
    let mut best = f64::MAX;
    for _ in 0..repeats.max(1) {
        let t0 = std::time::Instant::now();
        for &(m, k, n, ta, tb) in products {
            mm(&mut c, &a, &b, (m, k, n), ta, tb, true);
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    std::hint::black_box(&c);
    best
}

/// Every float parameter of a module, in its visiting order (burn's field order), as flat buffers.
#[derive(Clone, Debug, Default)]
pub struct Params {
    pub values: Vec<Vec<f32>>,
    pub shapes: Vec<Vec<usize>>,
}

impl Params {
    /// Reads `m`'s parameters.
    pub fn of<M: Module>(m: &M) -> Params {
        struct Read(Params);
        impl ModuleVisitor for Read {
            fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
                let t = p.val();
                self.0.shapes.push(t.dims().to_vec());
                self.0.values.push(super::to_vec(t));
            }
        }
        let mut r = Read(Params::default());
        m.visit(&mut r);
        r.0
    }
    /// `m` with its parameters replaced by these (same order and shapes as [`Params::of`] read).
    pub fn write<M: Module>(&self, m: M) -> M {
        struct Write<'a>(&'a Params, usize);
        impl ModuleMapper for Write<'_> {
            fn map_float<const D: usize>(&mut self, p: Param<Tensor<D>>) -> Param<Tensor<D>> {
                let v = self.0.values[self.1].clone();
                self.1 += 1;
                p.map(|t| {
                    let device = t.device();
                    Tensor::from_data(TensorData::new(v, t.dims()), &device)
                })
            }
        }
        m.map(&mut Write(self, 0))
    }
    pub fn zeros_like(&self) -> Params {
        Params {
            values: self.values.iter().map(|v| vec![0.0; v.len()]).collect(),
            shapes: self.shapes.clone(),
        }
    }
    pub fn fill_zero(&mut self) {
        for v in &mut self.values {
            v.fill(0.0);
        }
    }
}

impl Batch {
    /// This batch as burn tensors, for burn's networks: the scenes, the bound objects `[rows, k,
    /// item_dim]`, the goal tokens `[rows, goal_width]` and the decoder's tokens `[windows, t]`.
    pub fn tensors(
        &self,
        device: &Device,
    ) -> (
        crate::nn::policy::SceneBatch,
        Tensor<3>,
        Tensor<2, Int>,
        Tensor<2, Int>,
    ) {
        let rows = self.rows();
        let dim = self.items.len() / (rows * self.n).max(1);
        let ints = |v: &[usize], shape: [usize; 2]| {
            Tensor::from_data(
                TensorData::new(v.iter().map(|&t| t as i64).collect::<Vec<_>>(), shape),
                device,
            )
        };
        (
            crate::nn::policy::scene_batch(
                self.robot.clone(),
                self.items.clone(),
                rows,
                self.n,
                device,
            ),
            crate::nn::cube(self.bound.clone(), rows, self.k, dim, device),
            ints(&self.goal, [rows, self.goal_width]),
            ints(&self.prev, [self.windows, self.t]),
        )
    }
}

/// A trained network's forward pass on the fused layers, for acting: its weights read once from
/// the burn module, its scratch kept between calls. At a batch of one window, burn's per-op work
/// costs far more than the arithmetic, as in training.
pub struct Frozen {
    net: FusedNet,
    params: Params,
    caches: Caches,
}

impl Clone for Frozen {
    fn clone(&self) -> Frozen {
        Frozen {
            net: self.net.clone(),
            params: self.params.clone(),
            caches: Caches::default(),
        }
    }
}

impl Frozen {
    /// `m`, a network `kind` of shape `c`; `None` where the fused layers do not have it (a head
    /// that regresses numbers, a module that reads goal tokens).
    pub fn of<M: Module>(
        m: &M,
        kind: NetKind,
        c: &crate::nn::policy::BehaviourNetConfig,
    ) -> Option<Frozen> {
        if c.action_values > 0 {
            return None;
        }
        let params = Params::of(m);
        let net = FusedNet::new(kind, c, &params.shapes)?;
        Some(Frozen {
            net,
            params,
            caches: Caches::default(),
        })
    }

    /// The logits `[windows, n_actions]` of a batch (its targets unread).
    pub fn logits(&mut self, b: &Batch) -> &[f32] {
        self.net.forward(&self.params, b, &mut self.caches);
        self.caches.logits()
    }
}

/// AdamW as burn's (`burn::optim::AdamW`: decoupled weight decay `p ← p·(1 − lr·wd)`, then
/// `p ← p − lr · m̂ / (√v̂ + ε)` with bias-corrected moments), in place over [`Params`].
pub struct AdamW {
    pub beta_1: f32,
    pub beta_2: f32,
    pub epsilon: f32,
    pub weight_decay: f32,
    m: Params,
    v: Params,
    time: i32,
}

impl AdamW {
    /// burn's defaults (β = 0.9, 0.999; ε = 1e-5) with this weight decay, for `params`.
    pub fn new(params: &Params, weight_decay: f32) -> AdamW {
        AdamW {
            beta_1: 0.9,
            beta_2: 0.999,
            epsilon: 1e-5,
            weight_decay,
            m: params.zeros_like(),
            v: params.zeros_like(),
            time: 0,
        }
    }
    pub fn step(&mut self, lr: f64, params: &mut Params, grads: &Params) {
        self.time += 1;
        let (b1, b2) = (self.beta_1, self.beta_2);
        let c1 = 1.0 - b1.powi(self.time);
        let c2 = 1.0 - b2.powi(self.time);
        let decay = (1.0 - lr * self.weight_decay as f64) as f32;
        let lr = lr as f32;
        let eps = self.epsilon;
        for (((p, g), m), v) in params
            .values
            .iter_mut()
            .zip(&grads.values)
            .zip(&mut self.m.values)
            .zip(&mut self.v.values)
        {
            let (r1, r2) = (1.0 / c1, 1.0 / c2);
            for (((p, &g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                // Moments that decay towards zero are flushed before they turn subnormal (an
                // unused unit's): subnormal arithmetic is two orders of magnitude slower.
                *m = flush(*m * b1 + g * (1.0 - b1));
                *v = flush(*v * b2 + g * g * (1.0 - b2));
                let delta = (*m * r1) / ((*v * r2).sqrt() + eps);
                *p = *p * decay - delta * lr;
            }
        }
    }
}

/// `x`, or 0 when it is below `1e-30` in size (before subnormals, from `1.2e-38`).
fn flush(x: f32) -> f32 {
    if x.abs() < 1e-30 { 0.0 } else { x }
}

/// `c (+)= op(a) · op(b)`, row-major: `op(a)` is `[m, k]` (`a` stored `[k, m]` when `ta`), `op(b)`
/// is `[k, n]` (`b` stored `[n, k]` when `tb`), `c` is `[m, n]`; `acc` adds to `c`.
#[allow(clippy::too_many_arguments)]
pub fn mm(
    c: &mut [f32],
    a: &[f32],
    b: &[f32],
    (m, k, n): (usize, usize, usize),
    ta: bool,
    tb: bool,
    acc: bool,
) {
    assert!(c.len() >= m * n && a.len() >= m * k && b.len() >= k * n);
    LOG.with(|l| {
        if let Some(log) = l.borrow_mut().as_mut() {
            log.push((m, k, n, ta, tb));
        }
    });
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !acc {
            c[..m * n].fill(0.0);
        }
        return;
    }
    if kernel::available() {
        let strides = if ta { (1, m) } else { (k, 1) };
        // SAFETY: AVX-512 is there; the asserts bound `a` (read as [m, k] through `strides`),
        // `b` ([k, n], transposed into scratch of that size first when stored [n, k]) and `c`.
        unsafe {
            if tb {
                SCRATCH.with(|s| {
                    let mut s = s.borrow_mut();
                    s.clear();
                    s.reserve(k * n);
                    // Every number of the `[k, n]` copy is written before it is read.
                    kernel::transpose(b.as_ptr(), (n, k), s.as_mut_ptr());
                    s.set_len(k * n);
                    kernel::product(
                        (m, k, n),
                        a.as_ptr(),
                        strides,
                        s.as_ptr(),
                        c.as_mut_ptr(),
                        acc,
                    );
                });
            } else {
                kernel::product(
                    (m, k, n),
                    a.as_ptr(),
                    strides,
                    b.as_ptr(),
                    c.as_mut_ptr(),
                    acc,
                );
            }
        }
        return;
    }
    mm_gemm(c, a, b, (m, k, n), ta, tb, acc);
}

thread_local! {
    static SCRATCH: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
}

/// [`mm`] through the gemm crate.
fn mm_gemm(
    c: &mut [f32],
    a: &[f32],
    b: &[f32],
    (m, k, n): (usize, usize, usize),
    ta: bool,
    tb: bool,
    acc: bool,
) {
    assert!(c.len() >= m * n && a.len() >= m * k && b.len() >= k * n);
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    let (a_rs, a_cs) = if ta { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if tb { (1, k as isize) } else { (n as isize, 1) };
    // SAFETY: the asserts above bound every index the strides reach: `a` holds `m·k` numbers read
    // as `[m, k]` (or its transpose), `b` `k·n`, `c` `m·n` written row-major.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            acc,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests;
