//! Sensor noise: PD steers on a noisy measurement, the record and the metrics stay true.

use model::rng::SplitMix64;
use model::{AuvModel, State, TrackerSpec, Trajectory};
use tracker::pd::{pd_demand, saturate};
use tracker::{
    Clearance, Mode, NoObstacles, PlanReference, SensorNoise, TrackError, TrackResult, TrackSample,
    TrackSettings, track,
};

use crate::plants::{Rk4Plant, START, ScriptedPlant, rest_to_rest_plan};

/// Every bit of a run's samples (times, states, references, thrust, saturation, errors,
/// clearances), for exact comparisons.
fn sample_bits(r: &TrackResult) -> Vec<Vec<u64>> {
    r.samples
        .iter()
        .map(|s: &TrackSample| {
            let mut v = vec![s.t_s.to_bits()];
            v.extend(s.state.map(f64::to_bits));
            v.extend(s.reference.map(f64::to_bits));
            v.extend(s.thrust.map(f64::to_bits));
            v.extend(s.saturated.map(u64::from));
            v.push(s.cross_track_m.to_bits());
            v.push(s.along_track_m.to_bits());
            v.extend(s.clearance_m.iter().map(|c| c.to_bits()));
            v
        })
        .collect()
}

fn noise(position_m: f64, seed: u64) -> SensorNoise {
    SensorNoise {
        position_m,
        heading_rad: 0.01,
        velocity_mps: 0.01,
        yaw_rate_radps: 0.005,
        seed,
    }
}

fn with_noise(noise: SensorNoise) -> TrackSettings {
    TrackSettings {
        noise,
        ..TrackSettings::default()
    }
}

/// `plan` flown on the nominal RK4 plant from the paper's start.
fn fly(plan: &Trajectory, mode: Mode, settings: &TrackSettings) -> TrackResult {
    let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
    track(&mut plant, plan, mode, settings, &NoObstacles).unwrap()
}

/// A 120 s rest-to-rest plan from the paper's start to its goal.
fn plan() -> Trajectory {
    rest_to_rest_plan(&AuvModel::default(), 120.0, 0.05)
}

#[test]
fn zero_noise_is_the_run_without_noise_bit_for_bit() {
    let plan = plan();
    let exact = TrackSettings::default();
    assert!(exact.noise.is_zero());
    // a seed alone is no noise: nothing is drawn, the corrector sees the true state
    let seeded = with_noise(SensorNoise {
        seed: 987_654_321,
        ..SensorNoise::default()
    });
    for mode in Mode::ALL {
        let a = fly(&plan, mode, &exact);
        let b = fly(&plan, mode, &seeded);
        assert_eq!(sample_bits(&a), sample_bits(&b), "{mode}");
        assert_eq!(a.metrics, b.metrics, "{mode}");
    }
}

#[test]
fn the_same_seed_repeats_a_noisy_run_and_another_seed_changes_it() {
    let plan = plan();
    let a = fly(&plan, Mode::Pd, &with_noise(noise(0.05, 1)));
    let b = fly(&plan, Mode::Pd, &with_noise(noise(0.05, 1)));
    assert_eq!(sample_bits(&a), sample_bits(&b), "same seed, same run");
    let c = fly(&plan, Mode::Pd, &with_noise(noise(0.05, 2)));
    assert_ne!(
        sample_bits(&a),
        sample_bits(&c),
        "another seed, another run"
    );
    let exact = fly(&plan, Mode::Pd, &TrackSettings::default());
    assert_ne!(
        sample_bits(&a),
        sample_bits(&exact),
        "noise changes the PD run"
    );
    // the first command already reads a noisy state; the first state is the plant's
    assert_eq!(
        a.samples[0].state.map(f64::to_bits),
        START.map(f64::to_bits)
    );
    assert_ne!(
        a.samples[0].thrust.map(f64::to_bits),
        exact.samples[0].thrust.map(f64::to_bits)
    );
}

#[test]
fn open_loop_ignores_the_noise() {
    let plan = plan();
    let exact = fly(&plan, Mode::OpenLoop, &TrackSettings::default());
    for n in [noise(0.05, 1), noise(5.0, 7)] {
        let noisy = fly(&plan, Mode::OpenLoop, &with_noise(n));
        assert_eq!(sample_bits(&exact), sample_bits(&noisy), "{n:?}");
        assert_eq!(exact.metrics, noisy.metrics);
    }
}

/// A clearance that reports the x coordinate it was handed, so the test sees which state
/// the clearances were computed from.
struct XProbe;

impl Clearance for XProbe {
    fn clearances_m(&self, _t_s: f64, state: &State) -> Vec<f64> {
        vec![state[0]]
    }
}

