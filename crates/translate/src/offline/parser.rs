//! The clause grammar: tokens → [`Program`].
//!
//! A sentence is a chain of clauses joined by connectors (`,` `and` `then` `after that`
//! `but` `or` `alternatively` `in addition`). Each clause is introduced by optional
//! discourse (`actually`, `you know what`), position phrases (`but first`, `before doing
//! all that`, `after the first thing`) and politeness (`can you`, `I need you to`), and
//! then is one of: a navigation frame (`go to NP-list`), a pick frame (`pick up NP`), a
//! delivery frame (`bring NP to NP`), an avoidance (`avoid NP`, `never pass by NP`,
//! `do not go to NP until NP`), a count (`visit NP exactly twice`), a repetition (`do that
//! 3 times`), a correction (`ignore the last thing`, `forget what I asked`) or a statement
//! (`there is a cabinet, a television and a tree`, `I am sitting on the couch`, `the sofa
//! is behind the pillar`). A clause verb may be elided after a connector (`go to the sofa
//! then the laptop`). Anything else is refused with its span.

use super::lexer::Token;
use super::lexicon::{
    SPATIAL, Spatial, ends_noun_phrase, is_adjective, is_commonsense_noun, is_function_word,
    is_surface, number, ordinal, singular,
};
use super::model::{
    Conjunct, Constraint, Dest, Entity, EntityId, Group, Item, Link, Note, NoteMeaning, Program,
    Step, StepKind,
};
use crate::TranslateError;
use limp_ltl::Comparator;
use std::ops::Range;

type Result<T> = std::result::Result<T, TranslateError>;

/// How a clause attaches to the one before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LinkKind {
    /// Sequence: after what came before.
    Then,
    /// Sequence, and the new target must not be visited before the previous one.
    ThenStrict,
    /// A new conjunct ("in addition").
    Conj,
    /// An alternative to everything so far in the current sequence ("alternatively").
    Alt,
}

/// Where a clause's steps go in the current sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Position {
    /// At the insertion cursor (normally the end).
    Next,
    /// At the very beginning ("but first", "before doing all that").
    Start,
    /// Just before the previous clause ("but before that").
    BeforeLast,
    /// After the n-th clause, 0-based ("after the first thing").
    After(usize),
    /// At the end ("when you are done with all that").
    End,
}

/// Phrasings of a task repeated forever (refused: a plan is finite).
const FOREVER: &[&[&str]] = &[
    &["again", "and", "again"],
    &["over", "and", "over"],
    &["time", "and", "again"],
    &["infinitely"],
    &["indefinitely"],
    &["repeatedly"],
    &["continuously"],
    &["continually"],
    &["endlessly"],
    &["perpetually"],
    &["constantly"],
    &["forever"],
    &["infinite"],
    &["keep", "visiting"],
    &["keep", "going"],
    &["keep", "moving"],
    &["keep", "on"],
    &["continue"],
    &["do", "not", "stop"],
    &["never", "stop"],
    &["all", "the", "time"],
    &["without", "stopping"],
    &["without", "end"],
    &["every", "time"],
    &["whenever"],
];

/// Order phrases after an enumeration (also after a comma).
const ORDER_PHRASES: &[&[&str]] = &[
    &["in", "any", "order"],
    &["in", "whatever", "order"],
    &["in", "no", "particular", "order"],
    &["in", "no", "specific", "order"],
    &["in", "an", "arbitrary", "order"],
    &["in", "arbitrary", "order"],
    &["in", "any", "order", "you", "like"],
    &["in", "whatever", "order", "you", "like"],
    &["in", "that", "order"],
    &["in", "this", "order"],
    &["in", "that", "exact", "order"],
    &["in", "this", "exact", "order"],
    &["in", "exactly", "that", "order"],
    &["in", "exactly", "this", "order"],
    &["in", "that", "specific", "order"],
    &["in", "the", "given", "order"],
    &["in", "sequence"],
    &["one", "after", "the", "other"],
    &["one", "after", "another"],
];

/// The start of a visit-count suffix.
const COUNT_STARTS: &[&[&str]] = &[
    &["exactly"],
    &["at", "least"],
    &["at", "most"],
    &["no", "more", "than"],
    &["only", "once"],
    &["once"],
    &["twice"],
];

/// How an avoidance is scoped.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Scope {
    /// Throughout the task.
    Global,
    /// On the way into the steps of the clause it is attached to ("without going near").
    Clause,
    /// On the way to this place ("when you are going to the second item").
    GoingTo(EntityId),
    /// While carrying the last object to its destination ("when you are returning").
    Returning,
    /// During the n-th repetition, 1-based ("during the second time").
    Iteration(usize),
    /// After this place was visited ("once you have seen the front desk").
    After(EntityId),
}

/// The last verb frame, for clauses whose verb is elided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Frame {
    Visit,
    Deliver,
    Pick,
    Avoid,
}

/// A parsed noun phrase.
#[derive(Debug, Clone)]
struct Np {
    kind: NpKind,
    span: Range<usize>,
    count: Option<u32>,
    except: Vec<EntityId>,
    /// Spatial links this phrase itself added to its entity.
    own_links: usize,
}

impl Np {
    /// A phrase with no count, no exceptions and no links of its own.
    fn plain(kind: NpKind, span: Range<usize>) -> Self {
        Self {
            kind,
            span,
            count: None,
            except: vec![],
            own_links: 0,
        }
    }
}

#[derive(Debug, Clone)]
enum NpKind {
    Entity(EntityId),
    Speaker,
    List(Vec<EntityId>),
}

/// Options for [`Parser::np`].
#[derive(Debug, Clone, Copy)]
struct NpOpts {
    /// Spatial modifiers attach to this noun phrase.
    modifiers: bool,
    /// `with NP` becomes part of the name (`door with posters`).
    with: bool,
    /// The phrase is a comparator argument (no `and <preposition>` chaining).
    arg: bool,
}

const TOP: NpOpts = NpOpts {
    modifiers: true,
    with: true,
    arg: false,
};
const ARG: NpOpts = NpOpts {
    modifiers: true,
    with: true,
    arg: true,
};

/// The clause parser.
pub struct Parser<'a> {
    input: &'a str,
    toks: Vec<Token>,
    pos: usize,
    end: usize,
    /// What was understood so far.
    pub prog: Program,
    groups: Vec<Group>,
    alternatives: Vec<Vec<Group>>,
    cursor: usize,
    mentions: Vec<EntityId>,
    last_top: Option<EntityId>,
    last_indefinite: Option<EntityId>,
    held: Option<EntityId>,
    soft_me: Option<(EntityId, Range<usize>)>,
    frame: Option<Frame>,
    last_dest: Option<Dest>,
    replaced: Option<Vec<Group>>,
    repeat_base: Option<(usize, usize)>,
    pending_strict: Option<EntityId>,
    /// Noun phrases under construction (start, words, noun_from), for `one` anaphora.
    np_stack: Vec<(usize, Vec<String>, usize)>,
    /// Global avoidances (phrase span, avoided entities, places visited when it was
    /// said), checked against the visits added after it once the whole text is read.
    pending_avoid: Vec<(Range<usize>, Vec<EntityId>, Vec<EntityId>)>,
    /// A leading "without going near X," waiting for the clause it scopes.
    pending_clause_avoid: Option<(usize, Vec<EntityId>)>,
    /// The current clause is said with a modal ("you have to", "you must").
    clause_modal: bool,
}

impl<'a> Parser<'a> {
    /// A parser over the tokens of `input`.
    pub fn new(input: &'a str, toks: Vec<Token>) -> Self {
        Self {
            input,
            end: toks.len(),
            toks,
            pos: 0,
            prog: Program::default(),
            groups: Vec::new(),
            alternatives: Vec::new(),
            cursor: 0,
            mentions: Vec::new(),
            last_top: None,
            last_indefinite: None,
            held: None,
            soft_me: None,
            frame: None,
            last_dest: None,
            replaced: None,
            repeat_base: None,
            pending_strict: None,
            np_stack: Vec::new(),
            pending_avoid: Vec::new(),
            pending_clause_avoid: None,
            clause_modal: false,
        }
    }

    /// Parses the whole instruction.
    pub fn parse(mut self) -> Result<Program> {
        while self.pos < self.toks.len() {
            let end = (self.pos..self.toks.len())
                .find(|&i| self.toks[i].is_sentence_end())
                .unwrap_or(self.toks.len());
            self.end = end;
            self.sentence()?;
            self.pos = end + 1;
        }
        if let Some((object, span)) = self.soft_me.take()
            && self.held == Some(object)
            && self.prog.speaker.is_some()
        {
            self.append_steps(vec![
                visit_dest(Dest::Speaker(span.clone())),
                step(StepKind::Release {
                    object,
                    dest: Dest::Speaker(span),
                }),
            ]);
        }
        if let Some((start, _)) = self.pending_clause_avoid.take() {
            return self.refuse(start, "nothing to scope this avoidance to");
        }
        let visited = self.visited();
        // "visit A only after B" must not put A before B in the sequence of steps
        // ("visit A but only after B and visit B only after C" is a set of constraints,
        // not the order the clauses are written in).
        for c in &self.prog.conjuncts {
            if let Conjunct::Constraint(Constraint::NotUntil { avoid, until }) = c {
                if avoid == until {
                    let span = self.prog.entities[*avoid].span.clone();
                    return Err(TranslateError::NotUnderstood {
                        text: self.input.get(span.clone()).unwrap_or_default().to_owned(),
                        span,
                        reason: "a place cannot come before itself".into(),
                    });
                }
                let first = |e: &EntityId| visited.iter().position(|v| v == e);
                if let (Some(a), Some(u)) = (first(avoid), first(until))
                    && a < u
                {
                    let span = self.prog.entities[*avoid].span.clone();
                    return Err(TranslateError::NotUnderstood {
                        text: self.input.get(span.clone()).unwrap_or_default().to_owned(),
                        span,
                        reason: "the order of the steps contradicts `only after`/`until`; \
                                     say the order once"
                            .into(),
                    });
                }
            }
        }
        for (span, targets, before) in &self.pending_avoid {
            if targets
                .iter()
                .any(|t| visited.contains(t) && !before.contains(t))
            {
                return Err(TranslateError::NotUnderstood {
                    text: self.input.get(span.clone()).unwrap_or_default().to_owned(),
                    span: span.clone(),
                    reason: "a place to avoid throughout is visited later; say when to avoid it"
                        .into(),
                });
            }
        }
        self.finish_sequence();
        Ok(self.prog)
    }

    // ----- token helpers -----

    fn word(&self, k: usize) -> &str {
        let i = self.pos + k;
        if i < self.end {
            self.toks[i].text.as_str()
        } else {
            ""
        }
    }

    fn at(&self, words: &[&str]) -> bool {
        words.iter().enumerate().all(|(k, w)| self.word(k) == *w)
    }

    fn eat(&mut self, words: &[&str]) -> bool {
        if self.at(words) {
            self.pos += words.len();
            true
        } else {
            false
        }
    }

    fn eat_any(&mut self, options: &[&[&str]]) -> bool {
        options.iter().any(|o| self.eat(o))
    }

    fn done(&self) -> bool {
        self.pos >= self.end
    }

    /// The k-th token as written in the instruction (before the lexer's rewrites).
    fn original(&self, k: usize) -> String {
        let i = self.pos + k;
        if i >= self.end {
            return String::new();
        }
        self.toks
            .get(i)
            .and_then(|t| self.input.get(t.span.clone()))
            .map(str::to_lowercase)
            .unwrap_or_default()
    }

    fn span_from(&self, start: usize) -> Range<usize> {
        let from = self
            .toks
            .get(start)
            .map_or(self.input.len(), |t| t.span.start);
        let last = self.pos.min(self.toks.len()).saturating_sub(1).max(start);
        let to = self.toks.get(last).map_or(self.input.len(), |t| t.span.end);
        from..to.max(from)
    }

    /// Refuses the rest of the current clause (up to the next comma or sentence end).
    fn refuse<T>(&self, start: usize, reason: impl Into<String>) -> Result<T> {
        let mut stop = self.pos.max(start + 1).min(self.end.max(start + 1));
        while stop < self.end && self.toks[stop].text != "," {
            stop += 1;
        }
        let stop = stop.min(self.toks.len());
        let from = self
            .toks
            .get(start)
            .map_or(self.input.len(), |t| t.span.start);
        let to = if stop > start {
            self.toks
                .get(stop - 1)
                .map_or(self.input.len(), |t| t.span.end)
        } else {
            from
        };
        let span = from..to.max(from);
        Err(TranslateError::NotUnderstood {
            text: self.input.get(span.clone()).unwrap_or_default().to_owned(),
            span,
            reason: reason.into(),
        })
    }

    fn note(&mut self, start: usize, meaning: impl Into<String>) {
        let span = self.span_from(start);
        self.prog.notes.push(Note {
            span,
            meaning: NoteMeaning::Text(meaning.into()),
        });
    }

    // ----- sentences and connectors -----

    fn sentence(&mut self) -> Result<()> {
        self.skip_fillers();
        let mut link = self.connector().unwrap_or(LinkKind::Then);
        loop {
            self.refuse_forever()?;
            self.skip_fillers();
            if self.done() {
                return Ok(());
            }
            self.clause_with_context(link)?;
            self.refuse_forever()?;
            self.skip_fillers();
            if self.done() {
                return Ok(());
            }
            match self.connector() {
                Some(l) => link = l,
                None if self.starts_clause() => link = LinkKind::Then,
                None => {
                    return self.refuse(self.pos, "expected `then`, `and`, `,` or a new clause");
                }
            }
        }
    }

    /// "keep visiting X", "visit X infinitely often", "again and again": a task repeated
    /// forever has no finite plan (it is not co-safe), so it is refused, never shortened.
    fn refuse_forever(&self) -> Result<()> {
        if self.at_any_from(0, FOREVER) {
            return self.refuse(
                self.pos,
                "asks for something repeated forever or triggered every time; a plan is a finite task",
            );
        }
        Ok(())
    }

    fn skip_fillers(&mut self) {
        while !self.at_any_from(0, FOREVER)
            && self.eat_any(&[
                &["please"],
                &["kindly"],
                &["hey"],
                &["hi"],
                &["ok"],
                &["okay"],
                &["now"],
                &["well"],
                &["so"],
                &["also", "please"],
                &["for", "me"],
                &["at", "all", "costs"],
                &["if", "you", "can"],
                &["if", "possible"],
                &["as", "well"],
                &["again"],
                &["too"],
                &["quickly"],
                &["carefully"],
                &["slowly"],
                &["safely"],
                &["thanks"],
                &["thank", "you"],
                &["instead"],
                &["robot"],
                &["eventually"],
                &["later"],
                &["sometime", "later"],
                &["sometime", "afterwards"],
                &["sometime", "afterward"],
                &["sometime"],
                &["at", "some", "point"],
                &["in", "the", "future"],
                &["along", "the", "way"],
                &["on", "your", "travels"],
            ])
        {}
    }

    fn connector(&mut self) -> Option<LinkKind> {
        let start = self.pos;
        let mut kind = None;
        loop {
            if self.eat_any(&[
                &["in", "addition", "to", "that"],
                &["in", "addition"],
                &["additionally"],
                &["and", "also"],
                &["also"],
                &["plus"],
                &["at", "the", "same", "time"],
            ]) {
                kind = Some(LinkKind::Conj);
            } else if self.eat_any(&[&["alternatively"], &["or", "else"], &["or"], &["otherwise"]])
            {
                kind = Some(LinkKind::Alt);
            } else if self.eat_any(&[
                &["and", "only", "then"],
                &["only", "then"],
                &["and", "only", "after", "that"],
                &["only", "after", "that"],
            ]) {
                kind = Some(LinkKind::ThenStrict);
            } else if self.frame == Some(Frame::Visit) && self.original(0) == "into" {
                // "go through the hall into the kitchen"
                self.pos += 1;
                kind = kind.or(Some(LinkKind::Then));
            } else if self.eat_any(&[
                &[","],
                &["and", "then"],
                &["then"],
                &["and"],
                &["but"],
                &["so"],
                &["after", "that"],
                &["after", "this"],
                &["afterwards"],
                &["afterward"],
                &["next"],
                &["followed", "by"],
                &["finally"],
                &["lastly"],
                &["subsequently"],
            ]) {
                kind = kind.or(Some(LinkKind::Then));
            } else {
                break;
            }
        }
        if self.pos == start { None } else { kind }
    }

