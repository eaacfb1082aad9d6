//! The study behind the default gains, kept runnable: PD with gains ω² m, 2ζω m − d for
//! several ω on smooth and bang-bang plans, nominal and mismatched plants. Run with
//! `cargo test -p tracker --test main gain_study -- --ignored --nocapture`.

use model::{AuvModel, TrackerSpec, VehicleParams};
use tracker::{Mode, NoObstacles, TrackSettings, track};

use crate::plants::{Rk4Plant, START, bang_bang_plan, rest_to_rest_plan};

fn gains(w: [f64; 3], z: [f64; 3]) -> TrackerSpec {
    let p = VehicleParams::default();
    let m = [p.m_u(), p.m_v(), p.m_r()];
    let d = [-p.x_u, -p.y_v, -p.n_r];
    TrackerSpec {
        kp: [0, 1, 2].map(|i| m[i] * w[i] * w[i]),
        kd: [0, 1, 2].map(|i| (2.0 * z[i] * w[i] * m[i] - d[i]).max(0.0)),
    }
}

#[test]
#[ignore]
fn smooth_plans() {
    let nominal = AuvModel::default();
    for t_end in [120.0, 160.0] {
        let plan = rest_to_rest_plan(&nominal, t_end, 0.05);
        let tmax = plan.controls.iter().map(|c| c[0]).fold(f64::MIN, f64::max);
        println!("plan T = {t_end}: max Tu {tmax:.1}");
        for (label, g) in [
            ("current default", TrackerSpec::default()),
            ("w0.5 z0.9", gains([0.5; 3], [0.9; 3])),
            ("w0.6 z0.9", gains([0.6; 3], [0.9; 3])),
            ("w0.8 z0.9", gains([0.8; 3], [0.9; 3])),
            ("w1.0 z0.9", gains([1.0; 3], [0.9; 3])),
            ("w0.8 z1.0", gains([0.8; 3], [1.0; 3])),
        ] {
            for (case, scale, force) in [
                ("1.3x", 1.3, [0.0, 0.0]),
                ("0.7x", 0.7, [0.0, 0.0]),
                ("F5N", 1.0, [3.0, -4.0]),
            ] {
                let model = AuvModel::new(VehicleParams::default().with_hydro_scaled(scale));
                let settings = TrackSettings {
                    gains: g,
                    ..TrackSettings::default()
                };
                for mode in [Mode::OpenLoop, Mode::Pd] {
                    if mode == Mode::OpenLoop && label != "current default" {
                        continue;
                    }
                    let mut plant = Rk4Plant::new(model, START, 0.01).with_force(force);
                    let r = track(&mut plant, &plan, mode, &settings, &NoObstacles).unwrap();
                    let m = &r.metrics;
                    println!(
                        "  {label:16} {case:5} {mode:9}: term {:.4} m {:.4} rad, xt rms {:.4} max {:.4}, pos max {:.4}, sat {:.3}, E {:.0}/{:.0}",
                        m.at_final.pos_err_m,
                        m.at_final.heading_err_rad,
                        m.rms_cross_track_m,
                        m.max_cross_track_m,
                        m.max_pos_err_m,
                        m.saturation_fraction,
                        m.energy_used,
                        m.energy_planned
                    );
                }
            }
        }
    }
}

#[test]
#[ignore]
fn bang_bang_plans() {
    let nominal = AuvModel::default();
    let plan = bang_bang_plan(&nominal, 40.0);
    let last = plan.states[plan.len() - 1];
    println!("bang-bang plan: tf {:.2}, final {:?}", plan.t_end_s(), last);
    for (label, g) in [
        ("current default", TrackerSpec::default()),
        ("w0.5 z0.9", gains([0.5; 3], [0.9; 3])),
        ("w0.6 z0.9", gains([0.6; 3], [0.9; 3])),
        ("w0.8 z0.9", gains([0.8; 3], [0.9; 3])),
        ("w1.0 z0.9", gains([1.0; 3], [0.9; 3])),
        ("w0.8/0.8/1 z0.9", gains([0.8, 0.8, 1.0], [0.9; 3])),
    ] {
        for (case, scale) in [("1.0x", 1.0), ("1.3x", 1.3), ("0.7x", 0.7)] {
            let model = AuvModel::new(VehicleParams::default().with_hydro_scaled(scale));
            for settle in [0.0, 10.0] {
                let settings = TrackSettings {
                    gains: g,
                    settle_s: settle,
                    ..TrackSettings::default()
                };
                for mode in [Mode::OpenLoop, Mode::Pd] {
                    if mode == Mode::OpenLoop && (label != "current default" || settle > 0.0) {
                        continue;
                    }
                    let mut plant = Rk4Plant::new(model, START, 0.01);
                    let r = track(&mut plant, &plan, mode, &settings, &NoObstacles).unwrap();
                    let m = &r.metrics;
                    let end = m.at_end.map(|e| e.pos_err_m).unwrap_or(f64::NAN);
                    println!(
                        "  {label:16} {case:5} {mode:9} settle {settle}: term {:.4} m {:.4} rad, end {end:.4}, xt rms {:.4} max {:.4}, pos max {:.4}, sat {:.3}, E {:.0}/{:.0}",
                        m.at_final.pos_err_m,
                        m.at_final.heading_err_rad,
                        m.rms_cross_track_m,
                        m.max_cross_track_m,
                        m.max_pos_err_m,
                        m.saturation_fraction,
                        m.energy_used,
                        m.energy_planned
                    );
                }
            }
        }
    }
}

#[test]
#[ignore]
fn cost_of_a_long_run() {
    // a 160 s plan sampled every 10 ms (16 001 samples) tracked for 16 000 steps
    let plan = rest_to_rest_plan(&AuvModel::default(), 160.0, 0.01);
    let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
    let t = std::time::Instant::now();
    let r = track(
        &mut plant,
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    println!(
        "{} steps in {:.3} s\n{}",
        r.metrics.n_steps,
        t.elapsed().as_secs_f64(),
        r.metrics
    );
}
