//! Sensor noise: the measured state the PD corrector steers on.
//!
//! ```text
//! measured = ( x + σ_p n₁, y + σ_p n₂, ψ + σ_ψ n₃, u + σ_v n₄, v + σ_v n₅, r + σ_r n₆ )
//! ```
//!
//! with n₁ … n₆ independent standard normal numbers drawn anew at every step, in that
//! order, from one [`SplitMix64`] stream started once per run from [`SensorNoise::seed`]
//! ([`SplitMix64::normal`]: two uniform draws per number, twelve per step). All six are
//! drawn whenever any σ is above zero, so the noise on one component does not depend on
//! which others are switched on; a component with σ = 0 is measured exactly (the true
//! value plus 0). The measured heading is not wrapped: the PD corrector wraps the heading
//! error. When every σ is zero nothing is drawn and the measured state is the true state.

use model::rng::SplitMix64;
use model::{SimSpec, State};

/// Standard deviations of the zero-mean Gaussian measurement noise the PD tracker sees, and
/// the seed of its random stream (see the [module docs](self)).
///
/// The default is all zero: exact measurements.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// On x and on y (each, independent), m.
    pub position_m: f64,
    /// On the heading ψ, rad.
    pub heading_rad: f64,
    /// On the surge u and on the sway v (each, independent), m/s.
    pub velocity_mps: f64,
    /// On the yaw rate r, rad/s.
    pub yaw_rate_radps: f64,
    /// Seed of the random stream: the same seed gives the same noise, bit for bit.
    pub seed: u64,
}

impl SensorNoise {
    /// The noise of a scenario's `[sim]` table (`sim.noise_position_m`,
    /// `sim.noise_heading_rad`, `sim.noise_velocity_mps`, `sim.noise_yaw_rate_radps`,
    /// `sim.noise_seed`).
    pub fn from_spec(sim: &SimSpec) -> Self {
        Self {
            position_m: sim.noise_position_m,
            heading_rad: sim.noise_heading_rad,
            velocity_mps: sim.noise_velocity_mps,
            yaw_rate_radps: sim.noise_yaw_rate_radps,
            seed: sim.noise_seed,
        }
    }

    /// True when every standard deviation is zero (whatever the seed): the tracker
    /// measures the exact state and draws no random numbers.
    pub fn is_zero(&self) -> bool {
        self.sigmas().iter().all(|&s| s == 0.0)
    }

    /// The standard deviation of each state component (x m, y m, ψ rad, u m/s, v m/s,
    /// r rad/s).
    pub fn sigmas(&self) -> State {
        let (p, h, v, r) = (
            self.position_m,
            self.heading_rad,
            self.velocity_mps,
            self.yaw_rate_radps,
        );
        [p, p, h, v, v, r]
    }
}

/// The measurement of one run: the noise's standard deviations and its random stream,
/// created once per run; `None` when the noise is zero.
#[derive(Debug, Clone)]
pub(crate) struct Sensor {
    noisy: Option<(State, SplitMix64)>,
}

impl Sensor {
    /// A sensor for one run with `noise`.
    pub(crate) fn new(noise: &SensorNoise) -> Self {
        let noisy = (!noise.is_zero()).then(|| (noise.sigmas(), SplitMix64::new(noise.seed)));
        Self { noisy }
    }