    /// Whether the current token starts a clause of its own (so that an elided verb or an
    /// `and` list does not swallow it).
    fn starts_clause(&self) -> bool {
        let w = self.word(0);
        matches!(
            w,
            "go" | "visit"
                | "bring"
                | "take"
                | "get"
                | "put"
                | "place"
                | "move"
                | "drop"
                | "throw"
                | "give"
                | "fill"
                | "find"
                | "avoid"
                | "pass"
                | "navigate"
                | "head"
                | "stop"
                | "check"
                | "return"
                | "come"
                | "stand"
                | "pick"
                | "grab"
                | "fetch"
                | "carry"
                | "deliver"
                | "make"
                | "try"
                | "keep"
                | "stay"
                | "watch"
                | "never"
                | "do"
                | "don't"
                | "ignore"
                | "forget"
                | "can"
                | "could"
                | "would"
                | "will"
                | "i"
                | "you"
                | "there"
                | "it"
                | "please"
                | "hold"
                | "actually"
                | "then"
                | "after"
                | "before"
                | "first"
                | "finally"
                | "when"
                | "while"
                | "once"
                | "if"
                | "always"
                | "only"
                | "walk"
                | "drive"
                | "proceed"
                | "travel"
                | "locate"
                | "look"
                | "set"
                | "collect"
                | "retrieve"
                | "hand"
                | "reach"
                | "approach"
                | "enter"
                | "meet"
                | "either"
                | "repeat"
                | "without"
                | "during"
                | "alternatively"
                | "discard"
                | "dispose"
                | "let"
                | "we"
                | "instead"
                | "use"
                | "clean"
                | "open"
                | "close"
                | "turn"
                | "wait"
                | "search"
                | "explore"
                | "follow"
                | "leave"
        ) || (w == "not" && self.word(1) != "the")
    }

    // ----- clause context -----

    fn clause_with_context(&mut self, link: LinkKind) -> Result<()> {
        let mut position = Position::Next;
        let mut correction = false;
        loop {
            self.skip_fillers();
            if self.eat_any(&[
                &["you", "know", "what"],
                &["hold", "on"],
                &["wait"],
                &["sorry"],
                &["no", "wait"],
                &["on", "second", "thought"],
                &["i", "changed", "my", "mind"],
            ]) {
                correction = true;
                self.eat(&[","]);
                continue;
            }
            if self.eat(&["actually"]) {
                correction = true;
                self.eat(&[","]);
                continue;
            }
            if self.eat(&[","]) {
                continue;
            }
            if let Some(p) = self.position_phrase()? {
                position = p;
                self.eat(&[","]);
                continue;
            }
            break;
        }
        let groups_before = self.groups.len();
        self.clause(link, position, correction)?;
        // A position phrase at the end: "go to the laptop before doing all that".
        self.skip_fillers();
        let save = self.pos;
        if self.groups.len() == groups_before + 1 && !self.done() {
            if let Some(p) = self.position_phrase_final()? {
                self.relocate_last(p);
            } else {
                self.pos = save;
                self.order_phrase_final()?;
            }
        }
        Ok(())
    }

    /// Passive tasks: "the kitchen must be visited", "make sure the kitchen and the garage
    /// are all visited" (visits in any order), "the kitchen must be avoided", "the kitchen
    /// and the garage cannot be visited at any time" (avoided throughout). Anything else
    /// after the noun phrase is left to the other clause forms, as if never read.
    fn passive_clause(
        &mut self,
        link: LinkKind,
        position: Position,
        correction: bool,
        start: usize,
    ) -> Result<bool> {
        let before = self.pos;
        if self.at(&["make", "sure"]) && matches!(self.word(2), "the" | "that" | "both" | "all") {
            self.pos += 2;
            self.eat(&["that"]);
        }
        if !self.looks_like_np() || self.starts_clause() {
            self.pos = before;
            return Ok(false);
        }
        let saved = (
            self.pos,
            self.prog.entities.len(),
            self.prog.notes.len(),
            self.last_top,
            self.last_indefinite,
            self.frame,
        );
        let restore = |p: &mut Self| {
            p.pos = before.min(saved.0);
            p.prog.entities.truncate(saved.1);
            p.prog.notes.truncate(saved.2);
            p.last_top = saved.3;
            p.last_indefinite = saved.4;
            p.frame = saved.5;
        };
        // The subject list (np_list would stop before "the library are ...").
        let mut items = Vec::new();
        loop {
            let Ok(np) = self.np(TOP) else {
                restore(self);
                return Ok(false);
            };
            items.push(np);
            if !self.eat_any(&[&[",", "and"], &[","], &["and"]]) {
                break;
            }
        }
        let list = NpList { items, or: false };
        const VISITED: &[&[&str]] = &[
            &["must", "be", "visited"],
            &["must", "be", "reached"],
            &["should", "be", "visited"],
            &["should", "be", "reached"],
            &["has", "to", "be", "visited"],
            &["have", "to", "be", "visited"],
            &["need", "to", "be", "visited"],
            &["needs", "to", "be", "visited"],
            &["are", "all", "visited"],
            &["are", "visited"],
            &["is", "visited"],
        ];
        const AVOIDED: &[&[&str]] = &[
            &["must", "be", "avoided"],
            &["should", "be", "avoided"],
            &["has", "to", "be", "avoided"],
            &["have", "to", "be", "avoided"],
            &["can", "not", "be", "visited"],
            &["can", "not", "be", "reached"],
            &["cannot", "be", "visited"],
            &["cannot", "be", "reached"],
            &["must", "not", "be", "visited"],
            &["must", "not", "be", "reached"],
            &["must", "never", "be", "visited"],
            &["must", "never", "be", "reached"],
            &["should", "not", "be", "visited"],
            &["should", "never", "be", "visited"],
            &["should", "never", "be", "reached"],
        ];
        let visited = self.eat_any(VISITED);
        let avoided = !visited && self.eat_any(AVOIDED);
        if !visited && !avoided {
            restore(self);
            return Ok(false);
        }
        self.eat_any(&[&["at", "any", "time"], &["at", "all", "times"], &["ever"]]);
        // "must be visited after ..." is a rule, not a step order.
        self.clause_modal = visited
            && matches!(
                self.toks[self.pos - 3].text.as_str(),
                "must" | "should" | "to"
            );
        let mut targets = Vec::new();
        for np in list.items.clone() {
            targets.extend(self.entities_of(start, np)?);
        }
        if avoided {
            let visited_now = self.visited();
            self.pending_avoid
                .push((self.span_from(start), targets.clone(), visited_now));
            self.apply_avoid(start, &targets, Scope::Global)?;
            self.frame = Some(Frame::Avoid);
            return Ok(true);
        }
        if list.or {
            return self.refuse(start, "cannot map this");
        }
        self.frame = Some(Frame::Visit);
        let items = targets.into_iter().map(visit).collect();
        let ctx = Ctx {
            link,
            position,
            correction,
            start,
        };
        self.add_group(ctx, vec![unordered_or_single(items)])?;
        self.note(start, "visit");
        Ok(true)
    }

    /// "go to the garage after going to the kitchen", "... after the kitchen (is
    /// visited)": the named place comes first; "go to the garage before the kitchen",
    /// "... before visiting the kitchen": it comes next.
    fn order_phrase_final(&mut self) -> Result<()> {
        let start = self.pos;
        let before = self.word(0) == "before";
        let verb = self.eat_any(&[
            &["after", "going", "to"],
            &["after", "visiting"],
            &["after", "reaching"],
            &["after", "you", "visit"],
            &["after", "you", "go", "to"],
            &["after", "you", "have", "visited"],
            &["after", "you", "have", "been", "to"],
            &["once", "you", "have", "been", "to"],
            &["once", "you", "have", "visited"],
            &["before", "going", "to"],
            &["before", "visiting"],
            &["before", "reaching"],
            &["before", "you", "visit"],
            &["before", "you", "go", "to"],
            &["before", "heading", "to"],
        ]);
        let bare = !verb && (self.at(&["after", "the"]) || self.at(&["before", "the"]));
        if !verb && !bare {
            return Ok(());
        }
        let word = if before { "before" } else { "after" };
        if self.clause_modal {
            return self.refuse(
                start,
                format!("a rule (you have to do Y {word} X) is a reaction, not one task"),
            );
        }
        if bare {
            self.pos += 1;
        }
        let np = self.np(TOP)?;
        let passive = self.eat_any(&[
            &["is", "visited"],
            &["has", "been", "visited"],
            &["is", "reached"],
            &["has", "been", "reached"],
        ]);
        // A bare place ("before the couch") only orders visits: "put the cup on the table
        // before the plate" leaves unsaid what to do with the plate.
        let ends = self.done() || matches!(self.word(0), "," | "and" | "then" | "but");
        // "before X is visited" reads as a rule about X ("you can visit Y before X is
        // visited but ..."), not as a step.
        if (bare && !passive && (!ends || self.frame != Some(Frame::Visit))) || (before && passive)
        {
            return self.refuse(start, format!("cannot map this `{word}` phrase"));
        }
        if self.list_follows() {
            return self.refuse(start, format!("`{word}` several places: say their order"));
        }
        let other = self.single_entity(start, np)?;
        let new = self
            .cursor
            .saturating_sub(1)
            .min(self.groups.len().saturating_sub(1));
        let holds = |g: &Group| {
            let mut v = Vec::new();
            collect_visits(&g.items, &mut v);
            v.contains(&other)
        };
        // Where the place must be, where it must not be, and where it goes if absent.
        let len = self.groups.len();
        let next = (new + 1).min(len);
        let (wanted, contradicting, at) = if before {
            (next..len, 0..next, next)
        } else {
            (0..new, new..len, new)
        };
        if self.groups[wanted].iter().any(holds) {
            return Ok(());
        }
        if self.groups[contradicting].iter().any(holds) {
            return self.refuse(
                start,
                format!("the order of the steps contradicts this `{word}`"),
            );
        }
        self.groups.insert(
            at,
            Group {
                items: vec![visit(other)],
            },
        );
        self.cursor = new + 2;
        self.note(
            start,
            if before {
                "visited next"
            } else {
                "visited before"
            },
        );
        Ok(())
    }

    fn position_phrase_final(&mut self) -> Result<Option<Position>> {
        if self.at(&["first"])
            && (self.word(1).is_empty() || matches!(self.word(1), "," | "then" | "and" | "before"))
        {
            self.pos += 1;
            return Ok(Some(Position::Start));
        }
        if self.at(&["before"])
            || self.at(&["after", "the"])
            || self.at(&["when"])
            || self.at(&["once", "you", "are", "done"])
            || self.at(&["at", "the", "end"])
        {
            let save = self.pos;
            let last = self.groups.pop();
            let p = self.position_phrase();
            if let Some(g) = last {
                self.groups.push(g);
            }
            match p? {
                Some(p) => return Ok(Some(p)),
                None => self.pos = save,
            }
        }
        Ok(None)
    }

    fn relocate_last(&mut self, position: Position) {
        let from = self
            .cursor
            .saturating_sub(1)
            .min(self.groups.len().saturating_sub(1));
        if from >= self.groups.len() {
            return;
        }
        let group = self.groups.remove(from);
        let index = match position {
            Position::Next | Position::End => self.groups.len(),
            Position::Start => 0,
            Position::BeforeLast => from.saturating_sub(1).min(self.groups.len()),
            Position::After(k) => (k + 1).min(self.groups.len()),
        };
        self.groups.insert(index, group);
        self.cursor = index + 1;
    }

    /// Position phrases before or after a clause.
    fn position_phrase(&mut self) -> Result<Option<Position>> {
        let start = self.pos;
        if self.eat_any(&[
            &["but", "first"],
            &["but", "before", "that"],
            &["before", "that"],
            &["but", "before", "doing", "any", "of", "this"],
            &["but", "before", "doing", "all", "of", "this"],
            &["but", "before", "doing", "all", "that"],
            &["but", "before", "doing", "all", "this"],
            &["but", "before", "you", "start", "that"],
            &["but", "before", "you", "start"],
            &["before", "you", "start", "that"],
            &["before", "you", "start"],
            &["before", "doing", "any", "of", "this"],
            &["before", "doing", "any", "of", "that"],
            &["before", "doing", "all", "of", "this"],
            &["before", "doing", "all", "of", "that"],
            &["before", "doing", "all", "that"],
            &["before", "doing", "all", "this"],
            &["before", "doing", "that"],
            &["before", "doing", "this"],
            &["before", "all", "that"],
            &["before", "all", "of", "that"],
            &["before", "anything", "else"],
            &["but", "before", "doing", "the", "first", "thing"],
            &["before", "doing", "the", "first", "thing"],
            &["before", "the", "first", "thing"],
        ]) {
            let t = &self.toks[start..self.pos];
            let that = t.iter().any(|t| t.text == "that") && !t.iter().any(|t| t.text == "all");
            let first_only = t.len() == 2 && t[1].text == "first";
            let before_last = that
                && !t
                    .iter()
                    .any(|t| matches!(t.text.as_str(), "start" | "doing"));
            return Ok(Some(if before_last && !first_only {
                Position::BeforeLast
            } else {
                Position::Start
            }));
        }
        if self.eat_any(&[
            &["when", "you", "are", "done", "with", "all", "that"],
            &["when", "you", "are", "done", "with", "that"],
            &["when", "you", "are", "done"],
            &["once", "you", "are", "done", "with", "all", "that"],
            &["once", "you", "are", "done"],
            &["after", "you", "are", "done"],
            &["after", "all", "that"],
            &["after", "doing", "all", "that"],
            &["at", "the", "end"],
            &["in", "the", "end"],
            &["after", "the", "last", "thing"],
        ]) {
            return Ok(Some(Position::End));
        }
        if self.at(&["after", "the"]) && ordinal(self.word(2)).is_some() && self.word(3) == "thing"
        {
            let n = ordinal(self.word(2)).unwrap_or(1);
            self.pos += 4;
            self.eat_any(&[&["you", "visit"], &["you", "visited"], &["i", "asked"]]);
            if n == usize::MAX {
                return Ok(Some(Position::End));
            }
            if n > self.groups.len() {
                return self.refuse(start, "there is no such earlier thing to go after");
            }
            return Ok(Some(Position::After(n - 1)));
        }
        if self.at(&["first"]) && !self.groups.is_empty() && self.word(1) != "thing" {
            self.pos += 1;
            return Ok(Some(Position::Start));
        }
        if self.at(&["first"]) && self.groups.is_empty() {
            self.pos += 1;
        }
        Ok(None)
    }

    fn preamble(&mut self) {
        loop {
            self.skip_fillers();
            let before = self.pos;
            self.eat_any(&[
                &["can", "you", "please"],
                &["your", "task", "is", "to"],
                &["your", "job", "is", "to"],
                &["your", "goal", "is", "to"],
                &["could", "you", "please"],
                &["would", "you", "please"],
                &["would", "you", "mind"],
                &["can", "you"],
                &["could", "you"],
                &["would", "you"],
                &["will", "you"],
                &["i", "need", "you", "to"],
                &["i", "want", "you", "to"],
                &["i", "would", "like", "you", "to"],
                &["i'd", "like", "you", "to"],
                &["i", "would", "like", "to", "ask", "you", "to"],
                &["you", "need", "to"],
                &["you", "have", "to"],
                &["you", "should"],
                &["you", "must"],
                &["you", "will"],
                &["make", "sure", "that", "you"],
                &["make", "sure", "you"],
                &["make", "sure", "to"],
                &["make", "sure"],
                &["be", "sure", "to"],
                &["remember", "to"],
                &["go", "ahead", "and"],
                &["let", "us"],
                &["we", "need", "to"],
                &["i", "need", "to"],
                &["need", "you", "to"],
                &["just"],
                &["only"],
                &["first"],
                &["then"],
                &["also"],
                &["try", "to"],
                &["try", "and"],
            ]);
            // "you can ..." is a preamble unless it is "you can find it/one" or "you can never".
            if self.at(&["you", "can"]) && !matches!(self.word(2), "find" | "never" | "not") {
                self.pos += 2;
            }
            if self.pos == before {
                return;
            }
        }
    }

    // ----- clauses -----

