//! Supernodal sparse LDLᵀ factorization of a symmetric indefinite matrix with a fixed
//! pattern, refactorized for new values, that reports the inertia: the KKT matrix of an
//! interior-point method, `[H + δI, Jᵀ; J, −εI]`, whose inertia says whether the step is a
//! descent direction (n_H positive, m negative, none zero) or H needs a larger δ.
//!
//! A = P L D Lᵀ Pᵀ with L unit lower triangular and D diagonal: 1×1 pivots in a fixed
//! order, no pivoting. By Sylvester's law of inertia the signs of D are the signs of A's
//! eigenvalues. Without pivoting the factorization exists for every order when A is
//! quasi-definite (H + δI positive definite, ε > 0); otherwise the order matters, and a
//! KKT matrix with ε = 0 must eliminate each constraint row after the variables it couples
//! (the structure-aware order a caller passes as [`Ordering::Given`]), where AMD may pick
//! a row first and meet a zero pivot.
//!
//! Why hand-written: none of the kept crates gives a supernodal LDLᵀ with the inertia on a
//! fixed pattern refactorized many times. QDLDL (in Clarabel) is up-looking and scatters
//! every multiply-add through an index; faer's supernodal LDLᵀ (Clarabel's `faer` feature)
//! takes about five minutes to build and is not a default dependency.
//!
//! The algorithm, with the symbolic analysis of [`SupernodalCholesky`] (shared: QDLDL's
//! logical factorization for the AMD order or the given one and for L's pattern,
//! supernodes as dense column-major panels, the update lists and the place of each input
//! entry), is left-looking by panel. The supernodes are relaxed (CHOLMOD's rule: a column
//! joins its parent's panel when the panel stays narrow or stores few zeros): a KKT
//! matrix's fundamental supernodes are mostly single columns whose patterns grow by a few
//! rows each (each variable of a node adds its own constraint rows), so the panels of one
//! node's variables store some zeros and save the scattered single-column updates.
//!
//! ```text
//! for each supernode s (columns f..l, rows R_s, the first l − f of them f..l):
//!     panel_s ← A(R_s, f..l)
//!     for each earlier supernode d with rows in f..l (positions p1.. of R_d, p2 the first
//!     past l):
//!         W ← L_d[p1..p2, :] D_d                            (a copy, scaled by D)
//!         panel_s(R_d[p1..], R_d[p1..p2] − f) −= L_d[p1.., :] · Wᵀ
//!     dense LDLᵀ of panel_s: D on its diagonal, L below it, each pivot checked (zero:
//!     stop; its sign: the inertia)
//! ```
//!
//! The products run over contiguous columns of the panels, four source columns at a time,
//! straight into the target panel when the source's rows are consecutive rows of the
//! target (the common case in the dense blocks of a KKT matrix), else through one column of
//! work and a scatter. The panel's own LDLᵀ is left-looking by column with the same
//! kernel. The solves run in place on the right-hand side, in the original numbering (the
//! panels' rows are kept permuted back); neither the factorization nor the solves
//! allocate.
//!
//! A pivot counts as zero when |d| ≤ `pivot_tol` · max(1, max_i |A_ii|), with `pivot_tol`
//! [`SupernodalLdlt::DEFAULT_PIVOT_TOL`] = 10⁻¹⁴ unless set: about 50 units of rounding of
//! the matrix's scale, so a pivot that is zero in exact arithmetic (a dependent constraint
//! row with ε = 0, a singular H block) is caught while a genuinely small one (ε = 10⁻⁸ of
//! an O(1) matrix) is not.
//!
//! [`QdldlLdlt`] is the same interface over Clarabel's QDLDL (no regularization): the
//! tests' reference, and a fallback a caller can select.
//!
//! [`SupernodalCholesky`]: super::SupernodalCholesky

use clarabel::qdldl::QDLDLFactorisation;

use super::sparse::CscPattern;
use super::symbolic::{Symbolic, logical_factorisation};

/// Inertia of a factored symmetric matrix: pivots > 0, < 0 and (numerically) 0.
///
/// After a complete factorization `positive + negative = n` and `zero = 0`. A factorization
/// stopped at a zero pivot counts the pivots before it by sign and puts the rest in `zero`
/// (the zero pivot and the columns not reached), so the three always sum to n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Inertia {
    /// Positive pivots.
    pub positive: usize,
    /// Negative pivots.
    pub negative: usize,
    /// Zero pivots (and, after a stop, the columns not reached).
    pub zero: usize,
}

/// The elimination order of a factorization.
#[derive(Debug, Clone, PartialEq)]
pub enum Ordering {
    /// Approximate minimum degree (QDLDL's AMD).
    Amd,
    /// A given permutation, `perm[new] = old` (e.g. a structure-aware order from the
    /// caller).
    Given(Vec<usize>),
}

/// Relaxed supernodes (see `Symbolic::new`).
const RELAX: bool = true;

/// Why a factorization stopped.
enum Stop {
    /// A pivot within the tolerance of zero.
    Zero,
    /// A non-finite pivot.
    NonFinite,
}

/// Checks a pattern and an ordering: the pattern square, stored as its upper triangle with
/// every diagonal entry (each column's rows ascending, the last one the diagonal), a given
/// order a permutation of 0..n. Returns the order for QDLDL (None for AMD) and the stored
/// place of each diagonal entry.
fn check(pattern: &CscPattern, ordering: Ordering) -> Option<(Option<Vec<usize>>, Vec<usize>)> {
    let n = pattern.n;
    if pattern.m != n || pattern.colptr.len() != n + 1 || pattern.colptr[n] != pattern.nnz() {
        return None;
    }
    let mut diag = Vec::with_capacity(n);
    for j in 0..n {
        let (a, b) = (pattern.colptr[j], pattern.colptr[j + 1]);
        let col = pattern.rowval.get(a..b)?;
        if col.last() != Some(&j) || col.windows(2).any(|w| w[0] >= w[1]) {
            return None;
        }
        diag.push(b - 1);
    }
    let perm = match ordering {
        Ordering::Amd => None,
        Ordering::Given(perm) => {
            let mut seen = vec![false; n];
            if perm.len() != n {
                return None;
            }
            for &old in &perm {
                if old >= n || seen[old] {
                    return None;
                }
                seen[old] = true;
            }
            Some(perm)
        }
    };
    Some((perm, diag))
}

/// The zero threshold for the values `nz` (finite): `pivot_tol` times the largest |diagonal
/// entry|, at least 1.
fn threshold(nz: &[f64], diag: &[usize], pivot_tol: f64) -> f64 {
    pivot_tol * diag.iter().fold(1.0_f64, |m, &q| m.max(nz[q].abs()))
}

/// The supernodal LDLᵀ factorization (see the module documentation).
#[derive(Debug, Clone)]
pub struct SupernodalLdlt {
    /// The ordering, the supernodes and their panels, the updates, the slot map.
    sym: Symbolic,
    /// The supernodes' rows in the original numbering (`perm[rows]`, by `sym.rows_ptr`),
    /// for the solves.
    rows_old: Vec<usize>,
    /// The stored place of each diagonal entry of the input.
    diag: Vec<usize>,
    /// The panels (column-major, by `sym.panel_ptr`): D on the diagonal, L below.
    values: Vec<f64>,
    /// Work: position of each row in the current supernode's rows.
    position: Vec<usize>,
    /// Work: two columns of an update's product.
    column: Vec<f64>,
    /// Work: an update's source rows in the target's columns, scaled by D (by target
    /// column: `scaled[j wd + k] = L_d(p1 + j, k) d_k`).
    scaled: Vec<f64>,
    /// The relative zero-pivot tolerance.
    pivot_tol: f64,
    /// True after a factorization of the current values with no zero pivot.
    factored: bool,
}

