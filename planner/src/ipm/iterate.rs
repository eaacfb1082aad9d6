//! The primal-dual iterate of the interior-point method, the problem's bound structure, and
//! the evaluations at a point.
//!
//! The NLP `min f(x)  s.t.  c(x) = 0,  g(x) ≤ 0,  lb ≤ x ≤ ub` is solved as
//! `c(x) = 0,  g(x) + s = 0,  s ≥ 0` with the barrier
//! `φ_μ = f − μ Σ ln(x − lb) − μ Σ ln(ub − x) − μ Σ ln s` over the finite bounds. The
//! multipliers: y (rows: equalities then inequalities), zl and zu (finite lower and upper
//! bounds), v (slacks; v = y_g at a solution).

use crate::nlp::Nlp;

/// The bounds of the variables: which are finite, which variables are fixed.
pub(super) struct Bounds {
    pub lb: Vec<f64>,
    pub ub: Vec<f64>,
    /// Variables with a finite lower bound (and not fixed), and with a finite upper bound.
    pub lower: Vec<usize>,
    pub upper: Vec<usize>,
    /// lb = ub.
    pub fixed: Vec<bool>,
}

impl Bounds {
    /// The bounds of `nlp`; Err (the reason) when a bound is NaN, lb > ub or lb = +∞.
    pub fn of<P: Nlp + ?Sized>(nlp: &P) -> Result<Self, String> {
        let n = nlp.n();
        let (mut lb, mut ub) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
        nlp.bounds(&mut lb, &mut ub);
        let mut fixed = vec![false; n];
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        for i in 0..n {
            if lb[i].is_nan() || ub[i].is_nan() || lb[i] > ub[i] || lb[i] == f64::INFINITY {
                return Err(format!(
                    "variable {i}: bounds [{}, {}] are not an interval",
                    lb[i], ub[i]
                ));
            }
            // lb = ub exactly: a fixed variable
            if lb[i] >= ub[i] {
                fixed[i] = true;
                continue;
            }
            if lb[i].is_finite() {
                lower.push(i);
            }
            if ub[i].is_finite() {
                upper.push(i);
            }
        }
        Ok(Self {
            lb,
            ub,
            lower,
            upper,
            fixed,
        })
    }

    /// Moves `x` into the interior of the bounds (IPOPT's `bound_push` κ1 and `bound_frac`
    /// κ2): at least min(κ1 max(1, |b|), κ2 (ub − lb)) from each bound; fixed variables to
    /// their value.
    pub fn push_inside(&self, x: &mut [f64], kappa1: f64, kappa2: f64) {
        for (i, xi) in x.iter_mut().enumerate() {
            let (l, u) = (self.lb[i], self.ub[i]);
            if self.fixed[i] {
                *xi = l;
                continue;
            }
            let width = u - l;
            let pl = (kappa1 * l.abs().max(1.0)).min(kappa2 * width);
            let pu = (kappa1 * u.abs().max(1.0)).min(kappa2 * width);
            if l.is_finite() {
                *xi = xi.max(l + pl);
            }
            if u.is_finite() {
                *xi = xi.min(u - pu);
            }
        }
    }
}

/// The primal-dual iterate.
#[derive(Debug, Clone)]
pub(super) struct Iterate {
    pub x: Vec<f64>,
    /// Slacks of the inequalities, g(x) + s = 0.
    pub s: Vec<f64>,
    /// Constraint multipliers: equalities, then inequalities.
    pub y: Vec<f64>,
    /// Multipliers of the finite lower and upper bounds (in `Bounds::lower`/`upper` order).
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
    /// Multipliers of s ≥ 0.
    pub v: Vec<f64>,
}

/// A step of every part of the iterate.
#[derive(Debug, Clone)]
pub(super) struct Direction {
    pub dx: Vec<f64>,
    pub ds: Vec<f64>,
    pub dy: Vec<f64>,
    pub dzl: Vec<f64>,
    pub dzu: Vec<f64>,
    pub dv: Vec<f64>,
}

