//! Routes around the obstacles in distinct homotopy classes: the shortest collision-free
//! polyline of each of the first few classes, in order of length, for a multistart's
//! initial guesses.
//!
//! A class is told by its h-signature (after Bhattacharya, Likhachev and Kumar, *Topological
//! constraints in search-based robot path planning*, Autonomous Robots 33, 2012): every
//! obstacle casts a ray from its centre, square to the start–goal line and away from it
//! (left where the centre is on the line), and a path's signature is, per obstacle, the
//! number of times it crosses that ray, +1 going the way from start to goal and −1 the other
//! way. The straight line crosses no ray, so a count is the winding number, about that
//! obstacle, of the loop the path closes with the straight line back: 0 passes the obstacle
//! on the line's side, 1 round its far side, anything else winds round it (a loop) and is
//! pruned. Two routes with the same signature pass every obstacle on the same side.
//!
//! The search is A* over the covering graph whose states are (vertex, signature), on the
//! visibility graph of the obstacles grown by a margin (each a circumscribed polygon, as the
//! spline guess's [`shortest_path`](super::waypoints::shortest_path)). Its edges are those a
//! taut path can use: visible, and at a polygon vertex tangent to that polygon (both of the
//! vertex's polygon neighbours on one side of the edge's line); a shortest path in a class is
//! taut, so no class's shortest route is lost. With the straight-line distance to the goal as
//! its (consistent) heuristic, the first time A* reaches the goal with a new signature it has
//! found that class's shortest route; it goes on until it has `max_routes` classes, the next
//! route would be longer than `max_stretch` times the shortest, or [`MAX_STATES`] states.
//!
//! Written here rather than taken from a crate: no kept crate searches homotopy classes,
//! and the visibility graph is the spline guess's own.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use model::Shape;

use super::waypoints::{POLY_VERTICES, is_free_vertex, polygon_vertex};

/// Most (vertex, signature) states one search creates.
pub const MAX_STATES: usize = 200_000;

/// A route in one homotopy class.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The polyline, start and goal included, m.
    pub waypoints: Vec<[f64; 2]>,
    /// Its length, m.
    pub length_m: f64,
    /// Per obstacle: 0 passes it on the start–goal line's side, 1 round its far side.
    pub signature: Vec<i8>,
}

/// The rays of a start–goal pair's obstacles, which tell a path's class (module doc).
#[derive(Debug, Clone)]
pub struct Rays {
    /// Unit vector from start to goal (+x when they coincide).
    along: [f64; 2],
    /// Per obstacle: the ray's origin (the centre) and unit direction.
    rays: Vec<([f64; 2], [f64; 2])>,
}

impl Rays {
    /// The rays of `obstacles` for paths from `start` to `goal`.
    pub fn new(start: [f64; 2], goal: [f64; 2], obstacles: &[Shape]) -> Self {
        let d = [goal[0] - start[0], goal[1] - start[1]];
        let len = d[0].hypot(d[1]);
        let along = if len > 0.0 {
            [d[0] / len, d[1] / len]
        } else {
            [1.0, 0.0]
        };
        let left = [-along[1], along[0]];
        let rays = obstacles
            .iter()
            .map(|e| {
                let c = e.center;
                let side = along[0] * (c[1] - start[1]) - along[1] * (c[0] - start[0]);
                let n = if side >= 0.0 {
                    left
                } else {
                    [-left[0], -left[1]]
                };
                (c, n)
            })
            .collect();
        Rays { along, rays }
    }

    /// The signature of the polyline `path`.
    pub fn signature(&self, path: &[[f64; 2]]) -> Vec<i8> {
        let mut sig = vec![0_i8; self.rays.len()];
        for w in path.windows(2) {
            self.add_crossings(&mut sig, w[0], w[1]);
        }
        sig
    }

    /// Adds the crossings of the segment `a`→`b` with every ray to `sig` (saturating at
    /// ±2, outside what the search keeps).
    fn add_crossings(&self, sig: &mut [i8], a: [f64; 2], b: [f64; 2]) {
        for (s, &(c, n)) in sig.iter_mut().zip(&self.rays) {
            *s = (*s + self.crossing(a, b, c, n)).clamp(-2, 2);
        }
    }