impl SupernodalLdlt {
    /// The default relative zero-pivot tolerance (see the module documentation).
    pub const DEFAULT_PIVOT_TOL: f64 = 1e-14;

    /// Symbolic analysis of a square upper-triangle pattern (every diagonal present). None
    /// when the pattern or permutation is invalid.
    pub fn new(pattern: &CscPattern, ordering: Ordering) -> Option<Self> {
        let (perm, diag) = check(pattern, ordering)?;
        let sym = Symbolic::new(pattern, perm, RELAX)?;
        Some(Self {
            rows_old: sym.rows.iter().map(|&r| sym.perm[r]).collect(),
            diag,
            values: vec![0.0; sym.panel_ptr[sym.nodes()]],
            position: vec![0; pattern.n],
            column: vec![0.0; 2 * sym.height_max],
            scaled: vec![0.0; sym.scaled_len],
            pivot_tol: Self::DEFAULT_PIVOT_TOL,
            factored: false,
            sym,
        })
    }

    /// Sets the relative zero-pivot tolerance (default [`Self::DEFAULT_PIVOT_TOL`]); a
    /// negative or NaN one is 0 (an exact zero pivot still stops the factorization).
    pub fn set_pivot_tol(&mut self, pivot_tol: f64) {
        self.pivot_tol = pivot_tol.max(0.0);
    }

    /// Numeric factorization A = P L D Lᵀ Pᵀ (L unit lower, D diagonal: 1×1 pivots, no
    /// pivoting) of the values `nz` in the pattern's order.
    ///
    /// Returns the inertia (Sylvester: the signs of D). A pivot with |d| ≤ pivot_tol ·
    /// max(1, max_i |A_ii|) counts as zero: the factorization stops there (returns the
    /// inertia with `zero` ≥ 1, see [`Inertia`], and no solve is possible afterwards).
    /// None for a wrong length or a non-finite value or pivot.
    pub fn factor(&mut self, nz: &[f64]) -> Option<Inertia> {
        self.factored = false;
        if nz.len() != self.sym.slot.len() || nz.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let tol = threshold(nz, &self.diag, self.pivot_tol);
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.sym.slot.iter().zip(nz) {
            self.values[s] += v;
        }
        let n = self.position.len();
        let mut inertia = Inertia::default();
        for s in 0..self.sym.nodes() {
            let (f, width) = (self.sym.first[s], self.sym.width(s));
            let rs = self.sym.rows_of(s);
            let height = rs.len();
            for (p, &r) in rs.iter().enumerate() {
                self.position[r] = p;
            }
            let (done, rest) = self.values.split_at_mut(self.sym.panel_ptr[s]);
            let mut target = Target {
                panel: &mut rest[..height * width],
                height,
                f,
                width,
                position: &self.position,
            };
            let ups = &self.sym.updates[self.sym.update_ptr[s]..self.sym.update_ptr[s + 1]];
            for &(d, p1) in ups {
                let source = Source {
                    ld: &done[self.sym.panel_ptr[d]..self.sym.panel_ptr[d + 1]],
                    rd: self.sym.rows_of(d),
                    wd: self.sym.width(d),
                    p1,
                };
                subtract_update(&mut target, &source, &mut self.column, &mut self.scaled);
            }
            match factor_panel(
                target.panel,
                height,
                width,
                tol,
                &mut self.column,
                &mut inertia,
            ) {
                Ok(()) => {}
                Err(Stop::Zero) => {
                    inertia.zero = n - inertia.positive - inertia.negative;
                    return Some(inertia);
                }
                Err(Stop::NonFinite) => return None,
            }
        }
        self.factored = true;
        Some(inertia)
    }

    /// Solves A x = b in place with the last factorization that had no zero pivot; false
    /// (b untouched) otherwise, or when b has the wrong length.
    pub fn solve(&self, b: &mut [f64]) -> bool {
        if !self.factored || b.len() != self.position.len() {
            return false;
        }
        let nodes = self.sym.nodes();
        // L y = Pᵀ b: y of column f + k lives in b[perm[f + k]] = b[rows_old[k]]
        for s in 0..nodes {
            let (width, ro, panel) = self.node(s);
            let height = ro.len();
            for k in 0..width {
                let yk = b[ro[k]];
                if yk != 0.0 {
                    let col = &panel[k * height + k + 1..(k + 1) * height];
                    for (&r, &l) in ro[k + 1..].iter().zip(col) {
                        b[r] -= l * yk;
                    }
                }
            }
        }
        // D Lᵀ Pᵀ x = y, backwards
        for s in (0..nodes).rev() {
            let (width, ro, panel) = self.node(s);
            let height = ro.len();
            for k in (0..width).rev() {
                let col = &panel[k * height..(k + 1) * height];
                let dot: f64 = ro[k + 1..]
                    .iter()
                    .zip(&col[k + 1..])
                    .map(|(&r, &l)| l * b[r])
                    .sum();
                b[ro[k]] = b[ro[k]] / col[k] - dot;
            }
        }
        true
    }

    /// Supernode `s`: its width, its rows in the original numbering and its panel.
    fn node(&self, s: usize) -> (usize, &[usize], &[f64]) {
        let ro = &self.rows_old[self.sym.rows_ptr[s]..self.sym.rows_ptr[s + 1]];
        let panel = &self.values[self.sym.panel_ptr[s]..self.sym.panel_ptr[s + 1]];
        (self.sym.width(s), ro, panel)
    }

    /// Entries of L strictly below the diagonal that the panels store: QDLDL's L and the
    /// zeros of the relaxed panels.
    pub fn factor_nnz(&self) -> usize {
        self.sym.factor_nnz()
    }

    /// Supernodes.
    pub fn supernodes(&self) -> usize {
        self.sym.nodes()
    }
}

/// An update's source: supernode d's panel, rows and width, and the position in its rows
/// of its first row in the target.
struct Source<'a> {
    ld: &'a [f64],
    rd: &'a [usize],
    wd: usize,
    p1: usize,
}

/// An update's target: supernode s's panel and height, its first column and width, and
/// the position of each row in its rows.
struct Target<'a> {
    panel: &'a mut [f64],
    height: usize,
    f: usize,
    width: usize,
    position: &'a [usize],
}

