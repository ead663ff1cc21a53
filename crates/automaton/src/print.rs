//! Printers: HOA v1 (Hanoi Omega-Automata, readable by Spot's `autfilt`), Graphviz DOT
//! and JSON, for the TGBA/BA and for the task automaton. Printers are functions, not
//! methods, so that the automata stay plain data.
//!
//! The task automaton is printed to HOA as a deterministic, complete automaton with
//! state-based Büchi acceptance on its accepting states; read it as a DFA: a finite
//! trace is accepted iff it ends in a state of set 0 (the lasso reading of
//! [`crate::task`]).

use crate::guard::Guard;
use crate::task::TaskAutomaton;
use crate::tgba::Tgba;
use serde_json::{Value, json};
use std::fmt::{Display, Write as _};

fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            _ => out.push(c),
        }
    }
    out.push('"');
    out
}

fn hoa_label(g: &Guard) -> String {
    if g.is_true() {
        return "t".to_string();
    }
    if g.is_false() {
        return "f".to_string();
    }
    g.to_compact_text(|i| i.to_string())
}

fn hoa_header<A: Display>(out: &mut String, name: &str, states: usize, atoms: &[A]) {
    out.push_str("HOA: v1\n");
    let _ = writeln!(out, "name: {}", quote(name));
    let _ = writeln!(out, "States: {states}");
    out.push_str("Start: 0\n");
    let _ = write!(out, "AP: {}", atoms.len());
    for a in atoms {
        let _ = write!(out, " {}", quote(&a.to_string()));
    }
    out.push('\n');
}

/// The TGBA (transition-based marks) or, after degeneralisation, the state-based Büchi
/// automaton in HOA v1.
pub fn hoa_tgba<A: Display>(t: &Tgba<A>) -> String {
    let mut out = String::new();
    hoa_header(&mut out, t.formula(), t.state_count(), t.atoms());
    let k = t.acceptance_sets();
    if t.is_state_based() {
        out.push_str("acc-name: Buchi\nAcceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels state-acc\n");
    } else {
        match k {
            0 => out.push_str("acc-name: all\nAcceptance: 0 t\n"),
            1 => out.push_str("acc-name: Buchi\nAcceptance: 1 Inf(0)\n"),
            _ => {
                let conds: Vec<String> = (0..k).map(|i| format!("Inf({i})")).collect();
                let _ = writeln!(
                    out,
                    "acc-name: generalized-Buchi {k}\nAcceptance: {k} {}",
                    conds.join("&")
                );
            }
        }
        out.push_str("properties: trans-labels explicit-labels trans-acc\n");
    }
    out.push_str("--BODY--\n");
    for (q, s) in t.states().iter().enumerate() {
        let _ = write!(out, "State: {q} {}", quote(&s.label));
        if t.is_accepting_state(q) {
            out.push_str(" {0}");
        }
        out.push('\n');
        for e in &s.edges {
            let _ = write!(out, "[{}] {}", hoa_label(&e.guard), e.target);
            if !t.is_state_based() && !e.marks.is_empty() {
                let marks: Vec<String> = e.marks.iter().map(ToString::to_string).collect();
                let _ = write!(out, " {{{}}}", marks.join(" "));
            }
            out.push('\n');
        }
    }
    out.push_str("--END--\n");
    out
}

/// The task automaton in HOA v1 (state-based Büchi marks on accepting states).
pub fn hoa_task<A: Display>(t: &TaskAutomaton<A>) -> String {
    let mut out = String::new();
    hoa_header(&mut out, t.formula(), t.state_count(), t.atoms());
    out.push_str("acc-name: Buchi\nAcceptance: 1 Inf(0)\n");
    out.push_str("properties: trans-labels explicit-labels state-acc deterministic complete\n");
    out.push_str("--BODY--\n");
    for (q, s) in t.states().iter().enumerate() {
        let _ = write!(out, "State: {q} {}", quote(&task_state_name(t, q)));
        if s.accepting {
            out.push_str(" {0}");
        }
        out.push('\n');
        for tr in &s.transitions {
            let _ = writeln!(out, "[{}] {}", hoa_label(&tr.guard), tr.target);
        }
    }
    out.push_str("--END--\n");
    out
}

fn task_state_name<A>(t: &TaskAutomaton<A>, q: usize) -> String {
    let s = &t.states()[q];
    if t.is_violated(q) {
        "violated".to_string()
    } else if t.is_done(q) {
        format!("done: {}", s.residual)
    } else {
        s.residual.clone()
    }
}

