//! The rapier world: collision events and touches with the right obstacle and time,
//! conservative ellipse colliders.

use model::{AuvModel, Ellipse, Hull, Plant, State};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::ConvexPolygon;
use sim::{EllipsePolygon, SimAuv, SimSettings};

use crate::common::scenario;

/// Time at which x(t) of a straight surge at full thrust from rest reaches `x_m` (fine RK4).
fn surge_time_to(x_m: f64) -> f64 {
    let sc = scenario(vec![], Hull::default());
    let m = AuvModel::new(sc.vehicle);
    let mut x: State = [0.0; 6];
    let h = 1e-4;
    let mut t = 0.0;
    while x[0] < x_m {
        let prev = x;
        let f = |x: &State| m.rhs(x, &[74.0, 0.0, 0.0]);
        let k1 = f(&x);
        let mut tmp = x;
        (0..6).for_each(|i| tmp[i] = x[i] + 0.5 * h * k1[i]);
        let k2 = f(&tmp);
        (0..6).for_each(|i| tmp[i] = x[i] + 0.5 * h * k2[i]);
        let k3 = f(&tmp);
        (0..6).for_each(|i| tmp[i] = x[i] + h * k3[i]);
        let k4 = f(&tmp);
        (0..6).for_each(|i| x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t += h;
        if x[0] >= x_m {
            return t - h + h * (x_m - prev[0]) / (x[0] - prev[0]);
        }
    }
    t
}

fn drive_east(obstacles: Vec<Ellipse>, seconds: f64) -> SimAuv {
    let sc = scenario(obstacles, Hull::default());
    let mut auv = SimAuv::with_start(&sc, &[0.0; 6], SimSettings::default()).unwrap();
    auv.set_thrust([74.0, 0.0, 0.0]);
    let n = (seconds / auv.dt_s()).round() as usize;
    for _ in 0..n {
        auv.step().unwrap();
        assert!(auv.state().iter().all(|v| v.is_finite()));
    }
    auv
}

#[test]
fn driving_into_a_circle_raises_event_with_index_and_time() {
    // obstacle 1 is in the way: its west point at x = 4.0; the nose is 0.5 m ahead
    let obstacles = vec![
        Ellipse::circle([3.0, 5.0], 1.0),
        Ellipse::circle([5.0, 0.0], 1.0),
        Ellipse::circle([9.0, -3.0], 1.0),
    ];
    let t_touch = surge_time_to(3.5);
    let auv = drive_east(obstacles, t_touch + 2.0);
    let touches = auv.contacts();
    assert_eq!(touches.len(), 1, "{touches:?}");
    assert_eq!(touches[0].obstacle, 1);
    let dt = auv.dt_s();
    assert!(
        (touches[0].time_s - t_touch).abs() <= dt,
        "touch at {} expected {t_touch}",
        touches[0].time_s
    );
    // rapier's own event: obstacle 1, raised within the speculative margin before the touch
    let ev = auv.world().collision_events();
    let started: Vec<_> = ev.iter().filter(|e| e.started).collect();
    assert_eq!(started.len(), 1, "{ev:?}");
    assert_eq!(started[0].obstacle, 1);
    let speed = 0.579;
    let early = SimSettings::default().prediction_distance_m / (0.5 * speed) + 2.0 * dt;
    assert!(
        started[0].time_s <= t_touch + dt && started[0].time_s >= t_touch - early,
        "event at {} touch {t_touch}",
        started[0].time_s
    );
    // contact pairs logged, with the normal along x
    let log = auv.world().contact_log();
    assert!(!log.is_empty());
    assert!(
        log.iter()
            .all(|c| c.obstacle == 1 && c.normal[0].abs() > 0.99)
    );
    // the body is stopped by the obstacle, not through it
    let s = auv.state();
    assert!(s[0] < 3.52, "x = {}", s[0]);
}

#[test]
fn driving_into_an_ellipse_touches_its_polygon_first() {
    let e = Ellipse {
        center: [5.0, 0.3],
        radii: [1.0, 2.0],
    };
    // west point of the exact ellipse at y = 0: x = 5 − 1·sqrt(1 − (0.3/2)²)
    let west = 5.0 - (1.0_f64 - 0.0225).sqrt();
    let t_exact = surge_time_to(west - 0.5);
    let auv = drive_east(vec![Ellipse::circle([0.0, 10.0], 1.0), e], t_exact + 1.0);
    let touches = auv.contacts();
    assert_eq!(touches.len(), 1, "{touches:?}");
    assert_eq!(touches[0].obstacle, 1);
    let over = auv.world().obstacle_polygon(1).unwrap().oversize_m;
    assert!(over < 1e-3, "oversize {over}");
    let dt = auv.dt_s();
    // never after the exact touch (the polygon is larger), and at most the over-size earlier
    assert!(
        touches[0].time_s <= t_exact + dt,
        "{} vs {t_exact}",
        touches[0].time_s
    );
    assert!(
        touches[0].time_s >= t_exact - over / 0.5 - dt,
        "{} vs {t_exact}",
        touches[0].time_s
    );
}

#[test]
fn no_event_when_passing_clear() {
    // passes 5 cm below a circle
    let auv = drive_east(vec![Ellipse::circle([5.0, 1.25], 1.0)], 14.0);
    assert!(auv.contacts().is_empty());
    assert!(auv.state()[0] > 6.5);
}

#[test]
fn ellipse_polygons_are_never_smaller_than_the_ellipse() {
    for (a, b) in [
        (2.0, 1.0),
        (1.0, 3.0),
        (0.2, 4.0),
        (5.0, 0.1),
        (1.0, 1.0001),
    ] {
        let e = Ellipse {
            center: [3.0, -2.0],
            radii: [a, b],
        };
        for n in [8, 32, 128, 1024] {
            let poly = EllipsePolygon::circumscribed(&e, n);
            let pts: Vec<Vector> = poly
                .vertices_m
                .iter()
                .map(|v| Vector::new(v[0], v[1]))
                .collect();
            let cp = ConvexPolygon::from_convex_polyline_unmodified(pts).unwrap();
            let pose = Pose::translation(e.center[0], e.center[1]);
            let v = &poly.vertices_m;
            let m = if n <= 128 { 100_000 } else { 10_000 };
            for k in 0..m {
                let th = std::f64::consts::TAU * k as f64 / m as f64;
                let p = e.boundary_point(th);
                let q = [p[0] - e.center[0], p[1] - e.center[1]];
                // inside every edge's half-plane (counter-clockwise vertices)
                for j in 0..n {
                    let (a0, a1) = (v[j], v[(j + 1) % n]);
                    let cross = (a1[0] - a0[0]) * (q[1] - a0[1]) - (a1[1] - a0[1]) * (q[0] - a0[0]);
                    assert!(cross >= 0.0, "a {a} b {b} n {n} θ {th} edge {j}: {cross}");
                }
                if k % 97 == 0 {
                    // and parry2d agrees the polygon encloses the point (up to its tolerance)
                    let d = cp.distance_to_point(&pose, Vector::new(p[0], p[1]), true);
                    assert!(d <= 1e-9, "parry distance {d}");
                }
            }
            let bound = EllipsePolygon::oversize_bound_m(&e, n);
            assert!(poly.oversize_m <= bound * (1.0 + 1e-9) && poly.oversize_m > 0.0);
        }
        // the default: worst over-size for a 2 m semi-axis below 0.61 mm
        let d = EllipsePolygon::oversize_bound_m(
            &Ellipse {
                center: [0.0, 0.0],
                radii: [2.0, 1.0],
            },
            128,
        );
        assert!(d < 6.1e-4, "{d}");
    }
}
