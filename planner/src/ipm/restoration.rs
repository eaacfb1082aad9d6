//! The feasibility restoration: when the line search finds no acceptable step length, steps
//! that reduce the constraint violation θ alone until the filter admits the point again.
//!
//! Each step is the least-norm step to the linearized constraints in the metric of the
//! barrier, `min ½ dxᵀ(Σx + ζI)dx + ½ dsᵀ Σs ds  s.t.  J_c dx = −c,  J_g dx + ds = −(g + s)`
//! with ζ = √μ (IPOPT's proximity weight of its restoration phase), kept inside the bounds
//! by the fraction to the boundary and backtracked until θ falls by the Armijo rule. This is
//! a smaller algorithm than IPOPT's restoration phase (a whole interior-point solve of the
//! ℓ1 violation); when it stalls with θ well above the tolerance, the point is a stationary
//! point of the violation and the problem is reported infeasible.

use crate::nlp::Nlp;
use crate::sqp::SqpStatus;

use super::iterate::evaluate;
use super::solver::Solver;

/// Restoration steps before giving up.
const MAX_STEPS: usize = 100;
/// The violation must fall to this fraction of its value at the start of the restoration.
const KAPPA_RESTO: f64 = 0.9;
/// Relative decrease of θ below which a step counts as no progress, and how many such steps
/// in a row end the restoration.
const STALL_DECREASE: f64 = 1e-6;
const STALL_STEPS: usize = 5;

impl<P: Nlp + ?Sized> Solver<'_, P> {
    /// Restores: Ok once the filter admits the iterate with θ reduced by `KAPPA_RESTO`;
    /// Err(Infeasible) at a stationary point of the violation, Err(NumericalError) when the
    /// linear algebra fails.
    pub(super) fn restore(&mut self) -> Result<(), SqpStatus> {
        let theta0 = self.ev.theta;
        let (n, m) = (self.it.x.len(), self.me + self.mi);
        let zero_hess = vec![0.0; self.hess.len()];
        let mut stalled = 0;
        for _ in 0..MAX_STEPS {
            if self.start.elapsed() >= self.settings.time_limit {
                return Err(SqpStatus::MaxTime);
            }
            let (mut sigma, rows) = self.diagonals();
            let zeta = self.mu.sqrt();
            sigma.iter_mut().for_each(|s| *s += zeta);
            self.kkt.assemble(&zero_hess, &self.jac, &sigma, &rows);
            let t = std::time::Instant::now();
            let mut sol = vec![0.0; n + m];
            sol[n..]
                .iter_mut()
                .zip(&self.ev.e)
                .for_each(|(r, e)| *r = -e);
            let solved = self.kkt.factor_corrected(self.mu).is_ok() && self.kkt.solve(&mut sol, 3);
            self.stats.qp_solve_time_s += t.elapsed().as_secs_f64();
            if !solved {
                return Err(SqpStatus::NumericalError);
            }
            let mut d = super::iterate::Direction::zeros(&self.it);
            d.dx.copy_from_slice(&sol[..n]);
            for k in 0..self.mi {
                d.ds[k] = -self.it.s[k] / self.it.v[k] * sol[n + self.me + k];
            }
            let theta = self.ev.theta;
            let mut alpha = self.it.max_primal_step(&self.b, &d, self.tau);
            let mut accepted = None;
            while alpha > 1e-12 {
                let (x, s) = self.it.primal_trial(&d, alpha);
                self.stats.n_fun_eval += 1;
                if let Some(ev) = evaluate(self.nlp, &self.b, &x, &s, self.mu)
                    && ev.theta <= (1.0 - 1e-4 * alpha) * theta
                {
                    accepted = Some((alpha, ev));
                    break;
                }
                alpha /= 2.0;
            }
            let Some((alpha, ev)) = accepted else {
                return Err(self.stall_status());
            };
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
            if self.ev.theta > (1.0 - STALL_DECREASE) * theta {
                stalled += 1;
                if stalled >= STALL_STEPS {
                    return Err(self.stall_status());
                }
            } else {
                stalled = 0;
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
