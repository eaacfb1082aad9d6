//! The certifier: contacts between samples are caught, with the right obstacle and time;
//! close passes are not flagged; clearances are exact.

use model::{Hull, Obstacle, Trajectory};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, NonlinearRigidMotion};
use parry2d_f64::shape::{Ball, Capsule};
use sim::{CertifySettings, HullShape, SimError, certify};

use crate::geometry::Rng;

fn hull() -> HullShape {
    HullShape::from_hull(&Hull::default())
}

fn traj(poses: &[(f64, [f64; 3])]) -> Trajectory {
    Trajectory {
        t_s: poses.iter().map(|p| p.0).collect(),
        states: poses
            .iter()
            .map(|p| [p.1[0], p.1[1], p.1[2], 0.0, 0.0, 0.0])
            .collect(),
        controls: vec![[0.0; 3]; poses.len()],
    }
}

#[test]
fn crossing_between_two_samples_is_caught_with_the_right_obstacle() {
    // two samples 20 m apart on y = 0; obstacle 2 sits between them
    let tr = traj(&[(0.0, [0.0, 0.0, 0.0]), (20.0, [20.0, 0.0, 0.0])]);
    let obstacles = [
        Obstacle::circle([5.0, 4.0], 1.0),
        Obstacle::circle([15.0, -3.0], 1.0),
        Obstacle::circle([10.0, 0.5], 1.0),
        Obstacle::ellipse([12.0, 3.0], [2.0, 0.5]),
    ];
    let cert = certify(&tr, &hull(), &obstacles, &CertifySettings::default()).unwrap();
    let fc = cert.first_contact.expect("contact must be found");
    assert_eq!(fc.obstacle, 2);
    // nose (0.5 m ahead, capsule radius 0.2) first touches the circle at
    // x_c with (10 − x_c − 0.3)² + 0.5² = 1.2² when the front cap leads
    let dx = (1.2_f64 * 1.2 - 0.25).sqrt();
    let t_expected = 10.0 - 0.3 - dx;
    assert!(
        (fc.time_s - t_expected).abs() < 1e-6,
        "contact at {} expected {t_expected}",
        fc.time_s
    );
    assert!(fc.time_s <= t_expected + 1e-12);
    assert!(!cert.is_clear());
    assert!(cert.per_obstacle[2].clearance_m < -0.5);
    for i in [0, 1, 3] {
        assert!(cert.per_obstacle[i].clearance_m > 0.0);
    }
    // the samples themselves are clear: only the continuous check sees it
    let h = hull();
    for k in 0..2 {
        let s = tr.states[k];
        assert!(h.clearance_m(s[0], s[1], s[2], &obstacles[2].shape()) > 1.0);
    }
}

#[test]
fn one_centimetre_pass_is_not_flagged_and_exact() {
    // passes 1 cm below a circle and 1 cm above an ellipse, both between samples
    let tr = traj(&[
        (0.0, [0.0, 0.0, 0.0]),
        (10.0, [10.0, 0.0, 0.0]),
        (20.0, [20.0, 0.0, 0.0]),
    ]);
    let obstacles = [
        Obstacle::circle([5.0, 1.0 + 0.2 + 0.01], 1.0),
        Obstacle::ellipse([15.0, -(0.5 + 0.2 + 0.01)], [2.0, 0.5]),
    ];
    let cert = certify(&tr, &hull(), &obstacles, &CertifySettings::default()).unwrap();
    assert!(cert.is_clear(), "{cert:?}");
    for (i, t) in [(0, 5.0), (1, 15.0)] {
        let c = cert.per_obstacle[i];
        assert!((c.clearance_m - 0.01).abs() < 1e-9, "obstacle {i}: {c:?}");
        assert!((c.time_s - t).abs() < 0.31, "obstacle {i}: {c:?}");
    }
    assert!((cert.min_clearance.unwrap().clearance_m - 0.01).abs() < 1e-9);
}

#[test]
fn rotation_between_samples_sweeps_the_nose_into_an_obstacle() {
    // turning in place by 90°: the nose sweeps through a small disc at 45°
    let c = 0.6 * std::f64::consts::FRAC_1_SQRT_2;
    let tr = traj(&[
        (0.0, [0.0, 0.0, 0.0]),
        (1.0, [0.0, 0.0, std::f64::consts::FRAC_PI_2]),
    ]);
    let obstacles = [Obstacle::circle([c, c], 0.15)];
    let h = hull();
    for s in &tr.states {
        assert!(h.clearance_m(s[0], s[1], s[2], &obstacles[0].shape()) > 0.0);
    }
    let cert = certify(&tr, &h, &obstacles, &CertifySettings::default()).unwrap();
    let fc = cert.first_contact.expect("contact");
    assert_eq!(fc.obstacle, 0);
    assert!(fc.time_s > 0.0 && fc.time_s < 0.5);
}

