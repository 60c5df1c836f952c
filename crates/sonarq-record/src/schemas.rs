//! Message schemas: Foxglove's well-known types as JSON Schema, and sonarq's own two.
//!
//! Foxglove recognises a channel as one of its well-known types by the schema *name*
//! (`foxglove.FrameTransform`, …) with schema encoding `jsonschema` and message encoding `json`,
//! so a file written with these needs nothing configured in the app. The schema texts below are
//! built to match Foxglove's published JSON schemas (`schemas/jsonschema/*.json` in the Foxglove
//! SDK) field for field: the same names, types, enum values and `required` lists. They are
//! generated from a few shared pieces (`time`, `Vector3`, `Quaternion`, `Pose`, `Color`, …) just as
//! Foxglove's generator composes them.
//!
//! The message structs (`pub(crate)`) serialise to exactly those fields. A non-finite `f64`
//! becomes JSON `null`; the recorder refuses non-finite geometry before it gets here, so only the
//! agent's numbers (Q values, TD error, reward) can ever be `null`, which their schema allows.

use serde::Serialize;
use serde_json::{Value, json};

/// Schema encoding of every channel: JSON Schema.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Message encoding of every channel: JSON.
pub const MESSAGE_ENCODING: &str = "json";

/// Schema name of `/tf`.
pub const FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
/// Schema name of `/sonar/<i>`.
pub const LASER_SCAN: &str = "foxglove.LaserScan";
/// Schema name of `/world` and `/robot/path`.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of `/events`.
pub const LOG: &str = "foxglove.Log";
/// Schema name of `/agent` (sonarq's own).
pub const AGENT_STEP: &str = "sonarq.AgentStep";
/// Schema name of `/metrics` (sonarq's own).
pub const WINDOW_METRICS: &str = "sonarq.WindowMetrics";

/// The JSON Schema text for one of the schema names above, or `None` for an unknown name.
///
/// # Example
/// ```
/// let schema = sonarq_record::schemas::schema_json(sonarq_record::schemas::LASER_SCAN).unwrap();
/// assert_eq!(schema["title"], "foxglove.LaserScan");
/// ```
pub fn schema_json(name: &str) -> Option<Value> {
    Some(match name {
        FRAME_TRANSFORM => frame_transform(),
        LASER_SCAN => laser_scan(),
        SCENE_UPDATE => scene_update(),
        LOG => log(),
        AGENT_STEP => agent_step(),
        WINDOW_METRICS => window_metrics(),
        _ => return None,
    })
}

// ---------------------------------------------------------------------------------------------
// Schema pieces, composed as Foxglove's generator composes them.

fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn duration(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": { "type": "integer" },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn xyz(title: &str, description: &str, what: &str) -> Value {
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": {
            "x": { "type": "number", "description": format!("x {what}") },
            "y": { "type": "number", "description": format!("y {what}") },
            "z": { "type": "number", "description": format!("z {what}") }
        },
        "required": ["x", "y", "z"]
    })
}

fn vector3(description: &str) -> Value {
    xyz("foxglove.Vector3", description, "component")
}

fn point3() -> Value {
    xyz("foxglove.Point3", "A point representing a position in 3D space", "coordinate position")
}

fn quaternion(description: &str) -> Value {
    json!({
        "title": "foxglove.Quaternion",
        "description": description,
        "type": "object",
        "properties": {
            "x": { "type": "number", "description": "x value" },
            "y": { "type": "number", "description": "y value" },
            "z": { "type": "number", "description": "z value" },
            "w": { "type": "number", "description": "w value" }
        },
        "required": ["x", "y", "z", "w"]
    })
}

fn pose(description: &str) -> Value {
    json!({
        "title": "foxglove.Pose",
        "description": description,
        "type": "object",
        "properties": {
            "position": vector3("Point denoting position in 3D space"),
            "orientation": quaternion("Quaternion denoting orientation in 3D space")
        },
        "required": ["position", "orientation"]
    })
}