impl Direction {
    pub fn zeros(it: &Iterate) -> Self {
        Self {
            dx: vec![0.0; it.x.len()],
            ds: vec![0.0; it.s.len()],
            dy: vec![0.0; it.y.len()],
            dzl: vec![0.0; it.zl.len()],
            dzu: vec![0.0; it.zu.len()],
            dv: vec![0.0; it.v.len()],
        }
    }

    /// ‖(dx, ds)‖∞.
    pub fn primal_norm(&self) -> f64 {
        self.dx
            .iter()
            .chain(&self.ds)
            .fold(0.0_f64, |a, v| a.max(v.abs()))
    }
}

/// The largest α ∈ (0, 1] with v + α dv ≥ (1 − τ) v for every pair (the fraction to the
/// boundary; v > 0).
fn max_step(v: impl Iterator<Item = (f64, f64)>, tau: f64) -> f64 {
    v.fold(
        1.0_f64,
        |a, (x, d)| if d < 0.0 { a.min(-tau * x / d) } else { a },
    )
}

impl Iterate {
    /// Distances to the finite lower and upper bounds.
    pub fn slack_lower<'a>(&'a self, b: &'a Bounds) -> impl Iterator<Item = f64> + 'a {
        b.lower.iter().map(|&i| self.x[i] - b.lb[i])
    }
    pub fn slack_upper<'a>(&'a self, b: &'a Bounds) -> impl Iterator<Item = f64> + 'a {
        b.upper.iter().map(|&i| b.ub[i] - self.x[i])
    }

    /// Adds `lower(k, w)` to `out` at the variable of the k-th finite lower bound (w its
    /// distance from the bound) and `upper(k, w)` at the k-th finite upper bound's.
    pub fn add_at_bounds(
        &self,
        b: &Bounds,
        out: &mut [f64],
        lower: impl Fn(usize, f64) -> f64,
        upper: impl Fn(usize, f64) -> f64,
    ) {
        for ((k, &i), w) in b.lower.iter().enumerate().zip(self.slack_lower(b)) {
            out[i] += lower(k, w);
        }
        for ((k, &i), w) in b.upper.iter().enumerate().zip(self.slack_upper(b)) {
            out[i] += upper(k, w);
        }
    }

    /// The bound multipliers at complementarity μ: z = μ / w.
    pub fn bound_multipliers_at(&mut self, b: &Bounds, mu: f64) {
        self.zl = self.slack_lower(b).map(|w| mu / w).collect();
        self.zu = self.slack_upper(b).map(|w| mu / w).collect();
    }

    /// The primal fraction-to-the-boundary step of `d`.
    pub fn max_primal_step(&self, b: &Bounds, d: &Direction, tau: f64) -> f64 {
        let lower = b.lower.iter().map(|&i| (self.x[i] - b.lb[i], d.dx[i]));
        let upper = b.upper.iter().map(|&i| (b.ub[i] - self.x[i], -d.dx[i]));
        let slacks = self.s.iter().copied().zip(d.ds.iter().copied());
        max_step(lower.chain(upper).chain(slacks), tau)
    }

    /// The dual fraction-to-the-boundary step of `d` (bound and slack multipliers).
    pub fn max_dual_step(&self, d: &Direction, tau: f64) -> f64 {
        let pairs = |v: &[f64], dv: &[f64]| {
            v.iter()
                .copied()
                .zip(dv.iter().copied())
                .collect::<Vec<_>>()
        };
        let mut all = pairs(&self.zl, &d.dzl);
        all.extend(pairs(&self.zu, &d.dzu));
        all.extend(pairs(&self.v, &d.dv));
        max_step(all.into_iter(), tau)
    }

