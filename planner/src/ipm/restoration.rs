//! The feasibility restoration: when the line search finds no acceptable step length, steps
//! that reduce the constraint violation θ alone until the filter admits the point again.
//!
//! Each step is a Levenberg-Marquardt step of ½‖c‖² + ½‖g + s‖² in the metric of the
//! primal barrier of the bounds (see `restoration_direction`), kept inside the bounds by
//! the fraction to the boundary; its damping rises when a step does not reduce θ. This is
//! a smaller algorithm than IPOPT's restoration phase (a whole interior-point solve of the
//! ℓ1 violation); when the damping reaches its ceiling with θ well above the tolerance, the
//! point is a stationary point of the violation and the problem is reported infeasible. A
//! stall at a small μ is retried once from a reset barrier (μ = `mu_init`, multipliers at
//! complementarity).

use crate::nlp::Nlp;
use crate::sqp::SqpStatus;

use super::iterate::{Direction, evaluate};
use super::solver::Solver;

/// Restoration steps before giving up.
const MAX_STEPS: usize = 100;
/// The violation must fall to this fraction of its value at the start of the restoration.
const KAPPA_RESTO: f64 = 0.9;
/// The Levenberg-Marquardt damping: its start, floor and the ceiling past which the
/// restoration stalls.
const LM_INIT: f64 = 1e-4;
const LM_MIN: f64 = 1e-8;
const LM_MAX: f64 = 1e8;
/// The least barrier parameter of the restoration's metric.
const RESTO_MU: f64 = 1e-2;

impl<P: Nlp + ?Sized> Solver<'_, P> {
    /// Restores: Ok once the filter admits the iterate with θ reduced by `KAPPA_RESTO`;
    /// Err(Infeasible) at a stationary point of the violation, Err(NumericalError) when the
    /// linear algebra fails.
    pub(super) fn restore(&mut self) -> Result<(), SqpStatus> {
        match self.restoration_steps() {
            // a stall at a small barrier parameter: the metric of the bounds near which the
            // iterate sits may hold it there; once more from a reset barrier
            Err(SqpStatus::Infeasible) if self.mu < self.settings.mu_init => {
                self.reset_barrier(self.settings.mu_init);
                self.restoration_steps()
            }
            other => other,
        }
    }

    /// μ back to `mu`, the bound and slack multipliers at complementarity μ, the filter
    /// emptied.
    fn reset_barrier(&mut self, mu: f64) {
        self.mu = mu;
        self.tau = self.settings.tau_min.max(1.0 - mu);
        self.it.bound_multipliers_at(&self.b, mu);
        self.it.v = self.it.s.iter().map(|s| mu / s).collect();
        self.filter.reset();
        self.ev.phi = self.ev.f + mu * super::iterate::log_barrier(&self.it.x, &self.it.s, &self.b);
    }

    /// The Levenberg-Marquardt step of the violation at damping λ:
    /// `min ½‖J_c dx + c‖² + ½‖J_g dx + ds + g + s‖² + ½ dxᵀ(Σx + λ)dx + ½ dsᵀ(Σs + λ)ds`,
    /// Σ = μ_r/w² the primal barrier Hessian of each bound and slack distance w (μ_r =
    /// max(μ, `RESTO_MU`), so that the iterate can leave the bounds it sits at). Its KKT
    /// matrix `[Σx + λ, Jᵀ; J, −D]` (D = 1 on the equality rows, 1 + 1/(Σs + λ) on the
    /// inequality rows) is quasi-definite. None when the linear algebra fails.
    fn restoration_direction(&mut self, lambda: f64) -> Option<Direction> {
        let mu_r = self.mu.max(RESTO_MU);
        let n = self.it.x.len();
        let mut sigma = vec![lambda; n];
        let barrier = |_: usize, w: f64| mu_r / (w * w);
        self.it.add_at_bounds(&self.b, &mut sigma, barrier, barrier);
        let mut rows = vec![-1.0; self.me + self.mi];
        let slack_weight: Vec<f64> = self.it.s.iter().map(|s| mu_r / (s * s) + lambda).collect();
        for (k, w) in slack_weight.iter().enumerate() {
            rows[self.me + k] = -1.0 - 1.0 / w;
        }
        let zero_hess = vec![0.0; self.hess.len()];
        self.kkt.assemble(&zero_hess, &self.jac, &sigma, &rows);
        let t = std::time::Instant::now();
        let mut sol = vec![0.0; n + rows.len()];
        sol[n..]
            .iter_mut()
            .zip(&self.ev.e)
            .for_each(|(r, e)| *r = -e);
        let solved = self.kkt.factor_corrected(self.mu).is_ok() && self.kkt.solve(&mut sol, 3);
        self.stats.qp_solve_time_s += t.elapsed().as_secs_f64();
        if !solved {
            return None;
        }
        let mut d = Direction::zeros(&self.it);
        d.dx.copy_from_slice(&sol[..n]);
        for (k, w) in slack_weight.iter().enumerate() {
            d.ds[k] = -sol[n + self.me + k] / w;
        }
        Some(d)
    }

    /// The restoration steps (see [`Solver::restore`]): the damping falls by 3 after a step
    /// that reduces θ, rises by 10 after one that does not; past `LM_MAX` the iterate is a
    /// stationary point of the violation.
    fn restoration_steps(&mut self) -> Result<(), SqpStatus> {
        let theta0 = self.ev.theta;
        let mut lambda = LM_INIT;
        for _ in 0..MAX_STEPS {
            if self.start.elapsed() >= self.settings.time_limit {
                return Err(SqpStatus::MaxTime);
            }
            let d = self
                .restoration_direction(lambda)
                .ok_or(SqpStatus::NumericalError)?;
            // the step's own measure: ½‖e‖² (an ℓ1 test could reject a descent step of it)
            let sq = |e: &[f64]| 0.5 * e.iter().map(|v| v * v).sum::<f64>();
            let before = sq(&self.ev.e);
            let alpha = self.it.max_primal_step(&self.b, &d, self.tau);
            let (x, s) = self.it.primal_trial(&d, alpha);
            self.stats.n_fun_eval += 1;
            let trial = evaluate(self.nlp, &self.b, &x, &s, self.mu)
                .filter(|ev| sq(&ev.e) <= (1.0 - 1e-4 * alpha) * before);
            let Some(ev) = trial else {
                lambda *= 10.0;
                if lambda > LM_MAX {
                    return Err(self.stall_status());
                }
                continue;
            };
            lambda = (lambda / 3.0).max(LM_MIN);
            self.it.take(&self.b, &d, alpha, 0.0, self.mu);
            self.ev = ev;
            self.stats.n_iter += 1;
            if self.derivatives_ok().is_err() {
                return Err(SqpStatus::NumericalError);
            }
            if self.ev.theta <= KAPPA_RESTO * theta0
                && self.filter.admits(self.ev.theta, self.ev.phi)
            {
                return Ok(());
            }
        }
        Err(self.stall_status())
    }

    /// Infeasible when the violation is far above the tolerance, else a numerical failure.
    fn stall_status(&self) -> SqpStatus {
        if self.errors(0.0).primal > self.settings.acceptable_tol.sqrt() {
            SqpStatus::Infeasible
        } else {
            SqpStatus::NumericalError
        }
    }
}
