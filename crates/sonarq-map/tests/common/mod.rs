//! Fixtures shared by the integration tests: a brute-force reference of the cone model, a
//! ray caster over wall segments, and box rooms.

use sonarq_map::{MapConfig, Mapper, SonarBeam};

pub use p2dx::p2dx_sonars;

mod p2dx;

/// The four walls of the axis-aligned box `[x0, x1] × [y0, y1]`.
pub fn box_walls(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 4]> {
    vec![[x0, y0, x1, y0], [x1, y0, x1, y1], [x1, y1, x0, y1], [x0, y1, x0, y0]]
}

/// Distance from `origin` along the unit vector `dir` to the nearest of `segments`, if any.
pub fn ray_distance(origin: [f64; 2], dir: [f64; 2], segments: &[[f64; 4]]) -> Option<f64> {
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    segments
        .iter()
        .filter_map(|s| {
            let e = [s[2] - s[0], s[3] - s[1]];
            let w = [s[0] - origin[0], s[1] - origin[1]];
            let den = cross(dir, e);
            if den.abs() < 1e-12 {
                return None;
            }
            let t = cross(w, e) / den;
            let u = cross(w, dir) / den;
            (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
        })
        .min_by(f64::total_cmp)
}

/// A sonar reading as the simulator's default cone takes it: the nearest echo of `rays`
/// rays spread edge to edge across the beam, or `max_range_m` without one.
pub fn cone_reading(pose: [f64; 3], beam: &SonarBeam, segments: &[[f64; 4]], rays: usize) -> f64 {
    let [x, y, theta] = pose;
    let (s, c) = theta.sin_cos();
    let origin = [x + c * beam.x_m - s * beam.y_m, y + s * beam.x_m + c * beam.y_m];
    (0..rays)
        .filter_map(|k| {
            let f = if rays == 1 { 0.5 } else { k as f64 / (rays - 1) as f64 };
            let a = theta + beam.heading_rad + (f - 0.5) * beam.beam_width_rad;
            ray_distance(origin, [a.cos(), a.sin()], segments)
        })
        .fold(beam.max_range_m, f64::min)
}

/// What the model must do to one cell, by brute force from the definitions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expected {
    /// Inside the cone before the echo.
    Free,
    /// Inside the cone on the echo's arc.
    Occupied,
    /// Outside the cone or beyond the arc.
    Untouched,
    /// Within 1e-7 m of a boundary: rounding decides.
    Ambiguous,
}

/// The reference model for the cell centred at `c` (metres) after one reading `reading` of
/// `beam` at `pose`, with `config`'s resolution and arc thickness.
pub fn expected_cell(
    config: &MapConfig,
    pose: [f64; 3],
    beam: &SonarBeam,
    reading: f64,
    c: [f64; 2],
) -> Expected {
    const TIE: f64 = 1e-7;
    // A negative reading is ignored (not an echo just behind the transducer).
    if reading < 0.0 {
        return Expected::Untouched;
    }
    let [x, y, theta] = pose;
    let (s, co) = theta.sin_cos();
    let apex = [x + co * beam.x_m - s * beam.y_m, y + s * beam.x_m + co * beam.y_m];
    let p = [c[0] - apex[0], c[1] - apex[1]];
    let phi = theta + beam.heading_rad;
    let half = 0.5 * beam.beam_width_rad;
    let dir = |a: f64| [a.cos(), a.sin()];
    let (e1, e2, u) = (dir(phi - half), dir(phi + half), dir(phi));
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let h = 0.5 * config.resolution_m;
    let margin = (cross(e1, p) + h).min(cross(p, e2) + h).min(p[0] * u[0] + p[1] * u[1]);
    if margin.abs() < TIE {
        return Expected::Ambiguous;
    }
    if margin < 0.0 {
        return Expected::Untouched;
    }
    let d = p[0].hypot(p[1]);
    let echo = reading.is_finite() && reading < beam.max_range_m;
    let (free, outer) = if echo {
        let t = 0.5 * config.occupied_thickness_m;
        (reading - t, reading + t)
    } else {
        (beam.max_range_m, beam.max_range_m)
    };
    if (d - free).abs() < TIE || (d - outer).abs() < TIE {
        Expected::Ambiguous
    } else if d < free {
        Expected::Free
    } else if d <= outer {
        Expected::Occupied
    } else {
        Expected::Untouched
    }
}

/// Checks one update of a fresh map against [`expected_cell`] on every cell; returns the
/// number of cells checked (not ambiguous) and of cells updated.
pub fn check_against_reference(
    config: &MapConfig,
    bounds: [f64; 4],
    pose: [f64; 3],
    beam: SonarBeam,
    reading: f64,
) -> (usize, usize) {
    let mut map = Mapper::new(config.clone(), bounds).expect("valid map");
    map.update(pose, &[beam], &[reading]).expect("valid update");
    let grid = *map.grid();
    let (l_free, l_occ) = (config.l_free as f32, config.l_occ as f32);
    let (mut checked, mut touched) = (0, 0);
    for (i, &l) in map.log_odds().iter().enumerate() {
        let c = grid.cell_center(i);
        let want = match expected_cell(config, pose, &beam, reading, c) {
            Expected::Ambiguous => continue,
            Expected::Free => l_free,
            Expected::Occupied => l_occ,
            Expected::Untouched => 0.0,
        };
        assert_eq!(l, want, "cell {i} at {c:?}: pose {pose:?}, beam {beam:?}, reading {reading}");
        checked += 1;
        touched += usize::from(l != 0.0);
    }
    (checked, touched)
}

/// A map of the box room `[0, w] × [0, h]` after the p2dx ring scanned it from each pose of
/// `poses`, turning in place in 10° steps.
pub fn scanned_box_room(config: &MapConfig, w: f64, h: f64, poses: &[[f64; 2]]) -> (Mapper, Vec<[f64; 4]>) {
    let walls = box_walls(0.0, 0.0, w, h);
    let sonars = p2dx_sonars();
    let mut map = Mapper::new(config.clone(), [0.0, 0.0, w, h]).expect("valid map");
    let mut readings = vec![0.0; sonars.len()];
    for &[x, y] in poses {
        for k in 0..36 {
            let pose = [x, y, f64::from(k) * 10.0_f64.to_radians()];
            for (r, beam) in readings.iter_mut().zip(&sonars) {
                *r = cone_reading(pose, beam, &walls, 5);
            }
            map.update(pose, &sonars, &readings).expect("valid update");
        }
    }
    (map, walls)
}