#[test]
fn the_record_is_the_plants_true_state_and_the_command_reads_the_measurement() {
    // a plant on a known circle that ignores thrust; the plan is that circle too
    let script = |t: f64| -> State {
        [
            5.0 * (0.1 * t).cos(),
            5.0 * (0.1 * t).sin(),
            0.1 * t + 1.5,
            0.5,
            0.0,
            0.1,
        ]
    };
    let dt = 0.05;
    let t_s: Vec<f64> = (0..=200).map(|k| k as f64 * dt).collect();
    let plan = Trajectory {
        states: t_s.iter().map(|&t| script(t)).collect(),
        controls: vec![[1.0, -2.0, 0.5]; t_s.len()],
        t_s,
    };
    let n = SensorNoise {
        position_m: 0.3,
        heading_rad: 0.2,
        velocity_mps: 0.1,
        yaw_rate_radps: 0.05,
        seed: 31,
    };
    let settings = with_noise(n);
    let mut plant = ScriptedPlant::new(script, dt);
    let run = track(&mut plant, &plan, Mode::Pd, &settings, &XProbe).unwrap();
    assert_eq!(run.samples.len(), 201);
    // the commands the tracker gave: PD on true state + sigma * the seed's normals in order
    let reference = PlanReference::new(&plan).unwrap();
    let mut rng = SplitMix64::new(n.seed);
    let sigmas = n.sigmas();
    for (k, s) in run.samples.iter().enumerate() {
        let t = k as f64 * dt;
        let truth = script(t);
        assert_eq!(
            s.state.map(f64::to_bits),
            truth.map(f64::to_bits),
            "step {k}"
        );
        assert_eq!(s.clearance_m.len(), 1);
        assert_eq!(
            s.clearance_m[0].to_bits(),
            truth[0].to_bits(),
            "clearance of the true state"
        );
        assert!(
            s.cross_track_m < 0.02,
            "the true state is on the path: {}",
            s.cross_track_m
        );
        let measured: State = std::array::from_fn(|i| truth[i] + sigmas[i] * rng.normal());
        let ff = reference.feedforward(s.t_s, dt);
        let demand = pd_demand(&settings.gains, &measured, &s.reference, &ff);
        let (want, _) = saturate(&demand, &settings.thrust_lb, &settings.thrust_ub);
        assert_eq!(
            s.thrust.map(f64::to_bits),
            want.map(f64::to_bits),
            "step {k}"
        );
        if k < 200 {
            assert_eq!(
                plant.thrust_log[k].map(f64::to_bits),
                want.map(f64::to_bits)
            );
        }
    }
    // the metrics are those of the true path: the plant sits on the plan
    assert!(run.metrics.at_final.pos_err_m < 1e-9, "{}", run.metrics);
    assert!(run.metrics.max_cross_track_m < 0.02, "{}", run.metrics);
}

/// Standard deviation and mean of a sample.
fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn the_corrector_sees_noise_of_the_given_standard_deviation() {
    // hold a pose at rest on a plant that sits exactly there: every correction is the
    // measurement error times a unit gain, and the thrust bounds are out of reach
    let pose: State = [2.0, -1.0, 0.7, 0.0, 0.0, 0.0];
    let steps = 20_000;
    let dt = 0.01;
    let plan = Trajectory {
        t_s: vec![0.0, steps as f64 * dt],
        states: vec![pose; 2],
        controls: vec![[0.0; 3]; 2],
    };
    let n = SensorNoise {
        position_m: 0.05,
        heading_rad: 0.02,
        velocity_mps: 0.1,
        yaw_rate_radps: 0.3,
        seed: 4242,
    };
    let channel_sigmas = |gains: TrackerSpec| {
        let settings = TrackSettings {
            gains,
            thrust_lb: [-1e6; 3],
            thrust_ub: [1e6; 3],
            noise: n,
            ..TrackSettings::default()
        };
        let mut plant = ScriptedPlant::new(|_| pose, dt);
        let run = track(&mut plant, &plan, Mode::Pd, &settings, &NoObstacles).unwrap();
        assert_eq!(run.samples.len(), steps + 1);
        [0, 1, 2].map(|i| {
            let xs: Vec<f64> = run.samples.iter().map(|s| s.thrust[i]).collect();
            mean_std(&xs)
        })
    };
    // pose gains 1: T = (R(−ψ_m)·(−σ_p n_xy), −σ_ψ n_ψ), a rotated isotropic pair keeps σ_p
    let pose_only = channel_sigmas(TrackerSpec {
        kp: [1.0; 3],
        kd: [0.0; 3],
    });
    // velocity gains 1: T = −(σ_v n_u, σ_v n_v, σ_r n_r)
    let vel_only = channel_sigmas(TrackerSpec {
        kp: [0.0; 3],
        kd: [1.0; 3],
    });
    let want_pose = [n.position_m, n.position_m, n.heading_rad];
    let want_vel = [n.velocity_mps, n.velocity_mps, n.yaw_rate_radps];
    for (got, want) in [(pose_only, want_pose), (vel_only, want_vel)] {
        for i in 0..3 {
            let (mean, std) = got[i];
            // standardized: mean within 0.03 of 0, standard deviation within 0.03 of 1
            assert!((mean / want[i]).abs() < 0.03, "channel {i}: mean {mean}");
            assert!(
                (std / want[i] - 1.0).abs() < 0.03,
                "channel {i}: std {std} vs {}",
                want[i]
            );
        }
    }
}

