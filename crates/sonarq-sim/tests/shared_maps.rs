//! Every public map in the shared maps folder (`$SONARQ_SHARED_MAPS`, else `../shared/maps`
//! beside the repository) loads with its golden figures — segment count, bounds, start pose —
//! and its sonar readings equal an independent ray cast against the raw file: the LINES and
//! DATA squares of an ARIA map re-read here, the pixels of a ROS image traversed cell by cell.
//! Skipped, with a note, when the folder does not exist (CI clones the repository alone).

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use sonarq_sim::{Env, EnvConfig, Pose, Robot, RobotConfig, SonarArray, SonarConfig, World};

const TOL: f64 = 1e-4;

fn shared_maps() -> Option<PathBuf> {
    let dir = std::env::var_os("SONARQ_SHARED_MAPS").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/maps"),
        PathBuf::from,
    );
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("note: {} does not exist; shared-map tests skipped", dir.display());
        None
    }
}

/// Independent geometry: something a unit ray can be cast against.
trait Geometry {
    fn cast(&self, o: [f64; 2], d: [f64; 2], max: f64) -> f64;
    /// Whether `p` is inside the map (a grid's image), where rays are compared.
    fn inside(&self, _p: [f64; 2]) -> bool {
        true
    }
}

/// Segments `[x1, y1, x2, y2]` in metres.
struct Segments(Vec<[f64; 4]>);

impl Geometry for Segments {
    fn cast(&self, o: [f64; 2], d: [f64; 2], max: f64) -> f64 {
        common::ray_to_segments(o, d, &self.0, max)
    }
}

/// An ARIA map re-read from its text: LINES, and a square of `Resolution` mm per DATA point.
fn aria_geometry(path: &Path) -> Segments {
    let text = std::fs::read_to_string(path).expect("readable");
    let mut segs = Vec::new();
    let mut res = 20.0;
    let mut section = "";
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.as_slice() {
            ["LINES"] => section = "LINES",
            ["DATA"] => section = "DATA",
            ["Resolution:", r] => res = r.parse().expect("resolution"),
            [a, b, c, d] if section == "LINES" => {
                let v: Vec<f64> =
                    [a, b, c, d].iter().map(|s| s.parse::<f64>().expect("mm") / 1000.0).collect();
                segs.push([v[0], v[1], v[2], v[3]]);
            }
            [a, b] if section == "DATA" => {
                let (x, y): (f64, f64) = (a.parse().expect("mm"), b.parse().expect("mm"));
                let (x0, y0, x1, y1) = (
                    (x - res / 2.0) / 1000.0,
                    (y - res / 2.0) / 1000.0,
                    (x + res / 2.0) / 1000.0,
                    (y + res / 2.0) / 1000.0,
                );
                segs.extend([[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]]);
            }
            _ => {}
        }
    }
    // The frame the importer draws along the bounds (the map's doorways lead to unmapped space).
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for s in &segs {
        for p in [[s[0], s[1]], [s[2], s[3]]] {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    segs.extend([[lo[0], lo[1], hi[0], lo[1]], [hi[0], lo[1], hi[0], hi[1]], [hi[0], hi[1], lo[0], hi[1]]]);
    segs.push([lo[0], hi[1], lo[0], lo[1]]);
    Segments(segs)
}

/// A ROS grid re-read from its YAML and image: obstacle cells (trinary, unknown included)
/// and the unknown space beyond the image.
struct Grid {
    w: usize,
    h: usize,
    res: f64,
    origin: [f64; 3],
    /// `blocked[row_from_bottom * w + col]`.
    blocked: Vec<bool>,
}

fn yaml_value<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines().find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix(':'))).map_or("", str::trim)
}

fn ros_geometry(path: &Path) -> Grid {
    let text = std::fs::read_to_string(path).expect("yaml");
    let image = path.parent().expect("folder").join(yaml_value(&text, "image"));
    let res: f64 = yaml_value(&text, "resolution").parse().expect("resolution");
    let o: Vec<f64> = yaml_value(&text, "origin")
        .trim_matches(['[', ']'])
        .split(',')
        .map(|s| s.trim().parse().expect("origin"))
        .collect();
    let negate = yaml_value(&text, "negate") == "1";
    let occ_th: f64 = yaml_value(&text, "occupied_thresh").parse().expect("occupied_thresh");
    let free_th: f64 = yaml_value(&text, "free_thresh").parse().expect("free_thresh");
    let bytes = std::fs::read(&image).expect("image");
    let (w, h, channels, pixels) = if bytes.starts_with(b"\x89PNG") {
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).expect("png");
        assert_eq!(img.color().bytes_per_pixel(), img.color().channel_count(), "an 8-bit PNG");
        let ch = usize::from(img.color().channel_count());
        (img.width() as usize, img.height() as usize, ch, img.into_bytes())
    } else {
        // Binary PGM with an 8-bit maxval: "P5", comments, width, height, maxval, one space.
        let mut fields = Vec::new();
        let mut i = 2;
        while fields.len() < 3 {
            while bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            if bytes[i] == b'#' {
                while bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            let s = i;
            while bytes[i].is_ascii_digit() {
                i += 1;
            }
            fields.push(std::str::from_utf8(&bytes[s..i]).expect("ascii").parse::<usize>().expect("number"));
        }
        (fields[0], fields[1], 1, bytes[i + 1..i + 1 + fields[0] * fields[1]].to_vec())
    };
    let mut blocked = vec![false; w * h];
    for j in 0..h {
        for i in 0..w {
            let px = &pixels[(j * w + i) * channels..(j * w + i + 1) * channels];
            let mean = px.iter().map(|&v| f64::from(v)).sum::<f64>() / channels as f64;
            let p = if negate { mean / 255.0 } else { (255.0 - mean) / 255.0 };
            // Trinary: occupied above occ_th, unknown between the thresholds: both block.
            blocked[(h - 1 - j) * w + i] = p > occ_th || p >= free_th;
        }
    }
    Grid { w, h, res, origin: [o[0], o[1], o[2]], blocked }
}