/// Subtracts L_d D_d L_dᵀ restricted to the target's rows and columns from its panel.
fn subtract_update(t: &mut Target<'_>, src: &Source<'_>, column: &mut [f64], scaled: &mut [f64]) {
    let Source { ld, rd, wd, p1 } = *src;
    let hd = rd.len();
    let below = &rd[p1..];
    let rw = below.len();
    let cw = below.partition_point(|&r| r < t.f + t.width);
    // W(j, k) = L_d(p1 + j, k) d_k for the rows in the target's columns, by j
    let scaled = &mut scaled[..cw * wd];
    for k in 0..wd {
        let dk = ld[k * hd + k];
        for (j, &x) in ld[k * hd + p1..k * hd + p1 + cw].iter().enumerate() {
            scaled[j * wd + k] = x * dk;
        }
    }
    // rows p1.. of d consecutive in the target: the products go straight into its panel;
    // target columns two at a time (j's rows from p1 + j, j + 1's from one further)
    let p_first = t.position[below[0]];
    let contiguous = t.position[below[rw - 1]] - p_first == rw - 1;
    let (work0, work1) = column.split_at_mut(column.len() / 2);
    let mut j = 0;
    while j < cw {
        let pair = j + 1 < cw;
        let c0 = (below[j] - t.f) * t.height;
        let a0 = &scaled[j * wd..(j + 1) * wd];
        let len = rw - j;
        if contiguous {
            let s0 = c0 + p_first + j;
            if pair {
                let s1 = (below[j + 1] - t.f) * t.height + p_first + j + 1;
                let (lo, hi) = t.panel.split_at_mut(s1);
                let a1 = &scaled[(j + 1) * wd..(j + 2) * wd];
                let (out0, out1) = (&mut lo[s0..s0 + len], &mut hi[..len - 1]);
                subtract_columns2(out0, out1, ld, hd, p1 + j, a0, a1);
            } else {
                subtract_columns(&mut t.panel[s0..s0 + len], ld, hd, p1 + j, a0);
            }
        } else {
            let out0 = &mut work0[..len];
            out0.iter_mut().for_each(|v| *v = 0.0);
            if pair {
                let out1 = &mut work1[..len - 1];
                out1.iter_mut().for_each(|v| *v = 0.0);
                let a1 = &scaled[(j + 1) * wd..(j + 2) * wd];
                subtract_columns2(out0, out1, ld, hd, p1 + j, a0, a1);
                let c1 = (below[j + 1] - t.f) * t.height;
                for (&r, &v) in below[j + 1..].iter().zip(out1.iter()) {
                    t.panel[c1 + t.position[r]] += v;
                }
            } else {
                subtract_columns(out0, ld, hd, p1 + j, a0);
            }
            for (&r, &v) in below[j..].iter().zip(out0.iter()) {
                t.panel[c0 + t.position[r]] += v;
            }
        }
        j += if pair { 2 } else { 1 };
    }
}

/// The products of two target columns at once: out0 −= Σ_k L_d(row.., k) a0_k and
/// out1 −= Σ_k L_d(row + 1.., k) a1_k (out0 one longer), four source columns at a time, so
/// each load of L_d serves both.
fn subtract_columns2(
    out0: &mut [f64],
    out1: &mut [f64],
    ld: &[f64],
    hd: usize,
    row: usize,
    a0: &[f64],
    a1: &[f64],
) {
    let (first, out0) = out0.split_at_mut(1);
    let col = |k: usize| &ld[k * hd + row + 1..(k + 1) * hd];
    first[0] -= a0
        .iter()
        .enumerate()
        .map(|(k, &a)| ld[k * hd + row] * a)
        .sum::<f64>();
    let mut k = 0;
    while k + 4 <= a0.len() {
        let (c0, c1, c2, c3) = (col(k), col(k + 1), col(k + 2), col(k + 3));
        let (p0, p1, p2, p3) = (a0[k], a0[k + 1], a0[k + 2], a0[k + 3]);
        let (q0, q1, q2, q3) = (a1[k], a1[k + 1], a1[k + 2], a1[k + 3]);
        let outs = out0.iter_mut().zip(out1.iter_mut());
        for (((((o0, o1), &x0), &x1), &x2), &x3) in outs.zip(c0).zip(c1).zip(c2).zip(c3) {
            *o0 -= x0 * p0 + x1 * p1 + x2 * p2 + x3 * p3;
            *o1 -= x0 * q0 + x1 * q1 + x2 * q2 + x3 * q3;
        }
        k += 4;
    }
    for k in k..a0.len() {
        let (p, q) = (a0[k], a1[k]);
        for ((o0, o1), &x) in out0.iter_mut().zip(out1.iter_mut()).zip(col(k)) {
            *o0 -= x * p;
            *o1 -= x * q;
        }
    }
}

/// out −= Σ_k L_d(row.., k) a_k over the source's columns (leading dimension `hd`, rows
/// `row` to the end), four columns at a time.
fn subtract_columns(out: &mut [f64], ld: &[f64], hd: usize, row: usize, a: &[f64]) {
    let col = |k: usize| &ld[k * hd + row..(k + 1) * hd];
    let mut k = 0;
    while k + 4 <= a.len() {
        let (c0, c1, c2, c3) = (col(k), col(k + 1), col(k + 2), col(k + 3));
        let (a0, a1, a2, a3) = (a[k], a[k + 1], a[k + 2], a[k + 3]);
        for ((((o, &x0), &x1), &x2), &x3) in out.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *o -= x0 * a0 + x1 * a1 + x2 * a2 + x3 * a3;
        }
        k += 4;
    }
    for (k, &ak) in a.iter().enumerate().skip(k) {
        for (o, &x) in out.iter_mut().zip(col(k)) {
            *o -= x * ak;
        }
    }
}

/// Dense LDLᵀ of a panel (height × width, column-major, its top square the diagonal
/// block), left-looking by pairs of columns: columns j and j + 1 less the products of the
/// columns before j (the updates' kernel), then pivot j, column j's product into column
/// j + 1, pivot j + 1. Each pivot is checked and counted, L's column scaled by it. D ends
/// on the diagonal, L below it; `w` is work of at least twice `width`.
fn factor_panel(
    panel: &mut [f64],
    height: usize,
    width: usize,
    tol: f64,
    w: &mut [f64],
    inertia: &mut Inertia,
) -> Result<(), Stop> {
    let (w0, w1) = w.split_at_mut(w.len() / 2);
    let mut j = 0;
    while j < width {
        let (left, right) = panel.split_at_mut(j * height);
        let (col0, rest) = right.split_at_mut(height);
        if j + 1 == width {
            // w_k = L(j, k) d_k
            for (k, wk) in w0[..j].iter_mut().enumerate() {
                *wk = left[k * height + j] * left[k * height + k];
            }
            subtract_columns(&mut col0[j..], left, height, j, &w0[..j]);
            pivot(&mut col0[j..], tol, inertia)?;
            break;
        }
        let col1 = &mut rest[..height];
        for k in 0..j {
            let dk = left[k * height + k];
            w0[k] = left[k * height + j] * dk;
            w1[k] = left[k * height + j + 1] * dk;
        }
        subtract_columns2(
            &mut col0[j..],
            &mut col1[j + 1..],
            left,
            height,
            j,
            &w0[..j],
            &w1[..j],
        );
        // column j + 1 −= L(j + 1.., j) c, c = L(j + 1, j) d_j (column j before scaling)
        let c = col0[j + 1];
        pivot(&mut col0[j..], tol, inertia)?;
        for (t, &x) in col1[j + 1..].iter_mut().zip(&col0[j + 1..]) {
            *t -= x * c;
        }
        pivot(&mut col1[j + 1..], tol, inertia)?;
        j += 2;
    }
    Ok(())
}

/// Checks and counts the pivot `col[0]` and scales the column below it by it.
fn pivot(col: &mut [f64], tol: f64, inertia: &mut Inertia) -> Result<(), Stop> {
    let d = col[0];
    if !d.is_finite() {
        return Err(Stop::NonFinite);
    }
    if d.abs() <= tol {
        return Err(Stop::Zero);
    }
    if d > 0.0 {
        inertia.positive += 1;
    } else {
        inertia.negative += 1;
    }
    col[1..].iter_mut().for_each(|v| *v /= d);
    Ok(())
}

