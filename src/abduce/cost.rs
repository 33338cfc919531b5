//! The abduction cost of a node condition at one step, ‖z − f(s)‖² for the best z that satisfies
//! it, and that z itself (the pseudo-labels). Given atoms are exact: a false one makes the cost
//! infinite. And sums, or takes its cheapest branch, forall sums over objects, exists takes the
//! cheapest object.

use super::perception::Perception;
use crate::domain::Trajectory;
use crate::logic::Expr;
use std::cell::RefCell;
use std::collections::HashMap;

/// Quantifier costs by (its address, the step, the objects of its free slots).
pub(crate) type QuantifierMemo = super::FxMap<(usize, u16, [u32; 4]), f32>;

pub(crate) struct Scene<'a, T: Trajectory, P: Perception> {
    pub traj: &'a T,
    pub perception: &'a P,
    pub learned: &'a [bool],
    /// Each quantifier's free slots (by its address), from the compiled KB.
    pub quantifiers: &'a HashMap<usize, Vec<u8>>,
    /// Quantifier costs already computed: (address, step, objects of its free slots).
    pub memo: RefCell<QuantifierMemo>,
}

impl<T: Trajectory, P: Perception> Scene<'_, T, P> {
    pub fn cost(&self, e: &Expr, slots: &mut Vec<usize>, t: usize) -> f32 {
        match e {
            Expr::Const(b) => {
                if *b {
                    0.0
                } else {
                    f32::INFINITY
                }
            }
            Expr::Lit { pred, args, neg } => {
                let objs: [usize; 4] =
                    std::array::from_fn(|i| args.get(i).map_or(0, |&s| slots[s as usize]));
                let objs = &objs[..args.len()];
                // A variable left unbound makes every condition that mentions it impossible.
                if objs.contains(&super::UNBOUND) {
                    return f32::INFINITY;
                }
                if self.learned[*pred as usize] {
                    let p = self.perception.prob(t, *pred, objs);
                    if *neg { p * p } else { (1.0 - p) * (1.0 - p) }
                } else if self.traj.truth(t, *pred, objs) != *neg {
                    0.0
                } else {
                    f32::INFINITY
                }
            }
            Expr::And(xs) => {
                let mut s = 0.0;
                for x in xs {
                    s += self.cost(x, slots, t);
                    if s == f32::INFINITY {
                        break;
                    }
                }
                s
            }
            Expr::Or(xs) => xs
                .iter()
                .map(|x| self.cost(x, slots, t))
                .fold(f32::INFINITY, f32::min),
            Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
                // A quantifier reads only its free slots' objects: memoise on them.
                let key = self
                    .quantifiers
                    .get(&(e as *const Expr as usize))
                    .and_then(|free| {
                        let mut k = [u32::MAX; 4];
                        (free.len() <= 4).then(|| {
                            for (i, &f) in free.iter().enumerate() {
                                k[i] = slots.get(f as usize).map_or(u32::MAX, |&o| o as u32);
                            }
                            (e as *const Expr as usize, t as u16, k)
                        })
                    });
                if let Some(k) = &key
                    && let Some(&c) = self.memo.borrow().get(k)
                {
                    return c;
                }
                let c = self.quantified(e, *slot, body, slots, t);
                if let Some(k) = key {
                    self.memo.borrow_mut().insert(k, c);
                }
                c
            }
        }
    }

    /// An exists (the cheapest object) or a forall (the sum over objects), computed.
    fn quantified(&self, e: &Expr, slot: u8, body: &Expr, slots: &mut Vec<usize>, t: usize) -> f32 {
        let s = slot as usize;
        if slots.len() <= s {
            slots.resize(s + 1, 0);
        }
        let exists = matches!(e, Expr::Exists { .. });
        let mut acc = if exists { f32::INFINITY } else { 0.0 };
        for o in 0..self.traj.n_objects() {
            slots[s] = o;
            let c = self.cost(body, slots, t);
            if exists {
                acc = acc.min(c);
            } else {
                acc += c;
                if acc == f32::INFINITY {
                    break;
                }
            }
        }
        acc
    }

    /// The learned literals the cheapest satisfying assignment asserts: `(pred, objects, value,
    /// forced)`. A literal is forced where the given atoms leave no other way to satisfy `e`
    /// (`forced` coming in: so far); under an `or` with more than one branch, or an `exists` with
    /// more than one object, that the given atoms allow, it is a choice: the cheapest, which
    /// follows the perception being trained and gives way to what the KB forces.
    pub fn labels(
        &self,
        e: &Expr,
        slots: &mut Vec<usize>,
        t: usize,
        forced: bool,
        out: &mut Vec<(u16, Vec<usize>, bool, bool)>,
    ) {
        match e {
            Expr::Const(_) => {}
            Expr::Lit { pred, args, neg } => {
                if self.learned[*pred as usize] {
                    out.push((
                        *pred,
                        args.iter().map(|&s| slots[s as usize]).collect(),
                        !*neg,
                        forced,
                    ));
                }
            }
            Expr::And(xs) => xs
                .iter()
                .for_each(|x| self.labels(x, slots, t, forced, out)),
            Expr::Or(xs) => {
                let mut best = (0, f32::INFINITY);
                let mut possible = 0;
                for (i, x) in xs.iter().enumerate() {
                    let c = self.cost(x, slots, t);
                    possible += usize::from(c.is_finite());
                    if c < best.1 {
                        best = (i, c);
                    }
                }
                if let Some(x) = xs.get(best.0) {
                    self.labels(x, slots, t, forced && possible <= 1, out);
                }
            }
            Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
                let s = *slot as usize;
                if slots.len() <= s {
                    slots.resize(s + 1, 0);
                }
                if matches!(e, Expr::Forall { .. }) {
                    for o in 0..self.traj.n_objects() {
                        slots[s] = o;
                        self.labels(body, slots, t, forced, out);
                    }
                } else {
                    let mut best = (0, f32::INFINITY);
                    let mut possible = 0;
                    for o in 0..self.traj.n_objects() {
                        slots[s] = o;
                        let c = self.cost(body, slots, t);
                        possible += usize::from(c.is_finite());
                        if c < best.1 {
                            best = (o, c);
                        }
                    }
                    slots[s] = best.0;
                    self.labels(body, slots, t, forced && possible <= 1, out);
                }
            }
        }
    }
}
