//! Knowledge bases as data: the paper's state machine of sub-task nodes and operator edges, read
//! from a human-writable file (`kbs/**/*.kb`), held in a `petgraph` graph, validated with located
//! diagnostics, planned over, and printed back (source and Graphviz DOT).
//! Architecture invariant: no task name appears here; everything a task needs is in its file.

mod check;
mod parse;
mod plan;
mod print;

pub use check::{check, resolve};
pub use parse::parse;
pub use plan::{Plan, PlanStep};

use crate::logic::{AtomExpr, Formula, Loc};
use petgraph::stable_graph::StableDiGraph;
use serde::{Deserialize, Serialize};

/// A predicate the KB uses, as declared in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredicateDecl {
    pub name: String,
    pub arity: usize,
    pub kind: crate::domain::PredicateKind,
    /// Static predicates (colour, type) never change along a demo, so a label at one step is a
    /// label at every step.
    pub is_static: bool,
    pub loc: Loc,
}

/// A mission parameter (`?C : colour`), filled per episode from the instruction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub sort: String,
    pub loc: Loc,
}

/// An integrity constraint that holds for every object in every state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    pub kind: ConstraintKind,
    pub preds: Vec<(String, Loc)>,
    pub loc: Loc,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConstraintKind {
    /// Exactly one of the unary predicates holds for each object (one colour, one type).
    ExactlyOne,
    /// At most one holds.
    AtMostOne,
    /// Each of the predicates holds for at most one object (the one shelf of the room): where
    /// abduction finds it true of one object, it is false of every other.
    Unique,
    /// The predicates hold only of objects the KB's variables are bound to (both cartons are
    /// moved): abduction labels every object no variable binds along a demo false.
    Closed,
}

impl ConstraintKind {
    pub fn name(self) -> &'static str {
        match self {
            ConstraintKind::ExactlyOne => "exactly-one",
            ConstraintKind::AtMostOne => "at-most-one",
            ConstraintKind::Unique => "unique",
            ConstraintKind::Closed => "closed",
        }
    }
    /// Whether it relates an object's predicates to each other (not objects to each other).
    pub fn per_object(self) -> bool {
        !matches!(self, ConstraintKind::Unique | ConstraintKind::Closed)
    }
}

/// A named sub-task condition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub name: String,
    pub condition: Formula,
    /// Layout position for editors.
    pub pos: Option<[f32; 2]>,
    pub loc: Loc,
}

/// How an operator acts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Behaviour {
    /// One env action, taken once (`pickup` when facing the key).
    Primitive { action: String, loc: Loc },
    /// A behaviour module restricted to these actions, taken until the target node holds (see
    /// [`Steps`] for how long).
    Learned {
        actions: Vec<(String, Loc)>,
        loc: Loc,
        #[serde(default)]
        steps: Steps,
    },
}

/// How many steps a learned operator takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Steps {
    /// Until its target node holds (`learned [ACTIONS]`).
    #[default]
    Any,
    /// Exactly one action (`learned once [ACTIONS]`): a module that chooses one action's
    /// arguments, the tabletop's pick and place poses.
    Once,
    /// None (`instant`): a choice that takes no action, such as the next object of a loop
    /// (`rebind`); it has no actions and no module.
    Instant,
}

/// An edge of the state machine: an operator with arguments, effects and behaviour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    pub from: (String, Loc),
    pub to: (String, Loc),
    pub op: String,
    pub args: Vec<(String, Loc)>,
    pub behaviour: Behaviour,
    pub add: Vec<AtomExpr>,
    pub del: Vec<AtomExpr>,
    /// Variables bound afresh each time this edge is taken: repetition over a set of objects.
    pub rebind: Vec<(String, Loc)>,
    pub loc: Loc,
}

