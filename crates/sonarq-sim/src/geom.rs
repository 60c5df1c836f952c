//! Small f64 planar-geometry helpers used to validate and triangulate world shapes.

/// A point in metres.
pub(crate) type P2 = [f64; 2];

/// Largest accepted coordinate or size magnitude, metres (rapier works in f32: beyond this its
/// resolution would be coarser than a millimetre).
pub const MAX_COORD_M: f64 = 1.0e5;

/// The bounding box `[lo, hi]` of `points` (empty: `lo` +∞, `hi` −∞).
pub(crate) fn points_box<'a>(points: impl IntoIterator<Item = &'a P2>) -> [P2; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    [lo, hi]
}

/// Twice the signed area of the polygon `pts` (positive when counter-clockwise).
pub(crate) fn signed_area2(pts: &[P2]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let a = pts[i];
            let b = pts[(i + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// The z component of (b − a) × (c − a).
pub(crate) fn cross(a: P2, b: P2, c: P2) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether the counter-clockwise polygon `pts` is convex (collinear vertices allowed).
pub(crate) fn is_convex_ccw(pts: &[P2]) -> bool {
    let n = pts.len();
    let scale = bbox_diag(pts).max(f64::MIN_POSITIVE);
    (0..n).all(|i| cross(pts[i], pts[(i + 1) % n], pts[(i + 2) % n]) >= -1e-12 * scale * scale)
}

/// Length of the diagonal of the bounding box of `pts`.
fn bbox_diag(pts: &[P2]) -> f64 {
    let [lo, hi] = points_box(pts);
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt()
}

/// Whether closed segments `a0 a1` and `b0 b1` intersect (touching counts).
pub(crate) fn segments_intersect(a0: P2, a1: P2, b0: P2, b1: P2) -> bool {
    let d1 = cross(b0, b1, a0);
    let d2 = cross(b0, b1, a1);
    let d3 = cross(a0, a1, b0);
    let d4 = cross(a0, a1, b1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(b0, b1, a0))
        || (d2 == 0.0 && on_segment(b0, b1, a1))
        || (d3 == 0.0 && on_segment(a0, a1, b0))
        || (d4 == 0.0 && on_segment(a0, a1, b1))
}

/// Whether `p`, known to be collinear with `a b`, lies within its bounding box.
fn on_segment(a: P2, b: P2, p: P2) -> bool {
    p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
}

/// Whether the closed polygon `pts` is simple: no two non-adjacent edges touch.
pub(crate) fn is_simple(pts: &[P2]) -> bool {
    let n = pts.len();
    for i in 0..n {
        let (a0, a1) = (pts[i], pts[(i + 1) % n]);
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (b0, b1) = (pts[j], pts[(j + 1) % n]);
            if segments_intersect(a0, a1, b0, b1) {
                return false;
            }
        }
    }
    true
}

/// Whether `p` is inside or on the boundary of triangle `a b c` (counter-clockwise).
fn in_closed_triangle(a: P2, b: P2, c: P2, p: P2) -> bool {
    cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
}

/// Ear-clipping triangulation of a simple counter-clockwise polygon. Returns index triples, or
/// `None` when no ear can be found (a degenerate or self-intersecting input). Vertices where
/// the boundary runs straight on are dropped first; an ear is accepted only when no other
/// vertex lies inside or on it, so no triangle ever bridges a reflex corner.
pub(crate) fn triangulate(pts: &[P2]) -> Option<Vec<[usize; 3]>> {
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    let mut k = 0;
    while idx.len() > 3 && k < idx.len() {
        let m = idx.len();
        let (a, b, c) = (pts[idx[(k + m - 1) % m]], pts[idx[k]], pts[idx[(k + 1) % m]]);
        if cross(a, b, c) == 0.0 {
            idx.remove(k);
            k = 0;
        } else {
            k += 1;
        }
    }
    let mut tris = Vec::with_capacity(pts.len().saturating_sub(2));
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&k| {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
            cross(a, b, c) > 0.0
                && idx.iter().all(|&j| j == ia || j == ib || j == ic || !in_closed_triangle(a, b, c, pts[j]))
        })?;
        tris.push([idx[(ear + m - 1) % m], idx[ear], idx[(ear + 1) % m]]);
        idx.remove(ear);
    }
    if let [a, b, c] = idx[..]
        && cross(pts[a], pts[b], pts[c]) > 0.0
    {
        tris.push([a, b, c]);
    }
    Some(tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_is_convex_and_simple_and_ccw() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(signed_area2(&sq) > 0.0);
        assert!(is_convex_ccw(&sq));
        assert!(is_simple(&sq));
        assert_eq!(triangulate(&sq).map(|t| t.len()), Some(2));
    }

    #[test]
    fn bowtie_is_not_simple() {
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(!is_simple(&bow));
    }

    #[test]
    fn l_shape_triangulates_into_n_minus_2_triangles_covering_its_area() {
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        assert!(!is_convex_ccw(&l));
        let tris = triangulate(&l).expect("an L shape is triangulable");
        assert_eq!(tris.len(), 4);
        let area: f64 = tris.iter().map(|t| signed_area2(&[l[t[0]], l[t[1]], l[t[2]]])).sum();
        assert!((area - signed_area2(&l)).abs() < 1e-12, "area {area}");
    }

    #[test]
    fn touching_segments_intersect() {
        assert!(segments_intersect([0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]));
        assert!(!segments_intersect([0.0, 0.0], [1.0, 0.0], [0.0, 0.1], [1.0, 0.1]));
    }
}
