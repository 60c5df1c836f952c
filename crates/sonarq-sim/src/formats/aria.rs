//! ARIA / `MobileSim` map files (`.map`, written by Mapper3): the maps of Pioneer robots.
//!
//! ```text
//! 2D-Map
//! MinPos: 0 0
//! MaxPos: 4000 3000
//! Resolution: 100
//! Cairn: RobotHome 1000 1500 90 "" ICON "Home"
//! Cairn: Goal 3000 1500 0 "" ICON "Goal 1"
//! LINES
//! 0 0 4000 0
//! DATA
//! 2000 1500
//! ```
//!
//! The first line is `2D-Map` or a `2D-Map-Ex*` variant. Header lines are `Key: values`; only
//! `Resolution:` and `Cairn:` are used, every other key (`NumPoints`, `NumLines`, `MinPos`,
//! `MapInfo`, ...) is ignored — counts are not trusted, the data is. `LINES` sections (also
//! `<Scan>_LINES` of the Ex formats) hold `x1 y1 x2 y2` wall segments; `DATA` sections (and
//! `<Scan>_DATA`) hold `x y` points, each an obstacle square of `Resolution` mm (default
//! [`DEFAULT_RESOLUTION_MM`]) centred on the point; adjacent squares of points on a common
//! `Resolution` lattice are merged into rectangles (`cell_merge`). `Cairn: RobotHome x y th ...`
//! is the start pose (the first one); `Goal` and `GoalWithHeading` cairns are kept as named
//! points; other cairns (forbidden lines and areas, docks) are not obstacles and are ignored.
//! Units are mm and degrees.
//!
//! A map is a survey of a building, and its doorways and gaps lead to space nobody mapped: the
//! map is *framed* by a closed wall along the bounding box of its LINES and DATA squares (the
//! world's bounds), so that the robot cannot leave what is known, as a ROS grid's image border
//! closes it. Files are read up to [`MAX_TEXT_BYTES`]; at most [`MAX_DATA_POINTS`] DATA points
//! are accepted and they may merge into at most [`MAX_GRID_BOXES`] boxes per lattice.

use std::collections::BTreeMap;
use std::path::Path;

use super::cell_merge::{self, CellRect, MAX_GRID_BOXES};
use super::options::ImportOptions;
use super::text::{
    MAX_MM, MAX_TEXT_BYTES, name_from_label, number, parse_error, push_obstacle, read_text_lossy, tokens,
};
use crate::error::{Result, SimError};
use crate::pose::Pose;
use crate::world::{Bounds, NamedPoint, Obstacle, RayOutline, WorldSpec};

/// Most DATA points one map may have (columbia's has 63,311).
pub const MAX_DATA_POINTS: usize = 2_000_000;

/// DATA square side when the header gives no positive `Resolution:`, in millimetres.
pub const DEFAULT_RESOLUTION_MM: f64 = 20.0;

/// Smallest accepted `Resolution:`, in millimetres.
pub const MIN_RESOLUTION_MM: f64 = 1.0;

/// Reads an ARIA `.map` file (at most [`MAX_TEXT_BYTES`]).
pub(crate) fn import(path: &Path, label: &str, _options: ImportOptions) -> Result<WorldSpec> {
    parse(&read_text_lossy(path, MAX_TEXT_BYTES)?, label)
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Header,
    Lines,
    Data,
}

/// Splits a cairn's arguments, keeping `"quoted strings"` (possibly empty) as one token.
fn cairn_tokens(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = s.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '"' {
            chars.next();
            let mut t = String::new();
            for c in chars.by_ref() {
                if c == '"' {
                    break;
                }
                t.push(c);
            }
            out.push(t);
        } else {
            let mut t = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                t.push(c);
                chars.next();
            }
            out.push(t);
        }
    }
    out
}

