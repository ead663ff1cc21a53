//! The CRD-LTL parser: text to [`Formula<Atom>`], with byte spans in every error.
//!
//! # Grammar (`docs/formulas.md`)
//! ```text
//! formula   := formula binop formula | unop formula | "(" formula ")" | atom | const
//! atom      := skill "[" referent ("," referent)* "]" | prop | "\"" quoted "\""
//! referent  := name ("::" comparator "(" referent ("," referent)* ")")*
//! name      := [A-Za-z0-9_]+            skill := near | pick | release
//! ```
//! Precedence and associativity follow Spot's `parsetl.yy`, loosest first:
//! `->` `<->` (right-assoc, one level), `|` (left), `xor` (left), `&` (left), `U` `R`
//! `W` `M` (right-assoc, one level), then every prefix operator `! X F G` binds
//! tightest. So `F a U b` is `(F a) U b`, `a U b U c` is `a U (b U c)`, `a -> b <-> c`
//! is `a -> (b <-> c)`, `a | b & c` is `a | (b & c)` and `a | b xor c & d` is
//! `a | (b xor (c & d))`.
//!
//! Exclusive or (`xor`, `^`, `⊕`) has no node of its own: `a xor b` is read as
//! `!(a <-> b)`, the formula it abbreviates, so the printer writes it that way.
//!
//! Alternative spellings accepted (Spot's, where cheap): `&&` `/\` `∧` for `&`; `||` `\/`
//! `∨` for `|`; `~` `¬` for `!`; `=>` `→` for `->`; `<=>` `↔` for `<->`; `V` for `R`;
//! `[]` `□` for `G`; `<>` `◇` for `F`; `○` for `X`; `1` `0` and any capitalisation of
//! `true` `false` for the constants. Whitespace is allowed between any two tokens. So
//! every LTL formula Spot prints (`ltlcross`'s `%f`, `randltl`, `ltlfilt`, fully
//! parenthesised or not) parses, as long as its atoms are names of `[A-Za-z0-9_]` or
//! double-quoted; Spot also allows `.` in bare names (`a.b`), limp only quoted (`"a.b"`).
//!
//! Propositions follow Spot's naming rule: a word that starts with `F`, `G` or `X`
//! (not followed by a digit) is that operator applied to the rest, so `GFa` is `G F a`
//! and Listing 4's `FD` is `F D`; `X0` is a proposition. Any other name can be written
//! in double quotes (`"GFa"`, with `\"` and `\\` escapes). Referent and skill names live
//! inside brackets and are never split. `xor` is the operator, never a proposition
//! (`"xor"` is one).
//!
//! The lexer works on bytes and slices of the source; the only allocations are the
//! names stored in the resulting atoms (and error messages).

use crate::ast::{
    Atom, BinaryOp, Comparator, Constraint, Formula, Referent, Skill, SkillAtom, UnaryOp,
};
use crate::error::{Found, ParseError, ParseErrorKind, Span};

/// The deepest nesting (of the syntax tree, and of parentheses/brackets) the parser
/// accepts. It bounds recursion so that no input can overflow the stack.
pub const MAX_DEPTH: usize = 400;

/// Parses a CRD-LTL formula (stage 1 plain propositions or stage 2 skill predicates).
///
/// ```
/// let f = limp_ltl::parse("F ( near[chair::isbetween(sofa,bag)] & F pick[bag] )").unwrap();
/// assert_eq!(f.to_string(), "F(near[chair::isbetween(sofa, bag)] & F pick[bag])");
/// let err = limp_ltl::parse("F (a & b").unwrap_err();
/// assert_eq!(err.to_string(), "expected `)` to close `(` at 2, found end of input at 8..8");
/// ```
pub fn parse(source: &str) -> Result<Formula<Atom>, ParseError> {
    let mut parser = Parser::new(source);
    let (formula, _) = parser.expr(0)?;
    parser.expect_end()?;
    Ok(formula)
}

