//! The symbolic analysis shared by the supernodal factorizations ([`SupernodalCholesky`],
//! [`SupernodalLdlt`]): the elimination order, the pattern of L (QDLDL's logical
//! factorization of the same pattern), its supernodes (fundamental, or relaxed) as dense
//! column-major panels, which earlier supernodes update each one, and where each input
//! entry goes.
//!
//! [`SupernodalCholesky`]: super::SupernodalCholesky
//! [`SupernodalLdlt`]: super::SupernodalLdlt

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

use super::sparse::CscPattern;

/// The supernodal structure of L for one pattern and elimination order.
#[derive(Debug, Clone)]
pub(super) struct Symbolic {
    /// First column of each supernode, then n.
    pub first: Vec<usize>,
    /// Rows of each supernode (its own columns first, then the rows below, ascending), by
    /// `rows_ptr`.
    pub rows_ptr: Vec<usize>,
    pub rows: Vec<usize>,
    /// Start of each supernode's panel in the values (column-major, leading dimension its
    /// row count), then the values' length.
    pub panel_ptr: Vec<usize>,
    /// Place in the values of each stored entry of the input pattern.
    pub slot: Vec<usize>,
    /// The supernodes that update each supernode with the position in their rows of their
    /// first row in it, by `update_ptr`.
    pub update_ptr: Vec<usize>,
    pub updates: Vec<(usize, usize)>,
    /// Ordering: `perm[new] = old`.
    pub perm: Vec<usize>,
    /// The largest update: rows × target columns (of its dense product), and target columns
    /// × source columns (of its source columns scaled by D, for the LDLᵀ); the most rows of
    /// a supernode.
    pub product_len: usize,
    pub scaled_len: usize,
    pub height_max: usize,
}

/// QDLDL's logical factorization of a square upper-triangle pattern in the order `perm`
/// (None: AMD), without dynamic regularization (so that a numeric refactorization of it
/// reports the true pivots): its ordering and the pattern of L. None when QDLDL rejects the
/// pattern.
pub(super) fn logical_factorisation(
    pattern: &CscPattern,
    perm: Option<Vec<usize>>,
) -> Option<QDLDLFactorisation> {
    let n = pattern.n;
    QDLDLFactorisation::new(
        &CscMatrix::new(
            n,
            n,
            pattern.colptr.clone(),
            pattern.rowval.clone(),
            vec![1.0; pattern.nnz()],
        ),
        Some(QDLDLSettings {
            logical: true,
            perm,
            regularize_enable: false,
            ..QDLDLSettings::default()
        }),
    )
    .ok()
}

