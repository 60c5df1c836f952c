//! Exact f64 distances between the robot and obstacle parts: the narrow phase behind every
//! clearance check (the broad phase is rapier's BVH).
//!
//! parry's GJK distance works in f32 with a relative tolerance and can be off by a millimetre
//! or more next to long wall segments (measured: 1.09 mm reported for a 35 µm overlap with an
//! 8 m wall), too coarse for a motion check that stops a millimetre short of contact. Every
//! shape here is a *rounded convex core*: a point, a segment or a convex polygon, grown by a
//! radius. Their distance is the distance of the cores (0 if they overlap) minus both radii.

pub(crate) use crate::geom::P2;

/// No motion ends with the footprint closer than this (metres) to an obstacle; a start or
/// random pose keeps at least as much.
pub const MIN_CLEARANCE_M: f64 = 2.5e-4;

/// A translation that hits something stops this far (metres) from the contact.
pub const CONTACT_SKIN_M: f64 = 1e-3;

/// The most vertices a convex core may have here (polygon footprints are validated to fit,
/// a translation's swept hull has at most twice as many).
pub(crate) const MAX_CORE_POINTS: usize = 64;

/// One static obstacle part, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Part {
    /// A wall segment.
    Segment(P2, P2),
    /// A solid convex polygon, counter-clockwise.
    Convex(Vec<P2>),
    /// A solid disc.
    Disc(P2, f64),
}

impl Part {
    /// The part's bounding box `[min_x, min_y, max_x, max_y]`.
    pub(crate) fn bounding_box(&self) -> [f64; 4] {
        let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        let mut add = |p: P2, r: f64| {
            b[0] = b[0].min(p[0] - r);
            b[1] = b[1].min(p[1] - r);
            b[2] = b[2].max(p[0] + r);
            b[3] = b[3].max(p[1] + r);
        };
        match self {
            Part::Segment(p, q) => {
                add(*p, 0.0);
                add(*q, 0.0);
            }
            Part::Convex(pts) => pts.iter().for_each(|p| add(*p, 0.0)),
            Part::Disc(c, r) => add(*c, *r),
        }
        b
    }
}

impl Part {
    /// Calls `f` with every straight edge of the part's boundary: a segment's one edge, a
    /// polygon's edges in order; none for a disc.
    pub(crate) fn for_each_edge(&self, mut f: impl FnMut(P2, P2)) {
        match self {
            Part::Segment(a, b) => f(*a, *b),
            Part::Convex(pts) => (0..pts.len()).for_each(|i| f(pts[i], pts[(i + 1) % pts.len()])),
            Part::Disc(..) => {}
        }
    }
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross3(a: P2, b: P2, c: P2) -> f64 {
    let (u, v) = (sub(b, a), sub(c, a));
    u[0] * v[1] - u[1] * v[0]
}

fn point_segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let ab = sub(b, a);
    let ap = sub(p, a);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (dx, dy) = (ap[0] - t * ab[0], ap[1] - t * ab[1]);
    // Not `hypot`: world coordinates are bounded (±1e5 m), so the squares cannot overflow,
    // and libm's `hypot` was 8 % of an env step.
    (dx * dx + dy * dy).sqrt()
}

fn on_box(a: P2, b: P2, p: P2) -> bool {
    p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
}

/// Whether closed segments `a0 a1` and `b0 b1` share a point.
fn segments_touch(a0: P2, a1: P2, b0: P2, b1: P2) -> bool {
    let d1 = cross3(b0, b1, a0);
    let d2 = cross3(b0, b1, a1);
    let d3 = cross3(a0, a1, b0);
    let d4 = cross3(a0, a1, b1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_box(b0, b1, a0))
        || (d2 == 0.0 && on_box(b0, b1, a1))
        || (d3 == 0.0 && on_box(a0, a1, b0))
        || (d4 == 0.0 && on_box(a0, a1, b1))
}

fn segment_segment_distance(a0: P2, a1: P2, b0: P2, b1: P2) -> f64 {
    if segments_touch(a0, a1, b0, b1) {
        return 0.0;
    }
    point_segment_distance(a0, b0, b1)
        .min(point_segment_distance(a1, b0, b1))
        .min(point_segment_distance(b0, a0, a1))
        .min(point_segment_distance(b1, a0, a1))
}

