//! The test problems of `planner::testing` (Hock-Schittkowski, non-convex, infeasible):
//!
//! 1. their hand-written derivatives against central finite differences, through the `Nlp`
//!    trait (so the dense patterns are checked too);
//! 2. their stated optima against the problem data: feasible, the book's f*, a KKT point;
//! 3. the solvers on them: [`check_solver`] runs every problem with one solver and compares
//!    the outcome with the expectation. A solver is plugged in by one call of it.

use planner::PlannerError;
use planner::ipm::{self, IpmSettings};
use planner::nlp::Nlp;
use planner::sqp::{self, SqpResult, SqpSettings, SqpStatus};
use planner::testing::{self, Expected, TestProblem, max_violation, relative_error};

// ---------------------------------------------------------------------------------------
// Dense evaluation through the Nlp trait
// ---------------------------------------------------------------------------------------

/// Constraint values, equalities then inequalities.
fn constraint_values(nlp: &dyn Nlp, z: &[f64]) -> Vec<f64> {
    let (mut c, mut g) = (vec![0.0; nlp.m_eq()], vec![0.0; nlp.m_ineq()]);
    nlp.constraints(z, &mut c, &mut g);
    c.extend(g);
    c
}

fn gradient(nlp: &dyn Nlp, z: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; nlp.n()];
    nlp.gradient(z, &mut g);
    g
}

/// The Jacobian as dense rows (pattern duplicates summed).
fn jacobian(nlp: &dyn Nlp, z: &[f64]) -> Vec<Vec<f64>> {
    let pattern = nlp.jacobian_pattern();
    let mut vals = vec![0.0; pattern.len()];
    nlp.jacobian_values(z, &mut vals);
    let mut jac = vec![vec![0.0; nlp.n()]; nlp.m_eq() + nlp.m_ineq()];
    for (&(r, c), v) in pattern.iter().zip(&vals) {
        jac[r][c] += v;
    }
    jac
}

/// The full symmetric Hessian of the Lagrangian from its upper triangle.
fn hessian(nlp: &dyn Nlp, z: &[f64], sigma: f64, y: &[f64]) -> Vec<Vec<f64>> {
    let pattern = nlp.hessian_pattern();
    let mut vals = vec![0.0; pattern.len()];
    nlp.hessian_values(z, sigma, y, &mut vals);
    let mut h = vec![vec![0.0; nlp.n()]; nlp.n()];
    for (&(r, c), v) in pattern.iter().zip(&vals) {
        h[r][c] += v;
        if r != c {
            h[c][r] += v;
        }
    }
    h
}

/// σ∇f + Jᵀy.
fn lagrangian_gradient(nlp: &dyn Nlp, z: &[f64], sigma: f64, y: &[f64]) -> Vec<f64> {
    let mut g: Vec<f64> = gradient(nlp, z).iter().map(|v| sigma * v).collect();
    for (row, yi) in jacobian(nlp, z).iter().zip(y) {
        for (gi, a) in g.iter_mut().zip(row) {
            *gi += yi * a;
        }
    }
    g
}

fn bounds(nlp: &dyn Nlp) -> (Vec<f64>, Vec<f64>) {
    let (mut lb, mut ub) = (vec![0.0; nlp.n()], vec![0.0; nlp.n()]);
    nlp.bounds(&mut lb, &mut ub);
    (lb, ub)
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// `err ≤ tol`, false for NaN.
fn within(err: f64, tol: f64) -> bool {
    err <= tol
}

/// ‖a − b‖∞ / max(1, ‖b‖∞).
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    inf_norm(&d) / inf_norm(b).max(1.0)
}

// ---------------------------------------------------------------------------------------
// 1. Derivatives against central differences
// ---------------------------------------------------------------------------------------

