//! [`Program`] → CRD-LTL formula, in the seed's style (Listing 2):
//!
//! - a sequence of steps is nested eventualities, `F(a & F(b & F c))`;
//! - a delivery is `near[x]`, `pick[x]`, `near[y]`, `release[x, y]` in sequence (the
//!   released object is named without its constraints, the destination in full);
//! - avoidance scoped to the way into a step `s` is `!near[z] U (s & ...)`; when the task
//!   is that one step (the robot stays there) it holds to the end: `F s & G !near[z]`;
//! - alternatives are `|`, unordered groups are a conjunction of their sequences (or,
//!   when something must follow them, a disjunction over their orders);
//! - constraints are conjoined after the tasks: `G !near[z]`, `G(near[t] -> G !near[z])`,
//!   `!near[z] U near[t]`, and visit counts with `L1 = F a`, `Ln = F(a & F(!a & L(n-1)))`
//!   (at least n), `!L(n+1)` (at most n), both (exactly n).

use super::model::{Conjunct, Constraint, Dest, EntityId, Item, Program, Step, StepKind};
use crate::TranslateError;
use limp_ltl::{
    Atom, BinaryOp, Constraint as CrdConstraint, Formula, Referent, Skill, SkillAtom, UnaryOp,
};

type Result<T> = std::result::Result<T, TranslateError>;

/// The largest number of groups whose orders are enumerated when something follows an
/// unordered group (4! = 24 orders).
const MAX_PERMUTED: usize = 4;

/// The formula, its referents (first-mention order) and the task as English subgoals.
pub struct Built {
    /// The CRD-LTL formula.
    pub formula: Formula<Atom>,
    /// Referents in first-mention order.
    pub referents: Vec<Referent>,
    /// English subgoals.
    pub subgoals: Vec<String>,
}

/// Builds the formula of a program.
pub fn build(prog: &Program, input: &str) -> Result<Built> {
    let b = Builder { prog, input };
    let mut tasks = Vec::new();
    let mut constraints = Vec::new();
    let mut subgoals = Vec::new();
    let counted: Vec<EntityId> = prog
        .conjuncts
        .iter()
        .filter_map(|c| match c {
            Conjunct::Constraint(Constraint::AtLeast(e, _) | Constraint::Exactly(e, _)) => Some(*e),
            _ => None,
        })
        .collect();
    for conjunct in &prog.conjuncts {
        match conjunct {
            Conjunct::Task(items) => {
                let items = dedupe(items);
                // A lone visit already implied by a visit count adds nothing.
                if let [
                    Item::Step(Step {
                        kind: StepKind::Visit { target, except },
                        avoid,
                    }),
                ] = items.as_slice()
                    && except.is_empty()
                    && avoid.is_empty()
                    && counted.contains(target)
                {
                    continue;
                }
                b.english_items(&items, &mut subgoals)?;
                if let Some(f) = b.items(&items, None)? {
                    tasks.push(whole_task_avoidance(f));
                }
            }
            Conjunct::Constraint(c) => {
                subgoals.push(b.english_constraint(c)?);
                constraints.push(b.constraint(c)?);
            }
        }
    }
    let mut all = Vec::new();
    for f in tasks.into_iter().chain(constraints) {
        if !all.contains(&f) {
            all.push(f);
        }
    }
    let mut iter = all.into_iter();
    let Some(first) = iter.next() else {
        return Err(TranslateError::Empty);
    };
    let formula = iter.fold(first, and);
    let mut referents = Vec::new();
    collect_referents(&formula, &mut referents);
    subgoals.dedup();
    Ok(Built {
        formula,
        referents,
        subgoals,
    })
}

