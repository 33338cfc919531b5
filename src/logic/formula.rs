//! Formulas as written (`Formula`, with places for diagnostics) and as evaluated (`Expr`: negation
//! pushed to the literals, predicates resolved to indices, variables to slots).

use super::syntax::Loc;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantifier {
    Exists,
    Forall,
    /// A per-object vector with no reduction (argument selection); not allowed in node conditions.
    Foreach,
}

/// `name(arg, …)`; `name` may contain mission parameters (`is-?C`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtomExpr {
    pub name: String,
    pub loc: Loc,
    pub args: Vec<(String, Loc)>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Formula {
    Const(bool),
    Atom(AtomExpr),
    Not(Box<Formula>),
    And(Vec<Formula>),
    Or(Vec<Formula>),
    Quant {
        q: Quantifier,
        var: String,
        loc: Loc,
        body: Box<Formula>,
    },
}

impl Formula {
    /// Every atom, with the quantified variables in scope at it.
    pub fn atoms<'a>(
        &'a self,
        scope: &mut Vec<&'a str>,
        out: &mut Vec<(&'a AtomExpr, Vec<&'a str>)>,
    ) {
        match self {
            Formula::Const(_) => {}
            Formula::Atom(a) => out.push((a, scope.clone())),
            Formula::Not(f) => f.atoms(scope, out),
            Formula::And(fs) | Formula::Or(fs) => fs.iter().for_each(|f| f.atoms(scope, out)),
            Formula::Quant { var, body, .. } => {
                scope.push(var);
                body.atoms(scope, out);
                scope.pop();
            }
        }
    }

    /// Quantifiers of this kind anywhere in the formula, with their places.
    pub fn quantifiers(&self, kind: Quantifier, out: &mut Vec<Loc>) {
        match self {
            Formula::Const(_) | Formula::Atom(_) => {}
            Formula::Not(f) => f.quantifiers(kind, out),
            Formula::And(fs) | Formula::Or(fs) => fs.iter().for_each(|f| f.quantifiers(kind, out)),
            Formula::Quant { q, loc, body, .. } => {
                if *q == kind {
                    out.push(*loc);
                }
                body.quantifiers(kind, out);
            }
        }
    }

    fn fmt_prec(&self, f: &mut std::fmt::Formatter<'_>, ctx: u8) -> std::fmt::Result {
        match self {
            Formula::Const(b) => write!(f, "{b}"),
            Formula::Atom(a) => {
                write!(f, "{}", a.name)?;
                if !a.args.is_empty() {
                    let args: Vec<&str> = a.args.iter().map(|(s, _)| s.as_str()).collect();
                    write!(f, "({})", args.join(", "))?;
                }
                Ok(())
            }
            Formula::Not(x) => {
                write!(f, "!")?;
                x.fmt_prec(f, 3)
            }
            Formula::And(xs) | Formula::Or(xs) => {
                let (prec, sep) = if matches!(self, Formula::And(_)) {
                    (2, " & ")
                } else {
                    (1, " | ")
                };
                if ctx > prec {
                    write!(f, "(")?;
                }
                for (i, x) in xs.iter().enumerate() {
                    if i > 0 {
                        write!(f, "{sep}")?;
                    }
                    x.fmt_prec(f, prec + 1)?;
                }
                if ctx > prec {
                    write!(f, ")")?;
                }
                Ok(())
            }
            Formula::Quant { q, var, body, .. } => {
                let kw = match q {
                    Quantifier::Exists => "exists",
                    Quantifier::Forall => "forall",
                    Quantifier::Foreach => "foreach",
                };
                if ctx > 0 {
                    write!(f, "(")?;
                }
                write!(f, "{kw} {var}. ")?;
                body.fmt_prec(f, 0)?;
                if ctx > 0 {
                    write!(f, ")")?;
                }
                Ok(())
            }
        }
    }
}

/// Prints in the syntax the parser reads, with the fewest parentheses.
impl std::fmt::Display for Formula {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.fmt_prec(f, 0)
    }
}

