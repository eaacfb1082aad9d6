//! The symbolic analysis shared by the supernodal factorizations ([`SupernodalCholesky`],
//! [`SupernodalLdlt`]): the elimination order, the pattern of L (QDLDL's logical
//! factorization of the same pattern), its fundamental supernodes as dense column-major
//! panels, which earlier supernodes update each one, and where each input entry goes.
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
    /// Ordering: `perm[new] = old` (for the tests' solves).
    #[cfg(test)]
    pub perm: Vec<usize>,
    /// The largest update: rows × target columns (of its dense product).
    pub product_len: usize,
}

impl Symbolic {
    /// The analysis of a square pattern that stores the upper triangle, in the order `perm`
    /// (`perm[new] = old`, a permutation of 0..n the caller has checked) or QDLDL's AMD
    /// order. None when QDLDL rejects the pattern.
    pub fn new(pattern: &CscPattern, perm: Option<Vec<usize>>) -> Option<Self> {
        let n = pattern.n;
        if pattern.m != n {
            return None;
        }
        let logical = QDLDLFactorisation::new(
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
                ..QDLDLSettings::default()
            }),
        )
        .ok()?;
        let perm = logical.perm.clone();
        let l = &logical.L;
        let col_rows = |j: usize| &l.rowval[l.colptr[j]..l.colptr[j + 1]];
        // fundamental supernodes: column j + 1 joins column j's when j's rows are j + 1 and
        // then exactly j + 1's rows
        let mut first = vec![0];
        for j in 0..n.saturating_sub(1) {
            let (a, b) = (col_rows(j), col_rows(j + 1));
            let nested = a.first() == Some(&(j + 1)) && a[1..] == *b;
            if !nested {
                first.push(j + 1);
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
            rows.push(f);
            rows.extend_from_slice(col_rows(f));
            rows_ptr.push(rows.len());
            let height = rows_ptr[s + 1] - rows_ptr[s];
            panel_ptr.push(panel_ptr[s] + height * (e - f));
        }
        // who updates whom: the rows of d below its own columns, grouped by supernode
        let mut lists: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes];
        let mut product_len = 0;
        for d in 0..nodes {
            let rd = &rows[rows_ptr[d]..rows_ptr[d + 1]];
            let width = first[d + 1] - first[d];
            let mut p = width;
            while p < rd.len() {
                let t = column_node[rd[p]];
                let end = p + rd[p..].partition_point(|&r| r < first[t + 1]);
                product_len = product_len.max((rd.len() - p) * (end - p));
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
            rows_ptr,
            rows,
            panel_ptr,
            slot,
            update_ptr,
            updates,
            #[cfg(test)]
            perm,
            product_len,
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
}