impl Behaviour {
    /// `primitive pickup` or `learned [forward, left, right]`, as written in a KB file.
    pub fn describe(&self) -> String {
        match self {
            Behaviour::Primitive { action, .. } => format!("primitive {action}"),
            Behaviour::Learned {
                steps: Steps::Instant,
                ..
            } => "instant".into(),
            Behaviour::Learned { actions, steps, .. } => {
                format!(
                    "learned {}[{}]",
                    if *steps == Steps::Once { "once " } else { "" },
                    actions
                        .iter()
                        .map(|(a, _)| a.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        }
    }
}

impl Edge {
    /// `goto(k)`.
    pub fn label(&self) -> String {
        let args: Vec<&str> = self.args.iter().map(|(a, _)| a.as_str()).collect();
        format!("{}({})", self.op, args.join(", "))
    }
    pub fn is_learned(&self) -> bool {
        matches!(self.behaviour, Behaviour::Learned { .. })
    }
}

/// A knowledge base: the paper's G = ⟨V, E⟩ plus what it is written over.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnowledgeBase {
    pub name: String,
    pub domain: String,
    pub domain_loc: Loc,
    pub params: Vec<Param>,
    pub vars: Vec<(String, Loc)>,
    pub predicates: Vec<PredicateDecl>,
    pub constraints: Vec<Constraint>,
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
    /// Nodes a demonstration may start in (usually one; a sub-task demo may start mid-machine).
    pub starts: Vec<(String, Loc)>,
    pub goals: Vec<(String, Loc)>,
    /// Truth threshold for operator selection at run time.
    pub threshold: f32,
    /// The `threshold` line (the domain line when there is none).
    pub threshold_loc: Loc,
    /// The domain the KB was resolved against when it was loaded (`from_source`, `load`): what
    /// the abductor, the learners and the policies read. Empty for a KB that was only parsed.
    #[serde(skip)]
    pub spec: crate::domain::DomainSpec,
}

/// One finding of `check` or `parse`, with its place.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Diagnostic {
    pub loc: Loc,
    pub kind: DiagnosticKind,
    pub message: String,
}

/// What is wrong, for tools and tests; the message says it for people.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DiagnosticKind {
    Syntax,
    UnknownDomain,
    UnknownPredicate,
    Arity,
    PredicateKind,
    UnknownParam,
    UnboundVariable,
    DuplicateName,
    DanglingEdge,
    UnknownNode,
    GoalUnreachable,
    EffectsMismatch,
    EmptyActionSubset,
    UnknownAction,
    Foreach,
    Threshold,
}

impl Diagnostic {
    pub fn new(loc: Loc, kind: DiagnosticKind, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            loc,
            kind,
            message: message.into(),
        }
    }
    /// `file:line:column: error: message`.
    pub fn render(&self, file: &str) -> String {
        format!("{file}:{}: error: {}", self.loc, self.message)
    }
}

