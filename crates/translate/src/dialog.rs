//! The interactive referent and task-structure verification dialog of seed Listing 4.
//!
//! The dialog shows the sampled formula with letter aliases (`F(A & F(B & ...))`, one
//! line per alias), asks whether the extracted referents match the person's intention,
//! then shows the task structure (the subgoals along the task automaton's selected path:
//! each a logical expression over the aliases and its English reading) and asks again.
//! An "n" asks for a clarification and hands it to a [`Reviser`]: the LLM translator
//! reprompts with Listing 3, the offline translator re-translates the corrected
//! instruction. The dialog then starts over with the new formula.
//!
//! It reads whole lines from any [`BufRead`] and writes to any [`Write`], so it works over
//! a plain pipe (no TTY needed) and is tested with in-memory buffers. With
//! [`DialogOptions::yes`] it prints everything and accepts every question.
//!
//! With a [`ReferentLister`] (a scene to ground in: `limp plan --interactive`), each
//! referent is followed by a numbered table of the objects it grounds to (id, label,
//! position, planar distance from the robot's start). For a referent that matched several
//! objects the dialog asks which one: a number pins the referent to that object
//! ([`DialogOutcome::pins`]), `a` (or an empty line) keeps all, `r` rephrases (as an "n"
//! to the referents).
//!
//! Aliases are `limp_automaton::alias`'s: `A B C D E H I J K L N O P Q S T V Y Z`, then
//! `A2 B2 ...`, skipping the letters that are LTL operators so that `F A` never reads as
//! `FF`.

use std::collections::BTreeMap;
use std::io::{BufRead, Write};

use limp_automaton::{TaskAutomaton, alias, guard_formula_by};
use limp_ltl::{Atom, Formula, Referent};

pub use crate::llm::VerificationType;
use crate::llm::{LlmError, LlmTranslation, LlmTranslator};

const RULE: &str = "**************";
/// How many times a question is asked again after an answer that is not y/n or empty.
const MAX_REASKS: usize = 3;

/// Why the dialog stopped without a verified formula.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DialogError {
    /// The input ended before the question was answered.
    #[error(
        "the input ended before an answer to \"{question}\" (pass --yes to accept without asking)"
    )]
    InputEnded {
        /// The question.
        question: String,
    },
    /// No usable answer after several tries.
    #[error("no usable answer to \"{question}\" after {tries} tries (last: \"{last}\")")]
    NoAnswer {
        /// The question.
        question: String,
        /// How many lines were read.
        tries: usize,
        /// The last line.
        last: String,
    },
    /// Reading or writing the terminal failed.
    #[error("dialog I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The reviser could not produce a new formula.
    #[error("could not revise the formula: {0}")]
    Revise(String),
    /// The task structure could not be computed.
    #[error("could not compute the task structure: {0}")]
    TaskStructure(String),
    /// The person kept rejecting the formula.
    #[error("the formula was still rejected after {0} corrections")]
    TooManyRounds(usize),
}

/// Produces a new formula after the person rejected the current one.
pub trait Reviser {
    /// What to ask the person for after an "n" (`kind` says which verification failed).
    fn question(&self, kind: VerificationType) -> String;
    /// A new formula from the person's answer to [`Reviser::question`].
    fn revise(&mut self, kind: VerificationType, answer: &str) -> Result<Formula<Atom>, String>;
}

/// A [`Reviser`] from a question and a closure (for the offline translator: re-translate
/// the corrected instruction).
pub struct FnReviser<F> {
    question: String,
    revise: F,
}

impl<F: FnMut(VerificationType, &str) -> Result<Formula<Atom>, String>> FnReviser<F> {
    /// Asks `question` after an "n" and calls `revise` with the answer.
    pub fn new(question: impl Into<String>, revise: F) -> Self {
        Self {
            question: question.into(),
            revise,
        }
    }
}

impl<F: FnMut(VerificationType, &str) -> Result<Formula<Atom>, String>> Reviser for FnReviser<F> {
    fn question(&self, _kind: VerificationType) -> String {
        self.question.clone()
    }

    fn revise(&mut self, kind: VerificationType, answer: &str) -> Result<Formula<Atom>, String> {
        (self.revise)(kind, answer)
    }
}

/// The LLM [`Reviser`]: Listing 3 with the verification type and the clarification.
pub struct LlmReviser<'a> {
    translator: &'a LlmTranslator,
    /// The latest translation (with every correction so far).
    pub current: LlmTranslation,
}