/// A deterministic pseudo-random sequence in [−1, 1] (a 64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Columns of the central-difference Jacobian of `eval` at `z`: `out[k][j]` = ∂eval_k/∂z_j.
fn central_differences(z: &[f64], eval: impl Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
    let m = eval(z).len();
    let mut out = vec![vec![0.0; z.len()]; m];
    for j in 0..z.len() {
        let h = 1e-5 * z[j].abs().max(1.0);
        let (mut zp, mut zm) = (z.to_vec(), z.to_vec());
        zp[j] += h;
        zm[j] -= h;
        let (fp, fm) = (eval(&zp), eval(&zm));
        for k in 0..m {
            out[k][j] = (fp[k] - fm[k]) / (2.0 * h);
        }
    }
    out
}

/// `z` moved by up to 20 % (at least 0.2) per entry, clamped into the bounds.
fn perturbed(nlp: &dyn Nlp, z: &[f64], rng: &mut Lcg) -> Vec<f64> {
    let (lb, ub) = bounds(nlp);
    (0..z.len())
        .map(|i| (z[i] + 0.2 * z[i].abs().max(1.0) * rng.next()).clamp(lb[i], ub[i]))
        .collect()
}

/// The relative errors of ∇f, of each Jacobian row and of each Hessian row at `z`, each
/// with what it is.
fn derivative_errors(nlp: &dyn Nlp, z: &[f64], rng: &mut Lcg) -> Vec<(String, f64)> {
    let mut errors = Vec::new();
    let fd = central_differences(z, |x| vec![nlp.objective(x)]);
    errors.push(("gradient".to_string(), rel_diff(&gradient(nlp, z), &fd[0])));
    let fd = central_differences(z, |x| constraint_values(nlp, x));
    for (r, row) in jacobian(nlp, z).iter().enumerate() {
        errors.push((format!("jacobian row {r}"), rel_diff(row, &fd[r])));
    }
    let sigma = 1.25 + 0.75 * rng.next();
    let y: Vec<f64> = (0..nlp.m_eq() + nlp.m_ineq())
        .map(|_| 2.0 * rng.next())
        .collect();
    let fd = central_differences(z, |x| lagrangian_gradient(nlp, x, sigma, &y));
    for (r, row) in hessian(nlp, z, sigma, &y).iter().enumerate() {
        errors.push((
            format!("hessian row {r} (sigma {sigma:.3})"),
            rel_diff(row, &fd[r]),
        ));
    }
    errors
}

