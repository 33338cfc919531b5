//! Printing a KB back to its source syntax (for editors that save) and to Graphviz DOT.

use super::{Behaviour, KnowledgeBase};
use crate::domain::PredicateKind;
use crate::logic::{AtomExpr, Formula};

fn atom(a: &AtomExpr) -> String {
    Formula::Atom(a.clone()).to_string()
}

impl KnowledgeBase {
    /// The KB in its file syntax; parsing the result gives the same KB (places aside).
    pub fn to_source(&self) -> String {
        let mut s = String::new();
        s += &format!("kb {}\ndomain {}\n", self.name, self.domain);
        if !self.params.is_empty() {
            let ps: Vec<String> = self
                .params
                .iter()
                .map(|p| format!("?{} : {}", p.name, p.sort))
                .collect();
            s += &format!("mission {}\n", ps.join(", "));
        }
        if !self.vars.is_empty() {
            let vs: Vec<&str> = self.vars.iter().map(|(v, _)| v.as_str()).collect();
            s += &format!("vars {}\n", vs.join(" "));
        }
        s += &format!("threshold {}\n\n", self.threshold);
        for p in &self.predicates {
            let kind = if p.kind == PredicateKind::Learned {
                "learned"
            } else {
                "given"
            };
            let st = if p.is_static { " static" } else { "" };
            s += &format!("predicate {}/{} {kind}{st}\n", p.name, p.arity);
        }
        for c in &self.constraints {
            let k = c.kind.name();
            let ps: Vec<&str> = c.preds.iter().map(|(p, _)| p.as_str()).collect();
            s += &format!("constraint {k}({})\n", ps.join(", "));
        }
        s += "\n";
        for n in &self.nodes {
            s += &format!("node {} : {}", n.name, n.condition);
            if let Some([x, y]) = n.pos {
                s += &format!("  @ ({x}, {y})");
            }
            s += "\n";
        }
        s += "\n";
        for e in &self.edges {
            s += &format!("edge {} -> {} : {} ", e.from.0, e.to.0, e.label());
            s += &e.behaviour.describe();
            if !e.add.is_empty() {
                s += &format!(
                    " add {}",
                    e.add.iter().map(atom).collect::<Vec<_>>().join(", ")
                );
            }
            if !e.del.is_empty() {
                s += &format!(
                    " del {}",
                    e.del.iter().map(atom).collect::<Vec<_>>().join(", ")
                );
            }
            if !e.rebind.is_empty() {
                s += &format!(
                    " rebind {}",
                    e.rebind
                        .iter()
                        .map(|(v, _)| v.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            s += "\n";
        }
        s += &format!(
            "\nstart {}\ngoal {}\n",
            self.starts
                .iter()
                .map(|(g, _)| g.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            self.goals
                .iter()
                .map(|(g, _)| g.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        s
    }

    /// Graphviz DOT: nodes labelled with their conditions, edges with their operators.
    pub fn to_dot(&self) -> String {
        let esc = |s: &str| s.replace('\\', "\\\\").replace('"', "\\\"");
        let mut s = format!(
            "digraph \"{}\" {{\n  rankdir=LR;\n  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n",
            esc(&self.name)
        );
        for n in &self.nodes {
            let shape = if self.is_goal(self.node_index(&n.name).unwrap_or(0)) {
                ", peripheries=2"
            } else {
                ""
            };
            let start = if self.starts.iter().any(|(s, _)| *s == n.name) {
                ", penwidth=2"
            } else {
                ""
            };
            s += &format!(
                "  \"{}\" [label=\"{}\\n{}\"{shape}{start}];\n",
                esc(&n.name),
                esc(&n.name),
                esc(&n.condition.to_string())
            );
        }
        for e in &self.edges {
            let (style, kind) = match &e.behaviour {
                Behaviour::Primitive { action, .. } => ("solid", action.clone()),
                Behaviour::Learned { actions, .. } => (
                    "dashed",
                    format!(
                        "learned: {}",
                        actions
                            .iter()
                            .map(|(a, _)| a.as_str())
                            .collect::<Vec<_>>()
                            .join(",")
                    ),
                ),
            };
            let mut label = format!("{}\\n{kind}", e.label());
            if !e.add.is_empty() {
                label += &format!(
                    "\\n+{}",
                    e.add.iter().map(atom).collect::<Vec<_>>().join(" +")
                );
            }
            if !e.del.is_empty() {
                label += &format!(
                    "\\n-{}",
                    e.del.iter().map(atom).collect::<Vec<_>>().join(" -")
                );
            }
            s += &format!(
                "  \"{}\" -> \"{}\" [label=\"{}\", style={style}];\n",
                esc(&e.from.0),
                esc(&e.to.0),
                esc(&label).replace("\\\\n", "\\n")
            );
        }
        s + "}\n"
    }
}