fn color(description: &str) -> Value {
    json!({
        "title": "foxglove.Color",
        "description": description,
        "type": "object",
        "properties": {
            "r": { "type": "number", "description": "Red value between 0 and 1" },
            "g": { "type": "number", "description": "Green value between 0 and 1" },
            "b": { "type": "number", "description": "Blue value between 0 and 1" },
            "a": { "type": "number", "description": "Alpha value between 0 and 1" }
        },
        "required": ["r", "g", "b", "a"]
    })
}

fn array(items: &Value, description: &str) -> Value {
    json!({ "type": "array", "items": items, "description": description })
}

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn boolean(description: &str) -> Value {
    json!({ "type": "boolean", "description": description })
}

fn string(description: &str) -> Value {
    json!({ "type": "string", "description": description })
}

fn indices() -> Value {
    array(
        &json!({ "type": "integer", "minimum": 0 }),
        "Indices into the `points` and `colors` attribute arrays, which can be used to avoid \
         duplicating attribute data.\n\nIf omitted or empty, indexing will not be used. This default \
         behavior is equivalent to specifying [0, 1, ..., N-1] for the indices (where N is the number \
         of `points` provided).",
    )
}

fn enumeration(title: &str, description: &str, values: &[(&str, u32, &str)]) -> Value {
    let one_of: Vec<Value> = values
        .iter()
        .map(|(name, value, doc)| json!({ "title": name, "const": value, "description": doc }))
        .collect();
    json!({ "title": title, "description": description, "oneOf": one_of })
}

// ---------------------------------------------------------------------------------------------
// Foxglove's well-known schemas.

fn frame_transform() -> Value {
    json!({
        "title": FRAME_TRANSFORM,
        "description": "A transform between two reference frames in 3D space",
        "$comment": "Matches Foxglove's published schema (foxglove-sdk schemas/jsonschema)",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of transform"),
            "parent_frame_id": string("Name of the parent frame"),
            "child_frame_id": string("Name of the child frame"),
            "translation": vector3(
                "Translation component of the transform, representing the position of the child \
                 frame's origin in the parent frame."
            ),
            "rotation": quaternion(
                "Rotation component of the transform, representing the orientation of the child \
                 frame in the parent frame"
            )
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    })
}

fn laser_scan() -> Value {
    json!({
        "title": LASER_SCAN,
        "description": "A single scan from a planar laser range-finder",
        "$comment": "Matches Foxglove's published schema (foxglove-sdk schemas/jsonschema)",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of scan"),
            "frame_id": string("Frame of reference"),
            "pose": pose(
                "Origin of scan relative to frame of reference; points are positioned in the x-y plane \
                 relative to this origin; angles are interpreted as counterclockwise rotations around \
                 the z axis with 0 rad being in the +x direction"
            ),
            "start_angle": number("Bearing of first point, in radians"),
            "end_angle": number("Bearing of last point, in radians"),
            "ranges": array(
                &json!({ "type": "number" }),
                "Distance of detections from origin; assumed to be at equally-spaced angles between \
                 `start_angle` and `end_angle`"
            ),
            "intensities": array(&json!({ "type": "number" }), "Intensity of detections")
        },
        "required": ["timestamp", "frame_id", "pose", "start_angle", "end_angle", "ranges", "intensities"]
    })
}

fn log() -> Value {
    json!({
        "title": LOG,
        "description": "A log message",
        "$comment": "Matches Foxglove's published schema (foxglove-sdk schemas/jsonschema)",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of log message"),
            "level": enumeration("foxglove.LogLevel", "Log level", &[
                ("UNKNOWN", 0, "Unknown log level"),
                ("DEBUG", 1, "Debug log level"),
                ("INFO", 2, "Info log level"),
                ("WARNING", 3, "Warning log level"),
                ("ERROR", 4, "Error log level"),
                ("FATAL", 5, "Fatal log level"),
            ]),
            "message": string("Log message"),
            "name": string("Process or node name"),
            "file": string("Filename"),
            "line": { "type": "integer", "minimum": 0, "description": "Line number in the file" }
        },
        "required": ["timestamp", "level", "message", "name", "file", "line"]
    })
}