/// Whether `p` is inside or on the counter-clockwise convex polygon `poly` (3+ points).
fn inside_convex(poly: &[P2], p: P2) -> bool {
    let n = poly.len();
    n >= 3 && (0..n).all(|i| cross3(poly[i], poly[(i + 1) % n], p) >= 0.0)
}

/// The `i`-th edge of a core: a polygon's edges cyclically; a segment's one edge; a point's
/// degenerate edge.
fn edge(core: &[P2], i: usize) -> (P2, P2) {
    match core.len() {
        1 => (core[0], core[0]),
        2 => (core[0], core[1]),
        n => (core[i], core[(i + 1) % n]),
    }
}

fn edge_count(core: &[P2]) -> usize {
    if core.len() <= 2 { 1 } else { core.len() }
}

/// Distance between two convex cores (points, segments or counter-clockwise convex polygons);
/// 0 when they touch or overlap.
pub(crate) fn core_distance(a: &[P2], b: &[P2]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::INFINITY;
    }
    if a.iter().any(|&p| inside_convex(b, p)) || b.iter().any(|&p| inside_convex(a, p)) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for i in 0..edge_count(a) {
        let (a0, a1) = edge(a, i);
        for j in 0..edge_count(b) {
            let (b0, b1) = edge(b, j);
            best = best.min(segment_segment_distance(a0, a1, b0, b1));
            if best == 0.0 {
                return 0.0;
            }
        }
    }
    best
}

/// Distance between the rounded core `(a, ra)` and `part`; 0 when they touch or overlap.
pub(crate) fn distance_to_part(a: &[P2], ra: f64, part: &Part) -> f64 {
    let d = match part {
        Part::Segment(p, q) => core_distance(a, &[*p, *q]) - ra,
        Part::Convex(pts) => core_distance(a, pts) - ra,
        Part::Disc(c, r) => core_distance(a, std::slice::from_ref(c)) - ra - r,
    };
    d.max(0.0)
}

/// Whether a part with bounding box `[min_x, min_y, max_x, max_y]` is surely no nearer than
/// `best` to a core of `radius` whose points lie in `core_box`: the gap between the boxes
/// bounds their distance from below.
pub(crate) fn cannot_be_nearer(part_box: &[f64; 4], core_box: [P2; 2], radius: f64, best: f64) -> bool {
    let [lo, hi] = core_box;
    let gx = (part_box[0] - hi[0]).max(lo[0] - part_box[2]).max(0.0);
    let gy = (part_box[1] - hi[1]).max(lo[1] - part_box[3]).max(0.0);
    let q = gx * gx + gy * gy;
    // Farther than `best + radius` by a relative margin far above rounding's: the test below
    // surely holds too, so its square root is spared (the answer is the same bit for bit).
    let reach = best + radius;
    if radius >= 0.0 && best >= 0.0 && reach > 0.0 && q > reach * reach * FAR_SQUARED_MARGIN {
        return true;
    }
    // (A plain square root: coordinates are bounded, and libm's `hypot` is slow here.)
    q.sqrt() - radius >= best
}

/// The relative margin on squared distances under which [`cannot_be_nearer`] answers without a
/// square root: `1 + 1e-9`, some 10⁶ times the rounding of the exact test.
const FAR_SQUARED_MARGIN: f64 = 1.0 + 1e-9;

/// Whether `a` comes before `b` in (x, y) order, each coordinate by `f64::total_cmp` (a total
/// order: points that tie are bit-identical, so every sort of a point list agrees).
fn lex_less(a: P2, b: P2) -> bool {
    // Distinct x decide by a plain comparison (`total_cmp` agrees whenever `<` or `>` holds);
    // only equal x (or NaN, or ±0) need the full order.
    if a[0] < b[0] {
        true
    } else if a[0] > b[0] {
        false
    } else {
        a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])).is_lt()
    }
}

/// Sorts `pts` into (x, y) order by insertion: linear time for input that is nearly sorted
/// already, which is how [`translation_hull`] hands it over.
fn sort_nearly_sorted(pts: &mut [P2]) {
    for i in 1..pts.len() {
        let p = pts[i];
        let mut j = i;
        while j > 0 && lex_less(p, pts[j - 1]) {
            pts[j] = pts[j - 1];
            j -= 1;
        }
        pts[j] = p;
    }
}