    /// +1 when the segment `a`→`b` crosses the ray from `c` along `n` going from start
    /// towards goal, −1 the other way, 0 when it misses (half-open in the along-track
    /// coordinate, so a path through the ray's line at a vertex counts once).
    fn crossing(&self, a: [f64; 2], b: [f64; 2], c: [f64; 2], n: [f64; 2]) -> i8 {
        let s = |p: [f64; 2]| self.along[0] * (p[0] - c[0]) + self.along[1] * (p[1] - c[1]);
        let q = |p: [f64; 2]| n[0] * (p[0] - c[0]) + n[1] * (p[1] - c[1]);
        let (sa, sb) = (s(a), s(b));
        if (sa < 0.0) == (sb < 0.0) {
            return 0;
        }
        let qx = q(a) + (0.0 - sa) * (q(b) - q(a)) / (sb - sa);
        if qx <= 0.0 {
            0
        } else if sa < 0.0 {
            1
        } else {
            -1
        }
    }
}

/// A vertex of the graph: start, goal, or vertex `k` of obstacle `i`'s polygon.
#[derive(Debug, Clone, Copy)]
struct Vertex {
    p: [f64; 2],
    /// (obstacle, polygon index), none for start and goal.
    polygon: Option<(usize, usize)>,
}

/// One state of the search: a vertex reached with a signature.
struct State {
    vertex: usize,
    signature: Vec<i8>,
    /// Path length from the start, m.
    g: f64,
    parent: Option<usize>,
}

