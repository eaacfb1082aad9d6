//! A shortest path around the obstacles: the visibility graph of the obstacles inflated by
//! a margin (each approximated by a circumscribed polygon), searched with A*.

use model::Shape;

/// Vertices per inflated obstacle polygon.
pub(crate) const POLY_VERTICES: usize = 24;

/// Shortest polyline from `start` to `goal` that avoids every obstacle grown by `margin_m`
/// and stays in the box `[lo, hi]`. Returns the waypoints (start and goal included); falls
/// back to the straight segment when no path exists in the graph.
pub fn shortest_path(
    start: [f64; 2],
    goal: [f64; 2],
    obstacles: &[Shape],
    margin_m: f64,
    lo: [f64; 2],
    hi: [f64; 2],
) -> Vec<[f64; 2]> {
    let grown: Vec<Shape> = obstacles.iter().map(|e| e.inflated(margin_m)).collect();
    let mut pts = vec![start, goal];
    for e in &grown {
        for k in 0..POLY_VERTICES {
            let p = polygon_vertex(e, k);
            if is_free_vertex(p, &grown, lo, hi) {
                pts.push(p);
            }
        }
    }
    let visible = |a: [f64; 2], b: [f64; 2]| grown.iter().all(|o| !o.segment_enters(a, b));
    let Some(prev) = graph_search(&pts, &visible, 1.0) else {
        return vec![start, goal];
    };
    let mut path = vec![goal];
    let mut k = 1;
    while prev[k] != usize::MAX {
        k = prev[k];
        path.push(pts[k]);
    }
    path.reverse();
    path
}

/// Vertex `k` of the polygon circumscribed about `e` with [`POLY_VERTICES`] vertices,
/// slightly outside it (vertex radius factor 1/cos(π/n), plus 0.1 %).
///
/// For p > 2 the vertices are the boundary points at the same polar angles, scaled by the
/// same factor from the centre: outside the shape (it is star-shaped about its centre),
/// which is all the visibility graph needs (its edges are tested against the shapes).
pub(crate) fn polygon_vertex(e: &Shape, k: usize) -> [f64; 2] {
    let n = POLY_VERTICES as f64;
    let scale = 1.0 / (std::f64::consts::PI / n).cos() * 1.001;
    let th = 2.0 * std::f64::consts::PI * (k % POLY_VERTICES) as f64 / n;
    e.scaled_boundary_point(th, scale)
}

/// True when `p` lies in the box `[lo, hi]` and outside every shape of `grown`.
pub(crate) fn is_free_vertex(p: [f64; 2], grown: &[Shape], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let inside_box = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1];
    inside_box && grown.iter().all(|o| o.h(p[0], p[1]) >= 0.0)
}

/// The predecessors of the shortest path from vertex 0 to vertex 1 of the graph on `pts`
/// whose edges are the visible pairs (lengths: the distances), or None when vertex 1 cannot
/// be reached. `heuristic` weighs the straight-line distance to vertex 1 in the choice of
/// the next vertex: 0 is Dijkstra's search, 1 A*, which expands fewer vertices (each
/// expansion tests the visibility of every other vertex, against every obstacle) and, the
/// distance being a consistent heuristic, finds the same shortest distance.
fn graph_search(
    pts: &[[f64; 2]],
    visible: &dyn Fn([f64; 2], [f64; 2]) -> bool,
    heuristic: f64,
) -> Option<Vec<usize>> {
    let n = pts.len();
    let goal = pts[1];
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut done = vec![false; n];
    let to_goal: Vec<f64> = pts
        .iter()
        .map(|p| heuristic * (p[0] - goal[0]).hypot(p[1] - goal[1]))
        .collect();
    dist[0] = 0.0;
    for _ in 0..n {
        let mut u = usize::MAX;
        let mut best = f64::INFINITY;
        for i in 0..n {
            if !done[i] && dist[i] + to_goal[i] < best {
                best = dist[i] + to_goal[i];
                u = i;
            }
        }
        if u == usize::MAX || u == 1 {
            break;
        }
        done[u] = true;
        for v in 0..n {
            if done[v] || v == u {
                continue;
            }
            let d = (pts[u][0] - pts[v][0]).hypot(pts[u][1] - pts[v][1]);
            if dist[u] + d < dist[v] && visible(pts[u], pts[v]) {
                dist[v] = dist[u] + d;
                prev[v] = u;
            }
        }
    }
    dist[1].is_finite().then_some(prev)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_avoids_obstacles_and_is_short() {
        let obs = [Shape::ellipse([5.0, 5.0], [2.0, 2.0])];
        let p = shortest_path(
            [0.0, 0.0],
            [10.0, 10.0],
            &obs,
            0.5,
            [-5.0, -5.0],
            [15.0, 15.0],
        );
        assert!(p.len() >= 3);
        for w in p.windows(2) {
            assert!(!obs[0].inflated(0.49).segment_enters(w[0], w[1]));
        }
        let len: f64 = p
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        // straight line is 14.14; going around a 2.5 m circle costs a little more
        assert!(len > 14.15 && len < 16.0, "len {len}");
    }

    /// Random fields of circles and ellipses: A* finds Dijkstra's shortest distance.
    #[test]
    fn a_star_finds_the_dijkstra_distance() {
        let mut state = 7_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let length = |pts: &[[f64; 2]], prev: &[usize]| {
            let (mut k, mut len) = (1, 0.0);
            while prev[k] != usize::MAX {
                let j = prev[k];
                len += (pts[k][0] - pts[j][0]).hypot(pts[k][1] - pts[j][1]);
                k = j;
            }
            len
        };
        let mut detours = 0;
        for _ in 0..20 {
            let obs: Vec<Shape> = (0..12)
                .map(|_| {
                    Shape::ellipse(
                        [4.0 + 32.0 * next(), 4.0 + 32.0 * next()],
                        [0.5 + 3.0 * next(), 0.5 + 3.0 * next()],
                    )
                })
                .collect();
            let mut pts = vec![[0.0, 0.0], [40.0, 40.0]];
            for e in &obs {
                for k in 0..POLY_VERTICES {
                    let th = 2.0 * std::f64::consts::PI * k as f64 / POLY_VERTICES as f64;
                    let p = [
                        e.center[0] + 1.01 * e.radii[0] * th.cos(),
                        e.center[1] + 1.01 * e.radii[1] * th.sin(),
                    ];
                    if obs.iter().all(|o| o.h(p[0], p[1]) >= 0.0) {
                        pts.push(p);
                    }
                }
            }
            let visible = |a: [f64; 2], b: [f64; 2]| obs.iter().all(|o| !o.segment_enters(a, b));
            let dijkstra = graph_search(&pts, &visible, 0.0).expect("reachable");
            let a_star = graph_search(&pts, &visible, 1.0).expect("reachable");
            let (ld, la) = (length(&pts, &dijkstra), length(&pts, &a_star));
            assert!((ld - la).abs() <= 1e-9 * ld, "Dijkstra {ld}, A* {la}");
            if ld > 40.0 * 2f64.sqrt() + 1e-6 {
                detours += 1;
            }
        }
        // the fields are not all trivial
        assert!(
            detours >= 10,
            "{detours} of 20 fields block the straight line"
        );
    }

    #[test]
    fn free_space_gives_straight_line() {
        let p = shortest_path([0.0, 0.0], [10.0, 0.0], &[], 0.5, [-1.0, -1.0], [11.0, 1.0]);
        assert_eq!(p.len(), 2);
    }
}