/// A KB that could not be used, with every diagnostic found.
#[derive(Debug, thiserror::Error)]
#[error("{}", .diagnostics.iter().map(|d| d.render(.file)).collect::<Vec<_>>().join("\n"))]
pub struct KbError {
    pub file: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl KnowledgeBase {
    /// Reads, parses and validates a KB file against the domains it may name.
    pub fn load(
        path: &std::path::Path,
        domains: &[crate::domain::DomainSpec],
    ) -> Result<KnowledgeBase, KbError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| KbError {
            file: file.clone(),
            diagnostics: vec![Diagnostic::new(
                Loc::default(),
                DiagnosticKind::Syntax,
                format!("cannot read: {e}"),
            )],
        })?;
        KnowledgeBase::from_source(&text, &file, domains)
    }

    /// Parses KB source, resolves its `domain` line among `domains` and validates it against that
    /// domain's spec; `file` names it in diagnostics.
    pub fn from_source(
        text: &str,
        file: &str,
        domains: &[crate::domain::DomainSpec],
    ) -> Result<KnowledgeBase, KbError> {
        let err = |diagnostics| KbError {
            file: file.into(),
            diagnostics,
        };
        let mut kb = parse(text).map_err(|d| err(vec![d]))?;
        let spec = resolve(&kb, domains).map_err(|d| err(vec![d]))?;
        let diagnostics = check(&kb, spec);
        if !diagnostics.is_empty() {
            return Err(err(diagnostics));
        }
        kb.spec = spec.clone();
        Ok(kb)
    }

    /// A fingerprint of what the KB says (its printed source, so layout and comments do not
    /// count): checkpoints record it, to refuse another KB.
    pub fn fingerprint(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.to_source().bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{h:016x}")
    }

    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }
    /// The first start node.
    pub fn start_index(&self) -> usize {
        self.starts
            .first()
            .and_then(|(s, _)| self.node_index(s))
            .unwrap_or(0)
    }
    pub fn start_indices(&self) -> Vec<usize> {
        self.starts
            .iter()
            .filter_map(|(s, _)| self.node_index(s))
            .collect()
    }
    pub fn is_goal(&self, node: usize) -> bool {
        self.goals.iter().any(|(g, _)| *g == self.nodes[node].name)
    }
    /// Edges leaving node `n`, by index, in file order.
    pub fn out_edges(&self, n: usize) -> Vec<usize> {
        let name = &self.nodes[n].name;
        (0..self.edges.len())
            .filter(|&e| self.edges[e].from.0 == *name)
            .collect()
    }
    pub fn edge_target(&self, e: usize) -> usize {
        self.node_index(&self.edges[e].to.0).unwrap_or(0)
    }
    pub fn var_names(&self) -> Vec<String> {
        self.vars.iter().map(|(v, _)| v.clone()).collect()
    }

    /// The learned predicates a KB's nodes and effects mention, every mission-parameter instantiation
    /// included, with the constraint groups they belong to: what its abduction can ground.
    pub fn relevant_predicates(&self) -> Vec<u16> {
        let domain = &self.spec;
        let mut names: Vec<String> = Vec::new();
        let mut add = |a: &crate::logic::AtomExpr| {
            let mut inst = vec![a.name.clone()];
            for p in &self.params {
                let values = domain.sort(&p.sort).unwrap_or(&[]);
                inst = inst
                    .iter()
                    .flat_map(|n| {
                        if n.contains(&format!("?{}", p.name)) {
                            values
                                .iter()
                                .map(|v| n.replace(&format!("?{}", p.name), v))
                                .collect::<Vec<_>>()
                        } else {
                            vec![n.clone()]
                        }
                    })
                    .collect();
            }
            names.extend(inst);
        };
        for n in &self.nodes {
            let mut atoms = Vec::new();
            n.condition.atoms(&mut Vec::new(), &mut atoms);
            atoms.iter().for_each(|(a, _)| add(a));
        }
        self.edges
            .iter()
            .flat_map(|e| e.add.iter().chain(&e.del))
            .for_each(&mut add);
        for c in &self.constraints {
            if c.preds.iter().any(|(p, _)| names.contains(p)) {
                names.extend(c.preds.iter().map(|(p, _)| p.clone()));
            }
        }
        let mut out: Vec<u16> = names
            .iter()
            .filter_map(|n| domain.predicate(n))
            .filter(|(_, p)| p.kind == crate::domain::PredicateKind::Learned)
            .map(|(i, _)| i as u16)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    pub fn predicate(&self, name: &str) -> Option<&PredicateDecl> {
        self.predicates.iter().find(|p| p.name == name)
    }

    /// The state machine as a graph: node weights index `nodes`, edge weights index `edges`.
    pub fn graph(&self) -> StableDiGraph<usize, usize> {
        let mut g = StableDiGraph::new();
        let ids: Vec<_> = (0..self.nodes.len()).map(|i| g.add_node(i)).collect();
        for (i, e) in self.edges.iter().enumerate() {
            if let (Some(a), Some(b)) = (self.node_index(&e.from.0), self.node_index(&e.to.0)) {
                g.add_edge(ids[a], ids[b], i);
            }
        }
        g
    }
}
