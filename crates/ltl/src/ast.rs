//! The abstract syntax of LTL formulas and of CRD-LTL atoms.
//!
//! `Formula<A>` is generic over the atom type so that other crates can plug in their own
//! atoms; [`Atom`] is the concrete atom of CRD-LTL. Binary operators are kept
//! binary (not flattened) so that the parser, the printer and `parse(print(f)) == f` agree
//! exactly; algorithms that want n-ary conjunctions flatten on their side.

/// A unary LTL operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum UnaryOp {
    /// `!` negation.
    Not,
    /// `X` next.
    Next,
    /// `F` eventually (finally).
    Finally,
    /// `G` always (globally).
    Globally,
}

/// A binary LTL operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BinaryOp {
    /// `&` conjunction.
    And,
    /// `|` disjunction.
    Or,
    /// `->` implication.
    Implies,
    /// `<->` equivalence.
    Equiv,
    /// `U` strong until.
    Until,
    /// `R` weak release.
    Release,
    /// `W` weak until.
    WeakUntil,
    /// `M` strong release.
    StrongRelease,
}

/// An LTL formula over atoms of type `A`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Formula<A> {
    /// `true` or `false`.
    Bool(bool),
    /// An atomic proposition.
    Atom(A),
    /// A unary operator applied to a subformula.
    Unary(UnaryOp, Box<Formula<A>>),
    /// A binary operator applied to two subformulas.
    Binary(BinaryOp, Box<Formula<A>>, Box<Formula<A>>),
}

/// A robot skill of CRD-LTL (seed Listing 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Skill {
    /// `near[r]`: the robot base is within θ of referent `r`.
    Near,
    /// `pick[r]`: the robot picks up `r` (requires `near[r]`).
    Pick,
    /// `release[r, s]`: the robot releases held `r` at `s` (requires `near[s]`).
    Release,
}

/// One of the eight spatial comparators of seed Listing 5 (`docs/grounding.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Comparator {
    /// `isbetween(r2, r3)`.
    IsBetween,
    /// `isabove(r2)`.
    IsAbove,
    /// `isbelow(r2)`.
    IsBelow,
    /// `isleftof(r2)`.
    IsLeftOf,
    /// `isrightof(r2)`.
    IsRightOf,
    /// `isnextto(r2)`.
    IsNextTo,
    /// `isinfrontof(r2)`.
    IsInFrontOf,
    /// `isbehind(r2)`.
    IsBehind,
}

/// A composable referent descriptor: a noun phrase plus spatial constraints that must all
/// hold (`kettle::isleftof(green_seat)`, `x::c1(a)::c2(b)`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Referent {
    /// The snake_case noun phrase (`green_plush_toy`).
    pub name: String,
    /// The comparators chained after `::`, in source order.
    pub constraints: Vec<Constraint>,
}

/// One `::comparator(args)` link of a referent descriptor.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Constraint {
    /// Which comparator.
    pub comparator: Comparator,
    /// Its referent arguments (two for `isbetween`, one otherwise).
    pub args: Vec<Referent>,
}

/// A skill predicate with its referent arguments (`release[brown_bag, sink]`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SkillAtom {
    /// Which skill.
    pub skill: Skill,
    /// One argument for `near` and `pick`, two for `release`.
    pub args: Vec<Referent>,
}

/// The atom of CRD-LTL: a plain proposition or a skill predicate.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Atom {
    /// A plain proposition (`coffee_shop`), as in stage-1 formulas.
    Prop(String),
    /// A skill predicate (`near[chair::isbetween(sofa, bag)]`).
    Skill(SkillAtom),
}

impl UnaryOp {
    /// Every unary operator.
    pub const ALL: [UnaryOp; 4] = [
        UnaryOp::Not,
        UnaryOp::Next,
        UnaryOp::Finally,
        UnaryOp::Globally,
    ];

    /// The canonical symbol (`!`, `X`, `F`, `G`).
    pub fn symbol(self) -> &'static str {
        match self {
            UnaryOp::Not => "!",
            UnaryOp::Next => "X",
            UnaryOp::Finally => "F",
            UnaryOp::Globally => "G",
        }
    }

    /// The operator's name in words (`not`, `next`, `eventually`, `always`).
    pub fn word(self) -> &'static str {
        match self {
            UnaryOp::Not => "not",
            UnaryOp::Next => "next",
            UnaryOp::Finally => "eventually",
            UnaryOp::Globally => "always",
        }
    }
}

impl BinaryOp {
    /// Every binary operator.
    pub const ALL: [BinaryOp; 8] = [
        BinaryOp::And,
        BinaryOp::Or,
        BinaryOp::Implies,
        BinaryOp::Equiv,
        BinaryOp::Until,
        BinaryOp::Release,
        BinaryOp::WeakUntil,
        BinaryOp::StrongRelease,
    ];