/// A task that is one visit with a scoped avoidance, `!y U x` (or several such visits in
/// any order): the robot stays at x afterwards, so "go to x without going near y" holds
/// to the end and is `F x & G !y`. (Inside a longer sequence the scope stays `U`: the
/// task automaton takes `G` only at the top level.)
fn whole_task_avoidance(f: Formula<Atom>) -> Formula<Atom> {
    fn is_guard(g: &Formula<Atom>) -> bool {
        match g {
            Formula::Unary(UnaryOp::Not, a) => matches!(**a, Formula::Atom(_)),
            Formula::Binary(BinaryOp::And, a, b) => is_guard(a) && is_guard(b),
            _ => false,
        }
    }
    fn is_state(x: &Formula<Atom>) -> bool {
        match x {
            Formula::Atom(_) | Formula::Bool(_) => true,
            Formula::Unary(UnaryOp::Not, a) => is_state(a),
            Formula::Binary(BinaryOp::And | BinaryOp::Or, a, b) => is_state(a) && is_state(b),
            _ => false,
        }
    }
    match f {
        Formula::Binary(BinaryOp::Until, g, x) if is_guard(&g) && is_state(&x) => {
            and(unary(UnaryOp::Finally, *x), unary(UnaryOp::Globally, *g))
        }
        Formula::Binary(BinaryOp::And, a, b) => {
            and(whole_task_avoidance(*a), whole_task_avoidance(*b))
        }
        other => other,
    }
}

struct Builder<'a> {
    prog: &'a Program,
    input: &'a str,
}