/// A formula ready to evaluate: negation normal form over resolved predicates.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Const(bool),
    /// `pred(args…)`, negated if `neg`; `args` are variable slots.
    Lit {
        pred: u16,
        args: Vec<u8>,
        neg: bool,
    },
    And(Vec<Expr>),
    Or(Vec<Expr>),
    Exists {
        slot: u8,
        body: Box<Expr>,
    },
    Forall {
        slot: u8,
        body: Box<Expr>,
    },
}

/// Why a formula could not be compiled; `loc` points into the source.
#[derive(Clone, Debug, PartialEq)]
pub struct CompileError {
    pub loc: Loc,
    pub message: String,
}

/// Replaces `?P` in a predicate name by the parameter's value: `is-?C` with `C = red` → `is-red`.
pub fn instantiate(name: &str, params: &[(String, String)]) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = name;
    while let Some(i) = rest.find('?') {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 1..];
        let end = tail
            .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .unwrap_or(tail.len());
        let p = &tail[..end];
        let v = params
            .iter()
            .find(|(k, _)| k == p)
            .ok_or_else(|| format!("unknown mission parameter `?{p}`"))?;
        out.push_str(&v.1);
        rest = &tail[end..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Compiles `f` with the KB's object variables in slots `0..vars.len()` and quantified ones after.
/// `resolve(name, arity)` maps an instantiated predicate name to its index.
pub fn compile(
    f: &Formula,
    vars: &[String],
    params: &[(String, String)],
    resolve: &dyn Fn(&str, usize) -> Result<u16, String>,
) -> Result<Expr, CompileError> {
    let mut scope: Vec<String> = vars.to_vec();
    compile_nnf(f, false, &mut scope, params, resolve)
}

fn compile_nnf(
    f: &Formula,
    neg: bool,
    scope: &mut Vec<String>,
    params: &[(String, String)],
    resolve: &dyn Fn(&str, usize) -> Result<u16, String>,
) -> Result<Expr, CompileError> {
    Ok(match f {
        Formula::Const(b) => Expr::Const(*b != neg),
        Formula::Not(x) => compile_nnf(x, !neg, scope, params, resolve)?,
        Formula::And(xs) | Formula::Or(xs) => {
            let parts = xs
                .iter()
                .map(|x| compile_nnf(x, neg, scope, params, resolve))
                .collect::<Result<Vec<_>, _>>()?;
            // De Morgan: a negated conjunction is a disjunction of negations.
            if matches!(f, Formula::And(_)) != neg {
                Expr::And(parts)
            } else {
                Expr::Or(parts)
            }
        }
        Formula::Quant { q, var, loc, body } => {
            if *q == Quantifier::Foreach {
                return Err(CompileError {
                    loc: *loc,
                    message: "`foreach` selects objects; it has no truth value here".into(),
                });
            }
            let slot = scope.len() as u8;
            scope.push(var.clone());
            let body = compile_nnf(body, neg, scope, params, resolve);
            scope.pop();
            let body = Box::new(body?);
            if (*q == Quantifier::Exists) != neg {
                Expr::Exists { slot, body }
            } else {
                Expr::Forall { slot, body }
            }
        }
        Formula::Atom(a) => {
            let name = instantiate(&a.name, params).map_err(|message| CompileError {
                loc: a.loc,
                message,
            })?;
            let pred = resolve(&name, a.args.len()).map_err(|message| CompileError {
                loc: a.loc,
                message,
            })?;
            let args = a
                .args
                .iter()
                .map(|(v, l)| {
                    // The innermost binding wins (quantifiers shadow).
                    scope
                        .iter()
                        .rposition(|s| s == v)
                        .map(|i| i as u8)
                        .ok_or_else(|| CompileError {
                            loc: *l,
                            message: format!("unbound variable `{v}`"),
                        })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Expr::Lit { pred, args, neg }
        }
    })
}

impl Expr {
    /// Number of slots the expression needs (KB variables plus quantifier depth).
    pub fn max_slot(&self) -> usize {
        match self {
            Expr::Const(_) => 0,
            Expr::Lit { args, .. } => args.iter().map(|&a| a as usize + 1).max().unwrap_or(0),
            Expr::And(xs) | Expr::Or(xs) => xs.iter().map(Expr::max_slot).max().unwrap_or(0),
            Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
                body.max_slot().max(*slot as usize + 1)
            }
        }
    }
}