    /// The canonical symbol (`&`, `|`, `->`, `<->`, `U`, `R`, `W`, `M`).
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::And => "&",
            BinaryOp::Or => "|",
            BinaryOp::Implies => "->",
            BinaryOp::Equiv => "<->",
            BinaryOp::Until => "U",
            BinaryOp::Release => "R",
            BinaryOp::WeakUntil => "W",
            BinaryOp::StrongRelease => "M",
        }
    }

    /// The operator's name in words (`and`, `until`, `weak until`, ...).
    pub fn word(self) -> &'static str {
        match self {
            BinaryOp::And => "and",
            BinaryOp::Or => "or",
            BinaryOp::Implies => "implies",
            BinaryOp::Equiv => "if and only if",
            BinaryOp::Until => "until",
            BinaryOp::Release => "release",
            BinaryOp::WeakUntil => "weak until",
            BinaryOp::StrongRelease => "strong release",
        }
    }

    /// Binding strength as in Spot: 1 `->` `<->` (right-associative), 2 `|`, 3 `&`
    /// (left-associative), 4 `U` `R` `W` `M` (right-associative). Unary operators bind
    /// tighter than all of these (level 5).
    pub fn precedence(self) -> u8 {
        match self {
            BinaryOp::Implies | BinaryOp::Equiv => 1,
            BinaryOp::Or => 2,
            BinaryOp::And => 3,
            BinaryOp::Until | BinaryOp::Release | BinaryOp::WeakUntil | BinaryOp::StrongRelease => {
                4
            }
        }
    }

    /// Whether `a op b op c` groups as `a op (b op c)` (true for `->`, `<->`, `U`, `R`,
    /// `W`, `M`) rather than `(a op b) op c` (`&`, `|`).
    pub fn is_right_associative(self) -> bool {
        !matches!(self, BinaryOp::And | BinaryOp::Or)
    }

    /// Whether this is one of the temporal operators `U R W M`.
    pub fn is_temporal(self) -> bool {
        self.precedence() == 4
    }
}

impl Skill {
    /// Every skill.
    pub const ALL: [Skill; 3] = [Skill::Near, Skill::Pick, Skill::Release];

    /// The name as written in formulas (`near`, `pick`, `release`).
    pub fn name(self) -> &'static str {
        match self {
            Skill::Near => "near",
            Skill::Pick => "pick",
            Skill::Release => "release",
        }
    }

    /// How many referent arguments the skill takes (2 for `release`, 1 otherwise).
    pub fn arity(self) -> usize {
        match self {
            Skill::Release => 2,
            Skill::Near | Skill::Pick => 1,
        }
    }

    /// The skill with this exact (lower-case) name.
    pub fn from_name(name: &str) -> Option<Skill> {
        Skill::ALL.into_iter().find(|skill| skill.name() == name)
    }
}

impl Comparator {
    /// All eight comparators, in the order of seed Listing 5.
    pub const ALL: [Comparator; 8] = [
        Comparator::IsBetween,
        Comparator::IsAbove,
        Comparator::IsBelow,
        Comparator::IsLeftOf,
        Comparator::IsRightOf,
        Comparator::IsNextTo,
        Comparator::IsInFrontOf,
        Comparator::IsBehind,
    ];

    /// The name as written in referent descriptors (`isbetween`, `isleftof`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Comparator::IsBetween => "isbetween",
            Comparator::IsAbove => "isabove",
            Comparator::IsBelow => "isbelow",
            Comparator::IsLeftOf => "isleftof",
            Comparator::IsRightOf => "isrightof",
            Comparator::IsNextTo => "isnextto",
            Comparator::IsInFrontOf => "isinfrontof",
            Comparator::IsBehind => "isbehind",
        }
    }

    /// How many referent arguments it takes (2 for `isbetween`, 1 otherwise).
    pub fn arity(self) -> usize {
        match self {
            Comparator::IsBetween => 2,
            _ => 1,
        }
    }

    /// The comparator with this exact (lower-case) name.
    pub fn from_name(name: &str) -> Option<Comparator> {
        Comparator::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The relation in words, as in `the [mug] above the [table]` (`between`, `above`,
    /// `below`, `left of`, `right of`, `next to`, `in front of`, `behind`).
    pub fn words(self) -> &'static str {
        match self {
            Comparator::IsBetween => "between",
            Comparator::IsAbove => "above",
            Comparator::IsBelow => "below",
            Comparator::IsLeftOf => "left of",
            Comparator::IsRightOf => "right of",
            Comparator::IsNextTo => "next to",
            Comparator::IsInFrontOf => "in front of",
            Comparator::IsBehind => "behind",
        }
    }
}

impl Referent {
    /// A referent without constraints (`sink`).
    pub fn named(name: impl Into<String>) -> Self {
        Referent {
            name: name.into(),
            constraints: Vec::new(),
        }
    }

    /// This referent with one more `::comparator(args)` link.
    pub fn with(mut self, comparator: Comparator, args: Vec<Referent>) -> Self {
        self.constraints.push(Constraint { comparator, args });
        self
    }
}

impl SkillAtom {
    /// `near[r]`.
    pub fn near(r: Referent) -> Self {
        SkillAtom {
            skill: Skill::Near,
            args: vec![r],
        }
    }