/// The convex hull of `pts` (counter-clockwise from the least point in (x, y) order,
/// collinear points dropped), written into `out`; returns its length. Sorts `pts` in place
/// (Andrew's monotone chain), fastest when they come nearly sorted.
pub(crate) fn convex_hull(pts: &mut [P2], out: &mut [P2; MAX_CORE_POINTS]) -> usize {
    sort_nearly_sorted(pts);
    let mut k = 0;
    for &p in pts.iter() {
        while k >= 2 && cross3(out[k - 2], out[k - 1], p) <= 0.0 {
            k -= 1;
        }
        if k < MAX_CORE_POINTS {
            out[k] = p;
            k += 1;
        }
    }
    let lower = k + 1;
    for &p in pts.iter().rev().skip(1) {
        while k >= lower && cross3(out[k - 2], out[k - 1], p) <= 0.0 {
            k -= 1;
        }
        if k < MAX_CORE_POINTS {
            out[k] = p;
            k += 1;
        }
    }
    // The last point repeats the first.
    k.saturating_sub(1).max(usize::from(!pts.is_empty()))
}

/// Most vertices of one copy in [`translation_hull`].
const MAX_COPY_POINTS: usize = MAX_CORE_POINTS / 2;

/// The vertex indices of the counter-clockwise convex polygon `poly` (at most
/// [`MAX_COPY_POINTS`] vertices) in (x, y) order, up to rounding: from the least vertex, the
/// counter-clockwise (lower) and clockwise (upper) chains both run in increasing x, and are
/// merged. Rounding can leave near-ties out of order; callers sort the result afterwards.
fn convex_order(poly: &[P2]) -> [usize; MAX_COPY_POINTS] {
    let n = poly.len().min(MAX_COPY_POINTS);
    let mut order = [0; MAX_COPY_POINTS];
    let Some(least) = (0..n).reduce(|m, i| if lex_less(poly[i], poly[m]) { i } else { m }) else {
        return order;
    };
    order[0] = least;
    let next = |i: usize| if i + 1 == n { 0 } else { i + 1 };
    let prev = |i: usize| if i == 0 { n - 1 } else { i - 1 };
    let (mut lower, mut upper) = (next(least), prev(least));
    for slot in &mut order[1..n] {
        if lex_less(poly[upper], poly[lower]) {
            *slot = upper;
            upper = prev(upper);
        } else {
            *slot = lower;
            lower = next(lower);
        }
    }
    order
}

/// The convex hull of the region a convex polygon sweeps in a translation: the hull of its
/// counter-clockwise copies `a` (start) and `b` (end, the same vertices moved), written into
/// `out`; returns its length. Exactly [`convex_hull`] of the two copies' points: the copies
/// are merged in the order of [`convex_order`], so that the sort finds them nearly sorted.
pub(crate) fn translation_hull(a: &[P2], b: &[P2], out: &mut [P2; MAX_CORE_POINTS]) -> usize {
    let n = a.len().min(b.len()).min(MAX_COPY_POINTS);
    let order = convex_order(&a[..n]);
    let mut pts = [[0.0; 2]; MAX_CORE_POINTS];
    let (mut ia, mut ib) = (0, 0);
    for slot in &mut pts[..2 * n] {
        if ib == n || (ia < n && !lex_less(b[order[ib]], a[order[ia]])) {
            *slot = a[order[ia]];
            ia += 1;
        } else {
            *slot = b[order[ib]];
            ib += 1;
        }
    }
    convex_hull(&mut pts[..2 * n], out)
}

/// Most rays [`RaySet::cast_fan`] casts at once.
pub(crate) const MAX_FAN: usize = 64;

/// Rays cast together against each lane of edges.
const FAN_CHUNK: usize = 8;

/// Four edges side by side: `a + s e`, s in [0, 1]. Unused lanes are zero (they never hit).
#[derive(Debug, Clone, Copy, Default)]
struct Lane4 {
    ax: [f64; 4],
    ay: [f64; 4],
    ex: [f64; 4],
    ey: [f64; 4],
}

/// Per edge lane, the nearest hit so far as a fraction `num / den` (`den > 0`), so that the
/// scan compares hits by cross-multiplying and divides once per lane at the end.
#[derive(Debug, Clone, Copy)]
struct Nearest4 {
    num: [f64; 4],
    den: [f64; 4],
}

