//! Active-set shortcut: the QP solved as one equality-constrained KKT system for a guessed
//! active set, accepted only when the result satisfies the QP's KKT conditions.
//!
//! For a convex QP (P positive semidefinite) any point d with multipliers z that satisfies
//!
//! ```text
//! P d + q + Aᵀ z = 0,   A_eq d = b_eq,   A_in d ≤ b_in,   z_in ≥ 0,   z_i (b_i − a_iᵀ d) = 0
//! ```
//!
//! is a minimizer, and for P positive definite the only one. Given a guess W of the
//! inequality rows that hold with equality, the system
//!
//! ```text
//! [ P    A_Eᵀ ] [ d   ]   [ −q  ]
//! [ A_E  0    ] [ z_E ] = [ b_E ]      (E = equality rows ∪ W; z_i = 0 for i ∉ W)
//! ```
//!
//! gives a candidate that meets every condition except possibly primal feasibility of the
//! rows outside W and the sign of the multipliers in W; both are checked. A failed check
//! moves the violated rows into W and the negative-multiplier rows out of it (the
//! primal-dual active-set update of Hintermüller, Ito and Kunisch, SIAM J. Optim. 13 (2003)),
//! a few times at most; then the caller falls back to the interior-point solver.
//!
//! Between consecutive SQP iterations the active set rarely changes once the iterates settle,
//! so the guess taken from the previous QP's solution is usually right and one sparse LDLᵀ
//! factorization replaces the 15-20 of an interior-point solve.
//!
//! The KKT matrix has one fixed pattern (all rows of A): a row outside E gets its A entries
//! set to zero and −1 on its diagonal, so z_i = 0 for it, and the symbolic analysis (AMD
//! ordering, elimination tree) is done once. The factorization is regularized (ε on P's
//! diagonal, −ε on the rows of E) to make the matrix quasi-definite, and iterative
//! refinement against the unregularized system removes the regularization's error.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

use crate::sparse::CscPattern;

/// Static regularization of the KKT factorization (relative to max(1, largest |P_ii|)).
const REG: f64 = 1e-12;
/// Most iterative-refinement steps per solve.
const REFINE_STEPS: usize = 30;
/// Refinement goes on while each step shrinks the residual at least by this factor. The
/// regularized factorization can converge slowly on the unregularized system (measured:
/// factors of 0.3-0.8 per step near the minimum-time solution); stopping at 0.5 with 10 steps
/// left 9 of the 10 QPs of one minimum-time solve (paper, N = 50) short of the check's
/// accuracy and to Clarabel, and the plan took 80 SQP iterations instead of 61.
const REFINE_RATE: f64 = 0.9;

/// The fixed KKT pattern of a QP and its factorization.
pub(super) struct ActiveSetKkt {
    n: usize,
    m: usize,
    n_eq: usize,
    /// K slot of each stored P entry.
    p_slot: Vec<usize>,
    /// K slot of each stored A entry.
    a_slot: Vec<usize>,
    /// K slot of each P diagonal.
    pdiag_slot: Vec<usize>,
    /// K slot of each row's diagonal.
    rdiag_slot: Vec<usize>,
    pattern: CscPattern,
    all: Vec<usize>,
    nz: Vec<f64>,
    fact: Option<QDLDLFactorisation<f64>>,
}

/// A verified solution of the QP.
pub(super) struct Verified {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// KKT factorizations used.
    pub factorizations: u32,
}

/// Work vectors of [`ActiveSetKkt::products`].
struct Products {
    pd: Vec<f64>,
    atz: Vec<f64>,
    ad: Vec<f64>,
}

/// ∞-norm that propagates NaN (a NaN anywhere gives NaN).
fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |acc, x| {
        if x.abs() > acc || x.is_nan() {
            x.abs()
        } else {
            acc
        }
    })
}

/// Tolerances of the verification (the interior-point solver's own).
#[derive(Clone, Copy)]
pub(super) struct Tolerances {
    pub feas: f64,
    pub gap: f64,
}

impl ActiveSetKkt {
    pub(super) fn new(p: &CscPattern, a: &CscPattern, n_eq: usize) -> Self {
        let (n, m) = (p.n, a.m);
        let mut entries = Vec::with_capacity(p.nnz() + a.nnz() + n + m);
        for j in 0..n {
            for q in p.colptr[j]..p.colptr[j + 1] {
                entries.push((p.rowval[q], j));
            }
        }
        let a_start = entries.len();
        for j in 0..n {
            for q in a.colptr[j]..a.colptr[j + 1] {
                entries.push((j, n + a.rowval[q]));
            }
        }
        let d_start = entries.len();
        entries.extend((0..n + m).map(|i| (i, i)));
        let pattern = CscPattern::new(n + m, n + m, &entries);
        let slot = &pattern.slot;
        Self {
            n,
            m,
            n_eq,
            p_slot: slot[..a_start].to_vec(),
            a_slot: slot[a_start..d_start].to_vec(),
            pdiag_slot: slot[d_start..d_start + n].to_vec(),
            rdiag_slot: slot[d_start + n..].to_vec(),
            all: (0..pattern.nnz()).collect(),
            nz: vec![0.0; pattern.nnz()],
            pattern,
            fact: None,
        }
    }

