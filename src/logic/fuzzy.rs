//! Fuzzy evaluation of a formula over every state of a trajectory at once: and = min, or = max,
//! not = 1 − x, exists = max, forall = min. The arithmetic is behind the `Truth` trait, so the same
//! evaluator runs on plain vectors here and on autodiff tensors where a loss needs gradients.

use super::formula::Expr;

/// A truth value per time step (a vector here; a tensor in the learning code).
pub trait Truth: Clone {
    fn and(&self, other: &Self) -> Self;
    fn or(&self, other: &Self) -> Self;
    fn not(&self) -> Self;
    /// Whether `and` with any value leaves this one (false everywhere): the rest of a conjunction
    /// or a `forall` need not be read. Never, unless a kind knows it cheaply.
    fn is_false(&self) -> bool {
        false
    }
    /// Whether `or` with any value leaves this one (true everywhere).
    fn is_true(&self) -> bool {
        false
    }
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
    // Truth values lie in [0, 1]: min with 0 is 0, max with 1 is 1.
    fn is_false(&self) -> bool {
        *self <= 0.0
    }
    fn is_true(&self) -> bool {
        *self >= 1.0
    }
}

/// Evaluates `e` with variable slots `slots` (KB variables already bound; quantifiers fill the rest).
pub fn eval<T: Truth>(e: &Expr, slots: &mut Vec<usize>, src: &impl AtomValues<T>) -> T {
    match e {
        Expr::Const(b) => src.constant(if *b { 1.0 } else { 0.0 }),
        Expr::Lit { pred, args, neg } => {
            // The atom's objects on the stack: this runs once per atom per candidate binding.
            let mut buf = [0usize; 4];
            let v = if args.len() <= buf.len() {
                for (b, &a) in buf.iter_mut().zip(args) {
                    *b = slots[a as usize];
                }
                src.atom(*pred, &buf[..args.len()])
            } else {
                let objs: Vec<usize> = args.iter().map(|&s| slots[s as usize]).collect();
                src.atom(*pred, &objs)
            };
            if *neg { v.not() } else { v }
        }
        Expr::And(xs) | Expr::Or(xs) => {
            let conj = matches!(e, Expr::And(_));
            let mut acc: Option<T> = None;
            for x in xs {
                let (a, settled) = join(conj, acc, eval(x, slots, src));
                if settled {
                    return a;
                }
                acc = Some(a);
            }
            acc.unwrap_or_else(|| src.constant(if conj { 1.0 } else { 0.0 }))
        }
        Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
            let exists = matches!(e, Expr::Exists { .. });
            let s = *slot as usize;
            if slots.len() <= s {
                slots.resize(s + 1, 0);
            }
            let mut acc: Option<T> = None;
            for o in 0..src.n_objects() {
                slots[s] = o;
                let (a, settled) = join(!exists, acc, eval(body, slots, src));
                if settled {
                    // The slot as the full loop leaves it.
                    slots[s] = src.n_objects() - 1;
                    return a;
                }
                acc = Some(a);
            }
            acc.unwrap_or_else(|| src.constant(if exists { 0.0 } else { 1.0 }))
        }
    }
}

/// `v` joined to what came before (`and` for a conjunction or `forall`, else `or`), and whether
/// the result is settled: nothing after it can move it.
fn join<T: Truth>(conj: bool, acc: Option<T>, v: T) -> (T, bool) {
    let a = match acc {
        None => v,
        Some(a) if conj => a.and(&v),
        Some(a) => a.or(&v),
    };
    let settled = if conj { a.is_false() } else { a.is_true() };
    (a, settled)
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

    /// One state's values, read both as `f32` (which stops a conjunction at 0 and a disjunction
    /// at 1) and as a one-step `Series` (which reads every part): the same value, and the
    /// quantifier slots it reaches left as the full loop leaves them.
    #[test]
    fn stopping_early_on_one_state_gives_what_reading_everything_gives() {
        use rand::{RngExt, SeedableRng};
        struct One(Vec<f32>);
        impl AtomValues<f32> for One {
            fn n_objects(&self) -> usize {
                3
            }
            fn atom(&self, pred: u16, args: &[usize]) -> f32 {
                self.0[(pred as usize * 9 + args[0] * 3 + args.get(1).copied().unwrap_or(0)) % 18]
            }
            fn constant(&self, v: f32) -> f32 {
                v
            }
        }
        impl AtomValues<Series> for One {
            fn n_objects(&self) -> usize {
                3
            }
            fn atom(&self, pred: u16, args: &[usize]) -> Series {
                Series(vec![AtomValues::<f32>::atom(self, pred, args)])
            }
            fn constant(&self, v: f32) -> Series {
                Series(vec![v])
            }
        }
        fn random_expr(rng: &mut impl RngExt, depth: u32, bound: u8) -> Expr {
            match rng.random_range(0..if depth == 0 { 2 } else { 6 }) {
                0 | 1 => Expr::Lit {
                    pred: rng.random_range(0..2),
                    args: (0..rng.random_range(1..3))
                        .map(|_| rng.random_range(0..bound))
                        .collect(),
                    neg: rng.random_bool(0.5),
                },
                2 => Expr::And((0..3).map(|_| random_expr(rng, depth - 1, bound)).collect()),
                3 => Expr::Or((0..3).map(|_| random_expr(rng, depth - 1, bound)).collect()),
                4 => Expr::Exists {
                    slot: bound,
                    body: Box::new(random_expr(rng, depth - 1, bound + 1)),
                },
                _ => Expr::Forall {
                    slot: bound,
                    body: Box::new(random_expr(rng, depth - 1, bound + 1)),
                },
            }
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut stopped, mut n) = (0, 0);
        for _ in 0..2000 {
            let values = One((0..18)
                .map(|_| [0.0, 0.3, 0.7, 1.0][rng.random_range(0..4)])
                .collect());
            let e = random_expr(&mut rng, 4, 1);
            let (mut a, mut b) = (vec![1usize], vec![1usize]);
            let fast: f32 = eval(&e, &mut a, &values);
            let full: Series = eval(&e, &mut b, &values);
            assert_eq!(fast, full.0[0], "{e:?}");
            // A quantifier not reached leaves its slot unsized; one reached leaves it as the
            // full loop does.
            let k = a.len().min(b.len());
            assert_eq!(a[..k], b[..k], "{e:?}");
            n += 1;
            stopped += usize::from(fast == 0.0 || fast == 1.0);
        }
        assert!(
            stopped > n / 4,
            "{stopped} of {n} formulas settle at 0 or 1"
        );
    }
}
