//! Tokens with their places in the source, and the formula grammar shared by every file a person
//! writes (KB files). Every token carries a line and column so a diagnostic can point at it.
//!
//! ```text
//! formula := disj
//! disj    := conj ('|' conj)*
//! conj    := unary ('&' unary)*
//! unary   := ('!' | 'not') unary | quant | '(' formula ')' | 'true' | 'false' | atom
//! quant   := ('exists' | 'forall' | 'foreach') VAR (',' VAR)* '.' formula   (extends to the right)
//! atom    := NAME [ '(' VAR (',' VAR)* ')' ]       NAME may hold mission parameters: is-?C
//! ```

use super::formula::{AtomExpr, Formula, Quantifier};
use serde::{Deserialize, Serialize};

/// A place in a source file, 1-based.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Default, PartialOrd, Ord, Serialize, Deserialize,
)]
pub struct Loc {
    pub line: u32,
    pub column: u32,
}

impl std::fmt::Display for Loc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// Names, keywords, numbers and `?PARAM`s: `hands-free`, `is-?C`, `node`, `0.5`, `?C`.
    Word(String),
    /// One of `( ) [ ] , . : & | ! @ { } /` or `->`.
    Punct(&'static str),
    Newline,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub loc: Loc,
}

/// A syntax error at a place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    pub loc: Loc,
    pub message: String,
}

fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '?' | '+')
}

/// Splits source text into tokens; `#` starts a comment to the end of the line.
pub fn lex(text: &str) -> Result<Vec<Token>, SyntaxError> {
    let mut out = Vec::new();
    for (li, line) in text.lines().enumerate() {
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        let loc = |i: usize| Loc {
            line: li as u32 + 1,
            column: i as u32 + 1,
        };
        while i < chars.len() {
            let c = chars[i];
            if c == '#' {
                break;
            }
            if c.is_whitespace() {
                i += 1;
                continue;
            }
            if c == '-' && chars.get(i + 1) == Some(&'>') {
                out.push(Token {
                    tok: Tok::Punct("->"),
                    loc: loc(i),
                });
                i += 2;
                continue;
            }
            let punct = [
                "(", ")", "[", "]", ",", ":", "&", "|", "!", "@", "{", "}", "/",
            ]
            .into_iter()
            .find(|p| p.starts_with(c));
            if let Some(p) = punct {
                out.push(Token {
                    tok: Tok::Punct(p),
                    loc: loc(i),
                });
                i += 1;
                continue;
            }
            if c == '.' && !chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()) {
                out.push(Token {
                    tok: Tok::Punct("."),
                    loc: loc(i),
                });
                i += 1;
                continue;
            }
            if is_word_char(c) || c == '.' {
                let start = i;
                while i < chars.len()
                    && (is_word_char(chars[i])
                        || (chars[i] == '.'
                            && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit())))
                {
                    // `->` ends a word: `a->b` is three tokens.
                    if chars[i] == '-' && chars.get(i + 1) == Some(&'>') {
                        break;
                    }
                    i += 1;
                }
                out.push(Token {
                    tok: Tok::Word(chars[start..i].iter().collect()),
                    loc: loc(start),
                });
                continue;
            }
            return Err(SyntaxError {
                loc: loc(i),
                message: format!("unexpected character `{c}`"),
            });
        }
        out.push(Token {
            tok: Tok::Newline,
            loc: loc(chars.len()),
        });
    }
    Ok(out)
}

/// A cursor over tokens.
pub struct Cursor<'a> {
    pub toks: &'a [Token],
    pub pos: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(toks: &'a [Token]) -> Cursor<'a> {
        Cursor { toks, pos: 0 }
    }
    pub fn peek(&self) -> Option<&'a Token> {
        self.toks.get(self.pos)
    }
    pub fn loc(&self) -> Loc {
        self.peek()
            .map(|t| t.loc)
            .or_else(|| self.toks.last().map(|t| t.loc))
            .unwrap_or_default()
    }
    pub fn bump(&mut self) -> Option<&'a Token> {
        let t = self.toks.get(self.pos);
        self.pos += 1;
        t
    }
    pub fn at_punct(&self, p: &str) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Punct(q), .. }) if *q == p)
    }
    pub fn at_word(&self, w: &str) -> bool {
        matches!(self.peek(), Some(Token { tok: Tok::Word(q), .. }) if q == w)
    }
    pub fn at_end_of_line(&self) -> bool {
        matches!(
            self.peek(),
            None | Some(Token {
                tok: Tok::Newline,
                ..
            })
        )
    }
    pub fn eat_punct(&mut self, p: &str) -> bool {
        if self.at_punct(p) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    pub fn expect_punct(&mut self, p: &str) -> Result<Loc, SyntaxError> {
        let loc = self.loc();
        if self.eat_punct(p) {
            Ok(loc)
        } else {
            Err(SyntaxError {
                loc,
                message: format!("expected `{p}`, found {}", self.describe()),
            })
        }
    }
    pub fn word(&mut self, what: &str) -> Result<(String, Loc), SyntaxError> {
        match self.peek() {
            Some(Token {
                tok: Tok::Word(w),
                loc,
            }) => {
                self.pos += 1;
                Ok((w.clone(), *loc))
            }
            _ => Err(SyntaxError {
                loc: self.loc(),
                message: format!("expected {what}, found {}", self.describe()),
            }),
        }
    }
    pub fn describe(&self) -> String {
        match self.peek() {
            None
            | Some(Token {
                tok: Tok::Newline, ..
            }) => "the end of the line".into(),
            Some(Token {
                tok: Tok::Word(w), ..
            }) => format!("`{w}`"),
            Some(Token {
                tok: Tok::Punct(p), ..
            }) => format!("`{p}`"),
        }
    }
}