    /// Factorizes the KKT matrix of the rows in `e` (equalities always in).
    fn factor(&mut self, p_nz: &[f64], a: &CscPattern, a_nz: &[f64], e: &[bool]) -> bool {
        let n = self.n;
        self.nz.iter_mut().for_each(|v| *v = 0.0);
        let mut pmax = 1.0_f64;
        for (q, &s) in self.p_slot.iter().enumerate() {
            self.nz[s] += p_nz[q];
        }
        for &s in &self.pdiag_slot {
            pmax = pmax.max(self.nz[s].abs());
        }
        let eps = REG * pmax;
        for &s in &self.pdiag_slot {
            self.nz[s] += eps;
        }
        for j in 0..n {
            for q in a.colptr[j]..a.colptr[j + 1] {
                if e[a.rowval[q]] {
                    self.nz[self.a_slot[q]] = a_nz[q];
                }
            }
        }
        for (r, &s) in self.rdiag_slot.iter().enumerate() {
            self.nz[s] = if e[r] { -eps } else { -1.0 };
        }
        if self.nz.iter().any(|v| !v.is_finite()) {
            return false;
        }
        match self.fact.as_mut() {
            Some(f) => {
                f.update_values(&self.all, &self.nz);
                f.refactor().is_ok()
            }
            None => {
                let dim = n + self.m;
                let k = CscMatrix::new(
                    dim,
                    dim,
                    self.pattern.colptr.clone(),
                    self.pattern.rowval.clone(),
                    self.nz.clone(),
                );
                let mut signs = vec![1_i8; dim];
                signs[n..].iter_mut().for_each(|s| *s = -1);
                let settings = QDLDLSettings {
                    Dsigns: Some(signs),
                    ..QDLDLSettings::default()
                };
                match QDLDLFactorisation::new(&k, Some(settings)) {
                    Ok(f) => {
                        self.fact = Some(f);
                        true
                    }
                    Err(_) => false,
                }
            }
        }
    }

    /// The products of the unregularized KKT matrix K₀ of the rows in `e` with x = (d, z):
    /// `pd` = P d, `atz` = A_Eᵀ z, `ad` = A_E d (0 on the rows outside E).
    #[allow(clippy::too_many_arguments)]
    fn products(
        &self,
        p: &CscPattern,
        p_nz: &[f64],
        a: &CscPattern,
        a_nz: &[f64],
        e: &[bool],
        x: &[f64],
        out: &mut Products,
    ) {
        let n = self.n;
        let (xd, xz) = x.split_at(n);
        out.pd.iter_mut().for_each(|v| *v = 0.0);
        out.atz.iter_mut().for_each(|v| *v = 0.0);
        out.ad.iter_mut().for_each(|v| *v = 0.0);
        // P is stored as its upper triangle
        for j in 0..n {
            for q in p.colptr[j]..p.colptr[j + 1] {
                let i = p.rowval[q];
                out.pd[i] += p_nz[q] * xd[j];
                if i != j {
                    out.pd[j] += p_nz[q] * xd[i];
                }
            }
        }
        for j in 0..n {
            for q in a.colptr[j]..a.colptr[j + 1] {
                let row = a.rowval[q];
                if e[row] {
                    out.atz[j] += a_nz[q] * xz[row];
                    out.ad[row] += a_nz[q] * xd[j];
                }
            }
        }
    }

