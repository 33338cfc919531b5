//! The KB editor's document: a KB file as a list of statements, where node and edge statements are
//! structured (so the graph can edit them) and everything else (header, predicates, constraints,
//! comments) is kept verbatim, in place. Printing gives back the same file for an unedited KB;
//! validation is the real parser and checker on the printed text, so the editor and `abil kb
//! check` never disagree. No egui here.

use crate::kb::{Diagnostic, KnowledgeBase};

/// A node statement: `node NAME : CONDITION @ (x, y)`. Equality is by content (not `raw`).
#[derive(Clone, Debug)]
pub struct NodeLine {
    pub name: String,
    pub condition: String,
    pub pos: [f32; 2],
    /// The statement as read, printed back as long as the fields still say the same (so an
    /// unedited statement keeps its layout and alignment).
    pub raw: Option<String>,
}

/// An edge statement: `edge FROM -> TO : OPERATOR BEHAVIOUR EFFECTS`. Equality is by content.
#[derive(Clone, Debug)]
pub struct EdgeLine {
    pub from: String,
    pub to: String,
    /// `goto(a)`.
    pub operator: String,
    /// `learned [forward, left, right]` or `primitive pickup`.
    pub behaviour: String,
    /// `add nextto(a, b)`, `del …`, `rebind …` (may be empty).
    pub effects: String,
    /// The statement as read (see [`NodeLine::raw`]).
    pub raw: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// Anything else, verbatim (may span several physical lines: comments, continuations).
    Text(String),
    Node(NodeLine),
    Edge(EdgeLine),
}

/// What a diagnostic points at in the document.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    Node(usize),
    Edge(usize),
    Other,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct KbDoc {
    pub statements: Vec<Statement>,
}

fn parse_node(s: &str) -> Option<NodeLine> {
    let rest = s.strip_prefix("node")?.trim_start();
    let (name, rest) = rest.split_once(':')?;
    let (cond, pos) = match rest.rsplit_once('@') {
        Some((c, p)) => {
            let p = p.trim().trim_start_matches('(').trim_end_matches(')');
            let (x, y) = p.split_once(',')?;
            (c, [x.trim().parse().ok()?, y.trim().parse().ok()?])
        }
        None => (rest, [0.0, 0.0]),
    };
    Some(NodeLine {
        name: name.trim().to_string(),
        condition: cond.trim().to_string(),
        pos,
        raw: None,
    })
}

fn parse_edge(s: &str) -> Option<EdgeLine> {
    let rest = s.strip_prefix("edge")?.trim_start();
    let (ends, rest) = rest.split_once(':')?;
    let (from, to) = ends.split_once("->")?;
    let rest = rest.trim();
    let close = rest.find(')')?;
    let operator = rest[..=close].trim().to_string();
    let rest = rest[close + 1..].trim();
    let (behaviour, effects) = if rest.starts_with("learned") {
        let end = rest.find(']').map_or(rest.len(), |i| i + 1);
        (&rest[..end], &rest[end..])
    } else if let Some(r) = rest.strip_prefix("instant") {
        (&rest[..rest.len() - r.len()], r)
    } else if let Some(r) = rest.strip_prefix("primitive") {
        let r = r.trim_start();
        let end = r.find(char::is_whitespace).unwrap_or(r.len());
        (&rest[..rest.len() - r.len() + end], &r[end..])
    } else {
        (rest, "")
    };
    Some(EdgeLine {
        from: from.trim().to_string(),
        to: to.trim().to_string(),
        operator,
        behaviour: behaviour.trim().to_string(),
        effects: effects.trim().to_string(),
        raw: None,
    })
}

fn fmt_num(v: f32) -> String {
    let r = v.round();
    if (v - r).abs() < 1e-3 {
        format!("{}", r as i64)
    } else {
        format!("{v:.1}")
    }
}

impl PartialEq for NodeLine {
    fn eq(&self, o: &NodeLine) -> bool {
        self.same(o)
    }
}

impl PartialEq for EdgeLine {
    fn eq(&self, o: &EdgeLine) -> bool {
        self.same(o)
    }
}

fn join(raw: &str) -> String {
    raw.split('\n').map(str::trim).collect::<Vec<_>>().join(" ")
}

impl NodeLine {
    fn same(&self, o: &NodeLine) -> bool {
        (&self.name, &self.condition, self.pos) == (&o.name, &o.condition, o.pos)
    }
    /// The raw text while it still parses to these fields, else a fresh line.
    fn print(&self) -> String {
        match &self.raw {
            Some(r) if parse_node(&join(r)).is_some_and(|p| p.same(self)) => r.clone(),
            _ => self.to_line(),
        }
    }
    pub fn to_line(&self) -> String {
        format!(
            "node {} : {} @ ({}, {})",
            self.name,
            self.condition,
            fmt_num(self.pos[0]),
            fmt_num(self.pos[1])
        )
    }
}

