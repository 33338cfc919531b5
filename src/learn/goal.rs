//! Goal consistency (paper §3.2, "z^T ⊨ g"; the authors' goal loss): the KB's goal formula,
//! evaluated with fuzzy logic on the perception network's outputs at every state of a demo, is
//! pushed towards 1 at the last state of a successful demo and towards 0 before it (0 everywhere
//! for a failed one), with the positive/negative-balanced BCE. The evaluator is
//! [`crate::logic::eval`] itself, over autodiff tensors ([`Fuzzy`]).
//!
//! The goal is `∃ vars: condition`, and a fuzzy ∃ is a max whose gradient reaches only the best
//! binding. So each round finds, with the round's tables (no gradient), the best binding of the
//! KB's variables at every step ([`prepare`]), and the loss evaluates the condition on the network
//! at those bindings only ([`loss`]): the max's value and gradient, without the `n^k` bindings on
//! the tape. Quantifiers inside the condition are evaluated in full.

use crate::abduce::Perception;
use crate::demos::DemoTrajectory;
use crate::domain::{Domain, SceneObject, Trajectory};
use crate::kb::KnowledgeBase;
use crate::learn::perception::{Heads, TablePerception, Tables};
use crate::logic::{AtomValues, Expr, Series, Truth, compile, eval};
use crate::nn::perception::PerceptionNet;
use burn::prelude::*;
use burn::tensor::activation::sigmoid;

/// Bindings tried per demo at most (`n^k` for `k` variables over `n` objects); a demo with more
/// gets no goal term.
const MAX_BINDINGS: usize = 100_000;

/// One demo's goal term: its goal condition with the variables bound per step.
pub struct GoalDemo {
    pub traj: usize,
    expr: Expr,
    /// (bound object ids, the steps where that binding is the best).
    bindings: Vec<(Vec<usize>, Vec<usize>)>,
    /// The target per step, in the order `bindings` lists the steps.
    target: Vec<f32>,
}

/// The variables' binding (object ids) that [`prepare`] chose for step `t`.
pub fn binding_at(g: &GoalDemo, t: usize) -> Option<Vec<usize>> {
    g.bindings
        .iter()
        .find(|(_, ts)| ts.contains(&t))
        .map(|(ids, _)| ids.clone())
}

/// Fuzzy truth on autodiff tensors, one value per listed step.
#[derive(Clone)]
pub struct Fuzzy(pub Tensor<1>);

impl Truth for Fuzzy {
    fn and(&self, o: &Self) -> Self {
        Fuzzy(self.0.clone().min_pair(o.0.clone()))
    }
    fn or(&self, o: &Self) -> Self {
        Fuzzy(self.0.clone().max_pair(o.0.clone()))
    }
    fn not(&self) -> Self {
        Fuzzy(self.0.clone().neg().add_scalar(1.0))
    }
}

/// Atom values over a whole trajectory from the tables (learned) and the truth (given).
struct TableAtoms<'a, 'd, D: Domain> {
    perc: TablePerception<'a, 'd, D>,
    learned: &'a [bool],
}

impl<D: Domain> AtomValues<Series> for TableAtoms<'_, '_, D> {
    fn n_objects(&self) -> usize {
        self.perc.traj.n_objects()
    }
    fn atom(&self, pred: u16, args: &[usize]) -> Series {
        let traj = self.perc.traj;
        Series(
            (0..traj.n_states())
                .map(|t| {
                    if self.learned[pred as usize] {
                        self.perc.prob(t, pred, args)
                    } else {
                        traj.truth(t, pred, args) as u8 as f32
                    }
                })
                .collect(),
        )
    }
    fn constant(&self, value: f32) -> Series {
        Series(vec![value; self.perc.traj.n_states()])
    }
}