impl<'a> LlmReviser<'a> {
    /// Starts from `translation`, as produced by `translator`.
    pub fn new(translator: &'a LlmTranslator, translation: LlmTranslation) -> Self {
        Self {
            translator,
            current: translation,
        }
    }
}

impl Reviser for LlmReviser<'_> {
    fn question(&self, kind: VerificationType) -> String {
        match kind {
            VerificationType::Referent => {
                "What is wrong with these objects? Please clarify:".to_owned()
            }
            _ => "What is wrong with these subgoals? Please clarify:".to_owned(),
        }
    }

    fn revise(&mut self, kind: VerificationType, answer: &str) -> Result<Formula<Atom>, String> {
        let revised = self
            .translator
            .revise(&self.current, kind, answer)
            .map_err(|e: LlmError| e.to_string())?;
        let formula = revised.formula.clone();
        self.current = revised;
        Ok(formula)
    }
}

/// Dialog settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DialogOptions {
    /// Accept every question without reading input (`--yes`).
    pub yes: bool,
    /// How many corrections before giving up.
    pub max_rounds: usize,
}

impl Default for DialogOptions {
    fn default() -> Self {
        Self {
            yes: false,
            max_rounds: 5,
        }
    }
}

/// The verified result.
#[derive(Debug, Clone, PartialEq)]
pub struct DialogOutcome {
    /// The formula the person accepted.
    pub formula: Formula<Atom>,
    /// The corrections made on the way, in order.
    pub corrections: Vec<(VerificationType, String)>,
    /// The referents the person pinned to one object (canonical descriptor → object id),
    /// from the accepted formula's round.
    pub pins: BTreeMap<String, String>,
}

/// One object of the scene that a referent grounds to, as the dialog lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchedObject {
    /// The object's id (what a pin names).
    pub id: String,
    /// Its label.
    pub label: String,
    /// Its centre's x, map frame, metres.
    pub x: f64,
    /// Its centre's y, map frame, metres.
    pub y: f64,
    /// Planar distance from the robot's start, metres.
    pub distance: f64,
}

/// The objects a referent grounds to in the scene, in the scene's order; `Err` says why it
/// cannot be grounded. The dialog's crate knows no scene: the caller grounds.
pub type ReferentLister<'a> = dyn Fn(&Referent) -> Result<Vec<MatchedObject>, String> + 'a;

/// The letter aliases of a formula's atoms, in order of first occurrence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Aliases {
    entries: Vec<(String, Atom)>,
}

impl Aliases {
    /// Aliases for the distinct atoms of `formula`.
    pub fn of(formula: &Formula<Atom>) -> Self {
        let entries = formula
            .atoms()
            .into_iter()
            .enumerate()
            .map(|(i, a)| (alias(i), a.clone()))
            .collect();
        Self { entries }
    }

    /// (alias, atom) pairs in order.
    pub fn entries(&self) -> &[(String, Atom)] {
        &self.entries
    }

    /// `formula` with every known atom replaced by its alias.
    pub fn apply(&self, formula: &Formula<Atom>) -> Formula<String> {
        map_atoms(formula, &|a: &Atom| {
            self.entries
                .iter()
                .find(|(_, b)| b == a)
                .map_or_else(|| a.to_string(), |(name, _)| name.clone())
        })
    }
}

fn map_atoms<A, B>(f: &Formula<A>, g: &impl Fn(&A) -> B) -> Formula<B> {
    match f {
        Formula::Bool(b) => Formula::Bool(*b),
        Formula::Atom(a) => Formula::Atom(g(a)),
        Formula::Unary(op, x) => Formula::Unary(*op, Box::new(map_atoms(x, g))),
        Formula::Binary(op, x, y) => {
            Formula::Binary(*op, Box::new(map_atoms(x, g)), Box::new(map_atoms(y, g)))
        }
    }
}

/// The task structure of a formula: the transition guards along the task automaton's
/// selected path, or why there is none.
pub type TaskStructure<'a> = dyn Fn(&Formula<Atom>) -> Result<Vec<Formula<Atom>>, String> + 'a;

