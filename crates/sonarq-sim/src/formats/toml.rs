//! The native world format: TOML, metres and degrees (DESIGN.md "World files").
//!
//! ```toml
//! name = "L corridor"
//! [start]
//! x = 1.0
//! y = 1.0
//! theta_deg = 0.0
//! [[wall]]               # a polyline of wall segments
//! points = [[0, 0], [20, 0], [20, 10]]
//! closed = false
//! [[box]]
//! center = [5, 2]
//! size = [1.0, 0.5]
//! angle_deg = 0
//! [[circle]]
//! center = [8, 3]
//! radius = 0.3
//! [[polygon]]
//! points = [[2, 2], [3, 2], [2.5, 3]]
//! [[point]]              # a named point of interest (not an obstacle), e.g. an ARIA goal;
//!                        # [[goal]] is the same table by another name (the goal task's goals)
//! name = "Goal 1"
//! x = 3.0
//! y = 1.5
//! [[mover]]              # a moving obstacle (crate::movers): circle or box, waypoints, speed
//! circle = { radius = 0.3 }
//! waypoints = [[2.0, 1.0], [6.0, 1.0]]
//! speed_mps = 0.3
//! mode = "bounce"        # "loop" (default) | "bounce" | "wander"
//! ```
//!
//! Unknown keys are errors; every error names the file, the line and the problem. Files are
//! read up to [`MAX_TEXT_BYTES`], and parsed in time linear in their size.
//! [`write()`] (also [`World::to_toml`]) turns any [`World`] (whatever format it came from)
//! back into this format.

use std::path::Path;

use ::toml::Spanned;
use serde::Deserialize;

use super::options::ImportOptions;
use super::text::{LineIndex, MAX_TEXT_BYTES, name_from_label};
use crate::error::{Result, SimError};
use crate::movers::{Mover, MoverMode, MoverShape};
use crate::pose::Pose;
use crate::world::{NamedPoint, Obstacle, World, WorldSpec};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlWorld {
    name: Option<String>,
    start: Option<Spanned<TomlStart>>,
    #[serde(default)]
    wall: Vec<Spanned<TomlWall>>,
    #[serde(default, rename = "box")]
    boxes: Vec<Spanned<TomlBox>>,
    #[serde(default)]
    circle: Vec<Spanned<TomlCircle>>,
    #[serde(default)]
    polygon: Vec<Spanned<TomlPolygon>>,
    #[serde(default)]
    point: Vec<Spanned<TomlPoint>>,
    /// `[[goal]]`: a named point by another name (the goal task's goals, in file order with the
    /// `[[point]]`s).
    #[serde(default)]
    goal: Vec<Spanned<TomlPoint>>,
    #[serde(default)]
    mover: Vec<Spanned<TomlMover>>,
}