/// Clarabel's QDLDL (no regularization) with the interface of [`SupernodalLdlt`]: the
/// tests' reference and a selectable fallback. Its factorization runs to the end; the
/// inertia is read off D in elimination order with the same zero test.
#[derive(Debug)]
pub struct QdldlLdlt {
    fact: QDLDLFactorisation<f64>,
    /// 0..nnz, the entries `update_values` replaces.
    all: Vec<usize>,
    /// The stored place of each diagonal entry of the input.
    diag: Vec<usize>,
    /// L's rows in the original numbering (`perm[rowval]`), for the solves.
    rows_old: Vec<usize>,
    pivot_tol: f64,
    factored: bool,
}

impl QdldlLdlt {
    /// The default relative zero-pivot tolerance, as [`SupernodalLdlt::DEFAULT_PIVOT_TOL`].
    pub const DEFAULT_PIVOT_TOL: f64 = SupernodalLdlt::DEFAULT_PIVOT_TOL;

    /// Symbolic analysis (QDLDL's logical factorization) of a square upper-triangle pattern
    /// (every diagonal present). None when the pattern or permutation is invalid.
    pub fn new(pattern: &CscPattern, ordering: Ordering) -> Option<Self> {
        let (perm, diag) = check(pattern, ordering)?;
        let fact = logical_factorisation(pattern, perm)?;
        Some(Self {
            rows_old: fact.L.rowval.iter().map(|&r| fact.perm[r]).collect(),
            all: (0..pattern.nnz()).collect(),
            diag,
            fact,
            pivot_tol: Self::DEFAULT_PIVOT_TOL,
            factored: false,
        })
    }

    /// Sets the relative zero-pivot tolerance (default [`Self::DEFAULT_PIVOT_TOL`]); a
    /// negative or NaN one is 0 (an exact zero pivot still stops the factorization).
    pub fn set_pivot_tol(&mut self, pivot_tol: f64) {
        self.pivot_tol = pivot_tol.max(0.0);
    }

    /// Numeric factorization, as [`SupernodalLdlt::factor`].
    pub fn factor(&mut self, nz: &[f64]) -> Option<Inertia> {
        self.factored = false;
        if nz.len() != self.all.len() || nz.iter().any(|v| !v.is_finite()) {
            return None;
        }
        if self.diag.is_empty() {
            // 0 × 0 (QDLDL's refactorization would index D[0])
            self.factored = true;
            return Some(Inertia::default());
        }
        let tol = threshold(nz, &self.diag, self.pivot_tol);
        self.fact.update_values(&self.all, nz);
        // an exact zero pivot stops QDLDL (an error) with D zero from there on
        let complete = self.fact.refactor().is_ok();
        let n = self.fact.D.len();
        let mut inertia = Inertia::default();
        for &d in &self.fact.D {
            if !d.is_finite() {
                return None;
            }
            if d.abs() <= tol {
                inertia.zero = n - inertia.positive - inertia.negative;
                return Some(inertia);
            }
            if d > 0.0 {
                inertia.positive += 1;
            } else {
                inertia.negative += 1;
            }
        }
        if !complete {
            return None;
        }
        self.factored = true;
        Some(inertia)
    }

    /// Solves A x = b in place, as [`SupernodalLdlt::solve`].
    pub fn solve(&self, b: &mut [f64]) -> bool {
        let (perm, l) = (&self.fact.perm, &self.fact.L);
        if !self.factored || b.len() != perm.len() {
            return false;
        }
        let n = perm.len();
        for k in 0..n {
            let yk = b[perm[k]];
            let range = l.colptr[k]..l.colptr[k + 1];
            for (&r, &v) in self.rows_old[range.clone()].iter().zip(&l.nzval[range]) {
                b[r] -= v * yk;
            }
        }
        for k in (0..n).rev() {
            let range = l.colptr[k]..l.colptr[k + 1];
            let dot: f64 = self.rows_old[range.clone()]
                .iter()
                .zip(&l.nzval[range])
                .map(|(&r, &v)| v * b[r])
                .sum();
            b[perm[k]] = b[perm[k]] * self.fact.Dinv[k] - dot;
        }
        true
    }

    /// Entries of L strictly below the diagonal.
    pub fn factor_nnz(&self) -> usize {
        self.fact.L.nnz()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::jacobi_eigen;

    use crate::linalg::test_rng::Rng;

    /// A symmetric matrix: its upper-triangle pattern (the nonzeros and every diagonal
    /// entry), the stored values and the dense matrix (row-major).
    struct Sym {
        n: usize,
        pattern: CscPattern,
        nz: Vec<f64>,
        dense: Vec<f64>,
    }

    impl Sym {
        fn from_dense(n: usize, dense: Vec<f64>) -> Self {
            let mut entries = Vec::new();
            for j in 0..n {
                for i in 0..=j {
                    if i == j || dense[i * n + j] != 0.0 {
                        entries.push((i, j));
                    }
                }
            }
            let pattern = CscPattern::new(n, n, &entries);
            let mut s = Self {
                n,
                pattern,
                nz: Vec::new(),
                dense,
            };
            s.nz = s.values(&s.dense);
            s
        }

        /// The stored values of another dense matrix on this pattern.
        fn values(&self, dense: &[f64]) -> Vec<f64> {
            let p = &self.pattern;
            let mut nz = vec![0.0; p.nnz()];
            for j in 0..self.n {
                for q in p.colptr[j]..p.colptr[j + 1] {
                    nz[q] = dense[p.rowval[q] * self.n + j];
                }
            }
            nz
        }

        /// |A x − b|∞ / (|A|∞ |x|∞ + |b|∞).
        fn residual(&self, x: &[f64], b: &[f64]) -> f64 {
            let n = self.n;
            let (mut r, mut a) = (0.0_f64, 0.0_f64);
            for i in 0..n {
                let row = &self.dense[i * n..(i + 1) * n];
                let ax: f64 = row.iter().zip(x).map(|(v, x)| v * x).sum();
                r = r.max((ax - b[i]).abs());
                a = a.max(row.iter().map(|v| v.abs()).sum());
            }
            r / (a * norm(x) + norm(b))
        }
    }

    fn norm(x: &[f64]) -> f64 {
        x.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// A symmetric permutation of a dense matrix: entry (i, j) moves to (p[i], p[j]).
    fn permuted(n: usize, dense: &[f64], p: &[usize]) -> Vec<f64> {
        let mut out = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                out[p[i] * n + p[j]] = dense[i * n + j];
            }
        }
        out
    }

    /// The shape of a transcription's KKT matrix: `segments` × `nodes` nodes of `nvar`
    /// variables and `ncon` constraint rows, the final time the last variable.
    #[derive(Clone, Copy)]
    struct Shape {
        segments: usize,
        nodes: usize,
        nvar: usize,
        ncon: usize,
    }

    impl Shape {
        fn n_h(&self) -> usize {
            self.segments * self.nodes * self.nvar + 1
        }
        fn m(&self) -> usize {
            self.segments * self.nodes * self.ncon
        }
        fn n(&self) -> usize {
            self.n_h() + self.m()
        }
        fn var(&self, k: usize, i: usize, v: usize) -> usize {
            (k * self.nodes + i) * self.nvar + v
        }
        fn row(&self, k: usize, i: usize, c: usize) -> usize {
            self.n_h() + (k * self.nodes + i) * self.ncon + c
        }
        /// Segment by segment its variables then its rows, the final time last.
        fn block_order(&self) -> Vec<usize> {
            let mut order = Vec::with_capacity(self.n());
            for k in 0..self.segments {
                for i in 0..self.nodes {
                    order.extend((0..self.nvar).map(|v| self.var(k, i, v)));
                }
                for i in 0..self.nodes {
                    order.extend((0..self.ncon).map(|c| self.row(k, i, c)));
                }
            }
            order.push(self.n_h() - 1);
            order
        }