fn primitive(title: &str, description: &str, properties: &Value, required: &[&str]) -> Value {
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required
    })
}

/// Arrow, cube, sphere and cylinder primitives.
fn solid_primitives() -> [Value; 4] {
    let arrow = primitive(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        &json!({
            "pose": pose("Position of the arrow's tail and orientation of the arrow. Identity orientation \
                          means the arrow points in the +x direction."),
            "shaft_length": number("Length of the arrow shaft"),
            "shaft_diameter": number("Diameter of the arrow shaft"),
            "head_length": number("Length of the arrow head"),
            "head_diameter": number("Diameter of the arrow head"),
            "color": color("Color of the arrow")
        }),
        &["pose", "shaft_length", "shaft_diameter", "head_length", "head_diameter", "color"],
    );
    let sized = |title: &str, description: &str, pose_doc: &str, size_doc: &str, color_doc: &str| {
        primitive(
            title,
            description,
            &json!({ "pose": pose(pose_doc), "size": vector3(size_doc), "color": color(color_doc) }),
            &["pose", "size", "color"],
        )
    };
    let cube = sized(
        "foxglove.CubePrimitive",
        "A primitive representing a cube or rectangular prism",
        "Position of the center of the cube and orientation of the cube",
        "Size of the cube along each axis",
        "Color of the cube",
    );
    let sphere = sized(
        "foxglove.SpherePrimitive",
        "A primitive representing a sphere or ellipsoid",
        "Position of the center of the sphere and orientation of the sphere",
        "Size (diameter) of the sphere along each axis",
        "Color of the sphere",
    );
    let cylinder = primitive(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        &json!({
            "pose": pose("Position of the center of the cylinder and orientation of the cylinder. The \
                          flat face(s) are perpendicular to the z-axis."),
            "size": vector3("Size of the cylinder's bounding box"),
            "bottom_scale": number("0-1, ratio of the diameter of the cylinder's bottom face (min z) to \
                                    the bottom of the bounding box"),
            "top_scale": number("0-1, ratio of the diameter of the cylinder's top face (max z) to the \
                                 top of the bounding box"),
            "color": color("Color of the cylinder")
        }),
        &["pose", "size", "bottom_scale", "top_scale", "color"],
    );
    [arrow, cube, sphere, cylinder]
}

/// Line and triangle-list primitives.
fn mesh_primitives() -> [Value; 2] {
    let line = primitive(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        &json!({
            "type": enumeration("foxglove.LineType", "Drawing primitive to use for lines", &[
                ("LINE_STRIP", 0, "Connected line segments: 0-1, 1-2, ..., (n-1)-n"),
                ("LINE_LOOP", 1, "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0"),
                ("LINE_LIST", 2, "Individual line segments: 0-1, 2-3, 4-5, ..."),
            ]),
            "pose": pose("Origin of lines relative to reference frame"),
            "thickness": number("Line thickness"),
            "scale_invariant": boolean("Indicates whether `thickness` is a fixed size in screen pixels \
                                        (true), or specified in world coordinates and scales with \
                                        distance from the camera (false)"),
            "points": array(&point3(), "Points along the line"),
            "color": color("Solid color to use for the whole line. Ignored if `colors` is non-empty."),
            "colors": array(&color("A color in RGBA format"),
                            "Per-point colors (if non-empty, must have the same length as `points`)."),
            "indices": indices()
        }),
        &["type", "pose", "thickness", "scale_invariant", "points", "color", "colors", "indices"],
    );
    let triangles = primitive(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        &json!({
            "pose": pose("Origin of triangles relative to reference frame"),
            "points": array(&point3(), "Vertices to use for triangles, interpreted as a list of triples \
                                       (0-1-2, 3-4-5, ...)"),
            "color": color("Solid color to use for the whole shape. Ignored if `colors` is non-empty."),
            "colors": array(&color("A color in RGBA format"),
                            "Per-vertex colors (if specified, must have the same length as `points`)."),
            "indices": indices()
        }),
        &["pose", "points", "color", "colors", "indices"],
    );
    [line, triangles]
}

