//! The campaign spec: a TOML file saying how the cases are drawn, planned and flown.
//!
//! ```toml
//! name = "fields"          # names the cases: fields-0, fields-1, ...
//! seed = 0                 # master seed: case K is drawn from seed + K
//! cases = 40
//! trackers = ["pd"]        # of "pd", "open-loop", "replan"
//! arrival_tol_m = 0.1      # a PD run arrived when it ends this close to the goal
//!
//! [field]                  # the generator (`auv::fields::FieldSpec`; every key optional)
//! width_m = [30.0, 60.0]
//! obstacles = [3, 20]
//!
//! [plan]                   # every key optional: the paper scenario's settings otherwise
//! objectives = ["min-time", "joint"]
//! guesses = ["spline", "linear"]
//! starts = 1               # multistart portfolio size (0 = automatic)
//! solver = "ipm"
//! formulation = "safe"
//!
//! [disturbances]           # drawn per case from its own stream (every key optional)
//! current_mps = [0.0, 0.2] # current speed range; the direction is uniform
//! hydro_scale = [0.9, 1.1] # model mismatch: factor on the hydrodynamic coefficients
//! noise_position_m = 0.05  # the PD tracker's measurement noise (standard deviations)
//! ```
//!
//! The base of every case is the built-in paper scenario (vehicle, hull, bounds on speed
//! and thrust, planner settings); the spec changes what it names. Unknown keys, values of
//! the wrong type and values out of range are errors naming the key
//! ([`model::ScenarioError`], exit 2).

use std::path::Path;

use model::{Formulation, GuessKind, Scenario, ScenarioError, SolverKind};
use serde::Deserialize;
use tracker::Mode;

use crate::fields::FieldSpec;

/// Most cases one campaign may have.
pub const MAX_CASES: usize = 1_000_000;

/// The whole spec file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Campaign name: ASCII letters, digits, `-` and `_`.
    pub name: String,
    /// One line on what the campaign is for.
    #[serde(default)]
    pub description: Option<String>,
    /// Master seed; case K is drawn from `seed + K` (wrapping).
    pub seed: u64,
    /// Number of cases.
    pub cases: usize,
    /// Tracker modes flown for every successful plan (default both).
    #[serde(default = "default_trackers")]
    pub trackers: Vec<String>,
    /// A tracked run arrived when it ends within this distance of the goal, m (default 0.1).
    #[serde(default = "default_arrival_tol_m")]
    pub arrival_tol_m: f64,
    /// How the fields are drawn.
    #[serde(default)]
    pub field: FieldSpec,
    /// How every case is planned.
    #[serde(default)]
    pub plan: PlanSpec,
    /// What disturbs the simulated vehicle.
    #[serde(default)]
    pub disturbances: Disturbances,
}

fn default_trackers() -> Vec<String> {
    Mode::ALL.iter().map(|m| m.as_str().to_string()).collect()
}

fn default_arrival_tol_m() -> f64 {
    0.1
}

/// The `[plan]` table: each key overrides the base scenario's setting.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Objectives planned for every case, by name (default all of the base scenario's).
    pub objectives: Option<Vec<String>>,
    /// Initial guesses, each planned for every objective (default the base's).
    pub guesses: Option<Vec<String>>,
    /// Multistart portfolio size, 0 = automatic (default the base's `planner.starts`).
    pub starts: Option<usize>,
    /// `ipm` or `sqp` (default the base's).
    pub solver: Option<String>,
    /// `safe` or `paper` (default the base's).
    pub formulation: Option<String>,
    /// Planner wall-clock limit per plan, s (default the base's).
    pub time_limit_s: Option<f64>,
}

/// The `[disturbances]` table: ranges drawn uniformly per case.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Disturbances {
    /// Speed of the water current, m/s; its direction is uniform in [−π, π).
    pub current_mps: [f64; 2],
    /// Factor on every hydrodynamic coefficient of the simulated vehicle.
    pub hydro_scale: [f64; 2],
    /// Standard deviation of the PD tracker's position measurement noise (x and y), m.
    pub noise_position_m: f64,
    /// Standard deviation of its heading noise, rad.
    pub noise_heading_rad: f64,
    /// Standard deviation of its surge and sway speed noise, m/s.
    pub noise_velocity_mps: f64,
    /// Standard deviation of its yaw-rate noise, rad/s.
    pub noise_yaw_rate_radps: f64,
}