/// The task structure shown in the dialog: the guards along the first of the task
/// automaton's accepting paths ([`TaskAutomaton::accepting_paths`]), the cheapest.
///
/// A transition costs the square of the number of positive literals of its smallest
/// cube (at least 1), so a path that achieves one thing per subgoal (`A & !B`, then
/// `B & !C`, ...) is preferred to one letter that makes everything true at once; among
/// equally cheap paths the first found wins (deterministic). Transitions into the
/// "violated" sink and self-loops are never taken. An initial state that already accepts
/// gives no subgoals.
pub fn task_structure(formula: &Formula<Atom>) -> Result<Vec<Formula<Atom>>, String> {
    let task = TaskAutomaton::new(formula).map_err(|e| e.to_string())?;
    let states = if task.is_accepting(task.initial()) {
        vec![task.initial()]
    } else {
        task.accepting_paths()
            .next()
            .ok_or_else(|| {
                format!(
                    "the task automaton of `{formula}` accepts no trace: the task is impossible"
                )
            })?
            .states
    };
    // Literals print positive first, then in the formula's first-occurrence order.
    let mentioned = formula.atoms();
    let rank: Vec<usize> = task
        .atoms()
        .iter()
        .map(|a| mentioned.iter().position(|m| *m == a).unwrap_or(usize::MAX))
        .collect();
    let order = |i: usize, positive: bool| (!positive, rank.get(i).copied().unwrap_or(usize::MAX));
    Ok(states
        .windows(2)
        .map(|w| guard_formula_by(&task.guard(w[0], w[1]), task.atoms(), order))
        .collect())
}

/// Runs the dialog until the person accepts a formula.
///
/// `subgoals` gives the transition guards along the task automaton's selected path for
/// a formula (its task structure); `objects`, when there is a scene, the objects each
/// referent grounds to (listed, and chosen from); `reviser` turns a rejection into a new
/// formula.
#[allow(
    clippy::too_many_arguments,
    reason = "the dialog's inputs, each distinct"
)]
pub fn verify(
    input: &mut impl BufRead,
    output: &mut impl Write,
    instruction: &str,
    formula: Formula<Atom>,
    subgoals: &TaskStructure<'_>,
    objects: Option<&ReferentLister<'_>>,
    reviser: &mut dyn Reviser,
    options: DialogOptions,
) -> Result<DialogOutcome, DialogError> {
    let mut formula = formula;
    let mut corrections = Vec::new();
    loop {
        let aliases = Aliases::of(&formula);
        show_formula(output, instruction, &formula, &aliases)?;
        let referents = match objects {
            None => ask(input, output, options, &referent_block(&formula))?.then(BTreeMap::new),
            Some(lister) => choose_objects(input, output, options, &formula, lister)?,
        };
        let rejected = if let Some(pins) = referents {
            let guards = subgoals(&formula).map_err(DialogError::TaskStructure)?;
            if ask(input, output, options, &task_block(&guards, &aliases))? {
                Ok(pins)
            } else {
                Err(VerificationType::TaskStructure)
            }
        } else {
            Err(VerificationType::Referent)
        };
        let kind = match rejected {
            Ok(pins) => {
                writeln!(output, "Verified LTL formula: {formula}")?;
                output.flush()?;
                return Ok(DialogOutcome {
                    formula,
                    corrections,
                    pins,
                });
            }
            Err(kind) => kind,
        };
        if corrections.len() >= options.max_rounds {
            return Err(DialogError::TooManyRounds(corrections.len()));
        }
        let question = reviser.question(kind);
        let answer = read_text(input, output, &question)?;
        formula = reviser.revise(kind, &answer).map_err(DialogError::Revise)?;
        corrections.push((kind, answer));
    }
}

fn show_formula(
    output: &mut impl Write,
    instruction: &str,
    formula: &Formula<Atom>,
    aliases: &Aliases,
) -> std::io::Result<()> {
    writeln!(output, "{RULE}\nInstruction Following\n{RULE}")?;
    writeln!(
        output,
        "Input_instruction: \"{}\"",
        crate::llm::prompts::one_line(instruction)
    )?;
    writeln!(output, "Sampled LTL formula: {}", aliases.apply(formula))?;
    for (name, atom) in aliases.entries() {
        writeln!(output, "    {name}: {atom}")?;
    }
    Ok(())
}

const REFERENT_HEADER: &str =
    "I extracted this list of relevant objects based on your instruction:";
const REFERENT_QUESTION: &str = "Does this match your intention? (y/n)";

fn referent_block(formula: &Formula<Atom>) -> String {
    let mut text = format!("{RULE}\nReferent Verification\n{RULE}\n{REFERENT_HEADER}\n");
    let referents = formula.skill_arguments();
    if referents.is_empty() {
        text.push_str("    (none)\n");
    }
    for r in referents {
        text.push_str(&format!("    * {r}\n"));
    }
    text.push_str(REFERENT_QUESTION);
    text
}