/// Parses one composable referent descriptor (`kettle::isleftof(green_seat)`): the single
/// CRD grammar, shared with the crd crate. Surrounding whitespace is allowed.
///
/// ```
/// let r = limp_ltl::parse_referent("brown_bag :: isbetween( television , kettle::isleftof(green_seat) )").unwrap();
/// assert_eq!(r.to_string(), "brown_bag::isbetween(television, kettle::isleftof(green_seat))");
/// ```
pub fn parse_referent(source: &str) -> Result<Referent, ParseError> {
    let mut parser = Parser::new(source);
    parser.pos = parser.skip_ws(0);
    let referent = parser.referent()?;
    parser.pos = parser.skip_ws(parser.pos);
    if parser.pos < source.len() {
        return Err(parser.error_at(parser.pos, "`::` or end of input"));
    }
    Ok(referent)
}

/// Parses one atom: a skill predicate (`release[brown_bag, sink]`) or a proposition.
pub fn parse_atom(source: &str) -> Result<Atom, ParseError> {
    let mut parser = Parser::new(source);
    let token = parser.peek()?;
    let atom = match token.tok {
        Tok::Ident | Tok::Quoted => parser.atom(token)?,
        _ => return Err(parser.unexpected(token, "an atom")),
    };
    parser.expect_end()?;
    Ok(atom)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tok {
    Ident,
    Quoted,
    Const(bool),
    Unary(UnaryOp),
    Binary(BinaryOp),
    /// Exclusive or, read as the negated equivalence.
    Xor,
    LParen,
    RParen,
    /// A stray `]` (never valid at formula level; lexed so errors can name it).
    RBracket,
    End,
}

#[derive(Debug, Clone, Copy)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
}

struct Parser<'s> {
    src: &'s str,
    bytes: &'s [u8],
    /// Byte offset where the next token is lexed (after `peeked`, if any).
    pos: usize,
    peeked: Option<Token>,
    /// Current recursion depth (guarded by `MAX_DEPTH`).
    nesting: usize,
}

fn is_name_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

impl<'s> Parser<'s> {
    fn new(src: &'s str) -> Self {
        Parser {
            src,
            bytes: src.as_bytes(),
            pos: 0,
            peeked: None,
            nesting: 0,
        }
    }

    // ---------------------------------------------------------------- lexing

    fn skip_ws(&self, mut at: usize) -> usize {
        while at < self.bytes.len() {
            let b = self.bytes[at];
            if b.is_ascii_whitespace() {
                at += 1;
            } else if b < 0x80 {
                break;
            } else {
                match self.src[at..].chars().next() {
                    Some(c) if c.is_whitespace() => at += c.len_utf8(),
                    _ => break,
                }
            }
        }
        at
    }

    fn word_end(&self, mut at: usize) -> usize {
        while at < self.bytes.len() && is_name_byte(self.bytes[at]) {
            at += 1;
        }
        at
    }

    /// What is at byte `at`, for an error message: a whole word, one character, or the end.
    fn found_at(&self, at: usize) -> (Found, Span) {
        if at >= self.bytes.len() {
            return (Found::EndOfInput, self.bytes.len()..self.bytes.len());
        }
        let end = if is_name_byte(self.bytes[at]) {
            self.word_end(at)
        } else {
            at + self.src[at..].chars().next().map_or(1, char::len_utf8)
        };
        (Found::Text(self.src[at..end].to_owned()), at..end)
    }

    fn error_at(&self, at: usize, expected: &'static str) -> ParseError {
        let (found, span) = self.found_at(at);
        ParseError::new(ParseErrorKind::Expected { expected, found }, span)
    }

