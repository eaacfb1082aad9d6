//! The rapier world: collision events and touches with the right obstacle and time,
//! conservative ellipse colliders.

use model::Shape;
use model::{AuvModel, Hull, Obstacle, Plant, State};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::ConvexPolygon;
use sim::{ObstaclePolygon, SimAuv, SimSettings};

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

fn drive_east(obstacles: Vec<Obstacle>, seconds: f64) -> SimAuv {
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
        Obstacle::circle([3.0, 5.0], 1.0),
        Obstacle::circle([5.0, 0.0], 1.0),
        Obstacle::circle([9.0, -3.0], 1.0),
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
    let e = Obstacle::ellipse([5.0, 0.3], [1.0, 2.0]);
    // west point of the exact ellipse at y = 0: x = 5 − 1·sqrt(1 − (0.3/2)²)
    let west = 5.0 - (1.0_f64 - 0.0225).sqrt();
    let t_exact = surge_time_to(west - 0.5);
    let auv = drive_east(vec![Obstacle::circle([0.0, 10.0], 1.0), e], t_exact + 1.0);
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
    let auv = drive_east(vec![Obstacle::circle([5.0, 1.25], 1.0)], 14.0);
    assert!(auv.contacts().is_empty());
    assert!(auv.state()[0] > 6.5);
}

/// Every one of `m` boundary points of `shape` is inside every edge's half-plane of the
/// polygon placed in the world (counter-clockwise vertices), and parry2d agrees.
fn assert_polygon_contains(shape: &Shape, poly: &ObstaclePolygon, m: usize, what: &str) {
    let v = poly.world_vertices_m(shape);
    let n = v.len();
    let local: Vec<Vector> = poly
        .vertices_m
        .iter()
        .map(|v| Vector::new(v[0], v[1]))
        .collect();
    let cp = ConvexPolygon::from_convex_polyline_unmodified(local).unwrap();
    let pose = Pose::new(
        Vector::new(shape.center[0], shape.center[1]),
        shape.rotation_rad,
    );
    for k in 0..m {
        let th = std::f64::consts::TAU * k as f64 / m as f64;
        let q = shape.boundary_point(th);
        for j in 0..n {
            let (a0, a1) = (v[j], v[(j + 1) % n]);
            let cross = (a1[0] - a0[0]) * (q[1] - a0[1]) - (a1[1] - a0[1]) * (q[0] - a0[0]);
            assert!(cross >= 0.0, "{what}: θ {th} edge {j}: {cross}");
        }
        if k % 97 == 0 {
            let d = cp.distance_to_point(&pose, Vector::new(q[0], q[1]), true);
            assert!(d <= 1e-9, "{what}: parry distance {d}");
        }
    }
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
        let e = Shape::ellipse([3.0, -2.0], [a, b]);
        for n in [8, 32, 128, 1024] {
            let poly = ObstaclePolygon::circumscribing(&e, n);
            let m = if n <= 128 { 100_000 } else { 10_000 };
            assert_polygon_contains(&e, &poly, m, &format!("a {a} b {b} n {n}"));
            let bound = ObstaclePolygon::ellipse_oversize_bound_m([a, b], n);
            assert!(poly.oversize_m <= bound * (1.0 + 1e-9) && poly.oversize_m > 0.0);
            assert!(poly.oversize_m <= poly.oversize_bound_m(&e) * (1.0 + 1e-9));
        }
        // the default: worst over-size for a 2 m semi-axis below 0.61 mm
        let d = ObstaclePolygon::ellipse_oversize_bound_m([2.0, 1.0], 128);
        assert!(d < 6.1e-4, "{d}");
    }
}

/// Dense distance from a point to the shape's boundary: the nearest of `m` boundary points
/// (polar angles of the scaled frame), then `m` more across the two grid intervals beside
/// it. Never below the true distance.
fn dense_boundary_distance(shape: &Shape, x: f64, y: f64, m: usize) -> f64 {
    crate::common::dense_boundary_min(shape, m, |q| (q[0] - x).hypot(q[1] - y))
}

#[test]
fn superellipse_polygons_are_never_smaller_and_their_oversize_is_right() {
    for p in [2, 4, 8, 12] {
        for rot_deg in [0.0, 17.0, 45.0, 133.0, -60.0] {
            for (a, b) in [(2.0, 1.0), (0.5, 3.0), (1.0, 1.0)] {
                let o = Obstacle::superellipse([3.0, -2.0], [a, b], p, rot_deg);
                let shape = o.shape();
                for n in [8, 37, 128] {
                    let what = format!("p {p} rot {rot_deg} a {a} b {b} n {n}");
                    let poly = ObstaclePolygon::circumscribing(&shape, n);
                    assert_eq!(poly.vertices_m.len(), n);
                    assert_polygon_contains(&shape, &poly, 20_000, &what);
                    // the over-size is the largest vertex distance, bounded a priori
                    let world = poly.world_vertices_m(&shape);
                    let mut worst: f64 = 0.0;
                    for v in &world {
                        let d = dense_boundary_distance(&shape, v[0], v[1], 3000);
                        // the reported over-size bounds every vertex's distance
                        assert!(
                            d <= poly.oversize_m + 1e-8,
                            "{what}: vertex at {d} beyond the over-size {}",
                            poly.oversize_m
                        );
                        worst = worst.max(d);
                    }
                    // and is attained (not a loose bound): within the grid's resolution
                    assert!(
                        poly.oversize_m <= worst + 1e-9,
                        "{what}: over-size {} but the worst vertex is at {worst}",
                        poly.oversize_m
                    );
                    assert!(
                        poly.oversize_m <= poly.oversize_bound_m(&shape) * (1.0 + 1e-9),
                        "{what}: {} vs bound {}",
                        poly.oversize_m,
                        poly.oversize_bound_m(&shape)
                    );
                }
            }
        }
    }
    // the default vertex count keeps a 2 m × 1 m box-like shape within a few mm
    let poly = ObstaclePolygon::circumscribing(
        &Shape {
            p: 8,
            ..Shape::ellipse([0.0, 0.0], [2.0, 1.0])
        },
        128,
    );
    assert!(poly.oversize_m < 5e-3, "{}", poly.oversize_m);
}

