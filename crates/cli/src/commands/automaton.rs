//! `limp automaton`: print the automaton of a formula — the task automaton
//! the planner follows, the transition-based generalised Büchi automaton (TGBA) or its
//! state-based degeneralisation — as HOA v1, Graphviz DOT or JSON.

use std::io::Write;

use crate::diagnostics::render_parse_error;
use crate::exit::Status;
use limp_automaton::{TaskAutomaton, Tgba, print};

/// Which automaton to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// The deterministic, minimal task automaton over finite traces (co-safe goal plus
    /// safety constraints).
    Task,
    /// The transition-based generalised Büchi automaton (any LTL formula).
    Buchi,
    /// The state-based (degeneralised) Büchi automaton.
    Ba,
}

/// The output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Hanoi Omega-Automata v1 (Spot's `autfilt` reads it).
    Hoa,
    /// Graphviz DOT.
    Dot,
    /// JSON.
    Json,
}

/// Arguments of `limp automaton`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The formula (Spot-style LTL over skill predicates or plain propositions).
    #[arg(long)]
    ltl: String,
    /// Which automaton.
    #[arg(long, value_enum, default_value_t = Kind::Task)]
    kind: Kind,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Hoa)]
    format: Format,
}

/// Runs `limp automaton`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let formula = limp_ltl::parse(&args.ltl).map_err(|err| {
        anyhow::Error::msg(render_parse_error(&args.ltl, &err))
            .context("the --ltl formula does not parse")
    })?;
    let text = match args.kind {
        Kind::Task => {
            let task = TaskAutomaton::new(&formula).map_err(|err| {
                anyhow::Error::new(err)
                    .context("the --ltl formula has no task automaton (try --kind buchi)")
            })?;
            match args.format {
                Format::Hoa => print::hoa_task(&task),
                Format::Dot => print::dot_task(&task),
                Format::Json => format!(
                    "{}\n",
                    serde_json::to_string_pretty(&print::json_task(&task))?
                ),
            }
        }
        Kind::Buchi | Kind::Ba => {
            let mut aut = Tgba::new(&formula);
            if args.kind == Kind::Ba {
                aut = aut.degeneralize();
            }
            match args.format {
                Format::Hoa => print::hoa_tgba(&aut),
                Format::Dot => print::dot_tgba(&aut),
                Format::Json => format!(
                    "{}\n",
                    serde_json::to_string_pretty(&print::json_tgba(&aut))?
                ),
            }
        }
    };
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(Status::Success)
}