/// The goal terms of every demo whose goal compiles, with the best bindings under `tables`.
pub fn prepare<D: Domain>(
    kb: &KnowledgeBase,
    trajs: &[DemoTrajectory<D>],
    tables: &Tables,
) -> Vec<GoalDemo> {
    let domain = &kb.spec;
    let resolve = crate::abduce::resolver(domain);
    let learned = domain.learned_mask();
    let goal = crate::abduce::goal_formula(kb);
    let vars = kb.var_names();
    let mut out = Vec::new();
    for (i, traj) in trajs.iter().enumerate() {
        let Ok(expr) = compile(&goal, &vars, &traj.params(), &resolve) else {
            continue;
        };
        let n = traj.n_objects();
        let k = vars.len();
        let Some(total) = n.checked_pow(k as u32).filter(|&t| t <= MAX_BINDINGS) else {
            continue;
        };
        let src = TableAtoms {
            perc: TablePerception { tables, traj },
            learned: &learned,
        };
        let steps = traj.n_states();
        // Best binding (its index in 0..n^k) and value per step.
        let mut best = vec![(0usize, f32::NEG_INFINITY); steps];
        let mut slots = vec![0usize; k];
        for b in 0..total {
            let mut r = b;
            for s in slots.iter_mut() {
                *s = r % n;
                r /= n;
            }
            let v = eval(&expr, &mut slots.clone(), &src);
            for (t, &x) in v.0.iter().enumerate() {
                if x > best[t].1 {
                    best[t] = (b, x);
                }
            }
        }
        let mut bindings: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for (t, &(b, _)) in best.iter().enumerate() {
            let ids: Vec<usize> = (0..k).map(|j| b / n.pow(j as u32) % n).collect();
            match bindings.iter_mut().find(|(x, _)| *x == ids) {
                Some((_, ts)) => ts.push(t),
                None => bindings.push((ids, vec![t])),
            }
        }
        let last = steps - 1;
        let success = traj.demo.success;
        let target = bindings
            .iter()
            .flat_map(|(_, ts)| ts.iter().map(|&t| (success && t == last) as u8 as f32))
            .collect();
        out.push(GoalDemo {
            traj: i,
            expr,
            bindings,
            target,
        });
    }
    out
}

/// Atom values at some steps of a trajectory from the network (learned) and the truth (given).
struct NetAtoms<'a, 'd, D: Domain> {
    traj: &'a DemoTrajectory<'d, D>,
    steps: &'a [usize],
    /// Every code's unary probabilities, flattened `[codes · unary]`.
    probs: &'a Tensor<1>,
    heads: &'a Heads,
    net: &'a PerceptionNet,
    learned: &'a [bool],
    device: &'a Device,
}

impl<D: Domain> NetAtoms<'_, '_, D> {
    fn values(&self, v: Vec<f32>) -> Tensor<1> {
        let n = v.len();
        Tensor::from_data(TensorData::new(v, [n]), self.device)
    }
}

