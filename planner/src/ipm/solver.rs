//! The interior-point loop: one [`Solver`] state, each iteration a sequence of named steps.
//!
//! ```text
//! loop:
//!     derivatives   ∇f, J, and the NLP errors E₀ and E_μ
//!     termination   E₀ ≤ tol (converged), acceptable level held, limits
//!     barrier       monotone: μ ← max(tol/10, min(κμ μ, μ^θμ)) while E_μ ≤ κε μ
//!     direction     W = ∇²L, the KKT matrix factored with inertia correction, the step
//!     line search   fraction to the boundary, filter with second-order correction; the
//!                   feasibility restoration when the step length falls below α_min
//!     update        primal and y by α, bound multipliers by α_z, safeguarded
//! ```

use std::time::Instant;

use crate::error::PlannerError;
use crate::nlp::Nlp;
use crate::sqp::{IterRecord, SqpResult, SqpStats, SqpStatus};

use super::filter::{Current, Filter, Trial};
use super::iterate::{Bounds, Direction, Eval, Iterate, evaluate};
use super::kkt::KktSystem;
use super::settings::IpmSettings;

/// IPOPT's barrier-update constants κε, κμ, θμ and the scaling limit s_max.
const KAPPA_EPS: f64 = 10.0;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
const S_MAX: f64 = 100.0;
/// Second-order corrections per iteration and their required decrease of θ.
const SOC_MAX: usize = 4;
const KAPPA_SOC: f64 = 0.99;
/// Iterative-refinement steps of each KKT solve.
const REFINE: usize = 3;
/// Least-squares multiplier estimates larger than this are dropped (IPOPT's
/// `constr_mult_init_max`).
const Y_INIT_MAX: f64 = 1e3;

/// The NLP errors at an iterate: scaled dual infeasibility, primal infeasibility (∞-norm of
/// c and g + s) and scaled complementarity at a barrier parameter.
#[derive(Debug, Clone, Copy)]
pub(super) struct Errors {
    pub dual: f64,
    pub primal: f64,
    pub compl: f64,
}

impl Errors {
    fn max(&self) -> f64 {
        self.dual.max(self.primal).max(self.compl)
    }
}

/// The state of a solve.
pub(super) struct Solver<'a, P: Nlp + ?Sized> {
    pub nlp: &'a P,
    pub settings: &'a IpmSettings,
    pub b: Bounds,
    pub me: usize,
    pub mi: usize,
    pub jac_pattern: Vec<(usize, usize)>,
    pub kkt: KktSystem,
    pub it: Iterate,
    pub ev: Eval,
    pub grad: Vec<f64>,
    pub jac: Vec<f64>,
    pub hess: Vec<f64>,
    pub mu: f64,
    pub tau: f64,
    pub filter: Filter,
    pub history: Vec<IterRecord>,
    pub stats: SqpStats,
    pub start: Instant,
    acceptable_count: usize,
}

/// Jᵀy added to `out` (n) for the Jacobian values `jac` of `pattern`.
pub(super) fn jt_mul_add(pattern: &[(usize, usize)], jac: &[f64], y: &[f64], out: &mut [f64]) {
    for (&(r, j), &v) in pattern.iter().zip(jac) {
        out[j] += v * y[r];
    }
}