impl Default for Disturbances {
    fn default() -> Self {
        Self {
            current_mps: [0.0, 0.0],
            hydro_scale: [1.0, 1.0],
            noise_position_m: 0.0,
            noise_heading_rad: 0.0,
            noise_velocity_mps: 0.0,
            noise_yaw_rate_radps: 0.0,
        }
    }
}

/// A campaign spec, checked: everything a case needs, resolved against the base scenario.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The file as read.
    pub file: SpecFile,
    /// The exact text of the file (a resumed or merged campaign must have the same).
    pub text: String,
    /// The base scenario with the `[plan]` settings applied.
    pub base: Scenario,
    /// Objectives, by name, in order.
    pub objectives: Vec<String>,
    /// Guesses, in order.
    pub guesses: Vec<GuessKind>,
    /// Tracker modes, in order.
    pub trackers: Vec<Mode>,
}

impl Spec {
    /// Reads and checks a spec file.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file and the key.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = model::toml_file::read_text(path)?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and checks spec text; `file` is used in error messages only.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file and the key.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let spec: SpecFile = model::toml_file::parse(text, file)?;
        let bad = |field: &str, reason: String| ScenarioError::Invalid {
            file: file.to_path_buf(),
            field: field.to_string(),
            reason,
        };
        let s = &spec;
        if s.name.is_empty()
            || s.name.len() > 64
            || !s
                .name
                .bytes()
                .all(|c| c.is_ascii_alphanumeric() || c == b'-' || c == b'_')
        {
            return Err(bad(
                "name",
                format!(
                    "need 1 to 64 ASCII letters, digits, '-' or '_' (it names files), got {:?}",
                    s.name
                ),
            ));
        }
        if !(1..=MAX_CASES).contains(&s.cases) {
            return Err(bad(
                "cases",
                format!("need 1 ..= {MAX_CASES}, got {}", s.cases),
            ));
        }
        if !(s.arrival_tol_m.is_finite() && s.arrival_tol_m > 0.0) {
            return Err(bad(
                "arrival_tol_m",
                format!("need a finite distance > 0 m, got {}", s.arrival_tol_m),
            ));
        }
        let trackers = parse_list(&s.trackers, "trackers", |t| t.parse::<Mode>().ok())
            .map_err(|r| bad("trackers", r))?;
        s.field
            .validate()
            .map_err(|b| bad(&format!("field.{}", b.field), b.reason))?;
        check_disturbances(&s.disturbances).map_err(|(field, reason)| bad(&field, reason))?;
        let mut base = Scenario::paper();
        let p = &s.plan;
        if let Some(n) = p.starts {
            base.planner.starts = n;
        }
        if let Some(v) = &p.solver {
            base.planner.solver = match v.as_str() {
                "ipm" => SolverKind::Ipm,
                "sqp" => SolverKind::Sqp,
                _ => {
                    return Err(bad(
                        "plan.solver",
                        format!("expected \"ipm\" or \"sqp\", got {v:?}"),
                    ));
                }
            };
        }
        if let Some(v) = &p.formulation {
            base.planner.formulation = match v.as_str() {
                "safe" => Formulation::Safe,
                "paper" => Formulation::Paper,
                _ => {
                    return Err(bad(
                        "plan.formulation",
                        format!("expected \"safe\" or \"paper\", got {v:?}"),
                    ));
                }
            };
        }
        if let Some(t) = p.time_limit_s {
            base.planner.time_limit_s = t;
        }
        // the base's own checks name the scenario key; report it as the spec's
        base.check(file).map_err(|e| {
            let key = e.field().unwrap_or(".").to_string();
            let field = match key.as_str() {
                "planner.starts" => "plan.starts".to_string(),
                "planner.time_limit_s" => "plan.time_limit_s".to_string(),
                _ => format!("plan ({key})"),
            };
            bad(&field, e.to_string())
        })?;
        let objectives = match &p.objectives {
            None => base.objectives.iter().map(|o| o.name.clone()).collect(),
            Some(list) => parse_list(list, "plan.objectives", |o| {
                base.objective(o).map(|o| o.name.clone())
            })
            .map_err(|r| bad("plan.objectives", r))?,
        };
        let guesses = match &p.guesses {
            None => vec![base.initial_guess],
            Some(list) => parse_list(list, "plan.guesses", |g| match g {
                "linear" => Some(GuessKind::Linear),
                "spline" => Some(GuessKind::Spline),
                _ => None,
            })
            .map_err(|r| bad("plan.guesses", r))?,
        };
        Ok(Spec {
            file: spec,
            text: text.to_string(),
            base,
            objectives,
            guesses,
            trackers,
        })
    }

    /// Plans per case: objectives × guesses.
    pub fn plans_per_case(&self) -> usize {
        self.objectives.len() * self.guesses.len()
    }
}