/// Text and model primitives, and the metadata pair.
fn other_primitives() -> [Value; 3] {
    let text = primitive(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        &json!({
            "pose": pose("Position of the center of the text box and orientation of the text. Identity \
                          orientation means the text is oriented in the xy-plane and flows from -x to +x."),
            "billboard": boolean("Whether the text should respect `pose.orientation` (false) or always \
                                  face the camera (true)"),
            "font_size": number("Font size (height of one line of text)"),
            "scale_invariant": boolean("Indicates whether `font_size` is a fixed size in screen pixels \
                                        (true), or specified in world coordinates and scales with \
                                        distance from the camera (false)"),
            "color": color("Color of the text"),
            "text": string("Text")
        }),
        &["pose", "billboard", "font_size", "scale_invariant", "color", "text"],
    );
    let model = primitive(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file loaded from an external URL or embedded data",
        &json!({
            "pose": pose("Origin of model relative to reference frame"),
            "scale": vector3("Scale factor to apply to the model along each axis"),
            "color": color("Solid color to use for the whole model if `override_color` is true."),
            "override_color": boolean("Whether to use the color specified in `color` instead of any \
                                       materials embedded in the original model."),
            "url": string("URL pointing to model file. One of `url` or `data` should be non-empty."),
            "media_type": string("Media type of embedded model (e.g. `model/gltf-binary`). Required if \
                                  `data` is provided instead of `url`. Overrides the inferred media type \
                                  if `url` is provided."),
            "data": { "type": "string", "contentEncoding": "base64",
                      "description": "Embedded model. One of `url` or `data` should be non-empty. If \
                                      `data` is non-empty, `media_type` must be set to indicate the type \
                                      of the data." }
        }),
        &["pose", "scale", "color", "override_color", "url", "media_type", "data"],
    );
    let key_value = primitive(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        &json!({ "key": string("Key"), "value": string("Value") }),
        &["key", "value"],
    );
    [text, model, key_value]
}

fn scene_entity() -> Value {
    let [arrow, cube, sphere, cylinder] = solid_primitives();
    let [line, triangles] = mesh_primitives();
    let [text, model, key_value] = other_primitives();
    primitive(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share \
         the same frame of reference.",
        &json!({
            "timestamp": time("Timestamp of the entity"),
            "frame_id": string("Frame of reference"),
            "id": string("Identifier for the entity. A entity will replace any prior entity on the same \
                          topic with the same `id`."),
            "lifetime": duration("Length of time (relative to `timestamp`) after which the entity should \
                                  be automatically removed. Zero value indicates the entity should remain \
                                  visible until it is replaced or deleted."),
            "frame_locked": boolean("Whether the entity should keep its location in the fixed frame \
                                     (false) or follow the frame specified in `frame_id` as it moves \
                                     relative to the fixed frame (true)"),
            "metadata": array(&key_value, "Additional user-provided metadata associated with the entity. \
                                          Keys must be unique."),
            "arrows": array(&arrow, "Arrow primitives"),
            "cubes": array(&cube, "Cube primitives"),
            "spheres": array(&sphere, "Sphere primitives"),
            "cylinders": array(&cylinder, "Cylinder primitives"),
            "lines": array(&line, "Line primitives"),
            "triangles": array(&triangles, "Triangle list primitives"),
            "texts": array(&text, "Text primitives"),
            "models": array(&model, "Model primitives")
        }),
        &[
            "timestamp",
            "frame_id",
            "id",
            "lifetime",
            "frame_locked",
            "metadata",
            "arrows",
            "cubes",
            "spheres",
            "cylinders",
            "lines",
            "triangles",
            "texts",
            "models",
        ],
    )
}