/// A vehicle standing still at the origin (heading east, thrust 0) among `obstacles`, run
/// for `seconds`.
fn stand_still(obstacles: Vec<Obstacle>, seconds: f64) -> SimAuv {
    let sc = scenario(obstacles, Hull::default());
    let mut auv = SimAuv::with_start(&sc, &[0.0; 6], SimSettings::default()).unwrap();
    auv.set_thrust([0.0; 3]);
    let n = (seconds / auv.dt_s()).round() as usize;
    for _ in 0..n {
        auv.step().unwrap();
    }
    auv
}

#[test]
fn an_obstacle_moving_into_a_vehicle_standing_still_collides() {
    let dt = SimSettings::default().dt_s;
    // obstacle 1, a disc of radius 0.5 m, comes west at 0.5 m/s from x = 3: its west point
    // meets the nose (x = 0.5) at t = 4 s; obstacle 0 stands far away
    let obstacles = vec![
        Obstacle::circle([0.0, 20.0], 1.0),
        Obstacle::circle([3.0, 0.0], 0.5).moving([-0.5, 0.0]),
    ];
    let auv = stand_still(obstacles, 5.0);
    let touches = auv.contacts();
    assert_eq!(touches.len(), 1, "{touches:?}");
    assert_eq!(touches[0].obstacle, 1);
    assert!(
        (touches[0].time_s - 4.0).abs() <= 2.0 * dt,
        "touch at {}",
        touches[0].time_s
    );
    let started: Vec<_> = auv
        .world()
        .collision_events()
        .iter()
        .filter(|e| e.started)
        .collect();
    assert_eq!(started.len(), 1, "{started:?}");
    assert_eq!(started[0].obstacle, 1);
    assert!(started[0].time_s <= 4.0 + dt && started[0].time_s > 3.9);
    // the kinematic obstacle went where its motion says and pushed the vehicle west
    let (c, _) = auv.world().obstacle_pose(1).unwrap();
    assert!((c[0] - 0.5).abs() < 1e-9 && c[1].abs() < 1e-12, "{c:?}");
    assert!(auv.state()[0] < -0.4, "x = {}", auv.state()[0]);
    assert!(!auv.world().contact_log().is_empty());
}

#[test]
fn a_rotated_superellipse_moving_into_the_vehicle_collides_at_its_flat() {
    let dt = SimSettings::default().dt_s;
    // p = 4, semi-axes 0.5 × 1 m rotated 90°: along world x its half-width is 1 m, at its
    // flat side; it comes west at 0.5 m/s from x = 4: touches the nose at t = 5 s
    let o = Obstacle::superellipse([4.0, 0.0], [0.5, 1.0], 4, 90.0).moving([-0.5, 0.0]);
    let auv = stand_still(vec![o], 5.5);
    let touches = auv.contacts();
    assert_eq!(touches.len(), 1, "{touches:?}");
    let over = auv.world().obstacle_polygon(0).unwrap().oversize_m;
    assert!(over < 2e-3, "{over}");
    // never after the exact touch, at most the over-size earlier
    assert!(
        touches[0].time_s <= 5.0 + dt && touches[0].time_s >= 5.0 - over / 0.5 - 2.0 * dt,
        "touch at {}",
        touches[0].time_s
    );
    let (_, rot) = auv.world().obstacle_pose(0).unwrap();
    assert!((rot - std::f64::consts::FRAC_PI_2).abs() < 1e-12, "{rot}");
}

#[test]
fn an_obstacle_passing_clear_of_a_vehicle_standing_still_raises_nothing() {
    // a disc of radius 0.5 m going north at 1 m/s along x = 1.05: 5 cm from the nose
    // (x = 0.5), and a rotated ellipse crossing 5 cm behind the tail (x = −0.5)
    let obstacles = vec![
        Obstacle::circle([1.05, -5.0], 0.5).moving([0.0, 1.0]),
        Obstacle::superellipse([-1.05, 5.0], [0.5, 2.0], 2, 90.0)
            .through(vec![[6.0, -0.55 - 2.0, 0.0], [10.0, -0.55 - 2.0, -5.0]]),
    ];
    let auv = stand_still(obstacles, 10.0);
    assert!(auv.contacts().is_empty(), "{:?}", auv.contacts());
    assert!(auv.world().collision_events().is_empty());
    let (c, _) = auv.world().obstacle_pose(0).unwrap();
    assert!((c[1] - 5.0).abs() < 1e-9, "{c:?}");
    let s = auv.state();
    assert!(s[0].abs() < 1e-9 && s[1].abs() < 1e-9, "{s:?}");
}