    /// `pick[r]`.
    pub fn pick(r: Referent) -> Self {
        SkillAtom {
            skill: Skill::Pick,
            args: vec![r],
        }
    }

    /// `release[r, s]`: release held `r` at `s`.
    pub fn release(r: Referent, s: Referent) -> Self {
        SkillAtom {
            skill: Skill::Release,
            args: vec![r, s],
        }
    }
}

impl Atom {
    /// A plain proposition.
    pub fn prop(name: impl Into<String>) -> Self {
        Atom::Prop(name.into())
    }
}

impl<A> Formula<A> {
    /// An atomic formula.
    pub fn atom(a: A) -> Self {
        Formula::Atom(a)
    }

    /// `op f`.
    pub fn unary(op: UnaryOp, f: Formula<A>) -> Self {
        Formula::Unary(op, Box::new(f))
    }

    /// `l op r`.
    pub fn binary(op: BinaryOp, l: Formula<A>, r: Formula<A>) -> Self {
        Formula::Binary(op, Box::new(l), Box::new(r))
    }

    /// `!f`.
    #[allow(
        clippy::should_implement_trait,
        reason = "a constructor beside and/or/until, not ops::Not"
    )]
    pub fn not(f: Formula<A>) -> Self {
        Formula::unary(UnaryOp::Not, f)
    }

    /// `X f`.
    pub fn next(f: Formula<A>) -> Self {
        Formula::unary(UnaryOp::Next, f)
    }

    /// `F f`.
    pub fn finally(f: Formula<A>) -> Self {
        Formula::unary(UnaryOp::Finally, f)
    }

    /// `G f`.
    pub fn globally(f: Formula<A>) -> Self {
        Formula::unary(UnaryOp::Globally, f)
    }

    /// `l & r`.
    pub fn and(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::And, l, r)
    }

    /// `l | r`.
    pub fn or(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::Or, l, r)
    }

    /// `l -> r`.
    pub fn implies(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::Implies, l, r)
    }

    /// `l <-> r`.
    pub fn equiv(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::Equiv, l, r)
    }

    /// `l U r`.
    pub fn until(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::Until, l, r)
    }

    /// `l R r`.
    pub fn release(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::Release, l, r)
    }

    /// `l W r`.
    pub fn weak_until(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::WeakUntil, l, r)
    }

    /// `l M r`.
    pub fn strong_release(l: Formula<A>, r: Formula<A>) -> Self {
        Formula::binary(BinaryOp::StrongRelease, l, r)
    }

    /// The conjunction of `fs` (`true` when empty), grouped to the left like the parser does.
    pub fn and_all(fs: impl IntoIterator<Item = Formula<A>>) -> Self {
        fs.into_iter()
            .reduce(Formula::and)
            .unwrap_or(Formula::Bool(true))
    }

    /// The disjunction of `fs` (`false` when empty), grouped to the left.
    pub fn or_all(fs: impl IntoIterator<Item = Formula<A>>) -> Self {
        fs.into_iter()
            .reduce(Formula::or)
            .unwrap_or(Formula::Bool(false))
    }

    /// Number of nodes (operators, atoms and constants).
    pub fn size(&self) -> usize {
        match self {
            Formula::Bool(_) | Formula::Atom(_) => 1,
            Formula::Unary(_, f) => 1 + f.size(),
            Formula::Binary(_, l, r) => 1 + l.size() + r.size(),
        }
    }

    /// Height of the syntax tree (1 for an atom or constant).
    pub fn depth(&self) -> usize {
        match self {
            Formula::Bool(_) | Formula::Atom(_) => 1,
            Formula::Unary(_, f) => 1 + f.depth(),
            Formula::Binary(_, l, r) => 1 + l.depth().max(r.depth()),
        }
    }

    /// The same formula with every atom replaced by `f(atom)`.
    pub fn map_atoms<B>(&self, f: &mut impl FnMut(&A) -> B) -> Formula<B> {
        match self {
            Formula::Bool(b) => Formula::Bool(*b),
            Formula::Atom(a) => Formula::Atom(f(a)),
            Formula::Unary(op, g) => Formula::unary(*op, g.map_atoms(f)),
            Formula::Binary(op, l, r) => Formula::binary(*op, l.map_atoms(f), r.map_atoms(f)),
        }
    }

    /// Whether this is an atom or a negated atom.
    pub fn is_literal(&self) -> bool {
        match self {
            Formula::Atom(_) => true,
            Formula::Unary(UnaryOp::Not, f) => matches!(**f, Formula::Atom(_)),
            _ => false,
        }
    }

    /// Whether the formula has no temporal operator (X F G U R W M): a Boolean formula
    /// over atoms, such as an automaton transition guard.
    pub fn is_propositional(&self) -> bool {
        match self {
            Formula::Bool(_) | Formula::Atom(_) => true,
            Formula::Unary(UnaryOp::Not, f) => f.is_propositional(),
            Formula::Unary(..) => false,
            Formula::Binary(op, l, r) => {
                !op.is_temporal() && l.is_propositional() && r.is_propositional()
            }
        }
    }
}
