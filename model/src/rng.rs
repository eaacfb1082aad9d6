//! A small, seeded random-number generator shared by the workspace: the obstacle fields of
//! `auv bench`, the random scenarios of the safety campaign and the sensor noise of the
//! tracker all draw from [`SplitMix64`], so every run is reproducible from its seed without
//! a random-number dependency.

/// The splitmix64 generator (Steele, Lea and Flood 2014; the seeding generator of the
/// xoshiro family): a 64-bit state advanced by a constant, then mixed. Small, fast and
/// fully determined by its seed, which is all a reproducible benchmark needs (it is not
/// cryptographic).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A standard normal number (mean 0, variance 1) by the Box–Muller transform:
    /// `sqrt(−2 ln u1) · cos(2π u2)` with `u1 = 1 − next_f64()` in (0, 1] (so the logarithm
    /// is finite) and `u2 = next_f64()`.
    ///
    /// Every call takes exactly two [`SplitMix64::next_f64`] draws and returns one normal
    /// number; the transform's second value, `sqrt(−2 ln u1) · sin(2π u2)`, is discarded,
    /// so the stream stays a plain function of the call count (no cached state). The result
    /// is finite: its magnitude is at most `sqrt(2 · 53 ln 2)` ≈ 8.57.
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // first outputs of the reference implementation for seed 1234567
        let mut r = SplitMix64::new(1_234_567);
        let got: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            got,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423
            ]
        );
        let mut r = SplitMix64::new(7);
        for _ in 0..1000 {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x), "{x}");
        }
    }

    #[test]
    fn normal_has_mean_zero_and_unit_standard_deviation() {
        for seed in [0, 1, 42, u64::MAX] {
            let mut r = SplitMix64::new(seed);
            let n = 20_000;
            let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
            assert!(
                xs.iter().all(|x| x.is_finite() && x.abs() < 8.6),
                "seed {seed}"
            );
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let std = var.sqrt();
            assert!(mean.abs() < 0.03, "seed {seed}: mean {mean}");
            assert!((std - 1.0).abs() < 0.03, "seed {seed}: std {std}");
            // a symmetric, bell-shaped distribution: about 68.3 % within one sigma
            let within = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
            assert!((within - 0.6827).abs() < 0.015, "seed {seed}: {within}");
        }
    }

    #[test]
    fn normal_takes_two_uniform_draws_per_call() {
        let mut a = SplitMix64::new(9);
        let mut b = SplitMix64::new(9);
        a.normal();
        b.next_f64();
        b.next_f64();
        assert_eq!(a, b, "one normal advances the state by two draws");
        // and the value is the Box–Muller cosine branch of those two draws
        let mut c = SplitMix64::new(9);
        let (u1, u2) = (1.0 - c.next_f64(), c.next_f64());
        let want = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        assert_eq!(SplitMix64::new(9).normal().to_bits(), want.to_bits());
    }
}