/// What the person made of a referent's matches.
enum Choice {
    /// Keep every match.
    All,
    /// Pin the referent to this match.
    One(usize),
    /// Rephrase the instruction.
    Rephrase,
}

/// The referent verification with a scene: every referent with the table of its matches,
/// a choice among several, then the y/n question. `None` when the person rephrases or
/// answers "n"; otherwise the pins chosen.
fn choose_objects(
    input: &mut impl BufRead,
    output: &mut impl Write,
    options: DialogOptions,
    formula: &Formula<Atom>,
    lister: &ReferentLister<'_>,
) -> Result<Option<BTreeMap<String, String>>, DialogError> {
    writeln!(
        output,
        "{RULE}\nReferent Verification\n{RULE}\n{REFERENT_HEADER}"
    )?;
    let referents = formula.skill_arguments();
    if referents.is_empty() {
        writeln!(output, "    (none)")?;
    }
    let mut pins = BTreeMap::new();
    for r in referents {
        writeln!(output, "    * {r}")?;
        let matches = match lister(r) {
            Ok(matches) => matches,
            Err(why) => {
                writeln!(output, "        (not grounded: {why})")?;
                continue;
            }
        };
        write!(output, "{}", object_table(&matches))?;
        if matches.len() < 2 {
            continue;
        }
        match ask_choice(input, output, options, &r.to_string(), matches.len())? {
            Choice::All => {}
            Choice::One(k) => {
                if let Some(object) = matches.get(k) {
                    writeln!(output, "Pinned {r} to {}.", object.id)?;
                    pins.insert(r.to_string(), object.id.clone());
                }
            }
            Choice::Rephrase => return Ok(None),
        }
    }
    Ok(ask(input, output, options, REFERENT_QUESTION)?.then_some(pins))
}

/// The numbered, aligned table of a referent's matches (indented under the referent).
fn object_table(matches: &[MatchedObject]) -> String {
    if matches.is_empty() {
        return "        (no object in the scene matches)\n".to_owned();
    }
    let header = ["#", "id", "label", "x", "y", "distance"];
    let rows: Vec<[String; 6]> = matches
        .iter()
        .enumerate()
        .map(|(k, m)| {
            [
                (k + 1).to_string(),
                m.id.clone(),
                m.label.clone(),
                format!("{:.2}", m.x),
                format!("{:.2}", m.y),
                format!("{:.2} m", m.distance),
            ]
        })
        .collect();
    let mut widths = header.map(|h| h.chars().count());
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    // Numbers right-aligned, text left-aligned.
    let right = [true, false, false, true, true, true];
    let line = |cells: [&str; 6]| {
        let mut text = String::from("       ");
        for ((cell, w), r) in cells.iter().zip(widths).zip(right) {
            if r {
                text.push_str(&format!(" {cell:>w$}"));
            } else {
                text.push_str(&format!(" {cell:<w$}"));
            }
        }
        format!("{}\n", text.trim_end())
    };
    let mut text = line(header);
    for row in &rows {
        text.push_str(&line(row.each_ref().map(String::as_str)));
    }
    text
}

/// Asks which of `count` matches of `referent` is meant.
fn ask_choice(
    input: &mut impl BufRead,
    output: &mut impl Write,
    options: DialogOptions,
    referent: &str,
    count: usize,
) -> Result<Choice, DialogError> {
    let question = format!(
        "Which {referent} do you mean? A number (1-{count}) picks one, a (or empty) keeps all, r rephrases:"
    );
    writeln!(output, "{question}")?;
    if options.yes {
        writeln!(output, "> a (--yes)")?;
        return Ok(Choice::All);
    }
    read_answer(
        input,
        output,
        question,
        &format!("a number from 1 to {count}, a or r"),
        |answer| match answer {
            "" | "a" | "all" => Some(Choice::All),
            "r" | "rephrase" => Some(Choice::Rephrase),
            _ => answer
                .parse::<usize>()
                .ok()
                .filter(|k| (1..=count).contains(k))
                .map(|k| Choice::One(k - 1)),
        },
    )
}