#[test]
fn heading_wrap_is_taken_the_short_way() {
    // heading from 179° to −179°: a 2° turn, not 358°
    let a = 179f64.to_radians();
    let tr = traj(&[(0.0, [0.0, 0.0, a]), (1.0, [0.0, 0.0, -a])]);
    // an obstacle just beside the short turn's sweep is clear; one the long turn would hit
    let obstacles = [Obstacle::circle([0.0, 0.75], 0.2)];
    let cert = certify(&tr, &hull(), &obstacles, &CertifySettings::default()).unwrap();
    assert!(cert.is_clear(), "{cert:?}");
}

/// The certifier's first contact agrees with parry2d's nonlinear shape cast (time of
/// impact of the capsule moving with constant linear and angular velocity).
#[test]
fn first_contact_agrees_with_parry_time_of_impact() {
    let mut rng = Rng(3);
    let capsule = Capsule::new_x(0.3, 0.2);
    let mut n_hits = 0;
    for case in 0..300 {
        let p0 = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        ];
        let p1 = [
            p0[0] + rng.uniform(-2.0, 2.0),
            p0[1] + rng.uniform(-2.0, 2.0),
            p0[2] + rng.uniform(-1.0, 1.0),
        ];
        let r = rng.uniform(0.2, 1.0);
        let centre = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let obstacles = [Obstacle::circle(centre, r)];
        let tr = traj(&[(0.0, p0), (1.0, p1)]);
        let cert = certify(&tr, &hull(), &obstacles, &CertifySettings::default()).unwrap();
        let motion = NonlinearRigidMotion::new(
            Pose::new(Vector::new(p0[0], p0[1]), p0[2]),
            Vector::ZERO,
            Vector::new(p1[0] - p0[0], p1[1] - p0[1]),
            p1[2] - p0[2],
        );
        let still =
            NonlinearRigidMotion::constant_position(Pose::translation(centre[0], centre[1]));
        let hit =
            query::cast_shapes_nonlinear(&motion, &capsule, &still, &Ball::new(r), 0.0, 1.0, true)
                .unwrap();
        match (cert.first_contact, hit) {
            (Some(fc), Some(h)) => {
                n_hits += 1;
                assert!(
                    (fc.time_s - h.time_of_impact).abs() < 1e-5,
                    "case {case}: {} vs {}",
                    fc.time_s,
                    h.time_of_impact
                );
            }
            (None, None) => {}
            (a, b) => {
                // only a graze within parry's tolerance may differ
                assert!(
                    cert.per_obstacle[0].clearance_m.abs() < 1e-6,
                    "case {case}: certify {a:?} parry {b:?}"
                );
            }
        }
    }
    assert!(n_hits > 30, "too few contact cases: {n_hits}");
}

/// `n` poses 1 s apart on a random walk of 0.5 m steps, turning by up to 0.3 rad a step.
fn random_walk(rng: &mut Rng, n: usize) -> Vec<(f64, [f64; 3])> {
    let mut poses = Vec::new();
    let (mut x, mut y, mut psi) = (0.0, 0.0, rng.uniform(-3.0, 3.0));
    for k in 0..n {
        poses.push((k as f64, [x, y, psi]));
        psi += rng.uniform(-0.3, 0.3);
        x += 0.5 * psi.cos();
        y += 0.5 * psi.sin();
    }
    poses
}

/// Clearance over a random multi-sample path matches brute-force dense sampling.
#[test]
fn clearance_matches_dense_sampling_of_the_path() {
    let mut rng = Rng(5);
    let h = hull();
    for case in 0..15 {
        let n = 20;
        let poses = random_walk(&mut rng, n);
        let tr = traj(&poses);
        let obstacles: Vec<Obstacle> = (0..5)
            .map(|_| {
                Obstacle::ellipse(
                    [rng.uniform(-6.0, 6.0), rng.uniform(-6.0, 6.0)],
                    [rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0)],
                )
            })
            .collect();
        let cert = certify(&tr, &h, &obstacles, &CertifySettings::default()).unwrap();
        for (i, e) in obstacles.iter().enumerate() {
            let m = 1000;
            let mut best = f64::INFINITY;
            for j in 0..=(m * (n - 1)) {
                let t = j as f64 / m as f64;
                let (s, _) = tr.sample(t);
                best = best.min(h.clearance_m(s[0], s[1], s[2], &e.shape()));
            }
            let c = cert.per_obstacle[i].clearance_m;
            assert!(
                c <= best + 1e-12,
                "case {case} obstacle {i}: certify {c} dense {best}"
            );
            // inside, the clearance has kinks (medial axis) where the grid is coarser
            let tol = if c < 0.0 { 1e-3 } else { 1e-6 };
            assert!(
                best - c < tol,
                "case {case} obstacle {i}: certify {c} dense {best}"
            );
            assert_eq!(
                c <= 0.0,
                cert.first_contact.is_some_and(|_| true) && c <= 0.0
            );
        }
    }
}

