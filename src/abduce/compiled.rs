//! A KB compiled for one mission: node conditions and effects over resolved domain predicates.

use crate::domain::DomainSpec;
use crate::kb::{Behaviour, ConstraintKind, KnowledgeBase};
use crate::logic::{Expr, Formula, compile, instantiate};

/// The most variables abduction follows along a demo at once (`rebind`): its lanes are their
/// tuples of objects.
pub(crate) const MAX_REBOUND: usize = 4;

pub(crate) struct CompiledEdge {
    pub target: usize,
    pub learned: bool,
    /// A learned edge of exactly one step (`learned once`): never continued, never taken for
    /// zero steps.
    pub once: bool,
    /// The primitive action, or the learned module's action subset.
    pub actions: Vec<String>,
    /// `(pred, arg slots, value)`: add is true, del is false.
    pub effects: Vec<(u16, Vec<u8>, bool)>,
    /// The rebound variables taking the edge binds afresh (repetition), as a mask over
    /// [`CompiledKb::rebound`]; 0 for an edge that rebinds nothing.
    pub rebinds: u32,
}

pub(crate) struct CompiledKb {
    pub n_vars: usize,
    /// The variables some edges bind afresh (`rebind`), in slot order: abduction follows their
    /// objects along the demo (one lane per tuple of objects) instead of fixing them.
    pub rebound: Vec<usize>,
    pub node_names: Vec<String>,
    pub nodes: Vec<Expr>,
    /// The KB variables each node's condition mentions (its cost depends on those alone).
    pub node_vars: Vec<Vec<usize>>,
    /// For each quantifier in the node conditions (by address): the slots its body reads besides
    /// its own, so its cost can be memoised by their objects.
    pub quantifiers: std::collections::HashMap<usize, Vec<u8>>,
    pub edges: Vec<CompiledEdge>,
    pub out: Vec<Vec<usize>>,
    pub starts: Vec<usize>,
    pub goal: Vec<bool>,
    /// By domain predicate.
    pub learned: Vec<bool>,
    pub is_static: Vec<bool>,
    pub groups: Vec<(ConstraintKind, Vec<u16>)>,
    /// For each KB variable: positive given unary literals on it in node conditions, with the node
    /// (for pruning).
    pub anchors: Vec<Vec<(u16, usize)>>,
    /// `closure[m]`: nodes reachable from `m` by learned edges taken for zero steps, with the edges.
    pub closure: Vec<Vec<(usize, Vec<usize>)>>,
}

pub(crate) fn resolver(domain: &DomainSpec) -> impl Fn(&str, usize) -> Result<u16, String> + '_ {
    move |name: &str, arity: usize| match domain.predicate(name) {
        Some((i, p)) if p.arity == arity => Ok(i as u16),
        Some((_, p)) => Err(format!(
            "`{name}` takes {} arguments, given {arity}",
            p.arity
        )),
        None => Err(format!(
            "domain `{}` has no predicate `{name}`",
            domain.name
        )),
    }
}

/// Replaces each positive literal of a constraint group by itself and the negations of the
/// group's other members.
fn expand_groups(e: Expr, groups: &[(ConstraintKind, Vec<u16>)]) -> Expr {
    match e {
        Expr::Lit {
            pred,
            args,
            neg: false,
        } if args.len() == 1 => {
            let others: Vec<u16> = groups
                .iter()
                .filter(|(_, g)| g.contains(&pred))
                .flat_map(|(_, g)| g.iter().copied().filter(|&q| q != pred))
                .collect();
            if others.is_empty() {
                return Expr::Lit {
                    pred,
                    args,
                    neg: false,
                };
            }
            let mut parts = vec![Expr::Lit {
                pred,
                args: args.clone(),
                neg: false,
            }];
            parts.extend(others.into_iter().map(|q| Expr::Lit {
                pred: q,
                args: args.clone(),
                neg: true,
            }));
            Expr::And(parts)
        }
        Expr::And(xs) => Expr::And(xs.into_iter().map(|x| expand_groups(x, groups)).collect()),
        Expr::Or(xs) => Expr::Or(xs.into_iter().map(|x| expand_groups(x, groups)).collect()),
        Expr::Exists { slot, body } => Expr::Exists {
            slot,
            body: Box::new(expand_groups(*body, groups)),
        },
        Expr::Forall { slot, body } => Expr::Forall {
            slot,
            body: Box::new(expand_groups(*body, groups)),
        },
        other => other,
    }
}

