//! The interior-point method's linear system: the reduced primal-dual KKT matrix
//!
//! ```text
//! ⎡ W + Σx + δw I    J_cᵀ      J_gᵀ          ⎤ ⎡ dx   ⎤
//! ⎢ J_c              −δc I     0             ⎥ ⎢ dy_c ⎥ = −r
//! ⎣ J_g              0         −Σs⁻¹ − δc I  ⎦ ⎣ dy_g ⎦
//! ```
//!
//! (W the Hessian of the Lagrangian, Σx the bound terms zl/(x − lb) + zu/(ub − x), Σs = v/s
//! of the inequality slacks), its assembly in place on a fixed pattern, the factorization
//! with IPOPT's inertia correction (Wächter and Biegler 2006, §3.1: the smallest δw from 0,
//! δ̄w₀ or a third of the last δw, ×8 or ×100 until the inertia is (n, m, 0); δc when the
//! matrix is singular) and the solve with iterative refinement against the assembled
//! matrix.

use crate::linalg::{CscPattern, Inertia, Ordering, SupernodalLdlt};

/// The fixed structure of the KKT matrix and its values.
pub(super) struct KktSystem {
    /// Variables and constraint rows (equalities then inequalities).
    pub n: usize,
    pub m: usize,
    pattern: CscPattern,
    /// Stored slot of each Hessian entry, of each Jacobian entry, of each diagonal.
    hess_slot: Vec<usize>,
    jac_slot: Vec<usize>,
    diag_slot: Vec<usize>,
    /// The assembled values (the matrix last factored).
    pub nz: Vec<f64>,
    /// The diagonal added to the matrix without δ (Σx for variables, −Σs⁻¹ for inequality
    /// rows), kept so that a new δ reassembles only the diagonal.
    base_diag: Vec<f64>,
    /// Variables held fixed (lb = ub): their rows and columns are the identity.
    fixed: Vec<bool>,
    factor: SupernodalLdlt,
    /// The shifts of the last factorization.
    pub delta_w: f64,
    pub delta_c: f64,
    /// The last accepted δw of an earlier iteration (0 when none was needed).
    delta_w_last: f64,
    /// Factorizations done and their time, s (for the statistics).
    pub factorizations: u64,
    pub factor_time_s: f64,
    work: Vec<f64>,
    residual: Vec<f64>,
    rhs: Vec<f64>,
}

/// IPOPT's inertia-correction constants (Wächter and Biegler 2006, Algorithm IC).
const DELTA_W_INIT: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const DELTA_C_BAR: f64 = 1e-8;
const KAPPA_C: f64 = 0.25;
/// The static regularization of the factored matrix (+ on the variables, − on the rows):
/// with 1×1 pivots in a fixed order a zero diagonal entry met first would be a zero pivot
/// of a nonsingular matrix; the solves are refined against the matrix without it.
const STATIC_REG: f64 = 1e-8;
/// Pivots at most this fraction of the largest diagonal entry (at least 1) count as zero.
const PIVOT_TOL: f64 = 0.0;

/// Why a factorization of the KKT matrix was not obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum KktFailure {
    /// No δw up to its limit gave the right inertia.
    NoInertia,
    /// A non-finite value reached the factorization.
    NonFinite,
}

impl KktSystem {
    /// The pattern of the KKT matrix of `n` variables and `m` constraint rows with the given Hessian (upper triangle) and Jacobian patterns; `order`
    /// the elimination order (None: AMD). None when the symbolic analysis fails.
    pub fn new(
        n: usize,
        m: usize,
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        fixed: Vec<bool>,
        order: Option<Vec<usize>>,
    ) -> Option<Self> {
        let dim = n + m;
        let mut entries = Vec::with_capacity(hess.len() + jac.len() + dim);
        entries.extend(hess.iter().map(|&(i, j)| (i.min(j), i.max(j))));
        entries.extend(jac.iter().map(|&(r, j)| (j, n + r)));
        entries.extend((0..dim).map(|i| (i, i)));
        let pattern = CscPattern::new(dim, dim, &entries);
        let (h, rest) = pattern.slot.split_at(hess.len());
        let (j, d) = rest.split_at(jac.len());
        let (hess_slot, jac_slot, diag_slot) = (h.to_vec(), j.to_vec(), d.to_vec());
        let ordering = order.map_or(Ordering::Amd, Ordering::Given);
        let mut factor = SupernodalLdlt::new(&pattern, ordering)?;
        factor.set_pivot_tol(PIVOT_TOL);
        Some(Self {
            n,
            m,
            nz: vec![0.0; pattern.nnz()],
            pattern,
            hess_slot,
            jac_slot,
            diag_slot,
            base_diag: vec![0.0; dim],
            fixed,
            factor,
            delta_w: 0.0,
            delta_c: 0.0,
            delta_w_last: 0.0,
            factorizations: 0,
            factor_time_s: 0.0,
            work: vec![0.0; dim],
            residual: vec![0.0; dim],
            rhs: vec![0.0; dim],
        })
    }

