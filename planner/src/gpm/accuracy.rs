//! The error of a continuous solution against its ODE, per mesh segment, as GPOPS-II
//! estimates it (Patterson, Hager and Rao 2014, *A ph mesh refinement method for optimal
//! control*, sec. 3).
//!
//! For segment k on [t_k, t_{k+1}] with state polynomial x_k (degree n_k, through the
//! segment's start state and its n_k LG states) and the control interpolant u (the one
//! [`ContinuousSolution::control_at`] gives, clamped to the control bounds when the solution
//! carries them):
//!
//! - **sample points** τ_j: the n_k + 1 LG points of degree n_k + 1 in (−1, 1) and the
//!   segment's end τ = 1 (one more point than the collocation uses, so the estimate sees the
//!   polynomial between its nodes and at its end);
//! - **integrated state** x̃(τ_j) = x_k(−1) + ∫_{−1}^{τ_j} (Δt_k/2) f(x_k(s), u(s)) ds, the
//!   integral accumulated subinterval by subinterval [τ_{j−1}, τ_j] (τ_0 = −1), each by
//!   Gauss-Legendre quadrature on [`quadrature_points`] points (exact for a polynomial
//!   integrand of degree 2 n_k + 3 up to n_k = 14; the integrand is evaluated, not
//!   interpolated);
//! - **relative error** e_k = max_j max_i |x̃_i(τ_j) − x_k,i(τ_j)| / (1 + max_j |x_k,i(τ_j)|).
//!
//! The differences are of two unwrapped functions, so the heading needs no wrapping. A
//! solution that satisfies its collocation equations exactly has e_k of the order of the
//! interpolation error of f on the segment: it falls spectrally with n_k on a smooth
//! solution, and it is what a solver's tolerance on the collocation rows cannot show.

use super::dynamics::Dynamics;
use super::nodes::lg_points;
use super::solution::ContinuousSolution;

/// The per-segment ODE error of a continuous solution ([`mesh_error`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshError {
    /// e_k per segment (dimensionless, relative as in the module docs).
    pub per_segment: Vec<f64>,
    /// The largest e_k.
    pub max: f64,
}

/// Gauss-Legendre points per subinterval between two sample points of a segment of `n`
/// LG points: n + 2, at most 16 (a subinterval is about 2/(n + 2) of the segment wide, so 16
/// points leave the quadrature error far below the collocation's).
pub fn quadrature_points(n: usize) -> usize {
    (n + 2).min(16)
}

/// The ODE error of `solution` under `dynamics` per mesh segment (module docs), or `None`
/// when a number on the way is not finite (a state or control that is, or a dynamics that
/// overflows on them).
///
/// # Panics
/// If `dynamics` has other dimensions than the solution's states and controls.
pub fn mesh_error<D: Dynamics>(solution: &ContinuousSolution, dynamics: &D) -> Option<MeshError> {
    let nx = dynamics.nx();
    let nu = dynamics.nu();
    assert!(
        solution.seg_states.iter().flatten().all(|x| x.len() == nx)
            && solution.node_u.iter().all(|u| u.len() == nu),
        "invariant: the dynamics' dimensions are the solution's"
    );
    let bounds = &solution.seg_bounds_s;
    let mut per_segment = Vec::with_capacity(solution.mesh().segments());
    for (k, &n) in solution.mesh().points().iter().enumerate() {
        let half_dt = 0.5 * (bounds[k + 1] - bounds[k]);
        let e = segment_error(solution, dynamics, k, n, half_dt);
        if !e.is_finite() {
            return None;
        }
        per_segment.push(e);
    }
    let max = per_segment.iter().copied().fold(0.0, f64::max);
    Some(MeshError { per_segment, max })
}

