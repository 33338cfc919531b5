//! The KB file syntax. One statement per line; a line that starts indented continues the one above.
//! `#` comments run to the end of the line.
//!
//! ```text
//! kb unlock
//! domain babyai
//! mission ?C : colour
//! vars k d
//! threshold 0.5
//! predicate is-{red, green, blue, purple, yellow, grey}/1 learned static
//! predicate facing/1 given
//! constraint exactly-one(is-red, is-green, is-blue, is-purple, is-yellow, is-grey)
//! constraint unique(is-shelf)
//! constraint closed(is-carton)
//! node at-key : hands-free & facing(k) & is-key(k) & is-?C(k)   @ (160, 0)
//! edge start -> at-key : goto(k) learned [forward, left, right]
//! edge at-door -> goal : toggle(d) primitive toggle  add is-open(d)
//! start start
//! goal goal
//! ```

use super::{
    Behaviour, Constraint, ConstraintKind, Diagnostic, DiagnosticKind, Edge, KnowledgeBase, Node,
    Param, PredicateDecl,
};
use crate::domain::PredicateKind;
use crate::logic::syntax::{Cursor, SyntaxError, Tok, Token, lex, parse_formula};
use crate::logic::{AtomExpr, Loc};

fn syntax(e: SyntaxError) -> Diagnostic {
    Diagnostic::new(e.loc, DiagnosticKind::Syntax, e.message)
}
fn err(loc: Loc, message: impl Into<String>) -> Diagnostic {
    Diagnostic::new(loc, DiagnosticKind::Syntax, message)
}

/// Splits tokens into statements: a token first on its line at column 1 starts a new one.
fn statements(toks: &[Token]) -> Vec<Vec<Token>> {
    let mut out: Vec<Vec<Token>> = Vec::new();
    let mut line_start = true;
    for t in toks {
        if t.tok == Tok::Newline {
            line_start = true;
            continue;
        }
        if line_start && t.loc.column == 1 || out.is_empty() {
            out.push(Vec::new());
        }
        line_start = false;
        if let Some(last) = out.last_mut() {
            last.push(t.clone());
        }
    }
    out
}

