//! The dynamic-obstacle layer: solid parts that move between env steps (movers, other robots),
//! in world coordinates, with the exact f64 queries the robot's motion and sonars need beside
//! the static scene's — clearances of a rounded core, the clearance of a translation's sweep,
//! ray fans, and points inside a part.
//!
//! An empty layer answers every query at once (`f64::INFINITY` clearances, no hits), so a
//! static world pays nothing for it, and its numbers stay bit for bit those of a world without
//! the layer.

use crate::geom::{P2, points_box};
use crate::narrow::{self, MAX_CORE_POINTS, Part, cannot_be_nearer};
use crate::pose::Pose;
use crate::robot::{MAX_FOOTPRINT_POINTS, Robot};

/// Solid parts that move between steps, ready for clearance and ray queries. Refill it with
/// [`Dynamic::set`] whenever the parts move.
#[derive(Debug, Clone, Default)]
pub(crate) struct Dynamic {
    parts: Vec<Part>,
    /// Every part's bounding box `[min_x, min_y, max_x, max_y]`.
    boxes: Vec<[f64; 4]>,
}

impl Dynamic {
    /// Replaces the parts (and the boundaries sonar rays are cast against).
    pub(crate) fn set(&mut self, parts: impl IntoIterator<Item = Part>) {
        self.parts.clear();
        self.parts.extend(parts);
        self.boxes.clear();
        self.boxes.extend(self.parts.iter().map(Part::bounding_box));
    }

    /// Whether the layer holds no part (every query is then trivial).
    pub(crate) fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// Distance between the rounded convex core `(core, radius)` and the nearest part, capped
    /// at `max_m` (0 when touching or overlapping; `max_m` for an empty layer).
    pub(crate) fn clearance_within(&self, core: &[P2], radius: f64, max_m: f64) -> f64 {
        let core_box = points_box(core);
        let mut best = max_m;
        for (part, part_box) in self.parts.iter().zip(&self.boxes) {
            if !cannot_be_nearer(part_box, core_box, radius, best) {
                best = best.min(narrow::distance_to_part(core, radius, part));
            }
        }
        best
    }

    /// Distance between `robot`'s footprint at `pose` and the nearest part, capped at `max_m`.
    pub(crate) fn footprint_clearance_within(&self, robot: &Robot, pose: Pose, max_m: f64) -> f64 {
        if self.is_empty() {
            return max_m;
        }
        let mut core = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let (n, radius) = robot.core_at(pose, &mut core);
        self.clearance_within(&core[..n], radius, max_m)
    }

    /// The centre (of the bounding box) of the part nearest `robot`'s footprint at `pose`.
    pub(crate) fn nearest_centre(&self, robot: &Robot, pose: Pose) -> Option<P2> {
        let mut core = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let (n, radius) = robot.core_at(pose, &mut core);
        let distance = |part: &Part| narrow::distance_to_part(&core[..n], radius, part);
        let nearest = self.parts.iter().min_by(|a, b| distance(a).total_cmp(&distance(b)))?;
        let b = nearest.bounding_box();
        Some([0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])])
    }

    /// Clearance of the region `robot`'s footprint sweeps translating from `a` to `b` (the same
    /// heading, of `(sin, cos)` `heading`) from every part, capped at `max_m`.
    pub(crate) fn swept_clearance(
        &self,
        robot: &Robot,
        (a, b): (Pose, Pose),
        heading: (f64, f64),
        max_m: f64,
    ) -> f64 {
        if self.is_empty() {
            return max_m;
        }
        let mut ca = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let mut cb = [[0.0; 2]; MAX_FOOTPRINT_POINTS];
        let (na, radius) = robot.core_at_heading(a, heading, &mut ca);
        let (nb, _) = robot.core_at_heading(b, heading, &mut cb);
        // Nothing near the box of both copies: nothing near the sweep's hull, which lies inside it.
        let copies_box = points_box(ca[..na].iter().chain(&cb[..nb]));
        if self.boxes.iter().all(|part_box| cannot_be_nearer(part_box, copies_box, radius, max_m)) {
            return max_m;
        }
        sweep_clearance(&ca[..na], &cb[..nb], radius, |core, r| self.clearance_within(core, r, max_m))
    }

    /// Lowers every `out[i]` to the distance along the unit ray `o + t dirs[i]` to the first
    /// part boundary it meets, when that is nearer. A ray starting
    /// inside a part is not stopped by it here: test [`Dynamic::contains`] first.
    pub(crate) fn lower_fan(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        let k = dirs.len().min(out.len());
        let (dirs, out) = (&dirs[..k], &mut out[..k]);
        for (part, part_box) in self.parts.iter().zip(&self.boxes) {
            // A part whose box is no nearer than every ray's hit so far cannot lower any.
            let reach = out.iter().copied().fold(0.0, f64::max).min(max);
            if cannot_be_nearer(part_box, [o, o], 0.0, reach) {
                continue;
            }
            for (slot, d) in out.iter_mut().zip(dirs) {
                *slot = if let Part::Disc(c, r) = part {
                    narrow::nearest_disc(&[[c[0], c[1], r * r]], o, *d, *slot)
                } else {
                    let mut best = *slot;
                    part.for_each_edge(|a, b| best = best.min(ray_segment(o, *d, a, b)));
                    best
                };
            }
        }
    }

    /// Distance along the unit ray `o + t dir` to the first part boundary, or `None` within
    /// `max_m` (a ray starting inside a part hits it at 0).
    #[cfg(test)]
    pub(crate) fn cast_unit_ray(&self, o: P2, dir: P2, max_m: f64) -> Option<f64> {
        if self.contains(o) {
            return Some(0.0);
        }
        let mut hit = [max_m];
        self.lower_fan(o, &[dir], max_m, &mut hit);
        (hit[0] < max_m).then_some(hit[0])
    }

    /// Whether `p` lies inside (or on) a part.
    pub(crate) fn contains(&self, p: P2) -> bool {
        self.parts.iter().zip(&self.boxes).any(|(part, b)| {
            p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3] && narrow::inside_part(p, part)
        })
    }
}

