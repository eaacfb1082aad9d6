//! Command-line pieces shared by `plan`, `run`, `paper` and `bench`.

use std::path::{Path, PathBuf};

use auv::error::invalid_input;
use model::{Formulation, MeshKind, Scenario, SolverKind};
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

/// `--solver` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Sequential quadratic programming with Clarabel QPs (the paper's method).
    Sqp,
    /// The primal-dual interior-point method (the default).
    Ipm,
}

impl From<SolverArg> for SolverKind {
    fn from(s: SolverArg) -> Self {
        match s {
            SolverArg::Sqp => SolverKind::Sqp,
            SolverArg::Ipm => SolverKind::Ipm,
        }
    }
}

/// `--tracker` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TrackerArg {
    /// The planned thrust only.
    OpenLoop,
    /// The planned thrust plus the PD corrector.
    Pd,
    /// The replanning loop: PD(+I) tracking, replanning from the measured state every
    /// `guidance.replan_period_s`.
    Replan,
}

impl From<TrackerArg> for tracker::Mode {
    fn from(t: TrackerArg) -> Self {
        match t {
            TrackerArg::OpenLoop => tracker::Mode::OpenLoop,
            TrackerArg::Pd => tracker::Mode::Pd,
            TrackerArg::Replan => tracker::Mode::Replan,
        }
    }
}

/// The modes of a `--tracker` list, in order, each once.
pub fn modes(trackers: &[TrackerArg]) -> Vec<tracker::Mode> {
    let mut modes: Vec<tracker::Mode> = Vec::new();
    for &t in trackers {
        let m = t.into();
        if !modes.contains(&m) {
            modes.push(m);
        }
    }
    modes
}

/// `--mesh` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MeshArg {
    /// The mesh of the nodes and segments, solved once.
    Fixed,
    /// Refined until the ODE error estimate meets --mesh-tol (planner::plan, refine.rs).
    Adaptive,
}

impl From<MeshArg> for MeshKind {
    fn from(m: MeshArg) -> Self {
        match m {
            MeshArg::Fixed => MeshKind::Fixed,
            MeshArg::Adaptive => MeshKind::Adaptive,
        }
    }
}

/// `--mesh` and `--mesh-tol`, shared by `plan` and `run`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct MeshArgs {
    /// Fixed mesh, or adaptive refinement of the plan until its ODE error estimate meets
    /// --mesh-tol (default: the scenario's `planner.mesh`, fixed unless it says otherwise).
    #[arg(long, value_enum)]
    pub mesh: Option<MeshArg>,

    /// Adaptive mesh: the largest relative ODE error per segment to refine to, in (0, 0.1]
    /// (default: the scenario's `planner.mesh_tol`, 1e-6).
    #[arg(long, value_name = "TOL", value_parser = mesh_tol, allow_hyphen_values = true)]
    pub mesh_tol: Option<f64>,
}

/// Parses `--mesh-tol`: a number in (0, 0.1].
fn mesh_tol(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if v > 0.0 && v <= 0.1 {
        Ok(v)
    } else {
        Err(format!("must be in (0, 0.1], got {s}"))
    }
}

/// Largest `--guess` CSV file, bytes (4 MiB): a guess at 400 LG points is about 80 KiB,
/// `plan_dense.csv` about 200 KiB.
pub const MAX_GUESS_BYTES: u64 = 4 << 20;

/// How far a `--guess` file's first and last rows may be from the scenario's start and
/// goal positions, m: 1 m or 5 % of the straight start-goal distance, whichever is larger.
pub fn guess_tolerance_m(sc: &Scenario) -> f64 {
    (0.05 * sc.straight_distance_m()).max(1.0)
}

/// Parses `--guess`: `linear`, `spline`, or a CSV file that must be readable as a guess
/// (checked here, before any planning starts): at most [`MAX_GUESS_BYTES`], and starting
/// and ending within [`guess_tolerance_m`] of the start and goal positions of every
/// scenario it is used for (`scenarios`: file and scenario).
///
/// # Errors
/// Invalid input naming the file and the reason.
pub fn guess(
    arg: Option<&str>,
    scenarios: &[(&Path, &Scenario)],
) -> anyhow::Result<Option<GuessChoice>> {
    let Some(s) = arg else { return Ok(None) };
    let choice = GuessChoice::parse(s);
    if let GuessChoice::File(path) = &choice {
        if let Ok(meta) = std::fs::metadata(path)
            && meta.len() > MAX_GUESS_BYTES
        {
            return Err(invalid_input(format!(
                "--guess {}: the file is {} bytes, more than the {MAX_GUESS_BYTES} bytes (4 MiB) \
                 a guess file may have",
                path.display(),
                meta.len()
            )));
        }
        let g =
            planner::guess::from_csv(path).map_err(|e| invalid_input(format!("--guess {}", e)))?;
        let states = &g.trajectory.states;
        let (Some(first), Some(last)) = (states.first(), states.last()) else {
            return Err(invalid_input(format!(
                "--guess {}: no rows",
                path.display()
            )));
        };
        for (file, sc) in scenarios {
            let tol = guess_tolerance_m(sc);
            for (row, end, what, want) in [
                ("last", last, "goal", &sc.goal),
                ("first", first, "start", &sc.start),
            ] {
                let d = (end[0] - want[0]).hypot(end[1] - want[1]);
                if d.is_nan() || d > tol {
                    return Err(invalid_input(format!(
                        "--guess {}: its {row} row is at ({}, {}), {d:.3} m from the {what} \
                         ({}, {}) of {}; a guess must {} within {tol:.3} m of it (1 m or 5 % of \
                         the start-goal distance, whichever is larger)",
                        path.display(),
                        end[0],
                        end[1],
                        want[0],
                        want[1],
                        file.display(),
                        if what == "goal" { "end" } else { "start" },
                    )));
                }
            }
        }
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

/// The multistart options of `plan`, `run` and `paper`.
#[derive(Debug, Clone, clap::Args)]
pub struct PortfolioArgs {
    /// Starts of the multistart portfolio: the plan's own guess, the spline and linear
    /// guesses, then routes in further homotopy classes; the best accepted plan wins (0 =
    /// automatic, 8; 1 = the single plan) [default: the scenario's `planner.starts`].
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u16).range(0..=model::MAX_STARTS as i64))]
    pub starts: Option<u16>,

    /// Worker threads of the portfolio (0 = one per core); the plans are the same on any
    /// number of threads [default: 0].
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=1024))]
    pub threads: u16,

    /// Wall-time budget of the whole portfolio, s: starts not begun by then are skipped,
    /// and each start gets at most the budget left (the result then depends on the
    /// machine's speed) [default: none, each start has planner.time_limit_s].
    #[arg(long, value_name = "S", value_parser = parse_budget)]
    pub budget_s: Option<f64>,
}

impl PortfolioArgs {
    /// The portfolio options for scenario `sc`.
    pub fn options(&self, sc: &Scenario) -> planner::multistart::PortfolioOptions {
        planner::multistart::PortfolioOptions {
            starts: self.starts.map_or(sc.planner.starts, usize::from),
            threads: usize::from(self.threads),
            budget: self.budget_s.map(std::time::Duration::from_secs_f64),
        }
    }
}

/// `--budget-s`: a finite number of seconds in (0, 86400].
fn parse_budget(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("expected a number of seconds, got {s:?}"))?;
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(v)
    } else {
        Err(format!("must be in (0, 86400] s, got {s}"))
    }
}