        /// [H + δI, Jᵀ; J, −εI] with the transcription's pattern: H a dense block per node
        /// plus the final time's row and column, each constraint row (node i, c) on node i's
        /// variables, on variable c mod nvar at every node of the segment and at the
        /// previous segment's last node, and on the final time. H diagonally dominant:
        /// positive definite when `definite`, else with random diagonal signs.
        fn kkt(&self, seed: u64, delta: f64, eps: f64, definite: bool) -> Vec<f64> {
            let (n, nh) = (self.n(), self.n_h());
            let tf = nh - 1;
            let mut rng = Rng(seed);
            let mut a = vec![0.0; n * n];
            let set = |a: &mut Vec<f64>, i: usize, j: usize, v: f64| {
                a[i * n + j] = v;
                a[j * n + i] = v;
            };
            for k in 0..self.segments {
                for i in 0..self.nodes {
                    for v in 0..self.nvar {
                        for w in 0..v {
                            set(&mut a, self.var(k, i, v), self.var(k, i, w), rng.sym());
                        }
                        set(&mut a, self.var(k, i, v), tf, 0.2 * rng.sym());
                    }
                    for c in 0..self.ncon {
                        let r = self.row(k, i, c);
                        for v in 0..self.nvar {
                            set(&mut a, r, self.var(k, i, v), rng.sym());
                        }
                        let v = c % self.nvar;
                        for i2 in (0..self.nodes).filter(|&i2| i2 != i) {
                            set(&mut a, r, self.var(k, i2, v), rng.sym());
                        }
                        if k > 0 {
                            set(&mut a, r, self.var(k - 1, self.nodes - 1, v), rng.sym());
                        }
                        set(&mut a, r, tf, rng.sym());
                        a[r * n + r] = -eps;
                    }
                }
            }
            for i in 0..nh {
                let off: f64 = (0..nh)
                    .filter(|&j| j != i)
                    .map(|j| a[i * n + j].abs())
                    .sum();
                let d = off + 0.5 + rng.next();
                let sign = if definite || rng.next() < 0.6 {
                    1.0
                } else {
                    -1.0
                };
                a[i * n + i] = sign * d + delta;
            }
            a
        }
    }

    /// A random right-hand side.
    fn rhs(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Rng(seed);
        (0..n).map(|_| rng.sym()).collect()
    }

