//! Exit codes of `auv` and the mapping from errors to them.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | internal failure (a bug, an I/O error writing output, ...) |
//! | 2 | invalid input (a scenario file or a command-line argument is wrong) |
//! | 3 | the plan did not converge (a status, not a crash: results are still written) |
//! | 4 | a plan reported safe touches an obstacle: the certifier or the PD-tracked run says so |
//!
//! A command returns `anyhow::Result<Status>`. `Ok(status)` is an outcome the command has
//! already reported itself (for example `check` prints every invalid file and then returns
//! [`Status::InvalidInput`]); `Err(e)` is printed here as `error: ...` and mapped to a code
//! by [`status_of`].

use std::process::ExitCode;

/// How a command ended; each variant is one process exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Exit 0: everything worked.
    Success,
    /// Exit 1: internal failure.
    Internal,
    /// Exit 2: invalid input (scenario file or command line).
    InvalidInput,
    /// Exit 3: the planner ran but did not converge.
    NotConverged,
    /// Exit 4: a plan reported safe touches an obstacle (`auv run`, `auv paper`).
    Unsafe,
}

impl Status {
    /// The process exit code.
    pub fn code(self) -> u8 {
        match self {
            Status::Success => 0,
            Status::Internal => 1,
            Status::InvalidInput => 2,
            Status::NotConverged => 3,
            Status::Unsafe => 4,
        }
    }
}

impl From<Status> for ExitCode {
    fn from(s: Status) -> Self {
        ExitCode::from(s.code())
    }
}

/// The exit status an error maps to: [`Status::InvalidInput`] when the error is the user's
/// fault ([`auv::error::is_user_error`]: an unreadable, unparsable or invalid scenario, an
/// invalid option or guess file, an output directory in the way), otherwise
/// [`Status::Internal`].
pub fn status_of(err: &anyhow::Error) -> Status {
    if auv::error::is_user_error(err) {
        Status::InvalidInput
    } else {
        Status::Internal
    }
}

/// One line for an error and its causes, `outer: cause: ...`, skipping a cause whose text
/// the message already contains (several errors repeat their source in their own text).
pub fn message(err: &anyhow::Error) -> String {
    let mut msg = err.to_string();
    for cause in err.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    msg
}

/// Prints `error: <msg>` on stderr. Unlike `eprintln!` it never panics: if stderr is gone
/// there is nobody left to tell.
pub fn print_error(msg: impl std::fmt::Display) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr().lock(), "error: {msg}");
}

/// Prints `error: ...` on stderr for an `Err` and turns the result into the exit code.
pub fn finish(result: anyhow::Result<Status>) -> ExitCode {
    match result {
        Ok(status) => status.into(),
        Err(err) => {
            print_error(message(&err));
            status_of(&err).into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use auv::error::invalid_input;
    use model::ScenarioError;

    #[test]
    fn codes_are_the_documented_ones() {
        assert_eq!(Status::Success.code(), 0);
        assert_eq!(Status::Internal.code(), 1);
        assert_eq!(Status::InvalidInput.code(), 2);
        assert_eq!(Status::NotConverged.code(), 3);
        assert_eq!(Status::Unsafe.code(), 4);
    }

    #[test]
    fn scenario_errors_are_invalid_input_even_with_context() {
        let e = ScenarioError::Invalid {
            file: "a.toml".into(),
            field: "nodes".into(),
            reason: "must be in 2..=400, got 1".into(),
        };
        let err = anyhow::Error::new(e).context("loading the scenario");
        assert_eq!(status_of(&err), Status::InvalidInput);
        assert_eq!(
            message(&err),
            "loading the scenario: a.toml: nodes: must be in 2..=400, got 1"
        );
    }

    #[test]
    fn other_errors_are_internal() {
        let err = anyhow::anyhow!("solver workspace mismatch");
        assert_eq!(status_of(&err), Status::Internal);
        assert_eq!(
            status_of(&invalid_input("no objective `x`")),
            Status::InvalidInput
        );
    }

    #[test]
    fn message_skips_repeated_causes() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "not there");
        let e = ScenarioError::Io {
            file: "b.toml".into(),
            source: io,
        };
        assert_eq!(
            message(&anyhow::Error::new(e)),
            "b.toml: cannot read: not there"
        );
    }
}
