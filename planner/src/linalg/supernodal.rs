//! Supernodal sparse Cholesky factorization A = L Lᵀ of a symmetric matrix with a fixed
//! pattern, refactorized for new values: the positive-definiteness test of the SQP's P.
//!
//! The symbolic analysis is done once: the fill-reducing ordering (AMD) and the pattern of
//! L are QDLDL's own (its logical factorization of the same pattern), so the factor has the
//! same entries as the LDLᵀ factorization this replaces. Columns of L whose patterns nest
//! (column j's rows below j + 1 are column j + 1's rows: a fundamental supernode) are stored
//! together as one dense column-major panel (the supernode's rows × its columns), and the
//! numeric factorization is left-looking by panel:
//!
//! ```text
//! for each supernode s (columns f..l, rows R_s, the first l − f of them f..l):
//!     panel_s ← A(R_s, f..l)
//!     for each earlier supernode d with rows in f..l (positions p1.. of R_d):
//!         panel_s(R_d[p1..], R_d[p1..p2] − f) −= L_d[p1.., :] · L_d[p1..p2, :]ᵀ
//!     dense Cholesky of panel_s: its top square is L_ss, the rows below L_ss⁻ᵀ applied
//! ```
//!
//! The dense products and the panel factorization run over contiguous slices (columns of
//! panels); only the scatter of each update into its target panel goes through an index,
//! where QDLDL's up-looking factorization scatters every multiply-add. On the paper
//! scenario's P about three quarters of the factor's multiply-adds lie in supernodes of
//! eight or more columns; measured (`docs/BENCHMARKS.md`, lever table and "Planner parts"):
//! a passing test 1.19× (N = 50) and 1.42× (N = 200) faster than QDLDL's refactorization,
//! a failing one stopped at its first non-positive pivot, whole solves 1-5 % fewer
//! instructions on the same iterates. The same panels for the active-set shortcut's KKT
//! matrix, whose supernodes are nearly all single columns, were slower than QDLDL there.

#[cfg(test)]
use clarabel::algebra::CscMatrix;
#[cfg(test)]
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

use super::sparse::CscPattern;
use super::symbolic::Symbolic;

/// The factorization (see the module documentation).
#[derive(Debug, Clone)]
pub struct SupernodalCholesky {
    /// The ordering, the supernodes and their panels, the updates, the slot map.
    sym: Symbolic,
    /// The panels (column-major, by `sym.panel_ptr`).
    values: Vec<f64>,
    /// Work: position of each row in the current supernode's rows.
    position: Vec<usize>,
    /// Work: one update's dense product.
    product: Vec<f64>,
    /// True after a successful factorization of the current values (for the tests' solves).
    #[cfg(test)]
    factored: bool,
}

impl SupernodalCholesky {
    /// The symbolic analysis of a square pattern that stores the upper triangle (every
    /// diagonal entry present). None when QDLDL rejects the pattern.
    pub fn new(pattern: &CscPattern) -> Option<Self> {
        let sym = Symbolic::new(pattern, None, false)?;
        Some(Self {
            values: vec![0.0; sym.panel_ptr[sym.nodes()]],
            position: vec![0; pattern.n],
            product: vec![0.0; sym.product_len],
            sym,
            #[cfg(test)]
            factored: false,
        })
    }

