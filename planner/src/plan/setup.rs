//! The transcription of one solve: the obstacles inflated by the formulation's clearance, the
//! OCP on the plan's mesh, the path points of the safe rounds, and the initial point packed
//! from a guess or taken from a warm start. [`transcribe`] is the one place that builds it:
//! for [`plan_setup`], [`initial_node_values`] and every round of every stage.

use model::{DragForm, Formulation, Obstacle, Scenario, SolverKind, Trajectory};

use super::resolve::{Resolved, planning_thrust_bounds, resolve};
use super::{PlanOptions, node_rows};
use crate::error::PlannerError;
use crate::gpm::{
    AuvDynamics, ContinuousSolution, FinalTime, GpmTranscription, NodeValues, OcpProblem, PathPoint,
};
use crate::guess::Guess;
use crate::ipm::IpmSettings;
use crate::sqp::SqpSettings;

/// The transcription of a solve of the plan `r` and its initial point (scaled decision
/// vector).
///
/// Every obstacle is inflated by the formulation's clearance (`r.clearance`) at the LG
/// points of the plan's mesh (`r.mesh`), and by what each path point says at `path_points`
/// (the safe rounds'); tf and the cost are scaled by the guess `g` (its tf, its J). The
/// initial point is `warm` (a solution of the same mesh: path points add rows, not
/// variables) or else `g` sampled at the node times.
pub(super) fn transcribe(
    sc: &Scenario,
    r: &Resolved<'_>,
    g: &Guess,
    path_points: Vec<PathPoint>,
    warm: Option<&[f64]>,
) -> Result<(GpmTranscription<AuvDynamics>, Vec<f64>), PlannerError> {
    let obstacles: Vec<Obstacle> = sc
        .obstacles
        .iter()
        .map(|e| e.inflated(r.clearance))
        .collect();
    let tr = GpmTranscription::new(
        ocp(sc, r.w, obstacles, r.formulation),
        r.mesh.clone(),
        g.tf_s,
        cost_ref(r.w, g),
    )?
    .with_path_points(path_points)?;
    let z0 = match warm {
        Some(z) => z.to_vec(),
        None => tr.pack(&node_values_from_guess(&tr, g))?,
    };
    Ok((tr, z0))
}

/// What [`plan`] hands its solver for its first full solve, for benchmarks and tests that
/// time the parts of a plan (`planner/benches/parts.rs`): the transcription with the
/// obstacles inflated by the formulation's clearance, the initial point packed from the
/// initial guess, the solver and the settings of both solvers ([`solve_nlp`] takes them
/// all). The coarse warm start (objectives with w2 > 0) is not run: `z0` comes from the
/// guess itself.
///
/// [`solve_nlp`]: super::solve_nlp
///
/// [`plan`]: super::plan()
#[derive(Debug, Clone)]
pub struct PlanSetup {
    /// The NLP.
    pub transcription: GpmTranscription<AuvDynamics>,
    /// The initial point (scaled decision vector).
    pub z0: Vec<f64>,
    /// The solver of the plan.
    pub solver: SolverKind,
    /// The SQP settings of the plan.
    pub settings: SqpSettings,
    /// The interior-point settings of the plan.
    pub ipm_settings: IpmSettings,
}

/// The [`PlanSetup`] of a plan with these options.
///
/// # Errors
/// As [`plan`].
///
/// [`plan`]: super::plan()
pub fn plan_setup(sc: &Scenario, opts: &PlanOptions) -> Result<PlanSetup, PlannerError> {
    let r = resolve(sc, opts)?;
    let (transcription, z0) = transcribe(sc, &r, &r.g, Vec::new(), None)?;
    Ok(PlanSetup {
        transcription,
        z0,
        solver: r.solver,
        settings: r.settings,
        ipm_settings: r.ipm_settings,
    })
}

/// The initial guess of a plan at the nodes of its transcription: the guess `opts` choose
/// (linear, spline or a CSV file, over the scenario's defaults) sampled at the N LG points
/// of the `opts`/scenario mesh (nodes, segments), with t = 0 the scenario's start and
/// t = tf the goal, in the row layout of [`Plan::node_trajectory`] (the thrust of the
/// nearest LG point at the two ends).
///
/// This is the point the fine solve of [`plan()`] starts from when no earlier stage runs
/// ([`Plan::warm_start`] [`WarmStart::None`]: `coarse_nodes` and `intermediate_nodes` 0, a
/// min-time objective from the spline guess, or a guess file); otherwise the fine solve
/// starts from the coarse solution or the intermediate plan instead, which this function
/// does not compute. Read back as a guess file (same mesh), it reproduces the same LG-point
/// values; for K > 1 segments the inner segment start states, which the rows do not hold,
/// are then interpolated linearly between the neighbouring rows.
///
/// # Errors
/// As [`plan()`] for invalid options or an unreadable guess file.
///
/// [`plan()`]: super::plan()
/// [`Plan::node_trajectory`]: super::Plan::node_trajectory
/// [`Plan::warm_start`]: super::Plan::warm_start
/// [`WarmStart::None`]: super::WarmStart::None
pub fn initial_node_values(sc: &Scenario, opts: &PlanOptions) -> Result<Trajectory, PlannerError> {
    let r = resolve(sc, opts)?;
    let (tr, z0) = transcribe(sc, &r, &r.g, Vec::new(), None)?;
    // pack/unpack: the values exactly as the solver sees them (start and goal fixed)
    Ok(node_rows(&ContinuousSolution::on_mesh(
        &tr.unpack(&z0),
        tr.mesh().clone(),
    )))
}