    /// Factors `a` by both factorizations in `ordering`, checks that they agree on the
    /// inertia (and on `expected` when given), and when no pivot is zero that their
    /// solutions agree and have a small residual. Returns the inertia.
    fn check_both(a: &Sym, ordering: &Ordering, expected: Option<Inertia>, what: &str) -> Inertia {
        let mut ours = SupernodalLdlt::new(&a.pattern, ordering.clone()).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&a.pattern, ordering.clone()).expect("QDLDL");
        assert!(
            ours.factor_nnz() >= qdldl.factor_nnz(),
            "{what}: L in the panels"
        );
        let inertia = ours.factor(&a.nz).expect("finite");
        assert_eq!(
            Some(inertia),
            qdldl.factor(&a.nz),
            "{what}: QDLDL's inertia"
        );
        assert_eq!(inertia.positive + inertia.negative + inertia.zero, a.n);
        if let Some(e) = expected {
            assert_eq!(inertia, e, "{what}");
        }
        let b = rhs(a.n, a.n as u64 + 7);
        let (mut x, mut xq) = (b.clone(), b.clone());
        assert_eq!(ours.solve(&mut x), inertia.zero == 0, "{what}");
        assert_eq!(qdldl.solve(&mut xq), inertia.zero == 0, "{what}");
        if inertia.zero == 0 {
            let r = a.residual(&x, &b);
            assert!(r <= 1e-10, "{what}: residual {r:e}");
            let diff = x
                .iter()
                .zip(&xq)
                .fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()));
            assert!(diff <= 1e-8 * norm(&xq), "{what}: {diff:e} from QDLDL's");
        } else {
            assert_eq!(x, b, "{what}: b untouched");
        }
        inertia
    }

    #[test]
    fn transcription_kkt_matrices_have_the_inertia_of_qdldl() {
        let shapes = [
            Shape {
                segments: 1,
                nodes: 3,
                nvar: 4,
                ncon: 2,
            },
            Shape {
                segments: 3,
                nodes: 5,
                nvar: 6,
                ncon: 4,
            },
            Shape {
                segments: 4,
                nodes: 10,
                nvar: 9,
                ncon: 6,
            },
        ];
        for (t, shape) in shapes.into_iter().enumerate() {
            let (nh, m) = (shape.n_h(), shape.m());
            let definite = Inertia {
                positive: nh,
                negative: m,
                zero: 0,
            };
            for seed in 1..4 {
                let seed = seed + 10 * t as u64;
                let block = Ordering::Given(shape.block_order());
                // H + δI positive definite, ε > 0: quasi-definite, any order
                for eps in [1e-2, 1e-4] {
                    let a = Sym::from_dense(shape.n(), shape.kkt(seed, 1e-3, eps, true));
                    for ordering in [&Ordering::Amd, &block] {
                        let what = format!("{}, seed {seed}, ε {eps}, {ordering:?}", shape.n());
                        check_both(&a, ordering, Some(definite), &what);
                    }
                }
                // ε = 0 in the block order: the rows after their variables
                let a = Sym::from_dense(shape.n(), shape.kkt(seed, 0.0, 0.0, true));
                check_both(&a, &block, Some(definite), &format!("seed {seed}, ε = 0"));
                // H indefinite: the inertia is QDLDL's (with no zero pivot)
                let a = Sym::from_dense(shape.n(), shape.kkt(seed, 0.0, 1e-3, false));
                for ordering in [&Ordering::Amd, &block] {
                    let what = format!("seed {seed}, indefinite H, {ordering:?}");
                    let inertia = check_both(&a, ordering, None, &what);
                    assert_eq!(inertia.zero, 0, "{what}");
                    assert!(inertia.negative > m, "{what}: {inertia:?}");
                }
            }
        }
    }

    /// A random quasi-definite matrix [H, Bᵀ; B, −G] (H, G diagonally dominant, positive
    /// definite; random sparse blocks), its rows and columns randomly permuted.
    fn quasi_definite(n1: usize, n2: usize, density: f64, seed: u64) -> Sym {
        let n = n1 + n2;
        let mut rng = Rng(seed);
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..i {
                if rng.next() < density {
                    let v = rng.sym();
                    a[i * n + j] = v;
                    a[j * n + i] = v;
                }
            }
        }
        for i in 0..n {
            let off: f64 = (0..n).filter(|&j| j != i).map(|j| a[i * n + j].abs()).sum();
            let block: f64 = (0..n)
                .filter(|&j| j != i && (j < n1) == (i < n1))
                .map(|j| a[i * n + j].abs())
                .sum();
            // dominant within its own block (H and G definite), not over the coupling
            let d = block + 0.1 + 0.3 * off * rng.next();
            a[i * n + i] = if i < n1 { d } else { -d };
        }
        let p = rng.perm(n);
        Sym::from_dense(n, permuted(n, &a, &p))
    }

    #[test]
    fn random_quasi_definite_matrices_have_their_inertia() {
        for (n1, n2, density) in [(1, 1, 1.0), (5, 3, 0.5), (40, 25, 0.1), (150, 100, 0.02)] {
            for seed in 1..4 {
                let a = quasi_definite(n1, n2, density, seed * 31 + n1 as u64);
                let expected = Inertia {
                    positive: n1,
                    negative: n2,
                    zero: 0,
                };
                let random = Ordering::Given(Rng(seed + 5).perm(n1 + n2));
                let identity = Ordering::Given((0..n1 + n2).collect());
                for ordering in [Ordering::Amd, random, identity] {
                    let what = format!("{n1} + {n2}, seed {seed}, {ordering:?}");
                    check_both(&a, &ordering, Some(expected), &what);
                }
            }
        }
    }

    /// A random orthogonal k × k matrix (row-major): Gram-Schmidt of a random one.
    fn orthogonal(k: usize, rng: &mut Rng) -> Vec<f64> {
        let mut q: Vec<f64> = (0..k * k).map(|_| rng.sym()).collect();
        for c in 0..k {
            for p in 0..c {
                let dot: f64 = (0..k).map(|r| q[r * k + c] * q[r * k + p]).sum();
                for r in 0..k {
                    q[r * k + c] -= dot * q[r * k + p];
                }
            }
            let norm = (0..k).map(|r| q[r * k + c].powi(2)).sum::<f64>().sqrt();
            for r in 0..k {
                q[r * k + c] /= norm;
            }
        }
        q
    }

    /// Q diag(λ) Qᵀ for a random orthogonal Q, as a dense k × k matrix.
    fn with_eigenvalues(lambda: &[f64], rng: &mut Rng) -> Vec<f64> {
        let k = lambda.len();
        let q = orthogonal(k, rng);
        let mut a = vec![0.0; k * k];
        for i in 0..k {
            for j in 0..k {
                a[i * k + j] = (0..k)
                    .map(|l| q[i * k + l] * lambda[l] * q[j * k + l])
                    .sum();
            }
        }
        a
    }

    /// Eigenvalues of magnitude in [0.5, 1.5), `negative` of them negative.
    fn eigenvalues(k: usize, negative: usize, rng: &mut Rng) -> Vec<f64> {
        (0..k)
            .map(|l| {
                let v = 0.5 + rng.next();
                if l < negative { -v } else { v }
            })
            .collect()
    }

    #[test]
    fn block_diagonal_matrices_with_a_border_have_their_eigenvalues_inertia() {
        // blocks Q Λ Qᵀ with chosen signs, then a dense border row and column whose Schur
        // complement γ − cᵀ A⁻¹ c has a chosen sign, all randomly permuted
        let blocks = [(3, 1), (7, 3), (12, 5), (5, 0), (9, 9), (1, 1), (6, 2)];
        for (seed, border_sign) in [(1, 1.0), (2, -1.0), (3, 1.0), (4, -1.0)] {
            let mut rng = Rng(seed);
            let n = blocks.iter().map(|b| b.0).sum::<usize>() + 1;
            let mut a = vec![0.0; n * n];
            let mut a_inv_c = vec![0.0; n - 1];
            let c: Vec<f64> = (0..n - 1).map(|_| rng.sym()).collect();
            let mut at = 0;
            for &(k, negative) in &blocks {
                let lambda = eigenvalues(k, negative, &mut rng);
                let b = with_eigenvalues(&lambda, &mut rng);
                for i in 0..k {
                    for j in 0..k {
                        a[(at + i) * n + at + j] = b[i * k + j];
                    }
                }
                // A⁻¹ c by a dense solve of the block (Gaussian elimination, partial pivots)
                let x = dense_solve(k, &b, &c[at..at + k]);
                a_inv_c[at..at + k].copy_from_slice(&x);
                at += k;
            }
            let schur: f64 = c.iter().zip(&a_inv_c).map(|(u, v)| u * v).sum();
            for i in 0..n - 1 {
                a[i * n + n - 1] = c[i];
                a[(n - 1) * n + i] = c[i];
            }
            a[n * n - 1] = schur + border_sign * (0.5 + rng.next());
            let negative =
                blocks.iter().map(|b| b.1).sum::<usize>() + usize::from(border_sign < 0.0);
            let expected = Inertia {
                positive: n - negative,
                negative,
                zero: 0,
            };
            let p = rng.perm(n);
            let sym = Sym::from_dense(n, permuted(n, &a, &p));
            // the original order (the blocks, the border last: where a caller puts it),
            // AMD, and the border first
            let border_last = p.clone();
            let mut border_first = p.clone();
            border_first.rotate_right(1);
            for ordering in [
                Ordering::Given(border_last),
                Ordering::Amd,
                Ordering::Given(border_first),
            ] {
                let what = format!("seed {seed}, {ordering:?}");
                check_both(&sym, &ordering, Some(expected), &what);
            }
        }
    }

    /// x = B⁻¹ b for a small dense nonsingular B (row-major), by Gaussian elimination with
    /// partial pivoting.
    fn dense_solve(k: usize, b: &[f64], rhs: &[f64]) -> Vec<f64> {
        let (mut m, mut x) = (b.to_vec(), rhs.to_vec());
        for c in 0..k {
            let p = (c..k)
                .max_by(|&i, &j| m[i * k + c].abs().total_cmp(&m[j * k + c].abs()))
                .expect("a row");
            for j in 0..k {
                m.swap(c * k + j, p * k + j);
            }
            x.swap(c, p);
            for r in c + 1..k {
                let f = m[r * k + c] / m[c * k + c];
                for j in c..k {
                    m[r * k + j] -= f * m[c * k + j];
                }
                x[r] -= f * x[c];
            }
        }
        for c in (0..k).rev() {
            let s: f64 = (c + 1..k).map(|j| m[c * k + j] * x[j]).sum();
            x[c] = (x[c] - s) / m[c * k + c];
        }
        x
    }

    /// [H, Jᵀ; J, −εI] with n_H variables and m constraints whose H restricted to J's null
    /// space has `q` negative eigenvalues (H itself indefinite): H = Sᵀ H₀ S, J = J₀ S with
    /// J₀ = [I 0], H₀'s lower right block (the null space of J₀) Q Λ Qᵀ, S = L P (L unit
    /// lower triangular, sparse random; P a random permutation).
    fn null_space_kkt(nh: usize, m: usize, q: usize, eps: f64, seed: u64) -> Sym {
        let mut rng = Rng(seed);
        let mut h0 = vec![0.0; nh * nh];
        let lambda = eigenvalues(nh - m, q, &mut rng);
        let h22 = with_eigenvalues(&lambda, &mut rng);
        for i in 0..nh {
            for j in 0..=i {
                let v = if i >= m && j >= m {
                    h22[(i - m) * (nh - m) + j - m]
                } else {
                    rng.sym()
                };
                h0[i * nh + j] = v;
                h0[j * nh + i] = v;
            }
        }
        let perm = rng.perm(nh);
        let mut s = vec![0.0; nh * nh];
        for i in 0..nh {
            for j in 0..i {
                if rng.next() < 0.15 {
                    s[i * nh + perm[j]] = 0.5 * rng.sym();
                }
            }
            s[i * nh + perm[i]] = 1.0;
        }
        let n = nh + m;
        let mut a = vec![0.0; n * n];
        // H = Sᵀ H₀ S
        let mut h0s = vec![0.0; nh * nh];
        for i in 0..nh {
            for j in 0..nh {
                h0s[i * nh + j] = (0..nh).map(|l| h0[i * nh + l] * s[l * nh + j]).sum();
            }
        }
        for i in 0..nh {
            for j in 0..nh {
                a[i * n + j] = (0..nh).map(|l| s[l * nh + i] * h0s[l * nh + j]).sum();
            }
        }
        // symmetric to rounding: make it exact
        for i in 0..nh {
            for j in 0..i {
                a[j * n + i] = a[i * n + j];
            }
        }
        for r in 0..m {
            for j in 0..nh {
                a[(nh + r) * n + j] = s[r * nh + j];
                a[j * n + nh + r] = s[r * nh + j];
            }
            a[(nh + r) * n + nh + r] = -eps;
        }
        Sym::from_dense(n, a)
    }

    #[test]
    fn kkt_matrices_have_the_inertia_of_the_reduced_hessian() {
        let (nh, m) = (30, 12);
        for q in [0, 1, 4] {
            // H indefinite, its reduced Hessian with q negative eigenvalues
            let expected = Inertia {
                positive: nh - q,
                negative: m + q,
                zero: 0,
            };
            for seed in 1..4 {
                let vars_first = Ordering::Given((0..nh + m).collect());
                let a = null_space_kkt(nh, m, q, 0.0, seed);
                let what = format!("q {q}, seed {seed}, ε = 0");
                check_both(&a, &vars_first, Some(expected), &what);
                // a small ε keeps the inertia and lets AMD take a row first
                let a = null_space_kkt(nh, m, q, 1e-8, seed);
                let mut ours = SupernodalLdlt::new(&a.pattern, Ordering::Amd).expect("symbolic");
                assert_eq!(
                    ours.factor(&a.nz),
                    Some(expected),
                    "q {q}, seed {seed}, AMD"
                );
            }
        }
    }

    /// Both factorizations of `a` with the values `nz`: `zero` ≥ 1 and no solve.
    fn assert_singular(a: &Sym, nz: &[f64], ordering: &Ordering, what: &str) {
        let mut ours = SupernodalLdlt::new(&a.pattern, ordering.clone()).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&a.pattern, ordering.clone()).expect("QDLDL");
        for inertia in [ours.factor(nz), qdldl.factor(nz)] {
            let inertia = inertia.expect("finite");
            assert!(inertia.zero >= 1, "{what}: {inertia:?}");
            assert_eq!(inertia.positive + inertia.negative + inertia.zero, a.n);
        }
        let b = vec![1.0; a.n];
        let (mut x, mut xq) = (b.clone(), b.clone());
        assert!(
            !ours.solve(&mut x) && !qdldl.solve(&mut xq),
            "{what}: no solve"
        );
        assert!(x == b && xq == b, "{what}: b untouched");
    }

    #[test]
    fn singular_matrices_have_a_zero_pivot_and_no_solve() {
        let shape = Shape {
            segments: 2,
            nodes: 4,
            nvar: 5,
            ncon: 3,
        };
        let block = Ordering::Given(shape.block_order());
        for seed in 1..4 {
            let a = Sym::from_dense(shape.n(), shape.kkt(seed, 0.0, 0.0, true));
            let n = a.n;
            let (r1, r2) = (shape.row(1, 2, 0), shape.row(1, 2, 1));
            // a constraint row of zeros (ε = 0): an exact zero pivot, whatever the order
            let mut zero_row = a.dense.clone();
            for j in 0..shape.n_h() {
                zero_row[r1 * n + j] = 0.0;
                zero_row[j * n + r1] = 0.0;
            }
            for ordering in [&block, &Ordering::Amd] {
                let what = format!("seed {seed}, zero row, {ordering:?}");
                assert_singular(&a, &a.values(&zero_row), ordering, &what);
            }
            // row r2 twice row r1 (on its own pattern): a pivot zero to rounding, below
            // the tolerance
            let mut dependent = a.dense.clone();
            for j in 0..shape.n_h() {
                let v = 2.0 * a.dense[r1 * n + j];
                dependent[r2 * n + j] = v;
                dependent[j * n + r2] = v;
            }
            let d = Sym::from_dense(n, dependent);
            let what = format!("seed {seed}, dependent rows");
            assert_singular(&d, &d.nz, &block, &what);
            // the matrix itself is fine in the same order
            let full = Inertia {
                positive: shape.n_h(),
                negative: shape.m(),
                zero: 0,
            };
            check_both(&a, &block, Some(full), &format!("seed {seed}"));
        }
    }

    #[test]
    fn the_zero_test_is_relative_to_the_diagonal_and_at_least_one() {
        // diag(4, 10⁻¹⁰, −2): the small pivot is not zero by default
        let a = Sym::from_dense(3, vec![4.0, 0.0, 0.0, 0.0, 1e-10, 0.0, 0.0, 0.0, -2.0]);
        let mut ours = SupernodalLdlt::new(&a.pattern, Ordering::Amd).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&a.pattern, Ordering::Amd).expect("QDLDL");
        let expected = Inertia {
            positive: 2,
            negative: 1,
            zero: 0,
        };
        assert_eq!(ours.factor(&a.nz), Some(expected));
        assert_eq!(qdldl.factor(&a.nz), Some(expected));
        // with a tolerance of 10⁻¹⁰ (relative to 4) it is
        ours.set_pivot_tol(1e-10);
        qdldl.set_pivot_tol(1e-10);
        assert!(ours.factor(&a.nz).expect("finite").zero >= 1);
        assert!(qdldl.factor(&a.nz).expect("finite").zero >= 1);
        // a tiny matrix: the scale is at least 1, so 10⁻²⁰ I counts as zero
        let tiny = Sym::from_dense(2, vec![1e-20, 0.0, 0.0, 1e-20]);
        let mut ours = SupernodalLdlt::new(&tiny.pattern, Ordering::Amd).expect("symbolic");
        let inertia = ours.factor(&tiny.nz).expect("finite");
        assert_eq!(
            inertia,
            Inertia {
                positive: 0,
                negative: 0,
                zero: 2
            }
        );
        assert!(!ours.solve(&mut [1.0, 1.0]));
        // a negative or NaN tolerance is 0: an exact zero pivot still stops
        let singular = Sym::from_dense(2, vec![0.0, 0.0, 0.0, 1.0]);
        let given = Ordering::Given(vec![0, 1]);
        let mut ours = SupernodalLdlt::new(&singular.pattern, given.clone()).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&singular.pattern, given).expect("QDLDL");
        for tol in [-1.0, f64::NAN] {
            ours.set_pivot_tol(tol);
            qdldl.set_pivot_tol(tol);
            assert_eq!(ours.factor(&singular.nz).map(|i| i.zero), Some(2));
            assert_eq!(qdldl.factor(&singular.nz).map(|i| i.zero), Some(2));
        }
    }

    #[test]
    fn invalid_input_is_rejected() {
        let shape = Shape {
            segments: 1,
            nodes: 3,
            nvar: 3,
            ncon: 2,
        };
        let a = Sym::from_dense(shape.n(), shape.kkt(3, 1e-3, 1e-4, true));
        let n = a.n;
        let mut ours = SupernodalLdlt::new(&a.pattern, Ordering::Amd).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&a.pattern, Ordering::Amd).expect("QDLDL");
        assert!(ours.factor(&a.nz).is_some() && qdldl.factor(&a.nz).is_some());
        // wrong length, non-finite values: None, and no solve after it
        let mut nan = a.nz.clone();
        nan[3] = f64::NAN;
        let mut inf = a.nz.clone();
        inf[0] = f64::INFINITY;
        for nz in [&a.nz[1..], &nan[..], &inf[..]] {
            assert_eq!(ours.factor(nz), None);
            assert_eq!(qdldl.factor(nz), None);
            let mut x = vec![1.0; n];
            assert!(!ours.solve(&mut x) && !qdldl.solve(&mut x));
        }
        // a right-hand side of the wrong length
        assert!(ours.factor(&a.nz).is_some() && qdldl.factor(&a.nz).is_some());
        assert!(!ours.solve(&mut vec![1.0; n + 1]) && !qdldl.solve(&mut vec![1.0; n - 1]));
        // given orders that are not permutations of 0..n
        let mut duplicate: Vec<usize> = (0..n).collect();
        duplicate[1] = 0;
        let mut first_twice: Vec<usize> = (0..n).collect();
        first_twice[0] = 1;
        let out_of_range: Vec<usize> = (1..=n).collect();
        for perm in [
            duplicate,
            first_twice,
            out_of_range,
            (0..n - 1).collect(),
            (0..=n).collect(),
        ] {
            let ordering = Ordering::Given(perm);
            assert!(SupernodalLdlt::new(&a.pattern, ordering.clone()).is_none());
            assert!(QdldlLdlt::new(&a.pattern, ordering).is_none());
        }
        // patterns: not square, an entry below the diagonal, a diagonal entry missing
        for (m, entries) in [
            (3, vec![(0, 0), (1, 1)]),
            (2, vec![(0, 0), (1, 0), (1, 1)]),
            (2, vec![(0, 0), (0, 1)]),
        ] {
            let pattern = CscPattern::new(m, 2, &entries);
            assert!(SupernodalLdlt::new(&pattern, Ordering::Amd).is_none());
            assert!(QdldlLdlt::new(&pattern, Ordering::Amd).is_none());
        }
    }

    #[test]
    fn refactorization_forgets_the_previous_values() {
        let shape = Shape {
            segments: 3,
            nodes: 4,
            nvar: 5,
            ncon: 3,
        };
        let n = shape.n();
        let a = Sym::from_dense(n, shape.kkt(5, 1e-3, 1e-4, true));
        // other values on the same pattern: H indefinite, another ε
        let other = shape.kkt(6, 0.0, 1e-2, false);
        let nz2 = a.values(&other);
        let b = rhs(n, 9);
        let solve = |f: &SupernodalLdlt| {
            let mut x = b.clone();
            assert!(f.solve(&mut x));
            x
        };
        for ordering in [Ordering::Amd, Ordering::Given(shape.block_order())] {
            let mut f = SupernodalLdlt::new(&a.pattern, ordering.clone()).expect("symbolic");
            let first = f.factor(&a.nz).expect("finite");
            let x1 = solve(&f);
            let second = f.factor(&nz2).expect("finite");
            let x2 = solve(&f);
            // a fresh factorization of the other values gives the same, bit for bit
            let mut fresh = SupernodalLdlt::new(&a.pattern, ordering.clone()).expect("symbolic");
            assert_eq!(fresh.factor(&nz2), Some(second));
            assert_ne!(first, second, "the inertia changes with the values");
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x2), bits(&solve(&fresh)));
            let a2 = Sym {
                n,
                pattern: a.pattern.clone(),
                nz: nz2.clone(),
                dense: other.clone(),
            };
            assert!(a2.residual(&x2, &b) < 1e-10);
            // a singular one in between, then the first values again
            let mut singular = a.nz.clone();
            singular.iter_mut().for_each(|v| *v = 0.0);
            assert!(f.factor(&singular).expect("finite").zero >= 1);
            assert_eq!(f.factor(&a.nz), Some(first));
            assert_eq!(bits(&x1), bits(&solve(&f)));
        }
    }

    #[test]
    fn small_dense_and_sparse_matrices_have_the_inertia_of_their_eigenvalues() {
        let mut checked = 0;
        let mut cases = 0;
        for seed in 1..300_u64 {
            let mut rng = Rng(seed);
            let n = 1 + (seed as usize % 24);
            let density = [1.0, 0.4, 0.15][seed as usize % 3];
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..=i {
                    if i == j || rng.next() < density {
                        let v = rng.sym();
                        a[i * n + j] = v;
                        a[j * n + i] = v;
                    }
                }
            }
            let sym = Sym::from_dense(n, a.clone());
            let (mut w, mut v) = (vec![0.0; n], vec![0.0; n * n]);
            jacobi_eigen(n, &mut a, &mut w, &mut v);
            let ordering = if seed % 2 == 0 {
                Ordering::Amd
            } else {
                Ordering::Given(rng.perm(n))
            };
            let mut qdldl = QdldlLdlt::new(&sym.pattern, ordering.clone()).expect("QDLDL");
            qdldl.set_pivot_tol(1e-6);
            cases += 1;
            // only where neither an eigenvalue nor a pivot is near zero (else the signs of
            // the rounding decide)
            if w.iter().any(|l| l.abs() < 1e-6) || qdldl.factor(&sym.nz).is_none_or(|i| i.zero > 0)
            {
                continue;
            }
            let positive = w.iter().filter(|&&l| l > 0.0).count();
            let expected = Inertia {
                positive,
                negative: n - positive,
                zero: 0,
            };
            check_both(
                &sym,
                &ordering,
                Some(expected),
                &format!("seed {seed}, n {n}"),
            );
            checked += 1;
        }
        assert!(checked * 10 >= cases * 8, "{checked} of {cases} checked");
    }

    #[test]
    fn the_blocks_of_a_node_become_one_supernode() {
        let shape = Shape {
            segments: 3,
            nodes: 10,
            nvar: 9,
            ncon: 6,
        };
        let a = Sym::from_dense(shape.n(), shape.kkt(1, 1e-3, 1e-8, true));
        let block = Ordering::Given(shape.block_order());
        let ours = SupernodalLdlt::new(&a.pattern, block.clone()).expect("symbolic");
        let qdldl = QdldlLdlt::new(&a.pattern, block).expect("QDLDL");
        // each node's 9 columns one panel, each segment's rows about one: ~11 a segment
        assert!(
            ours.supernodes() <= 12 * shape.segments,
            "{}",
            ours.supernodes()
        );
        // the relaxed panels store some zeros, not many
        let (panels, exact) = (ours.factor_nnz(), qdldl.factor_nnz());
        assert!(
            exact <= panels && panels * 3 <= exact * 4,
            "{panels} vs {exact}"
        );
    }

    #[test]
    fn an_empty_matrix_has_no_pivots() {
        let pattern = CscPattern::new(0, 0, &[]);
        let mut ours = SupernodalLdlt::new(&pattern, Ordering::Amd).expect("symbolic");
        let mut qdldl = QdldlLdlt::new(&pattern, Ordering::Given(vec![])).expect("QDLDL");
        assert_eq!(ours.factor(&[]), Some(Inertia::default()));
        assert_eq!(qdldl.factor(&[]), Some(Inertia::default()));
        assert!(ours.solve(&mut []) && qdldl.solve(&mut []));
        assert_eq!((ours.factor_nnz(), ours.supernodes()), (0, 0));
    }
}
