//! Saphira / `SRIsim` world files (`.wld`), the simulator of the paper.
//!
//! ```text
//! ;; a 10 m room with a pillar, in millimetres
//! width 10000
//! height 8000
//! 0 0 10000 0            ; a wall line: x1 y1 x2 y2
//! position 1000 1000 90  ; the start pose: x y heading (degrees)
//! push 5000 4000 45      ; a frame: origin x y, rotation (degrees)
//!   -250 -250 250 -250   ; lines inside it are in the frame's coordinates
//!   push 0 1000 0        ; frames nest and compose
//!     0 0 500 0
//!   pop
//! pop
//! ```
//!
//! Millimetres become metres; `;` starts a comment; `width` and `height` give the world's extent
//! (checked, informational: the walls are the lines, and they must close the world). `push x y
//! phi` … `pop` frames compose (ARIA's `convertSfWorldToArMap` ignores them; here they are
//! applied to lines and to `position`); a missing heading or frame angle is 0. Zero-length lines
//! are skipped. Keywords are case-insensitive; anything else is an error naming the file, line
//! and column. Frames nest at most [`MAX_FRAME_DEPTH`] deep; files are read up to
//! [`MAX_TEXT_BYTES`].

use std::path::Path;

use super::options::ImportOptions;
use super::text::{
    MAX_MM, MAX_TEXT_BYTES, name_from_label, number, parse_error, push_obstacle, read_text_lossy, tokens,
};
use crate::error::Result;
use crate::pose::Pose;
use crate::world::{Obstacle, WorldSpec};

/// Deepest accepted nesting of `push` frames.
pub const MAX_FRAME_DEPTH: usize = 1000;

/// A coordinate frame: origin (mm) and rotation.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: f64,
    y: f64,
    theta: f64,
}

impl Frame {
    fn apply(&self, px: f64, py: f64) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [self.x + c * px - s * py, self.y + s * px + c * py]
    }
}

/// Reads a `.wld` world file (at most [`MAX_TEXT_BYTES`]).
pub(crate) fn import(path: &Path, label: &str, _options: ImportOptions) -> Result<WorldSpec> {
    parse(&read_text_lossy(path, MAX_TEXT_BYTES)?, label)
}