/// Parses `.map` text; `label` names the source in errors.
#[expect(clippy::too_many_lines, reason = "one pass over the lines, one arm per kind of line")]
pub(crate) fn parse(text: &str, label: &str) -> Result<WorldSpec> {
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim_start_matches('\u{feff}').trim().is_empty() => {}
            Some((i, l)) => break Some((i + 1, l.trim_start_matches('\u{feff}').trim())),
            None => break None,
        }
    };
    let header_line = match header {
        Some((line, h)) if h == "2D-Map" || h.starts_with("2D-Map-Ex") => line,
        Some((line, h)) => {
            let shown: String = h.chars().take(40).collect();
            return Err(parse_error(
                label,
                line,
                1,
                format!(
                    "not an ARIA map: the first line must be `2D-Map` (or `2D-Map-Ex...`), found {shown:?}"
                ),
            ));
        }
        None => return Err(parse_error(label, 1, 0, "the file is empty (an ARIA map starts with `2D-Map`)")),
    };
    let mut section = Section::Header;
    let mut resolution_mm: Option<f64> = None;
    let mut obstacles = Vec::new();
    let mut points = Vec::new();
    let mut start = None;
    // DATA points in mm, with their line numbers (for the first DATA line's report).
    let mut data: Vec<[f64; 2]> = Vec::new();
    let mut first_data_line = 0;
    for (index, raw) in lines {
        let line_no = index + 1;
        let toks = tokens(raw);
        let Some(&(col0, first)) = toks.first() else {
            continue;
        };
        let err = |col: usize, msg: String| parse_error(label, line_no, col, msg);
        if toks.len() == 1 && (first == "LINES" || first.ends_with("_LINES")) {
            section = Section::Lines;
            continue;
        }
        if toks.len() == 1 && (first == "DATA" || first.ends_with("_DATA")) {
            section = Section::Data;
            continue;
        }
        let numeric = first.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+' || c == '.');
        if section != Section::Header && numeric {
            let (n, what) = if section == Section::Lines {
                (4, "a LINES segment (x1 y1 x2 y2)")
            } else {
                (2, "a DATA point (x y)")
            };
            if toks.len() != n {
                return Err(err(col0, format!("{what} takes {n} numbers, found {}", toks.len())));
            }
            let mut v = [0.0; 4];
            for (slot, &(col, t)) in v.iter_mut().zip(&toks) {
                *slot = number(t, "coordinate (mm)", MAX_MM).map_err(|m| err(col, m))?;
            }
            if section == Section::Lines {
                if (v[0] - v[2]).hypot(v[1] - v[3]) >= 1e-3 {
                    let points = vec![[v[0] / 1000.0, v[1] / 1000.0], [v[2] / 1000.0, v[3] / 1000.0]];
                    push_obstacle(&mut obstacles, Obstacle::Wall { points, closed: false }, line_no, label)?;
                }
            } else {
                if data.is_empty() {
                    first_data_line = line_no;
                }
                if data.len() >= MAX_DATA_POINTS {
                    return Err(SimError::TooLarge {
                        file: label.to_owned(),
                        line: line_no,
                        what: "DATA points".into(),
                        count: data.len() as u64 + 1,
                        limit: MAX_DATA_POINTS as u64,
                    });
                }
                data.push([v[0], v[1]]);
            }
            continue;
        }
        let Some(key) = first.strip_suffix(':') else {
            let shown: String = raw.trim().chars().take(40).collect();
            return Err(err(
                col0,
                format!("expected `Key: values`, LINES, DATA or numbers, found {shown:?}"),
            ));
        };
        let rest = raw.trim_start().get(first.len()..).unwrap_or("");
        match key {
            "Resolution" => {
                let Some(&(col, t)) = toks.get(1) else {
                    return Err(err(col0, "`Resolution:` needs a value (mm)".into()));
                };
                let r = number(t, "Resolution", MAX_MM).map_err(|m| err(col, m))?;
                if r < MIN_RESOLUTION_MM {
                    return Err(err(
                        col,
                        format!("Resolution must be at least {MIN_RESOLUTION_MM} mm, got {r}"),
                    ));
                }
                resolution_mm = Some(r);
            }
            "Cairn" => {
                let args = cairn_tokens(rest);
                let Some(kind) = args.first() else {
                    return Err(err(col0, "`Cairn:` needs a type, x, y and heading".into()));
                };
                if !matches!(kind.as_str(), "RobotHome" | "Goal" | "GoalWithHeading") {
                    continue;
                }
                if args.len() < 4 {
                    return Err(err(col0, format!("a {kind} cairn needs x y th (mm, mm, degrees)")));
                }
                let mut v = [0.0; 3];
                for (slot, t) in v.iter_mut().zip(&args[1..4]) {
                    *slot = number(t, &format!("{kind} cairn value"), MAX_MM).map_err(|m| err(col0, m))?;
                }
                let pose = Pose::from_degrees(v[0] / 1000.0, v[1] / 1000.0, v[2]);
                if kind == "RobotHome" {
                    if start.is_none() {
                        start = Some((pose, line_no));
                    }
                } else {
                    // Cairn: Goal x y th "description" ICON "name"
                    let name = args.get(6).or_else(|| args.get(4)).cloned().unwrap_or_default();
                    points.push((NamedPoint { name, pose }, line_no));
                }
            }
            _ => {}
        }
    }
    let res = resolution_mm.unwrap_or(DEFAULT_RESOLUTION_MM);
    // Squares are centred on their points exactly. Points on a common lattice of `res` (the
    // same offset modulo `res`; Mapper3 writes multiples of it) are merged together.
    let mut lattices: BTreeMap<(u64, u64), Vec<(i64, i64)>> = BTreeMap::new();
    for p in &data {
        // `+ 0.0` turns the -0.0 of negative multiples into 0.0 (one lattice, one key).
        let (ox, oy) = (p[0].rem_euclid(res) + 0.0, p[1].rem_euclid(res) + 0.0);
        let cell = (((p[0] - ox) / res).round() as i64, ((p[1] - oy) / res).round() as i64);
        lattices.entry((ox.to_bits(), oy.to_bits())).or_default().push(cell);
    }
    drop(data);
    let mut outlines = Vec::new();
    for ((ox, oy), mut cells) in lattices {
        let offset = [f64::from_bits(ox), f64::from_bits(oy)];
        let rects = cell_merge::merge_cells(&mut cells).map_err(|count| SimError::TooLarge {
            file: label.to_owned(),
            line: first_data_line,
            what: "boxes merged from the DATA points of one lattice".into(),
            count: count as u64,
            limit: MAX_GRID_BOXES as u64,
        })?;
        let first = obstacles.len();
        let segments = cell_merge::outline(&rects)
            .into_iter()
            .map(|[x0, y0, x1, y1]| {
                let (a, b) = (data_corner(x0, y0, res, offset), data_corner(x1, y1, res, offset));
                [a[0], a[1], b[0], b[1]]
            })
            .collect();
        for rect in rects {
            push_obstacle(&mut obstacles, data_box(rect, res, offset), first_data_line, label)?;
        }
        outlines.push(RayOutline { obstacles: first..obstacles.len(), segments });
    }
    if let Some(frame) = frame(&obstacles) {
        push_obstacle(&mut obstacles, frame, header_line, label)?;
    }
    Ok(WorldSpec {
        name: name_from_label(label),
        source: label.to_owned(),
        start,
        obstacles,
        points,
        outlines,
        movers: Vec::new(),
    })
}

