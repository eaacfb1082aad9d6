//! Costate estimates from the multipliers of a GPM solution, the Hamiltonian at the LG
//! points, and the minimum-principle check (the costate mapping of Benson et al. 2006,
//! *Direct trajectory optimization and costate estimation via an orthogonal collocation
//! method*, J. Guid. Control Dyn. 29(6), and Garg et al. 2010, *A unified framework for the
//! numerical solution of optimal control problems using pseudospectral methods*,
//! Automatica 46(11), extended to the multi-interval transcription of
//! [`GpmTranscription`]).
//!
//! ```text
//! NLP:        min J·obj_scale  s.t.  c = c_phys / x_scale[s] = 0,   L = f + yᵀc (crate::nlp)
//! physical:   J + Σ Λᵀ c_phys   with   Λ = y / (obj_scale · x_scale[s])
//! segment k, LG weights w_i, collocation multipliers Λ_{k,i}, quadrature multiplier Λ_F^k:
//!   λ_{k,i} = −(Λ_{k,i} / w_i + Λ_F^k)        costate at LG point i
//!   λ_k(τ = 1) = −Λ_F^k                       costate at the segment's end
//! Pontryagin (this sign):  H = w_energy |u|² + λᵀ f(x, u),  λ̇ = −∂H/∂x,  u minimizes H
//! ```
//!
//! The sign follows from the collocation rows D X − (α_k tf/2) f and L = J + Λᵀc (α_k
//! cancels): the stationarity of L in U_i, divided by (α_k tf/2) w_i, is exactly
//! 2 w_energy U_i + (∂f/∂u)ᵀ λ_i = ∂H/∂u = 0 at an interior control, and the net bound
//! multiplier has the sign that makes U_i minimize H over the box at a bound. Both solvers
//! of the crate ([`crate::sqp`] and [`crate::ipm`]) return multipliers of L = f + yᵀc (the
//! convention of [`crate::nlp::Nlp::hessian_values`]; the interior-point method's dual
//! residual is ∇f + Jᵀy): `planner/tests/costates.rs` checks the costates of both against
//! analytic ones, so one mapping serves both.
//!
//! Checks a converged solution passes:
//!
//! - **H constant.** For autonomous dynamics H is constant along an optimal trajectory;
//!   at the LG points it is constant up to the discretization error (spectrally small on a
//!   smooth solution), so [`Costates::hamiltonian_spread`] measures it. Not where the
//!   discrete problem differs from the continuous one: an obstacle row active at an LG point
//!   makes λ jump there by ν ∇q and H by ν q̇ (ν its physical multiplier, q̇ the rate of q
//!   along the path, not 0 at a node where the continuous path would touch tangentially);
//!   and when the NLP's multipliers are not unique (more active constraints than variables,
//!   as for a bang-bang control switching exactly at a segment boundary), the solver returns
//!   one of a family of costates of which only one makes H continuous.
//! - **H = −w_time** for free final time: the stationarity of L in tf (tf not at a bound) is
//!   exactly w_time + Σ_k (α_k/2) Σ_i w_i H_ki = 0, so [`Costates::mean_hamiltonian`] is
//!   −w_time to the solver's tolerance, whatever the mesh.
//!
//! With a moving obstacle the problem is not autonomous (its rows depend on t = tf·θ), so
//! neither holds: H changes along the path by ∂H/∂t (the active moving rows' multipliers
//! times the rate at which the obstacle moves against the path), and the stationarity in tf
//! gains those rows' tf derivatives, so mean H is not −w_time. [`Costates::time_varying`]
//! says so; the minimum principle still holds node by node.
//! - **Minimum principle.** f is affine in u (the [`Dynamics`] contract), f = f₀(x) + B(x) u,
//!   so with the switching function σ = Bᵀλ the minimum of H over the control box separates
//!   by component: minimize w_e u_j² + σ_j u_j on [lb_j, ub_j], u_j* = clamp(−σ_j / (2 w_e))
//!   if w_e > 0, else lb_j if σ_j > 0, ub_j if σ_j < 0 and u_j itself if σ_j = 0. The gap
//!   H(u) − H(u*) = Σ_j [w_e (u_j − u_j*)² + (2 w_e u_j* + σ_j)(u_j − u_j*)] (the form of
//!   w_e (u_j² − u_j*²) + σ_j (u_j − u_j*) without the cancellation) is ≥ 0; the KKT
//!   conditions of the NLP in U_i are this minimization at the node, so the gap is of the
//!   order of the solver's tolerance at a KKT point and grows when a control is moved off.

use super::dynamics::Dynamics;
use super::transcription::GpmTranscription;
use crate::nlp::Nlp;