    fn clause(&mut self, link: LinkKind, position: Position, correction: bool) -> Result<()> {
        let start = self.pos;
        if self.only_after_clause(start)? {
            return Ok(());
        }
        self.clause_modal = self.at_any_from(
            0,
            &[
                &["you", "have", "to"],
                &["you", "must"],
                &["you", "need", "to"],
                &["you", "should"],
            ],
        );
        // "you can visit X", "you may go to Y": a permission, not a task (but "you can
        // visit X at most once" is a limit).
        let limit = (self.pos..self.end).any(|i| {
            matches!(
                self.toks[i].text.as_str(),
                "most" | "more" | "fewer" | "less" | "once" | "twice" | "times" | "never"
            )
        });
        if (self.at(&["you", "can"]) || self.at(&["you", "may"]))
            && !limit
            && !matches!(
                self.word(2),
                "never" | "not" | "either" | "find" | "only" | "also" | "now"
            )
        {
            return self.refuse(start, "a permission is not a task");
        }
        self.preamble();
        if self.done() {
            return self.refuse(start, "expected an instruction");
        }
        if self.correction_clause(start)? {
            return Ok(());
        }
        if self.statement(start)? {
            return Ok(());
        }
        if self.repeat_clause(start)? {
            return Ok(());
        }
        // "before you go to X, visit Y": Y, then X.
        if self.eat_any(&[
            &["before", "you", "go", "to"],
            &["before", "going", "to"],
            &["before", "you", "visit"],
            &["before", "visiting"],
            &["before", "you", "head", "to"],
        ]) {
            let np = self.np(TOP)?;
            let later = self.single_entity(start, np)?;
            self.eat(&[","]);
            if self.is_avoid_start() || self.done() {
                return self.refuse(start, "expected what to do before it");
            }
            let groups_before = self.groups.len();
            self.clause(link, position, correction)?;
            if self.groups.len() != groups_before + 1 {
                return self.refuse(start, "expected one step to do before it");
            }
            // "visit X but before visiting X, visit Y": move Y before the step into X.
            let new = self.cursor.saturating_sub(1).min(self.groups.len() - 1);
            let target_group = self.groups.iter().position(|g| {
                let mut v = Vec::new();
                collect_visits(&g.items, &mut v);
                v.contains(&later)
            });
            if let Some(k) = target_group {
                if k != new {
                    let group = self.groups.remove(new);
                    let k = if k > new { k - 1 } else { k };
                    self.groups.insert(k, group);
                    self.cursor = self.groups.len();
                }
                return Ok(());
            }
            let ctx = Ctx {
                link: LinkKind::Then,
                position: Position::Next,
                correction: false,
                start,
            };
            return self.add_group(ctx, vec![visit(later)]);
        }
        // Scope prefixes for avoidance: "after going to X, you must avoid Y".
        let after_word = matches!(self.word(0), "after" | "once");
        if let Some(scope) = self.scope_prefix()? {
            self.eat(&[","]);
            // "after you visit X, go to Y": X, then Y (not a conditional like "if", nor a
            // rule like "after X you have to visit Y").
            let rule = self.at_any_from(
                0,
                &[
                    &["you", "have", "to"],
                    &["you", "must"],
                    &["you", "need", "to"],
                    &["you", "should"],
                ],
            );
            self.preamble();
            if let (true, Scope::After(first)) = (after_word, &scope)
                && !self.is_avoid_start()
                && !self.done()
                && !rule
            {
                let first = *first;
                let ctx = Ctx {
                    link,
                    position,
                    correction,
                    start,
                };
                self.add_group(ctx, vec![visit(first)])?;
                return self.clause(LinkKind::Then, Position::Next, false);
            }
            if matches!(scope, Scope::After(_)) && !self.is_avoid_start() && !self.done() {
                return self.refuse(
                    start,
                    if rule {
                        "a rule (after X you have to do Y) is a reaction, not one task"
                    } else {
                        "a condition (if/when X) on a step is not one task"
                    },
                );
            }
            return self.avoid_clause(start, Some(scope));
        }
        if self.passive_clause(link, position, correction, start)? {
            return Ok(());
        }
        if self.is_avoid_start() {
            return self.avoid_clause(start, None);
        }
        let ctx = Ctx {
            link,
            position,
            correction,
            start,
        };
        self.eat(&["either"]);
        let w0 = self.word(0).to_owned();
        let w1 = self.word(1).to_owned();
        if self.nav_verb() {
            return self.visit_clause(ctx);
        }
        match (w0.as_str(), w1.as_str()) {
            ("fill", _) => {
                self.pos += 1;
                return self.fill_clause(ctx);
            }
            ("throw" | "discard" | "dispose" | "toss", _) | ("get", "rid") => {
                return self.throw_clause(ctx);
            }
            _ => {}
        }
        if self.eat_any(&[
            &["go", "and", "pick", "up"],
            &["go", "pick", "up"],
            &["pick", "up"],
            &["go", "and", "grab"],
            &["go", "grab"],
            &["grab"],
            &["collect"],
            &["retrieve"],
        ]) {
            return self.pick_or_deliver(ctx, PickVerb::Grab);
        }
        if self.eat_any(&[
            &["go", "and", "get"],
            &["go", "get"],
            &["go", "fetch"],
            &["fetch"],
            &["get"],
        ]) {
            return self.pick_or_deliver(ctx, PickVerb::Get);
        }
        if self.at(&["pick"]) {
            self.pos += 1;
            return self.pick_or_deliver(ctx, PickVerb::PickUpLater);
        }
        if self.eat_any(&[&["go", "and", "take"], &["go", "take"], &["take"]]) {
            return self.pick_or_deliver(ctx, PickVerb::Take);
        }
        if self.eat_any(&[
            &["go", "and", "bring"],
            &["go", "bring"],
            &["bring"],
            &["carry"],
            &["deliver"],
            &["give"],
            &["hand"],
            &["move"],
            &["put"],
            &["place"],
            &["set"],
            &["drop", "off"],
            &["drop"],
            &["leave"],
        ]) {
            let verb = self.toks[self.pos - 1].text.clone();
            return self.deliver_clause(ctx, &verb);
        }
        // "return the cup to the shelf" (but "return to/back/home" is a visit).
        if self.at(&["return"])
            && matches!(
                self.word(1),
                "the" | "a" | "an" | "my" | "your" | "it" | "this" | "that" | "them"
            )
        {
            self.pos += 1;
            return self.deliver_clause(ctx, "return");
        }
        // "go to A and then to B": the elided verb keeps its preposition.
        if self.frame == Some(Frame::Visit) && self.at(&["to"]) {
            self.pos += 1;
            if !self.looks_like_np() {
                return self.refuse(start, "expected a place after `to`");
            }
        }
        // "..., (while) avoiding X (at all times)" after the steps: avoided throughout.
        if self.eat_any(&[
            &["while", "avoiding"],
            &["while", "staying", "away", "from"],
            &["while", "keeping", "away", "from"],
            &["while", "keeping", "clear", "of"],
            &["while", "staying", "clear", "of"],
            &["avoiding"],
            &["staying", "away", "from"],
            &["keeping", "away", "from"],
            &["keeping", "clear", "of"],
            &["staying", "clear", "of"],
        ]) {
            let list = self.np_list(TOP, true)?;
            let mut targets = Vec::new();
            for np in list.items {
                targets.extend(self.entities_of(start, np)?);
            }
            self.eat_any(&[
                &["at", "all", "times"],
                &["at", "any", "time"],
                &["the", "whole", "time"],
                &["throughout"],
            ]);
            let visited = self.visited();
            self.pending_avoid
                .push((self.span_from(start), targets.clone(), visited));
            return self.apply_avoid(start, &targets, Scope::Global);
        }
        // Elided verb: a noun phrase continuing the previous frame.
        if !self.starts_clause() && self.frame.is_some() && self.looks_like_np() {
            return match self.frame {
                Some(Frame::Visit) => self.visit_targets(ctx),
                Some(Frame::Deliver) => self.deliver_clause(ctx, "bring"),
                Some(Frame::Pick) => self.pick_or_deliver(ctx, PickVerb::Get),
                Some(Frame::Avoid) => self.avoid_targets(start, None),
                None => self.refuse(start, "no verb"),
            };
        }
        self.refuse(start, "no known instruction verb here")
    }

    /// "go to A, but only after visiting B" (a clause of its own after a comma).
    fn only_after_clause(&mut self, start: usize) -> Result<bool> {
        if !self.at(&["only", "after"]) {
            return Ok(false);
        }
        if self.groups.is_empty() {
            return self.refuse(start, "a leading `only after X` clause: say `do Y after X`");
        }
        self.pos += 2;
        self.eat_any(&[
            &["you", "have", "visited"],
            &["you", "visit"],
            &["visiting"],
            &["going", "to"],
            &["you", "go", "to"],
        ]);
        let np = self.np(TOP)?;
        if self.list_follows() {
            return self.refuse(start, "`only after` several places: say their order");
        }
        if self.starts_clause() {
            return self.refuse(start, "a leading `only after X` clause: say `do Y after X`");
        }
        let until = self.single_entity(start, np)?;
        let targets = self
            .groups
            .last()
            .map(|g| first_targets(&g.items))
            .unwrap_or_default();
        if targets.is_empty() {
            return self.refuse(start, "nothing to do only after this");
        }
        for avoid in targets {
            self.prog
                .conjuncts
                .push(Conjunct::Constraint(Constraint::NotUntil { avoid, until }));
        }
        self.note(start, "not before");
        Ok(true)
    }

    /// Whether another item of a noun-phrase list follows (`, the garage`, `and the lobby`).
    fn list_follows(&self) -> bool {
        matches!(self.word(0), "," | "and" | "or")
            && matches!(self.word(1), "the" | "a" | "an" | "my" | "any")
    }

    fn looks_like_np(&self) -> bool {
        let w = self.word(0);
        !w.is_empty()
            && w != ","
            && !ends_noun_phrase(w)
            && (!is_function_word(w)
                || matches!(
                    w,
                    "the"
                        | "a"
                        | "an"
                        | "any"
                        | "my"
                        | "your"
                        | "some"
                        | "it"
                        | "one"
                        | "that"
                        | "this"
                        | "these"
                        | "those"
                        | "another"
                        | "all"
                        | "each"
                        | "where"
                ))
    }

    /// `ignore the last thing ...`, `forget what I asked ...`.
    fn correction_clause(&mut self, start: usize) -> Result<bool> {
        if self.eat_any(&[
            &["ignore", "the", "last", "thing"],
            &["ignore", "the", "last", "one"],
            &["ignore", "the", "last", "part"],
            &["ignore", "the", "last", "step"],
            &["ignore", "that", "last", "part"],
            &["ignore", "that"],
            &["skip", "the", "last", "thing"],
            &["cancel", "the", "last", "thing"],
            &["scratch", "that"],
            &["cancel", "that"],
            &["never", "mind", "that"],
            &["never", "mind", "the", "last", "thing"],
        ]) {
            self.eat_any(&[
                &["i", "asked", "you", "to", "go", "to"],
                &["i", "asked", "you", "to", "visit"],
                &["i", "asked", "you", "to", "do"],
                &["i", "asked", "for"],
                &["i", "asked"],
                &["i", "said"],
                &["i", "mentioned"],
            ]);
            if self.groups.pop().is_none() {
                return self.refuse(start, "there is no earlier step to ignore");
            }
            self.cursor = self.groups.len();
            self.note(start, "removed the last step");
            return Ok(true);
        }
        if self.eat_any(&[
            &["forget", "what", "i", "asked", "for"],
            &["forget", "what", "i", "asked", "you", "to", "do"],
            &["forget", "what", "i", "asked"],
            &["forget", "what", "i", "said"],
            &["forget", "about", "that"],
            &["forget", "that"],
            &["forget", "everything"],
            &["forget", "all", "that"],
            &["forget", "it"],
            &["never", "mind"],
        ]) {
            let old = std::mem::take(&mut self.groups);
            self.replaced = Some(old);
            self.alternatives.clear();
            self.held = None;
            self.soft_me = None;
            self.cursor = 0;
            self.repeat_base = None;
            self.note(start, "discarded the task so far");
            return Ok(true);
        }
        Ok(false)
    }

    /// `do that 3 times`, `repeat that twice`.
    fn repeat_clause(&mut self, start: usize) -> Result<bool> {
        if !(self.eat_any(&[
            &["do", "that"],
            &["do", "this"],
            &["do", "it"],
            &["do", "all", "that"],
        ]) || self.eat_any(&[
            &["repeat", "that"],
            &["repeat", "this"],
            &["repeat", "it"],
            &["repeat"],
        ])) {
            return Ok(false);
        }
        let Some(n) = self.count_phrase_times() else {
            return self.refuse(start, "expected how many times (`3 times`, `twice`)");
        };
        self.eat(&["in", "total"]);
        self.eat(&["in", "a", "row"]);
        if self.groups.is_empty() {
            return self.refuse(start, "nothing to repeat");
        }
        let body: Vec<Item> = self.groups.drain(..).flat_map(|g| g.items).collect();
        for _ in 0..n {
            self.groups.push(Group {
                items: body.clone(),
            });
        }
        self.repeat_base = Some((0, n as usize));
        self.cursor = self.groups.len();
        self.note(start, format!("repeat the task so far {n} times"));
        Ok(true)
    }

    /// `3 times`, `twice`, `once`, `one time`.
    fn count_phrase_times(&mut self) -> Option<u32> {
        if self.at(&["once"]) && !matches!(self.word(1), "you" | "i" | "we" | "the") {
            self.pos += 1;
            return Some(1);
        }
        if self.eat(&["twice"]) {
            return Some(2);
        }
        if self.eat(&["thrice"]) {
            return Some(3);
        }
        let n = number(self.word(0))?;
        if matches!(self.word(1), "times" | "time") {
            self.pos += 2;
            return Some(n);
        }
        if matches!(self.word(1), "separate" | "different")
            && matches!(self.word(2), "times" | "occasions")
        {
            self.pos += 3;
            return Some(n);
        }
        None
    }

    /// Counting suffixes: `exactly once`, `at least 2 times`, `on at least 2 separate
    /// occasions`, `at most once`, `only once`.
    fn count_suffix(&mut self) -> Option<(CountKind, u32)> {
        let save = self.pos;
        self.eat(&["on"]);
        let kind = if self.eat(&["exactly"]) || self.eat(&["only"]) {
            CountKind::Exactly
        } else if self.eat_any(&[&["at", "least"], &["no", "fewer", "than"]]) {
            CountKind::AtLeast
        } else if self.eat_any(&[
            &["at", "most"],
            &["no", "more", "than"],
            &["not", "more", "than"],
        ]) {
            CountKind::AtMost
        } else if self.eat(&["more", "than"]) {
            CountKind::MoreThan
        } else {
            CountKind::Exactly
        };
        let explicit = self.pos > save;
        // "two or more times", "one or more than one time".
        let n_or = number(self.word(0))
            .filter(|_| !explicit && self.word(1) == "or")
            .filter(|_| matches!(self.word(2), "more" | "fewer" | "less"));
        if let Some(n) = n_or {
            let more = self.word(2) == "more";
            self.pos += 3;
            if self.eat(&["than"]) && number(self.word(0)).is_some() {
                self.pos += 1;
            }
            self.eat_any(&[&["times"], &["time"]]);
            return Some((
                if more {
                    CountKind::AtLeast
                } else {
                    CountKind::AtMost
                },
                n,
            ));
        }
        match self.count_phrase_times() {
            Some(n) if explicit || n >= 1 => {
                self.eat(&["only"]);
                // "at least once or more", "twice or more", "three times or fewer".
                // "two times at most", "once at least".
                let kind = if kind == CountKind::Exactly && self.eat(&["at", "most"]) {
                    CountKind::AtMost
                } else if kind == CountKind::Exactly && self.eat(&["at", "least"]) {
                    CountKind::AtLeast
                } else {
                    kind
                };
                // "twice, no more" / "once, no more, no less": exactly.
                if kind == CountKind::Exactly {
                    self.eat_any(&[
                        &[",", "no", "more", ",", "no", "less"],
                        &["no", "more", ",", "no", "less"],
                        &["no", "more", "no", "less"],
                        &[",", "no", "more"],
                        &["and", "no", "more"],
                        &["no", "more"],
                    ]);
                }
                let kind = if matches!(kind, CountKind::Exactly | CountKind::AtLeast)
                    && self.eat_any(&[&["or", "more"], &["or", "more", "times"]])
                {
                    self.eat_any(&[&["times"], &["time"]]);
                    CountKind::AtLeast
                } else if matches!(kind, CountKind::Exactly | CountKind::AtMost)
                    && self.eat_any(&[&["or", "fewer"], &["or", "less"]])
                {
                    self.eat_any(&[&["times"], &["time"]]);
                    CountKind::AtMost
                } else {
                    kind
                };
                Some((kind, n))
            }
            _ => {
                self.pos = save;
                None
            }
        }
    }