    /// Assembles the matrix without shifts: `hess` and `jac` values in their patterns'
    /// order, `sigma_x` per variable and `row_diag` (0 for equalities, −s/v for
    /// inequalities) per constraint row.
    pub fn assemble(&mut self, hess: &[f64], jac: &[f64], sigma_x: &[f64], row_diag: &[f64]) {
        self.nz.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.hess_slot.iter().zip(hess) {
            self.nz[s] += v;
        }
        for (&s, &v) in self.jac_slot.iter().zip(jac) {
            self.nz[s] += v;
        }
        self.base_diag[..self.n].copy_from_slice(sigma_x);
        self.base_diag[self.n..].copy_from_slice(row_diag);
        // a fixed variable's row and column: the identity (dx = 0 for it)
        if self.fixed.iter().any(|&f| f) {
            let p = &self.pattern;
            for j in 0..p.n {
                for q in p.colptr[j]..p.colptr[j + 1] {
                    let i = p.rowval[q];
                    if (i < self.n && self.fixed[i]) || (j < self.n && self.fixed[j]) {
                        self.nz[q] = 0.0;
                    }
                }
            }
            for i in 0..self.n {
                if self.fixed[i] {
                    self.base_diag[i] = 0.0;
                }
            }
        }
    }

    /// Writes the diagonal with the shifts δw, δc and factors; the inertia.
    fn factor_with(&mut self, dw: f64, dc: f64) -> Option<Inertia> {
        // the diagonal's stored values hold the Hessian's diagonal entries too: add the
        // difference to the last shifted diagonal
        for i in 0..self.n + self.m {
            let s = self.diag_slot[i];
            let old = self.shifted_diag(i, self.delta_w, self.delta_c);
            self.nz[s] += self.shifted_diag(i, dw, dc) - old;
        }
        self.delta_w = dw;
        self.delta_c = dc;
        self.factorizations += 1;
        let t = std::time::Instant::now();
        let inertia = self.factor.factor(&self.nz);
        self.factor_time_s += t.elapsed().as_secs_f64();
        inertia
    }

    /// The diagonal term added at position `i` with shifts (dw, dc).
    fn shifted_diag(&self, i: usize, dw: f64, dc: f64) -> f64 {
        if i < self.n {
            if self.fixed[i] {
                1.0
            } else {
                self.base_diag[i] + dw + STATIC_REG
            }
        } else {
            self.base_diag[i] - dc - STATIC_REG
        }
    }

    /// Factors the assembled matrix with the smallest δw (and δc when singular) that gives
    /// the inertia (n, m, 0); `mu` sets δc. Call after [`KktSystem::assemble`].
    pub fn factor_corrected(&mut self, mu: f64) -> Result<(), KktFailure> {
        // assemble left the shifted diagonal out: start from shifts (0, 0)
        self.delta_w = 0.0;
        self.delta_c = 0.0;
        for i in 0..self.n + self.m {
            let s = self.diag_slot[i];
            self.nz[s] += self.shifted_diag(i, 0.0, 0.0);
        }
        let (n, m) = (self.n, self.m);
        let right = |i: &Inertia| i.positive == n && i.negative == m && i.zero == 0;
        let mut inertia = self.factor_with(0.0, 0.0).ok_or(KktFailure::NonFinite)?;
        if right(&inertia) {
            return Ok(());
        }
        let mut dc = 0.0;
        if inertia.zero > 0 {
            // singular: first the constraint regularization alone (IPOPT tries δc before
            // δw when the matrix is singular)
            dc = DELTA_C_BAR * mu.powf(KAPPA_C);
            inertia = self.factor_with(0.0, dc).ok_or(KktFailure::NonFinite)?;
            if right(&inertia) {
                return Ok(());
            }
        }
        let mut dw = if self.delta_w_last == 0.0 {
            DELTA_W_INIT
        } else {
            (self.delta_w_last / 3.0).max(DELTA_W_MIN)
        };
        loop {
            inertia = self.factor_with(dw, dc).ok_or(KktFailure::NonFinite)?;
            if right(&inertia) {
                self.delta_w_last = dw;
                return Ok(());
            }
            if inertia.zero > 0 && dc == 0.0 {
                dc = DELTA_C_BAR * mu.powf(KAPPA_C);
            }
            dw *= if self.delta_w_last == 0.0 { 100.0 } else { 8.0 };
            if dw > DELTA_W_MAX {
                return Err(KktFailure::NoInertia);
            }
        }
    }