/// The gradient, every Jacobian row and the Lagrangian Hessian (random σ and y) of every
/// problem agree with central differences to 1e-6 relative (‖·‖∞ of the row, floor 1), at
/// the start point, at a perturbed start and near the optimum.
#[test]
fn derivatives_match_central_differences() {
    let mut rng = Lcg(0x5eed);
    let mut failures = Vec::new();
    for p in testing::all() {
        let nlp = p.nlp.as_ref();
        let mut points = vec![p.z0.clone(), perturbed(nlp, &p.z0, &mut rng)];
        if let Expected::Optimum { z: Some(z), .. } = &p.expected {
            points.push(perturbed(nlp, z, &mut rng));
        }
        for z in &points {
            for (what, err) in derivative_errors(nlp, z, &mut rng) {
                if !within(err, 1e-6) {
                    failures.push(format!("{} at {z:?}: {what}: error {err:.2e}", p.name));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The patterns address valid entries, the Hessian's the upper triangle, the bounds are
/// ordered, the start points have the right length and the names are unique.
#[test]
fn problems_are_well_formed() {
    let problems = testing::all();
    for p in &problems {
        let nlp = p.nlp.as_ref();
        let (n, m) = (nlp.n(), nlp.m_eq() + nlp.m_ineq());
        assert_eq!(p.z0.len(), n, "{}", p.name);
        assert!(
            nlp.jacobian_pattern().iter().all(|&(r, c)| r < m && c < n),
            "{}",
            p.name
        );
        assert!(
            nlp.hessian_pattern().iter().all(|&(r, c)| r <= c && c < n),
            "{}",
            p.name
        );
        let (lb, ub) = bounds(nlp);
        assert!(lb.iter().zip(&ub).all(|(l, u)| l <= u), "{}", p.name);
        if let Expected::Optimum { z: Some(z), .. } = &p.expected {
            assert_eq!(z.len(), n, "{}", p.name);
        }
    }
    let mut names: Vec<&str> = problems.iter().map(|p| p.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), problems.len(), "duplicate names");
    assert_eq!(testing::hock_schittkowski().len(), 14);
}

// ---------------------------------------------------------------------------------------
// 2. The stated optima against the data
// ---------------------------------------------------------------------------------------

/// Each stated minimizer satisfies the constraints and bounds to 1e-6 and has the stated
/// (the book's) objective to 1e-6 relative.
#[test]
fn stated_optima_are_feasible_with_the_stated_objective() {
    for p in testing::all() {
        let Expected::Optimum { f, z: Some(z), .. } = &p.expected else {
            continue;
        };
        let viol = max_violation(p.nlp.as_ref(), z);
        assert!(viol <= 1e-6, "{}: violation {viol:.2e} at {z:?}", p.name);
        let fz = p.nlp.objective(z);
        assert!(
            relative_error(fz, *f) <= 1e-6,
            "{}: f(z*) = {fz} but f* = {f}",
            p.name
        );
    }
}

/// Solves the square system `a x = b` by Gaussian elimination with partial pivoting; `None`
/// when it is (numerically) singular.
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let k = b.len();
    let scale = a
        .iter()
        .map(|r| inf_norm(r))
        .fold(0.0, f64::max)
        .max(1e-300);
    for col in 0..k {
        let piv = (col..k).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..k {
            let l = a[r][col] / a[col][col];
            for c in col..k {
                a[r][c] -= l * a[col][c];
            }
            b[r] -= l * b[col];
        }
    }
    let mut x = vec![0.0; k];
    for r in (0..k).rev() {
        let s: f64 = (r + 1..k).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Whether `z` is a KKT point: multipliers of the active constraints (the equalities and
/// the inequalities with gᵢ > −1e-7) by least squares on the variables off their bounds,
/// then stationarity there, yᵢ ≥ 0 for the inequalities and the sign of the bound
/// multipliers (∂L/∂zᵢ ≥ 0 at a lower bound, ≤ 0 at an upper one), all to 1e-6 relative.
fn kkt_check(nlp: &dyn Nlp, z: &[f64]) -> Result<(), String> {
    let (lb, ub) = bounds(nlp);
    let grad = gradient(nlp, z);
    let vals = constraint_values(nlp, z);
    let jac = jacobian(nlp, z);
    let active: Vec<usize> = (0..vals.len())
        .filter(|&i| i < nlp.m_eq() || vals[i] > -1e-7)
        .collect();
    let at_lb = |i: usize| lb[i].is_finite() && z[i] - lb[i] <= 1e-9 * lb[i].abs().max(1.0);
    let at_ub = |i: usize| ub[i].is_finite() && ub[i] - z[i] <= 1e-9 * ub[i].abs().max(1.0);
    let free: Vec<usize> = (0..z.len()).filter(|&i| !at_lb(i) && !at_ub(i)).collect();
    // normal equations A_F A_Fᵀ y = −A_F ∇f_F over the free variables
    let dot = |u: &[f64], v: &[f64]| -> f64 { free.iter().map(|&i| u[i] * v[i]).sum() };
    let m: Vec<Vec<f64>> = active
        .iter()
        .map(|&a| active.iter().map(|&b| dot(&jac[a], &jac[b])).collect())
        .collect();
    let rhs: Vec<f64> = active.iter().map(|&a| -dot(&jac[a], &grad)).collect();
    let y = solve_dense(m, rhs).ok_or("the active constraints' gradients are dependent")?;
    let mut r = grad.clone();
    for (&a, ya) in active.iter().zip(&y) {
        for (ri, ja) in r.iter_mut().zip(&jac[a]) {
            *ri += ya * ja;
        }
    }
    let tol = 1e-6 * inf_norm(&grad).max(1.0);
    let stationarity = free.iter().map(|&i| r[i].abs()).fold(0.0, f64::max);
    if stationarity > tol {
        return Err(format!(
            "stationarity {stationarity:.2e}, multipliers {y:?}"
        ));
    }
    for (&a, ya) in active.iter().zip(&y) {
        if a >= nlp.m_eq() && *ya < -tol {
            return Err(format!("inequality {a} has multiplier {ya:.3e} < 0"));
        }
    }
    for i in 0..z.len() {
        if (at_lb(i) && r[i] < -tol) || (at_ub(i) && r[i] > tol) {
            return Err(format!("bound of z{i} has a multiplier of the wrong sign"));
        }
    }
    Ok(())
}

/// Each stated minimizer (where multipliers exist) is a KKT point of the problem as coded.
#[test]
fn stated_optima_are_kkt_points() {
    let mut checked = 0;
    for p in testing::all() {
        let Expected::Optimum {
            z: Some(z),
            kkt: true,
            ..
        } = &p.expected
        else {
            continue;
        };
        if let Err(why) = kkt_check(p.nlp.as_ref(), z) {
            panic!("{}: not a KKT point: {why}", p.name);
        }
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} optima checked");
}

/// The KKT check rejects a feasible point that is not optimal (HS071), and a point that is
/// stationary with a multiplier of the wrong sign (the circle's local minimizer, on the
/// boundary of the disk problem, where its multiplier would be −1.015).
#[test]
fn kkt_check_rejects_wrong_points() {
    let problems = testing::all();
    let find = |name: &str| {
        problems
            .iter()
            .find(|p| p.name == name)
            .expect("problem in the set")
    };
    let hs071 = find("hs071");
    // Σx² = 40, x₁x₂x₃x₄ = 15√5 ≥ 25
    let z = [1.0, 5.0, 3.0, 5.0_f64.sqrt()];
    assert!(max_violation(hs071.nlp.as_ref(), &z) <= 1e-12);
    assert!(kkt_check(hs071.nlp.as_ref(), &z).is_err());
    let Expected::Optimum { z: Some(z), .. } = &find("rosenbrock_circle").expected else {
        panic!("rosenbrock_circle has a minimizer");
    };
    let disk = find("rosenbrock_disk").nlp.as_ref();
    assert!(max_violation(disk, z) <= 1e-12);
    let err = kkt_check(disk, z).expect_err("wrong-sign multiplier");
    assert!(err.contains("multiplier"), "{err}");
}

// ---------------------------------------------------------------------------------------
// 3. The solvers on the problems
// ---------------------------------------------------------------------------------------

/// What a solver returned, in the terms the checks need.
#[derive(Debug, Clone)]
struct Outcome {
    /// The solver's status, or its error.
    status: String,
    /// The solver claims a usable solution.
    success: bool,
    /// The solver claims the constraints are infeasible.
    infeasible: bool,
    iterations: usize,
    f: f64,
    z: Vec<f64>,
}

impl Outcome {
    fn from_result(result: Result<SqpResult, PlannerError>) -> Self {
        match result {
            Ok(r) => Self {
                status: r.status.to_string(),
                success: r.status.is_success(),
                infeasible: r.status == SqpStatus::Infeasible,
                iterations: r.stats.n_iter,
                f: r.objective,
                z: r.z,
            },
            Err(e) => Self {
                status: format!("error: {e}"),
                success: false,
                infeasible: false,
                iterations: 0,
                f: f64::NAN,
                z: Vec::new(),
            },
        }
    }
}

/// The SQP with default settings.
fn sqp_solve(nlp: &dyn Nlp, z0: &[f64]) -> Outcome {
    Outcome::from_result(sqp::solve(nlp, z0, &SqpSettings::default()))
}

/// The interior-point solver with default settings.
fn ipm_solve(nlp: &dyn Nlp, z0: &[f64]) -> Outcome {
    Outcome::from_result(ipm::solve_warm(nlp, z0, None, &IpmSettings::default()))
}

/// Whether `out` meets the expectation of `p`: for an optimum, success, f within the
/// problem's `f_tol`, the point feasible to 1e-6 and within √f_tol (relative) of the stated
/// minimizer; for an infeasible problem, no success (and the `Infeasible` status when
/// `require_infeasible_status`).
fn verdict(p: &TestProblem, out: &Outcome, require_infeasible_status: bool) -> Result<(), String> {
    match &p.expected {
        Expected::Optimum { f, z, f_tol, .. } => {
            if !out.success {
                return Err(format!("status {}", out.status));
            }
            let err = relative_error(out.f, *f);
            if !within(err, *f_tol) {
                return Err(format!("f = {} vs f* = {f}: error {err:.2e}", out.f));
            }
            let viol = max_violation(p.nlp.as_ref(), &out.z);
            if !within(viol, 1e-6) {
                return Err(format!("violation {viol:.2e}"));
            }
            if let Some(zs) = z {
                let d: Vec<f64> = out.z.iter().zip(zs).map(|(a, b)| a - b).collect();
                let dist = inf_norm(&d) / inf_norm(zs).max(1.0);
                if !within(dist, f_tol.sqrt()) {
                    return Err(format!("z = {:?}, {dist:.2e} from z* = {zs:?}", out.z));
                }
            }
            Ok(())
        }
        Expected::Infeasible if out.success => Err(format!("claims {}", out.status)),
        Expected::Infeasible if require_infeasible_status && !out.infeasible => {
            Err(format!("status {}, not infeasible", out.status))
        }
        Expected::Infeasible => Ok(()),
    }
}

/// Runs `solve` on every test problem and checks each outcome ([`verdict`]); the problems
/// named in `known_failures` (name, why) are expected to fail. Panics listing every
/// unexpected failure and every known failure that now passes (so the list stays true).
fn check_solver(
    solver: &str,
    solve: impl Fn(&dyn Nlp, &[f64]) -> Outcome,
    require_infeasible_status: bool,
    known_failures: &[(&str, &str)],
) {
    let mut surprises = Vec::new();
    println!("{solver}: problem, status, iterations, f, verdict");
    for p in testing::all() {
        let out = solve(p.nlp.as_ref(), &p.z0);
        let v = verdict(&p, &out, require_infeasible_status);
        let known = known_failures.iter().find(|(name, _)| *name == p.name);
        println!(
            "{solver}: {:20} {:32} {:4} {:16.9e} {}",
            p.name,
            out.status,
            out.iterations,
            out.f,
            match (&v, known) {
                (Ok(()), None) => "ok".to_string(),
                (Ok(()), Some(_)) => "ok (listed as a known failure)".to_string(),
                (Err(e), Some((_, why))) => format!("known failure ({why}): {e}"),
                (Err(e), None) => format!("FAILED: {e}"),
            }
        );
        match (v, known) {
            (Err(e), None) => surprises.push(format!("{}: {e}", p.name)),
            (Ok(()), Some(_)) => surprises.push(format!("{}: a known failure passes", p.name)),
            _ => {}
        }
    }
    assert!(surprises.is_empty(), "{solver}:\n{}", surprises.join("\n"));
}

/// Problems the SQP (default settings) is known to fail, with why. Each is a limitation of
/// the SQP, not of the problem: `sqp_known_failures` runs them and fails while they do.
const SQP_KNOWN_FAILURES: &[(&str, &str)] = &[(
    "hs013",
    "degenerate optimum without multipliers: the SQP cycles at f = 1 ± 5e-3, \
     violation ≤ 3e-9, to the iteration limit (300) without meeting a termination test",
)];

/// The SQP (default settings) on every problem: the optimum for the feasible ones and the
/// `Infeasible` status for the infeasible ones (which it gives on all of them), except the
/// problems in [`SQP_KNOWN_FAILURES`].
#[test]
fn sqp_on_the_test_problems() {
    check_solver("sqp", sqp_solve, true, SQP_KNOWN_FAILURES);
}

/// The SQP's known failures, each required to pass: fails until the SQP is fixed for them.
#[test]
#[ignore = "known SQP limitations (SQP_KNOWN_FAILURES): HS013's degenerate optimum"]
fn sqp_known_failures() {
    let problems = testing::all();
    let mut failures = Vec::new();
    for (name, why) in SQP_KNOWN_FAILURES {
        let p = problems
            .iter()
            .find(|p| p.name == *name)
            .expect("a known failure names a test problem");
        let out = sqp_solve(p.nlp.as_ref(), &p.z0);
        if let Err(e) = verdict(p, &out, true) {
            failures.push(format!("{name} ({why}): {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The interior-point solver on every problem; it must also report the infeasible ones as
/// `Infeasible`.
#[test]
fn ipm_on_the_test_problems() {
    check_solver("ipm", ipm_solve, true, IPM_KNOWN_FAILURES);
}

/// Problems the interior-point solver does not solve to their stated accuracy, and why.
const IPM_KNOWN_FAILURES: &[(&str, &str)] = &[(
    "hs013",
    "degenerate optimum without multipliers: the barrier iterates approach the cusp and \
     the solve ends `acceptable` at f = 0.987 (violation ~3e-7, within acceptable_tol), \
     outside the problem's 1e-2 band",
)];

/// `check_solver` fails a solver that returns a wrong point (so the solver tests can fail).
#[test]
#[should_panic(expected = "start-point:")]
fn check_solver_fails_a_wrong_solver() {
    let start_point = |nlp: &dyn Nlp, z0: &[f64]| Outcome {
        status: "converged".into(),
        success: true,
        infeasible: false,
        iterations: 0,
        f: nlp.objective(z0),
        z: z0.to_vec(),
    };
    check_solver("start-point", start_point, false, &[]);
}

/// Both solvers stop after exactly `max_iter` iterations on a problem that needs more.
#[test]
fn the_iteration_limit_is_the_number_of_iterations_taken() {
    for p in testing::all() {
        let full = ipm::solve_warm(p.nlp.as_ref(), &p.z0, None, &IpmSettings::default());
        let Ok(full) = full else { continue };
        if full.stats.n_iter < 4 {
            continue;
        }
        let limit = full.stats.n_iter / 2;
        let ipm_settings = IpmSettings {
            max_iter: limit,
            ..IpmSettings::default()
        };
        let cut = ipm::solve_warm(p.nlp.as_ref(), &p.z0, None, &ipm_settings).expect(p.name);
        assert_eq!(cut.status, SqpStatus::MaxIterations, "{}", p.name);
        assert_eq!(cut.stats.n_iter, limit, "ipm on {}", p.name);
        let sqp_full = sqp::solve(p.nlp.as_ref(), &p.z0, &SqpSettings::default());
        let Ok(sqp_full) = sqp_full else { continue };
        if sqp_full.stats.n_iter < 4 {
            continue;
        }
        let limit = sqp_full.stats.n_iter / 2;
        let sqp_settings = SqpSettings {
            max_iter: limit,
            ..SqpSettings::default()
        };
        let cut = sqp::solve(p.nlp.as_ref(), &p.z0, &sqp_settings).expect(p.name);
        assert_eq!(cut.status, SqpStatus::MaxIterations, "{}", p.name);
        assert_eq!(cut.stats.n_iter, limit, "sqp on {}", p.name);
    }
}