/// The dynamics every transcription of the scenario collocates: the vehicle's model with
/// the drag smoothed by `planner.drag_eps` (|v| v itself when it is 0), in the scenario's
/// `[current]` field when `current.known_to_planner` (still water otherwise, and without
/// the table). The start and goal velocities are then relative to the water: a goal "at
/// rest" is reached drifting with the current there.
pub fn plan_dynamics(sc: &Scenario) -> AuvDynamics {
    let drag = if sc.planner.drag_eps > 0.0 {
        DragForm::Smooth {
            eps: sc.planner.drag_eps,
        }
    } else {
        DragForm::Abs
    };
    AuvDynamics::in_current(
        model::AuvModel {
            params: sc.vehicle,
            drag,
        },
        sc.current.planner_field(),
    )
}

/// The OCP of a scenario with these obstacles (inflated by the caller).
fn ocp(
    sc: &Scenario,
    w: (f64, f64),
    obstacles: Vec<Obstacle>,
    formulation: Formulation,
) -> OcpProblem<AuvDynamics> {
    let (u_lb, u_ub) = planning_thrust_bounds(sc, formulation);
    let (x_lb, x_ub) = sc.bounds.state_bounds();
    OcpProblem {
        dynamics: plan_dynamics(sc),
        x0: sc.start_in_water().to_vec(),
        xf: sc.goal_in_water().to_vec(),
        x_lb: x_lb.to_vec(),
        x_ub: x_ub.to_vec(),
        u_lb: u_lb.to_vec(),
        u_ub: u_ub.to_vec(),
        final_time: FinalTime::Free {
            lb_s: sc.planner.tf_bounds_s[0],
            ub_s: sc.planner.tf_bounds_s[1],
        },
        w_time: w.0,
        w_energy: w.1,
        obstacles,
    }
}

/// Samples a guess trajectory at the transcription's node times.
fn node_values_from_guess(t: &GpmTranscription<AuvDynamics>, g: &Guess) -> NodeValues {
    let k = t.segments();
    let tf = g.tf_s;
    let bounds = t.mesh().bounds_s(tf);
    let mut seg_states = Vec::with_capacity(k);
    let mut seg_controls = Vec::with_capacity(k);
    for (s, &t0) in bounds.iter().take(k).enumerate() {
        let mut xs = vec![g.trajectory.sample(t0).0.to_vec()];
        let mut us = Vec::with_capacity(t.mesh().points()[s]);
        for &ti in &t.node_times(tf, s) {
            let (x, u) = g.trajectory.sample(ti);
            xs.push(x.to_vec());
            us.push(u.to_vec());
        }
        seg_states.push(xs);
        seg_controls.push(us);
    }
    NodeValues {
        tf_s: tf,
        seg_states,
        seg_controls,
        x_final: t.problem().xf.clone(),
    }
}

/// ∫|T|² dt of a guess by the trapezoidal rule over its samples, N²·s.
fn guess_energy(g: &Guess) -> f64 {
    let tr = &g.trajectory;
    let mut e = 0.0;
    for k in 1..tr.len() {
        let dt = tr.t_s[k] - tr.t_s[k - 1];
        let a: f64 = tr.controls[k - 1].iter().map(|v| v * v).sum();
        let b: f64 = tr.controls[k].iter().map(|v| v * v).sum();
        e += 0.5 * dt * (a + b);
    }
    e
}

/// The cost scale of the transcription: J of the guess, at least 1e-3.
fn cost_ref(w: (f64, f64), g: &Guess) -> f64 {
    (w.0 * g.tf_s + w.1 * guess_energy(g)).max(1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nlp::Nlp;
    use crate::plan::{PlanStatus, min_time_10, plan};
    use crate::sqp;

    #[test]
    fn plan_setup_is_what_plan_solves() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        let res = crate::plan::solve_nlp(
            s.solver,
            &s.transcription,
            &s.z0,
            None,
            &s.settings,
            &s.ipm_settings,
            s.settings.time_limit,
        )
        .expect("solve");
        let p = plan(&sc, &opts).expect("plan");
        assert_eq!(p.solver, SolverKind::Ipm);
        assert_eq!(PlanStatus::Solver(res.status), p.status);
        assert_eq!(res.stats.n_iter, p.stats.n_iter);
        assert_eq!(res.stats.n_qp, p.stats.n_qp);
        let tf = s.transcription.unpack(&res.z).tf_s;
        assert!((tf - p.tf_s).abs() <= 1e-12 * p.tf_s, "{tf} vs {}", p.tf_s);
    }

    #[test]
    fn first_qp_solves_like_the_first_iteration() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        let mut qp = sqp::first_qp(&s.transcription, &s.z0, &s.settings).expect("first QP");
        assert_eq!(qp.n(), s.transcription.n());
        let a = qp.solve();
        assert!(a.status.is_usable(), "{:?}", a.status);
        // solving again (an update of the same solver, not a fresh setup) gives the same
        // step to the QP's accuracy
        let b = qp.solve();
        assert!(b.status.is_usable(), "{:?}", b.status);
        let dx =
            a.x.iter()
                .zip(&b.x)
                .map(|(u, v)| (u - v).abs())
                .fold(0.0, f64::max);
        let xmax = a.x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        assert!(dx <= 1e-5 * (1.0 + xmax), "{dx} (|x| up to {xmax})");
        // the solver's first iteration solved this QP (perhaps among others)
        let one = SqpSettings {
            max_iter: 1,
            ..s.settings.clone()
        };
        let res = sqp::solve(&s.transcription, &s.z0, &one).expect("solve");
        assert!(res.history[0].qp_iterations >= a.iterations);
    }
}