impl Grid {
    fn local(&self, p: [f64; 2]) -> (f64, f64) {
        let (s, c) = self.origin[2].sin_cos();
        let (px, py) = (p[0] - self.origin[0], p[1] - self.origin[1]);
        ((c * px + s * py) / self.res, (-s * px + c * py) / self.res)
    }
}

impl Geometry for Grid {
    fn inside(&self, p: [f64; 2]) -> bool {
        let (lx, ly) = self.local(p);
        lx > 0.0 && ly > 0.0 && lx < self.w as f64 && ly < self.h as f64
    }

    /// Cell-by-cell traversal (Amanatides & Woo) in the grid's own frame.
    fn cast(&self, o: [f64; 2], d: [f64; 2], max: f64) -> f64 {
        let (s, c) = self.origin[2].sin_cos();
        let (lx, ly) = self.local(o);
        let (dx, dy) = (c * d[0] + s * d[1], -s * d[0] + c * d[1]);
        let (mut ix, mut iy) = (lx.floor() as i64, ly.floor() as i64);
        let step = |v: f64| if v > 0.0 { 1 } else { -1 };
        let (sx, sy) = (step(dx), step(dy));
        let next = |p: f64, i: i64, dv: f64| {
            if dv > 0.0 {
                ((i + 1) as f64 - p) / dv
            } else if dv < 0.0 {
                (i as f64 - p) / dv
            } else {
                f64::INFINITY
            }
        };
        let (mut tx, mut ty) = (next(lx, ix, dx), next(ly, iy, dy));
        let (ddx, ddy) = (
            if dx == 0.0 { f64::INFINITY } else { 1.0 / dx.abs() },
            if dy == 0.0 { f64::INFINITY } else { 1.0 / dy.abs() },
        );
        let max_cells = max / self.res;
        loop {
            let t = if tx < ty {
                ix += sx;
                let t = tx;
                tx += ddx;
                t
            } else {
                iy += sy;
                let t = ty;
                ty += ddy;
                t
            };
            if t > max_cells {
                return max;
            }
            let outside = ix < 0 || iy < 0 || ix >= self.w as i64 || iy >= self.h as i64;
            if outside || self.blocked[iy as usize * self.w + ix as usize] {
                return t * self.res;
            }
        }
    }
}

/// Loads a map, printing the figures a reader of the test log wants.
fn load_timed(path: &Path) -> World {
    let t = Instant::now();
    let world = World::load(path).unwrap_or_else(|e| panic!("{e}"));
    let b = world.bounds();
    eprintln!(
        "{}: {} obstacles, {} segments, bounds [{:.3}, {:.3}] x [{:.3}, {:.3}], start {:?}, loaded in {:.0} ms",
        path.display(),
        world.obstacles().len(),
        world.segments().len(),
        b.min_x,
        b.max_x,
        b.min_y,
        b.max_y,
        world.start(),
        t.elapsed().as_secs_f64() * 1e3
    );
    world
}