/// Bisection steps of [`last_clear`] (2⁻⁴⁰ of the move).
const CLEAR_BISECTIONS: usize = 40;

/// How far along a move of length `len` its sweep stays clear: the largest `t` in `[0, len]`
/// (to 2⁻⁴⁰ of `len`) with `clear(t)`, for a `clear` that holds at 0 and, once false, stays
/// false (a sweep only grows); `len` itself when `clear(len)`.
pub(crate) fn last_clear(len: f64, clear: impl Fn(f64) -> bool) -> f64 {
    if clear(len) {
        return len;
    }
    let (mut lo, mut hi) = (0.0, len);
    for _ in 0..CLEAR_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if clear(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Distance along the unit ray `o + t d` to the segment `a b`, `f64::INFINITY` when it misses
/// (or runs parallel to it).
fn ray_segment(o: P2, d: P2, a: P2, b: P2) -> f64 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let w = [a[0] - o[0], a[1] - o[1]];
    let den = d[0] * e[1] - d[1] * e[0];
    if den == 0.0 {
        return f64::INFINITY;
    }
    let t = (w[0] * e[1] - w[1] * e[0]) / den;
    let s = (w[0] * d[1] - w[1] * d[0]) / den;
    if t >= 0.0 && (0.0..=1.0).contains(&s) { t } else { f64::INFINITY }
}

/// The clearance of the region a rounded convex core of `radius` sweeps translating from the
/// copy `a` to the copy `b` (the same vertices moved), as `clearance(core, radius)` measures it
/// for the sweep's hull: a point core sweeps a capsule (the segment between its copies).
pub(crate) fn sweep_clearance(a: &[P2], b: &[P2], radius: f64, clearance: impl Fn(&[P2], f64) -> f64) -> f64 {
    if a.len() == 1 && b.len() == 1 {
        return clearance(&[a[0], b[0]], radius);
    }
    let mut hull = [[0.0; 2]; MAX_CORE_POINTS];
    let h = narrow::translation_hull(a, b, &mut hull);
    clearance(&hull[..h], radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer() -> Dynamic {
        let mut d = Dynamic::default();
        d.set([
            Part::Disc([3.0, 0.0], 0.5),
            Part::Convex(vec![[0.0, 2.0], [1.0, 2.0], [1.0, 3.0], [0.0, 3.0]]),
        ]);
        d
    }

    #[test]
    fn rays_stop_at_discs_and_boxes_and_lower_only_nearer_hits() {
        let d = layer();
        let hit = d.cast_unit_ray([0.0, 0.0], [1.0, 0.0], 10.0).expect("the disc is hit");
        assert!((hit - 2.5).abs() < 1e-12, "disc at 2.5 m, got {hit}");
        let hit = d.cast_unit_ray([0.5, 0.0], [0.0, 1.0], 10.0).expect("the box is hit");
        assert!((hit - 2.0).abs() < 1e-12, "box at 2 m, got {hit}");
        assert_eq!(d.cast_unit_ray([0.0, 0.0], [-1.0, 0.0], 10.0), None, "nothing behind");
        let mut out = [1.0, 9.0];
        d.lower_fan([0.0, 0.0], &[[1.0, 0.0], [1.0, 0.0]], 10.0, &mut out);
        assert_eq!(out[0], 1.0, "a nearer static hit stays");
        assert!((out[1] - 2.5).abs() < 1e-12, "a farther one is lowered to the disc");
        assert_eq!(d.cast_unit_ray([0.5, 2.5], [1.0, 0.0], 10.0), Some(0.0), "inside a part");
    }

    #[test]
    fn an_empty_layer_answers_at_once() {
        let d = Dynamic::default();
        assert!(d.is_empty());
        assert_eq!(d.clearance_within(&[[0.0, 0.0]], 0.1, 7.0), 7.0);
        let mut out = [3.0];
        d.lower_fan([0.0, 0.0], &[[1.0, 0.0]], 10.0, &mut out);
        assert_eq!(out[0], 3.0);
    }

    #[test]
    fn a_capsule_sweep_measures_the_nearest_approach_on_the_way() {
        let d = layer();
        let c =
            sweep_clearance(&[[0.0, 0.0]], &[[6.0, 0.0]], 0.1, |core, r| d.clearance_within(core, r, 9.0));
        assert_eq!(c, 0.0, "the sweep passes through the disc");
        let c =
            sweep_clearance(&[[0.0, -1.0]], &[[6.0, -1.0]], 0.1, |core, r| d.clearance_within(core, r, 9.0));
        assert!((c - 0.4).abs() < 1e-12, "passes 0.4 m below the disc, got {c}");
    }
}