    // ----- statements -----

    /// Statements of fact: mention lists, the speaker's location, object locations.
    fn statement(&mut self, start: usize) -> Result<bool> {
        // "There is a cabinet, a television and a tree in this room."
        if self.eat_any(&[
            &["there", "is"],
            &["there", "are"],
            &["i", "have"],
            &["we", "have"],
        ]) {
            self.eat_any(&[
                &["a", "couple", "of", "things", "in", "this", "room"],
                &["a", "few", "things", "in", "this", "room"],
                &["some", "things", "in", "this", "room"],
                &["a", "couple", "of", "things"],
                &["a", "few", "things"],
                &["several", "things"],
                &["some", "things"],
            ]);
            self.eat(&[","]);
            let mut list = Vec::new();
            loop {
                let np = self.np(TOP)?;
                match np.kind {
                    NpKind::Entity(e) => list.push(e),
                    _ => return self.refuse(start, "expected the things that are there"),
                }
                self.skip_place_fillers();
                if self.at(&[",", "and"]) || self.at(&[","]) || self.at(&["and"]) {
                    let save = self.pos;
                    self.eat_any(&[&[",", "and"], &[","], &["and"]]);
                    if self.looks_like_np() && !self.starts_clause() {
                        continue;
                    }
                    self.pos = save;
                }
                break;
            }
            self.note(start, format!("{} things mentioned", list.len()));
            if list.len() > 1 || self.mentions.is_empty() {
                self.mentions = list;
            }
            return Ok(true);
        }
        // Speaker location.
        if self.eat_any(&[
            &["i", "am", "currently"],
            &["i", "am"],
            &["i", "will", "be"],
            &["i", "will", "meet", "you"],
            &["meet", "me"],
            &["i", "will", "wait"],
            &["i", "am", "waiting"],
        ]) {
            self.eat_any(&[
                &["standing"],
                &["sitting"],
                &["lying"],
                &["waiting"],
                &["seated"],
                &["right"],
                &["over", "there"],
            ]);
            if !self.eat_any(&[
                &["by"],
                &["at"],
                &["on"],
                &["in"],
                &["near"],
                &["next", "to"],
                &["beside"],
                &["close", "to"],
                &["in", "front", "of"],
                &["behind"],
            ]) {
                return self.refuse(start, "cannot map this statement about yourself");
            }
            let np = self.np(TOP)?;
            let NpKind::Entity(e) = np.kind else {
                return self.refuse(start, "expected a place");
            };
            self.prog.speaker = Some(e);
            self.note(start, "the speaker's location");
            return Ok(true);
        }
        // "I (think I) left my wallet on the kitchen counter."
        let save = self.pos;
        self.eat_any(&[&["i", "think"], &["i", "believe"]]);
        if self.eat_any(&[
            &["i", "left"],
            &["i", "put"],
            &["i", "placed"],
            &["i", "dropped"],
            &["i", "forgot"],
            &["i", "set"],
        ]) {
            let np = self.np(TOP)?;
            let NpKind::Entity(e) = np.kind else {
                return self.refuse(start, "expected an object");
            };
            if self.prog.entities[e].links.is_empty() {
                return self.refuse(start, "expected where the object is");
            }
            self.note(start, "where an object is");
            return Ok(true);
        }
        self.pos = save;
        // "You can find one on the table ...", "it is under the table ...".
        let subject = if self.eat_any(&[
            &["you", "can", "find", "one"],
            &["you", "will", "find", "one"],
            &["you", "can", "find", "them"],
        ]) {
            Some(self.last_indefinite.or(self.last_top))
        } else if self.eat_any(&[
            &["you", "can", "find", "it"],
            &["you", "will", "find", "it"],
            &["it", "is"],
            &["it", "should", "be"],
            &["it", "must", "be"],
            &["they", "are"],
        ]) {
            Some(self.last_top)
        } else {
            None
        };
        if let Some(subject) = subject {
            let Some(subject) = subject else {
                return self.refuse(start, "`it` refers to nothing mentioned before");
            };
            self.predicates(start, subject)?;
            return Ok(true);
        }
        // "the sofa is behind the pillar", "my cat is on the brown table".
        if self.looks_like_np() && !self.starts_clause() && self.np_then_is() {
            let np = self.np(NpOpts {
                modifiers: false,
                with: true,
                arg: false,
            })?;
            if !self.eat_any(&[&["is"], &["are"]]) {
                return self.refuse(start, "cannot map this statement");
            }
            let NpKind::Entity(e) = np.kind else {
                return self.refuse(start, "cannot map this statement");
            };
            self.predicates(start, e)?;
            return Ok(true);
        }
        if self.word(0) == "i" || self.word(0) == "we" {
            return self.refuse(start, "cannot map this statement to the task");
        }
        Ok(false)
    }

    /// Spatial predicates of a statement, added to `subject`: `behind the pillar and on
    /// the right side`, `at the same place`.
    fn predicates(&mut self, start: usize, subject: EntityId) -> Result<()> {
        self.eat_any(&[&["located"], &["placed"], &["sitting"], &["lying"]]);
        if self.eat_any(&[
            &["at", "the", "same", "place"],
            &["in", "the", "same", "place"],
            &["at", "the", "same", "spot"],
        ]) {
            let Some(source) = self.replaced_object() else {
                return self.refuse(start, "`the same place` refers to no earlier object");
            };
            let links = self.prog.entities[source].links.clone();
            self.prog.entities[subject].links.extend(links);
            self.note(start, "same place as the replaced object");
            return Ok(());
        }
        let mut any = false;
        let mut previous: Option<EntityId> = None;
        while let Some(link) = self.spatial_link(previous)? {
            previous = link.args.last().copied();
            self.prog.entities[subject].links.push(link);
            any = true;
            if !(self.at(&["and"]) && self.spatial_after(1)) {
                break;
            }
            self.pos += 1;
        }
        if !any {
            return self.refuse(start, "cannot map this statement (no spatial relation)");
        }
        self.last_top = Some(subject);
        self.note(start, "where an object is");
        Ok(())
    }

    fn replaced_object(&self) -> Option<EntityId> {
        let groups = self.replaced.as_ref()?;
        groups
            .iter()
            .rev()
            .flat_map(|g| g.items.iter().rev())
            .find_map(|item| match item {
                Item::Step(Step {
                    kind: StepKind::Pick(e),
                    ..
                }) => Some(*e),
                _ => None,
            })
    }

    fn replaced_dest(&self) -> Option<Dest> {
        let groups = self.replaced.as_ref()?;
        groups
            .iter()
            .rev()
            .flat_map(|g| g.items.iter().rev())
            .find_map(|item| match item {
                Item::Step(Step {
                    kind: StepKind::Release { dest, .. },
                    ..
                }) => Some(dest.clone()),
                _ => None,
            })
    }

    /// Whether a simple noun phrase followed by `is`/`are` starts here (no side effects).
    fn np_then_is(&self) -> bool {
        let mut k = 0;
        if matches!(
            self.word(0),
            "the" | "my" | "your" | "a" | "an" | "our" | "this" | "that"
        ) {
            k = 1;
        }
        let first = k;
        while !self.word(k).is_empty()
            && (!is_function_word(self.word(k)) || matches!(self.word(k), "with" | "of"))
        {
            k += 1;
        }
        k > first && matches!(self.word(k), "is" | "are")
    }

    fn skip_place_fillers(&mut self) {
        self.eat_any(&[
            &["in", "this", "room"],
            &["in", "the", "room"],
            &["around", "here", "somewhere"],
            &["around", "here"],
            &["somewhere", "around", "here"],
            &["somewhere"],
            &["here"],
            &["over", "there"],
            &["in", "here"],
        ]);
    }

    // ----- avoidance -----

    fn is_avoid_start(&self) -> bool {
        self.at(&["avoid"])
            || self.at(&["never"])
            || self.at(&["do", "not"])
            || self.at(&["not"])
            || self.at(&["try", "not", "to"])
            || self.at(&["stay", "away", "from"])
            || self.at(&["keep", "away", "from"])
            || self.at(&["stay", "clear", "of"])
            || self.at(&["steer", "clear", "of"])
            || self.at(&["watch", "out", "for"])
            || self.at(&["be", "careful", "of"])
            || self.at(&["without"])
            || self.at(&["you", "are", "not"])
            || self.at(&["you", "can", "never"])
            || self.at(&["you", "can", "not"])
            || self.at(&["you", "must", "not"])
            || self.at(&["you", "must", "avoid"])
            || self.at(&["you", "must", "never"])
            || self.at(&["you", "should", "not"])
            || self.at(&["you", "should", "avoid"])
            || self.at(&["always", "avoid"])
            || self.at(&["always", "stay", "away", "from"])
            || self.at(&["always", "keep", "away", "from"])
            || self.at(&["always", "stay", "clear", "of"])
    }

    /// Scope phrases before an avoidance.
    fn scope_prefix(&mut self) -> Result<Option<Scope>> {
        let start = self.pos;
        if self.eat_any(&[
            &["after", "going", "to"],
            &["after", "visiting"],
            &["after", "you", "visit"],
            &["after", "you", "have", "visited"],
            &["after", "you", "go", "to"],
            &["once", "you", "have", "visited"],
            &["once", "you", "have", "seen"],
            &["once", "you", "visit"],
            &["once", "you", "see"],
            &["if", "you", "visit"],
            &["if", "you", "go", "to"],
            &["when", "you", "visit"],
            &["after", "reaching"],
            &["after", "passing"],
        ]) {
            let np = self.np(TOP)?;
            let e = self.single_entity(start, np)?;
            // "if you visit the sofa you must avoid the television after that"
            return Ok(Some(Scope::After(e)));
        }
        if self.eat_any(&[&["during", "the"], &["on", "the"]]) {
            if let Some(n) = ordinal(self.word(0))
                && matches!(
                    self.word(1),
                    "time" | "round" | "repetition" | "loop" | "pass"
                )
            {
                self.pos += 2;
                return self.iteration_scope(start, n).map(Some);
            }
            self.pos = start;
        }
        if let Some(scope) = self.scope_while()? {
            return Ok(Some(scope));
        }
        Ok(None)
    }

    fn iteration_scope(&self, start: usize, n: usize) -> Result<Scope> {
        match self.repeat_base {
            Some((_, count)) if n != usize::MAX && n <= count => Ok(Scope::Iteration(n)),
            Some((_, count)) if n == usize::MAX => Ok(Scope::Iteration(count)),
            _ => self.refuse(start, "there is no such repetition"),
        }
    }

    /// `while returning`, `when you are going to X`, `while doing all this`.
    fn scope_while(&mut self) -> Result<Option<Scope>> {
        let start = self.pos;
        if self.eat_any(&[
            &["while", "doing", "all", "this"],
            &["while", "doing", "all", "that"],
            &["while", "doing", "this"],
            &["while", "doing", "that"],
            &["while", "you", "do", "this"],
            &["while", "you", "do", "all", "this"],
            &["at", "all", "times"],
            &["the", "whole", "time"],
            &["throughout"],
            &["ever"],
        ]) {
            return Ok(Some(Scope::Global));
        }
        if self.eat_any(&[
            &["when", "you", "are", "returning"],
            &["while", "you", "are", "returning"],
            &["when", "returning"],
            &["while", "returning"],
            &["on", "the", "way", "back"],
            &["on", "your", "way", "back"],
            &["when", "you", "return"],
            &["when", "you", "come", "back"],
            &["while", "carrying", "it"],
            &["while", "you", "carry", "it"],
        ]) {
            if self.eat(&["with"]) {
                let _ = self.np(NpOpts {
                    modifiers: false,
                    with: false,
                    arg: false,
                })?;
            }
            return Ok(Some(Scope::Returning));
        }
        if self.eat_any(&[
            &["when", "you", "are", "going", "to"],
            &["while", "you", "are", "going", "to"],
            &["when", "going", "to"],
            &["while", "going", "to"],
            &["on", "the", "way", "to"],
            &["on", "your", "way", "to"],
            &["when", "you", "go", "to"],
            &["while", "you", "go", "to"],
            &["while", "you", "head", "to"],
            &["as", "you", "go", "to"],
            &["while", "heading", "to"],
            &["when", "heading", "to"],
        ]) {
            let np = self.np(NpOpts {
                modifiers: true,
                with: true,
                arg: false,
            })?;
            let e = self.single_entity(start, np)?;
            return Ok(Some(Scope::GoingTo(e)));
        }
        if self.eat_any(&[
            &["once", "you", "have", "seen"],
            &["once", "you", "have", "visited"],
            &["once", "you", "see"],
            &["after", "you", "visit"],
            &["after", "visiting"],
            &["after", "going", "to"],
            &["after", "you", "have", "visited"],
        ]) {
            let np = self.np(TOP)?;
            let e = self.single_entity(start, np)?;
            return Ok(Some(Scope::After(e)));
        }
        if self.eat_any(&[&["during", "the"]]) {
            if let Some(n) = ordinal(self.word(0))
                && matches!(self.word(1), "time" | "round" | "repetition")
            {
                self.pos += 2;
                return self.iteration_scope(start, n).map(Some);
            }
            self.pos = start;
        }
        Ok(None)
    }