/// The largest violation of the equalities and inequalities at `x` (∞ when not finite).
fn start_violation<P: Nlp + ?Sized>(nlp: &P, x: &[f64]) -> f64 {
    let (mut c, mut g) = (vec![0.0; nlp.m_eq()], vec![0.0; nlp.m_ineq()]);
    nlp.constraints(x, &mut c, &mut g);
    let worst = c
        .iter()
        .map(|v| v.abs())
        .chain(g.iter().map(|v| v.max(0.0)))
        .fold(0.0, f64::max);
    if worst.is_finite() {
        worst
    } else {
        f64::INFINITY
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

impl<'a, P: Nlp + ?Sized> Solver<'a, P> {
    /// The solver at the start point: x pushed into the bounds, slacks from g, bound
    /// multipliers 1, y from `y0` or least squares.
    pub fn new(
        nlp: &'a P,
        z0: &[f64],
        y0: Option<(&[f64], &[f64])>,
        settings: &'a IpmSettings,
    ) -> Result<Self, PlannerError> {
        let start = Instant::now();
        let (n, me, mi) = (nlp.n(), nlp.m_eq(), nlp.m_ineq());
        let b = Bounds::of(nlp).map_err(|r| PlannerError::invalid("bounds", r))?;
        let mut x = z0.to_vec();
        if x.iter().any(|v| !v.is_finite()) {
            return Err(PlannerError::invalid("initial point", "is not finite"));
        }
        // a warm start needs multipliers of the right sizes and a start near feasibility
        let violation = start_violation(nlp, &x);
        let warm = y0.is_some_and(|(ye, yi)| ye.len() == me && yi.len() == mi)
            && violation <= settings.warm_start.max_violation;
        let (mu, push, frac) = if warm {
            let w = settings.warm_start;
            (w.mu_init, w.bound_push, w.bound_push)
        } else {
            (settings.mu_init, settings.bound_push, settings.bound_frac)
        };
        b.push_inside(&mut x, push, frac);
        let jac_pattern = nlp.jacobian_pattern();
        let hess_pattern = nlp.hessian_pattern();
        let kkt = KktSystem::new(
            n,
            me + mi,
            &hess_pattern,
            &jac_pattern,
            b.fixed.clone(),
            None,
        )
        .ok_or_else(|| PlannerError::invalid("KKT matrix", "symbolic analysis failed"))?;
        let mut c = vec![0.0; me + mi];
        {
            let (ce, g) = c.split_at_mut(me);
            nlp.constraints(&x, ce, g);
        }
        let s: Vec<f64> = c[me..].iter().map(|&g| (-g).max(push)).collect();
        let y = match y0 {
            Some((ye, yi)) if ye.len() == me && yi.len() == mi => {
                ye.iter().chain(yi).copied().collect()
            }
            _ => vec![0.0; me + mi],
        };
        // bound multipliers: 1 (IPOPT's `bound_mult_init_val`), or on a warm start at
        // complementarity μ, the slacks' at least the inequalities' multipliers
        let mut it = Iterate {
            zl: vec![1.0; b.lower.len()],
            zu: vec![1.0; b.upper.len()],
            v: vec![1.0; mi],
            x,
            s,
            y,
        };
        if warm {
            it.bound_multipliers_at(&b, mu);
            it.v =
                it.s.iter()
                    .zip(&it.y[me..])
                    .map(|(s, y)| y.max(mu / s))
                    .collect();
        }
        let ev = evaluate(nlp, &b, &it.x, &it.s, mu).ok_or_else(|| {
            PlannerError::invalid(
                "initial point",
                "the problem functions are not finite there",
            )
        })?;
        let filter = Filter::new(ev.theta);
        let mut solver = Self {
            nlp,
            settings,
            b,
            me,
            mi,
            kkt,
            grad: vec![0.0; n],
            jac: vec![0.0; jac_pattern.len()],
            hess: vec![0.0; hess_pattern.len()],
            jac_pattern,
            it,
            ev,
            mu,
            tau: settings.tau_min.max(1.0 - mu),
            filter,
            history: Vec::new(),
            stats: SqpStats::default(),
            start,
            acceptable_count: 0,
        };
        solver.derivatives_ok()?;
        if y0.is_none() {
            solver.least_squares_multipliers();
        }
        Ok(solver)
    }

    /// ∇f and J at the iterate.
    pub(super) fn derivatives_ok(&mut self) -> Result<(), PlannerError> {
        let t = Instant::now();
        self.nlp.gradient(&self.it.x, &mut self.grad);
        self.nlp.jacobian_values(&self.it.x, &mut self.jac);
        self.stats.n_deriv_eval += 1;
        self.stats.deriv_time_s += t.elapsed().as_secs_f64();
        if self.grad.iter().chain(&self.jac).any(|v| !v.is_finite()) {
            return Err(PlannerError::invalid(
                "derivatives",
                "not finite at the iterate",
            ));
        }
        Ok(())
    }

    /// y from the least-squares fit of the dual residual, as IPOPT: the system
    /// [I Jᵀ; J −E] [w; y] = [−(∇f − zl + zu); −E v] (E: the inequality rows); dropped
    /// when larger than `Y_INIT_MAX`.
    fn least_squares_multipliers(&mut self) {
        let n = self.it.x.len();
        let m = self.me + self.mi;
        let zero = vec![0.0; self.hess.len()];
        let mut row_diag = vec![0.0; m];
        row_diag[self.me..].iter_mut().for_each(|d| *d = -1.0);
        self.kkt
            .assemble(&zero, &self.jac, &vec![1.0; n], &row_diag);
        let t = Instant::now();
        let factored = self.kkt.factor_corrected(self.mu).is_ok();
        self.stats.qp_solve_time_s += t.elapsed().as_secs_f64();
        if !factored {
            return;
        }
        let mut rhs = vec![0.0; n + m];
        for (r, g) in rhs.iter_mut().zip(&self.grad) {
            *r = -g;
        }
        for (k, &i) in self.b.lower.iter().enumerate() {
            rhs[i] += self.it.zl[k];
        }
        for (k, &i) in self.b.upper.iter().enumerate() {
            rhs[i] -= self.it.zu[k];
        }
        for (k, v) in self.it.v.iter().enumerate() {
            rhs[n + self.me + k] = -v;
        }
        if self.kkt.solve(&mut rhs, REFINE) && inf_norm(&rhs[n..]) <= Y_INIT_MAX {
            self.it.y.copy_from_slice(&rhs[n..]);
        }
    }

    /// The NLP errors at the iterate with barrier parameter `mu` (IPOPT's E_μ, eq. 5).
    pub(super) fn errors(&self, mu: f64) -> Errors {
        let it = &self.it;
        let rd = self.dual_residual(|k, _| -it.zl[k], |k, _| it.zu[k]);
        let rs = it.y[self.me..]
            .iter()
            .zip(&it.v)
            .map(|(y, v)| (y - v).abs());
        let dual = rs.fold(inf_norm(&rd), f64::max);
        let z_sum: f64 = it
            .zl
            .iter()
            .chain(&it.zu)
            .chain(&it.v)
            .map(|z| z.abs())
            .sum();
        let z_count = it.zl.len() + it.zu.len() + it.v.len();
        let y_sum: f64 = it.y.iter().map(|y| y.abs()).sum();
        let count = (z_count + it.y.len()).max(1);
        let s_d = (S_MAX.max((y_sum + z_sum) / count as f64)) / S_MAX;
        let s_c = (S_MAX.max(z_sum / z_count.max(1) as f64)) / S_MAX;
        let mut compl = 0.0_f64;
        for (w, z) in it.slack_lower(&self.b).zip(&it.zl) {
            compl = compl.max((w * z - mu).abs());
        }
        for (w, z) in it.slack_upper(&self.b).zip(&it.zu) {
            compl = compl.max((w * z - mu).abs());
        }
        for (s, v) in it.s.iter().zip(&it.v) {
            compl = compl.max((s * v - mu).abs());
        }
        Errors {
            dual: dual / s_d,
            primal: inf_norm(&self.ev.e),
            compl: compl / s_c,
        }
    }

    /// The termination tests at the iterate: a status to stop with.
    fn termination(&mut self, e0: &Errors) -> Option<SqpStatus> {
        let s = self.settings;
        if e0.max() <= s.tol {
            return Some(SqpStatus::Converged);
        }
        if e0.max() <= s.acceptable_tol {
            self.acceptable_count += 1;
            if self.acceptable_count >= s.acceptable_iter {
                return Some(SqpStatus::Acceptable);
            }
        } else {
            self.acceptable_count = 0;
        }
        if self.stats.n_iter >= s.max_iter {
            return Some(SqpStatus::MaxIterations);
        }
        if self.start.elapsed() >= s.time_limit {
            return Some(SqpStatus::MaxTime);
        }
        None
    }

    /// The monotone barrier update: μ falls while the barrier problem is solved to κε μ.
    fn update_barrier(&mut self) {
        let tol = self.settings.tol;
        let mu_min = tol / 10.0;
        while self.mu > mu_min && self.errors(self.mu).max() <= KAPPA_EPS * self.mu {
            self.mu = mu_min.max((KAPPA_MU * self.mu).min(self.mu.powf(THETA_MU)));
            self.tau = self.settings.tau_min.max(1.0 - self.mu);
            self.filter.reset();
            self.ev.phi =
                self.ev.f + self.mu * super::iterate::log_barrier(&self.it.x, &self.it.s, &self.b);
        }
    }

    /// Σx per variable and the inequality rows' −s/v.
    fn diagonals(&self) -> (Vec<f64>, Vec<f64>) {
        let it = &self.it;
        let mut sigma = vec![0.0; it.x.len()];
        it.add_at_bounds(
            &self.b,
            &mut sigma,
            |k, w| it.zl[k] / w,
            |k, w| it.zu[k] / w,
        );
        let mut rows = vec![0.0; self.me + self.mi];
        for (k, (s, v)) in self.it.s.iter().zip(&self.it.v).enumerate() {
            rows[self.me + k] = -s / v;
        }
        (sigma, rows)
    }

    /// ∇f + Jᵀy plus the bound terms `lower(k, w)` and `upper(k, w)`
    /// ([`Iterate::add_at_bounds`]), 0 at fixed variables.
    fn dual_residual(
        &self,
        lower: impl Fn(usize, f64) -> f64,
        upper: impl Fn(usize, f64) -> f64,
    ) -> Vec<f64> {
        let mut r = self.grad.clone();
        jt_mul_add(&self.jac_pattern, &self.jac, &self.it.y, &mut r);
        self.it.add_at_bounds(&self.b, &mut r, lower, upper);
        for (ri, &f) in r.iter_mut().zip(&self.b.fixed) {
            if f {
                *ri = 0.0;
            }
        }
        r
    }

    /// The barrier gradient r̃_x = ∇f + Jᵀy − μ/(x − lb) + μ/(ub − x) (0 at fixed variables).
    fn barrier_dual_residual(&self) -> Vec<f64> {
        let mu = self.mu;
        self.dual_residual(|_, w| -mu / w, |_, w| mu / w)
    }

    /// The right-hand side −[r̃_x; c; (g + s) − (s/v)(y_g − μ/s)] for the constraint values
    /// `e` (c and g + s; a second-order correction passes its own).
    fn rhs(&self, rx: &[f64], e: &[f64]) -> Vec<f64> {
        let n = rx.len();
        let mut r = Vec::with_capacity(n + e.len());
        r.extend(rx.iter().map(|v| -v));
        r.extend(e[..self.me].iter().map(|v| -v));
        let it = &self.it;
        for (k, &ek) in e[self.me..].iter().enumerate() {
            let (s, v, y) = (it.s[k], it.v[k], it.y[self.me + k]);
            r.push(-(ek - s * y / v + self.mu / v));
        }
        r
    }

    /// The full direction from the solution `sol` = (dx, dy) of the KKT system.
    fn direction(&self, sol: &[f64]) -> Direction {
        let it = &self.it;
        let n = it.x.len();
        let mut d = Direction::zeros(it);
        d.dx.copy_from_slice(&sol[..n]);
        d.dy.copy_from_slice(&sol[n..]);
        let mu = self.mu;
        for k in 0..self.mi {
            let (s, v, y) = (it.s[k], it.v[k], it.y[self.me + k]);
            d.ds[k] = mu / v - s / v * (y + d.dy[self.me + k]);
            d.dv[k] = mu / s - v - v / s * d.ds[k];
        }
        for ((k, &i), w) in self.b.lower.iter().enumerate().zip(it.slack_lower(&self.b)) {
            d.dzl[k] = mu / w - it.zl[k] - it.zl[k] / w * d.dx[i];
        }
        for ((k, &i), w) in self.b.upper.iter().enumerate().zip(it.slack_upper(&self.b)) {
            d.dzu[k] = mu / w - it.zu[k] + it.zu[k] / w * d.dx[i];
        }
        d
    }

    /// ∇φ_μᵀ(dx, ds).
    fn barrier_slope(&self, d: &Direction) -> f64 {
        let it = &self.it;
        let mut slope: f64 = self.grad.iter().zip(&d.dx).map(|(g, dx)| g * dx).sum();
        for (&i, w) in self.b.lower.iter().zip(it.slack_lower(&self.b)) {
            slope -= self.mu * d.dx[i] / w;
        }
        for (&i, w) in self.b.upper.iter().zip(it.slack_upper(&self.b)) {
            slope += self.mu * d.dx[i] / w;
        }
        for (s, ds) in it.s.iter().zip(&d.ds) {
            slope -= self.mu * ds / s;
        }
        slope
    }

    /// The Newton direction at the iterate: W, the factored KKT matrix (inertia-corrected)
    /// and the solve. None when no factorization has the right inertia.
    fn newton_direction(&mut self) -> Option<(Direction, Vec<f64>)> {
        let t = Instant::now();
        self.nlp
            .hessian_values(&self.it.x, 1.0, &self.it.y, &mut self.hess);
        self.stats.deriv_time_s += t.elapsed().as_secs_f64();
        if self.hess.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let t = Instant::now();
        let (sigma, rows) = self.diagonals();
        self.kkt.assemble(&self.hess, &self.jac, &sigma, &rows);
        self.stats.qp_setup_time_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let factored = self.kkt.factor_corrected(self.mu).is_ok();
        let rx = self.barrier_dual_residual();
        let mut sol = self.rhs(&rx, &self.ev.e);
        let solved = factored && self.kkt.solve(&mut sol, REFINE);
        self.stats.qp_solve_time_s += t.elapsed().as_secs_f64();
        solved.then(|| (self.direction(&sol), rx))
    }

    /// One iteration after the termination test: the direction, the line search (or the
    /// restoration) and the update. Err(status) stops the solve.
    fn iterate(&mut self) -> Result<IterRecord, SqpStatus> {
        let (d, rx) = self.newton_direction().ok_or(SqpStatus::NumericalError)?;
        let shift = self.kkt.delta_w;
        self.kkt.note_no_shift();
        let cur = Current {
            theta: self.ev.theta,
            phi: self.ev.phi,
            dphi: self.barrier_slope(&d),
        };
        let t = Instant::now();
        let step = self.line_search(&d, &rx, &cur);
        self.stats.line_search_time_s += t.elapsed().as_secs_f64();
        let mut rec = self.record();
        rec.shift = shift;
        match step {
            Some(step) => {
                rec.alpha = step.alpha;
                rec.soc = step.soc;
                rec.step_norm = step.alpha * step.d.primal_norm();
                if step.trial != Trial::FType {
                    self.filter.augment(&cur);
                }
                let alpha_z = self.it.max_dual_step(&step.d, self.tau);
                self.it.take(&self.b, &step.d, step.alpha, alpha_z, self.mu);
                self.ev = step.ev;
            }
            None => {
                rec.elastic = true;
                self.filter.augment(&cur);
                self.restore()?;
            }
        }
        Ok(rec)
    }

    /// The history row of the current iterate (step fields filled by the caller).
    fn record(&self) -> IterRecord {
        let e = self.errors(0.0);
        IterRecord {
            iter: self.history.len(),
            objective: self.ev.f,
            infeasibility: e.primal,
            stationarity: e.dual,
            complementarity: e.compl,
            step_norm: 0.0,
            alpha: 0.0,
            merit: self.ev.phi,
            penalty: self.mu,
            qp_iterations: 0,
            elastic: false,
            soc: false,
            shift: 0.0,
        }
    }

    /// Runs the loop to a status.
    pub fn run(&mut self) -> SqpStatus {
        loop {
            let e0 = self.errors(0.0);
            if let Some(status) = self.termination(&e0) {
                return status;
            }
            self.update_barrier();
            match self.iterate() {
                Ok(rec) => self.history.push(rec),
                Err(status) => return status,
            }
            self.stats.n_iter += 1;
            if self.derivatives_ok().is_err() {
                return SqpStatus::NumericalError;
            }
        }
    }

    /// The result at the final iterate.
    pub fn finish(mut self, status: SqpStatus) -> SqpResult {
        let rec = self.record();
        self.history.push(rec);
        let n = self.it.x.len();
        let (me, mi) = (self.me, self.mi);
        let (mut c, mut g) = (vec![0.0; me], vec![0.0; mi]);
        self.nlp.constraints(&self.it.x, &mut c, &mut g);
        let infeasibility = c
            .iter()
            .map(|v| v.abs())
            .chain(g.iter().map(|v| v.max(0.0)))
            .fold(0.0, f64::max);
        let mut y_bounds = vec![0.0; n];
        for (k, &i) in self.b.lower.iter().enumerate() {
            y_bounds[i] -= self.it.zl[k];
        }
        for (k, &i) in self.b.upper.iter().enumerate() {
            y_bounds[i] += self.it.zu[k];
        }
        let e = self.errors(0.0);
        self.stats.n_kkt_factorizations = self.kkt.factorizations;
        self.stats.kkt_factor_time_s = self.kkt.factor_time_s;
        self.stats.total_time_s = self.start.elapsed().as_secs_f64();
        SqpResult {
            status,
            objective: self.nlp.objective(&self.it.x),
            z: self.it.x,
            y_eq: self.it.y[..me].to_vec(),
            y_ineq: self.it.v,
            y_bounds,
            infeasibility,
            stationarity: e.dual,
            complementarity: e.compl,
            history: self.history,
            stats: self.stats,
        }
    }
}

/// An accepted step of the line search.
pub(super) struct Accepted {
    pub d: Direction,
    pub alpha: f64,
    pub ev: Eval,
    pub trial: Trial,
    pub soc: bool,
}

impl<P: Nlp + ?Sized> Solver<'_, P> {
    /// Backtracking from the fraction-to-the-boundary step with the filter test and, at the
    /// first trial, second-order corrections. None when α falls below α_min.
    fn line_search(&mut self, d: &Direction, rx: &[f64], cur: &Current) -> Option<Accepted> {
        let alpha_max = self.it.max_primal_step(&self.b, d, self.tau);
        let alpha_min = self.filter.alpha_min(cur);
        let mut alpha = alpha_max;
        let mut first = true;
        while alpha >= alpha_min {
            let (x, s) = self.it.primal_trial(d, alpha);
            self.stats.n_fun_eval += 1;
            let ev = evaluate(self.nlp, &self.b, &x, &s, self.mu);
            if let Some(ev) = ev {
                let trial = self.filter.test(cur, ev.theta, ev.phi, alpha);
                if trial != Trial::Rejected {
                    return Some(Accepted {
                        d: d.clone(),
                        alpha,
                        ev,
                        trial,
                        soc: false,
                    });
                }
                if first
                    && ev.theta >= cur.theta
                    && let Some(acc) = self.second_order_correction(rx, cur, alpha, &ev)
                {
                    return Some(acc);
                }
            }
            first = false;
            alpha /= 2.0;
        }
        None
    }

    /// Up to `SOC_MAX` second-order corrections of the first trial step (α = `alpha`,
    /// rejected with the evaluation `ev`): the same factorization with the constraint
    /// values α e_k + e(trial), accumulated.
    fn second_order_correction(
        &mut self,
        rx: &[f64],
        cur: &Current,
        alpha: f64,
        ev: &Eval,
    ) -> Option<Accepted> {
        let mut c_soc: Vec<f64> = self
            .ev
            .e
            .iter()
            .zip(&ev.e)
            .map(|(ek, et)| alpha * ek + et)
            .collect();
        let mut theta_prev = ev.theta;
        for _ in 0..SOC_MAX {
            let mut sol = self.rhs(rx, &c_soc);
            if !self.kkt.solve(&mut sol, REFINE) {
                return None;
            }
            let d_soc = self.direction(&sol);
            let a_soc = self.it.max_primal_step(&self.b, &d_soc, self.tau);
            let (x, s) = self.it.primal_trial(&d_soc, a_soc);
            self.stats.n_fun_eval += 1;
            let ev_soc = evaluate(self.nlp, &self.b, &x, &s, self.mu)?;
            let trial = self.filter.test(cur, ev_soc.theta, ev_soc.phi, alpha);
            if trial != Trial::Rejected {
                return Some(Accepted {
                    d: d_soc,
                    alpha: a_soc,
                    ev: ev_soc,
                    trial,
                    soc: true,
                });
            }
            if ev_soc.theta > KAPPA_SOC * theta_prev {
                return None;
            }
            theta_prev = ev_soc.theta;
            c_soc
                .iter_mut()
                .zip(&ev_soc.e)
                .for_each(|(c, e)| *c = a_soc * *c + e);
        }
        None
    }
}
