//! Errors of the pipeline that are the user's fault, and how to tell them from bugs.
//!
//! The binary maps an error to exit code 2 (invalid input) when [`is_user_error`] holds
//! for it, to exit code 1 (internal failure) otherwise.

use model::ScenarioError;
use planner::PlannerError;

/// An error caused by the user's input rather than by the program: a bad argument, an
/// objective the scenario does not define, an output directory that is in the way, ...
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidInput(pub String);

impl std::fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InvalidInput {}

/// An [`anyhow::Error`] carrying an [`InvalidInput`].
pub fn invalid_input(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(InvalidInput(msg.into()))
}

/// True when any error in the chain is the user's fault: an [`InvalidInput`], a
/// [`ScenarioError`] (unreadable, unparsable or invalid scenario file), or a
/// [`PlannerError`] about the input (an invalid option such as an unknown objective, or an
/// unreadable or malformed initial-guess file).
pub fn is_user_error(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.is::<ScenarioError>()
            || e.is::<InvalidInput>()
            || matches!(
                e.downcast_ref::<PlannerError>(),
                Some(PlannerError::InvalidInput { .. } | PlannerError::GuessFile { .. })
            )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planner_input_errors_are_the_users_but_others_are_not() {
        let objective = anyhow::Error::new(PlannerError::invalid("objective", "no such"));
        assert!(is_user_error(&objective));
        let guess = anyhow::Error::new(PlannerError::GuessFile {
            file: "g.csv".into(),
            reason: "cannot read".into(),
        });
        assert!(is_user_error(&guess.context("planning")));
        let non_finite = anyhow::Error::new(PlannerError::NonFinite {
            what: "plan result",
            iter: 3,
        });
        assert!(!is_user_error(&non_finite));
        assert!(!is_user_error(&anyhow::anyhow!("disk full")));
        assert!(is_user_error(&invalid_input("--out exists")));
    }
}
