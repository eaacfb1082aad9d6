//! A plan's options resolved against its scenario: objective, formulation, mesh, solver and
//! its settings, the clearance reserved for the vehicle, and the initial guess built.

use std::time::Duration;

use model::{Formulation, Scenario, SolverKind};

use super::{GuessChoice, PlanOptions};
use crate::error::PlannerError;
use crate::gpm::Mesh;
use crate::guess::{self, Guess};
use crate::ipm::IpmSettings;
use crate::sqp::{InertiaTest, SqpSettings, TerminationSettings};

/// The SQP settings of a scenario: its `[planner]` limits and tolerance over the solver's
/// defaults (what [`plan`](super::plan()) uses when [`PlanOptions::sqp`] is `None`).
pub fn sqp_settings_from(sc: &Scenario) -> SqpSettings {
    SqpSettings {
        max_iter: sc.planner.max_iter,
        time_limit: Duration::from_secs_f64(sc.planner.time_limit_s),
        termination: TerminationSettings {
            tol: sc.planner.tol,
            tol_compl: sc.planner.tol,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The interior-point settings of a scenario: its `[planner]` iteration limit, time limit
/// and tolerance over the solver's defaults (what [`plan`](super::plan()) uses with
/// `planner.solver = "ipm"` or [`PlanOptions::solver`] `Some(SolverKind::Ipm)`). The
/// acceptable level is the default one, or `planner.tol` where that is looser (the solver
/// requires `acceptable_tol >= tol`; a scenario's `tol` may be up to 1).
pub fn ipm_settings_from(sc: &Scenario) -> IpmSettings {
    let d = IpmSettings::default();
    IpmSettings {
        max_iter: sc.planner.max_iter,
        time_limit: Duration::from_secs_f64(sc.planner.time_limit_s),
        tol: sc.planner.tol,
        acceptable_tol: d.acceptable_tol.max(sc.planner.tol),
        ..d
    }
}

/// The solver `opts` choose, or the scenario's `planner.solver`.
pub(super) fn solver_choice(sc: &Scenario, opts: &PlanOptions) -> SolverKind {
    opts.solver.unwrap_or(sc.planner.solver)
}

/// The time limit of a whole plan: its solver's (the SQP's from [`PlanOptions::sqp`] where
/// given, else `planner.time_limit_s`).
pub(super) fn plan_time_limit(sc: &Scenario, opts: &PlanOptions) -> Duration {
    match solver_choice(sc, opts) {
        SolverKind::Sqp => opts
            .sqp
            .as_ref()
            .map_or_else(|| sqp_settings_from(sc).time_limit, |s| s.time_limit),
        SolverKind::Ipm => ipm_settings_from(sc).time_limit,
    }
}

/// The thrust bounds the planner plans with, (lower, upper), N and N·m: the vehicle's in the
/// paper formulation; in the safe formulation each shrunk by `planner.thrust_reserve` (a
/// fraction), so a feedback tracker keeps authority where the plan saturates.
pub fn planning_thrust_bounds(sc: &Scenario, formulation: Formulation) -> ([f64; 3], [f64; 3]) {
    let keep = match formulation {
        Formulation::Safe => 1.0 - sc.planner.thrust_reserve,
        Formulation::Paper => 1.0,
    };
    (
        sc.bounds.thrust_lb.map(|b| keep * b),
        sc.bounds.thrust_ub.map(|b| keep * b),
    )
}

/// A plan's options resolved against its scenario, with the initial guess built.
pub(super) struct Resolved<'a> {
    pub(super) obj: &'a model::Objective,
    pub(super) w: (f64, f64),
    pub(super) formulation: Formulation,
    pub(super) nodes: usize,
    pub(super) mesh: Mesh,
    pub(super) solver: SolverKind,
    pub(super) settings: SqpSettings,
    pub(super) ipm_settings: IpmSettings,
    /// The time limit of the whole plan ([`plan_time_limit`]).
    pub(super) time_limit: Duration,
    pub(super) vehicle_radius: f64,
    pub(super) margin: f64,
    pub(super) clearance: f64,
    pub(super) choice: GuessChoice,
    pub(super) g: Guess,
}

/// The margin the spline guess's waypoints keep from the obstacles, m: the formulation's
/// clearance (hull circumradius + `planner.margin_m` in the safe formulation, 0 in the
/// paper's) plus 0.5 m.
pub(crate) fn spline_margin(sc: &Scenario, formulation: Formulation) -> f64 {
    let clearance = match formulation {
        Formulation::Safe => sc.hull.circumradius_m() + sc.planner.margin_m,
        Formulation::Paper => 0.0,
    };
    clearance + 0.5
}

/// The initial guess `opts` choose, or the scenario's.
pub(crate) fn guess_choice(sc: &Scenario, opts: &PlanOptions) -> GuessChoice {
    opts.guess
        .clone()
        .unwrap_or_else(|| GuessChoice::from(sc.initial_guess))
}

/// Resolves `opts` against `sc` (objective, formulation, mesh, settings) and builds the
/// initial guess.
pub(super) fn resolve<'a>(
    sc: &'a Scenario,
    opts: &PlanOptions,
) -> Result<Resolved<'a>, PlannerError> {
    let obj = match &opts.objective {
        Some(name) => sc.objective(name).ok_or_else(|| {
            PlannerError::invalid(
                "objective",
                format!(
                    "no objective named {name:?} in scenario {:?} (has: {})",
                    sc.name,
                    sc.objectives
                        .iter()
                        .map(|o| o.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?,
        None => &sc.objectives[0],
    };
    let w = (obj.w1, obj.w2);
    let formulation = opts.formulation.unwrap_or(sc.planner.formulation);
    let nodes = opts.nodes.unwrap_or(sc.nodes);
    if !model::is_plan_nodes(nodes) {
        return Err(PlannerError::invalid(
            "nodes",
            format!(
                "must be in {}..={}, got {nodes}",
                model::MIN_NODES,
                model::MAX_NODES
            ),
        ));
    }
    let mesh = match &opts.mesh {
        Some(m) => m.clone(),
        None => Mesh::for_nodes(nodes, opts.segments.unwrap_or(sc.planner.segments))?,
    };
    let nodes = mesh.total();
    let mut settings = opts.sqp.clone().unwrap_or_else(|| sqp_settings_from(sc));
    // InertiaTest::Auto: without an energy term the thrust enters the Lagrangian linearly,
    // its reduced Hessian is singular along singular arcs, and the KKT inertia test's small
    // shifts give long steps along them that the linearization does not predict; so the
    // test of P there (docs/SOLVER.md, "Inertia test")
    if settings.inertia.test == InertiaTest::Auto {
        settings.inertia.test = if w.1 > 0.0 {
            InertiaTest::Kkt
        } else {
            InertiaTest::PositiveDefinite
        };
    }
    let solver = solver_choice(sc, opts);
    let ipm_settings = ipm_settings_from(sc);
    let time_limit = plan_time_limit(sc, opts);
    let (vehicle_radius, margin) = match formulation {
        Formulation::Safe => (sc.hull.circumradius_m(), sc.planner.margin_m),
        Formulation::Paper => (0.0, 0.0),
    };
    let clearance = vehicle_radius + margin;
    let choice = guess_choice(sc, opts);
    let g = match &choice {
        GuessChoice::Linear => guess::linear(sc),
        GuessChoice::Spline => guess::spline(sc, spline_margin(sc, formulation)),
        GuessChoice::File(p) => guess::from_csv(p)?,
        GuessChoice::Trajectory(g) => {
            g.check()?;
            (**g).clone()
        }
        GuessChoice::Route { waypoints, label } => guess::spline_along(sc, waypoints, label),
    };
    Ok(Resolved {
        obj,
        w,
        formulation,
        nodes,
        mesh,
        solver,
        settings,
        ipm_settings,
        time_limit,
        vehicle_radius,
        margin,
        clearance,
        choice,
        g,
    })
}
