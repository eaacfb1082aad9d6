//! `auv view`: the desktop viewer. The command always exists; without the `viewer`
//! feature it says how to rebuild and exits with 2.

use std::path::PathBuf;

use crate::exit::Status;

/// What a build without the `viewer` feature says.
#[cfg_attr(feature = "viewer", allow(dead_code))]
pub const NO_VIEWER: &str = "built without the `viewer` feature: rebuild with \
    `cargo run --release --features viewer -- view`";

/// Arguments of `auv view`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Open the desktop viewer on a scenario or on the results of `auv run` (feature `viewer`)",
    long_about = "Open a window that shows a scenario: the area, the obstacles, the planned \
        path with hull outlines, the tracked paths (open loop and PD) and the vehicle at the \
        slider time; plots of thrust with its bounds, velocities and clearance against time; \
        the summary numbers. Pick the objective, the initial guess, the formulation and N, \
        and re-plan: planning runs in the background and a failed plan is shown in the \
        window.\n\n\
        With --results DIR (the output directory of `auv run --out DIR`), the plans and \
        tracked runs written there for the scenario are shown without re-planning. Without \
        a scenario file, scenarios/paper.toml is opened (the built-in copy of the paper \
        scenario when that file is not there).\n\n\
        Needs the `viewer` feature: cargo run --release --features viewer -- view",
    after_help = "Exit status: 0 the window was closed, 2 invalid input (scenario file, results \
        directory) or a build without the `viewer` feature, 1 no window could be opened.\n\n\
        Examples:\n    auv view\n    auv view scenarios/narrow.toml\n    \
        auv run scenarios/paper.toml --out reports/run && auv view --results reports/run"
)]
pub struct Args {
    /// Scenario file (TOML) [default: scenarios/paper.toml].
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,

    /// Show the results of a finished `auv run --out DIR` for the scenario.
    #[arg(long, value_name = "DIR")]
    pub results: Option<PathBuf>,
}

/// Runs `auv view`.
///
/// # Errors
/// Invalid input for a bad scenario or results directory; an internal error when no window
/// can be opened.
#[cfg(feature = "viewer")]
pub fn run(a: &Args) -> anyhow::Result<Status> {
    use auv::viewer_state::{DEFAULT_SCENARIO, ViewerState};
    let mut state = match &a.scenario {
        Some(path) => ViewerState::open_scenario(path)?,
        None if std::path::Path::new(DEFAULT_SCENARIO).is_file() => {
            ViewerState::open_scenario(std::path::Path::new(DEFAULT_SCENARIO))?
        }
        None => ViewerState::new(
            model::Scenario::paper(),
            PathBuf::from("built-in paper scenario"),
        ),
    };
    if let Some(dir) = &a.results {
        state.load_results(dir)?;
    }
    auv::viewer::run(state)?;
    Ok(Status::Success)
}

/// Runs `auv view` in a build without the viewer: says how to rebuild.
///
/// # Errors
/// Always: invalid input (exit code 2) with [`NO_VIEWER`].
#[cfg(not(feature = "viewer"))]
pub fn run(a: &Args) -> anyhow::Result<Status> {
    let _ = (&a.scenario, &a.results);
    Err(auv::error::invalid_input(NO_VIEWER))
}

#[cfg(all(test, not(feature = "viewer")))]
mod tests {
    use super::*;

    #[test]
    fn without_the_feature_view_says_how_to_rebuild_and_is_exit_2() {
        let err = run(&Args {
            scenario: None,
            results: None,
        })
        .expect_err("no viewer in this build");
        assert_eq!(crate::exit::status_of(&err), Status::InvalidInput);
        assert_eq!(Status::InvalidInput.code(), 2);
        let msg = err.to_string();
        assert!(msg.contains("built without the `viewer` feature"), "{msg}");
        assert!(
            msg.contains("cargo run --release --features viewer -- view"),
            "{msg}"
        );
    }
}