    fn avoid_clause(&mut self, start: usize, scope: Option<Scope>) -> Result<()> {
        // Negation and verb.
        let negated = self.eat_any(&[
            &["you", "are", "not", "permitted", "to"],
            &["you", "are", "not", "allowed", "to"],
            &["you", "can", "never"],
            &["you", "can", "not"],
            &["you", "must", "not"],
            &["you", "must", "never"],
            &["you", "should", "not"],
            &["you", "should", "never"],
            &["try", "not", "to"],
            &["do", "not", "ever"],
            &["do", "not"],
            &["never", "ever"],
            &["never"],
            &["not"],
            &["without"],
        ]);
        self.eat(&["you", "must"]);
        self.eat(&["you", "should"]);
        self.eat(&["always"]);
        let mut revisit = false;
        if negated {
            if self.eat_any(&[
                &["revisit"],
                &["visit", "again"],
                &["go", "back", "to"],
                &["return", "to"],
            ]) {
                revisit = true;
            } else if !self.avoid_verb() {
                return self.refuse(start, "cannot map what not to do");
            }
        } else if self.eat_any(&[
            &["avoid", "visiting"],
            &["avoid", "reaching"],
            &["avoid", "entering"],
            &["avoid", "approaching"],
            &["avoid", "going", "near"],
            &["avoid", "going", "close", "to"],
            &["avoid", "going", "to"],
            &["avoid", "passing", "by"],
            &["avoid", "passing", "near"],
            &["avoid", "hitting"],
            &["avoid", "touching"],
            &["avoid", "bumping", "into"],
            &["avoid"],
            &["stay", "away", "from"],
            &["keep", "away", "from"],
            &["stay", "clear", "of"],
            &["steer", "clear", "of"],
            &["watch", "out", "for"],
            &["be", "careful", "of"],
            &["you", "must", "avoid"],
            &["you", "should", "avoid"],
            &["always", "avoid"],
            &["always", "stay", "away", "from"],
            &["always", "keep", "away", "from"],
            &["always", "stay", "clear", "of"],
        ]) {
        } else {
            return self.refuse(start, "cannot map what to avoid");
        }
        if revisit {
            let np = self.np(TOP)?;
            let list = self.entities_of(start, np)?;
            for e in list {
                // "visit X three times and never revisit it again": no visit beyond
                // the ones asked for.
                let asked = self.asked_visits(e);
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::AtMost(e, asked)));
            }
            self.note(start, "visit each at most once");
            return Ok(());
        }
        self.avoid_targets(start, scope)
    }

    /// How many visits of `e` the task asks for (a visit count, else one).
    fn asked_visits(&self, e: EntityId) -> u32 {
        self.prog
            .conjuncts
            .iter()
            .filter_map(|c| match c {
                Conjunct::Constraint(Constraint::Exactly(x, n) | Constraint::AtLeast(x, n))
                    if *x == e =>
                {
                    Some(*n)
                }
                _ => None,
            })
            .max()
            .unwrap_or(1)
    }

    fn avoid_verb(&mut self) -> bool {
        self.eat_any(&[
            &["go", "anywhere", "near"],
            &["go", "as", "close", "as"],
            &["go", "close", "to"],
            &["go", "near"],
            &["go", "to"],
            &["go", "by"],
            &["go", "past"],
            &["go", "through"],
            &["go", "into"],
            &["go", "in"],
            &["get", "close", "to"],
            &["get", "near"],
            &["come", "near"],
            &["come", "close", "to"],
            &["pass", "by"],
            &["pass", "near"],
            &["pass", "close", "to"],
            &["pass", "through"],
            &["pass"],
            &["going", "near"],
            &["going", "close", "to"],
            &["going", "to"],
            &["going", "by"],
            &["going", "past"],
            &["going", "through"],
            &["passing", "by"],
            &["passing", "through"],
            &["passing", "near"],
            &["passing"],
            &["visiting"],
            &["visit"],
            &["enter"],
            &["entering"],
            &["hit"],
            &["hitting"],
            &["touch"],
            &["touching"],
            &["bump", "into"],
            &["run", "into"],
            &["approach"],
            &["approaching"],
            &["reach"],
            &["navigate", "to"],
            &["move", "to"],
            &["stop", "by"],
            &["head", "to"],
            &["walk", "to"],
            &["walk", "by"],
            &["walk", "past"],
            &["walk", "through"],
            &["walking", "by"],
            &["walking", "past"],
            &["walking", "through"],
        ])
    }

    fn avoid_targets(&mut self, start: usize, scope: Option<Scope>) -> Result<()> {
        // "do not visit X or Y": neither (a negated `or` list avoids every item).
        let np = self.np_list(TOP, true)?;
        let mut targets = Vec::new();
        for np in np.items {
            targets.extend(self.entities_of(start, np)?);
        }
        self.frame = Some(Frame::Avoid);
        // "do not visit X without visiting Y (first)": not X until Y.
        let negated_start = matches!(
            self.toks[start].text.as_str(),
            "do" | "not" | "never" | "you"
        );
        if scope.is_none()
            && negated_start
            && self.at(&["without"])
            && matches!(
                self.word(1),
                "visiting" | "going" | "first" | "passing" | "seeing"
            )
        {
            self.pos += 1;
            self.eat(&["first"]);
            if !(self.eat_any(&[
                &["visiting"],
                &["going", "to"],
                &["passing", "by"],
                &["seeing"],
            ])) {
                return self.refuse(start, "cannot map what must come first");
            }
            let np = self.np(TOP)?;
            let until = self.single_entity(start, np)?;
            self.eat_any(&[&["first"], &["before"], &["beforehand"]]);
            for &t in &targets {
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::NotUntil {
                        avoid: t,
                        until,
                    }));
            }
            self.note(start, "not before");
            return Ok(());
        }
        // "never visit X fewer than three times": at least that many;
        // "never visit X more than once": at most that many.
        let bound: Option<fn(EntityId, u32) -> Constraint> =
            if self.at(&["less", "than"]) || self.at(&["fewer", "than"]) {
                Some(Constraint::AtLeast)
            } else if self.at(&["more", "than"]) {
                Some(Constraint::AtMost)
            } else {
                None
            };
        if scope.is_none()
            && let Some(bound) = bound
        {
            let save = self.pos;
            self.pos += 2;
            let Some(n) = self.count_phrase_times() else {
                self.pos = save;
                return self.refuse(start, "cannot map this count");
            };
            for &t in &targets {
                self.prog.conjuncts.push(Conjunct::Constraint(bound(t, n)));
            }
            self.note(start, "visit count");
            return Ok(());
        }
        // "do not go to X until Y", "do not visit X before Y".
        let save_costs = self.pos;
        self.eat(&["at", "all", "costs"]);
        if !self.at_any_from(0, &[&["until"], &["till"], &["before"], &["unless"]]) {
            self.pos = save_costs;
        }
        if scope.is_none() && self.eat_any(&[&["until"], &["till"], &["before"], &["unless"]]) {
            self.eat_any(&[
                &["you", "have", "visited"],
                &["you", "have", "been", "to"],
                &["you", "have", "reached"],
                &["you", "have", "gone", "to"],
                &["you", "have", "seen"],
                &["you", "visit"],
                &["you", "go", "to"],
                &["you", "get", "to"],
                &["you", "arrive", "at"],
                &["you", "see"],
                &["you", "observe"],
                &["you", "move", "to"],
                &["you", "reach"],
                &["after", "visiting"],
                &["visiting"],
                &["reaching"],
                &["going", "to"],
            ]);
            let np = self.np(TOP)?;
            let until = self.single_entity(start, np)?;
            self.eat_any(&[&["first"], &["is", "visited"], &["has", "been", "visited"]]);
            if self.at_any_from(0, &[&["happens"], &["has"], &["is"], &["occurs"]]) {
                return self.refuse(start, "cannot map this event");
            }
            for &t in &targets {
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::NotUntil {
                        avoid: t,
                        until,
                    }));
            }
            self.note(start, "not before");
            return Ok(());
        }
        let explicit = scope.is_some();
        let mut scope = match scope {
            Some(s) => s,
            None => {
                self.eat(&[","]);
                let s = self.scope_while()?;
                s.unwrap_or(if self.toks[start].text == "without" {
                    Scope::Clause
                } else {
                    Scope::Global
                })
            }
        };
        // "... you must not go to Y after that": avoided once the previous step is done.
        // "do not visit the kitchen again": no visit beyond the ones already asked for.
        if !explicit
            && scope == Scope::Global
            && self.at_any_from(0, &[&["again"], &["any", "more"], &["anymore"]])
        {
            let visited = self.visited();
            if !targets.iter().all(|t| visited.contains(t)) {
                return self.refuse(start, "`again` about a place not visited before");
            }
            self.eat_any(&[&["again"], &["any", "more"], &["anymore"]]);
            for &e in &targets {
                let asked = self.asked_visits(e);
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::AtMost(e, asked)));
            }
            self.note(start, "no more visits");
            return Ok(());
        }
        let afterwards = self.eat_any(&[
            &["after", "that"],
            &["afterwards"],
            &["afterward"],
            &["from", "then", "on"],
            &["from", "now", "on"],
        ]);
        self.eat_any(&[
            &["at", "all", "costs"],
            &["at", "any", "time"],
            &["at", "all", "times"],
            &["ever"],
            &["forever"],
        ]);
        if afterwards && !explicit && scope == Scope::Global {
            let Some(trigger) = self.last_visit_target() else {
                return self.refuse(start, "nothing before this to avoid things after");
            };
            scope = Scope::After(trigger);
        }
        if scope == Scope::Global {
            // Avoiding for the whole task a place that a later step visits is never what
            // is meant ("keep away from X and then visit X"): refuse rather than plan
            // the contradiction. (Avoiding a place already visited stays a contradiction
            // the planner reports.)
            let visited = self.visited();
            self.pending_avoid
                .push((self.span_from(start), targets.clone(), visited));
        }
        self.apply_avoid(start, &targets, scope)
    }

    fn apply_avoid(&mut self, start: usize, targets: &[EntityId], scope: Scope) -> Result<()> {
        match scope {
            Scope::Global => {
                for &t in targets {
                    self.prog
                        .conjuncts
                        .push(Conjunct::Constraint(Constraint::Avoid(t)));
                }
                self.note(start, "avoid throughout");
            }
            Scope::After(trigger) => {
                for &t in targets {
                    self.prog
                        .conjuncts
                        .push(Conjunct::Constraint(Constraint::AvoidAfter {
                            trigger,
                            avoid: t,
                        }));
                }
                self.note(start, "avoid after the trigger");
            }
            Scope::Clause => {
                // "Without passing X, head to Y": the clause after the comma.
                let next = self.pos + 1;
                let leading = self.groups.is_empty()
                    || (self.at(&[","])
                        && self
                            .toks
                            .get(next)
                            .is_some_and(|t| !matches!(t.text.as_str(), "then" | "and" | "but")));
                if leading && self.toks[start].text == "without" {
                    self.pending_clause_avoid = Some((start, targets.to_vec()));
                    self.note(start, "avoid on the way");
                    return Ok(());
                }
                let Some(group) = self.groups.last_mut() else {
                    return self.refuse(start, "nothing to scope this avoidance to");
                };
                for_each_visit(&mut group.items, &mut |s| {
                    s.avoid.extend_from_slice(targets)
                });
                self.note(start, "avoid on the way");
            }
            Scope::GoingTo(target) => {
                let mut found = false;
                for group in self.groups.iter_mut().rev() {
                    for_each_visit_rev(&mut group.items, &mut |s| {
                        if !found
                            && matches!(s.kind, StepKind::Visit { target: t, .. } if t == target)
                        {
                            s.avoid.extend_from_slice(targets);
                            found = true;
                        }
                    });
                    if found {
                        break;
                    }
                }
                if !found {
                    // "never go near the cat while you go to the laptop": the scope names
                    // the step itself.
                    let step = Item::Step(Step {
                        kind: StepKind::Visit {
                            target,
                            except: vec![],
                        },
                        avoid: targets.to_vec(),
                    });
                    let ctx = Ctx {
                        link: LinkKind::Then,
                        position: Position::Next,
                        correction: false,
                        start,
                    };
                    self.add_group(ctx, vec![step])?;
                }
                self.note(start, "avoid on the way to a step");
            }
            Scope::Returning => {
                let mut found = false;
                let mut after_release = false;
                for group in self.groups.iter_mut().rev() {
                    for_each_step_rev(&mut group.items, &mut |s| {
                        if found {
                            return;
                        }
                        match s.kind {
                            StepKind::Release { .. } => after_release = true,
                            StepKind::Visit { .. } | StepKind::VisitSpeaker(_) if after_release => {
                                s.avoid.extend_from_slice(targets);
                                found = true;
                            }
                            _ => {}
                        }
                    });
                    if found {
                        break;
                    }
                }
                if !found {
                    return self
                        .refuse(start, "there is no return trip to scope this avoidance to");
                }
                self.note(start, "avoid while carrying the object back");
            }
            Scope::Iteration(n) => {
                let Some((base, _)) = self.repeat_base else {
                    return self.refuse(start, "there is no repetition");
                };
                let Some(group) = self.groups.get_mut(base + n - 1) else {
                    return self.refuse(start, "there is no such repetition");
                };
                for_each_visit(&mut group.items, &mut |s| {
                    s.avoid.extend_from_slice(targets)
                });
                self.note(start, "avoid during one repetition");
            }
        }
        Ok(())
    }

    // ----- navigation -----

    fn nav_verb(&mut self) -> bool {
        let matched = self.eat_any(&[
            &["go", "as", "close", "as", "you", "can", "to"],
            &["make", "your", "way", "to"],
            &["make", "your", "way", "over", "to"],
            &["find", "your", "way", "to"],
            &["go", "either", "to"],
            &["go", "over", "to"],
            &["walk", "over", "to"],
            &["head", "over", "to"],
            &["come", "over", "to"],
            &["run", "over", "to"],
            &["drive", "over", "to"],
            &["move", "over", "to"],
            &["swing", "by"],
            &["drop", "by"],
            &["go", "as", "close", "as", "possible", "to"],
            &["get", "as", "close", "as", "you", "can", "to"],
            &["go", "and", "stand", "by"],
            &["go", "and", "stand", "next", "to"],
            &["go", "stand", "by"],
            &["go", "stand", "next", "to"],
            &["go", "stand", "near"],
            &["stand", "by"],
            &["stand", "next", "to"],
            &["stand", "near"],
            &["go", "and", "visit"],
            &["go", "visit"],
            &["go", "and", "find"],
            &["go", "find"],
            &["go", "and", "check"],
            &["go", "check"],
            &["go", "back", "to"],
            &["come", "back", "to"],
            &["get", "back", "to"],
            &["head", "back", "to"],
            &["walk", "back", "to"],
            &["return", "back", "to"],
            &["return", "to"],
            &["head", "to"],
            &["head", "towards"],
            &["head", "toward"],
            &["go", "towards"],
            &["go", "toward"],
            &["go", "to"],
            &["go", "by"],
            &["go", "near"],
            &["go", "past"],
            &["go", "through"],
            &["stop", "by"],
            &["stop", "at"],
            &["pass", "by"],
            &["pass", "through"],
            &["walk", "to"],
            &["walk", "by"],
            &["drive", "to"],
            &["navigate", "to"],
            &["navigate", "towards"],
            &["move", "to"],
            &["move", "towards"],
            &["move", "toward"],
            &["get", "to"],
            &["proceed", "to"],
            &["travel", "to"],
            &["run", "to"],
            &["come", "to"],
            &["look", "for"],
            &["search", "for"],
            &["check", "out"],
            &["visit"],
            &["find"],
            &["locate"],
            &["check"],
            &["reach"],
            &["approach"],
        ]);
        if matched {
            return true;
        }
        // "go from A to B", "go the cabinet" (a dropped "to").
        if self.at(&["go", "from"]) || self.at(&["navigate", "from"]) || self.at(&["move", "from"])
        {
            self.pos += 1;
            return true;
        }
        if self.at(&["go"]) && matches!(self.word(1), "the" | "a" | "an" | "any") {
            self.pos += 1;
            return true;
        }
        false
    }

    fn visit_clause(&mut self, ctx: Ctx) -> Result<()> {
        self.frame = Some(Frame::Visit);
        // "go from A to B"
        if self.eat(&["from"]) {
            let a = self.np(TOP)?;
            if !self.eat(&["to"]) {
                return self.refuse(ctx.start, "expected `to` after `from ...`");
            }
            let b = self.np(TOP)?;
            let a = self.single_entity(ctx.start, a)?;
            let b = self.single_entity(ctx.start, b)?;
            return self.add_group(ctx, vec![visit(a), visit(b)]);
        }
        // "visit these things in the following order: ..."
        if self.eat_any(&[
            &["these", "things", "in", "the", "following", "order"],
            &["these", "places", "in", "the", "following", "order"],
            &["these", "locations", "in", "the", "following", "order"],
            &["the", "following", "in", "this", "order"],
            &["the", "following", "places", "in", "order"],
        ]) {
            self.eat(&[","]);
            let list = self.np_list(TOP, false)?;
            let mut items = Vec::new();
            for np in list.items {
                items.extend(self.visit_items(ctx.start, np)?);
            }
            return self.add_group(ctx, items);
        }
        self.visit_targets(ctx)
    }

    fn visit_targets(&mut self, ctx: Ctx) -> Result<()> {
        self.frame = Some(Frame::Visit);
        let list = self.np_list(TOP, true)?;
        self.refuse_universal(&list)?;
        self.skip_place_fillers();
        // ", in any order", ", in that order", ", exactly twice".
        if self.at(&[","])
            && (self.at_any_from(1, ORDER_PHRASES) || self.at_any_from(1, COUNT_STARTS))
        {
            self.pos += 1;
        }
        // "go to A, B and then C": an enumeration that ends in `then` is a sequence.
        let enumerated_then = list.items.len() >= 2
            && !list.or
            && (self.at(&["and", "then"]) || self.at(&["then"]) || self.at(&[",", "then"]));
        // Count suffix: "exactly once", "at least 2 times".
        if let Some((kind, n)) = self.count_suffix() {
            let mut entities = Vec::new();
            let mut backref = false;
            for np in &list.items {
                backref |= matches!(np.kind, NpKind::List(_));
                entities.extend(self.entities_of(ctx.start, np.clone())?);
            }
            for &e in &entities {
                let c = match kind {
                    CountKind::Exactly => Constraint::Exactly(e, n),
                    CountKind::AtLeast => Constraint::AtLeast(e, n),
                    CountKind::AtMost => Constraint::AtMost(e, n),
                    CountKind::MoreThan => Constraint::AtLeast(e, n + 1),
                };
                self.prog.conjuncts.push(Conjunct::Constraint(c));
            }
            self.note(ctx.start, "visit count");
            if kind == CountKind::AtMost || backref {
                return Ok(());
            }
            let items = entities.into_iter().map(visit).collect();
            return self.add_group(ctx, vec![unordered_or_single(items)]);
        }
        let mut strict_pairs = false;
        let order = if self.eat_any(&[
            &["in", "that", "exact", "order"],
            &["in", "this", "exact", "order"],
            &["in", "exactly", "that", "order"],
            &["in", "exactly", "this", "order"],
            &["in", "the", "exact", "order"],
            &["in", "exactly", "the", "order"],
            &["in", "that", "specific", "order"],
            &["in", "this", "specific", "order"],
            &["in", "that", "strict", "order"],
            &["strictly", "in", "that", "order"],
        ]) {
            strict_pairs = true;
            Order::Sequence
        } else if self.eat_any(&[
            &["in", "that", "order"],
            &["in", "this", "order"],
            &["in", "order"],
            &["in", "the", "given", "order"],
            &["in", "the", "order", "given"],
            &["in", "sequence"],
            &["one", "after", "the", "other"],
            &["one", "after", "another"],
            &["respectively"],
            &["sequentially"],
            &["consecutively"],
            &["in", "succession"],
        ]) || enumerated_then
        {
            Order::Sequence
        } else {
            self.eat_any(&[
                &["in", "any", "order"],
                &["in", "whatever", "order"],
                &["in", "any", "order", "you", "like"],
                &["in", "whatever", "order", "you", "like"],
                &["in", "no", "particular", "order"],
                &["in", "no", "specific", "order"],
                &["in", "an", "arbitrary", "order"],
                &["in", "arbitrary", "order"],
            ]);
            Order::Any
        };
        let mut alternatives = Vec::new();
        for np in list.items {
            alternatives.push(self.visit_items(ctx.start, np)?);
        }
        let items = if list.or {
            vec![Item::Choice(alternatives)]
        } else if order == Order::Sequence || alternatives.len() == 1 {
            alternatives.into_iter().flatten().collect()
        } else {
            vec![Item::Unordered(alternatives)]
        };
        if strict_pairs {
            let mut targets: Vec<EntityId> = items
                .iter()
                .filter_map(|i| match i {
                    Item::Step(Step {
                        kind: StepKind::Visit { target, .. },
                        ..
                    }) => Some(*target),
                    _ => None,
                })
                .collect();
            // "go to A, then B, then C, in that exact order": the order covers the
            // earlier clauses too (which must be plain visits in sequence).
            if targets.len() < 2 {
                let mut earlier = Vec::new();
                for g in &self.groups {
                    for item in &g.items {
                        match item {
                            Item::Step(Step {
                                kind: StepKind::Visit { target, .. },
                                ..
                            }) => earlier.push(*target),
                            _ => {
                                return self.refuse(
                                    ctx.start,
                                    "an exact order over steps that are not plain visits in sequence",
                                );
                            }
                        }
                    }
                }
                if earlier.is_empty() {
                    return self.refuse(ctx.start, "an exact order needs at least two places");
                }
                earlier.extend(targets);
                targets = earlier;
            }
            for pair in targets.windows(2) {
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::NotUntil {
                        avoid: pair[1],
                        until: pair[0],
                    }));
            }
        }
        // "but only after X", "only after visiting X" (not "only after that", a connector).
        let connector_next =
            self.at(&["only", "after", "that"]) || self.at(&["only", "after", "this"]);
        if !connector_next
            && self.eat_any(&[
                &["but", "only", "after", "visiting"],
                &["but", "only", "after", "going", "to"],
                &["but", "only", "after"],
                &["only", "after", "visiting"],
                &["only", "after", "going", "to"],
                &["only", "after", "you", "visit"],
                &["only", "after", "you", "have", "visited"],
                &["only", "after"],
            ])
        {
            let np = self.np(TOP)?;
            if self.list_follows() {
                return self.refuse(ctx.start, "`only after` several places: say their order");
            }
            let until = self.single_entity(ctx.start, np)?;
            for t in first_targets(&items) {
                self.prog
                    .conjuncts
                    .push(Conjunct::Constraint(Constraint::NotUntil {
                        avoid: t,
                        until,
                    }));
            }
        }
        let first = self.groups.len();
        self.add_group(ctx, items)?;
        // "without going near X" attaches to this clause.
        if self.at(&["without"])
            || self.at(&["while", "avoiding"])
            || self.at(&["avoiding"])
            || self.at(&["while", "staying", "away", "from"])
            || self.at(&["while", "keeping", "away", "from"])
            || self.at(&["staying", "away", "from"])
            || self.at(&["keeping", "away", "from"])
        {
            let s = self.pos;
            self.eat_any(&[
                &["while", "avoiding"],
                &["avoiding"],
                &["while", "staying", "away", "from"],
                &["while", "keeping", "away", "from"],
                &["staying", "away", "from"],
                &["keeping", "away", "from"],
            ]);
            if self.toks[s].text != "without" {
                let np = self.np_list(TOP, false)?;
                let mut targets = Vec::new();
                for np in np.items {
                    targets.extend(self.entities_of(s, np)?);
                }
                return self.apply_avoid(s, &targets, Scope::Clause);
            }
            self.pos += 1;
            if !self.avoid_verb() {
                return self.refuse(s, "cannot map what to avoid");
            }
            let np = self.np_list(TOP, false)?;
            let mut targets = Vec::new();
            for np in np.items {
                targets.extend(self.entities_of(s, np)?);
            }
            let _ = first;
            return self.apply_avoid(s, &targets, Scope::Clause);
        }
        Ok(())
    }

    fn visit_items(&mut self, start: usize, np: Np) -> Result<Vec<Item>> {
        match np.kind {
            NpKind::Entity(e) => {
                let n = np.count.unwrap_or(1).max(1);
                Ok((0..n).map(|_| visit_except(e, np.except.clone())).collect())
            }
            NpKind::List(list) => Ok(vec![unordered_or_single(
                list.into_iter().map(visit).collect(),
            )]),
            NpKind::Speaker => {
                let _ = start;
                Ok(vec![visit_dest(Dest::Speaker(np.span))])
            }
        }
    }

    // ----- pick and place -----

    fn pick_or_deliver(&mut self, ctx: Ctx, verb: PickVerb) -> Result<()> {
        let start = ctx.start;
        let mut to_me = false;
        if self.eat(&["me"]) || self.eat(&["for", "me"]) {
            to_me = true;
        }
        let list = self.np_list(TOP, false)?;
        self.refuse_universal(&list)?;
        if verb == PickVerb::PickUpLater
            && !self.eat(&["up"])
            && self.toks[self.pos - 1].text != "up"
        {
            return self.refuse(start, "expected `pick up`");
        }
        self.eat(&["up"]);
        if self.eat(&["for", "me"]) {
            to_me = true;
        }
        self.eat_any(&[&["with", "you"], &["along"]]);
        // "take X to Y" is a delivery.
        if let Some(dest) = self.destination(start)? {
            return self.deliver_items(ctx, list, dest);
        }
        self.frame = Some(Frame::Pick);
        let mut items = Vec::new();
        let mut picked = None;
        for np in list.items {
            let e = self.single_entity(start, np)?;
            items.push(visit(e));
            items.push(step(StepKind::Pick(e)));
            picked = Some(e);
        }
        self.held = picked;
        if let Some(e) = picked
            && (to_me || verb == PickVerb::Get)
        {
            let span = self.span_from(start);
            self.soft_me = Some((e, span));
        }
        self.note(start, "pick up");
        self.add_group(ctx, items)
    }

    fn throw_clause(&mut self, ctx: Ctx) -> Result<()> {
        let start = ctx.start;
        self.eat_any(&[
            &["throw", "away"],
            &["throw", "out"],
            &["toss", "away"],
            &["toss", "out"],
            &["dispose", "of"],
            &["get", "rid", "of"],
            &["discard"],
            &["throw"],
            &["toss"],
        ]);
        let list = self.np_list(TOP, false)?;
        self.eat_any(&[&["away"], &["out"]]);
        self.eat_any(&[
            &["in", "the", "trash"],
            &["in", "the", "garbage"],
            &["in", "the", "bin"],
        ]);
        let trash = self.trash_entity(start);
        self.deliver_items(ctx, list, Dest::Entity(trash))
    }

    fn trash_entity(&mut self, start: usize) -> EntityId {
        let existing = self.prog.entities.iter().position(|e| {
            let n = e.name();
            e.links.is_empty()
                && matches!(
                    n.as_str(),
                    "trash_bin"
                        | "trash_can"
                        | "trash"
                        | "dustbin"
                        | "garbage_can"
                        | "garbage_bin"
                        | "waste_bin"
                        | "bin"
                        | "wastebasket"
                        | "trashcan"
                )
        });
        existing.unwrap_or_else(|| {
            let span = self.span_from(start);
            self.new_entity(vec!["trash".into(), "bin".into()], 0, span, false)
        })
    }

    fn fill_clause(&mut self, ctx: Ctx) -> Result<()> {
        let start = ctx.start;
        let container = self.np(NpOpts {
            modifiers: true,
            with: false,
            arg: false,
        })?;
        if !self.eat(&["with"]) {
            return self.refuse(start, "expected `fill X with Y`");
        }
        let content = self.np(TOP)?;
        let dest = self.single_entity(start, container)?;
        let list = NpList {
            items: vec![content],
            or: false,
        };
        self.deliver_items(ctx, list, Dest::Entity(dest))
    }

    fn deliver_clause(&mut self, ctx: Ctx, verb: &str) -> Result<()> {
        let start = ctx.start;
        let mut dest = None;
        // "bring me X", "give me X"
        if self.eat(&["me"]) {
            dest = Some(Dest::Speaker(self.span_from(self.pos - 1)));
        }
        if verb == "move" && self.at(&["to"]) {
            return self.refuse(start, "unexpected `move to` here");
        }
        let list = self.np_list(TOP, false)?;
        self.refuse_universal(&list)?;
        self.eat_any(&[&["back"], &["over"], &["off"], &["down"]]);
        if dest.is_none() {
            dest = self.destination(start)?;
        }
        // "bring it the cabinet": a pronoun object followed directly by the destination.
        if dest.is_none() && self.looks_like_np() && !self.starts_clause() {
            let np = self.np(TOP)?;
            dest = Some(self.dest_of(start, np)?);
        }
        if dest.is_none() && list.items.len() == 1 {
            dest = self.reinterpret_destination(&list.items[0]);
        }
        // "put the bottle in the bin and the can on the counter": each object has its own
        // destination.
        if dest.is_none()
            && list.items.len() > 1
            && list
                .items
                .iter()
                .all(|np| self.destination_link(np).is_some())
        {
            let dests: Vec<Dest> = list
                .items
                .iter()
                .filter_map(|np| self.reinterpret_destination(np))
                .collect();
            if dests.len() != list.items.len() {
                return self.refuse(start, "where should each go? (say it once per object)");
            }
            return self.deliver_each(ctx, list, dests);
        }
        if dest.is_none()
            && list.items.len() > 1
            && let Some(last) = list.items.last()
        {
            dest = self.reinterpret_destination(last);
        }
        let dest = match dest {
            Some(d) => d,
            None if self.replaced.is_some() && self.eat(&["instead"]) => match self.replaced_dest()
            {
                Some(d) => d,
                None => return self.refuse(start, "no destination to reuse"),
            },
            None if self.replaced.is_some() && self.at_instead_later() => {
                match self.replaced_dest() {
                    Some(d) => d,
                    None => return self.refuse(start, "no destination to reuse"),
                }
            }
            None if matches!(verb, "bring" | "give" | "hand" | "deliver") => {
                Dest::Speaker(self.span_from(start))
            }
            None => return self.refuse(start, "where should it go? (no destination)"),
        };
        self.eat(&["instead"]);
        self.deliver_items(ctx, list, dest)
    }

    /// `visit every chair`, `bring each cup`: a referent names one object, so visiting or
    /// carrying all of them cannot be said as one step (avoiding every door can; `each
    /// landmark` refers back to the places named before).
    fn refuse_universal(&self, list: &NpList) -> Result<()> {
        for np in &list.items {
            if !matches!(np.kind, NpKind::Entity(_)) {
                continue;
            }
            let universal = self.toks.iter().position(|t| {
                np.span.start <= t.span.start
                    && t.span.end <= np.span.end
                    && matches!(t.text.as_str(), "every" | "each")
            });
            if let Some(i) = universal {
                return self.refuse(
                    i,
                    "`every`/`each`: one step reaches only one of them; name them one by one",
                );
            }
        }
        Ok(())
    }

    fn at_instead_later(&self) -> bool {
        (self.pos..self.end).any(|i| self.toks[i].text == "instead")
    }

    /// `to Y`, `on Y`, `in Y`, `at Y`, `to me`, `over to Y`, `back to Y`.
    fn destination(&mut self, start: usize) -> Result<Option<Dest>> {
        self.eat_any(&[&["back"], &["over"], &["off"], &["down"]]);
        if self.eat_any(&[&["to", "me"], &["for", "me"]]) {
            if self.toks[self.pos - 2].text == "for" {
                return Ok(None);
            }
            return Ok(Some(Dest::Speaker(self.span_from(self.pos - 1))));
        }
        if self.eat_any(&[
            &["over", "to"],
            &["back", "to"],
            &["to"],
            &["on", "top", "of"],
            &["on"],
            &["in"],
            &["inside"],
            &["at"],
            &["next", "to"],
            &["beside"],
            &["by"],
            &["near"],
            &["under"],
            &["below"],
        ]) {
            if self.eat(&["me"]) {
                return Ok(Some(Dest::Speaker(self.span_from(self.pos - 1))));
            }
            let np = self.np(TOP)?;
            return self.dest_of(start, np).map(Some);
        }
        Ok(None)
    }

    fn dest_of(&mut self, start: usize, np: Np) -> Result<Dest> {
        match np.kind {
            NpKind::Speaker => Ok(Dest::Speaker(np.span)),
            _ => Ok(Dest::Entity(self.single_entity(start, np)?)),
        }
    }

    /// The place that an object's last own `on`/`in`/`next to` phrase names, when that
    /// phrase can be read as where to put the object instead.
    fn destination_link(&self, np: &Np) -> Option<EntityId> {
        let NpKind::Entity(e) = np.kind else {
            return None;
        };
        let last = self.prog.entities[e].links.last()?;
        if last.args.len() != 1
            || !matches!(last.comparator, Comparator::IsAbove | Comparator::IsNextTo)
            || np.own_links == 0
        {
            return None;
        }
        let dest = last.args[0];
        // "put the can from the table in the fridge": the phrase nests to the right
        // (the table in the fridge), so which part is the destination is unclear.
        let nested = &self.prog.entities[dest];
        if !nested.links.is_empty() && nested.span.start >= np.span.start {
            return None;
        }
        Some(dest)
    }

    /// `put the apple on the macbook`: the object's last spatial modifier was really the
    /// destination.
    fn reinterpret_destination(&mut self, np: &Np) -> Option<Dest> {
        let dest = self.destination_link(np)?;
        if let NpKind::Entity(e) = np.kind {
            self.prog.entities[e].links.pop();
        }
        Some(Dest::Entity(dest))
    }

    fn deliver_items(&mut self, ctx: Ctx, list: NpList, dest: Dest) -> Result<()> {
        let dests = vec![dest; list.items.len()];
        self.deliver_each(ctx, list, dests)
    }

    /// Carries each object of `list` to its destination in `dests` (one per object).
    fn deliver_each(&mut self, ctx: Ctx, list: NpList, dests: Vec<Dest>) -> Result<()> {
        let start = ctx.start;
        self.frame = Some(Frame::Deliver);
        let Some(last_dest) = dests.last().cloned() else {
            return self.refuse(start, "expected an object to carry");
        };
        let mut groups = Vec::new();
        for (np, dest) in list.items.into_iter().zip(dests) {
            let count = np.count.unwrap_or(1).max(1);
            let object = match np.kind {
                NpKind::Entity(e) => e,
                _ => return self.refuse(start, "expected an object to carry"),
            };
            let held = self.held == Some(object);
            let mut one = Vec::new();
            for i in 0..count {
                if !(held && i == 0) {
                    one.push(visit(object));
                    one.push(step(StepKind::Pick(object)));
                }
                one.push(visit_dest(dest.clone()));
                one.push(step(StepKind::Release {
                    object,
                    dest: dest.clone(),
                }));
            }
            groups.push(one);
        }
        self.held = None;
        self.soft_me = None;
        self.last_dest = Some(last_dest);
        self.note(start, "carry and release");
        let items = if groups.len() == 1 {
            groups.pop().unwrap_or_default()
        } else if list.or {
            vec![Item::Choice(groups)]
        } else {
            vec![Item::Unordered(groups)]
        };
        self.add_group(ctx, items)
    }

    // ----- sequence bookkeeping -----

    fn add_group(&mut self, ctx: Ctx, items: Vec<Item>) -> Result<()> {
        match ctx.link {
            LinkKind::Conj => self.finish_sequence(),
            LinkKind::Alt => {
                let current = std::mem::take(&mut self.groups);
                if current.is_empty() {
                    return self.refuse(ctx.start, "`or` with nothing before it");
                }
                self.alternatives.push(current);
                self.cursor = 0;
                self.repeat_base = None;
            }
            LinkKind::Then | LinkKind::ThenStrict => {}
        }
        if ctx.link == LinkKind::ThenStrict
            && let (Some(prev), Some(next)) = (
                self.last_visit_target(),
                first_targets(&items).first().copied(),
            )
        {
            self.pending_strict = None;
            self.prog
                .conjuncts
                .push(Conjunct::Constraint(Constraint::NotUntil {
                    avoid: next,
                    until: prev,
                }));
        }
        let _ = ctx.correction;
        let index = match ctx.position {
            Position::Next => self.cursor.min(self.groups.len()),
            Position::Start => 0,
            Position::BeforeLast => self.groups.len().saturating_sub(1),
            Position::After(k) => (k + 1).min(self.groups.len()),
            Position::End => self.groups.len(),
        };
        let mut items = items;
        if let Some((_, targets)) = self.pending_clause_avoid.take() {
            for_each_visit(&mut items, &mut |s| s.avoid.extend_from_slice(&targets));
        }
        self.groups.insert(index, Group { items });
        self.cursor = index + 1;
        if let Some((base, n)) = self.repeat_base
            && index <= base
        {
            self.repeat_base = Some((base + 1, n));
        }
        Ok(())
    }

    fn append_steps(&mut self, items: Vec<Item>) {
        let at = self.groups.len();
        self.groups.insert(at, Group { items });
    }

    fn last_visit_target(&self) -> Option<EntityId> {
        self.groups
            .iter()
            .rev()
            .flat_map(|g| g.items.iter().rev())
            .find_map(|i| match i {
                Item::Step(Step {
                    kind: StepKind::Visit { target, .. },
                    ..
                }) => Some(*target),
                _ => None,
            })
    }

    fn finish_sequence(&mut self) {
        let groups = std::mem::take(&mut self.groups);
        let mut alternatives = std::mem::take(&mut self.alternatives);
        self.cursor = 0;
        self.repeat_base = None;
        if alternatives.is_empty() {
            let items: Vec<Item> = groups.into_iter().flat_map(|g| g.items).collect();
            if !items.is_empty() {
                self.prog.conjuncts.push(Conjunct::Task(items));
            }
            return;
        }
        if !groups.is_empty() {
            alternatives.push(groups);
        }
        let alts = alternatives
            .into_iter()
            .map(|a| a.into_iter().flat_map(|g| g.items).collect())
            .collect();
        self.prog
            .conjuncts
            .push(Conjunct::Task(vec![Item::Choice(alts)]));
    }

    /// Entities visited so far in the current sequence, in order, without repeats.
    /// Appends the words of an `of`/`with` part ("organic blueberries") to `words`, up
    /// to a function word, a comma, or (after its first word) a word that ends a noun
    /// phrase.
    fn name_part(&mut self, words: &mut Vec<String>) {
        while !self.word(0).is_empty()
            && !is_function_word(self.word(0))
            && (words.is_empty() || !ends_noun_phrase(self.word(0)))
            && self.word(0) != ","
        {
            words.push(self.word(0).replace('-', "_").replace('\'', ""));
            self.pos += 1;
        }
    }

    /// The mentioned entities not visited yet, in order of mention.
    fn unvisited_mentions(&self) -> Vec<EntityId> {
        let visited = self.visited();
        self.mentions
            .iter()
            .copied()
            .filter(|e| !visited.contains(e))
            .collect()
    }

    /// A list phrase over `list` from `start`, refused with `nothing` when it is empty.
    fn list_np(&self, start: usize, list: Vec<EntityId>, nothing: &str) -> Result<Option<Np>> {
        if list.is_empty() {
            return self.refuse(start, nothing);
        }
        Ok(Some(Np::plain(NpKind::List(list), self.span_from(start))))
    }

    fn visited(&self) -> Vec<EntityId> {
        let mut out = Vec::new();
        for g in &self.groups {
            collect_visits(&g.items, &mut out);
        }
        out
    }

    // ----- noun phrases -----

    fn np_list(&mut self, opts: NpOpts, allow_or: bool) -> Result<NpList> {
        let mut items = vec![self.np(opts)?];
        let mut or = false;
        loop {
            let save = self.pos;
            let sep = self.eat_any(&[&[",", "and"], &[",", "or"], &[","], &["and"], &["or"]]);
            if !sep {
                break;
            }
            let word = self.toks[self.pos - 1].text.clone();
            if self.frame == Some(Frame::Visit) && self.at(&["to"]) && word == "or" {
                // "go either to the kitchen or to the garage"
                self.pos += 1;
                if !self.looks_like_np() {
                    self.pos = save;
                    break;
                }
            }
            if self.looks_like_np()
                && !self.starts_clause()
                && !self.at(&["then"])
                && !self.np_then_is()
            {
                if word == "or" {
                    if !allow_or {
                        self.pos = save;
                        break;
                    }
                    or = true;
                }
                items.push(self.np(opts)?);
                continue;
            }
            self.pos = save;
            break;
        }
        self.share_head_noun(&items);
        Ok(NpList { items, or })
    }

    /// "the red or yellow room", "the big and small boxes": a bare adjective item takes
    /// the noun of the last item.
    fn share_head_noun(&mut self, items: &[Np]) {
        let Some(Np {
            kind: NpKind::Entity(last),
            ..
        }) = items.last()
        else {
            return;
        };
        let last = self.prog.entities[*last].clone();
        if last.noun_from == 0 || last.noun_from >= last.words.len() {
            return;
        }
        let noun = last.words[last.noun_from..].to_vec();
        for np in &items[..items.len() - 1] {
            if let NpKind::Entity(e) = np.kind {
                let entity = &mut self.prog.entities[e];
                if entity.links.is_empty()
                    && entity.words.len() == 1
                    && is_adjective(&entity.words[0])
                {
                    entity.words.extend(noun.iter().cloned());
                    entity.noun_from = 1;
                    entity.head.clone_from(&last.head);
                }
            }
        }
    }

    /// One noun phrase with its determiner, count, name words, `with`/`of` parts,
    /// spatial modifiers and negated alternatives.
    fn np(&mut self, opts: NpOpts) -> Result<Np> {
        let start = self.pos;
        if self.done() {
            return self.refuse(start.saturating_sub(1), "expected a noun phrase");
        }
        if self.eat(&["me"]) {
            return Ok(Np::plain(NpKind::Speaker, self.span_from(start)));
        }
        // "where the fridge is"
        if self.eat(&["where"]) {
            let np = self.np(opts)?;
            if !self.eat_any(&[&["is"], &["are"]]) {
                return self.refuse(start, "expected `where ... is`");
            }
            return Ok(np);
        }
        if let Some(np) = self.back_reference(start, opts.arg)? {
            return Ok(np);
        }
        // Pronouns.
        if matches!(self.word(0), "it" | "them" | "that" | "this")
            && (self.word(1).is_empty()
                || is_function_word(self.word(1))
                || ends_noun_phrase(self.word(1))
                || self.word(1) == ",")
            && !(self.word(0) == "that" && self.word(1) == "is")
        {
            let Some(e) = self.last_top else {
                return self.refuse(start, "`it` refers to nothing mentioned before");
            };
            self.pos += 1;
            let span = self.span_from(start);
            self.prog.notes.push(Note {
                span: span.clone(),
                meaning: NoteMeaning::Entity(e),
            });
            return Ok(Np::plain(NpKind::Entity(e), span));
        }
        // Determiners.
        let mut indefinite = false;
        let mut definite = false;
        let mut one_of = false;
        if self.eat_any(&[
            &["one", "of", "the"],
            &["one", "of", "my"],
            &["one", "of", "these"],
            &["one", "of", "those"],
            &["any", "one", "of", "the"],
            &["any", "of", "the"],
        ]) {
            one_of = true;
            indefinite = true;
        } else if self.eat_any(&[
            &["a"],
            &["an"],
            &["any"],
            &["some"],
            &["another"],
            &["either"],
            &["each"],
            &["every"],
        ]) {
            indefinite = true;
        } else if self.at(&["both", "the"]) {
            self.pos += 1;
            self.eat(&["the"]);
            definite = true;
        } else if self.eat_any(&[
            &["the"],
            &["my"],
            &["your"],
            &["our"],
            &["that"],
            &["this"],
            &["these"],
            &["those"],
            &["his"],
            &["her"],
            &["their"],
        ]) {
            definite = true;
        }
        let _ = definite;
        // Count.
        let mut count = None;
        if let Some(n) = number(self.word(0)) {
            let next = self.word(1);
            if !next.is_empty()
                && (!is_function_word(next) || next == "different")
                && self.word(0) != "one"
            {
                count = Some(n);
                self.pos += 1;
                if self.at(&["different"]) {
                    return self.refuse(start, "needs commonsense to choose different objects");
                }
            }
        }
        if self.eat_any(&[&["couple", "of"], &["pair", "of"]]) {
            count = Some(2);
        }
        // Name words.
        let mut words: Vec<String> = Vec::new();
        let mut noun_from = 0;
        let mut one_anaphora = false;
        loop {
            let w = self.word(0).to_owned();
            if w.is_empty() || w == "," {
                break;
            }
            if (w == "up" && self.word(1) == "side" && self.word(2) == "down")
                || (w == "upside" && self.word(1) == "down")
            {
                self.pos += if w == "up" { 3 } else { 2 };
                words.push("upside_down".into());
                continue;
            }
            if (w == "one" || w == "ones")
                && words.iter().all(|w| is_adjective(w))
                && !(words.is_empty() && matches!(self.word(1), "after" | "of" | "time" | "by"))
            {
                one_anaphora = true;
                self.pos += 1;
                break;
            }
            let noun_can = w == "can"
                && (!words.is_empty() || start < self.pos)
                && !matches!(
                    self.word(1),
                    "you" | "i" | "we" | "not" | "never" | "be" | "find" | "go"
                );
            let noun_stand = w == "stand"
                && !words.is_empty()
                && !matches!(
                    self.word(1),
                    "by" | "next" | "near" | "close" | "beside" | "in"
                );
            if is_function_word(&w) && !noun_can && !noun_stand {
                break;
            }
            if !words.is_empty()
                && (ends_noun_phrase(&w)
                    || (number(&w).is_some()
                        && matches!(self.word(1), "times" | "time" | "or" | "more")))
            {
                break;
            }
            if is_commonsense_noun(&w) {
                return self.refuse(start, "needs commonsense to know which object is meant");
            }
            let clean: String = w
                .chars()
                .filter(|c| c.is_alphanumeric() || *c == '-')
                .collect();
            words.push(clean.replace('-', "_"));
            self.pos += 1;
        }
        if is_commonsense_noun(self.word(0)) {
            return self.refuse(start, "needs commonsense to know which object is meant");
        }
        if words.is_empty() && !one_anaphora {
            return self.refuse(start, "expected the name of an object or place");
        }
        if matches!(
            words.last().map(String::as_str),
            Some("other" | "others" | "rest" | "remaining")
        ) {
            return self.refuse(start, "which one is meant depends on an earlier choice");
        }
        for (i, w) in words.iter().enumerate() {
            if is_adjective(w) {
                noun_from = i + 1;
            }
        }
        if one_anaphora {
            let latest = self.latest_mention().map(|e| {
                let a = &self.prog.entities[e];
                (a.span.start, a.words.clone(), a.noun_from)
            });
            let open = self.np_stack.last().cloned();
            let antecedent = match (latest, open) {
                (Some(l), Some(o)) => Some(if o.0 > l.0 { o } else { l }),
                (l, o) => l.or(o),
            };
            let Some((_, a_words, a_noun_from)) = antecedent else {
                return self.refuse(start, "`one` refers to nothing mentioned before");
            };
            let noun: Vec<String> =
                a_words[a_noun_from.min(a_words.len().saturating_sub(1))..].to_vec();
            noun_from = words.len();
            words.extend(noun);
        }
        if noun_from >= words.len() {
            noun_from = words.len().saturating_sub(1);
        }
        let mut head = words.last().cloned().unwrap_or_default();
        // "of" parts: "box of organic blueberries".
        while self.word(0) == "of" && !one_anaphora {
            let save = self.pos;
            self.pos += 1;
            self.eat_any(&[&["the"], &["a"], &["an"], &["some"]]);
            let mut more = Vec::new();
            self.name_part(&mut more);
            if more.is_empty() {
                self.pos = save;
                break;
            }
            words.push("of".into());
            words.extend(more);
        }
        // "with" parts: "door with posters".
        if opts.with && self.word(0) == "with" && self.word(1) != "you" && self.word(1) != "me" {
            let with_start = self.pos;
            self.pos += 1;
            self.eat_any(&[&["the"], &["a"], &["an"], &["some"]]);
            let mut more = Vec::new();
            loop {
                self.name_part(&mut more);
                if self.word(0) == "of" && !more.is_empty() {
                    let save = self.pos;
                    self.pos += 1;
                    self.eat_any(&[&["the"], &["a"], &["an"]]);
                    if self.word(0).is_empty() || is_function_word(self.word(0)) {
                        self.pos = save;
                        break;
                    }
                    more.push("of".into());
                    continue;
                }
                break;
            }
            if more.is_empty() {
                return self.refuse(with_start, "cannot map this description to a referent");
            }
            words.push("with".into());
            words.extend(more);
        }
        if count.is_some_and(|n| n > 1) || one_of {
            // Singularise the head noun (the last word before any `of`/`with` part).
            let head_index = words
                .iter()
                .position(|w| w == "of" || w == "with")
                .unwrap_or(words.len())
                .saturating_sub(1);
            if let Some(h) = words.get_mut(head_index) {
                *h = singular(h);
                head = h.clone();
            }
        } else if let Some(i) = words.iter().position(|w| w == "of" || w == "with") {
            head = words[i.saturating_sub(1)].clone();
        }
        let span_words = self.span_from(start);
        let entity_start = self.prog.entities.len();
        self.np_stack
            .push((span_words.start, words.clone(), noun_from));
        // Modifiers.
        let mut links: Vec<Link> = Vec::new();
        let mut except = Vec::new();
        let mut previous_arg: Option<EntityId> = None;
        if opts.modifiers {
            loop {
                self.skip_place_fillers();
                if let Some(link) = self.spatial_link(previous_arg)? {
                    previous_arg = link.args.last().copied();
                    links.push(link);
                    continue;
                }
                if !opts.arg && self.at(&["and"]) && self.spatial_after(1) {
                    self.pos += 1;
                    continue;
                }
                // Negated alternatives: "but not the yellow one".
                if self.eat_any(&[
                    &["but", "not"],
                    &["except", "for"],
                    &["except"],
                    &["other", "than"],
                    &["and", "not"],
                ]) {
                    let np = self.np(NpOpts {
                        modifiers: true,
                        with: true,
                        arg: true,
                    })?;
                    let NpKind::Entity(e) = np.kind else {
                        return self.refuse(start, "expected what is excluded");
                    };
                    except.push(e);
                    continue;
                }
                break;
            }
        }
        let _ = entity_start;
        self.np_stack.pop();
        let span = self.span_from(start);
        // Coreference: a bare definite noun names an entity mentioned before.
        let e = if links.is_empty() && !indefinite && count.is_none() && !one_anaphora {
            self.corefer(&words)
                .unwrap_or_else(|| self.new_entity(words, noun_from, span_words.clone(), false))
        } else {
            let id = self.new_entity(words, noun_from, span_words.clone(), indefinite);
            self.prog.entities[id].head = head.clone();
            id
        };
        if links.is_empty() {
            self.prog.entities[e].head = if self.prog.entities[e].head.is_empty() {
                head
            } else {
                self.prog.entities[e].head.clone()
            };
        }
        let own_links = links.len();
        self.prog.entities[e].links.extend(links);
        if !opts.arg {
            self.last_top = Some(e);
            if indefinite {
                self.last_indefinite = Some(e);
            }
        }
        self.prog.notes.push(Note {
            span: span.clone(),
            meaning: NoteMeaning::Entity(e),
        });
        Ok(Np {
            kind: NpKind::Entity(e),
            span,
            count,
            except,
            own_links,
        })
    }

    fn spatial_after(&self, k: usize) -> bool {
        SPATIAL.iter().any(|(words, _)| {
            words
                .iter()
                .enumerate()
                .all(|(i, w)| self.word(k + i) == *w)
        }) || (self.word(k) == "that" && self.word(k + 1) == "is")
            || (self.word(k) == "which" && self.word(k + 1) == "is")
    }

    /// A spatial modifier (`between X and Y`, `on the left of X`, `that is on X`), or
    /// `None` when none starts here.
    fn spatial_link(&mut self, previous_arg: Option<EntityId>) -> Result<Option<Link>> {
        let start = self.pos;
        if self.terminator() {
            return Ok(None);
        }
        let relative = self.eat_any(&[
            &["that", "is", "located"],
            &["which", "is", "located"],
            &["that", "is"],
            &["which", "is"],
            &["that", "are"],
            &["which", "are"],
            &["that", "sits"],
            &["that", "lies"],
            &["located"],
            &["sitting"],
            &["lying"],
            &["placed"],
            &["standing"],
        ]);
        let Some(spatial) = self.spatial_prep() else {
            if relative || self.at(&["that"]) || self.at(&["which"]) || self.at(&["who"]) {
                return self.refuse(start, "cannot map this description to a spatial relation");
            }
            self.pos = start;
            return Ok(None);
        };
        let link = match spatial {
            Spatial::Comparator(Comparator::IsBetween) => {
                let a = self.np(ARG)?;
                if !self.eat(&["and"]) {
                    return self.refuse(start, "expected `between X and Y`");
                }
                let b = self.np(ARG)?;
                let a = self.single_entity(start, a)?;
                let b = self.single_entity(start, b)?;
                Link {
                    comparator: Comparator::IsBetween,
                    args: vec![a, b],
                }
            }
            Spatial::Comparator(comparator) => {
                let a = self.np(ARG)?;
                Link {
                    comparator,
                    args: vec![self.single_entity(start, a)?],
                }
            }
            Spatial::SideOfPrevious(comparator) => {
                let Some(a) = previous_arg else {
                    return self.refuse(start, "right/left side of what? (name a landmark)");
                };
                Link {
                    comparator,
                    args: vec![a],
                }
            }
            Spatial::Containment => {
                let a = self.np(ARG)?;
                Link {
                    comparator: Comparator::IsNextTo,
                    args: vec![self.single_entity(start, a)?],
                }
            }
            Spatial::From => {
                let after_from = self.pos;
                if self.spatial_prep().is_some() {
                    self.pos = after_from;
                    return self.spatial_link(previous_arg);
                }
                let a = self.np(ARG)?;
                let a = self.single_entity(start, a)?;
                let surface = is_surface(&self.prog.entities[a].head);
                let comparator = if surface {
                    Comparator::IsAbove
                } else {
                    Comparator::IsNextTo
                };
                Link {
                    comparator,
                    args: vec![a],
                }
            }
        };
        Ok(Some(link))
    }

    /// Fixed phrases that begin with a preposition but end a noun phrase.
    fn terminator(&self) -> bool {
        const STOPS: &[&[&str]] = &[
            &["in", "any", "order"],
            &["in", "whatever", "order"],
            &["in", "no", "particular", "order"],
            &["in", "no", "specific", "order"],
            &["in", "an", "arbitrary", "order"],
            &["in", "arbitrary", "order"],
            &["in", "that"],
            &["in", "this", "order"],
            &["in", "this", "exact"],
            &["in", "this", "specific"],
            &["in", "exactly"],
            &["in", "the", "exact"],
            &["in", "the", "following"],
            &["in", "the", "given"],
            &["in", "the", "order"],
            &["in", "order"],
            &["in", "sequence"],
            &["in", "addition"],
            &["in", "total"],
            &["in", "a", "row"],
            &["in", "the", "end"],
            &["on", "at", "least"],
            &["on", "at", "most"],
            &["on", "the", "way"],
            &["on", "your", "way"],
            &["on", "the", "second"],
            &["on", "the", "first"],
            &["on", "the", "third"],
            &["on", "the", "last"],
            &["on", "separate"],
            &["on", "two"],
            &["on", "three"],
            &["on", "2"],
            &["on", "3"],
            &["in", "the", "same", "place"],
            &["by", "the", "way"],
            &["near", "the", "end"],
            &["by", "yourself"],
            &["in", "the", "trash"],
            &["in", "the", "garbage"],
            &["in", "the", "future"],
            &["in", "the", "meantime"],
            &["on", "your", "travels"],
            &["on", "the", "way", "there"],
            &["at", "some", "point"],
            &["at", "any", "time"],
            &["at", "all", "times"],
        ];
        // "go through A into B": in a visit, `into` is where the robot goes next.
        if self.frame == Some(Frame::Visit) && self.original(0) == "into" {
            return true;
        }
        if self.word(0) == "on" && number(self.word(1)).is_some() {
            // "on five separate occasions"
            return true;
        }
        STOPS.iter().any(|s| self.at(s))
    }

    fn spatial_prep(&mut self) -> Option<Spatial> {
        for (words, spatial) in SPATIAL {
            if self.at(words) {
                // "by" and "near" only as modifiers when a noun phrase follows.
                self.pos += words.len();
                let needs_np = !matches!(spatial, Spatial::SideOfPrevious(_));
                // "drop the cup off at the table": `off` is a particle here.
                let particle = words[0] == "off" && !self.looks_like_np();
                if needs_np && (self.done() || self.word(0) == "," || particle) {
                    self.pos -= words.len();
                    continue;
                }
                return Some(*spatial);
            }
        }
        None
    }

    /// `the second item I mentioned`, `the first thing you visited`, `the items you
    /// haven't visited yet`, `all the locations`, `each landmark`.
    fn back_reference(&mut self, start: usize, arg: bool) -> Result<Option<Np>> {
        let nouns = [
            "item", "thing", "one", "location", "place", "landmark", "object", "spot",
        ];
        let plural = [
            "items",
            "things",
            "ones",
            "locations",
            "places",
            "landmarks",
            "objects",
            "spots",
        ];
        // Ordinals.
        if self.word(0) == "the"
            && let Some(n) = ordinal(self.word(1))
        {
            let mut k = 2;
            let has_noun = nouns.contains(&self.word(2));
            if has_noun {
                k = 3;
            }
            let after = self.word(k).to_owned();
            let next_is_noun = !after.is_empty() && !is_function_word(&after) && after != ",";
            if has_noun || !next_is_noun {
                self.pos += k;
                let visited = self.eat_any(&[
                    &["you", "visited"],
                    &["you", "went", "to"],
                    &["you", "have", "visited"],
                ]);
                let mentioned = self.eat_any(&[
                    &["i", "mentioned"],
                    &["i", "said"],
                    &["i", "listed"],
                    &["i", "named"],
                    &["on", "the", "list"],
                ]);
                let list = if visited || (self.mentions.is_empty() && !mentioned) {
                    self.visited()
                } else {
                    self.mentions.clone()
                };
                let index = if n == usize::MAX {
                    list.len().checked_sub(1)
                } else {
                    Some(n - 1)
                };
                let Some(&e) = index.and_then(|i| list.get(i)) else {
                    return self.refuse(start, "this back-reference points to nothing");
                };
                let span = self.span_from(start);
                // Modifiers may still follow ("the second item from between ...").
                let mut links = Vec::new();
                loop {
                    let prev = links.last().map(|l: &Link| l.args[l.args.len() - 1]);
                    match self.spatial_link(prev)? {
                        Some(link) => links.push(link),
                        None => break,
                    }
                }
                self.prog.entities[e].links.extend(links);
                if !arg {
                    self.last_top = Some(e);
                }
                self.prog.notes.push(Note {
                    span: span.clone(),
                    meaning: NoteMeaning::Entity(e),
                });
                return Ok(Some(Np::plain(NpKind::Entity(e), span)));
            }
        }
        // Remaining mentions.
        if self.word(0) == "the"
            && plural.contains(&self.word(1))
            && self.at_any_from(
                2,
                &[
                    &["you", "have", "not"],
                    &["you", "did", "not"],
                    &["not", "yet"],
                    &["that", "you", "have", "not"],
                ],
            )
        {
            self.pos += 2;
            self.eat(&["that"]);
            self.eat_any(&[
                &["you", "have", "not", "visited"],
                &["you", "did", "not", "visit"],
                &["you", "have", "not", "been", "to"],
                &["not", "yet", "visited"],
            ]);
            self.eat(&["yet"]);
            let list = self.unvisited_mentions();
            return self.list_np(start, list, "there are no unvisited mentioned items");
        }
        if self.eat_any(&[
            &["the", "rest"],
            &["the", "remaining", "ones"],
            &["the", "remaining", "items"],
            &["the", "others"],
            &["the", "other", "ones"],
        ]) {
            let list = self.unvisited_mentions();
            return self.list_np(start, list, "there are no remaining items");
        }
        // All / each of the mentioned or visited things.
        let save = self.pos;
        let quantified = self.eat_any(&[
            &["all", "of", "the"],
            &["all", "the"],
            &["all", "of", "these"],
            &["all", "these"],
            &["all", "those"],
            &["any", "of", "these"],
            &["any", "of", "those"],
            &["any", "of", "the"],
            &["each", "of", "these"],
            &["each", "of", "the"],
            &["each"],
            &["every"],
            &["these"],
            &["those"],
            &["all"],
        ]);
        if quantified {
            let refers = if plural.contains(&self.word(0)) || nouns.contains(&self.word(0)) {
                self.pos += 1;
                self.eat(&["i", "mentioned"]);
                true
            } else {
                self.eat(&["of", "them"])
                    || (self.toks[self.pos - 1].text == "all" && self.eat(&["them"]))
            };
            if refers {
                let list = if self.mentions.is_empty() {
                    self.visited()
                } else {
                    self.mentions.clone()
                };
                return self.list_np(start, list, "this refers to nothing mentioned before");
            }
        }
        self.pos = save;
        Ok(None)
    }

    fn at_any_from(&self, k: usize, options: &[&[&str]]) -> bool {
        options
            .iter()
            .any(|o| o.iter().enumerate().all(|(i, w)| self.word(k + i) == *w))
    }

    fn latest_mention(&self) -> Option<EntityId> {
        (0..self.prog.entities.len()).max_by_key(|&e| self.prog.entities[e].span.start)
    }

    fn corefer(&self, words: &[String]) -> Option<EntityId> {
        // Same name: the same entity.
        if let Some(e) = self
            .prog
            .entities
            .iter()
            .position(|e| e.words == words && !e.indefinite)
        {
            return Some(e);
        }
        if words.len() != 1 {
            return None;
        }
        let head = &words[0];
        let mut found: Option<EntityId> = None;
        for (id, e) in self.prog.entities.iter().enumerate() {
            if &e.head == head && e.words.len() > 1 {
                match found {
                    None => found = Some(id),
                    Some(f)
                        if self.prog.entities[f].words == e.words
                            && self.prog.entities[f].links == e.links => {}
                    Some(_) => return None,
                }
            }
        }
        found
    }

    fn new_entity(
        &mut self,
        words: Vec<String>,
        noun_from: usize,
        span: Range<usize>,
        indefinite: bool,
    ) -> EntityId {
        let head = words.last().cloned().unwrap_or_default();
        self.prog.entities.push(Entity {
            words,
            noun_from,
            head,
            links: Vec::new(),
            span,
            indefinite,
        });
        self.prog.entities.len() - 1
    }

    fn single_entity(&self, start: usize, np: Np) -> Result<EntityId> {
        match np.kind {
            NpKind::Entity(e) => Ok(e),
            NpKind::Speaker => self.refuse(start, "`me` cannot be used here"),
            NpKind::List(_) => self.refuse(start, "expected one object or place, not a list"),
        }
    }

    fn entities_of(&self, start: usize, np: Np) -> Result<Vec<EntityId>> {
        match np.kind {
            NpKind::Entity(e) => Ok(vec![e]),
            NpKind::List(list) => Ok(list),
            NpKind::Speaker => self.refuse(start, "`me` cannot be used here"),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Ctx {
    link: LinkKind,
    position: Position,
    correction: bool,
    start: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PickVerb {
    Get,
    Grab,
    Take,
    PickUpLater,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CountKind {
    Exactly,
    AtLeast,
    AtMost,
    MoreThan,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    Any,
    Sequence,
}

#[derive(Debug, Clone)]
struct NpList {
    items: Vec<Np>,
    or: bool,
}

fn step(kind: StepKind) -> Item {
    Item::Step(Step {
        kind,
        avoid: Vec::new(),
    })
}

fn visit(target: EntityId) -> Item {
    step(StepKind::Visit {
        target,
        except: Vec::new(),
    })
}

fn visit_except(target: EntityId, except: Vec<EntityId>) -> Item {
    step(StepKind::Visit { target, except })
}

/// A visit of a destination; the speaker's location is a placeholder until resolved.
fn visit_dest(dest: Dest) -> Item {
    match dest {
        Dest::Entity(e) => visit(e),
        Dest::Speaker(span) => step(StepKind::VisitSpeaker(span)),
    }
}

fn unordered_or_single(mut items: Vec<Item>) -> Item {
    if items.len() == 1 {
        items.pop().unwrap_or(Item::Unordered(Vec::new()))
    } else {
        Item::Unordered(items.into_iter().map(|i| vec![i]).collect())
    }
}

fn first_targets(items: &[Item]) -> Vec<EntityId> {
    let mut out = Vec::new();
    if let Some(first) = items.first() {
        match first {
            Item::Step(Step {
                kind: StepKind::Visit { target, .. },
                ..
            }) => out.push(*target),
            Item::Choice(alts) | Item::Unordered(alts) => {
                for a in alts {
                    out.extend(first_targets(a));
                }
            }
            Item::Step(_) => {}
        }
    }
    out
}

fn collect_visits(items: &[Item], out: &mut Vec<EntityId>) {
    for item in items {
        match item {
            Item::Step(Step {
                kind: StepKind::Visit { target, .. },
                ..
            }) => {
                if !out.contains(target) {
                    out.push(*target);
                }
            }
            Item::Step(_) => {}
            Item::Choice(alts) | Item::Unordered(alts) => {
                for a in alts {
                    collect_visits(a, out);
                }
            }
        }
    }
}

fn for_each_visit(items: &mut [Item], f: &mut dyn FnMut(&mut Step)) {
    for item in items {
        match item {
            Item::Step(s)
                if matches!(s.kind, StepKind::Visit { .. } | StepKind::VisitSpeaker(_)) =>
            {
                f(s)
            }
            Item::Step(_) => {}
            Item::Choice(alts) | Item::Unordered(alts) => {
                for a in alts {
                    for_each_visit(a, f);
                }
            }
        }
    }
}

fn for_each_visit_rev(items: &mut [Item], f: &mut dyn FnMut(&mut Step)) {
    for item in items.iter_mut().rev() {
        match item {
            Item::Step(s)
                if matches!(s.kind, StepKind::Visit { .. } | StepKind::VisitSpeaker(_)) =>
            {
                f(s)
            }
            Item::Step(_) => {}
            Item::Choice(alts) | Item::Unordered(alts) => {
                for a in alts.iter_mut().rev() {
                    for_each_visit_rev(a, f);
                }
            }
        }
    }
}

fn for_each_step_rev(items: &mut [Item], f: &mut dyn FnMut(&mut Step)) {
    for item in items.iter_mut().rev() {
        match item {
            Item::Step(s) => f(s),
            Item::Choice(alts) | Item::Unordered(alts) => {
                for a in alts.iter_mut().rev() {
                    for_each_step_rev(a, f);
                }
            }
        }
    }
}