/// The closed wall along the bounding box of `obstacles` (LINES walls and axis-aligned DATA
/// boxes), or `None` when that box has no area.
fn frame(obstacles: &[(Obstacle, usize)]) -> Option<Obstacle> {
    let mut b = Bounds::empty();
    for (obstacle, _) in obstacles {
        match obstacle {
            Obstacle::Wall { points, .. } => points.iter().for_each(|p| b.add(p[0], p[1])),
            Obstacle::Box { center, size, .. } => {
                let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
                b.add(center[0] - hx, center[1] - hy);
                b.add(center[0] + hx, center[1] + hy);
            }
            Obstacle::Circle { .. } | Obstacle::Polygon { .. } => {}
        }
    }
    (b.width() > 1e-3 && b.height() > 1e-3).then(|| Obstacle::Wall { points: b.corners(), closed: true })
}

/// The corner (metres) of DATA cells at lattice corner (`x`, `y`) (cell units): cell `i` spans
/// `offset + (i ± 1/2) r` mm, as in [`data_box`].
fn data_corner(x: i64, y: i64, res_mm: f64, offset: [f64; 2]) -> [f64; 2] {
    let to_m = res_mm / 1000.0;
    [(x as f64 - 0.5) * to_m + offset[0] / 1000.0, (y as f64 - 0.5) * to_m + offset[1] / 1000.0]
}