#[test]
fn pd_with_position_noise_still_arrives() {
    // the rest-to-rest plan of the paper's start and goal on a mismatched, pushed plant
    let plan = rest_to_rest_plan(&AuvModel::default(), 160.0, 0.05);
    let settings = TrackSettings {
        noise: SensorNoise {
            position_m: 0.05,
            ..SensorNoise::default()
        },
        ..TrackSettings::default()
    }
    .with_settle_s(10.0);
    let exact = TrackSettings::default().with_settle_s(10.0);
    let model = AuvModel::new(model::VehicleParams::default().with_hydro_scaled(1.3));
    let fly_on = |s: &TrackSettings, seed_offset: u64| {
        let s = TrackSettings {
            noise: SensorNoise {
                seed: s.noise.seed + seed_offset,
                ..s.noise
            },
            ..*s
        };
        let mut plant = Rk4Plant::new(model, START, 0.01).with_force([3.0, -4.0]);
        track(&mut plant, &plan, Mode::Pd, &s, &NoObstacles).unwrap()
    };
    let base = fly_on(&exact, 0).metrics;
    for seed in 0..5 {
        let m = fly_on(&settings, seed).metrics;
        eprintln!(
            "seed {seed}: final {:.4} m, settled {:.4} m, max cross-track {:.4} m (exact: {:.4}, {:.4}, {:.4})",
            m.at_final.pos_err_m,
            m.terminal().pos_err_m,
            m.max_cross_track_m,
            base.at_final.pos_err_m,
            base.terminal().pos_err_m,
            base.max_cross_track_m
        );
        // measured: 0.026-0.032 m at the final time, 0.029-0.033 m after settling, 0.034-0.035 m
        // max cross-track (exact measurements: 0.030, 0.030, 0.030; the steady push costs
        // the PD its 3 cm); bounds about twice that
        assert!(m.at_final.pos_err_m < 0.06, "seed {seed}: {m}");
        assert!(m.terminal().pos_err_m < 0.06, "seed {seed}: {m}");
        assert!(m.max_cross_track_m < 0.07, "seed {seed}: {m}");
    }
}

#[test]
fn bad_noise_settings_are_rejected_naming_the_field() {
    let plan = plan();
    let d = TrackSettings::default();
    for (field, n) in [
        (
            "noise.position_m",
            SensorNoise {
                position_m: -0.1,
                ..SensorNoise::default()
            },
        ),
        (
            "noise.heading_rad",
            SensorNoise {
                heading_rad: f64::NAN,
                ..SensorNoise::default()
            },
        ),
        (
            "noise.velocity_mps",
            SensorNoise {
                velocity_mps: f64::INFINITY,
                ..SensorNoise::default()
            },
        ),
        (
            "noise.yaw_rate_radps",
            SensorNoise {
                yaw_rate_radps: -1e-12,
                ..SensorNoise::default()
            },
        ),
    ] {
        let s = TrackSettings { noise: n, ..d };
        assert!(
            matches!(
                s.validate(),
                Err(TrackError::InvalidSettings { field: f, .. }) if f == field
            ),
            "{field}"
        );
        // the open loop ignores the noise, but the settings are still checked
        for mode in Mode::ALL {
            let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
            match track(&mut plant, &plan, mode, &s, &NoObstacles) {
                Err(TrackError::InvalidSettings { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected InvalidSettings, got {:?}", other.err()),
            }
        }
    }
    assert!(
        TrackSettings {
            noise: noise(1.0, 3),
            ..d
        }
        .validate()
        .is_ok()
    );
}

#[test]
fn from_scenario_takes_the_noise_of_the_sim_table() {
    let mut sc = model::Scenario::paper();
    assert!(TrackSettings::from_scenario(&sc).noise.is_zero());
    sc.sim.noise_position_m = 0.05;
    sc.sim.noise_heading_rad = 0.02;
    sc.sim.noise_velocity_mps = 0.03;
    sc.sim.noise_yaw_rate_radps = 0.04;
    sc.sim.noise_seed = 77;
    let n = TrackSettings::from_scenario(&sc).noise;
    assert_eq!(
        n,
        SensorNoise {
            position_m: 0.05,
            heading_rad: 0.02,
            velocity_mps: 0.03,
            yaw_rate_radps: 0.04,
            seed: 77,
        }
    );
    assert_eq!(
        n.sigmas().map(f64::to_bits),
        [0.05, 0.05, 0.02, 0.03, 0.03, 0.04].map(f64::to_bits)
    );
}