/// Parses `.wld` text; `label` names the source in errors.
pub(crate) fn parse(text: &str, label: &str) -> Result<WorldSpec> {
    let mut frames = vec![Frame { x: 0.0, y: 0.0, theta: 0.0 }];
    let mut obstacles = Vec::new();
    let mut start = None;
    for (index, raw) in text.trim_start_matches('\u{feff}').lines().enumerate() {
        let line_no = index + 1;
        let content = raw.split(';').next().unwrap_or("");
        let toks = tokens(content);
        let Some(&(col0, first)) = toks.first() else {
            continue;
        };
        let err = |col: usize, msg: String| parse_error(label, line_no, col, msg);
        // `min..=n` numbers; missing trailing ones are 0 (a heading or a frame's angle).
        let args_range = |min: usize, n: usize, usage: &str| -> Result<Vec<f64>> {
            if !(min + 1..=n + 1).contains(&toks.len()) {
                let want = if min == n { n.to_string() } else { format!("{min} to {n}") };
                return Err(err(
                    col0,
                    format!("`{usage}` takes {want} number(s), found {} on the line", toks.len() - 1),
                ));
            }
            toks[1..]
                .iter()
                .map(|&(col, t)| number(t, &format!("`{first}` argument"), MAX_MM).map_err(|m| err(col, m)))
                .chain(std::iter::repeat_with(|| Ok(0.0)).take(n + 1 - toks.len()))
                .collect()
        };
        let args = |n: usize, usage: &str| args_range(n, n, usage);
        let frame = *frames.last().unwrap_or(&Frame { x: 0.0, y: 0.0, theta: 0.0 });
        match first.to_ascii_lowercase().as_str() {
            "width" | "height" => {
                let v = args(1, &format!("{first} mm"))?;
                if v[0] <= 0.0 {
                    return Err(err(toks[1].0, format!("`{first}` must be positive, got {}", v[0])));
                }
            }
            "position" => {
                let v = args_range(2, 3, "position x y th")?;
                if start.is_none() {
                    let [x, y] = frame.apply(v[0], v[1]);
                    let theta = frame.theta + v[2].to_radians();
                    start = Some((Pose::new(x / 1000.0, y / 1000.0, theta), line_no));
                }
            }
            "push" => {
                let v = args_range(2, 3, "push x y phi")?;
                if frames.len() > MAX_FRAME_DEPTH {
                    return Err(err(col0, format!("frames nest more than {MAX_FRAME_DEPTH} deep")));
                }
                let [x, y] = frame.apply(v[0], v[1]);
                frames.push(Frame { x, y, theta: frame.theta + v[2].to_radians() });
            }
            "pop" => {
                args(0, "pop")?;
                if frames.len() <= 1 {
                    return Err(err(col0, "`pop` without a matching `push`".into()));
                }
                frames.pop();
            }
            _ if first.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+' || c == '.') => {
                if toks.len() != 4 {
                    return Err(err(
                        col0,
                        format!("a wall line takes 4 numbers (x1 y1 x2 y2), found {}", toks.len()),
                    ));
                }
                let mut v = [0.0; 4];
                for (slot, &(col, t)) in v.iter_mut().zip(&toks) {
                    *slot = number(t, "wall coordinate", MAX_MM).map_err(|m| err(col, m))?;
                }
                let a = frame.apply(v[0], v[1]);
                let b = frame.apply(v[2], v[3]);
                if (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-3 {
                    continue;
                }
                let points = vec![[a[0] / 1000.0, a[1] / 1000.0], [b[0] / 1000.0, b[1] / 1000.0]];
                push_obstacle(&mut obstacles, Obstacle::Wall { points, closed: false }, line_no, label)?;
            }
            _ => {
                return Err(err(
                    col0,
                    format!(
                        "unknown keyword {first:?} (expected width, height, position, push, pop or a wall \
                         line x1 y1 x2 y2)"
                    ),
                ));
            }
        }
    }
    Ok(WorldSpec {
        name: name_from_label(label),
        source: label.to_owned(),
        start,
        obstacles,
        points: Vec::new(),
        outlines: Vec::new(),
        movers: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(spec: &WorldSpec, i: usize) -> [[f64; 2]; 2] {
        match &spec.obstacles[i].0 {
            Obstacle::Wall { points, .. } => [points[0], points[1]],
            other => panic!("not a wall: {other:?}"),
        }
    }

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
    }

    #[test]
    fn nested_frames_compose_translation_and_rotation() {
        let text = "push 1000 0 90\n0 0 1000 0\npush 1000 0 90\n0 0 1000 0\npop\npop\n0 0 0 500\n";
        let spec = parse(text, "f.wld").expect("valid");
        assert_eq!(spec.obstacles.len(), 3);
        // First frame: origin (1, 0) m, rotated 90°: local +x points along world +y.
        let w = wall(&spec, 0);
        assert!(close(w[0], [1.0, 0.0]) && close(w[1], [1.0, 1.0]), "{w:?}");
        // Second frame: origin at local (1000, 0) of the first = world (1, 1) m, rotated 180°.
        let w = wall(&spec, 1);
        assert!(close(w[0], [1.0, 1.0]) && close(w[1], [0.0, 1.0]), "{w:?}");
        let w = wall(&spec, 2);
        assert!(close(w[0], [0.0, 0.0]) && close(w[1], [0.0, 0.5]), "{w:?}");
        assert_eq!(spec.obstacles[2].1, 7, "line numbers are kept");
    }

    #[test]
    fn position_inside_a_frame_is_transformed_and_comments_are_ignored() {
        let spec =
            parse("; hi\npush 2000 1000 90 ; frame\nposition 1000 0 45\npop\n", "p.wld").expect("valid");
        let (pose, line) = spec.start.expect("a start");
        assert_eq!(line, 3);
        assert!((pose.x - 2.0).abs() < 1e-12 && (pose.y - 2.0).abs() < 1e-12, "{pose:?}");
        assert!((pose.theta - 135f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_missing_heading_or_frame_angle_is_zero() {
        let spec = parse("push 1000 0\nposition 500 0\npop\n0 0 1000 0\n", "h.wld").expect("valid");
        let (pose, _) = spec.start.expect("a start");
        assert_eq!((pose.x, pose.y, pose.theta), (1.5, 0.0, 0.0));
        assert!(parse("position 1\n", "h.wld").is_err(), "x and y are required");
    }

    #[test]
    fn errors_name_line_and_column() {
        let msg = parse("width 100\n0 0 10 x\n", "bad.wld").expect_err("bad number").to_string();
        assert!(msg.starts_with("bad.wld:2:8:"), "{msg}");
        let msg = parse("pop\n", "bad.wld").expect_err("unbalanced").to_string();
        assert!(msg.contains("bad.wld:1:") && msg.contains("push"), "{msg}");
        let msg = parse("\n\nfoo 1 2\n", "bad.wld").expect_err("keyword").to_string();
        assert!(msg.contains("bad.wld:3:1") && msg.contains("foo"), "{msg}");
        let msg = parse("0 0 1 2 3\n", "bad.wld").expect_err("arity").to_string();
        assert!(msg.contains("4 numbers"), "{msg}");
        assert!(parse("0 0 1e300 0\n", "bad.wld").is_err(), "huge coordinates");
        assert!(parse("0 0 inf 0\n", "bad.wld").is_err(), "non-finite coordinates");
    }
}
