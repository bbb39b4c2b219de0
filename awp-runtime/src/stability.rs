//! How close a machine is to tipping: the centre of pressure of its tyre
//! forces and its distance to the nearest edge of the support polygon,
//! the convex hull of the wheels' contact points (the wheel-centre
//! markers projected onto the ground plane x–z of ground axes).
//!
//! The centre of pressure of forces Fᵢ ≥ 0 at points pᵢ, Σ Fᵢ·pᵢ / Σ Fᵢ,
//! lies in their convex hull, so the margin is ≥ 0: 0 exactly when the
//! machine rests on one edge (two wheels of one side carry it all: a
//! tipping line) or one wheel.

use serde::{Deserialize, Serialize};

/// The centre of pressure and the margin of one state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Support {
    /// Centre of pressure (m, ground axes): x and z.
    pub cop: [f64; 2],
    /// Distance (m) from the centre of pressure to the nearest edge of the
    /// support polygon, positive inside.
    pub margin: f64,
    /// That edge: the indices of its two wheels.
    pub edge: [usize; 2],
}

/// 2-D cross product of (b − a) and (c − a): positive when c is left of
/// a→b.
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Reused buffers of the hull: a run asks for the support at every row,
/// and allocating them each time cost a tenth of the run.
#[derive(Clone, Debug, Default)]
pub struct HullScratch {
    order: Vec<usize>,
    hull: Vec<usize>,
    /// The contact points and forces being weighed.
    pub points: Vec<[f64; 2]>,
    pub forces: Vec<f64>,
}

/// The convex hull of `points`, counter-clockwise, as indices (Andrew's
/// monotone chain; collinear points left out).
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<usize> {
    let mut scratch = HullScratch::default();
    hull_into(points, &mut scratch);
    scratch.hull
}

/// [`convex_hull`] into `scratch.hull`: the hull already there when it is
/// still the hull of `points` (the wheels move little from one row to
/// the next), else Andrew's monotone chain.
fn hull_into(points: &[[f64; 2]], scratch: &mut HullScratch) {
    if still_the_hull(points, &scratch.hull) {
        start_at_lowest(points, &mut scratch.hull);
        return;
    }
    monotone_chain(points, scratch);
}

/// Whether `hull` (indices into `points`, counter-clockwise) is the
/// convex hull of `points` as the monotone chain gives it: a strictly
/// convex polygon (no collinear vertex) with every other point strictly
/// inside.
fn still_the_hull(points: &[[f64; 2]], hull: &[usize]) -> bool {
    let n = hull.len();
    if n < 3 || hull.iter().any(|&i| i >= points.len()) {
        return false;
    }
    let at = |k: usize| points[hull[k]];
    // Each vertex strictly left of the edge of the two before it, round
    // the polygon (the vertices carried along rather than indexed modulo
    // n: this runs at every row).
    let (mut a, mut b) = (at(n - 2), at(n - 1));
    for k in 0..n {
        let c = at(k);
        // Negated so that a NaN cross product refuses the hull too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(cross(a, b, c) > 0.0) {
            return false;
        }
        (a, b) = (b, c);
    }
    let inside = |p: [f64; 2]| {
        let mut a = at(n - 1);
        (0..n).all(|k| {
            let b = at(k);
            let left = cross(a, b, p) > 0.0;
            a = b;
            left
        })
    };
    points.len() == n
        || (0..points.len())
            .filter(|i| !hull.contains(i))
            .all(|i| inside(points[i]))
}

/// Turns a counter-clockwise hull to start at its lowest point by (x, z),
/// where the monotone chain starts it.
fn start_at_lowest(points: &[[f64; 2]], hull: &mut [usize]) {
    let lower =
        |p: [f64; 2], q: [f64; 2]| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])).is_lt();
    // The first of equally low points, as `min_by` picks.
    let mut lowest = 0;
    for k in 1..hull.len() {
        if lower(points[hull[k]], points[hull[lowest]]) {
            lowest = k;
        }
    }
    hull.rotate_left(lowest);
}

