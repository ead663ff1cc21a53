//! The canonical printer: one text form per formula, with `parse(print(f)) == f`.
//!
//! # The canonical form
//! - Binary operators are surrounded by one space: `a & b`, `a U b`, `a -> b`.
//! - `!` is written against its operand (`!near[x]`, `!(a | b)`); `X`, `F`, `G` are
//!   followed by one space (`F near[x]`, `G !a`, `F G a`) or directly by `(` when the
//!   operand is a binary formula (`F(a & F b)`).
//! - Parentheses are the minimal ones under Spot's precedence (see [`crate::parse()`]),
//!   plus one readability rule: a right-associative operator's right operand at the same
//!   level is parenthesised unless it is the same operator (`a U b U c`, but
//!   `a U (b R c)` and `a -> (b <-> c)`).
//! - Atoms: `near[chair::isbetween(sofa, bag)]`, `release[brown_bag, sink]` (", "
//!   between arguments). A proposition is written bare when the parser would read it
//!   back as the same proposition (`coffee_shop`, `X0`), and double-quoted otherwise
//!   (`"GFa"`, `"true"`, `"U"`, `"xor"`), with `"` and `\` escaped.
//!
//! Referent names are printed as stored; only names made of `[A-Za-z0-9_]` round-trip.

use std::fmt::{self, Display, Write};

use crate::ast::{Atom, Formula, Referent, SkillAtom, UnaryOp};

impl<A: Display> Display for Formula<A> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_formula(self, f)
    }
}

fn level<A>(f: &Formula<A>) -> u8 {
    match f {
        Formula::Binary(op, ..) => op.precedence(),
        _ => 5,
    }
}

fn write_formula<A: Display>(formula: &Formula<A>, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    match formula {
        Formula::Bool(true) => f.write_str("true"),
        Formula::Bool(false) => f.write_str("false"),
        Formula::Atom(a) => a.fmt(f),
        Formula::Unary(op, operand) => {
            f.write_str(op.symbol())?;
            if matches!(**operand, Formula::Binary(..)) {
                f.write_char('(')?;
                write_formula(operand, f)?;
                f.write_char(')')
            } else {
                if *op != UnaryOp::Not {
                    f.write_char(' ')?;
                }
                write_formula(operand, f)
            }
        }
        Formula::Binary(op, l, r) => {
            let own = op.precedence();
            let left_parens = level(l) < own || (level(l) == own && op.is_right_associative());
            let right_parens = level(r) < own
                || (level(r) == own
                    && (!op.is_right_associative()
                        || !matches!(**r, Formula::Binary(rop, ..) if rop == *op)));
            write_operand(l, left_parens, f)?;
            write!(f, " {} ", op.symbol())?;
            write_operand(r, right_parens, f)
        }
    }
}

fn write_operand<A: Display>(
    g: &Formula<A>,
    parens: bool,
    f: &mut fmt::Formatter<'_>,
) -> fmt::Result {
    if parens {
        f.write_char('(')?;
        write_formula(g, f)?;
        f.write_char(')')
    } else {
        write_formula(g, f)
    }
}

impl Display for Referent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)?;
        for constraint in &self.constraints {
            write!(f, "::{}(", constraint.comparator.name())?;
            write_list(&constraint.args, f)?;
            f.write_char(')')?;
        }
        Ok(())
    }
}

fn write_list(args: &[Referent], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    for (i, arg) in args.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        arg.fmt(f)?;
    }
    Ok(())
}

impl Display for SkillAtom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}[", self.skill.name())?;
        write_list(&self.args, f)?;
        f.write_char(']')
    }
}

impl Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Atom::Skill(skill) => skill.fmt(f),
            Atom::Prop(name) if is_bare_proposition(name) => f.write_str(name),
            Atom::Prop(name) => {
                f.write_char('"')?;
                for c in name.chars() {
                    if c == '"' || c == '\\' {
                        f.write_char('\\')?;
                    }
                    f.write_char(c)?;
                }
                f.write_char('"')
            }
        }
    }
}

impl Display for crate::ast::Skill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Display for crate::ast::Comparator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Display for crate::ast::UnaryOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

impl Display for crate::ast::BinaryOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// Whether the parser reads `name` written bare back as the proposition `name`.
pub fn is_bare_proposition(name: &str) -> bool {
    let bytes = name.as_bytes();
    let Some(&first) = bytes.first() else {
        return false;
    };
    if !(first.is_ascii_alphabetic() || first == b'_')
        || !bytes
            .iter()
            .all(|&b| b.is_ascii_alphanumeric() || b == b'_')
    {
        return false;
    }
    if matches!(first, b'F' | b'G' | b'X') && (bytes.len() == 1 || !bytes[1].is_ascii_digit()) {
        return false;
    }
    !(matches!(name, "U" | "R" | "V" | "W" | "M" | "xor")
        || name.eq_ignore_ascii_case("true")
        || name.eq_ignore_ascii_case("false"))
}