/// A `[[mover]]` table: exactly one of `circle` and `box`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlMover {
    circle: Option<TomlMoverCircle>,
    #[serde(rename = "box")]
    boxed: Option<TomlMoverBox>,
    waypoints: Vec<[f64; 2]>,
    speed_mps: f64,
    #[serde(default)]
    mode: MoverMode,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlMoverCircle {
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlMoverBox {
    size: [f64; 2],
}

impl TomlMover {
    /// The mover, or what is wrong with its shape keys.
    fn into_mover(self) -> std::result::Result<Mover, &'static str> {
        let shape = match (self.circle, self.boxed) {
            (Some(c), None) => MoverShape::Circle { radius: c.radius },
            (None, Some(b)) => MoverShape::Box { size: b.size },
            (None, None) => {
                return Err("a mover needs a shape: circle = { radius = .. } or box = { size = [.., ..] }");
            }
            (Some(_), Some(_)) => return Err("a mover has one shape: circle or box, not both"),
        };
        Ok(Mover { shape, waypoints: self.waypoints, speed_mps: self.speed_mps, mode: self.mode })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlPoint {
    #[serde(default)]
    name: String,
    x: f64,
    y: f64,
    #[serde(default)]
    theta_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlStart {
    x: f64,
    y: f64,
    #[serde(default)]
    theta_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlWall {
    points: Vec<[f64; 2]>,
    #[serde(default)]
    closed: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlBox {
    center: [f64; 2],
    size: [f64; 2],
    #[serde(default)]
    angle_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlCircle {
    center: [f64; 2],
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlPolygon {
    points: Vec<[f64; 2]>,
}

/// Reads (at most [`MAX_TEXT_BYTES`], UTF-8) and parses a TOML world file.
pub(crate) fn import(path: &Path, label: &str, _options: ImportOptions) -> Result<WorldSpec> {
    let text = sonarq_io::read_text_capped(path, MAX_TEXT_BYTES)
        .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
    parse(&text, label)
}

/// Parses TOML world text; `label` names the source in errors.
pub(crate) fn parse(text: &str, label: &str) -> Result<WorldSpec> {
    let lines = LineIndex::new(text);
    let doc: TomlWorld = ::toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| lines.line_col(s.start));
        SimError::Parse { file: label.to_owned(), line, column, message: e.message().trim().to_owned() }
    })?;
    let line_of = |start: usize| lines.line(start);
    let mut obstacles: Vec<(usize, Obstacle)> = Vec::new();
    for w in doc.wall {
        let at = w.span().start;
        let w = w.into_inner();
        obstacles.push((at, Obstacle::Wall { points: w.points, closed: w.closed }));
    }
    for b in doc.boxes {
        let at = b.span().start;
        let b = b.into_inner();
        obstacles.push((at, Obstacle::Box { center: b.center, size: b.size, angle_deg: b.angle_deg }));
    }
    for c in doc.circle {
        let at = c.span().start;
        let c = c.into_inner();
        obstacles.push((at, Obstacle::Circle { center: c.center, radius: c.radius }));
    }
    for p in doc.polygon {
        let at = p.span().start;
        obstacles.push((at, Obstacle::Polygon { points: p.into_inner().points }));
    }
    // File order, so that collider order (and any tie-break) follows the text.
    obstacles.sort_by_key(|(at, _)| *at);
    let start = doc.start.map(|s| {
        let line = line_of(s.span().start);
        let s = s.into_inner();
        (Pose::from_degrees(s.x, s.y, s.theta_deg), line)
    });
    let name = doc.name.unwrap_or_else(|| name_from_label(label));
    let mut named: Vec<Spanned<TomlPoint>> = doc.point.into_iter().chain(doc.goal).collect();
    named.sort_by_key(|p| p.span().start);
    let points = named
        .into_iter()
        .map(|p| {
            let line = line_of(p.span().start);
            let p = p.into_inner();
            (NamedPoint { name: p.name, pose: Pose::from_degrees(p.x, p.y, p.theta_deg) }, line)
        })
        .collect();
    let mut movers = Vec::with_capacity(doc.mover.len());
    for m in doc.mover {
        let line = line_of(m.span().start);
        let mover = m.into_inner().into_mover().map_err(|message| SimError::Geometry {
            file: label.to_owned(),
            line,
            message: format!("mover {}: {message}", movers.len() + 1),
        })?;
        movers.push((mover, line));
    }
    Ok(WorldSpec {
        name,
        source: label.to_owned(),
        start,
        obstacles: obstacles.into_iter().map(|(at, o)| (o, line_of(at))).collect(),
        points,
        outlines: Vec::new(),
        movers,
    })
}

/// A float as TOML: Rust's shortest round-trip form (`1.0`, `0.25`, `1e-7`), so that reading
/// it back gives the same bits.
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn pair(p: [f64; 2]) -> String {
    format!("[{}, {}]", num(p[0]), num(p[1]))
}

fn pairs(points: &[[f64; 2]]) -> String {
    let items: Vec<String> = points.iter().map(|p| pair(*p)).collect();
    format!("[{}]", items.join(", "))
}

/// Writes `world` in the native TOML format: name, start pose, every obstacle in order, the
/// named points and the movers. Loading the text back gives the same obstacles (bit for bit), start and
/// points.
///
/// # Example
/// ```
/// use sonarq_sim::{Obstacle, Pose, World, formats};
/// let room = vec![Obstacle::Wall { points: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]], closed: true }];
/// let world = World::new("room", room, Some(Pose::new(2.0, 1.0, 0.0)))?;
/// let again = World::from_toml_str(&formats::toml::write(&world), "again.toml")?;
/// assert_eq!(again.obstacles(), world.obstacles());
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
pub fn write(world: &World) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let quoted = |s: &str| ::toml::Value::String(s.to_owned()).to_string();
    let _ = writeln!(out, "# Written by sonarq from {}", world.source().replace(['\n', '\r'], " "));
    let _ = writeln!(out, "name = {}", quoted(world.name()));
    if let Some(s) = world.start() {
        let _ = writeln!(
            out,
            "\n[start]\nx = {}\ny = {}\ntheta_deg = {}",
            num(s.x),
            num(s.y),
            num(s.theta.to_degrees())
        );
    }
    for obstacle in world.obstacles() {
        let _ = match obstacle {
            Obstacle::Wall { points, closed } => {
                writeln!(out, "\n[[wall]]\npoints = {}\nclosed = {closed}", pairs(points))
            }
            Obstacle::Box { center, size, angle_deg } => writeln!(
                out,
                "\n[[box]]\ncenter = {}\nsize = {}\nangle_deg = {}",
                pair(*center),
                pair(*size),
                num(*angle_deg)
            ),
            Obstacle::Circle { center, radius } => {
                writeln!(out, "\n[[circle]]\ncenter = {}\nradius = {}", pair(*center), num(*radius))
            }
            Obstacle::Polygon { points } => writeln!(out, "\n[[polygon]]\npoints = {}", pairs(points)),
        };
    }
    for p in world.points() {
        let _ = writeln!(
            out,
            "\n[[point]]\nname = {}\nx = {}\ny = {}\ntheta_deg = {}",
            quoted(&p.name),
            num(p.pose.x),
            num(p.pose.y),
            num(p.pose.theta.to_degrees())
        );
    }
    for m in world.movers() {
        let shape = match m.shape {
            MoverShape::Circle { radius } => format!("circle = {{ radius = {} }}", num(radius)),
            MoverShape::Box { size } => format!("box = {{ size = {} }}", pair(size)),
        };
        let mode = match m.mode {
            MoverMode::Loop => "loop",
            MoverMode::Bounce => "bounce",
            MoverMode::Wander => "wander",
        };
        let _ = writeln!(
            out,
            "\n[[mover]]\n{shape}\nwaypoints = {}\nspeed_mps = {}\nmode = \"{mode}\"",
            pairs(&m.waypoints),
            num(m.speed_mps)
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_example_parses_in_file_order() {
        let text = r#"
name = "L corridor"
[start]
x = 1.0
y = 1.0
theta_deg = 0.0
[[wall]]
points = [[0, 0], [20, 0], [20, 10]]
closed = false
[[box]]
center = [5, 2]
size = [1.0, 0.5]
angle_deg = 0
[[circle]]
center = [8, 3]
radius = 0.3
[[polygon]]
points = [[2, 2], [3, 2], [2.5, 3]]
"#;
        let spec = parse(text, "example.toml").expect("the DESIGN.md example parses");
        assert_eq!(spec.name, "L corridor");
        assert_eq!(spec.obstacles.len(), 4);
        assert!(matches!(spec.obstacles[0].0, Obstacle::Wall { .. }));
        assert!(matches!(spec.obstacles[3].0, Obstacle::Polygon { .. }));
        let (start, line) = spec.start.expect("start pose");
        assert_eq!((start.x, start.y, start.theta), (1.0, 1.0, 0.0));
        assert!((3..=4).contains(&line), "start table near line 3, got {line}");
    }

    #[test]
    fn goal_tables_are_named_points_kept_in_file_order_with_the_points() {
        let text = r#"
[[wall]]
points = [[0, 0], [10, 0], [10, 4], [0, 4]]
closed = true
[[goal]]
name = "dock"
x = 8.0
y = 2.0
[[point]]
name = "sign"
x = 5.0
y = 3.0
[[goal]]
x = 2.0
y = 1.0
theta_deg = 90
"#;
        let spec = parse(text, "goals.toml").expect("goals parse");
        let names: Vec<&str> = spec.points.iter().map(|(p, _)| p.name.as_str()).collect();
        assert_eq!(names, ["dock", "sign", ""]);
        let (last, line) = &spec.points[2];
        assert_eq!((last.pose.x, last.pose.y), (2.0, 1.0));
        assert!((last.pose.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(*line, 13, "the line of the second [[goal]]");
        let bad = parse("[[goal]]\nx = 1.0\n", "bad.toml").expect_err("y is missing");
        assert!(bad.to_string().contains("bad.toml"), "{bad}");
    }
}