/// Checks the `[disturbances]` ranges: the offending key and why.
fn check_disturbances(d: &Disturbances) -> Result<(), (String, String)> {
    for (field, [lo, hi], least, most) in [
        (
            "current_mps",
            d.current_mps,
            0.0,
            model::scenario::MAX_CURRENT_MPS,
        ),
        (
            "hydro_scale",
            d.hydro_scale,
            1.0 / model::scenario::MAX_HYDRO_SCALE,
            model::scenario::MAX_HYDRO_SCALE,
        ),
    ] {
        if !(lo.is_finite() && hi.is_finite() && least <= lo && lo <= hi && hi <= most) {
            return Err((
                format!("disturbances.{field}"),
                format!("need {least} <= lo <= hi <= {most}, got [{lo}, {hi}]"),
            ));
        }
    }
    use model::scenario::{
        MAX_NOISE_HEADING_RAD, MAX_NOISE_POSITION_M, MAX_NOISE_VELOCITY_MPS,
        MAX_NOISE_YAW_RATE_RADPS,
    };
    for (field, v, most) in [
        ("noise_position_m", d.noise_position_m, MAX_NOISE_POSITION_M),
        (
            "noise_heading_rad",
            d.noise_heading_rad,
            MAX_NOISE_HEADING_RAD,
        ),
        (
            "noise_velocity_mps",
            d.noise_velocity_mps,
            MAX_NOISE_VELOCITY_MPS,
        ),
        (
            "noise_yaw_rate_radps",
            d.noise_yaw_rate_radps,
            MAX_NOISE_YAW_RATE_RADPS,
        ),
    ] {
        if !(v.is_finite() && (0.0..=most).contains(&v)) {
            return Err((
                format!("disturbances.{field}"),
                format!("need a standard deviation in [0, {most}], got {v}"),
            ));
        }
    }
    Ok(())
}

