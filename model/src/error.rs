//! Errors of the model crate.

use std::path::PathBuf;

/// A scenario file that could not be read, parsed or validated.
///
/// Every variant names the file; parse and validation errors also name the field
/// (a dotted path such as `obstacles[2].radii`) and the reason.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a value has the wrong type, a key is missing or
    /// unknown.
    #[error("{file}: {field}: {reason}{}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Parse {
        /// The file.
        file: PathBuf,
        /// Dotted path of the offending key (`.` for the document itself).
        field: String,
        /// What is wrong.
        reason: String,
        /// 1-based line, where known.
        line: Option<usize>,
    },
    /// The file parsed but a value is out of its valid range or inconsistent.
    #[error("{file}: {field}: {reason}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted path of the offending field.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

impl ScenarioError {
    /// The field the error names (`None` for I/O errors).
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Io { .. } => None,
            ScenarioError::Parse { field, .. } | ScenarioError::Invalid { field, .. } => {
                Some(field)
            }
        }
    }

    /// The reason text (`None` for I/O errors).
    pub fn reason(&self) -> Option<&str> {
        match self {
            ScenarioError::Io { .. } => None,
            ScenarioError::Parse { reason, .. } | ScenarioError::Invalid { reason, .. } => {
                Some(reason)
            }
        }
    }
}