impl EdgeLine {
    fn same(&self, o: &EdgeLine) -> bool {
        (
            &self.from,
            &self.to,
            &self.operator,
            &self.behaviour,
            &self.effects,
        ) == (&o.from, &o.to, &o.operator, &o.behaviour, &o.effects)
    }
    fn print(&self) -> String {
        match &self.raw {
            Some(r) if parse_edge(&join(r)).is_some_and(|p| p.same(self)) => r.clone(),
            _ => self.to_line(),
        }
    }
    pub fn to_line(&self) -> String {
        let mut s = format!(
            "edge {} -> {} : {} {}",
            self.from, self.to, self.operator, self.behaviour
        );
        if !self.effects.is_empty() {
            s.push_str("  ");
            s.push_str(&self.effects);
        }
        s
    }
}

impl KbDoc {
    /// Splits KB source into statements. A statement whose continuation lines are indented (the
    /// format allows it) is joined onto one line if it is a node or an edge.
    pub fn parse(text: &str) -> KbDoc {
        let mut logical: Vec<String> = Vec::new();
        for line in text.lines() {
            let cont = line.starts_with([' ', '\t'])
                && !line.trim().is_empty()
                && !line.trim_start().starts_with('#');
            match logical.last_mut() {
                Some(prev) if cont && !prev.trim_start().starts_with('#') => {
                    prev.push('\n');
                    prev.push_str(line);
                }
                _ => logical.push(line.to_string()),
            }
        }
        let statements = logical
            .into_iter()
            .map(|l| {
                let joined = join(&l);
                if l.starts_with("node ") {
                    match parse_node(&joined) {
                        Some(n) => Statement::Node(NodeLine { raw: Some(l), ..n }),
                        None => Statement::Text(l),
                    }
                } else if l.starts_with("edge ") {
                    match parse_edge(&joined) {
                        Some(e) => Statement::Edge(EdgeLine { raw: Some(l), ..e }),
                        None => Statement::Text(l),
                    }
                } else {
                    Statement::Text(l)
                }
            })
            .collect();
        KbDoc { statements }
    }

    /// The source, and for each physical line (0-based) the item it belongs to.
    pub fn print(&self) -> (String, Vec<Item>) {
        let mut out = String::new();
        let mut map = Vec::new();
        let (mut n, mut e) = (0, 0);
        for st in &self.statements {
            let (text, item) = match st {
                Statement::Text(t) => (t.clone(), Item::Other),
                Statement::Node(x) => {
                    n += 1;
                    (x.print(), Item::Node(n - 1))
                }
                Statement::Edge(x) => {
                    e += 1;
                    (x.print(), Item::Edge(e - 1))
                }
            };
            for line in text.split('\n') {
                out.push_str(line);
                out.push('\n');
                map.push(item);
            }
        }
        (out, map)
    }

    pub fn source(&self) -> String {
        self.print().0
    }

