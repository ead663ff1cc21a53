//! The `limp` command-line tool: a thin shell over the library crates.
//!
//! The pipeline is composed in `limp_pipeline`; `main` only parses arguments,
//! dispatches to one module per subcommand under [`commands`], and turns the outcome
//! into an exit code: 0 success, 1 a well-formed request without an answer, 2 bad
//! input. Errors are printed as "limp failed" plus one "Cause:" line per error in the
//! chain; never a panic.
#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "the CLI talks to the terminal"
)]

mod commands;
mod diagnostics;
mod exit;
mod grounding_args;
mod llm_args;
mod ranges;
mod svg;

use clap::{Parser, Subcommand};

/// limp: verifiably follow natural-language instructions with a mobile manipulator.
#[derive(Debug, Parser)]
#[command(name = "limp", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Show the automaton of an LTL formula (HOA, DOT or JSON).
    Automaton(commands::automaton::Args),
    /// Decide whether two formulas are language-equivalent (exit 0 equal, 1 different).
    Equiv(commands::equiv::Args),
    /// Carry a plan out in the simulator under the runtime monitor, replanning as needed.
    Execute(commands::execute::Args),
    /// Run FMT* on one benchmark problem (`fmt-bench-problem/1`).
    Fmt(commands::fmt::Args),
    /// Parse a CRD-LTL formula: canonical form, co-safety, atoms, referents, English.
    Formula(commands::formula::Args),
    /// Plan an instruction in a scene: translate, ground, plan, verify (the main job).
    Plan(commands::plan::Args),
    /// Resolve a referent descriptor against a scene: the matching instance ids.
    Ground(commands::ground::Args),
    /// Build a scene MCAP from a spec, or inspect a scene.
    Scene(commands::scene::Args),
    /// Verify a plan JSON against its formula and a scene.
    Verify(commands::verify::Args),
    /// Translate an instruction to CRD-LTL (or `--eval` a labelled instruction set).
    Translate(commands::translate::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Automaton(args) => commands::automaton::run(args),
        Command::Equiv(args) => commands::equiv::run(args),
        Command::Execute(args) => commands::execute::run(args),
        Command::Fmt(args) => commands::fmt::run(args),
        Command::Formula(args) => commands::formula::run(args),
        Command::Ground(args) => commands::ground::run(args),
        Command::Plan(args) => commands::plan::run(args),
        Command::Scene(args) => commands::scene::run(args),
        Command::Translate(args) => commands::translate::run(args),
        Command::Verify(args) => commands::verify::run(args),
    };
    exit::report(result)
}