    /// The primal part moved by α along d.
    pub fn primal_trial(&self, d: &Direction, alpha: f64) -> (Vec<f64>, Vec<f64>) {
        let x = self.x.iter().zip(&d.dx).map(|(a, b)| a + alpha * b);
        let s = self.s.iter().zip(&d.ds).map(|(a, b)| a + alpha * b);
        (x.collect(), s.collect())
    }

    /// Takes the step: primal and y by α, bound and slack multipliers by α_z; then keeps
    /// each bound multiplier within [μ / (κΣ w), κΣ μ / w] of its bound's distance w
    /// (IPOPT's safeguard, κΣ = 1e10).
    pub fn take(&mut self, b: &Bounds, d: &Direction, alpha: f64, alpha_z: f64, mu: f64) {
        let add = |v: &mut [f64], dv: &[f64], a: f64| {
            v.iter_mut().zip(dv).for_each(|(x, dx)| *x += a * dx);
        };
        add(&mut self.x, &d.dx, alpha);
        add(&mut self.s, &d.ds, alpha);
        add(&mut self.y, &d.dy, alpha);
        add(&mut self.zl, &d.dzl, alpha_z);
        add(&mut self.zu, &d.dzu, alpha_z);
        add(&mut self.v, &d.dv, alpha_z);
        self.safeguard(b, mu);
    }

    /// The bound-multiplier safeguard of [`Iterate::take`].
    pub fn safeguard(&mut self, b: &Bounds, mu: f64) {
        const KAPPA_SIGMA: f64 = 1e10;
        let clamp = |z: &mut f64, w: f64| {
            *z = z.clamp(mu / (KAPPA_SIGMA * w), KAPPA_SIGMA * mu / w);
        };
        let wl: Vec<f64> = self.slack_lower(b).collect();
        let wu: Vec<f64> = self.slack_upper(b).collect();
        self.zl.iter_mut().zip(wl).for_each(|(z, w)| clamp(z, w));
        self.zu.iter_mut().zip(wu).for_each(|(z, w)| clamp(z, w));
        let s = self.s.clone();
        self.v.iter_mut().zip(s).for_each(|(z, w)| clamp(z, w));
    }
}

/// The problem functions at a primal point (x, s).
#[derive(Debug, Clone)]
pub(super) struct Eval {
    pub f: f64,
    /// c(x) then g(x) + s.
    pub e: Vec<f64>,
    /// The barrier objective φ_μ at the μ of the evaluation.
    pub phi: f64,
    /// ‖e‖₁.
    pub theta: f64,
}

/// The barrier terms −Σ ln(x − lb) − Σ ln(ub − x) − Σ ln s; +∞ outside the interior.
pub(super) fn log_barrier(x: &[f64], s: &[f64], b: &Bounds) -> f64 {
    let mut sum = 0.0;
    for &i in &b.lower {
        let w = x[i] - b.lb[i];
        if w <= 0.0 {
            return f64::INFINITY;
        }
        sum -= w.ln();
    }
    for &i in &b.upper {
        let w = b.ub[i] - x[i];
        if w <= 0.0 {
            return f64::INFINITY;
        }
        sum -= w.ln();
    }
    for &w in s {
        if w <= 0.0 {
            return f64::INFINITY;
        }
        sum -= w.ln();
    }
    sum
}