impl Nearest4 {
    /// Whether some lane's hit is no farther than `bound` (all four lanes compared at once).
    #[expect(clippy::inline_always, reason = "inlined into the SIMD scan, compiled per instruction set")]
    #[inline(always)]
    fn any_within(&self, bound: f64) -> bool {
        let within: [bool; 4] = std::array::from_fn(|l| self.num[l] <= bound * self.den[l]);
        within[0] | within[1] | within[2] | within[3]
    }

    /// Each lane's hit distance, by the same expression as a direct solve,
    /// `t = (w × e)·(1/(d × e))`.
    #[expect(clippy::inline_always, reason = "inlined into the SIMD scan, compiled per instruction set")]
    #[inline(always)]
    fn distances(&self) -> [f64; 4] {
        std::array::from_fn(|l| self.num[l] * (1.0 / self.den[l]))
    }
}

/// The scan of every edge lane against a fan of `N` rays from `o` (the hot loop of every
/// reading): writes each ray's nearest edge hit (or the initial `best`) into `out`. A fixed `N`
/// lets the compiler unroll the rays, so that each ray's four lanes run as one vector.
struct ScanLanes<'a, const N: usize> {
    lanes: &'a [Lane4],
    remaining_near: &'a [f64],
    offset: f64,
    o: P2,
    dirs: &'a [P2; N],
    best: &'a mut [Nearest4; N],
    out: &'a mut [f64; N],
}

impl<const N: usize> pulp::WithSimd for ScanLanes<'_, N> {
    type Output = ();

    #[expect(clippy::inline_always, reason = "pulp compiles it per instruction set only when inlined")]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self { lanes, remaining_near, offset, o, dirs, best, out } = self;
        for (lane, &near) in lanes.iter().zip(remaining_near) {
            // Every remaining edge is at least `near - offset` from `o`: once each ray has a
            // hit no farther than that, none of them can change (exact, not a heuristic).
            let bound = near - offset;
            if best.iter().all(|b| b.any_within(bound)) {
                break;
            }
            let wx: [f64; 4] = std::array::from_fn(|l| lane.ax[l] - o[0]);
            let wy: [f64; 4] = std::array::from_fn(|l| lane.ay[l] - o[1]);
            let wxe: [f64; 4] = std::array::from_fn(|l| wx[l] * lane.ey[l] - wy[l] * lane.ex[l]);
            for (d, b) in dirs.iter().zip(best.iter_mut()) {
                // o + t d = a + s e: t = (w × e)/(d × e), s = (w × d)/(d × e). Both fractions
                // get a positive denominator (sign flips by bit operations); parallel (or
                // unused, all-zero) lanes have a zero one and never pass. No branches, so that
                // the four lanes run as one vector.
                let den: [f64; 4] = std::array::from_fn(|l| d[0] * lane.ey[l] - d[1] * lane.ex[l]);
                let sign: [u64; 4] = std::array::from_fn(|l| den[l].to_bits() & SIGN_BIT);
                let flip = |v: f64, l: usize| f64::from_bits(v.to_bits() ^ sign[l]);
                let t_num: [f64; 4] = std::array::from_fn(|l| flip(wxe[l], l));
                let s_num: [f64; 4] = std::array::from_fn(|l| flip(wx[l] * d[1] - wy[l] * d[0], l));
                let den: [f64; 4] = std::array::from_fn(|l| den[l].abs());
                let (num0, den0) = (b.num, b.den);
                #[expect(clippy::needless_bitwise_bool, reason = "no branches: the lanes vectorise")]
                let hit: [bool; 4] = std::array::from_fn(|l| {
                    (den[l] > 0.0)
                        & (t_num[l] >= 0.0)
                        & (s_num[l] >= 0.0)
                        & (s_num[l] <= den[l])
                        & (t_num[l] * den0[l] < num0[l] * den[l])
                });
                b.num = std::array::from_fn(|l| if hit[l] { t_num[l] } else { num0[l] });
                b.den = std::array::from_fn(|l| if hit[l] { den[l] } else { den0[l] });
            }
        }
        // Every ray's four distances first (the divisions as vectors), then each ray's least.
        let t: [[f64; 4]; N] = std::array::from_fn(|r| best[r].distances());
        for (t, slot) in t.iter().zip(out) {
            *slot = t[0].min(t[1]).min(t[2].min(t[3]));
        }
    }
}