impl Builder<'_> {
    fn referent(&self, e: EntityId) -> Result<Referent> {
        self.referent_at(e, 0)
    }

    fn referent_at(&self, e: EntityId, depth: usize) -> Result<Referent> {
        let entity = &self.prog.entities[e];
        if depth > 12 {
            return Err(TranslateError::NotUnderstood {
                span: entity.span.clone(),
                text: self
                    .input
                    .get(entity.span.clone())
                    .unwrap_or_default()
                    .to_owned(),
                reason: "this description refers to itself".into(),
            });
        }
        let mut constraints = Vec::new();
        for link in &entity.links {
            let mut args = Vec::new();
            for &a in &link.args {
                args.push(self.referent_at(a, depth + 1)?);
            }
            constraints.push(CrdConstraint {
                comparator: link.comparator,
                args,
            });
        }
        Ok(Referent {
            name: entity.name(),
            constraints,
        })
    }

    fn bare(&self, e: EntityId) -> Referent {
        Referent {
            name: self.prog.entities[e].name(),
            constraints: Vec::new(),
        }
    }

    fn dest(&self, dest: &Dest) -> Result<EntityId> {
        match dest {
            Dest::Entity(e) => Ok(*e),
            Dest::Speaker(span) => self
                .prog
                .speaker
                .ok_or_else(|| TranslateError::NotUnderstood {
                    span: span.clone(),
                    text: self.input.get(span.clone()).unwrap_or_default().to_owned(),
                    reason: "where are you? say where to bring it (`I am sitting on the couch`)"
                        .into(),
                }),
        }
    }

    fn near(&self, e: EntityId) -> Result<Formula<Atom>> {
        Ok(skill(Skill::Near, vec![self.referent(e)?]))
    }

    fn step_atom(&self, s: &Step) -> Result<Formula<Atom>> {
        Ok(match &s.kind {
            StepKind::Visit { target, except } => {
                let mut f = self.near(*target)?;
                for &x in except {
                    f = and(f, not(self.near(x)?));
                }
                f
            }
            StepKind::VisitSpeaker(span) => self.near(self.dest(&Dest::Speaker(span.clone()))?)?,
            StepKind::Pick(e) => skill(Skill::Pick, vec![self.referent(*e)?]),
            StepKind::Release { object, dest } => {
                let d = self.dest(dest)?;
                skill(Skill::Release, vec![self.bare(*object), self.referent(d)?])
            }
        })
    }

    /// The formula of doing `items` in order and then `cont`.
    fn items(&self, items: &[Item], cont: Option<Formula<Atom>>) -> Result<Option<Formula<Atom>>> {
        let Some((first, rest)) = items.split_first() else {
            return Ok(cont);
        };
        match first {
            Item::Step(s) => {
                let atom = self.step_atom(s)?;
                let body = match self.items(rest, cont)? {
                    Some(r) => and(atom, r),
                    None => atom,
                };
                if s.avoid.is_empty() {
                    return Ok(Some(unary(UnaryOp::Finally, body)));
                }
                let mut guard: Option<Formula<Atom>> = None;
                for &a in &s.avoid {
                    let n = not(self.near(a)?);
                    guard = Some(match guard {
                        Some(g) => and(g, n),
                        None => n,
                    });
                }
                let guard = guard.unwrap_or(Formula::Bool(true));
                Ok(Some(binary(BinaryOp::Until, guard, body)))
            }
            Item::Choice(alts) => {
                let tail = self.items(rest, cont)?;
                let mut out: Option<Formula<Atom>> = None;
                for alt in alts {
                    let f = self
                        .items(alt, tail.clone())?
                        .unwrap_or(Formula::Bool(true));
                    out = Some(match out {
                        Some(o) => binary(BinaryOp::Or, o, f),
                        None => f,
                    });
                }
                Ok(out.or(tail))
            }
            Item::Unordered(groups) => {
                let tail = self.items(rest, cont)?;
                if tail.is_none() {
                    let mut out: Option<Formula<Atom>> = None;
                    for g in groups {
                        if let Some(f) = self.items(g, None)? {
                            out = Some(match out {
                                Some(o) => and(o, f),
                                None => f,
                            });
                        }
                    }
                    return Ok(out);
                }
                if groups.len() > MAX_PERMUTED {
                    return Err(TranslateError::NotUnderstood {
                        span: 0..self.input.len(),
                        text: self.input.to_owned(),
                        reason: format!(
                            "more than {MAX_PERMUTED} things in any order followed by more steps"
                        ),
                    });
                }
                let mut out: Option<Formula<Atom>> = None;
                for order in permutations(groups.len()) {
                    let seq: Vec<Item> = order
                        .iter()
                        .flat_map(|&i| groups[i].iter().cloned())
                        .collect();
                    if let Some(f) = self.items(&seq, tail.clone())? {
                        out = Some(match out {
                            Some(o) => binary(BinaryOp::Or, o, f),
                            None => f,
                        });
                    }
                }
                Ok(out)
            }
        }
    }

    fn constraint(&self, c: &Constraint) -> Result<Formula<Atom>> {
        Ok(match *c {
            Constraint::Avoid(e) => unary(UnaryOp::Globally, not(self.near(e)?)),
            Constraint::AvoidAfter { trigger, avoid } => unary(
                UnaryOp::Globally,
                binary(
                    BinaryOp::Implies,
                    self.near(trigger)?,
                    unary(UnaryOp::Globally, not(self.near(avoid)?)),
                ),
            ),
            Constraint::NotUntil { avoid, until } => {
                binary(BinaryOp::Until, not(self.near(avoid)?), self.near(until)?)
            }
            Constraint::AtLeast(e, n) => at_least(self.near(e)?, n),
            Constraint::AtMost(e, n) => not(at_least(self.near(e)?, n + 1)),
            Constraint::Exactly(e, n) => {
                let a = self.near(e)?;
                and(at_least(a.clone(), n), not(at_least(a, n + 1)))
            }
        })
    }

    fn name(&self, e: EntityId) -> Result<String> {
        Ok(self.referent(e)?.to_string())
    }

    fn english_items(&self, items: &[Item], out: &mut Vec<String>) -> Result<()> {
        for item in items {
            match item {
                Item::Step(s) => {
                    let mut text = match &s.kind {
                        StepKind::Visit { target, except } => {
                            let mut t = format!("go near the [{}]", self.name(*target)?);
                            for &x in except {
                                t.push_str(&format!(" but not the [{}]", self.name(x)?));
                            }
                            t
                        }
                        StepKind::VisitSpeaker(span) => {
                            let d = self.dest(&Dest::Speaker(span.clone()))?;
                            format!("go near the [{}]", self.name(d)?)
                        }
                        StepKind::Pick(e) => format!("pick up the [{}]", self.name(*e)?),
                        StepKind::Release { object, dest } => {
                            let d = self.dest(dest)?;
                            format!(
                                "release the [{}] at the [{}]",
                                self.prog.entities[*object].name(),
                                self.name(d)?
                            )
                        }
                    };
                    if !s.avoid.is_empty() {
                        let names: Result<Vec<String>> =
                            s.avoid.iter().map(|&a| self.name(a)).collect();
                        text = format!(
                            "{text}, never near the [{}] on the way",
                            names?.join("], the [")
                        );
                    }
                    out.push(text);
                }
                Item::Choice(alts) => {
                    let mut parts = Vec::new();
                    for alt in alts {
                        let mut sub = Vec::new();
                        self.english_items(alt, &mut sub)?;
                        parts.push(sub.join(", then "));
                    }
                    out.push(format!("either {}", parts.join("; or ")));
                }
                Item::Unordered(groups) => {
                    let mut parts = Vec::new();
                    for g in groups {
                        let mut sub = Vec::new();
                        self.english_items(g, &mut sub)?;
                        parts.push(sub.join(", then "));
                    }
                    out.push(format!("in any order: {}", parts.join("; ")));
                }
            }
        }
        Ok(())
    }

    fn english_constraint(&self, c: &Constraint) -> Result<String> {
        Ok(match *c {
            Constraint::Avoid(e) => format!("never go near the [{}]", self.name(e)?),
            Constraint::AvoidAfter { trigger, avoid } => format!(
                "once near the [{}], never go near the [{}] again",
                self.name(trigger)?,
                self.name(avoid)?
            ),
            Constraint::NotUntil { avoid, until } => format!(
                "do not go near the [{}] before being near the [{}]",
                self.name(avoid)?,
                self.name(until)?
            ),
            Constraint::AtLeast(e, n) => {
                format!("go near the [{}] at least {n} times", self.name(e)?)
            }
            Constraint::AtMost(e, n) => {
                format!("go near the [{}] at most {n} times", self.name(e)?)
            }
            Constraint::Exactly(e, n) => {
                format!("go near the [{}] exactly {n} times", self.name(e)?)
            }
        })
    }
}

