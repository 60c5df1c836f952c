//! What a world is made of, before validation: obstacles in the native format's vocabulary,
//! named points, the bounding box, and the spec every importer produces.

use std::ops::Range;

use crate::movers::Mover;
use crate::pose::Pose;

/// One static obstacle, in metres and degrees (the native world format's vocabulary).
///
/// Serde gives it the shape of a TOML table with its kind named (`{kind = "box", center = [..],
/// size = [..], angle_deg = 0}`), for [`crate::world::WorldDef`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Obstacle {
    /// A polyline of wall segments (infinitely thin); `closed` joins the last point to the first.
    Wall {
        /// The polyline's points `[x, y]`.
        points: Vec<[f64; 2]>,
        /// Whether the last point connects back to the first.
        closed: bool,
    },
    /// A solid rectangle.
    Box {
        /// Centre `[x, y]`.
        center: [f64; 2],
        /// Full size `[width, height]` before rotation.
        size: [f64; 2],
        /// Rotation counter-clockwise, in degrees.
        angle_deg: f64,
    },
    /// A solid disc.
    Circle {
        /// Centre `[x, y]`.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// A solid simple polygon (convex or not; either orientation).
    Polygon {
        /// The polygon's vertices `[x, y]`, not repeated at the end.
        points: Vec<[f64; 2]>,
    },
}

impl Obstacle {
    /// The name of the obstacle's kind, as in the TOML format (`wall`, `box`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Obstacle::Wall { .. } => "wall",
            Obstacle::Box { .. } => "box",
            Obstacle::Circle { .. } => "circle",
            Obstacle::Polygon { .. } => "polygon",
        }
    }
}

/// An axis-aligned bounding box in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bounds {
    /// Smallest x.
    pub min_x: f64,
    /// Smallest y.
    pub min_y: f64,
    /// Largest x.
    pub max_x: f64,
    /// Largest y.
    pub max_y: f64,
}

impl Bounds {
    /// Width (x extent) in metres.
    pub fn width(&self) -> f64 {
        self.max_x - self.min_x
    }

    /// Height (y extent) in metres.
    pub fn height(&self) -> f64 {
        self.max_y - self.min_y
    }

    /// The box around nothing (every `add` then grows it).
    pub(crate) fn empty() -> Self {
        Self {
            min_x: f64::INFINITY,
            min_y: f64::INFINITY,
            max_x: f64::NEG_INFINITY,
            max_y: f64::NEG_INFINITY,
        }
    }

    /// Grows the box to hold (`x`, `y`).
    pub(crate) fn add(&mut self, x: f64, y: f64) {
        self.min_x = self.min_x.min(x);
        self.min_y = self.min_y.min(y);
        self.max_x = self.max_x.max(x);
        self.max_y = self.max_y.max(y);
    }

    /// The four corners, counter-clockwise from (`min_x`, `min_y`).
    pub(crate) fn corners(&self) -> Vec<[f64; 2]> {
        vec![
            [self.min_x, self.min_y],
            [self.max_x, self.min_y],
            [self.max_x, self.max_y],
            [self.min_x, self.max_y],
        ]
    }
}

/// A named point of interest kept from a world file (an ARIA `Goal` cairn, a TOML `[[point]]`):
/// not an obstacle, just a labelled pose.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NamedPoint {
    /// The point's label (may be empty).
    pub name: String,
    /// Where it is, in metres and radians.
    pub pose: Pose,
}

/// A world description before validation: what every importer produces.
#[derive(Debug, Clone)]
pub(crate) struct WorldSpec {
    /// Display name.
    pub name: String,
    /// File name or label, for error messages.
    pub source: String,
    /// Start pose and the 1-based line it was read from (0 if none).
    pub start: Option<(Pose, usize)>,
    /// Obstacles with the 1-based line each was read from (0 if none).
    pub obstacles: Vec<(Obstacle, usize)>,
    /// Named points (e.g. ARIA Goal cairns) with the line each was read from.
    pub points: Vec<(NamedPoint, usize)>,
    /// The outlines of a grid map's merged boxes (empty for other worlds).
    pub outlines: Vec<RayOutline>,
    /// Moving obstacles with the line each was read from (only the TOML format has them).
    pub movers: Vec<(Mover, usize)>,
}

/// The outline of the union of some of a world's boxes (the cells of a grid map, merged): the
/// edges sonar rays are cast against in place of the boxes' own, fewer and without the ones two
/// boxes share. A ray from free space meets the outline where it meets the first box.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct RayOutline {
    /// The obstacles (indices into [`WorldSpec::obstacles`]) whose union it outlines.
    pub obstacles: Range<usize>,
    /// The outline's segments `[x1, y1, x2, y2]`, metres.
    pub segments: Vec<[f64; 4]>,
}
