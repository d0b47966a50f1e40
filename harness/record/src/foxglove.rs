//! The Foxglove well-known schemas the log uses (`foxglove.FrameTransform`,
//! `foxglove.SceneUpdate` and the primitives inside, `foxglove.Log`), as serde types whose
//! JSON encoding is the one Foxglove reads. Only the fields the harness sets
//! are modelled; field names and meanings are Foxglove's.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `time`: seconds and nanoseconds (the log's synthetic time, never the wall clock).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Time {
    /// Seconds.
    pub sec: u32,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds.
    #[must_use]
    pub fn from_ns(ns: u64) -> Self {
        Time { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }
}

/// `foxglove.Vector3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Vector3 { x: v[0], y: v[1], z: v[2] }
    }
}

/// `foxglove.Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// `foxglove.Pose`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Pose {
    /// Position.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl From<&crate::TransformRecord> for Pose {
    fn from(t: &crate::TransformRecord) -> Self {
        let [x, y, z, w] = t.rotation_xyzw;
        Pose { position: t.translation_m.into(), orientation: Quaternion { x, y, z, w } }
    }
}

/// `foxglove.Color`, components in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha.
    pub a: f64,
}

/// `foxglove.FrameTransform`: the child frame's pose in the parent frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "foxglove.FrameTransform")]
pub struct FrameTransform {
    /// Timestamp.
    pub timestamp: Time,
    /// Parent frame.
    pub parent_frame_id: String,
    /// Child frame.
    pub child_frame_id: String,
    /// Child origin in the parent.
    pub translation: Vector3,
    /// Child orientation in the parent.
    pub rotation: Quaternion,
}

/// `foxglove.ArrowPrimitive`: along `+x` of its pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ArrowPrimitive {
    /// Tail position and orientation (the arrow points along its `+x`).
    pub pose: Pose,
    /// Shaft length, m.
    pub shaft_length: f64,
    /// Shaft diameter, m.
    pub shaft_diameter: f64,
    /// Head length, m.
    pub head_length: f64,
    /// Head diameter, m.
    pub head_diameter: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CubePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CubePrimitive {
    /// Centre pose.
    pub pose: Pose,
    /// Full edge lengths, m.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.SpherePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SpherePrimitive {
    /// Centre pose.
    pub pose: Pose,
    /// Diameters along x, y, z, m.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: along `z` of its pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CylinderPrimitive {
    /// Centre pose.
    pub pose: Pose,
    /// Bounding box: diameters in x, y and the length in z, m.
    pub size: Vector3,
    /// Bottom radius scale.
    pub bottom_scale: f64,
    /// Top radius scale.
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.Point3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Point3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Point3 {
    fn from(v: [f64; 3]) -> Self {
        Point3 { x: v[0], y: v[1], z: v[2] }
    }
}

/// `foxglove.LinePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LinePrimitive {
    /// 0 line strip, 1 line loop, 2 line list.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Pose of the points' frame.
    pub pose: Pose,
    /// Thickness, m (or pixels when scale invariant).
    pub thickness: f64,
    /// Thickness in pixels.
    pub scale_invariant: bool,
    /// Points.
    pub points: Vec<Point3>,
    /// Colour.
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: in order).
    pub indices: Vec<u32>,
}

/// `foxglove.TriangleListPrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TriangleListPrimitive {
    /// Pose of the points' frame.
    pub pose: Pose,
    /// Vertices.
    pub points: Vec<Point3>,
    /// Colour.
    pub color: Color,
    /// Per-vertex colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

/// `foxglove.TextPrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TextPrimitive {
    /// Pose.
    pub pose: Pose,
    /// Face the camera.
    pub billboard: bool,
    /// Font size.
    pub font_size: f64,
    /// Font size in pixels.
    pub scale_invariant: bool,
    /// Colour.
    pub color: Color,
    /// Text.
    pub text: String,
}

/// `foxglove.Duration`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Duration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nsec: u32,
}

/// `foxglove.KeyValuePair`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.ModelPrimitive`: a 3D model file from a URL or embedded data
/// (the harness writes none; the type is here so that `SceneEntity`'s
/// schema is Foxglove's, all seven fields required).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ModelPrimitive {
    /// Origin of the model in the entity's frame.
    pub pose: Pose,
    /// Scale factor along each axis.
    pub scale: Vector3,
    /// Colour of the whole model when `override_color` is set.
    pub color: Color,
    /// Use `color` instead of the model's own materials.
    pub override_color: bool,
    /// URL of the model file (one of `url` and `data` is non-empty).
    pub url: String,
    /// Media type of `data` (for example `model/gltf-binary`); required when `data` is set.
    pub media_type: String,
    /// The embedded model file, base64-encoded (JSON encoding of Foxglove's `bytes`).
    #[schemars(extend("contentEncoding" = "base64"))]
    pub data: String,
}

/// `foxglove.SceneEntity`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SceneEntity {
    /// Timestamp.
    pub timestamp: Time,
    /// The frame the primitives' poses are in.
    pub frame_id: String,
    /// Identifier: a later entity with the same id replaces this one.
    pub id: String,
    /// How long it is shown (the harness: one pose, 1 s).
    pub lifetime: Duration,
    /// Moves with its frame.
    pub frame_locked: bool,
    /// Key/value metadata.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Cubes.
    pub cubes: Vec<CubePrimitive>,
    /// Spheres.
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangle lists.
    pub triangles: Vec<TriangleListPrimitive>,
    /// Texts.
    pub texts: Vec<TextPrimitive>,
    /// Models.
    pub models: Vec<ModelPrimitive>,
}

impl SceneEntity {
    /// An empty entity.
    #[must_use]
    pub fn new(timestamp: Time, frame_id: &str, id: String, lifetime: Duration) -> Self {
        SceneEntity {
            timestamp,
            frame_id: frame_id.to_string(),
            id,
            lifetime,
            frame_locked: true,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `foxglove.SceneEntityDeletion`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SceneEntityDeletion {
    /// Timestamp.
    pub timestamp: Time,
    /// 0 matching id, 1 all.
    #[serde(rename = "type")]
    pub kind: u8,
    /// The id (matching id).
    pub id: String,
}

/// `foxglove.SceneUpdate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "foxglove.SceneUpdate")]
pub struct SceneUpdate {
    /// Deletions, applied first.
    pub deletions: Vec<SceneEntityDeletion>,
    /// Entities to add or replace.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.LogLevel`: `INFO`.
pub const LOG_INFO: u8 = 2;
/// `foxglove.LogLevel`: `WARNING`.
pub const LOG_WARNING: u8 = 3;
/// `foxglove.LogLevel`: `ERROR`.
pub const LOG_ERROR: u8 = 4;

/// `foxglove.Log`: a line of Foxglove's Log panel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(title = "foxglove.Log")]
pub struct Log {
    /// Timestamp.
    pub timestamp: Time,
    /// `foxglove.LogLevel`: 0 unknown, 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
    pub level: u8,
    /// The text.
    pub message: String,
    /// Who logs it (the case id).
    pub name: String,
    /// Source file (the scenario file).
    pub file: String,
    /// Line in the file (0: none).
    pub line: u32,
}

impl Log {
    /// The level of a verdict-log line.
    #[must_use]
    pub fn level_of(level: crate::drawing::LogLevel) -> u8 {
        match level {
            crate::drawing::LogLevel::Info => LOG_INFO,
            crate::drawing::LogLevel::Warn => LOG_WARNING,
            crate::drawing::LogLevel::Error => LOG_ERROR,
        }
    }
}