    /// Solves the QP for the active-set guess `active` (one flag per inequality row),
    /// updating the guess at most `max_updates` times. Returns the solution only when it
    /// passes the KKT check; `active` holds the last guess tried.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve(
        &mut self,
        p: &CscPattern,
        p_nz: &[f64],
        q: &[f64],
        a: &CscPattern,
        a_nz: &[f64],
        b: &[f64],
        active: &mut [bool],
        max_updates: u32,
        tol: Tolerances,
    ) -> Result<Verified, u32> {
        let (n, m, n_eq) = (self.n, self.m, self.n_eq);
        let dim = n + m;
        let mut e = vec![true; m];
        let mut rhs = vec![0.0; dim];
        let mut x = vec![0.0; dim];
        let mut r = vec![0.0; dim];
        let mut ax = vec![0.0; m];
        let mut prod = Products {
            pd: vec![0.0; n],
            atz: vec![0.0; n],
            ad: vec![0.0; m],
        };
        let qmax = q.iter().fold(1.0_f64, |acc, v| acc.max(v.abs()));
        let bmax = b.iter().fold(1.0_f64, |acc, v| acc.max(v.abs()));
        let mut factorizations = 0;
        // the guesses of the last two passes: coming back to the one before the last is a
        // cycle (the next guess depends on the current one alone)
        let mut previous: Option<Vec<bool>> = None;
        let mut before_previous: Option<Vec<bool>> = None;
        for _ in 0..=max_updates {
            if before_previous.as_deref() == Some(&*active) {
                return Err(factorizations);
            }
            before_previous = previous.replace(active.to_vec());
            e[n_eq..].copy_from_slice(active);
            if !self.factor(p_nz, a, a_nz, &e) {
                return Err(factorizations);
            }
            factorizations += 1;
            let Some(fact) = self.fact.as_mut() else {
                return Err(factorizations);
            };
            for i in 0..n {
                rhs[i] = -q[i];
            }
            for row in 0..m {
                rhs[n + row] = if e[row] { b[row] } else { 0.0 };
            }
            x.copy_from_slice(&rhs);
            fact.solve(&mut x);
            // iterative refinement against K₀, until the residual stops halving
            let mut res_last = f64::INFINITY;
            let mut refinements = 0;
            let (mut res_dual, mut res_primal, mut dual_scale, mut primal_scale);
            loop {
                self.products(p, p_nz, a, a_nz, &e, &x, &mut prod);
                for i in 0..n {
                    r[i] = -q[i] - prod.pd[i] - prod.atz[i];
                }
                for row in 0..m {
                    r[n + row] = if e[row] {
                        b[row] - prod.ad[row]
                    } else {
                        -x[n + row]
                    };
                }
                res_dual = norm_inf(&r[..n]);
                res_primal = norm_inf(&r[n..]);
                dual_scale = qmax.max(norm_inf(&prod.pd)).max(norm_inf(&prod.atz));
                primal_scale = bmax.max(norm_inf(&prod.ad));
                let res = res_dual.max(res_primal);
                refinements += 1;
                // done at rounding level (the SQP may ask for more than the QP tolerance:
                // measured, stopping at a hundredth of the check's allowance left an SQP
                // test at tol 1e-11 `acceptable`), or when the residual stagnates
                let small = res_dual <= 1e-15 * dual_scale && res_primal <= 1e-15 * primal_scale;
                if !res.is_finite()
                    || small
                    || res > REFINE_RATE * res_last
                    || refinements > REFINE_STEPS
                {
                    break;
                }
                res_last = res;
                if let Some(fact) = self.fact.as_mut() {
                    fact.solve(&mut r);
                }
                x.iter_mut().zip(&r).for_each(|(xi, ri)| *xi += ri);
            }
            // the linear algebra must be as accurate as Clarabel's own stopping test asks of
            // its solutions: dual residual ≤ tol·max(1, ‖q‖, ‖P d‖, ‖Aᵀz‖), primal residual
            // ≤ tol·max(1, ‖b‖, ‖A d‖)
            let accurate = res_dual <= tol.feas * dual_scale
                && res_primal <= tol.feas * primal_scale
                && x.iter().all(|v| v.is_finite());
            if !accurate {
                // active inequality rows that cannot be met together with the rest (their
                // multipliers grow with every refinement step) are taken out of the guess
                let bad: Vec<usize> = (n_eq..m)
                    .filter(|&row| {
                        active[row - n_eq]
                            && (r[n + row].is_nan() || r[n + row].abs() > tol.feas * primal_scale)
                    })
                    .collect();
                if !bad.is_empty() {
                    for row in bad {
                        active[row - n_eq] = false;
                    }
                    continue;
                }
                return Err(factorizations);
            }
            let (d, z) = x.split_at(n);
            ax.iter_mut().for_each(|v| *v = 0.0);
            a.mul_add(a_nz, d, &mut ax);
            // negative multipliers: setting them to zero must keep the dual residual within
            // the tolerance (at a degenerate vertex they are zero up to rounding)
            let negative = |row: usize| row >= n_eq && active[row - n_eq] && z[row] < 0.0;
            let mut rd = r[..n].to_vec();
            for j in 0..n {
                for q in a.colptr[j]..a.colptr[j + 1] {
                    let row = a.rowval[q];
                    if negative(row) {
                        rd[j] += a_nz[q] * z[row];
                    }
                }
            }
            let signs_ok = norm_inf(&rd) <= tol.feas * dual_scale;
            let zmax = z.iter().fold(1.0_f64, |acc, v| acc.max(v.abs()));
            let any_large = (n_eq..m).any(|row| negative(row) && z[row] < -tol.gap * zmax);
            let mut ok = signs_ok;
            let mut update = vec![false; m - n_eq];
            for row in n_eq..m {
                let k = row - n_eq;
                if negative(row) {
                    if !signs_ok && (!any_large || z[row] < -tol.gap * zmax) {
                        update[k] = true;
                    }
                } else if !active[k] && ax[row] - b[row] > tol.feas * primal_scale {
                    update[k] = true;
                    ok = false;
                }
            }
            if ok {
                let mut zz = z.to_vec();
                for (k, v) in zz[n_eq..].iter_mut().enumerate() {
                    *v = if active[k] { v.max(0.0) } else { 0.0 };
                }
                return Ok(Verified {
                    x: d.to_vec(),
                    z: zz,
                    factorizations,
                });
            }
            for (k, u) in update.iter().enumerate() {
                if *u {
                    active[k] = !active[k];
                }
            }
        }
        Err(factorizations)
    }
}