/// Reads answers to `question` until `parse` accepts one (given the trimmed, lowercased
/// line), asking again with "Please answer {expected}." up to [`MAX_REASKS`] lines.
fn read_answer<T>(
    input: &mut impl BufRead,
    output: &mut impl Write,
    question: String,
    expected: &str,
    parse: impl Fn(&str) -> Option<T>,
) -> Result<T, DialogError> {
    let mut last = String::new();
    for _ in 0..MAX_REASKS {
        write!(output, "> ")?;
        output.flush()?;
        let Some(line) = read_line(input)? else {
            return Err(DialogError::InputEnded { question });
        };
        if let Some(answer) = parse(&line.trim().to_ascii_lowercase()) {
            return Ok(answer);
        }
        writeln!(output, "Please answer {expected}.")?;
        last = line.trim().to_owned();
    }
    Err(DialogError::NoAnswer {
        question,
        tries: MAX_REASKS,
        last,
    })
}

fn task_block(guards: &[Formula<Atom>], aliases: &Aliases) -> String {
    let mut text = format!(
        "{RULE}\nTask Structure Verification\n{RULE}\nBased on my understanding here is the sequence of subgoal \
         objectives needed to satisfy the task:\n"
    );
    if guards.is_empty() {
        text.push_str("    (none: the task holds from the start)\n");
    }
    for (i, guard) in guards.iter().enumerate() {
        text.push_str(&format!(
            "Subgoal_{}:\n    Logical Expression: {}\n    English translation: {}\n",
            i + 1,
            aliases.apply(guard),
            limp_ltl::guard_english(guard)
        ));
    }
    text.push_str("Does this match your intention? (y/n)");
    text
}

/// Shows `block` (ending in a y/n question) and reads the answer.
fn ask(
    input: &mut impl BufRead,
    output: &mut impl Write,
    options: DialogOptions,
    block: &str,
) -> Result<bool, DialogError> {
    writeln!(output, "{block}")?;
    let question = block.lines().last().unwrap_or_default().to_owned();
    if options.yes {
        writeln!(output, "> y (--yes)")?;
        return Ok(true);
    }
    read_answer(input, output, question, "y or n", |answer| match answer {
        "y" | "yes" => Some(true),
        "n" | "no" => Some(false),
        _ => None,
    })
}

fn read_text(
    input: &mut impl BufRead,
    output: &mut impl Write,
    question: &str,
) -> Result<String, DialogError> {
    writeln!(output, "{question}")?;
    for _ in 0..MAX_REASKS {
        write!(output, "> ")?;
        output.flush()?;
        let Some(line) = read_line(input)? else {
            return Err(DialogError::InputEnded {
                question: question.to_owned(),
            });
        };
        if !line.trim().is_empty() {
            return Ok(line.trim().to_owned());
        }
    }
    Err(DialogError::NoAnswer {
        question: question.to_owned(),
        tries: MAX_REASKS,
        last: String::new(),
    })
}

fn read_line(input: &mut impl BufRead) -> std::io::Result<Option<String>> {
    let mut line = String::new();
    Ok((input.read_line(&mut line)? > 0).then_some(line))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "tests")]
mod tests {
    use std::io::Cursor;

    use super::*;
    use limp_automaton::alias as alias_name;

    const SEED: &str = "F(near[green_plush_toy] & F(pick[green_plush_toy] & F(near[whiteboard::isinfrontof(green_plush_toy)] \
                        & F release[green_plush_toy, whiteboard::isinfrontof(green_plush_toy)])))";

    /// Listing 4's subgoals, written out by hand: the guards along the path.
    fn seed_subgoals(f: &Formula<Atom>) -> Result<Vec<Formula<Atom>>, String> {
        let atoms: Vec<String> = f.atoms().iter().map(|a| a.to_string()).collect();
        let texts = if atoms.len() == 4 {
            vec![
                format!("{} & !{}", atoms[0], atoms[1]),
                format!("{} & !{}", atoms[1], atoms[2]),
                format!("{} & !{}", atoms[2], atoms[3]),
                atoms[3].clone(),
            ]
        } else {
            atoms.clone()
        };
        texts
            .iter()
            .map(|t| limp_ltl::parse(t).map_err(|e| e.to_string()))
            .collect()
    }

    fn run(
        answers: &str,
        options: DialogOptions,
    ) -> (Result<DialogOutcome, DialogError>, String, Vec<String>) {
        run_listing(answers, options, None)
    }