    /// Factorizes the matrix with stored values `nz` (in the pattern's order); true when it
    /// is positive definite: every pivot positive and finite. Stops at the first pivot
    /// that is not.
    pub fn factor(&mut self, nz: &[f64]) -> bool {
        #[cfg(test)]
        {
            self.factored = false;
        }
        if nz.len() != self.sym.slot.len() {
            return false;
        }
        self.values.iter_mut().for_each(|v| *v = 0.0);
        for (&s, &v) in self.sym.slot.iter().zip(nz) {
            self.values[s] += v;
        }
        for s in 0..self.sym.nodes() {
            let (f, width) = (self.sym.first[s], self.sym.width(s));
            let rs = self.sym.rows_of(s);
            let height = rs.len();
            for (p, &r) in rs.iter().enumerate() {
                self.position[r] = p;
            }
            let (done, rest) = self.values.split_at_mut(self.sym.panel_ptr[s]);
            let panel = &mut rest[..height * width];
            for &(d, p1) in &self.sym.updates[self.sym.update_ptr[s]..self.sym.update_ptr[s + 1]] {
                let rd = self.sym.rows_of(d);
                let (hd, wd) = (rd.len(), self.sym.width(d));
                let ld = &done[self.sym.panel_ptr[d]..self.sym.panel_ptr[d] + hd * wd];
                let below = &rd[p1..];
                let (rw, cw) = (below.len(), below.partition_point(|&r| r < f + width));
                if wd == 1 {
                    // a single column: its outer product straight into the panel
                    let col = &ld[p1..hd];
                    for j in 0..cw {
                        let (a, c) = (col[j], (below[j] - f) * height);
                        for (&r, &x) in below[j..].iter().zip(&col[j..]) {
                            panel[c + self.position[r]] -= x * a;
                        }
                    }
                    continue;
                }
                // product(i, j) = Σ_k L_d(p1 + i, k) L_d(p1 + j, k), i ≥ j (its first term
                // written, the others added)
                let product = &mut self.product[..rw * cw];
                for k in 0..wd {
                    let col = &ld[k * hd + p1..(k + 1) * hd];
                    for j in 0..cw {
                        let a = col[j];
                        let out = &mut product[j * rw + j..(j + 1) * rw];
                        if k == 0 {
                            for (o, &x) in out.iter_mut().zip(&col[j..]) {
                                *o = x * a;
                            }
                        } else {
                            for (o, &x) in out.iter_mut().zip(&col[j..]) {
                                *o += x * a;
                            }
                        }
                    }
                }
                for j in 0..cw {
                    let c = (below[j] - f) * height;
                    for (&r, &v) in below[j..].iter().zip(&product[j * rw + j..(j + 1) * rw]) {
                        panel[c + self.position[r]] -= v;
                    }
                }
            }
            // dense right-looking Cholesky of the panel: L_ss and the rows below at once
            for k in 0..width {
                let (left, right) = panel.split_at_mut((k + 1) * height);
                let col = &mut left[k * height..];
                let pivot = col[k];
                if !(pivot > 0.0 && pivot.is_finite()) {
                    return false;
                }
                let lkk = pivot.sqrt();
                col[k..].iter_mut().for_each(|v| *v /= lkk);
                for j in k + 1..width {
                    let a = col[j];
                    let target = &mut right[(j - k - 1) * height + j..(j - k) * height];
                    for (t, &x) in target.iter_mut().zip(&col[j..]) {
                        *t -= x * a;
                    }
                }
            }
        }
        #[cfg(test)]
        {
            self.factored = true;
        }
        true
    }

    /// Supernodes.
    #[cfg(test)]
    fn supernodes(&self) -> usize {
        self.sym.nodes()
    }

    /// Solves A x = b in place with the last successful factorization (the tests' check of
    /// the factor); false (b untouched) when there is none or the length is wrong.
    #[cfg(test)]
    fn solve(&self, b: &mut [f64]) -> bool {
        if !self.factored || b.len() != self.sym.perm.len() {
            return false;
        }
        let y = &mut vec![0.0; b.len()];
        for (new, &old) in self.sym.perm.iter().enumerate() {
            y[new] = b[old];
        }
        let nodes = self.sym.nodes();
        // L y = b, supernode by supernode
        for s in 0..nodes {
            let (f, width) = (self.sym.first[s], self.sym.width(s));
            let rs = self.sym.rows_of(s);
            let height = rs.len();
            let panel = &self.values[self.sym.panel_ptr[s]..self.sym.panel_ptr[s] + height * width];
            for k in 0..width {
                let col = &panel[k * height..(k + 1) * height];
                let yk = y[f + k] / col[k];
                y[f + k] = yk;
                for (&r, &l) in rs[k + 1..].iter().zip(&col[k + 1..]) {
                    y[r] -= l * yk;
                }
            }
        }
        // Lᵀ x = y, backwards
        for s in (0..nodes).rev() {
            let (f, width) = (self.sym.first[s], self.sym.width(s));
            let rs = self.sym.rows_of(s);
            let height = rs.len();
            let panel = &self.values[self.sym.panel_ptr[s]..self.sym.panel_ptr[s] + height * width];
            for k in (0..width).rev() {
                let col = &panel[k * height..(k + 1) * height];
                let dot: f64 = rs[k + 1..]
                    .iter()
                    .zip(&col[k + 1..])
                    .map(|(&r, &l)| l * y[r])
                    .sum();
                y[f + k] = (y[f + k] - dot) / col[k];
            }
        }
        for (new, &old) in self.sym.perm.iter().enumerate() {
            b[old] = y[new];
        }
        true
    }

    /// The supernode of column `j` of the permuted matrix.
    #[cfg(test)]
    fn node_of(&self, j: usize) -> usize {
        self.sym.first.partition_point(|&f| f <= j) - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::linalg::test_rng::Rng;

    /// A random symmetric matrix: dense blocks on the diagonal (as the segments of P) plus
    /// scattered couplings, as its upper-triangle pattern, the values and the dense matrix.
    fn random_matrix(n: usize, seed: u64, shift: f64) -> (CscPattern, Vec<f64>, Vec<f64>) {
        let mut rng = Rng(seed);
        let mut dense = vec![0.0; n * n];
        for i in 0..n {
            for j in i..n {
                let same_block = i / 7 == j / 7;
                let keep = i == j || same_block || rng.next() < 0.03 || j == n - 1;
                if keep {
                    let v = if i == j { 0.0 } else { rng.next() - 0.5 };
                    dense[i * n + j] = v;
                    dense[j * n + i] = v;
                }
            }
        }
        // Gershgorin: this diagonal makes it positive definite for shift > 0
        for i in 0..n {
            let off: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| dense[i * n + j].abs())
                .sum();
            dense[i * n + i] = off + shift;
        }
        let mut entries = Vec::new();
        for j in 0..n {
            for i in 0..=j {
                if i == j || dense[i * n + j] != 0.0 {
                    entries.push((i, j));
                }
            }
        }
        let pattern = CscPattern::new(n, n, &entries);
        let mut nz = vec![0.0; pattern.nnz()];
        for (k, &(i, j)) in entries.iter().enumerate() {
            nz[pattern.slot[k]] = dense[i * n + j];
        }
        (pattern, nz, dense)
    }