/// Turns every distance of `rays` at `max` or beyond (no echo, as [`RaySet::cast_fan`] writes
/// it) into `f64::INFINITY`, on the widest SIMD `arch` offers (4 rays to one compare and blend).
pub(crate) fn no_echo_to_infinity(arch: pulp::Arch, rays: &mut [f64], max: f64) {
    arch.dispatch(NoEcho { rays, max });
}

/// [`no_echo_to_infinity`], compiled per instruction set.
struct NoEcho<'a> {
    rays: &'a mut [f64],
    max: f64,
}

impl pulp::WithSimd for NoEcho<'_> {
    type Output = ();

    #[expect(clippy::inline_always, reason = "pulp compiles it per instruction set only when inlined")]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        for t in self.rays {
            *t = if *t < self.max { *t } else { f64::INFINITY };
        }
    }
}

/// The sign bit of an f64.
const SIGN_BIT: u64 = 1 << 63;

/// Obstacle boundaries prepared for casting many rays at once: edges packed four to a lane
/// and discs, so that every ray of a sonar cone is tested against every edge in one tight,
/// vectorisable loop (the beam-parallel scan).
#[derive(Debug, Clone, Default)]
pub(crate) struct RaySet {
    /// Edge lanes, nearest to `center` first.
    lanes: Vec<Lane4>,
    /// `remaining_near[i]`: the least distance from `center` to any edge in lanes `i..`.
    remaining_near: Vec<f64>,
    /// The point the lanes are ordered from.
    center: P2,
    /// The SIMD instruction set detected at run time.
    arch: pulp::Arch,
    discs: Vec<[f64; 3]>,
    /// Scratch: edges `(a, e)` with their distance from `center`, before packing.
    pending: Vec<(f64, [f64; 4])>,
    /// For a gathered subset: (world id, centre, reach) it is complete for.
    key: Option<(u64, P2, f64)>,
}

