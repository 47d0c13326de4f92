//! Errors of the neurotrack library. Every variant keeps its source; the CLI maps them to exit
//! codes.

use crate::output::printable_text;
use std::path::PathBuf;

/// A boxed error source (for file problems whose cause is not an `io::Error`).
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// An error of the neurotrack library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration breaks a rule; names the field and the rule.
    #[error(
        "invalid configuration: `{}`: {}",
        printable_text(field),
        printable_text(rule)
    )]
    Config {
        /// Dotted path of the offending field (e.g. `disturbance.d1`).
        field: String,
        /// The rule that is broken, in words.
        rule: String,
    },
    /// A TOML text could not be parsed (or does not match the schema).
    #[error("cannot parse {}: {}", printable_text(what), printable_text(&source.to_string()))]
    Parse {
        /// What was parsed (file name or preset).
        what: String,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// A JSON file could not be read as what it should be.
    #[error("cannot parse {}: {}", printable_text(what), printable_text(&source.to_string()))]
    Json {
        /// What was parsed (file name).
        what: String,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// An output or input file problem.
    #[error("{}: {}", printable_text(&path.display().to_string()), printable_text(&source.to_string()))]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong (an `io::Error`, or a message).
        #[source]
        source: BoxError,
    },
    /// A CSV file could not be written or read.
    #[error("{}: {}", printable_text(&path.display().to_string()), printable_text(&source.to_string()))]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        #[source]
        source: csv::Error,
    },
    /// The LMI problem of a design stage has no solution.
    #[error("{stage}: {source}")]
    DesignInfeasible {
        /// The stage (`inequality (15)`, `Theorem 2`).
        stage: String,
        /// The design crate's error (an infeasibility certificate).
        #[source]
        source: neurotrack_design::DesignError,
    },
    /// A design stage failed for another reason (solver, certification).
    #[error("{stage}: {source}")]
    Design {
        /// The stage (`inequality (15)`, `Theorem 2`).
        stage: String,
        /// The design crate's error.
        #[source]
        source: neurotrack_design::DesignError,
    },
    /// A user controller refused its reset.
    #[error("user controller `{}`: {}", printable_text(label), printable_text(&source.to_string()))]
    UserController {
        /// Its label.
        label: String,
        /// Its error.
        #[source]
        source: BoxError,
    },
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// The work was stopped through [`crate::Progress::cancelled`].
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// A configuration error.
    pub fn config(field: impl Into<String>, rule: impl Into<String>) -> Self {
        Error::Config {
            field: field.into(),
            rule: rule.into(),
        }
    }

    /// A file problem about `path` (an `io::Error`, another error, or a message).
    pub fn io(path: impl Into<PathBuf>, e: impl Into<BoxError>) -> Self {
        Error::Io {
            path: path.into(),
            source: e.into(),
        }
    }

    /// A TOML parse error of `what`.
    pub fn parse(what: impl Into<String>, source: toml::de::Error) -> Self {
        Error::Parse {
            what: what.into(),
            source,
        }
    }

    /// A CSV error about `path`.
    pub fn csv(path: impl Into<PathBuf>, source: csv::Error) -> Self {
        Error::Csv {
            path: path.into(),
            source,
        }
    }

    /// A design error of `stage`: [`Error::DesignInfeasible`] when the design crate reports
    /// infeasibility, else [`Error::Design`].
    pub fn design(stage: impl Into<String>, source: neurotrack_design::DesignError) -> Self {
        let stage = stage.into();
        if source.is_infeasible() {
            Error::DesignInfeasible { stage, source }
        } else {
            Error::Design { stage, source }
        }
    }
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// A validation warning: the scenario runs, but something in it deserves a look.
///
/// Displayed short (`field: summary (details in metrics.json)`), for a terminal; serialised in
/// full (`field: detail`) into metrics.json's `warnings`.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// Dotted path of the field concerned.
    pub field: String,
    /// One short phrase.
    pub summary: String,
    /// The full explanation.
    pub detail: String,
}

impl Warning {
    /// The full text, `field: detail` (as in metrics.json).
    pub fn full(&self) -> String {
        format!("{}: {}", self.field, self.detail)
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} (details in metrics.json `warnings`)",
            self.field, self.summary
        )
    }
}

impl serde::Serialize for Warning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.full())
    }
}