impl Symbolic {
    /// The analysis of a square pattern that stores the upper triangle, in the order `perm`
    /// (`perm[new] = old`, a permutation of 0..n the caller has checked) or QDLDL's AMD
    /// order, with fundamental supernodes or, when `relax`, relaxed ones (see
    /// [`few_zeros`]). None when QDLDL rejects the pattern.
    pub fn new(pattern: &CscPattern, perm: Option<Vec<usize>>, relax: bool) -> Option<Self> {
        let n = pattern.n;
        if pattern.m != n {
            return None;
        }
        let logical = logical_factorisation(pattern, perm)?;
        let perm = logical.perm.clone();
        let l = &logical.L;
        let col_rows = |j: usize| &l.rowval[l.colptr[j]..l.colptr[j + 1]];
        // fundamental supernodes: column j + 1 joins column j's when j's rows are j + 1 and
        // then exactly j + 1's rows; relaxed, also when j + 1 is j's parent (so j's rows
        // below j + 1 are some of j + 1's) and the zeros stored are few enough
        let mut first = vec![0];
        let mut entries = 0;
        for j in 0..n.saturating_sub(1) {
            let (a, b) = (col_rows(j), col_rows(j + 1));
            let f = first[first.len() - 1];
            entries += a.len() + 1;
            let chain = a.first() == Some(&(j + 1));
            let nested = chain && a[1..] == *b;
            if !(nested || relax && chain && few_zeros(j + 2 - f, b.len(), entries + b.len() + 1)) {
                first.push(j + 1);
                entries = 0;
            }
        }
        if n > 0 {
            first.push(n);
        }
        let nodes = first.len() - 1;
        let mut column_node = vec![0; n];
        let (mut rows_ptr, mut rows, mut panel_ptr) = (vec![0], Vec::new(), vec![0]);
        for s in 0..nodes {
            let (f, e) = (first[s], first[s + 1]);
            column_node[f..e].iter_mut().for_each(|c| *c = s);
            rows.extend(f..e);
            rows.extend_from_slice(col_rows(e - 1));
            rows_ptr.push(rows.len());
            let height = rows_ptr[s + 1] - rows_ptr[s];
            panel_ptr.push(panel_ptr[s] + height * (e - f));
        }
        // who updates whom: the rows of d below its own columns, grouped by supernode
        let mut lists: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes];
        let (mut product_len, mut scaled_len) = (0, 0);
        for d in 0..nodes {
            let rd = &rows[rows_ptr[d]..rows_ptr[d + 1]];
            let width = first[d + 1] - first[d];
            let mut p = width;
            while p < rd.len() {
                let t = column_node[rd[p]];
                let end = p + rd[p..].partition_point(|&r| r < first[t + 1]);
                product_len = product_len.max((rd.len() - p) * (end - p));
                scaled_len = scaled_len.max((end - p) * width);
                lists[t].push((d, p));
                p = end;
            }
        }
        let mut update_ptr = vec![0];
        let mut updates = Vec::new();
        for list in lists {
            updates.extend(list);
            update_ptr.push(updates.len());
        }
        // where each input entry goes: (i, j) upper, i ≤ j, is (max, min) of the permuted
        // indices in the lower triangle
        let mut inverse = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            inverse[old] = new;
        }
        let mut slot = vec![0; pattern.nnz()];
        for j in 0..n {
            for q in pattern.colptr[j]..pattern.colptr[j + 1] {
                let (a, b) = (inverse[pattern.rowval[q]], inverse[j]);
                let (row, col) = (a.max(b), a.min(b));
                let s = column_node[col];
                let rs = &rows[rows_ptr[s]..rows_ptr[s + 1]];
                let pos = rs.binary_search(&row).ok()?;
                slot[q] = panel_ptr[s] + (col - first[s]) * rs.len() + pos;
            }
        }
        Some(Self {
            first,
            rows,
            panel_ptr,
            slot,
            update_ptr,
            updates,
            perm,
            product_len,
            scaled_len,
            height_max: (0..nodes)
                .map(|s| rows_ptr[s + 1] - rows_ptr[s])
                .max()
                .unwrap_or(0),
            rows_ptr,
        })
    }

    /// Supernodes.
    pub fn nodes(&self) -> usize {
        self.first.len() - 1
    }

    /// Columns of supernode `s`.
    pub fn width(&self, s: usize) -> usize {
        self.first[s + 1] - self.first[s]
    }

    /// Rows of supernode `s`.
    pub fn rows_of(&self, s: usize) -> &[usize] {
        &self.rows[self.rows_ptr[s]..self.rows_ptr[s + 1]]
    }

    /// Entries of L strictly below the diagonal that the panels store.
    pub fn factor_nnz(&self) -> usize {
        (0..self.nodes())
            .map(|s| {
                let (h, w) = (self.rows_ptr[s + 1] - self.rows_ptr[s], self.width(s));
                h * w - w * (w + 1) / 2
            })
            .sum()
    }
}

/// Whether a relaxed supernode of `width` columns, the last with `below` rows below it, that
/// holds `entries` entries of L (diagonal included) stores few enough zeros: CHOLMOD's
/// default rule (any of up to 4 columns, up to 16 with less than 80 % zeros, up to 48 with
/// less than 10 %, any with less than 5 %). Its panel has `width + below` rows; the zeros
/// it stores cost multiply-adds, while wider panels turn the scattered updates of narrow
/// ones into dense products.
fn few_zeros(width: usize, below: usize, entries: usize) -> bool {
    let stored = width * (width + below) - width * (width - 1) / 2;
    let zeros = (stored - entries) as f64 / stored as f64;
    width <= 4 || (width <= 16 && zeros < 0.8) || (width <= 48 && zeros < 0.1) || zeros < 0.05
}
