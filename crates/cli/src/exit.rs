//! Exit codes and error reporting shared by every subcommand.

use std::io::Write;

/// What a subcommand reports when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Exit 0: the request was answered.
    Success,
    /// Exit 1: the request was well-formed but has no answer (no plan, formulas differ);
    /// the subcommand has already printed the reason.
    NoAnswer,
}

/// Prints an error chain the way every subcommand does and maps the outcome to the exit
/// code: errors are bad input (exit 2).
pub fn report(result: anyhow::Result<Status>) -> std::process::ExitCode {
    match result {
        Ok(Status::Success) => std::process::ExitCode::SUCCESS,
        Ok(Status::NoAnswer) => std::process::ExitCode::from(1),
        Err(error) => {
            if is_broken_pipe(&error) {
                return std::process::ExitCode::SUCCESS;
            }
            let _ = write_chain(&mut std::io::stderr().lock(), "limp failed", error.as_ref());
            std::process::ExitCode::from(2)
        }
    }
}

/// Writes `error` as `{prefix}: message` and one `  Cause:` line per source, leaving out
/// a cause whose text the line before already says (an error that quotes its source).
pub fn write_chain(
    out: &mut impl Write,
    prefix: &str,
    error: &(dyn std::error::Error + 'static),
) -> std::io::Result<()> {
    let mut said = error.to_string();
    writeln!(out, "{prefix}: {said}")?;
    let mut cause = error.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !said.contains(&text) {
            writeln!(out, "  Cause: {text}")?;
        }
        said = text;
        cause = c.source();
    }
    Ok(())
}

/// Whether a façade error means "no answer" rather than bad input: a referent of the
/// formula or plan grounds to nothing in the scene (exit 1, as `limp ground`). A pin to
/// an instance the referent does not match is bad input (the plan file is wrong).
pub fn is_no_answer(error: &limp_pipeline::Error) -> bool {
    match error {
        limp_pipeline::Error::Plan(limp_planner::Error::Grounding { source, .. })
        | limp_pipeline::Error::Verify(limp_planner::Error::Grounding { source, .. }) => {
            !matches!(source, limp_crd::Error::BadPin { .. })
        }
        _ => false,
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
