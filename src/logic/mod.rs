//! The logic the KBs are written in: a formula language (not, and, or, exists, forall, foreach,
//! mission parameters, object variables), its syntax with source places, compilation to negation
//! normal form over resolved predicates, and batched fuzzy evaluation over a trajectory.
//! Architecture invariant: knows no domain; predicates are names until a resolver turns them into
//! indices.

pub mod formula;
pub mod fuzzy;
pub mod syntax;

pub use formula::{AtomExpr, CompileError, Expr, Formula, Quantifier, compile, instantiate};
pub use fuzzy::{AtomValues, Series, Truth, eval};
pub use syntax::{Loc, SyntaxError};
