//! The linear algebra tests' random numbers.

/// A deterministic pseudo-random generator (xorshift), so the tests need no crate.
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    /// Uniform in [0, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−1, 1).
    pub(crate) fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
    /// A random permutation of 0..n (Fisher-Yates).
    pub(crate) fn perm(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = ((self.next() * (i + 1) as f64) as usize).min(i);
            p.swap(i, j);
        }
        p
    }
}