    /// The measured state of the true `state`, with a fresh draw of the noise.
    pub(crate) fn measure(&mut self, state: &State) -> State {
        match &mut self.noisy {
            None => *state,
            Some((sigmas, rng)) => {
                let mut measured = *state;
                for (m, s) in measured.iter_mut().zip(sigmas.iter()) {
                    *m += s * rng.normal();
                }
                measured
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(p: f64, h: f64, v: f64, r: f64, seed: u64) -> SensorNoise {
        SensorNoise {
            position_m: p,
            heading_rad: h,
            velocity_mps: v,
            yaw_rate_radps: r,
            seed,
        }
    }

    #[test]
    fn zero_noise_is_the_exact_state_and_draws_nothing() {
        assert!(SensorNoise::default().is_zero());
        assert!(
            noise(0.0, 0.0, 0.0, 0.0, 99).is_zero(),
            "the seed alone is no noise"
        );
        let mut sensor = Sensor::new(&noise(0.0, 0.0, 0.0, 0.0, 99));
        assert!(sensor.noisy.is_none());
        let x = [1.0, -2.0, 3.0, 0.5, -0.25, 0.125];
        for _ in 0..3 {
            assert_eq!(sensor.measure(&x).map(f64::to_bits), x.map(f64::to_bits));
        }
        for n in [
            noise(1e-300, 0.0, 0.0, 0.0, 0),
            noise(0.0, 0.1, 0.0, 0.0, 0),
            noise(0.0, 0.0, 0.1, 0.0, 0),
            noise(0.0, 0.0, 0.0, 0.1, 0),
        ] {
            assert!(!n.is_zero(), "{n:?}");
        }
    }

    #[test]
    fn sigmas_map_to_the_state_components() {
        let n = noise(1.0, 2.0, 3.0, 4.0, 0);
        assert_eq!(
            n.sigmas().map(f64::to_bits),
            [1.0, 1.0, 2.0, 3.0, 3.0, 4.0].map(f64::to_bits)
        );
        let mut spec = SimSpec {
            noise_position_m: 0.5,
            noise_heading_rad: 0.25,
            noise_velocity_mps: 0.125,
            noise_yaw_rate_radps: 0.0625,
            ..SimSpec::default()
        };
        spec.noise_seed = 17;
        assert_eq!(
            SensorNoise::from_spec(&spec),
            noise(0.5, 0.25, 0.125, 0.0625, 17)
        );
        assert_eq!(
            SensorNoise::from_spec(&SimSpec::default()),
            SensorNoise::default()
        );
    }

    #[test]
    fn each_component_gets_its_own_normal_in_order() {
        let n = noise(2.0, 3.0, 5.0, 7.0, 11);
        let x = [10.0, 20.0, 0.5, 1.0, -1.0, 0.1];
        let mut sensor = Sensor::new(&n);
        let mut rng = SplitMix64::new(11);
        for _step in 0..5 {
            let got = sensor.measure(&x);
            let sigmas = n.sigmas();
            let want: State = std::array::from_fn(|i| x[i] + sigmas[i] * rng.normal());
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        }
    }

    #[test]
    fn a_component_without_noise_is_exact_and_the_others_keep_their_stream() {
        let x = [10.0, 20.0, 0.5, 1.0, -1.0, 0.1];
        let mut only_pos = Sensor::new(&noise(0.3, 0.0, 0.0, 0.0, 5));
        let mut all = Sensor::new(&noise(0.3, 0.1, 0.1, 0.1, 5));
        for _ in 0..100 {
            let a = only_pos.measure(&x);
            let b = all.measure(&x);
            for i in 2..6 {
                assert_eq!(a[i].to_bits(), x[i].to_bits(), "component {i}");
            }
            assert_ne!(a[0].to_bits(), x[0].to_bits());
            assert_eq!(a[0].to_bits(), b[0].to_bits());
            assert_eq!(a[1].to_bits(), b[1].to_bits());
        }
    }

    #[test]
    fn the_measurement_error_has_the_given_standard_deviation() {
        let n = noise(0.05, 0.02, 0.1, 0.3, 2024);
        let x = [3.0, -4.0, 1.0, 0.5, 0.0, -0.1];
        let mut sensor = Sensor::new(&n);
        let samples = 20_000;
        let errors: Vec<State> = (0..samples)
            .map(|_| {
                let m = sensor.measure(&x);
                std::array::from_fn(|i| m[i] - x[i])
            })
            .collect();
        for (i, sigma) in n.sigmas().iter().enumerate() {
            // the standardized error: mean 0, standard deviation 1
            let z: Vec<f64> = errors.iter().map(|e| e[i] / sigma).collect();
            let mean = z.iter().sum::<f64>() / samples as f64;
            let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (samples - 1) as f64;
            assert!(mean.abs() < 0.03, "component {i}: mean {mean}");
            assert!(
                (var.sqrt() - 1.0).abs() < 0.03,
                "component {i}: std {}",
                var.sqrt()
            );
        }
        // the components are independent: x and y errors uncorrelated
        let cov = errors.iter().map(|e| e[0] * e[1]).sum::<f64>() / samples as f64;
        let rho = cov / (n.position_m * n.position_m);
        assert!(rho.abs() < 0.03, "corr(x, y) = {rho}");
    }
}