/// The convex hull of `points` into `scratch.hull` by Andrew's monotone
/// chain.
fn monotone_chain(points: &[[f64; 2]], scratch: &mut HullScratch) {
    let HullScratch { order, hull, .. } = scratch;
    order.clear();
    order.extend(0..points.len());
    order.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
    });
    hull.clear();
    if order.len() < 3 {
        hull.extend_from_slice(order);
        return;
    }
    for pass in 0..2 {
        let start = hull.len();
        for k in 0..order.len() {
            let i = if pass == 0 {
                order[k]
            } else {
                order[order.len() - 1 - k]
            };
            while hull.len() >= start + 2
                && cross(
                    points[hull[hull.len() - 2]],
                    points[hull[hull.len() - 1]],
                    points[i],
                ) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        // The last point of each chain starts the other.
        hull.pop();
    }
}

/// The support of forces `forces` (N, negative ones taken as 0) at
/// contact points `points` (m): `None` while no tyre carries load.
pub fn support(points: &[[f64; 2]], forces: &[f64]) -> Option<Support> {
    let mut scratch = HullScratch {
        points: points.to_vec(),
        forces: forces.to_vec(),
        ..HullScratch::default()
    };
    support_of(&mut scratch)
}

/// [`support`] of `scratch.points` and `scratch.forces`, without
/// allocating once the buffers have grown.
pub fn support_of(scratch: &mut HullScratch) -> Option<Support> {
    let total: f64 = scratch.forces.iter().map(|f| f.max(0.0)).sum();
    // No load (or NaN forces): undefined.
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let mut cop = [0.0; 2];
    for (p, f) in scratch.points.iter().zip(&scratch.forces) {
        let w = f.max(0.0) / total;
        cop[0] += w * p[0];
        cop[1] += w * p[1];
    }
    let points = std::mem::take(&mut scratch.points);
    hull_into(&points, scratch);
    let mut result = margin_in(&points, &scratch.hull, cop);
    // A centre of pressure is inside by construction: rounding aside.
    result.margin = result.margin.max(0.0);
    scratch.points = points;
    Some(result)
}

/// The signed distance (m, positive inside) from `point` (x, z) to the
/// nearest edge of the convex hull of `points`, and that edge: where a
/// centre of gravity stands against its wheels' support polygon.
pub fn margin_of(points: &[[f64; 2]], point: [f64; 2]) -> Support {
    let hull = convex_hull(points);
    margin_in(points, &hull, point)
}

