//! The one error type of limp-scene-io, with its context (file, field path, object id,
//! MCAP topic) as data.

use std::fmt;
use std::path::PathBuf;

/// One problem with one field of a scene, named by its path (`objects[3].size`) and,
/// when the field belongs to a named object, the object's id.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// Path of the offending field: `objects[3].size`, `robot.start`, or for scene MCAPs
    /// `/scene/objects: entities[3].cubes[0].size`.
    pub field: String,
    /// Id of the object the field belongs to, when it has one.
    pub id: Option<String>,
    /// What is wrong, with the offending value.
    pub message: String,
}

impl FieldError {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            id: None,
            message: message.into(),
        }
    }

    pub(crate) fn with_id(mut self, id: Option<&str>) -> Self {
        self.id = id.map(str::to_owned);
        self
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.field)?;
        if let Some(id) = &self.id {
            write!(f, " (id `{}`)", limp_crd::shown::quote(id))?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Every problem found in one scene, in field order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldErrors(pub Vec<FieldError>);

impl fmt::Display for FieldErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

/// What can go wrong reading or writing a scene.
///
/// # When this occurs
/// A file cannot be read or written; a scene spec is not valid JSON of the spec's shape;
/// a scene's values are invalid (NaN, outside the bounds, absurd sizes, duplicate ids, the
/// robot starting inside an obstacle); a URDF cannot be read or has no usable collision
/// geometry; an MCAP file is corrupt, truncated, or is a valid MCAP that is not a limp scene.
///
/// # How to handle
/// All variants are bad input: the CLI prints them (with the file as context) and exits 2.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The spec is not JSON of the spec's shape (syntax error, wrong type, unknown field).
    #[error("at `{field}` (line {line}, column {column}): {message}")]
    SpecSyntax {
        /// Path of the field where parsing stopped (`objects[2].center`, `.` for the root).
        field: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// The scene's values are invalid; every problem found is listed.
    #[error("invalid scene: {0}")]
    Invalid(FieldErrors),
    /// The robot's URDF cannot be used.
    #[error("robot URDF {}: {message}", path.display())]
    Urdf {
        /// The URDF file as given (resolved against the spec's directory).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The file is not a readable MCAP (bad magic, truncated, corrupt record).
    #[error("corrupt or truncated MCAP: {message}")]
    Mcap {
        /// What the MCAP reader found.
        message: String,
    },
    /// The file is a valid MCAP but not a limp scene (a topic is missing or has the wrong
    /// schema).
    #[error("not a limp scene: {reason}")]
    NotAScene {
        /// Which topic is missing or which schema is wrong.
        reason: String,
    },
    /// A message on a scene topic cannot be decoded or has invalid content.
    #[error("topic {topic}: {message}")]
    Message {
        /// The topic.
        topic: String,
        /// What is wrong (field and value).
        message: String,
    },
}

impl Error {
    pub(crate) fn invalid(errors: Vec<FieldError>) -> Self {
        Self::Invalid(FieldErrors(errors))
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// The field errors, when this is [`Error::Invalid`].
    pub fn field_errors(&self) -> &[FieldError] {
        match self {
            Self::Invalid(FieldErrors(errors)) => errors,
            _ => &[],
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