/// The box (metres) of merged DATA cells of the lattice at `offset` mm: cell `i` is the square
/// of side `r` centred on `offset + i r` mm.
fn data_box(r: CellRect, res_mm: f64, offset: [f64; 2]) -> Obstacle {
    let to_m = res_mm / 1000.0;
    let cx = (r.x0 + r.x1 - 1) as f64 / 2.0 * to_m + offset[0] / 1000.0;
    let cy = (r.y0 + r.y1 - 1) as f64 / 2.0 * to_m + offset[1] / 1000.0;
    Obstacle::Box {
        center: [cx, cy],
        size: [(r.x1 - r.x0) as f64 * to_m, (r.y1 - r.y0) as f64 * to_m],
        angle_deg: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_cairns_lines_and_data() {
        let text = "2D-Map-Ex4\nNumPoints: 99\nResolution: 100\nMapInfo: GoalType Name=Goal\n\
                    Cairn: RobotHome 1000 1500 90 \"\" ICON \"Home\"\n\
                    Cairn: Goal -3196 4846 0.000000 \"\" ICON \"Goal 1\"\n\
                    Cairn: ForbiddenLine 0 0 0 \"\" ICON \"\" 0 0 10 10\n\
                    LINES\n0 0 4000 0\n5 5 5 5\nDATA\n2000 1500\n2100 1500\n2000 1600\n2100 1600\n";
        let spec = parse(text, "m.map").expect("valid");
        let (home, line) = spec.start.expect("RobotHome");
        assert_eq!(line, 5);
        assert_eq!((home.x, home.y), (1.0, 1.5));
        assert!((home.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(spec.points.len(), 1);
        assert_eq!(spec.points[0].0.name, "Goal 1");
        assert!((spec.points[0].0.pose.x + 3.196).abs() < 1e-12);
        // One line (the zero-length one is skipped), one merged 2 x 2 block of DATA squares and
        // the frame along the bounds, on the header's line.
        assert_eq!(spec.obstacles.len(), 3, "{:?}", spec.obstacles);
        let (Obstacle::Wall { points, closed: true }, 1) = &spec.obstacles[2] else {
            panic!("the frame comes last: {:?}", spec.obstacles[2]);
        };
        let want = [[0.0, 0.0], [4.0, 0.0], [4.0, 1.65], [0.0, 1.65]];
        let near = |a: &[f64; 2], b: &[f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        assert!(points.iter().zip(&want).all(|(p, w)| near(p, w)), "the bounds: {points:?}");
        let Obstacle::Box { center, size, .. } = &spec.obstacles[1].0 else {
            panic!("DATA becomes a box");
        };
        assert!((center[0] - 2.05).abs() < 1e-12 && (center[1] - 1.55).abs() < 1e-12, "{center:?}");
        assert!((size[0] - 0.2).abs() < 1e-12 && (size[1] - 0.2).abs() < 1e-12, "{size:?}");
        assert_eq!(spec.obstacles[1].1, 12, "the first DATA line");
    }

    #[test]
    fn off_lattice_points_keep_their_own_squares() {
        let text = "\u{feff}2D-Map\nResolution: 100\nDATA\n0 0\n100 0\n1030 2010\n";
        let spec = parse(text, "m.map").expect("valid");
        let boxes: Vec<_> = spec
            .obstacles
            .iter()
            .filter_map(|(o, _)| match o {
                Obstacle::Box { center, size, .. } => Some((*center, *size)),
                Obstacle::Wall { closed: true, .. } => None,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(boxes.len(), 2, "{boxes:?}");
        let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12;
        assert!(boxes.iter().any(|(c, s)| near(*c, [0.05, 0.0]) && near(*s, [0.2, 0.1])), "{boxes:?}");
        assert!(boxes.iter().any(|(c, s)| near(*c, [1.03, 2.01]) && near(*s, [0.1, 0.1])), "{boxes:?}");
    }

    #[test]
    fn bad_maps_name_line_and_problem() {
        let msg = parse("P5\n", "x.map").expect_err("not a map").to_string();
        assert!(msg.starts_with("x.map:1:1:") && msg.contains("2D-Map"), "{msg}");
        let msg = parse("2D-Map\nLINES\n1 2 3\n", "x.map").expect_err("arity").to_string();
        assert!(msg.starts_with("x.map:3:") && msg.contains("4 numbers"), "{msg}");
        let msg = parse("2D-Map\nResolution: 0\n", "x.map").expect_err("resolution").to_string();
        assert!(msg.starts_with("x.map:2:") && msg.contains("Resolution"), "{msg}");
        let msg = parse("2D-Map\nhello world\n", "x.map").expect_err("garbage").to_string();
        assert!(msg.starts_with("x.map:2:1:"), "{msg}");
        let msg = parse("2D-Map\nCairn: RobotHome 1 two 3\n", "x.map").expect_err("cairn").to_string();
        assert!(msg.starts_with("x.map:2:") && msg.contains("two"), "{msg}");
    }
}