    fn lex(&self, at: usize) -> Result<Token, ParseError> {
        let start = self.skip_ws(at);
        let token = |tok, len: usize| {
            Ok(Token {
                tok,
                start,
                end: start + len,
            })
        };
        let Some(&b) = self.bytes.get(start) else {
            return token(Tok::End, 0);
        };
        let next = self.bytes.get(start + 1).copied();
        match b {
            b'(' => token(Tok::LParen, 1),
            b')' => token(Tok::RParen, 1),
            b']' => token(Tok::RBracket, 1),
            b'!' | b'~' => token(Tok::Unary(UnaryOp::Not), 1),
            b'&' => token(
                Tok::Binary(BinaryOp::And),
                if next == Some(b'&') { 2 } else { 1 },
            ),
            b'|' => token(
                Tok::Binary(BinaryOp::Or),
                if next == Some(b'|') { 2 } else { 1 },
            ),
            b'/' if next == Some(b'\\') => token(Tok::Binary(BinaryOp::And), 2),
            b'\\' if next == Some(b'/') => token(Tok::Binary(BinaryOp::Or), 2),
            b'-' if next == Some(b'>') => token(Tok::Binary(BinaryOp::Implies), 2),
            b'=' if next == Some(b'>') => token(Tok::Binary(BinaryOp::Implies), 2),
            b'<' => match (next, self.bytes.get(start + 2).copied()) {
                (Some(b'-' | b'='), Some(b'>')) => token(Tok::Binary(BinaryOp::Equiv), 3),
                (Some(b'>'), _) => token(Tok::Unary(UnaryOp::Finally), 2),
                _ => Err(self.unexpected_char(start)),
            },
            b'[' if next == Some(b']') => token(Tok::Unary(UnaryOp::Globally), 2),
            b'^' => token(Tok::Xor, 1),
            b'"' => self.lex_quoted(start),
            b'0'..=b'9' => {
                let end = self.word_end(start);
                match &self.src[start..end] {
                    "0" => token(Tok::Const(false), 1),
                    "1" => token(Tok::Const(true), 1),
                    word => Err(ParseError::new(
                        ParseErrorKind::LeadingDigit {
                            word: word.to_owned(),
                        },
                        start..end,
                    )),
                }
            }
            b'A'..=b'Z' | b'a'..=b'z' | b'_' => Ok(self.lex_word(start)),
            0x80.. => {
                let rest = &self.src[start..];
                let c = rest.chars().next().unwrap_or('\u{fffd}');
                let tok = match c {
                    '∧' => Tok::Binary(BinaryOp::And),
                    '∨' => Tok::Binary(BinaryOp::Or),
                    '¬' => Tok::Unary(UnaryOp::Not),
                    '→' => Tok::Binary(BinaryOp::Implies),
                    '↔' => Tok::Binary(BinaryOp::Equiv),
                    '□' => Tok::Unary(UnaryOp::Globally),
                    '◇' => Tok::Unary(UnaryOp::Finally),
                    '○' => Tok::Unary(UnaryOp::Next),
                    '⊕' => Tok::Xor,
                    _ => return Err(self.unexpected_char(start)),
                };
                token(tok, c.len_utf8())
            }
            _ => Err(self.unexpected_char(start)),
        }
    }

    fn unexpected_char(&self, at: usize) -> ParseError {
        let c = self.src[at..].chars().next().unwrap_or('\u{fffd}');
        ParseError::new(
            ParseErrorKind::UnexpectedCharacter { ch: c },
            at..at + c.len_utf8(),
        )
    }

