//! The one error type of the figures module.

use std::fmt;
use std::path::PathBuf;

/// Why a figure was not written. Every variant names the file concerned.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// The data cannot be drawn (empty, non-finite, inconsistent) or the output path is not a
    /// file path; nothing was written.
    InvalidInput {
        /// The figure file that was to be written.
        file: PathBuf,
        /// What was wrong, e.g. `planned[0] ("gpm")` or `hull_every_s`.
        what: String,
        /// Why.
        reason: String,
    },
    /// Rendering failed inside plotters (for example no usable font); nothing was written.
    Draw {
        /// The figure file that was being rendered.
        file: PathBuf,
        /// The renderer's message.
        reason: String,
    },
    /// The file could not be written (missing or read-only directory, disk full, ...).
    Io {
        /// The file that could not be written.
        file: PathBuf,
        /// What was being done: `cannot write`, `cannot rename into place`, ...
        action: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl PlotError {
    /// The figure file the error concerns.
    pub fn file(&self) -> &std::path::Path {
        match self {
            PlotError::InvalidInput { file, .. }
            | PlotError::Draw { file, .. }
            | PlotError::Io { file, .. } => file,
        }
    }
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::InvalidInput { file, what, reason } => {
                write!(f, "{}: {what}: {reason}", file.display())
            }
            PlotError::Draw { file, reason } => {
                write!(f, "{}: drawing failed: {reason}", file.display())
            }
            PlotError::Io {
                file,
                action,
                source,
            } => write!(f, "{}: {action}: {source}", file.display()),
        }
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PlotError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