/// Costates, Hamiltonian and the minimum-principle gap at the LG points of a solution
/// ([`GpmTranscription::costates`]). Units: with "cost" the unit of J (seconds when
/// w_time = 1 weights tf), λ_s is cost per unit of state s, H is cost per second
/// (dimensionless when the cost is in seconds) and σ_j is cost per second per unit of
/// control j.
#[derive(Debug, Clone, PartialEq)]
pub struct Costates {
    /// λ at every LG point (segment-major, the order of
    /// [`super::ContinuousSolution::node_t_s`]), nx each (cost per state unit).
    pub node_lambda: Vec<Vec<f64>>,
    /// Per segment, λ at its end τ = 1 (−Λ_F^k in the module docs), nx each (cost per state
    /// unit).
    pub seg_end_lambda: Vec<Vec<f64>>,
    /// H = w_energy |u|² + λᵀ f(x, u) at every LG point (cost/s).
    pub hamiltonian: Vec<f64>,
    /// Switching functions σ = (∂f/∂u)ᵀ λ at every LG point, nu each (cost/s per control
    /// unit).
    pub switching: Vec<Vec<f64>>,
    /// Per LG point: H(x, u, λ) − min over u′ in [u_lb, u_ub] of H(x, u′, λ) (cost/s; ≥ 0,
    /// clamped at 0 where a control outside its box by the solver's tolerance would make it
    /// negative; 0 when the node's control minimizes H).
    pub min_principle_gap: Vec<f64>,
    /// The time average of H by the Gauss quadrature, Σ_k α_k Σ_i w_i H_ki / 2 (cost/s).
    pub mean_hamiltonian: f64,
    /// The scale of H [`Costates::max_min_principle_gap`] divides by:
    /// max(|mean H|, max_i |λ_iᵀ f_i|, max_i w_energy |u_i|², f64::MIN_POSITIVE) (cost/s), the
    /// largest of the terms H is made of.
    pub hamiltonian_scale: f64,
    /// True when the problem is time-varying (a moving obstacle): H need not be constant
    /// nor its mean −w_time (module doc).
    pub time_varying: bool,
}

impl Costates {
    /// (max H − min H) / |mean H| over the LG points (dimensionless). 0 when H is the same
    /// at every point (even if mean H is 0), +∞ when mean H is 0 and H is not constant;
    /// NaN only if a field holds NaN (never for a [`Costates`] from
    /// [`GpmTranscription::costates`], whose numbers are finite).
    pub fn hamiltonian_spread(&self) -> f64 {
        if self.mean_hamiltonian.is_nan() || self.hamiltonian.iter().any(|h| h.is_nan()) {
            return f64::NAN;
        }
        let (lo, hi) = self
            .hamiltonian
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                (lo.min(h), hi.max(h))
            });
        let range = hi - lo;
        if self.hamiltonian.is_empty() || range <= 0.0 {
            return 0.0;
        }
        range / self.mean_hamiltonian.abs()
    }

    /// The largest [`Costates::min_principle_gap`] divided by
    /// [`Costates::hamiltonian_scale`] (dimensionless; 0 for no LG points).
    pub fn max_min_principle_gap(&self) -> f64 {
        self.min_principle_gap.iter().copied().fold(0.0, f64::max) / self.hamiltonian_scale
    }
}

/// The minimizer of w_e u² + σ u over [lb, ub]: the clamped vertex for w_e > 0, the bound
/// σ points away from for w_e = 0, and `u` itself when σ = 0 too (every u minimizes).
fn box_minimizer(w_e: f64, sigma: f64, u: f64, lb: f64, ub: f64) -> f64 {
    if w_e > 0.0 {
        (-sigma / (2.0 * w_e)).clamp(lb, ub)
    } else if sigma > 0.0 {
        lb
    } else if sigma < 0.0 {
        ub
    } else {
        u
    }
}