/// Parses KB source. The first problem stops parsing (validation then reports all it finds).
pub fn parse(text: &str) -> Result<KnowledgeBase, Diagnostic> {
    let toks = lex(text).map_err(syntax)?;
    let mut kb = KnowledgeBase {
        name: String::new(),
        domain: String::new(),
        domain_loc: Loc::default(),
        params: Vec::new(),
        vars: Vec::new(),
        predicates: Vec::new(),
        constraints: Vec::new(),
        nodes: Vec::new(),
        edges: Vec::new(),
        starts: Vec::new(),
        goals: Vec::new(),
        threshold: 0.5,
        threshold_loc: Loc::default(),
        spec: Default::default(),
    };
    let mut threshold_loc = None;
    let mut have_start = false;
    let mut domain_loc = None;
    for stmt in statements(&toks) {
        let mut c = Cursor::new(&stmt);
        let (kw, loc) = c.word("a statement keyword").map_err(syntax)?;
        match kw.as_str() {
            "kb" => kb.name = c.word("the KB's name").map_err(syntax)?.0,
            "domain" => {
                kb.domain = c.word("a domain name").map_err(syntax)?.0;
                domain_loc = Some(loc);
                kb.domain_loc = loc;
            }
            "mission" => loop {
                let (p, ploc) = c.word("a mission parameter such as `?C`").map_err(syntax)?;
                let Some(name) = p.strip_prefix('?').filter(|n| !n.is_empty()) else {
                    return Err(err(
                        ploc,
                        format!("mission parameters start with `?`, found `{p}`"),
                    ));
                };
                c.expect_punct(":").map_err(syntax)?;
                let (sort, _) = c
                    .word("a parameter sort such as `colour`")
                    .map_err(syntax)?;
                kb.params.push(Param {
                    name: name.to_string(),
                    sort,
                    loc: ploc,
                });
                if !c.eat_punct(",") {
                    break;
                }
            },
            "vars" => {
                while !c.at_end_of_line() {
                    let (v, vloc) = c.word("a variable name").map_err(syntax)?;
                    kb.vars.push((v, vloc));
                    c.eat_punct(",");
                }
            }
            "threshold" => {
                let (w, wloc) = c.word("a number").map_err(syntax)?;
                kb.threshold = w
                    .parse()
                    .map_err(|_| err(wloc, format!("`{w}` is not a number")))?;
                threshold_loc = Some(wloc);
            }
            "predicate" => {
                let names = name_pattern(&mut c)?;
                c.expect_punct("/").map_err(syntax)?;
                let (a, aloc) = c.word("an arity").map_err(syntax)?;
                let arity: usize = a
                    .parse()
                    .map_err(|_| err(aloc, format!("`{a}` is not an arity")))?;
                let (k, kloc) = c.word("`learned` or `given`").map_err(syntax)?;
                let kind = match k.as_str() {
                    "learned" => PredicateKind::Learned,
                    "given" => PredicateKind::Given,
                    _ => {
                        return Err(err(
                            kloc,
                            format!("expected `learned` or `given`, found `{k}`"),
                        ));
                    }
                };
                let is_static = if c.at_word("static") {
                    c.bump();
                    true
                } else {
                    if c.at_word("fluent") {
                        c.bump();
                    }
                    false
                };
                for (name, nloc) in names {
                    kb.predicates.push(PredicateDecl {
                        name,
                        arity,
                        kind,
                        is_static,
                        loc: nloc,
                    });
                }
            }
            "constraint" => {
                let (k, kloc) = c
                    .word("`exactly-one`, `at-most-one`, `unique` or `closed`")
                    .map_err(syntax)?;
                let kind = match k.as_str() {
                    "exactly-one" => ConstraintKind::ExactlyOne,
                    "at-most-one" => ConstraintKind::AtMostOne,
                    "unique" => ConstraintKind::Unique,
                    "closed" => ConstraintKind::Closed,
                    _ => {
                        return Err(err(
                            kloc,
                            format!(
                                "unknown constraint `{k}` (exactly-one, at-most-one, unique, closed)"
                            ),
                        ));
                    }
                };
                c.expect_punct("(").map_err(syntax)?;
                let mut preds = Vec::new();
                loop {
                    preds.extend(name_pattern(&mut c)?);
                    if c.eat_punct(")") {
                        break;
                    }
                    c.expect_punct(",").map_err(syntax)?;
                }
                kb.constraints.push(Constraint {
                    kind,
                    preds,
                    loc: kloc,
                });
            }
            "node" => {
                let (name, _) = c.word("a node name").map_err(syntax)?;
                c.expect_punct(":").map_err(syntax)?;
                let condition = parse_formula(&mut c).map_err(syntax)?;
                let pos = if c.eat_punct("@") {
                    Some(position(&mut c)?)
                } else {
                    None
                };
                kb.nodes.push(Node {
                    name,
                    condition,
                    pos,
                    loc,
                });
            }
            "edge" => kb.edges.push(edge(&mut c, loc)?),
            "start" => loop {
                kb.starts.push(c.word("a start node").map_err(syntax)?);
                have_start = true;
                if !c.eat_punct(",") {
                    break;
                }
            },
            "goal" => loop {
                kb.goals.push(c.word("a goal node").map_err(syntax)?);
                if !c.eat_punct(",") {
                    break;
                }
            },
            _ => {
                return Err(err(
                    loc,
                    format!(
                        "unknown statement `{kw}` (kb, domain, mission, vars, threshold, predicate, constraint, node, edge, start, goal)"
                    ),
                ));
            }
        }
        if !c.at_end_of_line() {
            return Err(err(
                c.loc(),
                format!("unexpected {} at the end of the statement", c.describe()),
            ));
        }
    }
    let eof = toks.last().map(|t| t.loc).unwrap_or_default();
    let Some(domain_loc) = domain_loc else {
        return Err(err(eof, "missing `domain` statement"));
    };
    kb.threshold_loc = threshold_loc.unwrap_or(domain_loc);
    if !have_start {
        return Err(err(eof, "missing `start` statement"));
    }
    if kb.goals.is_empty() {
        return Err(err(eof, "missing `goal` statement"));
    }
    Ok(kb)
}