/// The signed distance from `cop` to the nearest edge of the hull `hull`
/// of `points`, positive inside (0 for a hull without area).
fn margin_in(points: &[[f64; 2]], hull: &[usize], cop: [f64; 2]) -> Support {
    if hull.len() < 3 {
        // The wheels in one line: no area, the machine on its edge.
        let edge = [hull[0], *hull.last().unwrap_or(&hull[0])];
        return Support {
            cop,
            margin: 0.0,
            edge,
        };
    }
    let mut best = (f64::INFINITY, [0, 0]);
    let n = hull.len();
    for k in 0..n {
        // Edge k runs from vertex k to vertex k + 1 (the last to the first).
        let (a, b) = (hull[k], hull[if k + 1 < n { k + 1 } else { 0 }]);
        // Machine sizes, far from overflow: no need for hypot's care.
        let (dx, dz) = (points[b][0] - points[a][0], points[b][1] - points[a][1]);
        let length = (dx * dx + dz * dz).sqrt();
        let distance = cross(points[a], points[b], cop) / length;
        if distance < best.0 {
            best = (distance, [a, b]);
        }
    }
    Support {
        cop,
        margin: best.0,
        edge: best.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXACT: f64 = 1e-12;

    /// A 2.4 m by 1.9 m rectangle: front left, front right, rear left,
    /// rear right at x = ±1.2, z = ∓0.95.
    const RECTANGLE: [[f64; 2]; 4] = [[1.2, -0.95], [1.2, 0.95], [-1.2, -0.95], [-1.2, 0.95]];

    #[test]
    fn equal_loads_put_the_centre_in_the_middle() {
        let s = support(&RECTANGLE, &[1.0; 4]).unwrap();
        assert!(s.cop[0].abs() < EXACT && s.cop[1].abs() < EXACT);
        // The nearer edges are the sides, 0.95 m away.
        assert!((s.margin - 0.95).abs() < EXACT, "{s:?}");
    }

    #[test]
    fn a_hand_calculation() {
        // 30 kN front left, 10 kN front right, 20 kN on each rear wheel:
        // x = 1.2·(40 − 40)/80 = 0; z = 0.95·(−30 + 10 − 20 + 20)/80 = −0.2375.
        let s = support(&RECTANGLE, &[30e3, 10e3, 20e3, 20e3]).unwrap();
        assert!(s.cop[0].abs() < EXACT, "{s:?}");
        assert!((s.cop[1] + 0.2375).abs() < EXACT, "{s:?}");
        // The left side (z = −0.95) is 0.7125 m away: the margin, its edge
        // the two left wheels.
        assert!((s.margin - 0.7125).abs() < EXACT, "{s:?}");
        let mut edge = s.edge;
        edge.sort();
        assert_eq!(edge, [0, 2]);
    }

    #[test]
    fn resting_on_one_side_or_one_wheel_is_no_margin() {
        let s = support(&RECTANGLE, &[5.0, 0.0, 7.0, 0.0]).unwrap();
        assert!(s.margin.abs() < EXACT, "{s:?}");
        let mut edge = s.edge;
        edge.sort();
        assert_eq!(edge, [0, 2]);
        let s = support(&RECTANGLE, &[0.0, 0.0, 0.0, 3.0]).unwrap();
        assert!(s.margin.abs() < EXACT && s.cop == RECTANGLE[3], "{s:?}");
        // No load at all: undefined; a negative (numerical) force is none.
        assert_eq!(support(&RECTANGLE, &[0.0; 4]), None);
        assert_eq!(support(&RECTANGLE, &[-0.4, 0.0, 0.0, 0.0]), None);
    }

    #[test]
    fn a_point_that_is_not_a_number_never_keeps_the_hull() {
        let triangle = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(still_the_hull(&triangle, &[0, 1, 2]));
        for k in 0..3 {
            for axis in 0..2 {
                let mut points = triangle;
                points[k][axis] = f64::NAN;
                assert!(!still_the_hull(&points, &[0, 1, 2]), "{points:?}");
            }
        }
    }

    #[test]
    fn a_hull_kept_from_the_last_points_is_the_one_the_chain_gives() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut scratch = HullScratch::default();
        let mut reused = 0;
        for _ in 0..2000 {
            // Four to six wheels, moving a little or a lot between rows,
            // some of them into a line or inside the others.
            let n = rng.gen_range(4..7);
            let spread = if rng.gen_bool(0.5) { 1e-3 } else { 1.0 };
            let points: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let base = RECTANGLE[i % 4];
                    let jitter = |r: &mut rand_chacha::ChaCha8Rng| spread * r.gen_range(-1.0..1.0);
                    let p = [base[0] + jitter(&mut rng), base[1] + jitter(&mut rng)];
                    if i >= 4 && rng.gen_bool(0.5) {
                        [0.5 * p[0], 0.5 * p[1]]
                    } else {
                        p
                    }
                })
                .collect();
            reused += usize::from(still_the_hull(&points, &scratch.hull));
            hull_into(&points, &mut scratch);
            let mut fresh = HullScratch::default();
            monotone_chain(&points, &mut fresh);
            assert_eq!(scratch.hull, fresh.hull, "{points:?}");
        }
        assert!(reused > 100, "the kept hull was reused {reused} times");
    }

    #[test]
    fn the_hull_leaves_out_inner_and_collinear_points() {
        let points = [
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [1.0, 1.0],
        ];
        let mut hull = convex_hull(&points);
        hull.sort();
        assert_eq!(hull, vec![0, 1, 3, 4]);
        // Three wheels in a line: a segment, margin 0.
        let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(support(&line, &[1.0, 1.0, 1.0]).unwrap().margin, 0.0);
    }
}