impl<D: Domain> AtomValues<Fuzzy> for NetAtoms<'_, '_, D> {
    fn n_objects(&self) -> usize {
        self.traj.n_objects()
    }
    fn atom(&self, pred: u16, args: &[usize]) -> Fuzzy {
        let objs = |t: usize| -> Vec<Option<&SceneObject>> {
            let s = &self.traj.scenes[t];
            args.iter()
                .map(|&id| self.traj.slot_of(t, id).map(|i| &s.objects[i]))
                .collect()
        };
        let present: Vec<f32> = self
            .steps
            .iter()
            .map(|&t| objs(t).iter().all(Option::is_some) as u8 as f32)
            .collect();
        if let Some(c) = self.heads.unary.iter().position(|&p| p == pred) {
            let n = self.heads.unary.len();
            let idx: Vec<i64> = self
                .steps
                .iter()
                .map(|&t| {
                    objs(t).first().copied().flatten().map_or(0, |o| {
                        let code = self.heads.layout.index(o.parts.iter().map(|&p| p as usize));
                        (code * n + c) as i64
                    })
                })
                .collect();
            let len = idx.len();
            let idx = Tensor::<1, Int>::from_data(TensorData::new(idx, [len]), self.device);
            return Fuzzy(self.probs.clone().select(0, idx) * self.values(present));
        }
        if Some(pred) == self.heads.nextto {
            let width = 2 * self.heads.pose_dim.max(1);
            let mut poses = Vec::with_capacity(self.steps.len() * width);
            let mut keep = present.clone();
            let zeros = vec![0.0; width / 2];
            for (j, &t) in self.steps.iter().enumerate() {
                let o = objs(t);
                let (a, b) = match (o.first().copied().flatten(), o.get(1).copied().flatten()) {
                    (Some(a), Some(b)) => (&a.pose, &b.pose),
                    _ => (&zeros, &zeros),
                };
                // nextto(p, p) is false by definition, as in the tables.
                if a == b {
                    keep[j] = 0.0;
                }
                poses.extend(a.iter().chain(b));
            }
            let m = self.steps.len();
            let p =
                sigmoid(
                    self.net
                        .nextto_logits(crate::nn::matrix(poses, m, width, self.device)),
                )
                .reshape([m as i64]);
            return Fuzzy(p * self.values(keep));
        }
        let v = if self.learned[pred as usize] {
            vec![0.5; self.steps.len()]
        } else {
            self.steps
                .iter()
                .map(|&t| self.traj.truth(t, pred, args) as u8 as f32)
                .collect()
        };
        Fuzzy(self.values(v))
    }
    fn constant(&self, value: f32) -> Fuzzy {
        Fuzzy(self.values(vec![value; self.steps.len()]))
    }
}

/// The balanced BCE of the goal's fuzzy value against its target, averaged over `picked` (indices
/// into `demos`).
pub fn loss<D: Domain>(
    net: &PerceptionNet,
    heads: &Heads,
    demos: &[GoalDemo],
    picked: &[usize],
    trajs: &[DemoTrajectory<D>],
    learned: &[bool],
    device: &Device,
) -> Option<Tensor<1>> {
    if picked.is_empty() {
        return None;
    }
    let codes = Tensor::<1, Int>::from_data(
        TensorData::new(
            (0..heads.layout.n_codes() as i64).collect::<Vec<_>>(),
            [heads.layout.n_codes()],
        ),
        device,
    );
    let probs = sigmoid(net.unary_logits(codes, &heads.reads, &heads.layout)).reshape([-1]);
    let mut total: Option<Tensor<1>> = None;
    for &d in picked {
        let g = &demos[d];
        let traj = &trajs[g.traj];
        let parts: Vec<Tensor<1>> = g
            .bindings
            .iter()
            .map(|(ids, steps)| {
                let src = NetAtoms {
                    traj,
                    steps,
                    probs: &probs,
                    heads,
                    net,
                    learned,
                    device,
                };
                eval(&g.expr, &mut ids.clone(), &src).0
            })
            .collect();
        let p = Tensor::cat(parts, 0).clamp(1e-6, 1.0 - 1e-6);
        let pos = g.target.iter().filter(|&&y| y > 0.5).count() as f32;
        let neg = g.target.len() as f32 - pos;
        let w1: Vec<f32> = g
            .target
            .iter()
            .map(|&y| if y > 0.5 { 0.5 / pos } else { 0.0 })
            .collect();
        let w0: Vec<f32> = g
            .target
            .iter()
            .map(|&y| if y > 0.5 { 0.0 } else { 0.5 / neg.max(1.0) })
            .collect();
        let n = w1.len();
        let w1 = Tensor::<1>::from_data(TensorData::new(w1, [n]), device);
        let w0 = Tensor::<1>::from_data(TensorData::new(w0, [n]), device);
        let l = (w1 * p.clone().log() + w0 * p.neg().add_scalar(1.0).log())
            .sum()
            .neg();
        total = Some(match total {
            None => l,
            Some(t) => t + l,
        });
    }
    total.map(|t| t / picked.len() as f32)
}