    /// After an iteration that needed no δw: the next search starts from δ̄w₀ again.
    pub fn note_no_shift(&mut self) {
        if self.delta_w == 0.0 {
            self.delta_w_last = 0.0;
        }
    }

    /// y += K x with the factored (shifted) matrix.
    fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        let p = &self.pattern;
        for j in 0..p.n {
            for q in p.colptr[j]..p.colptr[j + 1] {
                let (i, v) = (p.rowval[q], self.nz[q]);
                y[i] += v * x[j];
                if i != j {
                    y[j] += v * x[i];
                }
            }
        }
        // without the static regularization
        for i in 0..self.n + self.m {
            let sign = if i < self.n { -1.0 } else { 1.0 };
            if i >= self.n || !self.fixed[i] {
                y[i] += sign * STATIC_REG * x[i];
            }
        }
    }

    /// Solves K x = b in place (b holds x on return) with up to `refine` steps of iterative
    /// refinement; false when the factorization cannot solve or the result is not finite.
    pub fn solve(&mut self, b: &mut [f64], refine: usize) -> bool {
        self.rhs.copy_from_slice(b);
        if !self.factor.solve(b) {
            return false;
        }
        let scale = self.rhs.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        for _ in 0..refine {
            // residual = rhs − K x
            let mut residual = std::mem::take(&mut self.residual);
            residual.copy_from_slice(&self.rhs);
            self.work
                .iter_mut()
                .zip(b.iter())
                .for_each(|(w, &x)| *w = -x);
            self.mul_add(&self.work, &mut residual);
            let worst = residual.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let solved = worst > 1e-12 * scale && self.factor.solve(&mut residual);
            if solved {
                b.iter_mut().zip(&residual).for_each(|(x, r)| *x += r);
            }
            self.residual = residual;
            if !solved {
                break;
            }
        }
        b.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min ½ xᵀ H x s.t. x0 + x1 = 0 with H = diag(h0, h1): the KKT matrix
    /// [H, a; aᵀ, 0] has inertia (2, 1, 0) exactly when the reduced Hessian h0 + h1 > 0.
    fn system() -> KktSystem {
        let hess = [(0, 0), (1, 1)];
        let jac = [(0, 0), (0, 1)];
        KktSystem::new(2, 1, &hess, &jac, vec![false; 2], None).expect("symbolic")
    }

    #[test]
    fn no_shift_when_the_reduced_hessian_is_positive() {
        let mut k = system();
        // indefinite H, positive on the null space of the constraint
        k.assemble(&[3.0, -1.0], &[1.0, 1.0], &[0.0, 0.0], &[0.0]);
        k.factor_corrected(1e-2).expect("factor");
        assert_eq!(k.delta_w.to_bits(), 0.0_f64.to_bits());
        // the solve of H x + a y = (1, 0), x0 + x1 = 0: x = (½, −½), y = −½
        let mut b = vec![1.0, 0.0, 0.0];
        assert!(k.solve(&mut b, 3));
        let (x0, x1, y) = (b[0], b[1], b[2]);
        assert!((x0 + x1).abs() < 1e-12);
        assert!((3.0 * x0 + y - 1.0).abs() < 1e-9 && (-x1 + y).abs() < 1e-9);
    }

    #[test]
    fn the_shift_makes_the_reduced_hessian_positive() {
        let mut k = system();
        // h0 + h1 = −1: the smallest accepted δw makes h0 + h1 + 2δw > 0
        k.assemble(&[1.0, -2.0], &[1.0, 1.0], &[0.0, 0.0], &[0.0]);
        k.factor_corrected(1e-2).expect("factor");
        assert!(k.delta_w > 0.5, "{}", k.delta_w);
        // again, from a third of the last shift (IPOPT's rule): accepted again above ½
        k.assemble(&[1.0, -2.0], &[1.0, 1.0], &[0.0, 0.0], &[0.0]);
        k.factor_corrected(1e-2).expect("factor");
        assert!(k.delta_w > 0.5, "{}", k.delta_w);
    }

    #[test]
    fn fixed_variables_do_not_move() {
        let hess = [(0, 0), (0, 1), (1, 1)];
        let jac = [(0, 0), (0, 1)];
        let mut k = KktSystem::new(2, 1, &hess, &jac, vec![true, false], None).expect("symbolic");
        k.assemble(&[2.0, 0.5, 1.0], &[1.0, 1.0], &[0.0, 0.0], &[0.0]);
        k.factor_corrected(1e-2).expect("factor");
        let mut b = vec![0.0, 1.0, 2.0];
        assert!(k.solve(&mut b, 3));
        assert!(b[0].abs() < 1e-12, "the fixed variable moved {}", b[0]);
        // x1 = 2 from the constraint row
        assert!((b[1] - 2.0).abs() < 1e-9, "{}", b[1]);
    }
}