fn scene_update() -> Value {
    let deletion = primitive(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        &json!({
            "timestamp": time("Timestamp of the deletion. Only matching entities earlier than this \
                               timestamp will be deleted."),
            "type": enumeration("foxglove.SceneEntityDeletionType", "Type of deletion action to perform", &[
                ("MATCHING_ID", 0, "Delete the existing entity on the same topic that has the provided `id`"),
                ("ALL", 1, "Delete all existing entities on the same topic"),
            ]),
            "id": string("Identifier which must match if `type` is `MATCHING_ID`.")
        }),
        &["timestamp", "type", "id"],
    );
    json!({
        "title": SCENE_UPDATE,
        "description": "An update to the entities displayed in a 3D scene",
        "$comment": "Matches Foxglove's published schema (foxglove-sdk schemas/jsonschema)",
        "type": "object",
        "properties": {
            "deletions": array(&deletion, "Scene entities to delete"),
            "entities": array(&scene_entity(), "Scene entities to add or replace")
        },
        "required": ["deletions", "entities"]
    })
}

// ---------------------------------------------------------------------------------------------
// sonarq's own schemas.

fn nullable_number(description: &str) -> Value {
    json!({ "type": ["number", "null"], "description": description })
}

fn count(description: &str) -> Value {
    json!({ "type": "integer", "minimum": 0, "description": description })
}

fn agent_step() -> Value {
    json!({
        "title": AGENT_STEP,
        "description": "One learning step of the sonarq agent (Kohonen winner, action, TD error, Q row)",
        "type": "object",
        "properties": {
            "timestamp": time("Simulated time of the step"),
            "step": count("Policy step index"),
            "cluster": count("Winning Kohonen cluster k"),
            "action": count("Action taken (0 forward, 1 left, 2 right with the default action set)"),
            "td_error": nullable_number("TD error of the update this step made; null when no update \
                                         was made (first step of a trial)"),
            "q_row": array(&json!({ "type": ["number", "null"] }),
                           "Q[k, ·] after the step, one value per action (null only for a non-finite value)"),
            "reward": nullable_number("Reward of the step (−1 on failure, 0 otherwise)")
        },
        "required": ["timestamp", "step", "cluster", "action", "td_error", "q_row", "reward"]
    })
}

fn window_metrics() -> Value {
    json!({
        "title": WINDOW_METRICS,
        "description": "Training metrics over one window of policy steps",
        "type": "object",
        "properties": {
            "timestamp": time("Simulated time of the window's last step"),
            "window": count("Window index, from 0"),
            "end_step": count("Last policy step the window covers"),
            "steps": count("Policy steps in the window"),
            "distance_m": nullable_number("Path length driven by policy actions, metres"),
            "failures": count("Failures (bumper + danger zone)"),
            "collisions": count("Bumper hits among the failures"),
            "danger_zone": count("Danger-zone failures among the failures"),
            "external_resets": count("Times the robot had to be placed at a random free pose"),
            "mean_distance_between_failures_m": nullable_number("distance_m / max(failures, 1)"),
            "coverage": nullable_number("Fraction of free 0.5 m cells the robot's centre visited")
        },
        "required": [
            "timestamp", "window", "end_step", "steps", "distance_m", "failures", "collisions",
            "danger_zone", "external_resets", "mean_distance_between_failures_m", "coverage"
        ]
    })
}

// ---------------------------------------------------------------------------------------------
// Message structs, serialised to the fields above.

/// `time` / `duration`: whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Time {
    pub sec: u64,
    pub nsec: u32,
}

impl Time {
    pub(crate) fn from_ns(ns: u64) -> Self {
        Self { sec: ns / 1_000_000_000, nsec: (ns % 1_000_000_000) as u32 }
    }