/// Evaluates f and the constraints at (x, s) with barrier parameter μ; `cons` is work of
/// length me + mi. None when a value is not finite.
pub(super) fn evaluate<P: Nlp + ?Sized>(
    nlp: &P,
    b: &Bounds,
    x: &[f64],
    s: &[f64],
    mu: f64,
) -> Option<Eval> {
    let (me, mi) = (nlp.m_eq(), nlp.m_ineq());
    let f = nlp.objective(x);
    let mut e = vec![0.0; me + mi];
    {
        let (c, g) = e.split_at_mut(me);
        nlp.constraints(x, c, g);
    }
    for (gi, si) in e[me..].iter_mut().zip(s) {
        *gi += si;
    }
    if !f.is_finite() || e.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let theta = e.iter().map(|v| v.abs()).sum();
    let phi = f + mu * log_barrier(x, s, b);
    Some(Eval { f, e, phi, theta })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds(lb: Vec<f64>, ub: Vec<f64>) -> Bounds {
        let n = lb.len();
        let fixed: Vec<bool> = (0..n).map(|i| lb[i] >= ub[i]).collect();
        Bounds {
            lower: (0..n).filter(|&i| !fixed[i] && lb[i].is_finite()).collect(),
            upper: (0..n).filter(|&i| !fixed[i] && ub[i].is_finite()).collect(),
            lb,
            ub,
            fixed,
        }
    }

    #[test]
    fn the_start_is_pushed_inside_the_bounds() {
        let b = bounds(
            vec![0.0, 0.0, f64::NEG_INFINITY, 2.0, 0.0],
            vec![10.0, 1e-3, 5.0, 2.0, f64::INFINITY],
        );
        let mut x = vec![-1.0, 0.5, 7.0, 9.0, 3.0];
        b.push_inside(&mut x, 1e-2, 1e-2);
        // κ1 max(1, |b|) from a wide interval's bound; κ2 of a narrow one's width
        assert!((x[0] - 1e-2).abs() < 1e-15, "{}", x[0]);
        assert!((x[1] - (1e-3 - 1e-5)).abs() < 1e-15, "{}", x[1]);
        assert!((x[2] - (5.0 - 5e-2)).abs() < 1e-15, "{}", x[2]);
        // fixed at its value; an interior point stays
        assert_eq!(x[3].to_bits(), 2.0_f64.to_bits());
        assert_eq!(x[4].to_bits(), 3.0_f64.to_bits());
    }

    #[test]
    fn the_fraction_to_the_boundary_keeps_a_margin() {
        let b = bounds(vec![0.0, f64::NEG_INFINITY], vec![f64::INFINITY, 1.0]);
        let it = Iterate {
            x: vec![1.0, 0.0],
            s: vec![2.0],
            y: vec![0.0],
            zl: vec![1.0],
            zu: vec![1.0],
            v: vec![1.0],
        };
        let mut d = Direction::zeros(&it);
        // x0 would reach its bound at α = 0.5, the slack at α = 0.25
        d.dx = vec![-2.0, 0.5];
        d.ds = vec![-8.0];
        let tau = 0.99;
        let a = it.max_primal_step(&b, &d, tau);
        assert!((a - tau * 0.25).abs() < 1e-15, "{a}");
        let (x, s) = it.primal_trial(&d, a);
        assert!(x[0] > 0.0 && s[0] > 0.0 && x[1] < 1.0);
        // the duals: zu would vanish at α = 0.1
        d.dzu = vec![-10.0];
        assert!((it.max_dual_step(&d, tau) - tau * 0.1).abs() < 1e-15);
        // a step away from every bound is not limited
        let d = Direction::zeros(&it);
        assert_eq!(it.max_primal_step(&b, &d, tau).to_bits(), 1.0_f64.to_bits());
    }

    #[test]
    fn the_barrier_is_infinite_outside_the_interior() {
        let b = bounds(vec![0.0], vec![2.0]);
        let inside = log_barrier(&[1.0], &[1.0], &b);
        assert!(inside.abs() < 1e-15, "{inside}");
        assert!(log_barrier(&[0.0], &[1.0], &b).is_infinite());
        assert!(log_barrier(&[1.0], &[0.0], &b).is_infinite());
        // the multiplier safeguard keeps z within [μ/(κΣ w), κΣ μ/w]
        let mut it = Iterate {
            x: vec![1.0],
            s: vec![],
            y: vec![],
            zl: vec![1e20],
            zu: vec![0.0],
            v: vec![],
        };
        it.safeguard(&b, 1e-2);
        assert!((it.zl[0] - 1e8).abs() < 1e-6 && (it.zu[0] - 1e-12).abs() < 1e-24);
    }
}