fn dot_escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The TGBA/BA in Graphviz DOT; edge labels are guards, then the acceptance sets.
pub fn dot_tgba<A: Display>(t: &Tgba<A>) -> String {
    let name = |i: usize| t.atoms()[i].to_string();
    let mut out = String::from(
        "digraph \"tgba\" {\n  rankdir=LR;\n  node [shape=circle];\n  I [label=\"\", style=invis, width=0];\n  I -> 0;\n",
    );
    for (q, s) in t.states().iter().enumerate() {
        let shape = if t.is_accepting_state(q) {
            ", shape=doublecircle"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {q} [label=\"{q}\\n{}\"{shape}];",
            dot_escape(&s.label)
        );
        for e in &s.edges {
            let mut label = e.guard.to_text(name);
            if !t.is_state_based() && !e.marks.is_empty() {
                let marks: Vec<String> = e.marks.iter().map(ToString::to_string).collect();
                let _ = write!(label, "\n{{{}}}", marks.join(","));
            }
            let _ = writeln!(
                out,
                "  {q} -> {} [label=\"{}\"];",
                e.target,
                dot_escape(&label)
            );
        }
    }
    out.push_str("}\n");
    out
}

/// The task automaton in Graphviz DOT: accepting states double circles, "violated"
/// grey, edge labels the guards.
pub fn dot_task<A: Display>(t: &TaskAutomaton<A>) -> String {
    let name = |i: usize| t.atoms()[i].to_string();
    let mut out = String::from(
        "digraph \"task\" {\n  rankdir=LR;\n  node [shape=circle];\n  I [label=\"\", style=invis, width=0];\n  I -> 0;\n",
    );
    for (q, s) in t.states().iter().enumerate() {
        let mut attrs = String::new();
        if s.accepting {
            attrs.push_str(", shape=doublecircle");
        }
        if t.is_violated(q) {
            attrs.push_str(", style=filled, fillcolor=lightgrey");
        }
        let _ = writeln!(
            out,
            "  {q} [label=\"{q}\\n{}\"{attrs}];",
            dot_escape(&task_state_name(t, q))
        );
        for tr in &s.transitions {
            let _ = writeln!(
                out,
                "  {q} -> {} [label=\"{}\"];",
                tr.target,
                dot_escape(&tr.guard.to_text(name))
            );
        }
    }
    out.push_str("}\n");
    out
}

fn guard_json<A: Display>(g: &Guard, atoms: &[A]) -> Value {
    json!({
        "text": g.to_text(|i| atoms[i].to_string()),
        "cubes": g.cubes().iter().map(|c| json!({"positive": c.positive, "negative": c.negative})).collect::<Vec<_>>(),
    })
}

/// The TGBA/BA as JSON: atoms, acceptance sets and, per state, edges with guard text,
/// guard cubes over atom indices and marks.
pub fn json_tgba<A: Display>(t: &Tgba<A>) -> Value {
    json!({
        "kind": if t.is_state_based() { "buchi" } else { "tgba" },
        "formula": t.formula(),
        "atoms": t.atoms().iter().map(ToString::to_string).collect::<Vec<_>>(),
        "acceptance_sets": t.acceptance_names(),
        "initial": 0,
        "states": t.states().iter().enumerate().map(|(q, s)| json!({
            "id": q,
            "label": s.label,
            "accepting": t.is_accepting_state(q),
            "edges": s.edges.iter().map(|e| json!({
                "target": e.target,
                "guard": guard_json(&e.guard, t.atoms()),
                "marks": e.marks,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

/// The task automaton as JSON: atoms, and per state its flags (accepting, done,
/// violated), residual, self-loop guard and transitions.
pub fn json_task<A: Display>(t: &TaskAutomaton<A>) -> Value {
    json!({
        "kind": "task",
        "formula": t.formula(),
        "atoms": t.atoms().iter().map(ToString::to_string).collect::<Vec<_>>(),
        "initial": t.initial(),
        "done": t.done(),
        "violated": t.violated(),
        "states": t.states().iter().enumerate().map(|(q, s)| json!({
            "id": q,
            "accepting": s.accepting,
            "done": t.is_done(q),
            "violated": t.is_violated(q),
            "residual": s.residual,
            "self_loop": guard_json(&t.self_loop_guard(q), t.atoms()),
            "transitions": s.transitions.iter().map(|tr| json!({
                "target": tr.target,
                "guard": guard_json(&tr.guard, t.atoms()),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}