/// e_k of segment `k` with `n` LG points and half width `half_dt` (s); NaN when a number
/// is not finite.
fn segment_error<D: Dynamics>(
    sol: &ContinuousSolution,
    dyn_: &D,
    k: usize,
    n: usize,
    half_dt: f64,
) -> f64 {
    let (nx, nu) = (dyn_.nx(), dyn_.nu());
    let (mut samples, _) = lg_points(n + 1);
    samples.push(1.0);
    let (qx, qw) = lg_points(quadrature_points(n));
    let mut x = vec![0.0; nx];
    let mut u = vec![0.0; nu];
    let mut f = vec![0.0; nx];
    // x̃ accumulated from the polynomial's start
    let mut integ = vec![0.0; nx];
    sol.segment_state_at(k, -1.0, &mut integ);
    let mut max_diff = vec![0.0_f64; nx];
    let mut max_abs = vec![0.0_f64; nx];
    let mut a = -1.0;
    for &b in &samples {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (&s, &w) in qx.iter().zip(&qw) {
            let tau = mid + half * s;
            sol.segment_state_at(k, tau, &mut x);
            sol.segment_control_at(k, tau, &mut u);
            dyn_.f(&x, &u, &mut f);
            for (acc, fi) in integ.iter_mut().zip(&f) {
                *acc += half_dt * half * w * fi;
            }
        }
        sol.segment_state_at(k, b, &mut x);
        for i in 0..nx {
            let d = (integ[i] - x[i]).abs();
            if !d.is_finite() {
                return f64::NAN;
            }
            max_diff[i] = max_diff[i].max(d);
            max_abs[i] = max_abs[i].max(x[i].abs());
        }
        a = b;
    }
    max_diff
        .iter()
        .zip(&max_abs)
        .map(|(d, m)| d / (1.0 + m))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpm::{LgBasis, Mesh, NodeValues};

    /// ẋ = u + c for one state and one control.
    struct Drift(f64);

    impl Dynamics for Drift {
        fn nx(&self) -> usize {
            1
        }
        fn nu(&self) -> usize {
            1
        }
        fn f(&self, _x: &[f64], u: &[f64], out: &mut [f64]) {
            out[0] = u[0] + self.0;
        }
        fn jacobians(&self, _x: &[f64], _u: &[f64], jx: &mut [f64], ju: &mut [f64]) {
            jx[0] = 0.0;
            ju[0] = 1.0;
        }
        fn hessian_xx(&self, _x: &[f64], _u: &[f64], _l: &[f64], h: &mut [f64]) {
            h[0] = 0.0;
        }
    }

    /// Node values of x(t) = p(t) with u = p′(t) at the LG points, p of degree `deg`.
    fn poly_values(points: &[usize], tf: f64, deg: i32) -> NodeValues {
        let mesh = Mesh::new(points.to_vec()).unwrap();
        let bounds = mesh.bounds_s(tf);
        let p = |t: f64| 2.0 + 0.5 * t - 0.1 * t * t + 0.01 * t.powi(deg);
        let dp = |t: f64| 0.5 - 0.2 * t + 0.01 * f64::from(deg) * t.powi(deg - 1);
        let mut seg_states = Vec::new();
        let mut seg_controls = Vec::new();
        for (s, &n) in points.iter().enumerate() {
            let basis = LgBasis::new(n);
            let (t0, t1) = (bounds[s], bounds[s + 1]);
            let at = |tau: f64| t0 + 0.5 * (tau + 1.0) * (t1 - t0);
            seg_states.push(basis.support.iter().map(|&tau| vec![p(at(tau))]).collect());
            seg_controls.push(
                basis.support[1..]
                    .iter()
                    .map(|&tau| vec![dp(at(tau))])
                    .collect(),
            );
        }
        NodeValues {
            tf_s: tf,
            seg_states,
            seg_controls,
            x_final: vec![p(tf)],
        }
    }

    /// A polynomial solution of ẋ = u (degree n, so u = p′ is the control interpolant
    /// exactly) has an error at round-off; with a drift c the answer is known exactly:
    /// x̃ − x = c (t − t_k), largest at the segment's end, c Δt_k / (1 + max |x|).
    #[test]
    fn the_estimate_is_zero_for_an_exact_solution_and_exact_for_a_drift() {
        let points = [6, 5, 7];
        let tf = 3.0;
        let v = poly_values(&points, tf, 5);
        let sol = ContinuousSolution::new(&v);
        let exact = mesh_error(&sol, &Drift(0.0)).unwrap();
        assert_eq!(exact.per_segment.len(), 3);
        assert!(exact.max < 1e-14, "{exact:?}");
        let c = 1e-3;
        let drift = mesh_error(&sol, &Drift(c)).unwrap();
        let bounds = sol.seg_bounds_s.clone();
        for k in 0..3 {
            // max |x| over the sample points: the polynomial is monotone on [0, 3]
            let (mut xa, mut xb) = ([0.0], [0.0]);
            sol.segment_state_at(k, -1.0, &mut xa);
            sol.segment_state_at(k, 1.0, &mut xb);
            let want = c * (bounds[k + 1] - bounds[k]) / (1.0 + xb[0].abs().max(xa[0].abs()));
            let got = drift.per_segment[k];
            assert!(
                (got - want).abs() < 1e-9 * want,
                "segment {k}: {got} vs {want}"
            );
        }
        let largest = drift.per_segment.iter().copied().fold(0.0, f64::max);
        assert_eq!(drift.max.to_bits(), largest.to_bits());
    }

    /// A state polynomial of degree n + 1 that the nodes cannot represent: the estimate sees
    /// the interpolation error, and a non-finite node gives `None`.
    #[test]
    fn the_estimate_sees_an_unrepresented_solution_and_rejects_nan() {
        let v = poly_values(&[4, 4], 2.0, 6);
        let sol = ContinuousSolution::new(&v);
        let e = mesh_error(&sol, &Drift(0.0)).unwrap();
        assert!(e.max > 1e-7, "{e:?}");
        let mut bad = v.clone();
        bad.seg_states[1][2][0] = f64::NAN;
        assert!(mesh_error(&ContinuousSolution::new(&bad), &Drift(0.0)).is_none());
    }
}
