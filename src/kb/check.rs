//! Validation of a parsed KB against its domain, with a located diagnostic per problem.

use super::{Behaviour, Diagnostic, DiagnosticKind as K, KnowledgeBase};
use crate::domain::{DomainSpec, PredicateKind};
use crate::logic::{AtomExpr, Formula, Loc, Quantifier};
use std::collections::HashSet;

/// The spec among `domains` that the KB's `domain` line names, or a diagnostic at that line
/// listing the known ones.
pub fn resolve<'d>(
    kb: &KnowledgeBase,
    domains: &'d [DomainSpec],
) -> Result<&'d DomainSpec, Diagnostic> {
    domains.iter().find(|d| d.name == kb.domain).ok_or_else(|| {
        let known: Vec<&str> = domains.iter().map(|d| d.name).collect();
        Diagnostic::new(
            kb.domain_loc,
            K::UnknownDomain,
            format!(
                "unknown domain `{}` (known: {})",
                kb.domain,
                known.join(", ")
            ),
        )
    })
}

/// Every problem found against the domain's spec, in file order.
pub fn check(kb: &KnowledgeBase, domain: &DomainSpec) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if !(kb.threshold > 0.0 && kb.threshold < 1.0) {
        out.push(Diagnostic::new(
            kb.threshold_loc,
            K::Threshold,
            format!("threshold {} must be within (0, 1)", kb.threshold),
        ));
    }
    for p in &kb.params {
        if domain.sort(&p.sort).is_none() {
            let sorts: Vec<&str> = domain.sorts.iter().map(|(s, _)| *s).collect();
            out.push(Diagnostic::new(
                p.loc,
                K::UnknownParam,
                format!(
                    "unknown parameter sort `{}` (known: {})",
                    p.sort,
                    sorts.join(", ")
                ),
            ));
        }
    }
    duplicates(
        kb.vars.iter().map(|(v, l)| (v.as_str(), *l)),
        "variable",
        &mut out,
    );
    duplicates(
        kb.nodes.iter().map(|n| (n.name.as_str(), n.loc)),
        "node",
        &mut out,
    );
    duplicates(
        kb.predicates.iter().map(|p| (p.name.as_str(), p.loc)),
        "predicate",
        &mut out,
    );
    for p in &kb.predicates {
        match domain.predicate(&p.name) {
            None => out.push(Diagnostic::new(
                p.loc,
                K::UnknownPredicate,
                format!("domain `{}` has no predicate `{}`", domain.name, p.name),
            )),
            Some((_, spec)) => {
                if spec.arity != p.arity {
                    out.push(Diagnostic::new(
                        p.loc,
                        K::Arity,
                        format!(
                            "`{}` takes {} argument(s) in domain `{}`, not {}",
                            p.name, spec.arity, domain.name, p.arity
                        ),
                    ));
                }
                if spec.kind != p.kind {
                    let k = |k: PredicateKind| {
                        if k == PredicateKind::Learned {
                            "learned"
                        } else {
                            "given"
                        }
                    };
                    out.push(Diagnostic::new(
                        p.loc,
                        K::PredicateKind,
                        format!(
                            "`{}` is {} in domain `{}`, not {}",
                            p.name,
                            k(spec.kind),
                            domain.name,
                            k(p.kind)
                        ),
                    ));
                }
            }
        }
    }
    for c in &kb.constraints {
        for (name, loc) in c
            .preds
            .iter()
            .filter(|(n, _)| template_params(n).is_empty())
        {
            match kb.predicate(name) {
                None => out.push(Diagnostic::new(
                    *loc,
                    K::UnknownPredicate,
                    format!("constraint names `{name}`, which this KB does not declare"),
                )),
                Some(p) if p.arity != 1 => out.push(Diagnostic::new(
                    *loc,
                    K::Arity,
                    format!(
                        "constraints range over unary predicates; `{name}` has arity {}",
                        p.arity
                    ),
                )),
                _ => {}
            }
        }
    }
    let vars: Vec<&str> = kb.vars.iter().map(|(v, _)| v.as_str()).collect();
    let checker = AtomChecker {
        kb,
        domain,
        vars: &vars,
    };
    // A constraint over a mission parameter's predicate (`unique(is-?S)`): every instantiation
    // declared and unary.
    for c in &kb.constraints {
        for (name, loc) in c
            .preds
            .iter()
            .filter(|(n, _)| !template_params(n).is_empty())
        {
            let a = AtomExpr {
                name: name.clone(),
                loc: *loc,
                args: vec![("x".into(), *loc)],
            };
            checker.atom(&a, &["x"], &mut out);
        }
    }
    for n in &kb.nodes {
        let mut foreach = Vec::new();
        n.condition.quantifiers(Quantifier::Foreach, &mut foreach);
        for loc in foreach {
            out.push(Diagnostic::new(loc, K::Foreach, format!("node `{}`: `foreach` selects objects and has no truth value; use `exists` or `forall`", n.name)));
        }
        let mut atoms = Vec::new();
        n.condition.atoms(&mut Vec::new(), &mut atoms);
        for (a, scope) in atoms {
            checker.atom(a, &scope, &mut out);
        }
    }
    let node_names: HashSet<&str> = kb.nodes.iter().map(|n| n.name.as_str()).collect();
    for e in &kb.edges {
        for (end, what) in [(&e.from, "source"), (&e.to, "target")] {
            if !node_names.contains(end.0.as_str()) {
                out.push(Diagnostic::new(
                    end.1,
                    K::DanglingEdge,
                    format!("edge {}: {what} node `{}` does not exist", e.label(), end.0),
                ));
            }
        }
        for (a, loc) in e.args.iter().chain(&e.rebind) {
            if !vars.contains(&a.as_str()) {
                out.push(Diagnostic::new(
                    *loc,
                    K::UnboundVariable,
                    format!(
                        "edge {}: `{a}` is not a KB variable (declare it with `vars`)",
                        e.label()
                    ),
                ));
            }
        }
        match &e.behaviour {
            Behaviour::Primitive { action, loc } => {
                if !domain.actions.contains(&action.as_str()) {
                    out.push(Diagnostic::new(
                        *loc,
                        K::UnknownAction,
                        format!(
                            "unknown action `{action}` (domain `{}` has: {})",
                            domain.name,
                            domain.actions.join(", ")
                        ),
                    ));
                }
            }
            Behaviour::Learned {
                actions,
                loc,
                steps,
            } => {
                if actions.is_empty() && *steps != super::Steps::Instant {
                    out.push(Diagnostic::new(
                        *loc,
                        K::EmptyActionSubset,
                        format!("learned operator {} has an empty action subset", e.label()),
                    ));
                }
                for (a, aloc) in actions {
                    if !domain.actions.contains(&a.as_str()) {
                        out.push(Diagnostic::new(
                            *aloc,
                            K::UnknownAction,
                            format!(
                                "unknown action `{a}` (domain `{}` has: {})",
                                domain.name,
                                domain.actions.join(", ")
                            ),
                        ));
                    }
                }
            }
        }
        for a in e.add.iter().chain(&e.del) {
            checker.atom(a, &[], &mut out);
            if kb.predicate(&a.name).is_some_and(|p| p.is_static) {
                out.push(Diagnostic::new(
                    a.loc,
                    K::EffectsMismatch,
                    format!(
                        "edge {}: `{}` is static and cannot be an effect",
                        e.label(),
                        a.name
                    ),
                ));
            }
        }
        effects_lead_to_target(kb, e, &mut out);
    }
    for (name, loc) in kb.starts.iter().chain(&kb.goals) {
        if !node_names.contains(name.as_str()) {
            out.push(Diagnostic::new(
                *loc,
                K::UnknownNode,
                format!("node `{name}` does not exist"),
            ));
        }
    }
    if out
        .iter()
        .all(|d| d.kind != K::UnknownNode && d.kind != K::DanglingEdge)
    {
        let g = kb.graph();
        let idx = |name: &str| g.node_indices().find(|&i| kb.nodes[g[i]].name == name);
        for (start, loc) in &kb.starts {
            let Some(s) = idx(start) else { continue };
            let reachable = kb.goals.iter().any(|(goal, _)| {
                idx(goal).is_some_and(|t| petgraph::algo::has_path_connecting(&g, s, t, None))
            });
            if !reachable {
                let goals: Vec<&str> = kb.goals.iter().map(|(g, _)| g.as_str()).collect();
                out.push(Diagnostic::new(
                    *loc,
                    K::GoalUnreachable,
                    format!(
                        "no path of edges leads from `{start}` to the goal ({})",
                        goals.join(", ")
                    ),
                ));
            }
        }
    }
    out.sort_by_key(|d| d.loc);
    out
}

