//! Path selection, the one home of the task automaton's path searches: accepting paths,
//! cheapest first, with the alternatives the planner backtracks through (Alg. 1 of the
//! seed; the dialog's task structure is the first of them), and each state's distance to
//! acceptance in subgoals (the order in which the planner tries successors).
//!
//! A path is a sequence of states from the initial state to an accepting state in which
//! every step is a transition to a *different* state (self-loops are "travelling
//! within a state", not subgoals), no state repeats (simple paths) and the rejecting
//! sink is never entered. The path does not continue past its first accepting state.
//!
//! # Cost
//! By default paths are ranked by their **number of subgoals**, where a subgoal that
//! asks for `k > 1` atoms to become true at the same instant counts as `k²` subgoals
//! (its cost is `max(1, k)²`, `k` the fewest positive literals among the guard's
//! cubes). So `F(a & F(b & F c))` is planned as `a`, then `b`, then `c` (cost 3) before
//! the single jump `a & b & c` (cost 9), which needs all three targets at one place;
//! the jump stays available as an alternative for backtracking.
//! [`TaskAutomaton::accepting_paths_by`] takes a cost per transition
//! `(from, to, guard) -> f64` instead (the planner passes metric estimates, e.g. the
//! distance to the goal region); costs must be non-negative (negative and NaN costs are
//! treated as 0). Paths come out in non-decreasing total cost; ties are broken by
//! discovery order, which is deterministic.

use crate::guard::{CubeLits, Guard};
use crate::task::{StateId, TaskAutomaton};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

/// One accepting path.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPath {
    /// The states visited, initial state first, an accepting state last.
    pub states: Vec<StateId>,
    /// The total cost.
    pub cost: f64,
}

impl TaskPath {
    /// Number of subgoals (transitions).
    pub fn len(&self) -> usize {
        self.states.len().saturating_sub(1)
    }

    /// Whether the path has no transition.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The transitions `(from, to)` of the path.
    pub fn steps(&self) -> impl Iterator<Item = (StateId, StateId)> + '_ {
        self.states.windows(2).map(|w| (w[0], w[1]))
    }
}

struct Entry {
    cost: f64,
    seq: u64,
    states: Vec<StateId>,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    // BinaryHeap is a max-heap: reverse so the cheapest, then earliest, comes first.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.seq.cmp(&self.seq))
    }
}

/// Iterator over accepting paths, cheapest first (see the module docs).
pub struct AcceptingPaths<'a, A, C> {
    task: &'a TaskAutomaton<A>,
    cost: C,
    heap: BinaryHeap<Entry>,
    seq: u64,
}

impl<A, C: FnMut(StateId, StateId, &Guard) -> f64> Iterator for AcceptingPaths<'_, A, C> {
    type Item = TaskPath;

    fn next(&mut self) -> Option<TaskPath> {
        while let Some(Entry { cost, states, .. }) = self.heap.pop() {
            let last = *states.last().expect("invariant: paths are non-empty");
            if states.len() > 1 && self.task.is_accepting(last) {
                return Some(TaskPath { states, cost });
            }
            for t in self.task.successors(last) {
                if self.task.is_violated(t.target)
                    || t.guard.is_false()
                    || states.contains(&t.target)
                {
                    continue;
                }
                let c = (self.cost)(last, t.target, &t.guard);
                let c = if c.is_nan() || c < 0.0 { 0.0 } else { c };
                let mut next = states.clone();
                next.push(t.target);
                self.seq += 1;
                self.heap.push(Entry {
                    cost: cost + c,
                    seq: self.seq,
                    states: next,
                });
            }
        }
        None
    }
}

impl<A> TaskAutomaton<A> {
    /// Accepting paths ranked by the default cost (see the module docs), cheapest first.
    pub fn accepting_paths(
        &self,
    ) -> AcceptingPaths<'_, A, impl FnMut(StateId, StateId, &Guard) -> f64> {
        self.accepting_paths_by(|_, _, g| subgoal_cost(g))
    }

    /// Accepting paths ranked by the sum of `cost(from, to, guard)` over their
    /// transitions, cheapest first.
    pub fn accepting_paths_by<C: FnMut(StateId, StateId, &Guard) -> f64>(
        &self,
        cost: C,
    ) -> AcceptingPaths<'_, A, C> {
        let mut heap = BinaryHeap::new();
        heap.push(Entry {
            cost: 0.0,
            seq: 0,
            states: vec![self.initial()],
        });
        AcceptingPaths {
            task: self,
            cost,
            heap,
            seq: 0,
        }
    }
}

impl<A> TaskAutomaton<A> {
    /// The fewest transitions (subgoals) from each state to an accepting state, avoiding
    /// the rejecting sink: `0` for accepting states, `usize::MAX` where none is reachable.
    /// Self-loops and `false` guards do not count as transitions.
    pub fn distances_to_acceptance(&self) -> Vec<usize> {
        let n = self.state_count();
        let mut predecessors = vec![Vec::new(); n];
        for q in 0..n {
            for t in self.successors(q) {
                if !t.guard.is_false() {
                    predecessors[t.target].push(q);
                }
            }
        }
        let mut distance = vec![usize::MAX; n];
        let mut queue = VecDeque::new();
        for (q, d) in distance.iter_mut().enumerate() {
            if self.is_accepting(q) {
                *d = 0;
                queue.push_back(q);
            }
        }
        while let Some(q) = queue.pop_front() {
            for &p in &predecessors[q] {
                if distance[p] == usize::MAX && !self.is_violated(p) {
                    distance[p] = distance[q] + 1;
                    queue.push_back(p);
                }
            }
        }
        distance
    }
}

/// The default cost of a transition: `max(1, k)²`, `k` the fewest atoms any cube of
/// `guard` requires to be true.
pub fn subgoal_cost(guard: &Guard) -> f64 {
    cost_of_cubes(guard.cube_lits())
}

/// [`subgoal_cost`] of the guard with these cubes.
pub(crate) fn cost_of_cubes<'a>(cubes: impl Iterator<Item = CubeLits<'a>>) -> f64 {
    let k = cubes.map(|c| c.positives()).min().unwrap_or(0).max(1);
    #[allow(clippy::cast_precision_loss, reason = "k is a small literal count")]
    let k = k as f64;
    k * k
}