    /// Positive definiteness by QDLDL's LDLᵀ (the test this replaces).
    fn qdldl_pd(pattern: &CscPattern, nz: &[f64]) -> bool {
        let n = pattern.n;
        let m = CscMatrix::new(
            n,
            n,
            pattern.colptr.clone(),
            pattern.rowval.clone(),
            nz.to_vec(),
        );
        let settings = QDLDLSettings {
            regularize_enable: false,
            ..QDLDLSettings::default()
        };
        QDLDLFactorisation::new(&m, Some(settings)).is_ok_and(|f| {
            f.positive_inertia() == n && f.D.iter().all(|d| d.is_finite() && *d > 0.0)
        })
    }

    #[test]
    fn solves_positive_definite_systems_to_rounding() {
        for (n, seed) in [(1, 1), (2, 2), (9, 3), (40, 4), (150, 5)] {
            let (pattern, nz, dense) = random_matrix(n, seed, 0.5);
            let mut chol = SupernodalCholesky::new(&pattern).expect("symbolic");
            assert!(chol.factor(&nz), "n = {n}: positive definite");
            let mut rng = Rng(seed + 100);
            let b: Vec<f64> = (0..n).map(|_| rng.next() - 0.5).collect();
            let mut x = b.clone();
            assert!(chol.solve(&mut x));
            let residual = (0..n)
                .map(|i| {
                    let ax: f64 = (0..n).map(|j| dense[i * n + j] * x[j]).sum();
                    (ax - b[i]).abs()
                })
                .fold(0.0, f64::max);
            assert!(residual < 1e-12, "n = {n}: residual {residual:e}");
            // refactorized with other values on the same pattern: the same answer again
            let scaled: Vec<f64> = nz.iter().map(|v| 2.0 * v).collect();
            assert!(chol.factor(&scaled));
            let mut x2 = b.clone();
            assert!(chol.solve(&mut x2));
            for (a, c) in x.iter().zip(&x2) {
                assert!((a - 2.0 * c).abs() < 1e-12, "{a} vs 2 x {c}");
            }
        }
    }

    #[test]
    fn the_large_blocks_become_supernodes() {
        let (pattern, _, _) = random_matrix(150, 5, 0.5);
        let chol = SupernodalCholesky::new(&pattern).expect("symbolic");
        assert!(chol.supernodes() < 150, "{} supernodes", chol.supernodes());
        // every column belongs to the supernode whose range holds it
        for j in 0..150 {
            let s = chol.node_of(j);
            assert!(chol.sym.first[s] <= j && j < chol.sym.first[s + 1]);
        }
    }

    #[test]
    fn agrees_with_the_ldlt_test_across_shifts() {
        // the shift moves the smallest eigenvalue through 0 somewhere in the sweep: both
        // tests must say the same at every shift (none lands on the boundary to rounding)
        for seed in 1..6 {
            let (pattern, nz, _) = random_matrix(60, seed, 0.0);
            let mut chol = SupernodalCholesky::new(&pattern).expect("symbolic");
            let diag: Vec<usize> = (0..60).map(|j| pattern.colptr[j + 1] - 1).collect();
            let mut seen = (false, false);
            for k in 0..40 {
                let shift = -6.0 + 0.2937 * k as f64;
                let mut v = nz.clone();
                for &q in &diag {
                    v[q] -= 3.0 - shift;
                }
                let ours = chol.factor(&v);
                assert_eq!(ours, qdldl_pd(&pattern, &v), "seed {seed}, shift {shift}");
                if ours {
                    seen.0 = true;
                } else {
                    seen.1 = true;
                    let mut x = vec![1.0; 60];
                    assert!(!chol.solve(&mut x), "no solve after a failed factorization");
                }
            }
            assert!(
                seen.0 && seen.1,
                "seed {seed}: the sweep crosses the boundary"
            );
        }
    }

    #[test]
    fn rejects_non_finite_values_and_wrong_lengths() {
        let (pattern, mut nz, _) = random_matrix(20, 7, 0.5);
        let mut chol = SupernodalCholesky::new(&pattern).expect("symbolic");
        assert!(!chol.factor(&nz[1..]));
        nz[0] = f64::NAN;
        assert!(!chol.factor(&nz));
        let mut x = vec![0.0; 20];
        assert!(!chol.solve(&mut x));
    }
}