    pub fn nodes(&self) -> impl Iterator<Item = &NodeLine> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Node(n) => Some(n),
            _ => None,
        })
    }
    pub fn edges(&self) -> impl Iterator<Item = &EdgeLine> {
        self.statements.iter().filter_map(|s| match s {
            Statement::Edge(e) => Some(e),
            _ => None,
        })
    }
    pub fn node_mut(&mut self, i: usize) -> Option<&mut NodeLine> {
        self.statements
            .iter_mut()
            .filter_map(|s| match s {
                Statement::Node(n) => Some(n),
                _ => None,
            })
            .nth(i)
    }
    pub fn edge_mut(&mut self, i: usize) -> Option<&mut EdgeLine> {
        self.statements
            .iter_mut()
            .filter_map(|s| match s {
                Statement::Edge(e) => Some(e),
                _ => None,
            })
            .nth(i)
    }
    pub fn node_count(&self) -> usize {
        self.nodes().count()
    }
    pub fn edge_count(&self) -> usize {
        self.edges().count()
    }

    /// Position (in `statements`) after the last statement matching `f`, else at the end.
    fn after_last(&self, f: impl Fn(&Statement) -> bool) -> usize {
        self.statements
            .iter()
            .rposition(f)
            .map_or(self.statements.len(), |i| i + 1)
    }

    /// Adds a node after the last node (a fresh name `node-k`, condition `true`) and returns its
    /// index.
    pub fn add_node(&mut self, pos: [f32; 2]) -> usize {
        let mut k = self.node_count();
        let name = loop {
            let name = format!("node-{k}");
            if self.nodes().all(|n| n.name != name) {
                break name;
            }
            k += 1;
        };
        let at = self.after_last(|s| matches!(s, Statement::Node(_)));
        self.statements.insert(
            at,
            Statement::Node(NodeLine {
                name,
                condition: "true".into(),
                pos,
                raw: None,
            }),
        );
        self.node_count()
            - 1
            - self.statements[at + 1..]
                .iter()
                .filter(|s| matches!(s, Statement::Node(_)))
                .count()
    }

    /// Adds an edge after the last edge (or the last node) and returns its index.
    pub fn add_edge(&mut self, from: &str, to: &str) -> usize {
        let mut at = self.after_last(|s| matches!(s, Statement::Edge(_)));
        if self.edge_count() == 0 {
            at = self.after_last(|s| matches!(s, Statement::Node(_)));
        }
        self.statements.insert(
            at,
            Statement::Edge(EdgeLine {
                from: from.into(),
                to: to.into(),
                operator: "op()".into(),
                behaviour: "learned [forward, left, right]".into(),
                effects: String::new(),
                raw: None,
            }),
        );
        self.statements[..=at]
            .iter()
            .filter(|s| matches!(s, Statement::Edge(_)))
            .count()
            - 1
    }

    /// Removes node `i` and every edge touching it.
    pub fn delete_node(&mut self, i: usize) {
        let Some(name) = self.nodes().nth(i).map(|n| n.name.clone()) else {
            return;
        };
        let mut k = 0;
        self.statements.retain(|s| match s {
            Statement::Node(_) => {
                k += 1;
                k - 1 != i
            }
            Statement::Edge(e) => e.from != name && e.to != name,
            Statement::Text(_) => true,
        });
    }

    pub fn delete_edge(&mut self, i: usize) {
        let mut k = 0;
        self.statements.retain(|s| match s {
            Statement::Edge(_) => {
                k += 1;
                k - 1 != i
            }
            _ => true,
        });
    }

    /// Renames node `i`, and the edges, `start` and `goal` statements that name it.
    pub fn rename_node(&mut self, i: usize, new: &str) {
        let Some(old) = self.nodes().nth(i).map(|n| n.name.clone()) else {
            return;
        };
        for s in &mut self.statements {
            match s {
                Statement::Edge(e) => {
                    if e.from == old {
                        e.from = new.to_string();
                    }
                    if e.to == old {
                        e.to = new.to_string();
                    }
                }
                Statement::Text(t) if t.starts_with("start ") || t.starts_with("goal ") => {
                    let (kw, rest) = t.split_once(' ').unwrap_or((t.as_str(), ""));
                    let names: Vec<String> = rest
                        .split(',')
                        .map(|n| {
                            if n.trim() == old {
                                new.to_string()
                            } else {
                                n.trim().to_string()
                            }
                        })
                        .collect();
                    *t = format!("{kw} {}", names.join(", "));
                }
                _ => {}
            }
        }
        if let Some(n) = self.node_mut(i) {
            n.name = new.to_string();
        }
    }

    /// Parses and checks the printed source: the KB and no diagnostics, or every diagnostic
    /// with the item it points at.
    pub fn validate(&self, file: &str) -> (Option<KnowledgeBase>, Vec<(Diagnostic, Item)>) {
        let (text, map) = self.print();
        match crate::catalogue::parse_kb(&text, file) {
            Ok(kb) => (Some(kb), Vec::new()),
            Err(e) => {
                let diags = e
                    .diagnostics
                    .into_iter()
                    .map(|d| {
                        let item = (d.loc.line as usize)
                            .checked_sub(1)
                            .and_then(|l| map.get(l).copied())
                            .unwrap_or(Item::Other);
                        (d, item)
                    })
                    .collect();
                (None, diags)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_kbs_round_trip_and_validate() {
        for (path, text) in crate::catalogue::BUNDLED {
            let doc = KbDoc::parse(text);
            assert!(doc.node_count() > 0, "{path}");
            assert_eq!(
                doc.source(),
                *text,
                "{path}: an unedited KB prints back byte for byte"
            );
            let (kb, diags) = doc.validate(path);
            assert!(diags.is_empty(), "{path}: {diags:?}");
            let original = crate::catalogue::parse_kb(text, path).unwrap();
            let kb = kb.unwrap();
            assert_eq!(kb.nodes.len(), original.nodes.len(), "{path}");
            assert_eq!(kb.edges.len(), original.edges.len(), "{path}");
            for (a, b) in kb.nodes.iter().zip(&original.nodes) {
                assert_eq!((a.name.as_str(), a.pos), (b.name.as_str(), b.pos), "{path}");
            }
            for (a, b) in kb.edges.iter().zip(&original.edges) {
                assert_eq!(a.label(), b.label(), "{path}");
                assert_eq!(a.behaviour.describe(), b.behaviour.describe(), "{path}");
                assert_eq!(a.add.len(), b.add.len(), "{path}");
            }
        }
    }

    #[test]
    fn edits_map_diagnostics_to_items() {
        let (_, text) = crate::catalogue::BUNDLED[0];
        let mut doc = KbDoc::parse(text);
        let n = doc.add_node([10.0, 20.0]);
        doc.node_mut(n).unwrap().condition = "holding(zz)".into();
        let (kb, diags) = doc.validate("x.kb");
        assert!(kb.is_none());
        assert!(
            diags.iter().any(|(_, item)| *item == Item::Node(n)),
            "{diags:?}"
        );
        doc.delete_node(n);
        assert!(doc.validate("x.kb").1.is_empty());
    }
}