fn duplicates<'a>(
    items: impl Iterator<Item = (&'a str, Loc)>,
    what: &str,
    out: &mut Vec<Diagnostic>,
) {
    let mut seen = HashSet::new();
    for (name, loc) in items {
        if !seen.insert(name) {
            out.push(Diagnostic::new(
                loc,
                K::DuplicateName,
                format!("{what} `{name}` is declared twice"),
            ));
        }
    }
}

struct AtomChecker<'a> {
    kb: &'a KnowledgeBase,
    domain: &'a DomainSpec,
    vars: &'a [&'a str],
}

impl AtomChecker<'_> {
    /// Names (every instantiation of its mission parameters), arity and variables of one atom.
    fn atom(&self, a: &AtomExpr, scope: &[&str], out: &mut Vec<Diagnostic>) {
        let mut names = vec![a.name.clone()];
        for p in template_params(&a.name) {
            match self.kb.params.iter().find(|q| q.name == p) {
                None => {
                    out.push(Diagnostic::new(
                        a.loc,
                        K::UnknownParam,
                        format!("`{}` uses `?{p}`, which is not a mission parameter", a.name),
                    ));
                    return;
                }
                Some(q) => {
                    let values = self.domain.sort(&q.sort).unwrap_or(&[]);
                    names = names
                        .iter()
                        .flat_map(|n| {
                            values
                                .iter()
                                .map(move |v| n.replacen(&format!("?{p}"), v, 1))
                        })
                        .collect();
                }
            }
        }
        for name in &names {
            match self.kb.predicate(name) {
                None => {
                    let hint = if self.domain.predicate(name).is_some() {
                        format!(" (the domain has it: declare it with `predicate {name}/…`)")
                    } else {
                        String::new()
                    };
                    let via = if *name != a.name {
                        format!("`{}` gives `{name}`, which is", a.name)
                    } else {
                        format!("`{name}` is")
                    };
                    out.push(Diagnostic::new(
                        a.loc,
                        K::UnknownPredicate,
                        format!("{via} not a declared predicate{hint}"),
                    ));
                    return;
                }
                Some(p) if p.arity != a.args.len() => {
                    out.push(Diagnostic::new(
                        a.loc,
                        K::Arity,
                        format!(
                            "`{name}` takes {} argument(s), given {}",
                            p.arity,
                            a.args.len()
                        ),
                    ));
                    return;
                }
                _ => {}
            }
        }
        for (v, loc) in &a.args {
            if !self.vars.contains(&v.as_str()) && !scope.contains(&v.as_str()) {
                out.push(Diagnostic::new(
                    *loc,
                    K::UnboundVariable,
                    format!("unbound variable `{v}` (not a KB variable, not quantified here)"),
                ));
            }
        }
    }
}

