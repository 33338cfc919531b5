//! Fuzzy evaluation of a formula over every state of a trajectory at once: and = min, or = max,
//! not = 1 − x, exists = max, forall = min. The arithmetic is behind the `Truth` trait, so the same
//! evaluator runs on plain vectors here and on autodiff tensors where a loss needs gradients.

use super::formula::Expr;

/// A truth value per time step (a vector here; a tensor in the learning code).
pub trait Truth: Clone {
    fn and(&self, other: &Self) -> Self;
    fn or(&self, other: &Self) -> Self;
    fn not(&self) -> Self;
}

/// Where atom values come from.
pub trait AtomValues<T: Truth> {
    /// Objects the quantifiers range over.
    fn n_objects(&self) -> usize;
    /// The value of `pred(args)` at every step.
    fn atom(&self, pred: u16, args: &[usize]) -> T;
    /// A constant at every step.
    fn constant(&self, value: f32) -> T;
}

/// `[0, 1]` per time step.
#[derive(Clone, Debug, PartialEq)]
pub struct Series(pub Vec<f32>);

impl Truth for Series {
    fn and(&self, o: &Self) -> Self {
        Series(self.0.iter().zip(&o.0).map(|(a, b)| a.min(*b)).collect())
    }
    fn or(&self, o: &Self) -> Self {
        Series(self.0.iter().zip(&o.0).map(|(a, b)| a.max(*b)).collect())
    }
    fn not(&self) -> Self {
        Series(self.0.iter().map(|a| 1.0 - a).collect())
    }
}

/// One truth value (a single state, as the policies evaluate node conditions): no allocation.
impl Truth for f32 {
    fn and(&self, o: &Self) -> Self {
        self.min(*o)
    }
    fn or(&self, o: &Self) -> Self {
        self.max(*o)
    }
    fn not(&self) -> Self {
        1.0 - self
    }
}

/// Evaluates `e` with variable slots `slots` (KB variables already bound; quantifiers fill the rest).
pub fn eval<T: Truth>(e: &Expr, slots: &mut Vec<usize>, src: &impl AtomValues<T>) -> T {
    match e {
        Expr::Const(b) => src.constant(if *b { 1.0 } else { 0.0 }),
        Expr::Lit { pred, args, neg } => {
            let objs: Vec<usize> = args.iter().map(|&s| slots[s as usize]).collect();
            let v = src.atom(*pred, &objs);
            if *neg { v.not() } else { v }
        }
        Expr::And(xs) => fold(
            xs.iter().map(|x| eval(x, slots, src)),
            |a, b| a.and(&b),
            || src.constant(1.0),
        ),
        Expr::Or(xs) => fold(
            xs.iter().map(|x| eval(x, slots, src)),
            |a, b| a.or(&b),
            || src.constant(0.0),
        ),
        Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
            let exists = matches!(e, Expr::Exists { .. });
            let s = *slot as usize;
            if slots.len() <= s {
                slots.resize(s + 1, 0);
            }
            let mut acc: Option<T> = None;
            for o in 0..src.n_objects() {
                slots[s] = o;
                let v = eval(body, slots, src);
                acc = Some(match acc {
                    None => v,
                    Some(a) if exists => a.or(&v),
                    Some(a) => a.and(&v),
                });
            }
            acc.unwrap_or_else(|| src.constant(if exists { 0.0 } else { 1.0 }))
        }
    }
}

fn fold<T>(mut it: impl Iterator<Item = T>, f: impl Fn(T, T) -> T, empty: impl Fn() -> T) -> T {
    match it.next() {
        None => empty(),
        Some(first) => it.fold(first, f),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logic::formula::compile;
    use crate::logic::syntax::{Cursor, lex, parse_formula};

    /// Two objects, three steps; predicate 0 = `p/1`, 1 = `q/1`.
    struct Table;
    impl AtomValues<Series> for Table {
        fn n_objects(&self) -> usize {
            2
        }
        fn atom(&self, pred: u16, args: &[usize]) -> Series {
            Series(match (pred, args[0]) {
                (0, 0) => vec![0.9, 0.2, 0.0],
                (0, _) => vec![0.1, 0.6, 1.0],
                (_, 0) => vec![0.5, 0.5, 0.5],
                _ => vec![0.0, 1.0, 0.3],
            })
        }
        fn constant(&self, v: f32) -> Series {
            Series(vec![v; 3])
        }
    }

    fn run(text: &str, vars: &[&str], binding: &[usize]) -> Vec<f32> {
        let toks = lex(text).unwrap();
        let f = parse_formula(&mut Cursor::new(&toks)).unwrap();
        let vars: Vec<String> = vars.iter().map(|s| s.to_string()).collect();
        let resolve = |n: &str, _: usize| match n {
            "p" => Ok(0),
            "q" => Ok(1),
            _ => Err(format!("unknown predicate `{n}`")),
        };
        let e = compile(&f, &vars, &[], &resolve).unwrap();
        eval(&e, &mut binding.to_vec(), &Table).0
    }

    #[test]
    fn connectives_are_min_max_and_one_minus() {
        assert_eq!(run("p(x) & q(x)", &["x"], &[1]), vec![0.0, 0.6, 0.3]);
        assert_eq!(run("p(x) | q(x)", &["x"], &[1]), vec![0.1, 1.0, 1.0]);
        let v = run("!p(x)", &["x"], &[0]);
        assert!((v[0] - 0.1).abs() < 1e-6 && v[2] == 1.0);
    }

    #[test]
    fn quantifiers_are_max_and_min_over_objects_and_negation_flips_them() {
        assert_eq!(run("exists o. p(o)", &[], &[]), vec![0.9, 0.6, 1.0]);
        assert_eq!(run("forall o. p(o)", &[], &[]), vec![0.1, 0.2, 0.0]);
        let a = run("!(exists o. p(o))", &[], &[]);
        let b = run("forall o. !p(o)", &[], &[]);
        assert_eq!(a, b);
    }
}