/// A queue entry, ordered by f = g + h (smallest first), ties by state index.
#[derive(PartialEq)]
struct Entry {
    f: f64,
    state: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then_with(|| o.state.cmp(&self.state))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The shortest route of each of up to `max_routes` homotopy classes from `start` to
/// `goal` around `obstacles` grown by `margin_m`, inside the box `[lo, hi]`, shortest first,
/// none longer than `max_stretch` times the first. Empty when no route exists in the graph
/// (start or goal inside a grown obstacle, or walled off).
pub fn distinct_routes(
    start: [f64; 2],
    goal: [f64; 2],
    obstacles: &[Shape],
    margin_m: f64,
    (lo, hi): ([f64; 2], [f64; 2]),
    max_routes: usize,
    max_stretch: f64,
) -> Vec<Route> {
    let grown: Vec<Shape> = obstacles.iter().map(|e| e.inflated(margin_m)).collect();
    let mut vertices = vec![
        Vertex {
            p: start,
            polygon: None,
        },
        Vertex {
            p: goal,
            polygon: None,
        },
    ];
    for (i, e) in grown.iter().enumerate() {
        for k in 0..POLY_VERTICES {
            let p = polygon_vertex(e, k);
            if is_free_vertex(p, &grown, lo, hi) {
                vertices.push(Vertex {
                    p,
                    polygon: Some((i, k)),
                });
            }
        }
    }
    let edges = taut_edges(&vertices, &grown);
    let rays = Rays::new(start, goal, obstacles);
    search(&vertices, &edges, &rays, max_routes, max_stretch)
}

/// Per vertex, the vertices a taut path can go to from it: visible (the segment enters no
/// grown obstacle) and tangent at both ends.
fn taut_edges(vertices: &[Vertex], grown: &[Shape]) -> Vec<Vec<usize>> {
    let n = vertices.len();
    let mut edges = vec![Vec::new(); n];
    for u in 0..n {
        for v in (u + 1)..n {
            let (a, b) = (vertices[u], vertices[v]);
            if tangent(a, b.p, grown)
                && tangent(b, a.p, grown)
                && grown.iter().all(|o| !o.segment_enters(a.p, b.p))
            {
                edges[u].push(v);
                edges[v].push(u);
            }
        }
    }
    edges
}

/// True when the line from vertex `a` towards `q` leaves both of `a`'s polygon neighbours
/// on one side (or one of them on it): the line supports `a`'s polygon. Start and goal have
/// no polygon.
fn tangent(a: Vertex, q: [f64; 2], grown: &[Shape]) -> bool {
    let Some((i, k)) = a.polygon else {
        return true;
    };
    let prev = polygon_vertex(&grown[i], k + POLY_VERTICES - 1);
    let next = polygon_vertex(&grown[i], k + 1);
    let d = [q[0] - a.p[0], q[1] - a.p[1]];
    let side = |p: [f64; 2]| d[0] * (p[1] - a.p[1]) - d[1] * (p[0] - a.p[0]);
    let scale = d[0].hypot(d[1]) * grown[i].circumradius_m();
    side(prev) * side(next) >= -1e-12 * scale * scale
}

/// A* over (vertex, signature) states from vertex 0 to vertex 1 (see the module doc).
fn search(
    vertices: &[Vertex],
    edges: &[Vec<usize>],
    rays: &Rays,
    max_routes: usize,
    max_stretch: f64,
) -> Vec<Route> {
    let goal = vertices[1].p;
    let h = |v: usize| (vertices[v].p[0] - goal[0]).hypot(vertices[v].p[1] - goal[1]);
    let mut states = vec![State {
        vertex: 0,
        signature: vec![0; rays.rays.len()],
        g: 0.0,
        parent: None,
    }];
    let mut best: HashMap<(usize, Vec<i8>), usize> = HashMap::new();
    best.insert((0, states[0].signature.clone()), 0);
    let mut queue = BinaryHeap::from([Entry { f: h(0), state: 0 }]);
    let mut routes: Vec<Route> = Vec::new();
    while let Some(Entry { f, state }) = queue.pop() {
        if routes.len() >= max_routes
            || routes.first().is_some_and(|r| f > max_stretch * r.length_m)
        {
            break;
        }
        let (u, g) = (states[state].vertex, states[state].g);
        if best.get(&(u, states[state].signature.clone())) != Some(&state) {
            continue; // superseded by a shorter path to the same state
        }
        if u == 1 {
            routes.push(route_of(&states, vertices, state));
            continue;
        }
        for &v in &edges[u] {
            let mut sig = states[state].signature.clone();
            rays.add_crossings(&mut sig, vertices[u].p, vertices[v].p);
            if sig.iter().any(|s| !(0..=1).contains(s)) {
                continue;
            }
            let gv = g
                + (vertices[u].p[0] - vertices[v].p[0]).hypot(vertices[u].p[1] - vertices[v].p[1]);
            let key = (v, sig);
            if best.get(&key).is_some_and(|&s| states[s].g <= gv) {
                continue;
            }
            if states.len() >= MAX_STATES {
                return routes;
            }
            let id = states.len();
            states.push(State {
                vertex: v,
                signature: key.1.clone(),
                g: gv,
                parent: Some(state),
            });
            best.insert(key, id);
            queue.push(Entry {
                f: gv + h(v),
                state: id,
            });
        }
    }
    routes
}

/// The route that ends in state `end`.
fn route_of(states: &[State], vertices: &[Vertex], end: usize) -> Route {
    let mut waypoints = Vec::new();
    let mut s = Some(end);
    while let Some(k) = s {
        waypoints.push(vertices[states[k].vertex].p);
        s = states[k].parent;
    }
    waypoints.reverse();
    Route {
        waypoints,
        length_m: states[end].g,
        signature: states[end].signature.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guess::waypoints::shortest_path;

    fn length(p: &[[f64; 2]]) -> f64 {
        p.windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum()
    }

    /// The paper's four circles, 30 m × 30 m.
    fn paper() -> Vec<Shape> {
        vec![
            Shape::ellipse([10.0, 10.0], [2.0, 2.0]),
            Shape::ellipse([12.0, 15.0], [1.0, 1.0]),
            Shape::ellipse([17.0, 14.0], [1.0, 1.0]),
            Shape::ellipse([20.0, 20.0], [2.0, 2.0]),
        ]
    }

    /// The routes of the paper scenario's area with the obstacles grown by 0.6 m.
    fn paper_routes(max_routes: usize, max_stretch: f64) -> Vec<Route> {
        distinct_routes(
            [0.0, 0.0],
            [25.0, 25.0],
            &paper(),
            0.6,
            ([0.0, 0.0], [30.0, 30.0]),
            max_routes,
            max_stretch,
        )
    }

    #[test]
    fn one_obstacle_gives_its_two_sides_then_nothing() {
        let obs = [Shape::ellipse([5.0, 0.0], [1.0, 1.0])];
        let routes = distinct_routes(
            [0.0, 0.0],
            [10.0, 0.0],
            &obs,
            0.2,
            ([-5.0, -5.0], [15.0, 5.0]),
            8,
            10.0,
        );
        // the centre is on the line, its ray points left (+y): below crosses no ray,
        // above crosses it once; a loop round the circle is pruned
        assert_eq!(routes.len(), 2, "{routes:?}");
        let sigs: Vec<i8> = routes.iter().map(|r| r.signature[0]).collect();
        assert!(sigs.contains(&0) && sigs.contains(&1), "{sigs:?}");
        // symmetric: equal lengths, and each route keeps to its side
        assert!((routes[0].length_m - routes[1].length_m).abs() < 1e-9);
        for r in &routes {
            let side = if r.signature[0] == 1 { 1.0 } else { -1.0 };
            assert!(
                r.waypoints[1..r.waypoints.len() - 1]
                    .iter()
                    .all(|p| side * p[1] > 0.0)
            );
        }
    }

    #[test]
    fn routes_are_clear_distinct_ordered_and_their_signatures_hold() {
        let (obs, margin) = (paper(), 0.6);
        let routes = paper_routes(12, 3.0);
        assert!(routes.len() >= 8, "{} routes", routes.len());
        let rays = Rays::new([0.0, 0.0], [25.0, 25.0], &obs);
        for (k, r) in routes.iter().enumerate() {
            for w in r.waypoints.windows(2) {
                for o in &obs {
                    assert!(!o.inflated(margin * 0.999).segment_enters(w[0], w[1]));
                }
            }
            assert!((length(&r.waypoints) - r.length_m).abs() < 1e-9);
            assert_eq!(rays.signature(&r.waypoints), r.signature);
            assert!(routes[..k].iter().all(|q| q.signature != r.signature));
            if k > 0 {
                assert!(routes[k - 1].length_m <= r.length_m + 1e-12);
            }
        }
        // the first is the spline guess's shortest path (a shortest path overall)
        let sp = shortest_path(
            [0.0, 0.0],
            [25.0, 25.0],
            &obs,
            margin,
            [0.0, 0.0],
            [30.0, 30.0],
        );
        assert!((length(&sp) - routes[0].length_m).abs() < 1e-9 * routes[0].length_m);
    }

    /// The shortest route of a class found by the search is no longer than any path of
    /// that class through the graph: checked against random clear polylines.
    #[test]
    fn no_random_path_of_a_class_is_shorter_than_its_route() {
        let (obs, margin) = (paper(), 0.6);
        let routes = paper_routes(usize::MAX, 1e9);
        let mut state = 11_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let grown: Vec<Shape> = obs.iter().map(|e| e.inflated(margin)).collect();
        let rays = Rays::new([0.0, 0.0], [25.0, 25.0], &obs);
        let mut checked = 0;
        for _ in 0..4000 {
            let mut path = vec![[0.0, 0.0]];
            for _ in 0..3 {
                path.push([30.0 * next(), 30.0 * next()]);
            }
            path.push([25.0, 25.0]);
            let clear = path
                .windows(2)
                .all(|w| grown.iter().all(|o| !o.segment_enters(w[0], w[1])));
            let sig = rays.signature(&path);
            if !clear || sig.iter().any(|s| !(0..=1).contains(s)) {
                continue;
            }
            let r = routes
                .iter()
                .find(|r| r.signature == sig)
                .expect("every clear class is found");
            // the graph's polygons circumscribe the grown circles (vertex radius +0.96 %),
            // so a path hugging a circle may be up to that much shorter than the route
            assert!(
                length(&path) >= r.length_m / 1.0096,
                "{path:?} shorter than {r:?}"
            );
            checked += 1;
        }
        assert!(checked > 100, "{checked} random paths checked");
    }

    #[test]
    fn no_route_when_the_goal_is_walled_off() {
        let obs = [Shape::ellipse([10.0, 0.0], [3.0, 3.0])];
        let routes = distinct_routes(
            [0.0, 0.0],
            [10.0, 0.0],
            &obs,
            0.1,
            ([-5.0, -5.0], [15.0, 5.0]),
            4,
            10.0,
        );
        assert!(routes.is_empty());
    }
}
