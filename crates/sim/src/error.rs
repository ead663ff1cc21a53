//! The crate's one error type: reading and validating an events file, checking a
//! [`crate::SimConfig`], building the simulated world, writing a trace.

use std::path::PathBuf;

/// Why a simulator could not be set up, or a file not read or written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The events file is not well-formed JSON of the expected shape.
    #[error("{file}:{line}:{column}: {field}: {message}")]
    Parse {
        /// The file (or `<string>` for text given directly).
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// Field path at the error (`events[2].at`), `.` at the top level.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A value is out of range or names something the scene does not have.
    #[error("{field}: {message}")]
    Invalid {
        /// Field path (`events[2].move_object.id`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A configuration value is out of range.
    #[error("config.{field}: {message}")]
    Config {
        /// The [`crate::SimConfig`] field.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A trace could not be written (serialisation or the atomic write).
    #[error("cannot write the trace: {0}")]
    Trace(String),
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