/// `is-open` or `is-{red, green}`: a name with optional brace alternatives, expanded.
fn name_pattern(c: &mut Cursor) -> Result<Vec<(String, Loc)>, Diagnostic> {
    let loc = c.loc();
    let mut names = vec![String::new()];
    let mut any = false;
    loop {
        if c.eat_punct("{") {
            let mut alts = Vec::new();
            loop {
                alts.push(c.word("a name").map_err(syntax)?.0);
                if c.eat_punct("}") {
                    break;
                }
                c.expect_punct(",").map_err(syntax)?;
            }
            names = names
                .iter()
                .flat_map(|n| alts.iter().map(move |a| format!("{n}{a}")))
                .collect();
            any = true;
        } else if let Some(Token {
            tok: Tok::Word(w), ..
        }) = c.peek()
        {
            // A word continues the pattern only when glued to it (`is-{a,b}-x`); a space ends it.
            if any && !w.starts_with('-') {
                break;
            }
            c.bump();
            names.iter_mut().for_each(|n| n.push_str(w));
            any = true;
        } else {
            break;
        }
    }
    if !any {
        return Err(err(
            loc,
            format!("expected a predicate name, found {}", c.describe()),
        ));
    }
    Ok(names.into_iter().map(|n| (n, loc)).collect())
}

fn number(c: &mut Cursor) -> Result<f32, Diagnostic> {
    let (w, loc) = c.word("a number").map_err(syntax)?;
    w.parse()
        .map_err(|_| err(loc, format!("`{w}` is not a number")))
}

fn position(c: &mut Cursor) -> Result<[f32; 2], Diagnostic> {
    c.expect_punct("(").map_err(syntax)?;
    let x = number(c)?;
    c.expect_punct(",").map_err(syntax)?;
    let y = number(c)?;
    c.expect_punct(")").map_err(syntax)?;
    Ok([x, y])
}

fn atom(c: &mut Cursor) -> Result<AtomExpr, Diagnostic> {
    let (name, loc) = c.word("an atom").map_err(syntax)?;
    let mut args = Vec::new();
    if c.eat_punct("(") && !c.eat_punct(")") {
        loop {
            args.push(c.word("an argument").map_err(syntax)?);
            if c.eat_punct(")") {
                break;
            }
            c.expect_punct(",").map_err(syntax)?;
        }
    }
    Ok(AtomExpr { name, loc, args })
}

fn edge(c: &mut Cursor, loc: Loc) -> Result<Edge, Diagnostic> {
    let from = c.word("the source node").map_err(syntax)?;
    c.expect_punct("->").map_err(syntax)?;
    let to = c.word("the target node").map_err(syntax)?;
    c.expect_punct(":").map_err(syntax)?;
    let op_atom = atom(c)?;
    let (kind, kloc) = c
        .word("`primitive`, `learned` or `instant`")
        .map_err(syntax)?;
    let behaviour = match kind.as_str() {
        "primitive" => {
            let (action, aloc) = c.word("an action").map_err(syntax)?;
            Behaviour::Primitive { action, loc: aloc }
        }
        "instant" => Behaviour::Learned {
            actions: Vec::new(),
            loc: kloc,
            steps: super::Steps::Instant,
        },
        "learned" => {
            let once = c.at_word("once");
            if once {
                c.bump();
            }
            c.expect_punct("[").map_err(syntax)?;
            let mut actions = Vec::new();
            if !c.eat_punct("]") {
                loop {
                    actions.push(c.word("an action").map_err(syntax)?);
                    if c.eat_punct("]") {
                        break;
                    }
                    c.expect_punct(",").map_err(syntax)?;
                }
            }
            Behaviour::Learned {
                actions,
                loc: kloc,
                steps: if once {
                    super::Steps::Once
                } else {
                    super::Steps::Any
                },
            }
        }
        _ => {
            return Err(err(
                kloc,
                format!(
                    "expected `primitive ACTION`, `learned [ACTIONS]`, `learned once [ACTIONS]` or `instant`, found `{kind}`"
                ),
            ));
        }
    };
    let mut e = Edge {
        from,
        to,
        op: op_atom.name,
        args: op_atom.args,
        behaviour,
        add: Vec::new(),
        del: Vec::new(),
        rebind: Vec::new(),
        loc,
    };
    while !c.at_end_of_line() {
        let (w, wloc) = c.word("`add`, `del` or `rebind`").map_err(syntax)?;
        match w.as_str() {
            "add" | "del" => loop {
                let a = atom(c)?;
                if w == "add" {
                    e.add.push(a)
                } else {
                    e.del.push(a)
                }
                if !c.eat_punct(",") {
                    break;
                }
            },
            "rebind" => loop {
                e.rebind.push(c.word("a variable").map_err(syntax)?);
                if !c.eat_punct(",") {
                    break;
                }
            },
            _ => {
                return Err(err(
                    wloc,
                    format!("expected `add`, `del` or `rebind`, found `{w}`"),
                ));
            }
        }
    }
    Ok(e)
}
