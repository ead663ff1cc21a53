//! The trace of a plan and its run through the task automaton — one definition shared by
//! the planner and the verifier, so that what the planner promises is exactly what the
//! verifier checks.
//!
//! A plan's trace is the sequence of letters (sets of true atoms) seen along the densely
//! sampled path, with `pick`/`release` as one-instant events at skill steps. Consecutive
//! equal letters are read once (the robot standing still, or moving without changing
//! what holds, is not a new instant for the formula): `X` therefore means "at the next
//! change". The first letter is the start pose's. The run starts in the automaton's
//! initial state and accepts when it ends in an accepting state (the lasso
//! reading: the last letter repeats forever).

use limp_automaton::{Letter, StateId, TaskAutomaton};
use limp_ltl::Atom;
use nalgebra::Point2;

use crate::world::{Carry, World};

/// A partial run: the automaton state after the letters read so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The current automaton state.
    pub state: StateId,
    /// The last letter read (`None` before the first).
    pub last: Option<Letter>,
    /// Where the movable objects are.
    pub carry: Carry,
    /// Whether the run has entered the rejecting sink at some point.
    pub violated: bool,
    /// States entered, in order (the initial state first; repeats collapsed).
    pub states: Vec<StateId>,
}

impl Run {
    /// A run before any letter.
    #[must_use]
    pub fn new(task: &TaskAutomaton<Atom>) -> Self {
        Self {
            state: task.initial(),
            last: None,
            carry: Carry::default(),
            violated: false,
            states: vec![task.initial()],
        }
    }

    /// Reads one letter (ignored when equal to the last one).
    pub fn read(&mut self, task: &TaskAutomaton<Atom>, letter: Letter) {
        if self.last.as_ref() == Some(&letter) {
            return;
        }
        self.state = task.step(self.state, &letter);
        if task.is_violated(self.state) {
            self.violated = true;
        }
        if self.states.last() != Some(&self.state) {
            self.states.push(self.state);
        }
        self.last = Some(letter);
    }

    /// Reads the letter of the robot standing at `pose`.
    pub fn at(&mut self, task: &TaskAutomaton<Atom>, world: &World<'_>, pose: Point2<f64>) {
        let letter = Letter::from_true_atoms(world.near_atoms(pose, &self.carry));
        self.read(task, letter);
    }

    /// Reads the robot's letters along the segment `a -> b`, sampled every `step` metres
    /// (both ends included), stopping early after `stop` returns true for the state
    /// reached; returns the point where it stopped (or `b`).
    pub fn along(
        &mut self,
        task: &TaskAutomaton<Atom>,
        world: &World<'_>,
        a: Point2<f64>,
        b: Point2<f64>,
        step: f64,
        mut stop: impl FnMut(StateId) -> bool,
    ) -> Option<Point2<f64>> {
        for p in samples(a, b, step) {
            self.at(task, world, p);
            if stop(self.state) {
                return Some(p);
            }
        }
        None
    }

    /// Reads a pick event of `instance` at `pose`, then the letter at `pose` holding it.
    pub fn pick(
        &mut self,
        task: &TaskAutomaton<Atom>,
        world: &World<'_>,
        instance: usize,
        pose: Point2<f64>,
    ) {
        let mut letter = world.near_atoms(pose, &self.carry);
        letter.extend(world.pick_event(instance));
        self.read(task, Letter::from_true_atoms(letter));
        self.carry.held = Some(instance);
        self.at(task, world, pose);
    }

    /// Reads a release event of the held object at `pose` onto `place`, then the letter at
    /// `pose` with the object resting at the place.
    pub fn release(
        &mut self,
        task: &TaskAutomaton<Atom>,
        world: &World<'_>,
        place: usize,
        pose: Point2<f64>,
    ) {
        let Some(object) = self.carry.held else {
            return;
        };
        let mut letter = world.near_atoms(pose, &self.carry);
        letter.extend(world.release_event(object, pose, &self.carry));
        self.read(task, Letter::from_true_atoms(letter));
        let rest = world.position(place, &self.carry).unwrap_or(pose);
        self.carry.held = None;
        self.carry.moved.push((object, rest));
        self.at(task, world, pose);
    }
}

/// Points along `a -> b` at most `step` apart, `a` and `b` included.
pub fn samples(a: Point2<f64>, b: Point2<f64>, step: f64) -> impl Iterator<Item = Point2<f64>> {
    let length = (b - a).norm();
    let n = if step > 0.0 && length.is_finite() {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "bounded, positive"
        )]
        let n = (length / step).ceil().min(1e7) as usize;
        n.max(1)
    } else {
        1
    };
    (0..=n).map(move |k| {
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        let t = k as f64 / n as f64;
        a + (b - a) * t
    })
}