/// Quantifiers pushed inward where that is exact for the cost (an exists is the cheapest object,
/// an or the cheapest branch, a forall and an and are sums): `exists x. (P | Q)` becomes
/// `(exists x. P) | (exists x. Q)` and `forall x. (P & Q)` becomes `(forall x. P) & (forall x. Q)`,
/// so each part reads fewer variables and is memoised over fewer bindings.
fn miniscope(e: Expr) -> Expr {
    match e {
        Expr::Exists { slot, body } => match miniscope(*body) {
            Expr::Or(xs) => Expr::Or(
                xs.into_iter()
                    .map(|x| {
                        miniscope(Expr::Exists {
                            slot,
                            body: Box::new(x),
                        })
                    })
                    .collect(),
            ),
            b => Expr::Exists {
                slot,
                body: Box::new(b),
            },
        },
        Expr::Forall { slot, body } => match miniscope(*body) {
            Expr::And(xs) => Expr::And(
                xs.into_iter()
                    .map(|x| {
                        miniscope(Expr::Forall {
                            slot,
                            body: Box::new(x),
                        })
                    })
                    .collect(),
            ),
            b => Expr::Forall {
                slot,
                body: Box::new(b),
            },
        },
        Expr::And(xs) => Expr::And(xs.into_iter().map(miniscope).collect()),
        Expr::Or(xs) => Expr::Or(xs.into_iter().map(miniscope).collect()),
        other => other,
    }
}

/// Every slot a condition reads, bound ones included.
fn slots_read(e: &Expr, out: &mut Vec<u8>) {
    match e {
        Expr::Const(_) => {}
        Expr::Lit { args, .. } => out.extend_from_slice(args),
        Expr::And(xs) | Expr::Or(xs) => xs.iter().for_each(|x| slots_read(x, out)),
        Expr::Exists { body, .. } | Expr::Forall { body, .. } => slots_read(body, out),
    }
}

/// For each quantifier: the slots its body reads other than its own bound one.
fn free_slots_of_quantifiers(e: &Expr, out: &mut std::collections::HashMap<usize, Vec<u8>>) {
    match e {
        Expr::Const(_) | Expr::Lit { .. } => {}
        Expr::And(xs) | Expr::Or(xs) => xs.iter().for_each(|x| free_slots_of_quantifiers(x, out)),
        Expr::Exists { slot, body } | Expr::Forall { slot, body } => {
            let mut v = Vec::new();
            slots_read(body, &mut v);
            v.retain(|s| s != slot);
            v.sort_unstable();
            v.dedup();
            out.insert(e as *const Expr as usize, v);
            free_slots_of_quantifiers(body, out);
        }
    }
}

/// The KB variables (slots below `n_vars`; quantifiers use the slots above) a condition mentions.
fn mentioned(e: &Expr, n_vars: usize, out: &mut Vec<usize>) {
    match e {
        Expr::Const(_) => {}
        Expr::Lit { args, .. } => {
            out.extend(args.iter().map(|&a| a as usize).filter(|&a| a < n_vars))
        }
        Expr::And(xs) | Expr::Or(xs) => xs.iter().for_each(|x| mentioned(x, n_vars, out)),
        Expr::Exists { body, .. } | Expr::Forall { body, .. } => mentioned(body, n_vars, out),
    }
}

/// Positive given unary literals on a KB variable at the top-level conjunction of node `node`'s
/// condition, as `(predicate, node)`.
fn anchors_of(
    e: &Expr,
    node: usize,
    n_vars: usize,
    learned: &[bool],
    out: &mut [Vec<(u16, usize)>],
) {
    match e {
        Expr::Lit {
            pred,
            args,
            neg: false,
        } if args.len() == 1 && (args[0] as usize) < n_vars && !learned[*pred as usize] => {
            let v = &mut out[args[0] as usize];
            if !v.contains(&(*pred, node)) {
                v.push((*pred, node));
            }
        }
        Expr::And(xs) => xs
            .iter()
            .for_each(|x| anchors_of(x, node, n_vars, learned, out)),
        _ => {}
    }
}