    /// The dialog on the seed instruction with scripted `answers`, listing matched objects
    /// through `objects` when given: its result, its transcript, and the corrections the
    /// reviser was asked for.
    fn run_listing(
        answers: &str,
        options: DialogOptions,
        objects: Option<&ReferentLister<'_>>,
    ) -> (Result<DialogOutcome, DialogError>, String, Vec<String>) {
        let mut input = Cursor::new(answers.as_bytes().to_vec());
        let mut output = Vec::new();
        let mut asked = Vec::new();
        let mut reviser =
            FnReviser::new("Please type the corrected instruction:", |_, text: &str| {
                asked.push(text.to_owned());
                limp_ltl::parse("F near[whiteboard]").map_err(|e| e.to_string())
            });
        let result = verify(
            &mut input,
            &mut output,
            "Bring the green plush toy to the whiteboard in front of it",
            limp_ltl::parse(SEED).unwrap(),
            &seed_subgoals,
            objects,
            &mut reviser,
            options,
        );
        drop(reviser);
        (result, String::from_utf8(output).unwrap(), asked)
    }

    #[test]
    fn listing_4_dialog_accepted_with_y_y() {
        let (result, out, asked) = run("y\ny\n", DialogOptions::default());
        let outcome = result.unwrap();
        assert_eq!(
            outcome.formula.to_string(),
            limp_ltl::parse(SEED).unwrap().to_string()
        );
        assert!(outcome.corrections.is_empty() && asked.is_empty());
        let expected = "\
**************
Instruction Following
**************
Input_instruction: \"Bring the green plush toy to the whiteboard in front of it\"
Sampled LTL formula: F(A & F(B & F(C & F D)))
    A: near[green_plush_toy]
    B: pick[green_plush_toy]
    C: near[whiteboard::isinfrontof(green_plush_toy)]
    D: release[green_plush_toy, whiteboard::isinfrontof(green_plush_toy)]
**************
Referent Verification
**************
I extracted this list of relevant objects based on your instruction:
    * green_plush_toy
    * whiteboard::isinfrontof(green_plush_toy)
Does this match your intention? (y/n)
> **************
Task Structure Verification
**************
Based on my understanding here is the sequence of subgoal objectives needed to satisfy the task:
Subgoal_1:
    Logical Expression: A & !B
    English translation: I should be near the [green_plush_toy] and not have picked up the [green_plush_toy]
Subgoal_2:
    Logical Expression: B & !C
    English translation: I should have picked up the [green_plush_toy] and not be near the [whiteboard::isinfrontof(green_plush_toy)]
Subgoal_3:
    Logical Expression: C & !D
    English translation: I should be near the [whiteboard::isinfrontof(green_plush_toy)] and not have released the [green_plush_toy] at the [whiteboard::isinfrontof(green_plush_toy)]
Subgoal_4:
    Logical Expression: D
    English translation: I should have released the [green_plush_toy] at the [whiteboard::isinfrontof(green_plush_toy)]
Does this match your intention? (y/n)
> Verified LTL formula: ";
        assert!(out.starts_with(expected), "{out}");
    }

    #[test]
    fn n_asks_for_a_clarification_and_starts_over_with_the_revised_formula() {
        let (result, out, asked) = run(
            "n\nthe whiteboard, not the toy\nyes\nY\n",
            DialogOptions::default(),
        );
        let outcome = result.unwrap();
        assert_eq!(asked, ["the whiteboard, not the toy"]);
        assert_eq!(outcome.formula.to_string(), "F near[whiteboard]");
        assert_eq!(
            outcome.corrections,
            vec![(
                VerificationType::Referent,
                "the whiteboard, not the toy".to_owned()
            )]
        );
        assert!(out.contains("Please type the corrected instruction:\n> "));
        assert_eq!(out.matches("Sampled LTL formula:").count(), 2);
        assert!(out.contains("Sampled LTL formula: F A\n    A: near[whiteboard]\n"));
        assert!(out.ends_with("Verified LTL formula: F near[whiteboard]\n"));
    }

    #[test]
    fn task_structure_rejection_is_its_own_verification_type() {
        let (result, _, _) = run(
            "y\nn\nfirst the whiteboard\ny\ny\n",
            DialogOptions::default(),
        );
        assert_eq!(
            result.unwrap().corrections[0].0,
            VerificationType::TaskStructure
        );
    }

    #[test]
    fn other_answers_are_asked_again_and_eof_is_an_error() {
        let (result, out, _) = run("maybe\n\ny\ny\n", DialogOptions::default());
        assert!(result.is_ok());
        assert_eq!(out.matches("Please answer y or n.").count(), 2);
        let (result, _, _) = run("y\n", DialogOptions::default());
        let e = result.unwrap_err();
        assert!(matches!(e, DialogError::InputEnded { .. }));
        assert_eq!(
            e.to_string(),
            "the input ended before an answer to \"Does this match your intention? (y/n)\" (pass --yes to accept without asking)"
        );
        let (result, _, _) = run("a\nb\nc\n", DialogOptions::default());
        assert!(matches!(
            result.unwrap_err(),
            DialogError::NoAnswer { tries: 3, .. }
        ));
    }