impl RaySet {
    /// Replaces the contents with the boundaries of `parts`, ordered nearest to `center`
    /// first so that a cast can stop once every remaining edge is farther than its hits.
    pub(crate) fn rebuild<'a>(&mut self, center: P2, parts: impl IntoIterator<Item = &'a Part>) {
        self.key = None;
        self.center = center;
        self.discs.clear();
        self.pending.clear();
        for part in parts {
            match part {
                Part::Disc(c, r) => self.discs.push([c[0], c[1], r * r]),
                _ => part.for_each_edge(|a, b| self.push_edge(a, b)),
            }
        }
        self.pending.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        self.lanes.clear();
        self.remaining_near.clear();
        for chunk in self.pending.chunks(4) {
            let mut lane = Lane4::default();
            for (l, (_, [ax, ay, ex, ey])) in chunk.iter().enumerate() {
                (lane.ax[l], lane.ay[l], lane.ex[l], lane.ey[l]) = (*ax, *ay, *ex, *ey);
            }
            self.lanes.push(lane);
            self.remaining_near.push(chunk[0].0);
        }
    }

    fn push_edge(&mut self, a: P2, b: P2) {
        let near = point_segment_distance(self.center, a, b);
        self.pending.push((near, [a[0], a[1], b[0] - a[0], b[1] - a[1]]));
    }

    /// Marks the set as holding every boundary of world `id` within `reach` of `center`.
    pub(crate) fn set_key(&mut self, id: u64, center: P2, reach: f64) {
        self.key = Some((id, center, reach));
    }

    /// Whether the set holds every boundary of world `id` within `reach` of `center`.
    pub(crate) fn covers(&self, id: u64, center: P2, reach: f64) -> bool {
        self.key.is_some_and(|(kid, c, r)| {
            kid == id && (center[0] - c[0]).abs() + reach <= r && (center[1] - c[1]).abs() + reach <= r
        })
    }

    /// Casts the unit rays `o + t dirs[i]` and writes into `out[i]` the distance to the first
    /// boundary each meets, or `max` when none is closer (at most [`MAX_FAN`] rays; `out`
    /// shorter than `dirs` gets the first ones): every hit is under `max`. A ray starting
    /// inside a solid meets that solid's boundary on the way out; callers that care test the
    /// origin first.
    pub(crate) fn cast_fan(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        let k = dirs.len().min(out.len()).min(MAX_FAN);
        for (dirs, out) in dirs[..k].chunks(FAN_CHUNK).zip(out[..k].chunks_mut(FAN_CHUNK)) {
            self.cast_chunk(o, dirs, max, out);
        }
    }

    /// [`Self::cast_fan`] for at most [`FAN_CHUNK`] rays (`out` as long as `dirs`).
    fn cast_chunk(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        match dirs.len() {
            1 => self.cast_fixed::<1>(o, dirs, max, out),
            2 => self.cast_fixed::<2>(o, dirs, max, out),
            3 => self.cast_fixed::<3>(o, dirs, max, out),
            4 => self.cast_fixed::<4>(o, dirs, max, out),
            5 => self.cast_fixed::<5>(o, dirs, max, out),
            6 => self.cast_fixed::<6>(o, dirs, max, out),
            7 => self.cast_fixed::<7>(o, dirs, max, out),
            _ => self.cast_fixed::<FAN_CHUNK>(o, dirs, max, out),
        }
    }

    /// [`Self::cast_fan`] for exactly `N` rays (the first `N` of `dirs` and `out`; nothing when
    /// either is shorter), on the widest SIMD the CPU offers.
    fn cast_fixed<const N: usize>(&self, o: P2, dirs: &[P2], max: f64, out: &mut [f64]) {
        let (Some(dirs), Some(out)) = (dirs.first_chunk::<N>(), out.first_chunk_mut::<N>()) else {
            return;
        };
        let mut best = [Nearest4 { num: [max; 4], den: [1.0; 4] }; N];
        let best = &mut best;
        // No edge in lane i or later can be hit nearer than this from `o`.
        let (dx, dy) = (o[0] - self.center[0], o[1] - self.center[1]);
        let offset = (dx * dx + dy * dy).sqrt();
        let (lanes, remaining_near) = (&self.lanes, &self.remaining_near);
        self.arch.dispatch(ScanLanes { lanes, remaining_near, offset, o, dirs, best, out: &mut *out });
        for (d, slot) in dirs.iter().zip(out.iter_mut()) {
            *slot = nearest_disc(&self.discs, o, *d, *slot);
        }
    }

    /// Distance along the unit ray `o + t d` to the first boundary it meets, or `max`.
    #[cfg(test)]
    pub(crate) fn nearest(&self, o: P2, d: P2, max: f64) -> f64 {
        let mut out = [max];
        self.cast_fan(o, &[d], max, &mut out);
        out[0]
    }

    /// Number of edges and discs.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.pending.len() + self.discs.len()
    }
}

/// The least of `nearest` and the distance along the unit ray `o + t d` to the first disc
/// `[cx, cy, r²]` of `discs` it enters (a ray starting inside a disc does not hit it).
pub(crate) fn nearest_disc(discs: &[[f64; 3]], o: P2, d: P2, mut nearest: f64) -> f64 {
    for &[cx, cy, r2] in discs {
        let (fx, fy) = (o[0] - cx, o[1] - cy);
        let bb = fx * d[0] + fy * d[1];
        let disc = bb * bb - (fx * fx + fy * fy - r2);
        let t = -bb - disc.max(0.0).sqrt();
        if disc >= 0.0 && t >= 0.0 && t < nearest {
            nearest = t;
        }
    }
    nearest
}