#[test]
fn bad_inputs_are_errors() {
    let h = hull();
    let obs = [Obstacle::circle([1.0, 1.0], 1.0)];
    let s = CertifySettings::default();
    assert!(matches!(
        certify(&Trajectory::default(), &h, &obs, &s),
        Err(SimError::InvalidTrajectory(_))
    ));
    let mut tr = traj(&[(0.0, [0.0; 3]), (1.0, [1.0, 0.0, 0.0])]);
    tr.states[1][0] = f64::NAN;
    assert!(certify(&tr, &h, &obs, &s).is_err());
    let tr = traj(&[(0.0, [0.0; 3]), (1.0, [1.0, 0.0, 0.0])]);
    assert!(matches!(
        certify(&tr, &h, &[Obstacle::circle([0.0, 0.0], -1.0)], &s),
        Err(SimError::InvalidObstacle { index: 0, .. })
    ));
    // every field of an obstacle is checked, and named
    let ok = Obstacle::circle([0.0, 0.0], 1.0);
    for (bad, field) in [
        (Obstacle { p: 3, ..ok.clone() }, "p"),
        (
            Obstacle {
                p: 14,
                ..ok.clone()
            },
            "p",
        ),
        (
            Obstacle {
                rotation_deg: f64::NAN,
                ..ok.clone()
            },
            "rotation_deg",
        ),
        (
            Obstacle {
                center: [f64::INFINITY, 0.0],
                ..ok.clone()
            },
            "center",
        ),
        (ok.clone().moving([f64::NAN, 0.0]), "velocity"),
        (
            ok.clone().through(vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]),
            "waypoints[1]",
        ),
        (ok.clone().through(vec![[0.0, 0.0, 0.0]]), "waypoints[0]"),
    ] {
        match certify(&tr, &h, &[ok.clone(), bad], &s) {
            Err(SimError::InvalidObstacle { index: 1, reason }) => {
                assert!(reason.starts_with(field), "{field}: {reason}")
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    let bad = CertifySettings {
        min_tol_m: 0.0,
        ..Default::default()
    };
    assert!(certify(&tr, &h, &obs, &bad).is_err());
    // a single sample and no obstacles are fine
    let one = traj(&[(0.0, [5.0, 5.0, 0.0])]);
    let c = certify(&one, &h, &obs, &s).unwrap();
    assert!(c.is_clear());
    let c = certify(&tr, &h, &[], &s).unwrap();
    assert!(c.min_clearance.is_none() && c.is_clear());
}

/// Clearance of the default hull (half-segment 0.3 m, radius 0.2 m) at heading 0 at the
/// origin to a circle of radius `r` centred at `q` relative to the body: closed form.
fn capsule_circle_clearance(q: [f64; 2], r: f64) -> f64 {
    let s = q[0].clamp(-0.3, 0.3);
    (q[0] - s).hypot(q[1]) - 0.2 - r
}

/// First root of `f` on [0, t_end] found by a fine scan and bisection (the reference).
fn first_root(f: impl Fn(f64) -> f64, t_end: f64) -> f64 {
    let n = 200_000;
    let mut prev = 0.0;
    for i in 1..=n {
        let t = t_end * i as f64 / n as f64;
        if f(t) <= 0.0 {
            let (mut lo, mut hi) = (prev, t);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if f(m) <= 0.0 { hi = m } else { lo = m }
            }
            return hi;
        }
        prev = t;
    }
    panic!("no root");
}

#[test]
fn a_fast_obstacle_crossing_between_two_samples_is_caught() {
    // 20 m east in 20 s with two samples; a disc (r 0.3 m) crosses the path northwards at
    // 3 m/s, from 30 m south at t = 0 to 30 m north at t = 20 s: both samples are clear by
    // far, and a static obstacle at its t = 0 place would be too
    let tr = traj(&[(0.0, [0.0, 0.0, 0.0]), (20.0, [20.0, 0.0, 0.0])]);
    let o = Obstacle::circle([10.0, -30.0], 0.3).moving([0.0, 3.0]);
    let h = hull();
    for (k, t) in [(0, 0.0), (1, 20.0)] {
        let s = tr.states[k];
        assert!(h.clearance_m(s[0], s[1], s[2], &o.at(t)) > 25.0);
    }
    let cert = certify(
        &tr,
        &h,
        std::slice::from_ref(&o),
        &CertifySettings::default(),
    )
    .unwrap();
    let fc = cert.first_contact.expect("the crossing must be caught");
    assert_eq!(fc.obstacle, 0);
    // the obstacle relative to the body: (10 − t, −30 + 3t)
    let t_true = first_root(
        |t| capsule_circle_clearance([10.0 - t, -30.0 + 3.0 * t], 0.3),
        20.0,
    );
    assert!(
        fc.time_s <= t_true + 1e-9 && fc.time_s > t_true - 1e-6,
        "contact at {} expected {t_true}",
        fc.time_s
    );
    assert!(cert.per_obstacle[0].clearance_m < -0.4, "{cert:?}");
    // the same crossing through waypoints that go there and come back (a change of
    // velocity inside the interval): both samples see it at its start
    let back =
        Obstacle::circle([10.0, -30.0], 0.3).through(vec![[10.0, 10.0, 0.0], [20.0, 10.0, -30.0]]);
    let (c0, c20) = (back.center_at(0.0), back.center_at(20.0));
    assert!((c0[0] - c20[0]).abs() + (c0[1] - c20[1]).abs() < 1e-12);
    let cert = certify(&tr, &h, &[back], &CertifySettings::default()).unwrap();
    let fc = cert.first_contact.expect("the return trip must be caught");
    assert!(
        fc.time_s <= t_true + 1e-9 && fc.time_s > t_true - 1e-6,
        "contact at {} expected {t_true}",
        fc.time_s
    );
}

#[test]
fn a_fast_obstacle_passing_one_centimetre_behind_the_hull_is_clear() {
    // as above, but the disc's line relative to the body, (x_o − t, −30 + 3t), passes
    // 1 cm + 0.5 m (radii) from the tail's core end (−0.3, 0): with the normal (3, 1)/√10
    // of that line, 3(−0.3 − x_o) + 30 = 0.51·√10
    let tr = traj(&[(0.0, [0.0, 0.0, 0.0]), (20.0, [20.0, 0.0, 0.0])]);
    let x_o = (30.0 - 0.9 - 0.51 * 10f64.sqrt()) / 3.0;
    let o = Obstacle::circle([x_o, -30.0], 0.3).moving([0.0, 3.0]);
    let cert = certify(&tr, &hull(), &[o], &CertifySettings::default()).unwrap();
    assert!(cert.is_clear(), "{cert:?}");
    let c = cert.per_obstacle[0];
    assert!((c.clearance_m - 0.01).abs() < 1e-9, "{c:?}");
    // closest approach of the relative point to (−0.3, 0): t = (x_o + 0.3 + 90)/10
    let t_star = (x_o + 0.3 + 90.0) / 10.0;
    assert!(
        (c.time_s - t_star).abs() < 1e-3,
        "{c:?} expected t {t_star}"
    );
}

/// Rotated p = 4 (standing) and moving rotated p = 2 and p = 8 obstacles: the certified
/// minimum matches dense sampling of the path in time (with the obstacle where it is then).
#[test]
fn rotated_and_moving_superellipses_match_dense_sampling_of_the_path() {
    let mut rng = Rng(17);
    let h = hull();
    for case in 0..4 {
        let n = 20;
        let poses = random_walk(&mut rng, n);
        let tr = traj(&poses);
        let mut obstacles = Vec::new();
        for j in 0..4 {
            let c = [rng.uniform(-6.0, 6.0), rng.uniform(-6.0, 6.0)];
            let r = [rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0)];
            let rot = rng.uniform(-180.0, 180.0);
            let v = [rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4)];
            obstacles.push(match j {
                0 => Obstacle::superellipse(c, r, 4, rot),
                1 => Obstacle::superellipse(c, r, 4, rot).moving(v),
                2 => Obstacle::superellipse(c, r, 2, rot).moving(v),
                _ => Obstacle::superellipse(c, r, 8, rot).through(vec![
                    [5.5, c[0] + 2.0 * v[0], c[1] - 2.0 * v[1]],
                    [12.25, c[0] - v[0], c[1] + 3.0 * v[1]],
                ]),
            });
        }
        let cert = certify(&tr, &h, &obstacles, &CertifySettings::default()).unwrap();
        for (i, o) in obstacles.iter().enumerate() {
            let m = 200;
            let mut best = f64::INFINITY;
            for j in 0..=(m * (n - 1)) {
                let t = j as f64 / m as f64;
                let (s, _) = tr.sample(t);
                best = best.min(h.clearance_m(s[0], s[1], s[2], &o.at(t)));
            }
            let c = cert.per_obstacle[i].clearance_m;
            let what = format!("case {case} obstacle {i} ({o:?})");
            assert!(c <= best + 1e-9, "{what}: certify {c} dense {best}");
            // the proven accuracy, more inside (the grid is coarse at the kinks)
            let tol = if c < 0.0 {
                2e-3
            } else {
                CertifySettings::default().bound_tol_m
            };
            assert!(best - c < tol, "{what}: certify {c} dense {best}");
            assert_eq!(c <= 0.0, cert.first_contact.is_some() && c <= 0.0, "{what}");
        }
    }
}
