//! `limp formula`: parse a CRD-LTL formula and report what limp reads in it — the
//! canonical print, co-safety and safety (with the reason when not), atoms, referents
//! and, with `--english`, the English reading (`docs/formulas.md`).

use std::io::Write;

use limp_ltl::{Atom, Formula};

use crate::diagnostics::render_parse_error;
use crate::exit::Status;

/// Arguments of `limp formula`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The formula (Spot-style LTL over skill predicates or plain propositions).
    #[arg(long)]
    ltl: String,
    /// Also show the negation normal form (of the simplified formula with --simplify).
    #[arg(long)]
    nnf: bool,
    /// Also show the simplified formula.
    #[arg(long)]
    simplify: bool,
    /// Also show the English reading.
    #[arg(long)]
    english: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `limp formula`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let formula = limp_ltl::parse(&args.ltl).map_err(|err| {
        anyhow::Error::msg(render_parse_error(&args.ltl, &err))
            .context("the --ltl formula does not parse")
    })?;
    let simplified = args.simplify.then(|| limp_ltl::simplify(&formula));
    let last = simplified.as_ref().unwrap_or(&formula);
    let nnf = args.nnf.then(|| limp_ltl::to_nnf(last));
    let analysed = nnf.as_ref().unwrap_or(last);
    let report = Report::new(
        &formula,
        simplified.as_ref(),
        nnf.as_ref(),
        analysed,
        args.english,
    );
    let mut stdout = std::io::stdout().lock();
    if args.json {
        writeln!(
            stdout,
            "{}",
            serde_json::to_string_pretty(&report.to_json())?
        )?;
    } else {
        report.write_text(&mut stdout)?;
    }
    stdout.flush()?;
    Ok(Status::Success)
}

struct Report {
    formula: String,
    simplified: Option<String>,
    nnf: Option<String>,
    co_safe: Result<(), String>,
    safe: Result<(), String>,
    atoms: Vec<String>,
    skill_arguments: Vec<String>,
    referents: Vec<String>,
    english: Option<String>,
}

impl Report {
    fn new(
        formula: &Formula<Atom>,
        simplified: Option<&Formula<Atom>>,
        nnf: Option<&Formula<Atom>>,
        analysed: &Formula<Atom>,
        english: bool,
    ) -> Self {
        Report {
            formula: formula.to_string(),
            simplified: simplified.map(ToString::to_string),
            nnf: nnf.map(ToString::to_string),
            co_safe: limp_ltl::check_co_safe(analysed).map_err(|why| why.to_string()),
            safe: limp_ltl::check_safe(analysed).map_err(|why| why.to_string()),
            atoms: analysed.atoms().iter().map(ToString::to_string).collect(),
            skill_arguments: analysed
                .skill_arguments()
                .iter()
                .map(ToString::to_string)
                .collect(),
            referents: analysed
                .referents()
                .iter()
                .map(ToString::to_string)
                .collect(),
            english: english.then(|| limp_ltl::english(analysed)),
        }
    }

    fn write_text(&self, out: &mut impl Write) -> std::io::Result<()> {
        let verdict = |r: &Result<(), String>| match r {
            Ok(()) => "yes".to_owned(),
            Err(why) => format!("no ({why})"),
        };
        writeln!(out, "formula:    {}", self.formula)?;
        if let Some(simplified) = &self.simplified {
            writeln!(out, "simplified: {simplified}")?;
        }
        if let Some(nnf) = &self.nnf {
            writeln!(out, "nnf:        {nnf}")?;
        }
        writeln!(out, "co-safe:    {}", verdict(&self.co_safe))?;
        writeln!(out, "safe:       {}", verdict(&self.safe))?;
        writeln!(out, "atoms:      {}", self.atoms.join(", "))?;
        writeln!(out, "referents:  {}", self.referents.join(", "))?;
        if let Some(english) = &self.english {
            writeln!(out, "english:    {english}")?;
        }
        Ok(())
    }

    fn to_json(&self) -> serde_json::Value {
        let reason = |r: &Result<(), String>| r.as_ref().err().cloned();
        let mut json = serde_json::json!({
            "formula": self.formula,
            "co_safe": self.co_safe.is_ok(),
            "co_safe_reason": reason(&self.co_safe),
            "safe": self.safe.is_ok(),
            "safe_reason": reason(&self.safe),
            "atoms": self.atoms,
            "skill_arguments": self.skill_arguments,
            "referents": self.referents,
        });
        if let Some(object) = json.as_object_mut() {
            for (key, value) in [
                ("simplified", &self.simplified),
                ("nnf", &self.nnf),
                ("english", &self.english),
            ] {
                if let Some(value) = value {
                    object.insert(key.to_owned(), serde_json::Value::String(value.clone()));
                }
            }
        }
        json
    }
}