/// Drops a visit that repeats the visit just before it (`find X and go to it`).
fn dedupe(items: &[Item]) -> Vec<Item> {
    let mut out: Vec<Item> = Vec::with_capacity(items.len());
    for item in items {
        let item = match item {
            Item::Choice(alts) => Item::Choice(alts.iter().map(|a| dedupe(a)).collect()),
            Item::Unordered(gs) => Item::Unordered(gs.iter().map(|g| dedupe(g)).collect()),
            Item::Step(_) => item.clone(),
        };
        if let (Some(Item::Step(prev)), Item::Step(s)) = (out.last(), &item) {
            let same = matches!(
                (&prev.kind, &s.kind),
                (StepKind::Visit { .. }, StepKind::Visit { .. })
            ) && prev.kind == s.kind;
            if same && s.avoid.is_empty() {
                continue;
            }
        }
        out.push(item);
    }
    out
}

fn at_least(a: Formula<Atom>, n: u32) -> Formula<Atom> {
    let mut f = unary(UnaryOp::Finally, a.clone());
    for _ in 1..n.max(1) {
        f = unary(
            UnaryOp::Finally,
            and(a.clone(), unary(UnaryOp::Finally, and(not(a.clone()), f))),
        );
    }
    f
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for i in 0..=p.len() {
            let mut q = p.clone();
            q.insert(i, n - 1);
            out.push(q);
        }
    }
    out.sort();
    out
}

fn skill(skill: Skill, args: Vec<Referent>) -> Formula<Atom> {
    Formula::Atom(Atom::Skill(SkillAtom { skill, args }))
}

fn unary(op: UnaryOp, f: Formula<Atom>) -> Formula<Atom> {
    Formula::Unary(op, Box::new(f))
}

fn not(f: Formula<Atom>) -> Formula<Atom> {
    unary(UnaryOp::Not, f)
}

fn binary(op: BinaryOp, a: Formula<Atom>, b: Formula<Atom>) -> Formula<Atom> {
    Formula::Binary(op, Box::new(a), Box::new(b))
}

fn and(a: Formula<Atom>, b: Formula<Atom>) -> Formula<Atom> {
    binary(BinaryOp::And, a, b)
}

/// The top-level skill arguments of a formula, in first-occurrence order.
pub fn collect_referents(f: &Formula<Atom>, out: &mut Vec<Referent>) {
    match f {
        Formula::Bool(_) | Formula::Atom(Atom::Prop(_)) => {}
        Formula::Atom(Atom::Skill(s)) => {
            for r in &s.args {
                if !out.contains(r) {
                    out.push(r.clone());
                }
            }
        }
        Formula::Unary(_, a) => collect_referents(a, out),
        Formula::Binary(_, a, b) => {
            collect_referents(a, out);
            collect_referents(b, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_all_orders() {
        assert_eq!(permutations(3).len(), 6);
        assert_eq!(permutations(1), vec![vec![0]]);
    }
}