    #[test]
    fn yes_accepts_without_reading() {
        let (result, out, _) = run(
            "",
            DialogOptions {
                yes: true,
                ..DialogOptions::default()
            },
        );
        assert!(result.is_ok());
        assert_eq!(out.matches("> y (--yes)").count(), 2);
    }

    #[test]
    fn rounds_are_bounded() {
        let (result, _, asked) = run(
            "n\nx\nn\ny\nn\nz\n",
            DialogOptions {
                yes: false,
                max_rounds: 2,
            },
        );
        assert!(matches!(result.unwrap_err(), DialogError::TooManyRounds(2)));
        assert_eq!(asked, ["x", "y"]);
    }

    #[test]
    fn task_structure_of_the_seed_formula_is_listing_4s() {
        let f = limp_ltl::parse(SEED).unwrap();
        let aliases = Aliases::of(&f);
        let guards: Vec<String> = task_structure(&f)
            .unwrap()
            .iter()
            .map(|g| aliases.apply(g).to_string())
            .collect();
        assert_eq!(guards, ["A & !B", "B & !C", "C & !D", "D"]);
        // The initial state is before the first letter: one step, on any letter.
        assert_eq!(
            task_structure(&limp_ltl::parse("F near[a] | true").unwrap()).unwrap(),
            vec![Formula::Bool(true)]
        );
        let e = task_structure(&limp_ltl::parse("F near[a] & G !near[a]").unwrap()).unwrap_err();
        assert!(e.contains("impossible"), "{e}");
        let e = task_structure(&limp_ltl::parse("G F near[a]").unwrap()).unwrap_err();
        assert!(e.contains("not supported"), "{e}");
    }

    #[test]
    fn dialog_with_the_automaton_task_structure() {
        let mut input = Cursor::new(b"y\ny\n".to_vec());
        let mut output = Vec::new();
        let mut reviser = FnReviser::new("?", |_, _: &str| Err("unused".to_owned()));
        let f = limp_ltl::parse(SEED).unwrap();
        verify(
            &mut input,
            &mut output,
            "x",
            f,
            &task_structure,
            None,
            &mut reviser,
            DialogOptions::default(),
        )
        .unwrap();
        let out = String::from_utf8(output).unwrap();
        assert!(
            out.contains("Subgoal_4:\n    Logical Expression: D\n"),
            "{out}"
        );
    }

    /// Two whiteboards, one toy; the whiteboard referent of the revised formula too.
    fn seed_objects(r: &Referent) -> Result<Vec<MatchedObject>, String> {
        let object = |id: &str, label: &str, x: f64, y: f64| MatchedObject {
            id: id.to_owned(),
            label: label.to_owned(),
            x,
            y,
            distance: x.hypot(y),
        };
        match r.name.as_str() {
            "green_plush_toy" => Ok(vec![object("plush_toy_green", "green plush toy", 3.0, 4.0)]),
            "whiteboard" => Ok(vec![
                object("whiteboard_1", "whiteboard", -1.5, 12.25),
                object("whiteboard_2", "large whiteboard", 6.0, -8.0),
            ]),
            other => Err(format!("no instance is labelled like `{other}`")),
        }
    }

    fn run_with_objects(
        answers: &str,
        options: DialogOptions,
    ) -> (Result<DialogOutcome, DialogError>, String, Vec<String>) {
        run_listing(answers, options, Some(&seed_objects))
    }

    const BOARD: &str = "whiteboard::isinfrontof(green_plush_toy)";