    pub(crate) const ZERO: Self = Self { sec: 0, nsec: 0 };
}

/// `foxglove.Vector3` / `foxglove.Point3`.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub(crate) const ZERO: Self = Self { x: 0.0, y: 0.0, z: 0.0 };

    pub(crate) fn planar(x: f64, y: f64) -> Self {
        Self { x, y, z: 0.0 }
    }
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub(crate) const IDENTITY: Self = Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };

    /// A rotation by `theta` radians about +z (counter-clockwise seen from above).
    pub(crate) fn yaw(theta: f64) -> Self {
        let half = 0.5 * theta;
        Self { x: 0.0, y: 0.0, z: half.sin(), w: half.cos() }
    }
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Pose {
    pub position: Vec3,
    pub orientation: Quaternion,
}

impl Pose {
    pub(crate) const IDENTITY: Self = Self { position: Vec3::ZERO, orientation: Quaternion::IDENTITY };
}

/// `foxglove.Color`.
#[derive(Debug, Clone, Copy, Serialize)]
pub(crate) struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Serialize)]
pub(crate) struct FrameTransform<'a> {
    pub timestamp: Time,
    pub parent_frame_id: &'a str,
    pub child_frame_id: &'a str,
    pub translation: Vec3,
    pub rotation: Quaternion,
}

/// `foxglove.LaserScan`.
#[derive(Debug, Serialize)]
pub(crate) struct LaserScan<'a> {
    pub timestamp: Time,
    pub frame_id: &'a str,
    pub pose: Pose,
    pub start_angle: f64,
    pub end_angle: f64,
    pub ranges: &'a [f64],
    pub intensities: &'a [f64],
}

/// `foxglove.LineType` values.
pub(crate) const LINE_STRIP: u32 = 0;
pub(crate) const LINE_LOOP: u32 = 1;
pub(crate) const LINE_LIST: u32 = 2;

/// `foxglove.LinePrimitive`.
#[derive(Debug, Serialize)]
pub(crate) struct LinePrimitive {
    #[serde(rename = "type")]
    pub kind: u32,
    pub pose: Pose,
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vec3>,
    pub color: Color,
    pub colors: Vec<Color>,
    pub indices: Vec<u32>,
}

/// Primitive lists this crate never fills; they serialise as `[]`.
#[derive(Debug, Serialize)]
pub(crate) struct Never {}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Serialize)]
pub(crate) struct KeyValuePair {
    pub key: String,
    pub value: String,
}

/// `foxglove.SceneEntity` (only line primitives are ever filled).
#[derive(Debug, Serialize)]
pub(crate) struct SceneEntity<'a> {
    pub timestamp: Time,
    pub frame_id: &'a str,
    pub id: &'a str,
    pub lifetime: Time,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: [Never; 0],
    pub cubes: [Never; 0],
    pub spheres: [Never; 0],
    pub cylinders: [Never; 0],
    pub lines: Vec<LinePrimitive>,
    pub triangles: [Never; 0],
    pub texts: [Never; 0],
    pub models: [Never; 0],
}

impl<'a> SceneEntity<'a> {
    /// An entity that lives until replaced (`lifetime` zero) holding `lines`.
    pub(crate) fn lines(
        timestamp: Time,
        frame_id: &'a str,
        id: &'a str,
        frame_locked: bool,
        lines: Vec<LinePrimitive>,
    ) -> Self {
        Self {
            timestamp,
            frame_id,
            id,
            lifetime: Time::ZERO,
            frame_locked,
            metadata: Vec::new(),
            arrows: [],
            cubes: [],
            spheres: [],
            cylinders: [],
            lines,
            triangles: [],
            texts: [],
            models: [],
        }
    }
}

