//! Linear algebra below the solvers: sparse patterns, small dense kernels and the sparse
//! Cholesky and LDLᵀ factorizations. Nothing here knows of a QP or of the SQP; `qp` and
//! `sqp` build on it.
//!
//! - [`CscPattern`]: compressed sparse column patterns with a fixed slot per entry, so the
//!   solvers assemble values in place each iteration.
//! - [`jacobi_eigen`]: symmetric eigen-decomposition of small dense matrices (the inertia of
//!   the active-set shortcut's capacitance matrix).
//! - [`lu_factor`], [`lu_solve`]: dense LU with partial pivoting of that capacitance matrix.
//! - [`SupernodalCholesky`] and [`PdTest`]: the supernodal sparse Cholesky factorization and
//!   the positive-definiteness test built on it.
//! - [`SupernodalLdlt`] and [`QdldlLdlt`]: the supernodal sparse LDLᵀ factorization of a
//!   symmetric indefinite (KKT) matrix with its [`Inertia`], in an AMD or a given
//!   [`Ordering`], sharing the Cholesky's symbolic analysis; and the same interface over
//!   QDLDL, the reference and a fallback.

mod eigen;
mod ldlt;
mod lu;
mod pd_test;
mod sparse;
mod supernodal;
mod symbolic;
#[cfg(test)]
mod test_rng;

pub use eigen::jacobi_eigen;
pub use ldlt::{Inertia, Ordering, QdldlLdlt, SupernodalLdlt};
pub use lu::{lu_factor, lu_solve};
pub use pd_test::PdTest;
pub use sparse::CscPattern;
pub use supernodal::SupernodalCholesky;
