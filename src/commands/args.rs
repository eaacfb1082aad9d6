//! Command-line pieces shared by `plan`, `run` and `paper`.

use std::path::{Path, PathBuf};

use auv::error::invalid_input;
use model::{Formulation, Scenario};
use planner::GuessChoice;

/// `--formulation` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormulationArg {
    /// The paper's: point vehicle, obstacle constraints at the nodes only.
    Paper,
    /// Hull circumradius plus `planner.margin_m` kept clear on the whole continuous path.
    Safe,
}

impl From<FormulationArg> for Formulation {
    fn from(f: FormulationArg) -> Self {
        match f {
            FormulationArg::Paper => Formulation::Paper,
            FormulationArg::Safe => Formulation::Safe,
        }
    }
}

/// Parses `--guess`: `linear`, `spline`, or a CSV file that must be readable as a guess
/// (checked here, before any planning starts).
///
/// # Errors
/// Invalid input naming the file and the reason.
pub fn guess(arg: Option<&str>) -> anyhow::Result<Option<GuessChoice>> {
    let Some(s) = arg else { return Ok(None) };
    let choice = GuessChoice::parse(s);
    if let GuessChoice::File(path) = &choice {
        planner::guess::from_csv(path).map_err(|e| invalid_input(format!("--guess {}", e)))?;
    }
    Ok(Some(choice))
}

/// The objective `--objective` names, or the scenario's first.
///
/// # Errors
/// Invalid input when the scenario has no objective of that name.
pub fn objective<'a>(sc: &'a Scenario, file: &Path, name: Option<&str>) -> anyhow::Result<&'a str> {
    match name {
        None => Ok(sc.objectives[0].name.as_str()),
        Some(n) => sc.objective(n).map(|o| o.name.as_str()).ok_or_else(|| {
            invalid_input(format!(
                "{}: --objective {n:?}: the scenario has no such objective (it has: {})",
                file.display(),
                objective_names(sc)
            ))
        }),
    }
}

/// `min-time, joint`.
pub fn objective_names(sc: &Scenario) -> String {
    sc.objectives
        .iter()
        .map(|o| o.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Loads a scenario file.
///
/// # Errors
/// The [`model::ScenarioError`] (invalid input).
pub fn load(file: &Path) -> anyhow::Result<Scenario> {
    Ok(Scenario::from_file(file)?)
}

/// `dir/<scenario>/<objective>`.
pub fn case_dir(root: &Path, scenario: &str, objective: &str) -> PathBuf {
    root.join(scenario).join(objective)
}