/// Rays from a lattice of free points, and the sonar readings at the start pose (if any) and at
/// seeded random free poses, equal the independent cast.
fn check_readings(world: World, geometry: &dyn Geometry) {
    let world = Arc::new(world);
    let b = world.bounds();
    let mut rays = 0;
    for i in 1..12 {
        for j in 1..12 {
            let x = b.min_x + b.width() * (f64::from(i) + 0.37) / 12.5;
            let y = b.min_y + b.height() * (f64::from(j) + 0.61) / 12.5;
            if world.point_clearance(x, y) < 0.01 || !geometry.inside([x, y]) {
                continue;
            }
            for k in 0..8 {
                let a = f64::from(k) * 0.785 + 0.1;
                let d = [a.cos(), a.sin()];
                let got = world.cast_ray([x, y], d, 5.0).unwrap_or(5.0);
                let want = geometry.cast([x, y], d, 5.0);
                // rapier's query pipeline works in f32.
                assert!(
                    (got - want).abs() < 1e-3,
                    "{}: ray from ({x}, {y}) at {a} rad: {got}, file says {want}",
                    world.source()
                );
                rays += 1;
            }
        }
    }
    assert!(rays > 0, "{}: some free lattice points", world.source());
    let robot = Robot::new(&RobotConfig::preset("p2dx").expect("preset")).expect("robot");
    let config = SonarConfig::single_ray();
    let mut sonar = SonarArray::new(&robot, &config).expect("sonar");
    let mut poses: Vec<Pose> = world.start().into_iter().collect();
    match Env::new(world.clone(), EnvConfig::default(), 11) {
        Ok(mut env) => {
            for _ in 0..4 {
                env.reset_random().expect("a free pose");
                poses.push(env.pose());
            }
        }
        Err(e) => {
            // Only the ROS test maps (1 m and 1.2 m across) are smaller than a Pioneer.
            assert!(b.width() < 2.0 && b.height() < 2.0, "{}: {e}", world.source());
            eprintln!("note: {}: {e}", world.source());
        }
    }
    let mut got = vec![0.0; sonar.len()];
    for pose in poses {
        sonar.sense_exact(&world, pose, &mut got);
        for (m, &g) in robot.sonars().iter().zip(&got) {
            let o = pose.transform_point(m.x_m, m.y_m);
            let a = pose.theta + m.heading_deg.to_radians();
            let want = geometry.cast([o.0, o.1], [a.cos(), a.sin()], config.max_range_m);
            assert!(
                (g - want).abs() < TOL,
                "{}: {pose:?} heading {}: read {g}, file says {want}",
                world.source(),
                m.heading_deg
            );
        }
    }
}

fn assert_figures(world: &World, segments: usize, bounds: [f64; 4], start: Option<[f64; 3]>) {
    assert_eq!(world.segments().len(), segments, "{}: segment count", world.source());
    let b = world.bounds();
    let got = [b.min_x, b.min_y, b.max_x, b.max_y];
    assert!(got.iter().zip(&bounds).all(|(g, w)| (g - w).abs() < 1e-6), "{}: bounds {got:?}", world.source());
    let got = world.start().map(|s| [s.x, s.y, s.theta.to_degrees()]);
    match (got, start) {
        (Some(g), Some(w)) => {
            assert!(g.iter().zip(&w).all(|(a, b)| (a - b).abs() < 1e-9), "{}: start {g:?}", world.source());
        }
        (None, None) => {}
        other => panic!("{}: start {other:?}", world.source()),
    }
}

/// (file, segments, bounds `[min_x, min_y, max_x, max_y]` m, start `[x, y, heading_deg]`).
type AriaCase = (&'static str, usize, [f64; 4], Option<[f64; 3]>);

#[test]
fn aria_maps_load_with_golden_figures_and_read_like_their_files() {
    let Some(dir) = shared_maps() else {
        return;
    };
    // (file, segments, bounds [min_x, min_y, max_x, max_y] m, start [x m, y m, heading deg])
    let cases: [AriaCase; 4] = [
        // Every map's segments include the 4 of the frame along its bounds.
        ("aria/office.map", 105, [0.0, 0.0, 18.76, 14.0], Some([1.0, 1.498, 0.0])),
        ("aria/triangle.map", 13, [0.0, 0.0, 10.26, 10.08], Some([5.09, 3.58, 54.0])),
        ("aria/ActivMediaLab.map", 75, [0.0, 0.0, 12.64, 5.759], Some([7.76, 0.675, 0.0])),
        // 470 lines + 63,311 DATA squares of 20 mm merged into 19,160 boxes (4 segments each).
        ("aria/columbia.map", 77_114, [-4.79, -27.01, 19.57, 24.69], Some([-0.182, 0.176, 0.0])),
    ];
    for (name, segments, bounds, start) in cases {
        let path = dir.join(name);
        let world = load_timed(&path);
        assert_figures(&world, segments, bounds, start);
        check_readings(world, &aria_geometry(&path));
    }
}

#[test]
fn ros_maps_load_with_golden_figures_and_read_like_their_images() {
    let Some(dir) = shared_maps() else {
        return;
    };
    let (s1, c1) = 1f64.sin_cos();
    // (file, segments: 4 per merged box + the 4-segment frame around the image, bounds)
    let cases: [(&str, usize, [f64; 4]); 4] = [
        ("ros/TenByTen.yaml", 24, [0.0, 0.0, 10.0, 10.0]),
        // 1 m square, origin (2, 3) turned by 1 rad.
        ("ros/testmap.yaml", 20, [2.0 - s1, 3.0, 2.0 + c1, 3.0 + s1 + c1]),
        // 1.2 m square, origin (-2, -3) turned by -1 rad.
        ("ros/testmap2.yaml", 40, [-2.0, -3.0 - 1.2 * s1, -2.0 + 1.2 * (c1 + s1), -3.0 + 1.2 * c1]),
        // 1132 x 1217 cells of 5 cm: 149,258 wall cells merged into 3,518 boxes.
        ("ros/willow/willow.yaml", 14_076, [0.0, 0.0, 56.6, 60.85]),
    ];
    for (name, segments, bounds) in cases {
        let path = dir.join(name);
        let world = load_timed(&path);
        assert_figures(&world, segments, bounds, None);
        check_readings(world, &ros_geometry(&path));
    }
}