/// The `?P` names in a predicate-name template.
fn template_params(name: &str) -> Vec<&str> {
    name.split('?')
        .skip(1)
        .map(|t| {
            &t[..t
                .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                .unwrap_or(t.len())]
        })
        .collect()
}

/// Top-level literals of a condition: `(atom text, positive)`.
fn literals(f: &Formula) -> Vec<(String, bool)> {
    match f {
        Formula::Atom(a) => vec![(Formula::Atom(a.clone()).to_string(), true)],
        Formula::Not(x) => match x.as_ref() {
            Formula::Atom(a) => vec![(Formula::Atom(a.clone()).to_string(), false)],
            _ => vec![],
        },
        Formula::And(xs) => xs.iter().flat_map(literals).collect(),
        _ => vec![],
    }
}

/// Source ∧ effects must not contradict the target on learned fluent literals: what the source
/// denies and the target asserts must be added (or deleted), and no effect may contradict the target.
fn effects_lead_to_target(kb: &KnowledgeBase, e: &super::Edge, out: &mut Vec<Diagnostic>) {
    let (Some(src), Some(dst)) = (kb.node_index(&e.from.0), kb.node_index(&e.to.0)) else {
        return;
    };
    let fluent = |atom: &str| {
        let name = atom.split('(').next().unwrap_or(atom);
        kb.predicates
            .iter()
            .any(|p| p.name == name && !p.is_static && p.kind == PredicateKind::Learned)
            || !template_params(name).is_empty()
    };
    let src_lits = literals(&kb.nodes[src].condition);
    let dst_lits = literals(&kb.nodes[dst].condition);
    let adds: Vec<String> = e
        .add
        .iter()
        .map(|a| Formula::Atom(a.clone()).to_string())
        .collect();
    let dels: Vec<String> = e
        .del
        .iter()
        .map(|a| Formula::Atom(a.clone()).to_string())
        .collect();
    for (atom, positive) in &dst_lits {
        if !fluent(atom) {
            continue;
        }
        let denied_before = src_lits.iter().any(|(a, p)| a == atom && p != positive);
        let made = if *positive {
            adds.contains(atom)
        } else {
            dels.contains(atom)
        };
        if denied_before && !made {
            let (verb, sign) = if *positive { ("add", "") } else { ("del", "!") };
            out.push(Diagnostic::new(
                e.loc,
                K::EffectsMismatch,
                format!("edge {} → `{}`: the target needs {sign}{atom}, the source has the opposite and the edge does not `{verb} {atom}`", e.label(), e.to.0),
            ));
        }
    }
    for (effects, positive, verb) in [(&adds, true, "adds"), (&dels, false, "deletes")] {
        for atom in effects.iter() {
            if dst_lits.iter().any(|(a, p)| a == atom && *p != positive) {
                out.push(Diagnostic::new(
                    e.loc,
                    K::EffectsMismatch,
                    format!(
                        "edge {} {verb} {atom}, but its target `{}` asserts the opposite",
                        e.label(),
                        e.to.0
                    ),
                ));
            }
        }
    }
}