impl<D: Dynamics> GpmTranscription<D> {
    /// Costates, Hamiltonian and minimum-principle gap (module docs) from the equality
    /// multipliers `y_eq` (as the SQP and the interior-point method give them,
    /// [`crate::sqp::SqpResult::y_eq`]: both use L = f + yᵀc) at the scaled point `z`.
    ///
    /// Only the collocation and quadrature multipliers enter λ; the obstacle and bound
    /// multipliers are not needed (they enter λ̇, which is not computed). The costates do
    /// not depend on `z`; H, σ and the gap do, so moving a node with the same multipliers
    /// shows in them.
    ///
    /// `None` when `z` or `y_eq` does not have this transcription's length (n, m_eq) or a
    /// number on the way is not finite (a non-finite input or a dynamics that overflows).
    pub fn costates(&self, z: &[f64], y_eq: &[f64]) -> Option<Costates> {
        if z.len() != self.n() || y_eq.len() != self.m_eq() {
            return None;
        }
        let p = self.problem();
        let (nx, nu) = (p.dynamics.nx(), p.dynamics.nu());
        let we = p.w_energy;
        let nn = self.mesh().total();
        let mut node_lambda = Vec::with_capacity(nn);
        let mut seg_end_lambda = Vec::with_capacity(self.segments());
        let mut hamiltonian = Vec::with_capacity(nn);
        let mut switching = Vec::with_capacity(nn);
        let mut min_principle_gap = Vec::with_capacity(nn);
        let mut mean_hamiltonian = 0.0;
        let mut scale = f64::MIN_POSITIVE;
        let (mut x, mut u, mut f) = (vec![0.0; nx], vec![0.0; nu], vec![0.0; nx]);
        let (mut jx, mut ju) = (vec![0.0; nx * nx], vec![0.0; nx * nu]);
        // physical multiplier of row `r` of state `s`
        let phys = |r: usize, s: usize| y_eq[r] / (self.obj_scale * self.x_scale[s]);
        for k in 0..self.segments() {
            let weights = &self.basis(k).weights;
            let lam_f: Vec<f64> = (0..nx).map(|s| phys(self.row_quad(k, s), s)).collect();
            seg_end_lambda.push(lam_f.iter().map(|v| -v).collect::<Vec<f64>>());
            let mut seg_sum = 0.0;
            for (i, &w) in weights.iter().enumerate() {
                let lam: Vec<f64> = (0..nx)
                    .map(|s| -(phys(self.row_col(k, i, s), s) / w + lam_f[s]))
                    .collect();
                let b = self.node(k, i);
                self.state_at(z, b, &mut x);
                self.control_at(z, b, &mut u);
                p.dynamics.f(&x, &u, &mut f);
                p.dynamics.jacobians(&x, &u, &mut jx, &mut ju);
                let sigma: Vec<f64> = (0..nu)
                    .map(|j| (0..nx).map(|s| ju[s * nu + j] * lam[s]).sum())
                    .collect();
                let lam_f_dot: f64 = lam.iter().zip(&f).map(|(l, fs)| l * fs).sum();
                let u2: f64 = u.iter().map(|v| v * v).sum();
                let h = we * u2 + lam_f_dot;
                let mut gap = 0.0;
                for j in 0..nu {
                    let us = box_minimizer(we, sigma[j], u[j], p.u_lb[j], p.u_ub[j]);
                    let d = u[j] - us;
                    gap += we * d * d + (2.0 * we * us + sigma[j]) * d;
                }
                scale = scale.max(lam_f_dot.abs()).max(we * u2);
                seg_sum += w * h;
                node_lambda.push(lam);
                hamiltonian.push(h);
                switching.push(sigma);
                // not gap.max(0.0): that would hide a NaN
                min_principle_gap.push(if gap < 0.0 { 0.0 } else { gap });
            }
            mean_hamiltonian += 0.5 * self.alpha(k) * seg_sum;
        }
        let hamiltonian_scale = scale.max(mean_hamiltonian.abs());
        let finite = hamiltonian_scale.is_finite()
            && mean_hamiltonian.is_finite()
            && node_lambda
                .iter()
                .chain(&seg_end_lambda)
                .chain(&switching)
                .flatten()
                .chain(&hamiltonian)
                .chain(&min_principle_gap)
                .all(|v| v.is_finite());
        finite.then_some(Costates {
            node_lambda,
            seg_end_lambda,
            hamiltonian,
            switching,
            min_principle_gap,
            mean_hamiltonian,
            hamiltonian_scale,
            time_varying: p.obstacles.iter().any(model::Obstacle::is_moving),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_h(hamiltonian: Vec<f64>, mean: f64) -> Costates {
        Costates {
            node_lambda: Vec::new(),
            seg_end_lambda: Vec::new(),
            hamiltonian,
            switching: Vec::new(),
            min_principle_gap: vec![0.0, 3.0, 1.0],
            mean_hamiltonian: mean,
            hamiltonian_scale: 2.0,
            time_varying: false,
        }
    }

    #[test]
    fn spread_and_gap_policies() {
        let c = with_h(vec![-1.0, -1.5, -0.5], -1.0);
        assert!((c.hamiltonian_spread() - 1.0).abs() < 1e-15);
        assert!((c.max_min_principle_gap() - 1.5).abs() < 1e-15);
        let zero = 0.0_f64.to_bits();
        assert_eq!(
            with_h(vec![2.0, 2.0], 0.0).hamiltonian_spread().to_bits(),
            zero
        );
        assert_eq!(with_h(Vec::new(), 0.0).hamiltonian_spread().to_bits(), zero);
        let inf = with_h(vec![1.0, -1.0], 0.0).hamiltonian_spread();
        assert!(inf.is_infinite() && inf > 0.0);
        assert!(
            with_h(vec![1.0, f64::NAN], 1.0)
                .hamiltonian_spread()
                .is_nan()
        );
    }

    /// The minimizer against a fine sampling of the box, and the gap formula against the
    /// difference of H itself.
    #[test]
    fn the_box_minimizer_minimizes() {
        let (lb, ub) = (-2.0, 3.0);
        for &we in &[0.0, 0.5] {
            for &sigma in &[-7.0, -1.0, 0.0, 0.4, 9.0] {
                let h = |u: f64| we * u * u + sigma * u;
                let u = 1.3;
                let us = box_minimizer(we, sigma, u, lb, ub);
                assert!((lb..=ub).contains(&us));
                let sampled = (0..=5000)
                    .map(|j| h(lb + (ub - lb) * f64::from(j) / 5000.0))
                    .fold(f64::INFINITY, f64::min);
                assert!(h(us) <= sampled + 1e-12, "{we} {sigma}: {us}");
                let d = u - us;
                let gap = we * d * d + (2.0 * we * us + sigma) * d;
                assert!((gap - (h(u) - h(us))).abs() < 1e-12);
            }
        }
    }
}