    fn lex_word(&self, start: usize) -> Token {
        let end = self.word_end(start);
        let word = &self.src[start..end];
        let tok = |tok, end| Token { tok, start, end };
        if word.eq_ignore_ascii_case("true") {
            return tok(Tok::Const(true), end);
        }
        if word.eq_ignore_ascii_case("false") {
            return tok(Tok::Const(false), end);
        }
        if word == "xor" {
            return tok(Tok::Xor, end);
        }
        let bytes = word.as_bytes();
        let prefix_op = match bytes[0] {
            b'F' => Some(UnaryOp::Finally),
            b'G' => Some(UnaryOp::Globally),
            b'X' => Some(UnaryOp::Next),
            _ => None,
        };
        if let Some(op) = prefix_op {
            // Spot: `Fa` is `F a`, `GFa` is `G F a`, but `X0` is a proposition.
            if bytes.len() == 1 || !bytes[1].is_ascii_digit() {
                return tok(Tok::Unary(op), start + 1);
            }
        }
        let binary = match word {
            "U" => Some(BinaryOp::Until),
            "R" | "V" => Some(BinaryOp::Release),
            "W" => Some(BinaryOp::WeakUntil),
            "M" => Some(BinaryOp::StrongRelease),
            _ => None,
        };
        match binary {
            Some(op) => tok(Tok::Binary(op), end),
            None => tok(Tok::Ident, end),
        }
    }

    fn lex_quoted(&self, start: usize) -> Result<Token, ParseError> {
        let mut at = start + 1;
        while at < self.bytes.len() {
            match self.bytes[at] {
                b'\\' => at += 2,
                b'"' => {
                    return Ok(Token {
                        tok: Tok::Quoted,
                        start,
                        end: at + 1,
                    });
                }
                _ => at += 1,
            }
        }
        Err(ParseError::new(
            ParseErrorKind::UnterminatedQuote,
            start..self.bytes.len(),
        ))
    }

    fn peek(&mut self) -> Result<Token, ParseError> {
        if let Some(token) = self.peeked {
            return Ok(token);
        }
        let token = self.lex(self.pos)?;
        self.peeked = Some(token);
        self.pos = token.end;
        Ok(token)
    }

    fn bump(&mut self) {
        self.peeked = None;
    }

    fn unexpected(&self, token: Token, expected: &'static str) -> ParseError {
        let found = match token.tok {
            Tok::End => Found::EndOfInput,
            _ => Found::Text(self.src[token.start..token.end].to_owned()),
        };
        ParseError::new(
            ParseErrorKind::Expected { expected, found },
            token.start..token.end,
        )
    }