/// `foxglove.SceneEntityDeletion` (never sent; the type fixes the serialised shape of `deletions`).
#[derive(Debug, Serialize)]
pub(crate) struct SceneEntityDeletion {
    pub timestamp: Time,
    #[serde(rename = "type")]
    pub kind: u32,
    pub id: String,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Serialize)]
pub(crate) struct SceneUpdate<'a> {
    pub deletions: Vec<SceneEntityDeletion>,
    pub entities: Vec<SceneEntity<'a>>,
}

/// `foxglove.Log`.
#[derive(Debug, Serialize)]
pub(crate) struct Log<'a> {
    pub timestamp: Time,
    pub level: u32,
    pub message: &'a str,
    pub name: &'a str,
    pub file: &'a str,
    pub line: u32,
}

/// `foxglove.LogLevel` values used by `/events`.
pub(crate) const LOG_INFO: u32 = 2;
pub(crate) const LOG_WARNING: u32 = 3;
pub(crate) const LOG_ERROR: u32 = 4;

/// `sonarq.AgentStep`.
#[derive(Debug, Serialize)]
pub(crate) struct AgentStep<'a> {
    pub timestamp: Time,
    pub step: u64,
    pub cluster: usize,
    pub action: usize,
    pub td_error: Option<f64>,
    pub q_row: &'a [f64],
    pub reward: f64,
}

/// `sonarq.WindowMetrics`: the public [`crate::WindowMetrics`] with its timestamp.
#[derive(Debug, Serialize)]
pub(crate) struct TimedMetrics<'a> {
    pub timestamp: Time,
    #[serde(flatten)]
    pub metrics: &'a crate::WindowMetrics,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn required(schema: &Value) -> Vec<&str> {
        schema["required"]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default()
    }

    #[test]
    fn every_schema_name_has_a_schema_titled_with_it() {
        for name in [FRAME_TRANSFORM, LASER_SCAN, SCENE_UPDATE, LOG, AGENT_STEP, WINDOW_METRICS] {
            let schema = schema_json(name).expect("known schema");
            assert_eq!(schema["title"], name, "schema title of {name}");
            assert_eq!(schema["type"], "object", "{name} is an object");
        }
        assert!(schema_json("foxglove.Nope").is_none(), "unknown names give None");
    }

    #[test]
    fn serialised_messages_carry_exactly_the_required_fields() {
        let scan = LaserScan {
            timestamp: Time::from_ns(1_500_000_000),
            frame_id: "sonar_0",
            pose: Pose::IDENTITY,
            start_angle: -0.1,
            end_angle: 0.1,
            ranges: &[1.0, 2.0],
            intensities: &[],
        };
        let value = serde_json::to_value(&scan).expect("serialise");
        let mut keys: Vec<&str> = value.as_object().expect("object").keys().map(String::as_str).collect();
        keys.sort_unstable();
        let schema = laser_scan();
        let mut want = required(&schema);
        want.sort_unstable();
        assert_eq!(keys, want, "LaserScan fields");
        assert_eq!(value["timestamp"]["sec"], 1);
        assert_eq!(value["timestamp"]["nsec"], 500_000_000);

        let entity = SceneEntity::lines(Time::ZERO, "world", "walls", false, Vec::new());
        let value = serde_json::to_value(&entity).expect("serialise");
        let mut keys: Vec<&str> = value.as_object().expect("object").keys().map(String::as_str).collect();
        keys.sort_unstable();
        let schema = scene_entity();
        let mut want = required(&schema);
        want.sort_unstable();
        assert_eq!(keys, want, "SceneEntity fields");
        assert_eq!(value["cubes"], json!([]), "unused primitive lists are empty arrays");
    }

    #[test]
    fn yaw_quaternion_is_a_unit_rotation_about_z() {
        let q = Quaternion::yaw(std::f64::consts::FRAC_PI_2);
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "z = sin(θ/2)");
        assert!((q.w - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "w = cos(θ/2)");
        assert_eq!((q.x, q.y), (0.0, 0.0), "no roll or pitch");
    }
}