    #[test]
    fn matched_objects_are_listed_and_a_number_pins_the_referent() {
        let (result, out, asked) = run_with_objects("2\ny\ny\n", DialogOptions::default());
        let outcome = result.unwrap();
        assert!(asked.is_empty());
        assert_eq!(
            outcome.pins,
            BTreeMap::from([(BOARD.to_owned(), "whiteboard_2".to_owned())])
        );
        let expected = "\
**************
Referent Verification
**************
I extracted this list of relevant objects based on your instruction:
    * green_plush_toy
        # id              label              x    y distance
        1 plush_toy_green green plush toy 3.00 4.00   5.00 m
    * whiteboard::isinfrontof(green_plush_toy)
        # id           label                x     y distance
        1 whiteboard_1 whiteboard       -1.50 12.25  12.34 m
        2 whiteboard_2 large whiteboard  6.00 -8.00  10.00 m
Which whiteboard::isinfrontof(green_plush_toy) do you mean? A number (1-2) picks one, a (or empty) keeps all, r rephrases:
> Pinned whiteboard::isinfrontof(green_plush_toy) to whiteboard_2.
Does this match your intention? (y/n)
> **************
Task Structure Verification
";
        assert!(out.contains(expected), "{out}");
        // One match asks nothing.
        assert_eq!(out.matches("do you mean?").count(), 1);
    }

    #[test]
    fn a_or_empty_keeps_all_and_bad_choices_are_asked_again() {
        for answers in ["a\ny\ny\n", "\ny\ny\n", "3\nmaybe\nALL\ny\ny\n"] {
            let (result, out, _) = run_with_objects(answers, DialogOptions::default());
            assert!(result.unwrap().pins.is_empty(), "{answers:?}");
            assert!(!out.contains("Pinned"), "{out}");
        }
        let (_, out, _) = run_with_objects("3\nmaybe\nall\ny\ny\n", DialogOptions::default());
        assert_eq!(
            out.matches("Please answer a number from 1 to 2, a or r.")
                .count(),
            2
        );
        let (result, _, _) = run_with_objects("0\nx\n9\n", DialogOptions::default());
        assert!(matches!(
            result.unwrap_err(),
            DialogError::NoAnswer { tries: 3, .. }
        ));
        let (result, _, _) = run_with_objects("", DialogOptions::default());
        let e = result.unwrap_err();
        assert!(e.to_string().contains("Which whiteboard"), "{e}");
    }

    #[test]
    fn r_rephrases_and_the_new_formulas_referents_are_chosen_again() {
        let (result, out, asked) =
            run_with_objects("r\nthe whiteboard\n1\ny\ny\n", DialogOptions::default());
        let outcome = result.unwrap();
        assert_eq!(asked, ["the whiteboard"]);
        assert_eq!(
            outcome.corrections,
            vec![(VerificationType::Referent, "the whiteboard".to_owned())]
        );
        assert_eq!(outcome.formula.to_string(), "F near[whiteboard]");
        assert_eq!(
            outcome.pins,
            BTreeMap::from([("whiteboard".to_owned(), "whiteboard_1".to_owned())])
        );
        assert_eq!(out.matches("do you mean?").count(), 2);
    }

    #[test]
    fn pins_of_a_rejected_round_are_dropped_and_yes_keeps_all() {
        // Pinned, then "n": the revised formula's round chooses nothing.
        let (result, _, _) =
            run_with_objects("2\nn\nthe whiteboard\na\ny\ny\n", DialogOptions::default());
        assert!(result.unwrap().pins.is_empty());
        let (result, out, _) = run_with_objects(
            "",
            DialogOptions {
                yes: true,
                ..DialogOptions::default()
            },
        );
        assert!(result.unwrap().pins.is_empty());
        assert_eq!(out.matches("> a (--yes)").count(), 1);
    }

    #[test]
    fn a_referent_that_cannot_be_grounded_says_why() {
        let mut input = Cursor::new(b"y\ny\n".to_vec());
        let mut output = Vec::new();
        let mut reviser = FnReviser::new("?", |_, _: &str| Err("unused".to_owned()));
        verify(
            &mut input,
            &mut output,
            "x",
            limp_ltl::parse("F near[piano]").unwrap(),
            &task_structure,
            Some(&seed_objects),
            &mut reviser,
            DialogOptions::default(),
        )
        .unwrap();
        let out = String::from_utf8(output).unwrap();
        assert!(
            out.contains(
                "    * piano\n        (not grounded: no instance is labelled like `piano`)\n"
            ),
            "{out}"
        );
        let empty = object_table(&[]);
        assert_eq!(empty, "        (no object in the scene matches)\n");
    }

    #[test]
    fn aliases_skip_operator_letters_and_wrap() {
        let names: Vec<String> = (0..21).map(alias_name).collect();
        assert_eq!(names[..6], ["A", "B", "C", "D", "E", "H"]);
        assert!(
            !names
                .iter()
                .any(|n| ["F", "G", "M", "R", "U", "W", "X"].contains(&n.as_str()))
        );
        assert_eq!(names[19..], ["A2", "B2"]);
    }
}