/// Whether `p` lies inside (or on) a solid part (segments are not solid).
pub(crate) fn inside_part(p: P2, part: &Part) -> bool {
    match part {
        Part::Segment(..) => false,
        Part::Convex(pts) => inside_convex(pts, p),
        Part::Disc(c, r) => (p[0] - c[0]).hypot(p[1] - c[1]) <= *r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_squared_far_test_answers_as_the_square_root_test_at_its_boundary() {
        let exact = |b: &[f64; 4], radius: f64, best: f64| {
            let gx = (b[0] - 0.0_f64).max(0.0);
            (gx * gx).sqrt() - radius >= best
        };
        for (radius, best) in [(0.0, 0.2), (0.15, 0.001), (0.3, 5.0), (0.0, 0.0), (0.2, 0.0)] {
            let reach: f64 = best + radius;
            for offset in [-1e-6, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1.0] {
                let gap = reach + offset;
                for g in
                    [gap, f64::from_bits(gap.to_bits() + 1), f64::from_bits(gap.to_bits().saturating_sub(1))]
                {
                    let part_box = [g, -1.0, g + 1.0, 1.0];
                    assert_eq!(
                        cannot_be_nearer(&part_box, [[0.0, 0.0], [0.0, 0.0]], radius, best),
                        exact(&part_box, radius, best),
                        "gap {g}, radius {radius}, best {best}"
                    );
                }
            }
        }
    }

    #[test]
    fn polygon_to_segment_distance_is_exact() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let wall = Part::Segment([1.25, -5.0], [1.25, 5.0]);
        assert!((distance_to_part(&sq, 0.0, &wall) - 0.25).abs() < 1e-15);
        let crossing = Part::Segment([0.5, -5.0], [0.5, 5.0]);
        assert_eq!(distance_to_part(&sq, 0.0, &crossing), 0.0);
        let inside = Part::Segment([0.4, 0.4], [0.6, 0.6]);
        assert_eq!(distance_to_part(&sq, 0.0, &inside), 0.0, "a segment inside the polygon");
    }

    #[test]
    fn rounded_cores_subtract_their_radii() {
        let p = [[0.0, 0.0]];
        assert!((distance_to_part(&p, 0.25, &Part::Disc([1.0, 0.0], 0.5)) - 0.25).abs() < 1e-15);
        assert!((distance_to_part(&p, 0.25, &Part::Segment([0.0, 1.0], [5.0, 1.0])) - 0.75).abs() < 1e-15);
        let capsule = [[0.0, 0.0], [2.0, 0.0]];
        let wall = Part::Segment([3.0, -1.0], [3.0, 1.0]);
        assert!((distance_to_part(&capsule, 0.25, &wall) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn hull_of_a_translated_square_is_a_hexagon() {
        let mut pts =
            [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0]];
        let mut out = [[0.0; 2]; MAX_CORE_POINTS];
        let n = convex_hull(&mut pts, &mut out);
        assert_eq!(n, 6, "{:?}", &out[..n]);
        let area2: f64 =
            (0..n).map(|i| out[i][0] * out[(i + 1) % n][1] - out[(i + 1) % n][0] * out[i][1]).sum();
        assert!((area2 / 2.0 - 4.0).abs() < 1e-12, "area {}", area2 / 2.0);
    }

    /// [`convex_hull`] of `pts` after a plain library sort: the reference for the merged sort.
    fn hull_after_library_sort(pts: &mut [P2]) -> Vec<P2> {
        pts.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let mut out = [[0.0; 2]; MAX_CORE_POINTS];
        let n = convex_hull(pts, &mut out);
        out[..n].to_vec()
    }

    #[test]
    fn translation_hull_is_the_sorted_hull_of_both_copies_bit_for_bit() {
        // The p2dx footprint at headings on and off the multiples of 15° (axis-parallel edges
        // give exact ties), near the origin (signed zeros) and far from it, moved by 0 (every
        // point a duplicate), 1 mm and 0.1 m.
        let robot = crate::robot::Robot::new(&crate::robot::RobotConfig::p2dx()).expect("p2dx");
        for i in -240..=240 {
            let theta = f64::from(i) * 0.75f64.to_radians();
            for (x, y) in [(0.0, 0.0), (3.7, -2.1), (1.0e4, -1.0e4)] {
                for len in [0.0, 1e-3, 0.1, -0.1] {
                    let a = crate::pose::Pose::new(x, y, theta);
                    let b = crate::pose::Pose::new(x + len * theta.cos(), y + len * theta.sin(), theta);
                    let (mut ca, mut cb) = ([[0.0; 2]; 32], [[0.0; 2]; 32]);
                    let (n, _) = robot.core_at(a, &mut ca);
                    robot.core_at(b, &mut cb);
                    let mut out = [[0.0; 2]; MAX_CORE_POINTS];
                    let h = translation_hull(&ca[..n], &cb[..n], &mut out);
                    let mut both: Vec<P2> = ca[..n].iter().chain(&cb[..n]).copied().collect();
                    let want = hull_after_library_sort(&mut both);
                    let bits = |pts: &[P2]| pts.iter().map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
                    assert_eq!(bits(&out[..h]), bits(&want), "theta {theta}, at ({x}, {y}), moved {len}");
                }
            }
        }
    }

    #[test]
    fn fans_of_every_size_cast_as_their_rays_alone() {
        let parts = [
            Part::Segment([2.0, -3.0], [2.0, 3.0]),
            Part::Segment([-3.0, 2.0], [3.0, 2.5]),
            Part::Convex(vec![[-3.0, -1.0], [-2.0, -1.0], [-2.0, 1.0], [-3.0, 1.0]]),
            Part::Disc([0.5, -1.5], 0.3),
        ];
        let mut set = RaySet::default();
        set.rebuild([0.2, 0.1], &parts);
        let o = [0.1, -0.2];
        let dirs: Vec<P2> =
            (0..2 * FAN_CHUNK + 3).map(|k| [(0.37 * k as f64).cos(), (0.37 * k as f64).sin()]).collect();
        for k in 0..=dirs.len() {
            let mut fan = vec![f64::NAN; k];
            set.cast_fan(o, &dirs[..k], 10.0, &mut fan);
            let alone: Vec<f64> = dirs[..k].iter().map(|&d| set.nearest(o, d, 10.0)).collect();
            assert_eq!(fan, alone, "a fan of {k} rays");
        }
    }

    #[test]
    fn ray_set_hits_edges_and_discs_at_exact_distances() {
        let mut set = RaySet::default();
        let parts = [
            Part::Segment([2.0, -1.0], [2.0, 1.0]),
            Part::Disc([0.0, 3.0], 0.5),
            Part::Convex(vec![[-3.0, -1.0], [-2.0, -1.0], [-2.0, 1.0], [-3.0, 1.0]]),
        ];
        set.rebuild([0.5, 0.0], &parts);
        assert_eq!(set.len(), 6);
        let o = [0.0, 0.0];
        assert!((set.nearest(o, [1.0, 0.0], 10.0) - 2.0).abs() < 1e-15);
        assert!((set.nearest(o, [0.0, 1.0], 10.0) - 2.5).abs() < 1e-15);
        assert!((set.nearest(o, [-1.0, 0.0], 10.0) - 2.0).abs() < 1e-15);
        assert_eq!(set.nearest(o, [0.0, -1.0], 10.0), 10.0, "nothing below");
        assert_eq!(set.nearest(o, [1.0, 0.0], 1.5), 1.5, "beyond max");
        let n = 4.25f64.sqrt();
        assert!((set.nearest(o, [2.0 / n, 0.5 / n], 10.0) - n).abs() < 1e-12, "oblique hit");
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(set.nearest(o, [s, s], 10.0), 10.0, "passes above the segment's end");
        set.rebuild([0.0, 0.0], &[]);
        assert_eq!(set.len(), 0);
        assert_eq!(set.nearest(o, [1.0, 0.0], 10.0), 10.0, "an empty set has nothing to hit");
    }

    #[test]
    fn the_early_exit_never_skips_a_nearer_edge() {
        // Many walls at every distance, cast from points away from the ordering centre: the
        // nearest-first scan with its stop must equal a scan of every edge.
        let parts: Vec<Part> = (0..200)
            .map(|i| {
                let a = f64::from(i) * 0.7;
                let r = 0.5 + f64::from(i % 37) * 0.3;
                Part::Segment(
                    [r * a.cos(), r * a.sin()],
                    [r * a.cos() + 0.4 * a.sin(), r * a.sin() - 0.4 * a.cos()],
                )
            })
            .collect();
        let mut ordered = RaySet::default();
        ordered.rebuild([0.0, 0.0], &parts);
        for (k, o) in [[0.0, 0.0], [1.3, -0.7], [-2.0, 2.5], [6.0, 1.0]].into_iter().enumerate() {
            for j in 0..90 {
                let a = f64::from(j) * 0.07 + 0.01 * k as f64;
                let d = [a.cos(), a.sin()];
                let plain = parts
                    .iter()
                    .map(|p| {
                        let mut alone = RaySet::default();
                        alone.rebuild(o, std::slice::from_ref(p));
                        alone.nearest(o, d, 20.0)
                    })
                    .fold(20.0, f64::min);
                assert_eq!(ordered.nearest(o, d, 20.0), plain, "from {o:?} along {d:?}");
            }
        }
    }
}
