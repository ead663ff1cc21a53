//! `limp equiv A B`: decide whether two formulas accept the same infinite
//! words. Exit 0 when they do; exit 1 when they do not, printing a lasso word
//! (`u; cycle{v}`) that satisfies one and not the other.

use std::io::Write;

use crate::diagnostics::render_parse_error;
use crate::exit::Status;
use limp_automaton::{Equivalence, equivalent, format_word, shared_atoms};

/// Arguments of `limp equiv`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The first formula.
    formula_a: String,
    /// The second formula.
    formula_b: String,
}

fn parse(source: &str, which: &str) -> anyhow::Result<limp_ltl::Formula<limp_ltl::Atom>> {
    limp_ltl::parse(source).map_err(|err| {
        anyhow::Error::msg(render_parse_error(source, &err))
            .context(format!("formula {which} does not parse"))
    })
}

/// Runs `limp equiv`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let a = parse(&args.formula_a, "A")?;
    let b = parse(&args.formula_b, "B")?;
    let mut stdout = std::io::stdout().lock();
    let status = match equivalent(&a, &b) {
        Equivalence::Equal => {
            writeln!(stdout, "equivalent")?;
            Status::Success
        }
        Equivalence::Differ { word, in_a_not_b } => {
            let atoms = shared_atoms(&a, &b);
            let (yes, no) = if in_a_not_b { ("A", "B") } else { ("B", "A") };
            writeln!(stdout, "not equivalent")?;
            writeln!(stdout, "counterexample: {}", format_word(&word, &atoms))?;
            writeln!(stdout, "it satisfies {yes} but not {no}")?;
            Status::NoAnswer
        }
    };
    stdout.flush()?;
    Ok(status)
}
