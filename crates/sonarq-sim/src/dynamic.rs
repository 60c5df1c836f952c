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

    /// How many parts the layer holds.
    pub(crate) fn len(&self) -> usize {
        self.parts.len()
    }

    /// Moves every part in place (`place(i, part)` rewrites part `i`, reusing its storage),
    /// then recomputes the boxes: [`Dynamic::set`] without reallocating.
    pub(crate) fn update(&mut self, mut place: impl FnMut(usize, &mut Part)) {
        for (i, (part, part_box)) in self.parts.iter_mut().zip(&mut self.boxes).enumerate() {
            place(i, part);
            *part_box = part.bounding_box();
        }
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
    #[cfg(test)]
    pub(crate) fn lower_fan(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        self.lower_fan_among(0..self.parts.len(), o, dirs, max, out);
    }

    /// Writes into `near` the indices, in order, of the parts whose boxes meet the box
    /// `[lo, hi]`: the only ones [`Dynamic::lower_fan_among`] and [`Dynamic::contains_among`]
    /// need for rays and points inside it.
    pub(crate) fn near(&self, [lo, hi]: [P2; 2], near: &mut Vec<usize>) {
        near.clear();
        let b = [lo[0], lo[1], hi[0], hi[1]];
        near.extend(
            self.boxes.iter().enumerate().filter(|(_, part_box)| boxes_meet(part_box, b)).map(|(i, _)| i),
        );
    }

    /// Lowers every `out[i]` (each at most `max`) to the distance along the unit ray
    /// `o + t dirs[i]` to the first boundary it meets of the parts of the indices `among`, when
    /// that is nearer; a ray starting inside a part is not stopped by it here.
    pub(crate) fn lower_fan_among(
        &self,
        among: impl IntoIterator<Item = usize>,
        o: P2,
        dirs: &[P2],
        max: f64,
        out: &mut [f64],
    ) {
        let k = dirs.len().min(out.len());
        let (dirs, out) = (&dirs[..k], &mut out[..k]);
        // A part that lowers ray `i` meets it before `out[i]`: inside the box of the rays'
        // segments so far, and within their farthest hit of `o` (both culls are conservative).
        let fan_box = fan_box(o, dirs, out);
        for (part, part_box) in among.into_iter().filter_map(|i| self.parts.get(i).zip(self.boxes.get(i))) {
            if !boxes_meet(part_box, fan_box) {
                continue;
            }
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
    #[cfg(test)]
    pub(crate) fn contains(&self, p: P2) -> bool {
        self.contains_among(0..self.parts.len(), p)
    }

    /// Whether `p` lies inside (or on) one of the parts of the indices `among`.
    pub(crate) fn contains_among(&self, among: impl IntoIterator<Item = usize>, p: P2) -> bool {
        among.into_iter().filter_map(|i| self.parts.get(i).zip(self.boxes.get(i))).any(|(part, b)| {
            p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3] && narrow::inside_part(p, part)
        })
    }
}

/// Slack of [`fan_box`], metres: far above the rounding of a ray's hit, far below any part.
const FAN_BOX_SLACK_M: f64 = 1e-9;

/// The box `[min_x, min_y, max_x, max_y]` of the ray segments from `o` along each unit
/// `dirs[i]` to `out[i]`, grown by [`FAN_BOX_SLACK_M`] (unbounded when a ray is).
fn fan_box(o: P2, dirs: &[P2], out: &[f64]) -> [f64; 4] {
    let mut b = [o[0], o[1], o[0], o[1]];
    for (&t, d) in out.iter().zip(dirs) {
        // `t · 0` of an unbounded ray would be NaN: such a ray spans its whole axis instead.
        for (k, dk) in d.iter().enumerate() {
            let end = if *dk == 0.0 { o[k] } else { o[k] + t * dk };
            b[k] = b[k].min(end);
            b[k + 2] = b[k + 2].max(end);
        }
    }
    [b[0] - FAN_BOX_SLACK_M, b[1] - FAN_BOX_SLACK_M, b[2] + FAN_BOX_SLACK_M, b[3] + FAN_BOX_SLACK_M]
}

/// Whether two boxes `[min_x, min_y, max_x, max_y]` overlap or touch.
fn boxes_meet(a: &[f64; 4], b: [f64; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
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

    /// A layer of one disc of `radius` centred at `c`.
    fn disc(c: P2, radius: f64) -> Dynamic {
        let mut d = Dynamic::default();
        d.set([Part::Disc(c, radius)]);
        d
    }

    #[test]
    fn a_mover_just_inside_the_range_is_hit_and_one_just_outside_never() {
        let (r, max) = (0.2, 5.0);
        let hit = disc([max + r - 1e-6, 0.0], r).cast_unit_ray([0.0, 0.0], [1.0, 0.0], max);
        assert!(hit.is_some_and(|t| (t - (max - 1e-6)).abs() < 1e-9), "just inside: {hit:?}");
        let miss = disc([max + r + 1e-6, 0.0], r).cast_unit_ray([0.0, 0.0], [1.0, 0.0], max);
        assert_eq!(miss, None, "just outside the range");
        // Beyond a nearer hit already found, the same disc lowers nothing.
        let mut out = [max - 1e-3];
        disc([max + r - 1e-6, 0.0], r).lower_fan([0.0, 0.0], &[[1.0, 0.0]], max, &mut out);
        assert_eq!(out, [max - 1e-3], "a nearer static hit stays");
    }

    #[test]
    fn the_fan_box_cull_keeps_a_mover_grazing_the_edge_ray_and_drops_one_beside_the_fan() {
        let (o, max, r) = ([1.0, -2.0], 5.0, 0.15);
        let half = 7.5_f64.to_radians();
        let dirs = [[half.cos(), -half.sin()], [1.0, 0.0], [half.cos(), half.sin()]];
        // A disc whose edge reaches 1e-7 m across the left ray at 3 m: that ray alone is lowered.
        let normal = [-half.sin(), half.cos()];
        let c = [
            o[0] + 3.0 * dirs[2][0] + (r - 1e-7) * normal[0],
            o[1] + 3.0 * dirs[2][1] + (r - 1e-7) * normal[1],
        ];
        let mut out = [max; 3];
        disc(c, r).lower_fan(o, &dirs, max, &mut out);
        assert!(out[2] < 3.0 && out[2] > 2.99, "the grazed ray is lowered to about 3 m: {out:?}");
        assert_eq!(out[..2], [max, max], "the other rays are not");
        // Within range of the apex but beside the fan (outside its box): nothing changes, and the
        // exact test agrees that no ray could have been lowered.
        let beside = disc([o[0] + 2.0, o[1] + 2.0], r);
        assert!(!boxes_meet(&beside.boxes[0], fan_box(o, &dirs, &[max; 3])), "culled by the box");
        let mut out = [max; 3];
        beside.lower_fan(o, &dirs, max, &mut out);
        assert_eq!(out, [max; 3]);
        for d in dirs {
            assert_eq!(narrow::nearest_disc(&[[o[0] + 2.0, o[1] + 2.0, r * r]], o, d, max), max);
        }
    }

    #[test]
    fn the_fan_box_of_an_unbounded_axis_ray_is_unbounded_along_it_only() {
        let b = fan_box([1.0, 2.0], &[[1.0, 0.0], [0.0, -1.0]], &[f64::INFINITY, 3.0]);
        assert!(b.iter().all(|v| !v.is_nan()), "no NaN from inf · 0: {b:?}");
        assert_eq!(b[2], f64::INFINITY);
        assert!((b[1] + 1.0).abs() < 1e-8 && (b[3] - 2.0).abs() < 1e-8 && (b[0] - 1.0).abs() < 1e-8, "{b:?}");
        let mut out = [f64::INFINITY];
        disc([50.0, 2.0], 0.5).lower_fan([1.0, 2.0], &[[1.0, 0.0]], f64::INFINITY, &mut out);
        assert!((out[0] - 48.5).abs() < 1e-12, "an unbounded ray still stops at a far disc: {out:?}");
    }

    #[test]
    fn near_keeps_the_parts_whose_boxes_meet_the_reach_box_in_order() {
        let d = layer();
        let mut near = vec![7];
        d.near([[2.5, -1.0], [4.0, 1.0]], &mut near);
        assert_eq!(near, [0], "the disc's box reaches 2.5 m; the box at y >= 2 does not");
        d.near([[1.0, 1.0], [2.5 - 1e-9, 2.0]], &mut near);
        assert_eq!(near, [1], "touching the box's corner, just short of the disc");
        d.near([[-10.0, -10.0], [10.0, 10.0]], &mut near);
        assert_eq!(near, [0, 1]);
        let mut out = [9.0];
        d.lower_fan_among(
            near.iter().copied().filter(|&i| i != 0),
            [0.0, 0.0],
            &[[1.0, 0.0]],
            10.0,
            &mut out,
        );
        assert_eq!(out, [9.0], "a part left out is not cast against");
    }

    #[test]
    fn update_in_place_matches_a_fresh_set() {
        let mut d = layer();
        let moved =
            [Part::Disc([4.0, 1.0], 0.5), Part::Convex(vec![[1.0, 2.0], [2.0, 2.0], [2.0, 3.0], [1.0, 3.0]])];
        d.update(|i, part| part.clone_from(&moved[i]));
        let mut fresh = Dynamic::default();
        fresh.set(moved);
        assert_eq!((d.parts, d.boxes), (fresh.parts, fresh.boxes));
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