impl CompiledKb {
    pub fn new(
        kb: &KnowledgeBase,
        domain: &DomainSpec,
        params: &[(String, String)],
    ) -> Result<CompiledKb, super::AbduceError> {
        use super::AbduceError;
        let vars = kb.var_names();
        let resolve = resolver(domain);
        let n_vars = vars.len();
        let mut nodes = Vec::new();
        for n in &kb.nodes {
            let e =
                compile(&n.condition, &vars, params, &resolve).map_err(|e| AbduceError::Node {
                    node: n.name.clone(),
                    at: e.loc.to_string(),
                    message: e.message,
                })?;
            nodes.push(e);
        }
        let slot = |v: &str| {
            vars.iter()
                .position(|x| x == v)
                .map(|i| i as u8)
                .ok_or_else(|| format!("unknown variable `{v}`"))
        };
        let mut edges = Vec::new();
        // Every variable any edge rebinds, then each edge's as a mask over them.
        let mut rebound: Vec<usize> = Vec::new();
        for e in &kb.edges {
            for (v, _) in &e.rebind {
                let v = slot(v).map_err(|m| AbduceError::Effect {
                    edge: e.label(),
                    message: m,
                })? as usize;
                if !rebound.contains(&v) {
                    rebound.push(v);
                }
            }
        }
        rebound.sort_unstable();
        if rebound.len() > MAX_REBOUND {
            return Err(AbduceError::Constraint(format!(
                "{} variables are rebound; abduction follows at most {MAX_REBOUND}",
                rebound.len()
            )));
        }
        for (i, e) in kb.edges.iter().enumerate() {
            let (learned, once, actions) = match &e.behaviour {
                Behaviour::Primitive { action, .. } => (false, false, vec![action.clone()]),
                Behaviour::Learned { actions, steps, .. } => (
                    true,
                    *steps == crate::kb::Steps::Once,
                    actions.iter().map(|(a, _)| a.clone()).collect(),
                ),
            };
            let mut effects = Vec::new();
            let effect = |message: String| AbduceError::Effect {
                edge: e.label(),
                message,
            };
            for (atoms, value) in [(&e.add, true), (&e.del, false)] {
                for a in atoms {
                    let name = instantiate(&a.name, params).map_err(effect)?;
                    let pred = resolve(&name, a.args.len()).map_err(effect)?;
                    let args = a
                        .args
                        .iter()
                        .map(|(v, _)| slot(v))
                        .collect::<Result<Vec<_>, _>>()
                        .map_err(effect)?;
                    effects.push((pred, args, value));
                }
            }
            edges.push(CompiledEdge {
                target: kb.edge_target(i),
                learned,
                once,
                actions,
                effects,
                rebinds: e
                    .rebind
                    .iter()
                    .filter_map(|(v, _)| slot(v).ok())
                    .filter_map(|v| rebound.iter().position(|&r| r == v as usize))
                    .fold(0, |m, i| m | 1 << i),
            });
        }
        let out: Vec<Vec<usize>> = (0..kb.nodes.len()).map(|n| kb.out_edges(n)).collect();
        let learned = domain.learned_mask();
        let is_static: Vec<bool> = domain
            .predicates
            .iter()
            .map(|p| kb.predicate(&p.name).is_some_and(|d| d.is_static))
            .collect();

        let groups = kb
            .constraints
            .iter()
            .map(|c| {
                Ok((
                    c.kind,
                    c.preds
                        .iter()
                        .map(|(p, _)| resolve(&instantiate(p, params)?, 1))
                        .collect::<Result<Vec<_>, String>>()
                        .map_err(AbduceError::Constraint)?,
                ))
            })
            .collect::<Result<Vec<_>, AbduceError>>()?;
        // Integrity constraints take part in the cost, not only in the labels: asserting `is-red(x)`
        // also asserts `!is-green(x)` …, so all of a group's perception counts as evidence.
        let per_object: Vec<(ConstraintKind, Vec<u16>)> = groups
            .iter()
            .filter(|(k, _)| k.per_object())
            .cloned()
            .collect();
        let nodes: Vec<Expr> = nodes
            .into_iter()
            .map(|e| miniscope(expand_groups(e, &per_object)))
            .collect();
        let mut anchors = vec![Vec::new(); n_vars];
        for (node, e) in nodes.iter().enumerate() {
            anchors_of(e, node, n_vars, &learned, &mut anchors);
        }
        let closure = (0..kb.nodes.len())
            .map(|m| {
                let mut seen = vec![false; kb.nodes.len()];
                seen[m] = true;
                let mut list = vec![(m, Vec::new())];
                let mut i = 0;
                while i < list.len() {
                    let (n, chain): (usize, Vec<usize>) = list[i].clone();
                    for &e in &out[n] {
                        if edges[e].learned && !edges[e].once && !seen[edges[e].target] {
                            seen[edges[e].target] = true;
                            let mut c = chain.clone();
                            c.push(e);
                            list.push((edges[e].target, c));
                        }
                    }
                    i += 1;
                }
                list
            })
            .collect();
        let node_vars = nodes
            .iter()
            .map(|e| {
                let mut v = Vec::new();
                mentioned(e, n_vars, &mut v);
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        let mut quantifiers = std::collections::HashMap::new();
        for e in &nodes {
            free_slots_of_quantifiers(e, &mut quantifiers);
        }
        Ok(CompiledKb {
            n_vars,
            rebound,
            node_vars,
            quantifiers,
            node_names: kb.nodes.iter().map(|n| n.name.clone()).collect(),
            nodes,
            edges,
            out,
            starts: kb.start_indices(),
            goal: (0..kb.nodes.len()).map(|n| kb.is_goal(n)).collect(),
            learned,
            is_static,
            groups,
            anchors,
            closure,
        })
    }
}

/// The goal formula of a KB: its goal nodes' conditions, or-ed (what goal consistency evaluates).
pub fn goal_formula(kb: &KnowledgeBase) -> Formula {
    let mut parts: Vec<Formula> = kb
        .goals
        .iter()
        .filter_map(|(g, _)| kb.node_index(g))
        .map(|n| kb.nodes[n].condition.clone())
        .collect();
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        Formula::Or(parts)
    }
}