/// Parses a non-empty list of distinct names with `parse`.
fn parse_list<T: PartialEq>(
    names: &[String],
    what: &str,
    parse: impl Fn(&str) -> Option<T>,
) -> Result<Vec<T>, String> {
    if names.is_empty() {
        return Err(format!("{what} must name at least one"));
    }
    let mut out = Vec::with_capacity(names.len());
    for n in names {
        let v = parse(n).ok_or_else(|| format!("unknown name {n:?}"))?;
        if out.contains(&v) {
            return Err(format!("{n:?} is listed twice"));
        }
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Spec, ScenarioError> {
        Spec::from_toml_str(text, Path::new("c.toml"))
    }

    const MINIMAL: &str = "name = \"t\"\nseed = 3\ncases = 5\n";

    #[test]
    fn a_minimal_spec_takes_the_paper_scenarios_settings() {
        let s = parse(MINIMAL).expect("valid");
        let paper = Scenario::paper();
        assert_eq!(s.objectives, ["min-time", "joint"]);
        assert_eq!(s.guesses, [paper.initial_guess]);
        assert_eq!(s.trackers, Mode::ALL);
        assert_eq!(s.base.planner, paper.planner);
        assert_eq!(s.file.field, FieldSpec::default());
        assert_eq!(s.plans_per_case(), 2);
    }

    #[test]
    fn plan_settings_override_the_base() {
        let s = parse(&format!(
            "{MINIMAL}[plan]\nobjectives = [\"joint\"]\nguesses = [\"linear\", \"spline\"]\n\
             starts = 4\nsolver = \"sqp\"\nformulation = \"paper\"\ntime_limit_s = 7.5\n"
        ))
        .expect("valid");
        assert_eq!(s.objectives, ["joint"]);
        assert_eq!(s.guesses, [GuessKind::Linear, GuessKind::Spline]);
        assert_eq!(s.base.planner.starts, 4);
        assert_eq!(s.base.planner.solver, SolverKind::Sqp);
        assert_eq!(s.base.planner.formulation, Formulation::Paper);
        assert!((s.base.planner.time_limit_s - 7.5).abs() < 1e-12);
    }

    #[test]
    fn bad_specs_name_the_key() {
        for (text, field) in [
            ("seed = 1\ncases = 2\n", "name"),
            ("name = \"a b\"\nseed = 1\ncases = 2\n", "name"),
            ("name = \"a\"\nseed = -1\ncases = 2\n", "seed"),
            ("name = \"a\"\nseed = 1\ncases = 0\n", "cases"),
            ("name = \"a\"\nseed = 1\ncases = 2\ncolour = 1\n", "colour"),
            (&format!("{MINIMAL}trackers = [\"lqr\"]\n"), "trackers"),
            (&format!("{MINIMAL}trackers = []\n"), "trackers"),
            (&format!("{MINIMAL}arrival_tol_m = 0.0\n"), "arrival_tol_m"),
            (
                &format!("{MINIMAL}[field]\nsemi_axis_m = [4.0, 1.0]\n"),
                "field.semi_axis_m",
            ),
            (
                &format!("{MINIMAL}[field]\nobstacles = [2, 1]\n"),
                "field.obstacles",
            ),
            (
                &format!("{MINIMAL}[field]\nnodes = [1, 9]\n"),
                "field.nodes",
            ),
            (
                &format!("{MINIMAL}[field]\nwidth_m = [5.0, 6.0]\n"),
                "field.semi_axis_m",
            ),
            (
                &format!("{MINIMAL}[field]\nshapes = \"squares\"\n"),
                "field.shapes",
            ),
            (&format!("{MINIMAL}[field]\nsize = 3\n"), "field.size"),
            (
                &format!("{MINIMAL}[plan]\nobjectives = [\"fastest\"]\n"),
                "plan.objectives",
            ),
            (
                &format!("{MINIMAL}[plan]\nguesses = [\"spline\", \"spline\"]\n"),
                "plan.guesses",
            ),
            (
                &format!("{MINIMAL}[plan]\nsolver = \"newton\"\n"),
                "plan.solver",
            ),
            (
                &format!("{MINIMAL}[plan]\nformulation = \"loose\"\n"),
                "plan.formulation",
            ),
            (&format!("{MINIMAL}[plan]\nstarts = 9999\n"), "plan.starts"),
            (
                &format!("{MINIMAL}[plan]\ntime_limit_s = -1.0\n"),
                "plan.time_limit_s",
            ),
            (
                &format!("{MINIMAL}[disturbances]\ncurrent_mps = [0.0, 9.0]\n"),
                "disturbances.current_mps",
            ),
            (
                &format!("{MINIMAL}[disturbances]\nhydro_scale = [1.2, 1.1]\n"),
                "disturbances.hydro_scale",
            ),
            (
                &format!("{MINIMAL}[disturbances]\nnoise_position_m = -0.1\n"),
                "disturbances.noise_position_m",
            ),
            (
                &format!("{MINIMAL}[disturbances]\nnoise_heading_rad = 3.0\n"),
                "disturbances.noise_heading_rad",
            ),
        ] {
            let e = parse(text).expect_err(text);
            assert_eq!(e.field(), Some(field), "{text}: {e}");
            assert!(e.to_string().starts_with("c.toml: "), "{e}");
        }
    }
}
