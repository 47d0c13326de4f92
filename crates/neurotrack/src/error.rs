//! Errors of the neurotrack library, with the exit codes the CLI maps them to.

use std::path::PathBuf;

/// An error of the neurotrack library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration breaks a rule; names the field and the rule. Exit code 2.
    #[error("invalid configuration: `{field}`: {rule}")]
    Config {
        /// Dotted path of the offending field (e.g. `disturbance.d1`).
        field: String,
        /// The rule that is broken, in words.
        rule: String,
    },
    /// A TOML file could not be parsed. Exit code 2.
    #[error("cannot parse {what}: {message}")]
    Parse {
        /// What was parsed (file name or preset).
        what: String,
        /// The parser's message.
        message: String,
    },
    /// An output or input file problem. Exit code 1.
    #[error("{path}: {message}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// An LMI design is infeasible or failed. Exit code 3.
    #[error("{0}")]
    Design(String),
}

impl Error {
    /// A configuration error.
    pub fn config(field: impl Into<String>, rule: impl Into<String>) -> Self {
        Error::Config {
            field: field.into(),
            rule: rule.into(),
        }
    }

    /// An I/O error about `path`.
    pub fn io(path: impl Into<PathBuf>, e: impl std::fmt::Display) -> Self {
        Error::Io {
            path: path.into(),
            message: e.to_string(),
        }
    }

    /// The process exit code the CLI uses for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Config { .. } | Error::Parse { .. } => 2,
            Error::Io { .. } => 1,
            Error::Design(_) => 3,
        }
    }
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