const KEYWORDS: [&str; 7] = ["exists", "forall", "foreach", "not", "true", "false", "in"];

fn is_var_name(w: &str) -> bool {
    w.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Parses a formula up to the end of the line or a token it does not understand (the caller checks
/// what follows).
pub fn parse_formula(c: &mut Cursor) -> Result<Formula, SyntaxError> {
    parse_disj(c)
}

fn parse_disj(c: &mut Cursor) -> Result<Formula, SyntaxError> {
    let mut parts = vec![parse_conj(c)?];
    while c.eat_punct("|") {
        parts.push(parse_conj(c)?);
    }
    Ok(if parts.len() == 1 {
        parts.remove(0)
    } else {
        Formula::Or(parts)
    })
}

fn parse_conj(c: &mut Cursor) -> Result<Formula, SyntaxError> {
    let mut parts = vec![parse_unary(c)?];
    while c.eat_punct("&") {
        parts.push(parse_unary(c)?);
    }
    Ok(if parts.len() == 1 {
        parts.remove(0)
    } else {
        Formula::And(parts)
    })
}

fn parse_unary(c: &mut Cursor) -> Result<Formula, SyntaxError> {
    if c.eat_punct("!") {
        return Ok(Formula::Not(Box::new(parse_unary(c)?)));
    }
    if c.eat_punct("(") {
        let f = parse_formula(c)?;
        c.expect_punct(")")?;
        return Ok(f);
    }
    let loc = c.loc();
    let (w, _) = c.word("a formula")?;
    match w.as_str() {
        "not" => Ok(Formula::Not(Box::new(parse_unary(c)?))),
        "true" => Ok(Formula::Const(true)),
        "false" => Ok(Formula::Const(false)),
        "exists" | "forall" | "foreach" => {
            let q = match w.as_str() {
                "exists" => Quantifier::Exists,
                "forall" => Quantifier::Forall,
                _ => Quantifier::Foreach,
            };
            let mut vars = Vec::new();
            loop {
                let (v, vloc) = c.word("a variable")?;
                if !is_var_name(&v) || KEYWORDS.contains(&v.as_str()) {
                    return Err(SyntaxError {
                        loc: vloc,
                        message: format!("`{v}` is not a variable name"),
                    });
                }
                vars.push((v, vloc));
                if !c.eat_punct(",") {
                    break;
                }
            }
            c.expect_punct(".")?;
            let mut body = parse_formula(c)?;
            for (v, vloc) in vars.into_iter().rev() {
                body = Formula::Quant {
                    q,
                    var: v,
                    loc: vloc,
                    body: Box::new(body),
                };
            }
            Ok(body)
        }
        _ => {
            if w.chars().next().is_some_and(|ch| ch.is_ascii_digit()) {
                return Err(SyntaxError {
                    loc,
                    message: format!("expected a formula, found `{w}`"),
                });
            }
            let mut args = Vec::new();
            if c.eat_punct("(") && !c.eat_punct(")") {
                loop {
                    let (a, aloc) = c.word("an argument")?;
                    args.push((a, aloc));
                    if c.eat_punct(")") {
                        break;
                    }
                    c.expect_punct(",")?;
                }
            }
            Ok(Formula::Atom(AtomExpr { name: w, loc, args }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Formula {
        let toks = lex(s).unwrap();
        let mut c = Cursor::new(&toks);
        let f = parse_formula(&mut c).unwrap();
        assert!(c.at_end_of_line(), "left over: {}", c.describe());
        f
    }

    #[test]
    fn and_binds_tighter_than_or_and_quantifiers_extend_right() {
        let f = parse("a & b | !c & exists o. facing(o) & is-?C(o)");
        assert_eq!(
            f.to_string(),
            "a & b | !c & (exists o. facing(o) & is-?C(o))"
        );
    }

    #[test]
    fn arrows_split_words_and_comments_are_skipped() {
        let toks = lex("edge start->at-key # go\n").unwrap();
        let words: Vec<_> = toks.iter().map(|t| format!("{:?}", t.tok)).collect();
        assert_eq!(words.len(), 5, "{words:?}");
        assert_eq!(
            toks[2].loc,
            Loc {
                line: 1,
                column: 11
            }
        );
    }

    #[test]
    fn errors_point_at_the_offending_token() {
        let toks = lex("hands-free & (facing(k)").unwrap();
        let mut c = Cursor::new(&toks);
        let e = parse_formula(&mut c).unwrap_err();
        assert_eq!(
            e.loc,
            Loc {
                line: 1,
                column: 24
            }
        );
        assert!(lex("a $ b").is_err());
    }
}