    fn enter(&mut self, at: usize) -> Result<(), ParseError> {
        self.nesting += 1;
        if self.nesting > MAX_DEPTH {
            return Err(ParseError::new(
                ParseErrorKind::TooDeep { limit: MAX_DEPTH },
                at..at + 1,
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.nesting -= 1;
    }

    fn expect_end(&mut self) -> Result<(), ParseError> {
        let token = self.peek()?;
        match token.tok {
            Tok::End => Ok(()),
            Tok::RParen => Err(ParseError::new(
                ParseErrorKind::Unmatched { delimiter: ')' },
                token.start..token.end,
            )),
            _ => Err(self.unexpected(token, "a binary operator or end of input")),
        }
    }

    // ---------------------------------------------------------------- formulas

    /// Precedence climbing over the binary operators of level `min_level` and up.
    /// Returns the formula and its tree depth.
    fn expr(&mut self, min_level: u8) -> Result<(Formula<Atom>, usize), ParseError> {
        let (mut lhs, mut depth) = self.unary()?;
        loop {
            let token = self.peek()?;
            let Some((level, right_associative)) = binding(token.tok) else {
                break;
            };
            if level < min_level {
                break;
            }
            self.bump();
            let next_min = if right_associative { level } else { level + 1 };
            self.enter(token.start)?;
            let (rhs, rhs_depth) = self.expr(next_min)?;
            self.leave();
            // `a xor b` is two nodes deep: `!(a <-> b)`.
            let own = if token.tok == Tok::Xor { 2 } else { 1 };
            depth = own + depth.max(rhs_depth);
            if depth > MAX_DEPTH {
                return Err(ParseError::new(
                    ParseErrorKind::TooDeep { limit: MAX_DEPTH },
                    token.start..token.end,
                ));
            }
            lhs = match token.tok {
                Tok::Binary(op) => Formula::binary(op, lhs, rhs),
                _ => Formula::not(Formula::binary(BinaryOp::Equiv, lhs, rhs)),
            };
        }
        Ok((lhs, depth))
    }

    fn unary(&mut self) -> Result<(Formula<Atom>, usize), ParseError> {
        let token = self.peek()?;
        match token.tok {
            Tok::Unary(op) => {
                self.bump();
                self.enter(token.start)?;
                let (operand, depth) = self.unary()?;
                self.leave();
                Ok((Formula::unary(op, operand), depth + 1))
            }
            Tok::LParen => {
                self.bump();
                self.enter(token.start)?;
                let (inner, depth) = self.expr(0)?;
                self.leave();
                let close = self.peek()?;
                if close.tok != Tok::RParen {
                    let found = match close.tok {
                        Tok::End => Found::EndOfInput,
                        _ => Found::Text(self.src[close.start..close.end].to_owned()),
                    };
                    return Err(ParseError::new(
                        ParseErrorKind::Unclosed {
                            close: ')',
                            open: '(',
                            open_at: token.start,
                            found,
                        },
                        close.start..close.end,
                    ));
                }
                self.bump();
                Ok((inner, depth))
            }
            Tok::Const(b) => {
                self.bump();
                Ok((Formula::Bool(b), 1))
            }
            Tok::Ident | Tok::Quoted => Ok((Formula::Atom(self.atom(token)?), 1)),
            Tok::Binary(_) | Tok::Xor | Tok::RParen | Tok::RBracket | Tok::End => {
                Err(self.unexpected(token, "a formula"))
            }
        }
    }

    /// Parses the atom starting with the (peeked) identifier or quoted token.
    fn atom(&mut self, token: Token) -> Result<Atom, ParseError> {
        self.bump();
        if token.tok == Tok::Quoted {
            return Ok(Atom::Prop(unescape(
                &self.src[token.start + 1..token.end - 1],
            )));
        }
        let name = &self.src[token.start..token.end];
        let after = self.skip_ws(token.end);
        match self.bytes.get(after) {
            Some(b'[')
                if self.bytes.get(after + 1) != Some(&b']') || Skill::from_name(name).is_some() =>
            {
                let Some(skill) = Skill::from_name(name) else {
                    return Err(ParseError::new(
                        ParseErrorKind::UnknownSkill {
                            name: name.to_owned(),
                        },
                        token.start..token.end,
                    ));
                };
                let (args, end) =
                    self.arguments(after, b']', skill.name(), skill.arity(), token.start)?;
                self.pos = end;
                Ok(Atom::Skill(SkillAtom { skill, args }))
            }
            Some(b'(') if Skill::from_name(name).is_some() => Err(ParseError::new(
                ParseErrorKind::Expected {
                    expected: "`[` after a skill name (skills take their referents in square brackets)",
                    found: Found::Text("(".to_owned()),
                },
                after..after + 1,
            )),
            Some(b':') if self.bytes.get(after + 1) == Some(&b':') => Err(ParseError::new(
                ParseErrorKind::ReferentOutsideSkill,
                token.start..after + 2,
            )),
            _ => Ok(Atom::Prop(name.to_owned())),
        }
    }

    // ---------------------------------------------------------------- referents

    /// Parses `open referent ("," referent)* close` where `bytes[open]` is the opening
    /// delimiter, checks the arity, and returns the arguments and the offset after `close`.
    fn arguments(
        &mut self,
        open: usize,
        close: u8,
        name: &'static str,
        arity: usize,
        name_start: usize,
    ) -> Result<(Vec<Referent>, usize), ParseError> {
        self.enter(open)?;
        let mut args = Vec::with_capacity(arity);
        self.pos = open + 1;
        loop {
            self.pos = self.skip_ws(self.pos);
            args.push(self.referent()?);
            self.pos = self.skip_ws(self.pos);
            match self.bytes.get(self.pos) {
                Some(b',') => self.pos += 1,
                Some(&b) if b == close => {
                    self.pos += 1;
                    break;
                }
                _ => {
                    let (found, span) = self.found_at(self.pos);
                    let (close, open_char) = if close == b']' {
                        (']', '[')
                    } else {
                        (')', '(')
                    };
                    return Err(ParseError::new(
                        ParseErrorKind::Unclosed {
                            close,
                            open: open_char,
                            open_at: open,
                            found,
                        },
                        span,
                    ));
                }
            }
        }
        self.leave();
        if args.len() != arity {
            return Err(ParseError::new(
                ParseErrorKind::WrongArity {
                    name,
                    expected: arity,
                    found: args.len(),
                },
                name_start..self.pos,
            ));
        }
        Ok((args, self.pos))
    }

    /// Parses a referent descriptor at `self.pos` (no leading whitespace) and leaves
    /// `self.pos` right after it.
    fn referent(&mut self) -> Result<Referent, ParseError> {
        let start = self.pos;
        let end = self.word_end(start);
        if end == start {
            return Err(self.error_at(start, "a referent name"));
        }
        let name = self.src[start..end].to_owned();
        self.pos = end;
        let mut constraints = Vec::new();
        loop {
            let at = self.skip_ws(self.pos);
            if self.src[at..].starts_with("::") {
                let comp_start = self.skip_ws(at + 2);
                let comp_end = self.word_end(comp_start);
                if comp_end == comp_start {
                    return Err(self.error_at(comp_start, "a comparator name after `::`"));
                }
                let comp_name = &self.src[comp_start..comp_end];
                let Some(comparator) = Comparator::from_name(comp_name) else {
                    return Err(ParseError::new(
                        ParseErrorKind::UnknownComparator {
                            name: comp_name.to_owned(),
                        },
                        comp_start..comp_end,
                    ));
                };
                let open = self.skip_ws(comp_end);
                if self.bytes.get(open) != Some(&b'(') {
                    return Err(self.error_at(open, "`(` after the comparator name"));
                }
                let (args, after) = self.arguments(
                    open,
                    b')',
                    comparator.name(),
                    comparator.arity(),
                    comp_start,
                )?;
                self.pos = after;
                constraints.push(Constraint { comparator, args });
            } else if at > self.pos && at < self.bytes.len() && is_name_byte(self.bytes[at]) {
                if constraints.is_empty() {
                    return Err(self.space_in_name(start));
                }
                return Err(self.error_at(at, "`::` or the end of the referent"));
            } else {
                return Ok(Referent { name, constraints });
            }
        }
    }

    /// The error for `coffee shop`: words separated by whitespace where one name belongs.
    fn space_in_name(&self, start: usize) -> ParseError {
        let mut words = Vec::new();
        let mut at = start;
        let mut end = start;
        loop {
            let word_end = self.word_end(at);
            if word_end == at {
                break;
            }
            words.push(&self.src[at..word_end]);
            end = word_end;
            at = self.skip_ws(word_end);
        }
        ParseError::new(
            ParseErrorKind::SpaceInName {
                suggestion: words.join("_"),
            },
            start..end,
        )
    }
}

/// The parser's binding of a binary token: its level (higher binds tighter) and whether
/// it is right-associative. The levels are [`BinaryOp::precedence`]'s, spread out so that
/// `xor` sits between `|` and `&` as in Spot.
fn binding(tok: Tok) -> Option<(u8, bool)> {
    match tok {
        Tok::Binary(op) => {
            let level = op.precedence();
            Some((2 * level, op.is_right_associative()))
        }
        Tok::Xor => Some((2 * BinaryOp::Or.precedence() + 1, false)),
        _ => None,
    }
}

/// Undoes the `\"` and `\\` escapes of a quoted proposition.
fn unescape(quoted: &str) -> String {
    if !quoted.contains('\\') {
        return quoted.to_owned();
    }
    let mut out = String::with_capacity(quoted.len());
    let mut chars = quoted.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            if let Some(escaped) = chars.next() {
                out.push(escaped);
            }
        } else {
            out.push(c);
        }
    }
    out
}
