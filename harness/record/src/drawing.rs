//! The geometry both viewers draw for a pose (the Rerun recording and the
//! Foxglove scene messages): the object's bounds and the case's scale, the
//! force arrows (outside the object, ending at their contact, labelled in N),
//! and the task screw where it acts. Everything is in `{b}`, as the pose's
//! problem is.
//!
//! Scale: the longest force arrow of a case (any pose, fingers and supports)
//! is [`FORCE_ARROW_FRACTION`] of the object's size (the largest edge of its
//! bounding box), so arrows compare between poses of a case and never dwarf
//! the object. A pure-moment task (`h = inf`) is drawn as a curled arrow about
//! its axis through `q` (the turning sense, right-handed about `l`) with a
//! short arrow along `l` at `q`, and no line: a moment has no line of action.
//! A force or a screw of finite pitch is drawn as its line of action through
//! `q` with an arrow along `l` at `q` (and the curl too when `h != 0`).

use crate::model::{Geometry, PoseRecord, SceneRecord, ShapeRecord, SimCheckRecord, TransformRecord, VerdictRecord};

/// The longest force arrow of a case is this fraction of the object's size.
pub const FORCE_ARROW_FRACTION: f64 = 0.5;
/// Length of the contact-frame axes, as a fraction of the object's size.
pub const FRAME_AXIS_FRACTION: f64 = 0.2;
/// Size used when the object has no extent (no shapes), m.
pub const FALLBACK_SIZE_M: f64 = 0.1;
/// A ground plane is drawn as a square reaching this many object sizes beyond the object.
pub const PLANE_MARGIN_SIZES: f64 = 0.5;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = norm(a);
    (n > 1e-12).then(|| scale(a, 1.0 / n))
}

impl Bounds {
    /// The bounds of some points (`None` when there are none).
    #[must_use]
    pub fn of_points(points: impl IntoIterator<Item = [f64; 3]>) -> Option<Bounds> {
        points.into_iter().fold(None, |b: Option<Bounds>, p| {
            Some(match b {
                None => Bounds { min: p, max: p },
                Some(b) => {
                    Bounds { min: [0, 1, 2].map(|i| b.min[i].min(p[i])), max: [0, 1, 2].map(|i| b.max[i].max(p[i])) }
                }
            })
        })
    }

    /// The centre.
    #[must_use]
    pub fn center(&self) -> [f64; 3] {
        scale(add(self.min, self.max), 0.5)
    }

    /// The largest edge, m.
    #[must_use]
    pub fn size(&self) -> f64 {
        (0..3).map(|i| self.max[i] - self.min[i]).fold(0.0, f64::max)
    }

    /// The eight corners.
    #[must_use]
    pub fn corners(&self) -> [[f64; 3]; 8] {
        let (a, b) = (self.min, self.max);
        std::array::from_fn(|k| {
            [
                if k & 1 == 0 { a[0] } else { b[0] },
                if k & 2 == 0 { a[1] } else { b[1] },
                if k & 4 == 0 { a[2] } else { b[2] },
            ]
        })
    }

    /// The bounds of the box's corners mapped by `t`.
    #[must_use]
    pub fn transformed(&self, t: &TransformRecord) -> Bounds {
        Bounds::of_points(self.corners().map(|c| t.transform_point(c))).unwrap_or(*self)
    }

    /// The smallest box holding both.
    #[must_use]
    pub fn union(&self, other: &Bounds) -> Bounds {
        Bounds {
            min: [0, 1, 2].map(|i| self.min[i].min(other.min[i])),
            max: [0, 1, 2].map(|i| self.max[i].max(other.max[i])),
        }
    }
}

/// Points bounding a shape in its owner's frame (a plane has none: it is infinite).
fn shape_points(s: &ShapeRecord) -> Vec<[f64; 3]> {
    let local: Vec<[f64; 3]> = match &s.geometry {
        Geometry::Box { size_m } => {
            let h = scale(*size_m, 0.5);
            Bounds { min: scale(h, -1.0), max: h }.corners().to_vec()
        }
        Geometry::Sphere { radius_m } => {
            let r = *radius_m;
            Bounds { min: [-r; 3], max: [r; 3] }.corners().to_vec()
        }
        Geometry::Cylinder { radius_m, length_m } => {
            let (r, h) = (*radius_m, length_m / 2.0);
            Bounds { min: [-r, -r, -h], max: [r, r, h] }.corners().to_vec()
        }
        Geometry::Capsule { radius_m, length_m } => {
            let (r, h) = (*radius_m, length_m / 2.0 + radius_m);
            Bounds { min: [-r, -r, -h], max: [r, r, h] }.corners().to_vec()
        }
        Geometry::Mesh { vertices_m, .. } => vertices_m.clone(),
        Geometry::Plane => Vec::new(),
    };
    local.into_iter().map(|p| s.owner_from_shape.transform_point(p)).collect()
}

/// The bounds of shapes in their owner's frame (`None` when they have no extent).
#[must_use]
pub fn shapes_bounds(shapes: &[ShapeRecord]) -> Option<Bounds> {
    Bounds::of_points(shapes.iter().flat_map(shape_points))
}

/// How one case is drawn: the object's bounds in `{b}`, its size and the force scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseScale {
    /// The object's bounds in `{b}`.
    pub object: Bounds,
    /// The object's size (largest edge of its bounds), m.
    pub size_m: f64,
    /// Length of a force arrow per newton, m/N.
    pub force_m_per_n: f64,
    /// The largest contact force of the case, N.
    pub max_force_n: f64,
}

fn force_of(w: &[f64; 6]) -> [f64; 3] {
    [w[0], w[1], w[2]]
}

impl CaseScale {
    /// The scale of a case: the longest force arrow over all its poses is
    /// [`FORCE_ARROW_FRACTION`] of the object's size.
    #[must_use]
    pub fn of(scene: &SceneRecord, poses: &[PoseRecord]) -> CaseScale {
        let object = shapes_bounds(&scene.object.shapes)
            .unwrap_or(Bounds { min: [-FALLBACK_SIZE_M / 2.0; 3], max: [FALLBACK_SIZE_M / 2.0; 3] });
        let size_m = if object.size() > 1e-9 { object.size() } else { FALLBACK_SIZE_M };
        let max_force_n = poses
            .iter()
            .flat_map(|p| p.solution.fingers.iter().chain(&p.solution.environment))
            .map(|w| norm(force_of(&w.wrench_body)))
            .fold(0.0, f64::max);
        let longest = FORCE_ARROW_FRACTION * size_m;
        let force_m_per_n = if max_force_n > 1e-9 { longest / max_force_n } else { longest };
        CaseScale { object, size_m, force_m_per_n, max_force_n }
    }

    /// Length of the contact-frame axes, m.
    #[must_use]
    pub fn frame_axis_m(&self) -> f64 {
        FRAME_AXIS_FRACTION * self.size_m
    }
}

/// A timed pose's inertial force (SPEC section 12): `f_in`, the net force
/// the object needs to follow the profile, drawn from its centre of mass in
/// `{b}` at the case's force scale, labelled with `|f_in|` and `|tau_in|`.
#[derive(Clone, Debug, PartialEq)]
pub struct InertialArrow {
    /// The arrow's tail: the centre of mass in `{b}`, m.
    pub origin_m: [f64; 3],
    /// The arrow, m.
    pub vector_m: [f64; 3],
    /// `inertial 1.23 N, 0.456 N·m`.
    pub label: String,
}

/// The inertial arrow of a timed pose (`None` when quasi-static).
#[must_use]
pub fn inertial_arrow(pose: &PoseRecord, com_m: [f64; 3], scale: &CaseScale) -> Option<InertialArrow> {
    let w = pose.problem.timing.as_ref()?.inertial_wrench;
    let f = [w[0], w[1], w[2]];
    Some(InertialArrow {
        origin_m: com_m,
        vector_m: self::scale(f, scale.force_m_per_n),
        label: format!("inertial {} N, {} N·m", fmt3(norm(f)), fmt3(norm([w[3], w[4], w[5]]))),
    })
}

/// A number with three significant digits (no exponent for the harness's ranges).
#[must_use]
pub fn fmt3(x: f64) -> String {
    let a = x.abs();
    let s = if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    };
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// One contact's optimal force, drawn outside the object: the arrow ends at the contact.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceArrow {
    /// The contact's name.
    pub name: String,
    /// A finger (else a support).
    pub finger: bool,
    /// The contact point in `{b}`, m: where the arrow ends.
    pub contact_m: [f64; 3],
    /// The arrow's tail in `{b}`, m (`contact - vector`).
    pub tail_m: [f64; 3],
    /// The arrow in `{b}`, m (the force times [`CaseScale::force_m_per_n`]).
    pub vector_m: [f64; 3],
    /// The force's magnitude, N.
    pub force_n: f64,
    /// The magnitude of the moment at the contact (`m_t, m_o, m_n`), N·m.
    pub moment_nm: f64,
    /// `c1 20.0 N` (a support's also `, 0.120 N·m` where it carries a moment: a joint's spring;
    /// an environment contact that does not stick also its mode: `e1 2.42 N, sliding`).
    pub label: String,
    /// Where the label goes, m ([`place_labels`]: beyond the tail, clear of the other labels).
    pub label_at_m: [f64; 3],
    /// An environment contact's mode (`sticking`, `sliding`, ...), when the solve reports one.
    pub mode: Option<String>,
}

/// The moment below which a label leaves it out, N·m (it would print as 0.000).
pub const MOMENT_LABEL_MIN_NM: f64 = 5e-4;

/// The optimal forces of a pose, fingers first, then the supports.
#[must_use]
pub fn force_arrows(pose: &PoseRecord, scale: &CaseScale) -> Vec<ForceArrow> {
    force_arrows_seen_from(pose, scale, None)
}

/// [`force_arrows`], with the labels kept apart as `view` (world) sees them (`None`: apart in
/// space): the view is turned into `{b}`.
#[must_use]
pub fn force_arrows_seen_from(pose: &PoseRecord, scale: &CaseScale, view: Option<&LabelView>) -> Vec<ForceArrow> {
    let body_from_world = TransformRecord::from(&pose.world_from_body.to_isometry().inverse());
    let view_body = view.map(|v| v.turned(&body_from_world));
    let mut out = Vec::new();
    for (finger, contacts, wrenches) in [
        (true, &pose.problem.fingers, &pose.solution.fingers),
        (false, &pose.problem.environment, &pose.solution.environment),
    ] {
        for w in wrenches {
            let Some(c) = contacts.iter().find(|c| c.name == w.name) else { continue };
            let f = force_of(&w.wrench_body);
            let vector_m = self::scale(f, scale.force_m_per_n);
            let contact_m = c.body_from_contact.translation_m;
            let force_n = norm(f);
            let moment_nm = norm([w.wrench_contact[3], w.wrench_contact[4], w.wrench_contact[5]]);
            let mut label = format!("{} {} N", w.name, fmt3(force_n));
            if !finger && moment_nm >= MOMENT_LABEL_MIN_NM {
                label.push_str(&format!(", {} N·m", fmt3(moment_nm)));
            }
            let mode = if finger { None } else { mode_of(pose, &w.name).map(str::to_string) };
            match mode.as_deref() {
                // it carries nothing: the mode says it
                Some("separating") => label = format!("{} separating", w.name),
                Some(m) if m != "sticking" => label.push_str(&format!(", {m}")),
                _ => {}
            }
            let tail_m = sub(contact_m, vector_m);
            out.push(ForceArrow {
                name: w.name.clone(),
                finger,
                contact_m,
                tail_m,
                vector_m,
                force_n,
                moment_nm,
                label,
                label_at_m: tail_m,
                mode,
            });
        }
    }
    let centre = scale.object.center();
    // clear of the task's label too (at its curl's head or its arrow), and of the labelled
    // joints of the arms holding the fingers (a finger's force runs along its last link)
    let occupied: Vec<([f64; 3], usize)> =
        std::iter::once((task_drawing(pose, "", scale).label_at_m, TASK_LABEL_CHARS))
            .chain(chain_drawings_seen_from(pose, scale, view).into_iter().flat_map(|c| {
                c.joints.into_iter().map(|j| (body_from_world.transform_point(j.label_at_m), j.label.chars().count()))
            }))
            .collect();
    let items: Vec<LabelItem> = out
        .iter()
        .map(|a| LabelItem {
            tail_m: a.tail_m,
            vector_m: a.vector_m,
            fallback: sub(a.contact_m, centre),
            chars: a.label.chars().count(),
        })
        .collect();
    let placed = place_labels(&items, scale.size_m, view_body.as_ref(), &occupied);
    for (a, at) in out.iter_mut().zip(placed) {
        a.label_at_m = at;
    }
    out
}

/// The mode the solve reports for an environment contact.
fn mode_of<'a>(pose: &'a PoseRecord, name: &str) -> Option<&'a str> {
    pose.solution.modes.iter().find(|m| m.name == name).map(|m| m.mode.as_str())
}

/// Without a view, labels closer than this many object sizes are moved apart ([`place_labels`]).
pub const LABEL_GAP_FRACTION: f64 = 0.16;
/// Characters a task's label is taken to have when other labels keep clear of it.
pub const TASK_LABEL_CHARS: usize = 24;

/// How a camera sees labels, in the labels' frame: the line of sight and the screen's up, and
/// the size of a label's character and line at the distance of what it looks at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelView {
    /// From the scene towards the eye, unit.
    pub toward_eye: [f64; 3],
    /// The screen's up, unit, perpendicular to `toward_eye`.
    pub up: [f64; 3],
    /// The width of one character of a label, m.
    pub char_m: f64,
    /// The height of a label's line (its box included), m.
    pub line_m: f64,
    /// The camera's eye and the distance at which `char_m` and `line_m` hold (its target's),
    /// for a perspective projection; `None`: orthographic.
    pub eye: Option<([f64; 3], f64)>,
}

impl LabelView {
    /// A view looking along `-toward_eye` with `up_hint` up (made perpendicular); `None` when the
    /// two are parallel or zero.
    #[must_use]
    pub fn new(toward_eye: [f64; 3], up_hint: [f64; 3], char_m: f64, line_m: f64) -> Option<LabelView> {
        let t = unit(toward_eye)?;
        let up = unit(sub(up_hint, scale(t, dot(up_hint, t))))?;
        Some(LabelView { toward_eye: t, up, char_m, line_m, eye: None })
    }

    /// The same view seen in perspective from `eye_m`, sizes holding at `distance_m`.
    #[must_use]
    pub fn with_eye(self, eye_m: [f64; 3], distance_m: f64) -> LabelView {
        LabelView { eye: Some((eye_m, distance_m)), ..self }
    }

    /// The same view in another frame: `b_from_a` maps the view's frame `a` to `b`.
    #[must_use]
    pub fn turned(&self, b_from_a: &TransformRecord) -> LabelView {
        LabelView {
            toward_eye: b_from_a.transform_vector(self.toward_eye),
            up: b_from_a.transform_vector(self.up),
            eye: self.eye.map(|(e, d)| (b_from_a.transform_point(e), d)),
            ..*self
        }
    }

    /// A point's screen coordinates (right, up), m.
    fn screen(&self, p: [f64; 3]) -> (f64, f64) {
        let right = cross(self.up, self.toward_eye);
        match self.eye {
            // projected onto the plane at the target's distance: nearer labels spread, farther gather
            Some((eye, distance)) => {
                let v = sub(p, eye);
                let depth = (-dot(v, self.toward_eye)).max(1e-3 * distance);
                let k = distance / depth;
                (k * dot(v, right), k * dot(v, self.up))
            }
            None => (dot(p, right), dot(p, self.up)),
        }
    }
}

/// One label to place: its arrow (tail and vector, m), a direction to move along when the
/// arrow has no length, and its length in characters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelItem {
    /// The arrow's tail, m.
    pub tail_m: [f64; 3],
    /// The arrow, m.
    pub vector_m: [f64; 3],
    /// Where to move a zero arrow's label (the contact seen from the object's centre).
    pub fallback: [f64; 3],
    /// The label's length in characters.
    pub chars: usize,
}

/// Where the labels of arrows go, in the arrows' frame: a little beyond each tail, away from
/// the arrow's head, then moved until clear of every label placed before it and of the labels
/// already at `occupied` (point, characters). Seen through `view`, two labels are clear when
/// their boxes (characters times `char_m` wide, `line_m` high, centred on the point) do not
/// overlap on the screen, and a label moves up or down the screen a line at a time, then on
/// along its arrow; without a view, when [`LABEL_GAP_FRACTION`] of the object's size `size_m`
/// apart, moving along the arrow and to either side. Arrows drawn from opposite sides of a thin
/// object end at nearby contacts, so labels at their heads (or midpoints) collide; their tails
/// are apart.
#[must_use]
pub fn place_labels(
    items: &[LabelItem],
    size_m: f64,
    view: Option<&LabelView>,
    occupied: &[([f64; 3], usize)],
) -> Vec<[f64; 3]> {
    let gap = LABEL_GAP_FRACTION * size_m;
    let mut placed: Vec<([f64; 3], usize)> = occupied.to_vec();
    for item in items {
        let back = unit(scale(item.vector_m, -1.0)).or_else(|| unit(item.fallback)).unwrap_or([0.0, 0.0, 1.0]);
        let start = add(item.tail_m, scale(back, 0.05 * size_m));
        let clear = |p: [f64; 3]| match view {
            Some(v) => placed.iter().all(|(q, n)| {
                let ((x0, y0), (x1, y1)) = (v.screen(p), v.screen(*q));
                let half_width = 0.5 * v.char_m * (item.chars + n + 2) as f64;
                (x0 - x1).abs() >= half_width || (y0 - y1).abs() >= 1.1 * v.line_m
            }),
            None => placed.iter().all(|(q, _)| norm(sub(p, *q)) >= gap),
        };
        let candidates: Vec<[f64; 3]> = match view {
            Some(v) => (0..24usize)
                .map(|k| {
                    // up and down the screen a line at a time, then further along the arrow
                    let m = k % 8;
                    let lines = m.div_ceil(2) as f64;
                    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
                    let along = scale(back, 0.5 * gap * (k / 8) as f64);
                    add(start, add(along, scale(v.up, sign * 1.1 * v.line_m * lines)))
                })
                .collect(),
            None => {
                let side = perpendicular(back, [0.0, 0.0, 1.0]);
                (0..12)
                    .map(|k| {
                        let along = scale(back, 0.5 * gap * (k / 3) as f64);
                        let across = match k % 3 {
                            0 => [0.0; 3],
                            1 => scale(side, gap),
                            _ => scale(side, -gap),
                        };
                        add(start, add(along, across))
                    })
                    .collect()
            }
        };
        let at = candidates.into_iter().find(|p| clear(*p)).unwrap_or(start);
        placed.push((at, item.chars));
    }
    placed.split_off(occupied.len()).into_iter().map(|(p, _)| p).collect()
}

/// The colour of an environment contact's mode, RGBA: sticking the supports' blue, sliding
/// orange, separating grey, blocked dark red.
#[must_use]
pub fn mode_rgba(mode: Option<&str>) -> [u8; 4] {
    match mode {
        Some("sliding") => [240, 140, 20, 255],
        Some("separating") => [150, 150, 150, 255],
        Some("blocked") => [150, 20, 60, 255],
        _ => [25, 102, 230, 255],
    }
}

/// An environment contact that does not stick, marked at its contact.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeMark {
    /// The contact's name.
    pub name: String,
    /// Its mode: `sliding`, `separating` or `blocked`.
    pub mode: String,
    /// The contact point in `{b}`, m.
    pub contact_m: [f64; 3],
    /// `e2 separating`: only where no force arrow names the contact (a separating contact
    /// carries nothing; a blocked pose has no forces), else empty.
    pub label: String,
}

/// The environment contacts of a pose whose mode is not `sticking`.
#[must_use]
pub fn mode_marks(pose: &PoseRecord) -> Vec<ModeMark> {
    pose.solution
        .modes
        .iter()
        .filter(|m| m.mode != "sticking")
        .filter_map(|m| {
            let c = pose.problem.environment.iter().find(|c| c.name == m.name)?;
            let has_arrow = pose.solution.environment.iter().any(|w| w.name == m.name);
            Some(ModeMark {
                name: m.name.clone(),
                mode: m.mode.clone(),
                contact_m: c.body_from_contact.translation_m,
                label: if has_arrow { String::new() } else { format!("{} {}", m.name, m.mode) },
            })
        })
        .collect()
}

/// One joint of a drawn chain.
#[derive(Clone, Debug, PartialEq)]
pub struct JointMark {
    /// Its point, world, m.
    pub at_m: [f64; 3],
    /// Where its label goes, world, m: [`JOINT_LABEL_FRACTION`] of the object's size (or of the
    /// joints' extent, if larger) from the joint, away from the middle of the pose's joints (two
    /// fingers' joints part sideways).
    pub label_at_m: [f64; 3],
    /// `shoulder -6.00 N·m (min)`: the name, at the optimum its torque (N for a prismatic
    /// joint) and the limit it reaches.
    pub label: String,
    /// The torque limit it reaches (`min` or `max`).
    pub binding: Option<String>,
}

/// A finger's chain at a pose, world: links as a polyline from the first joint through every
/// joint to the fingertip, the joints as points.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainDrawing {
    /// The finger.
    pub finger: String,
    /// The polyline: every joint's point, then the fingertip, m.
    pub links_m: Vec<[f64; 3]>,
    /// The joints.
    pub joints: Vec<JointMark>,
    /// The fingertip, m.
    pub fingertip_m: [f64; 3],
    /// `c1` (and `out of reach by 7.50 mm` when the pose is unreachable).
    pub fingertip_label: String,
    /// The pose is out of the chain's reach.
    pub unreachable: bool,
}

/// A joint's label sits this many object sizes from the joint.
pub const JOINT_LABEL_FRACTION: f64 = 0.2;

/// The chains of a pose as drawn ([`crate::ChainRecord`]).
#[must_use]
pub fn chain_drawings(pose: &PoseRecord, scale: &CaseScale) -> Vec<ChainDrawing> {
    chain_drawings_seen_from(pose, scale, None)
}

/// [`chain_drawings`], with the joints' labels then moved apart as `view` (world) sees them,
/// and clear of the task's label ([`place_labels`]).
#[must_use]
pub fn chain_drawings_seen_from(pose: &PoseRecord, scale: &CaseScale, view: Option<&LabelView>) -> Vec<ChainDrawing> {
    let mut out = chain_drawings_at(pose, scale);
    let Some(view) = view else { return out };
    let task = pose.world_from_body.transform_point(task_drawing(pose, "", scale).label_at_m);
    let items: Vec<LabelItem> = out
        .iter()
        .flat_map(|c| &c.joints)
        .map(|j| LabelItem {
            tail_m: j.label_at_m,
            // moved on away from its joint
            vector_m: sub(j.at_m, j.label_at_m),
            fallback: [0.0, 0.0, 1.0],
            chars: j.label.chars().count(),
        })
        .collect();
    let placed = place_labels(&items, scale.size_m, Some(view), &[(task, TASK_LABEL_CHARS)]);
    for (j, at) in out.iter_mut().flat_map(|c| c.joints.iter_mut()).zip(placed) {
        j.label_at_m = at;
    }
    out
}

fn chain_drawings_at(pose: &PoseRecord, scale: &CaseScale) -> Vec<ChainDrawing> {
    // away from the middle of every joint of the pose (two fingers' joints part sideways)
    let joints: Vec<[f64; 3]> = pose.chains.iter().flat_map(|c| c.joint_points_world_m.iter().copied()).collect();
    let centre = if joints.is_empty() {
        pose.world_from_body.transform_point(scale.object.center())
    } else {
        self::scale(joints.iter().fold([0.0; 3], |a, p| add(a, *p)), 1.0 / joints.len() as f64)
    };
    // the offset grows with the arms: a hand's joints around a small object part visibly
    let reach = Bounds::of_points(joints.iter().copied()).map_or(0.0, |b| b.size());
    let offset = JOINT_LABEL_FRACTION * scale.size_m.max(reach);
    let away = |p: [f64; 3]| add(p, self::scale(unit(sub(p, centre)).unwrap_or([0.0, 0.0, 1.0]), offset));
    pose.chains
        .iter()
        .map(|c| {
            let torques = pose.solution.joint_torques.iter().find(|t| t.finger == c.finger);
            let joints = c
                .joint_points_world_m
                .iter()
                .enumerate()
                .map(|(j, at)| {
                    let name = c.joints.get(j).cloned().unwrap_or_else(|| format!("joint {j}"));
                    let unit = if c.prismatic.get(j).copied().unwrap_or(false) { "N" } else { "N·m" };
                    let binding = c.binding.get(j).cloned().flatten();
                    let label = match torques.and_then(|t| t.torque_nm.get(j)) {
                        Some(tau) => match &binding {
                            Some(b) => format!("{name} {} {unit} ({b})", fmt3(*tau)),
                            None => format!("{name} {} {unit}", fmt3(*tau)),
                        },
                        None => name,
                    };
                    JointMark { at_m: *at, label_at_m: away(*at), label, binding }
                })
                .collect();
            let mut links_m = c.joint_points_world_m.clone();
            links_m.push(c.fingertip_world_m);
            let fingertip_label = match c.unreachable_residual_m {
                Some(r) => format!("{} out of reach by {} mm", c.finger, fmt3(1e3 * r)),
                None => c.finger.clone(),
            };
            ChainDrawing {
                finger: c.finger.clone(),
                links_m,
                joints,
                fingertip_m: c.fingertip_world_m,
                fingertip_label,
                unreachable: c.unreachable_residual_m.is_some(),
            }
        })
        .collect()
}

/// An arrow: its tail and its vector, m.
pub type Arrow = ([f64; 3], [f64; 3]);

/// How the task screw of a pose is drawn, in `{b}`.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskDrawing {
    /// `q`, the screw's point, m.
    pub point_m: [f64; 3],
    /// The arrow along `l` at `q`: its vector, m (its tail is `q`).
    pub arrow_m: [f64; 3],
    /// The line of action through `q` (a force or a screw of finite pitch); `None` for a pure moment.
    pub line_m: Option<[[f64; 3]; 2]>,
    /// The curl about the axis through `q` (a pure moment, or a screw of nonzero pitch): an arc,
    /// right-handed about `l`; empty for a pure force.
    pub curl_m: Vec<[f64; 3]>,
    /// The curl's arrowhead: tail and vector, m.
    pub curl_head_m: Option<Arrow>,
    /// Where the label goes, m.
    pub label_at_m: [f64; 3],
    /// `turn: eta = 0.160 N·m` (the unit as the plots name it: N·m for a pure moment, else N).
    pub label: String,
}

/// A unit vector perpendicular to `l`: towards `toward` (projected), else the axis of `{b}`
/// least aligned with `l` (z, then x, then y on ties), projected.
fn perpendicular(l: [f64; 3], toward: [f64; 3]) -> [f64; 3] {
    let project = |v: [f64; 3]| sub(v, scale(l, dot(v, l)));
    let p = project(toward);
    if norm(p) > 1e-6 {
        return scale(p, 1.0 / norm(p));
    }
    let axes = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let best = axes.into_iter().fold(axes[0], |b, a| if dot(a, l).abs() < dot(b, l).abs() - 1e-12 { a } else { b });
    unit(project(best)).unwrap_or([1.0, 0.0, 0.0])
}

/// Points of the curl: an arc of radius `r` about the axis through `centre` along `l`, from 30
/// to 315 degrees past `u` (the gap faces `u`), and its arrowhead on to 345 degrees.
fn curl(centre: [f64; 3], l: [f64; 3], u: [f64; 3], r: f64, sense: f64) -> (Vec<[f64; 3]>, Arrow) {
    let w = cross(l, u);
    let at = |deg: f64| {
        let a = sense * deg.to_radians();
        add(centre, add(scale(u, r * a.cos()), scale(w, r * a.sin())))
    };
    let n = 40;
    let points: Vec<[f64; 3]> = (0..=n).map(|k| at(30.0 + (315.0 - 30.0) * k as f64 / n as f64)).collect();
    let tail = at(315.0);
    (points, (tail, sub(at(345.0), tail)))
}

/// The task screw of a pose drawn where it acts (see the module's notes).
#[must_use]
pub fn task_drawing(pose: &PoseRecord, task: &str, scale: &CaseScale) -> TaskDrawing {
    let s = &pose.problem.task;
    let l = unit(s.direction).unwrap_or([0.0, 0.0, 1.0]);
    let q = s.point_m;
    let d = scale.size_m;
    let eta = pose.solution.eta;
    // the object's reach about the axis through q: the farthest corner's distance from it
    let reach = scale
        .object
        .corners()
        .iter()
        .map(|c| {
            let v = sub(*c, q);
            norm(sub(v, self::scale(l, dot(v, l))))
        })
        .fold(0.0, f64::max);
    let toward = sub(scale.object.center(), q);
    let u = perpendicular(l, toward);
    let value = |unit: &str| match eta {
        Some(v) => format!("{task}: eta = {} {unit}", fmt3(v)),
        None => format!("{task}: {}", pose.solution.status),
    };
    match s.pitch_m {
        None => {
            // a pure moment: the curl encircles the object about the axis through q
            let r = (1.1 * reach).clamp(0.3 * d, 1.5 * d);
            let (curl_m, head) = curl(q, l, u, r, 1.0);
            TaskDrawing {
                point_m: q,
                arrow_m: self::scale(l, 0.35 * r),
                line_m: None,
                label_at_m: add(head.0, head.1),
                curl_m,
                curl_head_m: Some(head),
                label: value("N·m"),
            }
        }
        Some(h) => {
            // the line of action through q, across the object's extent along l
            let ts: Vec<f64> = scale.object.corners().iter().map(|c| dot(sub(*c, q), l)).collect();
            let lo = ts.iter().copied().fold(0.0, f64::min) - 0.25 * d;
            let hi = ts.iter().copied().fold(0.0, f64::max) + 0.25 * d;
            let arrow_m = self::scale(l, 0.4 * d);
            let (curl_m, curl_head_m) = if h.abs() > 1e-12 {
                let (c, head) = curl(add(q, self::scale(l, 0.2 * d)), l, u, 0.12 * d, h.signum());
                (c, Some(head))
            } else {
                (Vec::new(), None)
            };
            let mut label = value("N");
            if h.abs() > 1e-12 {
                label.push_str(&format!(" (pitch {} m)", fmt3(h)));
            }
            TaskDrawing {
                point_m: q,
                arrow_m,
                line_m: Some([add(q, self::scale(l, lo)), add(q, self::scale(l, hi))]),
                label_at_m: add(q, arrow_m),
                curl_m,
                curl_head_m,
                label,
            }
        }
    }
}

/// The side of the square drawn for a ground plane of `scene`, m: it reaches
/// [`PLANE_MARGIN_SIZES`] object sizes beyond the object at the start of the motion.
#[must_use]
pub fn plane_size_m(scene: &SceneRecord, world_from_support: &TransformRecord) -> f64 {
    let object = shapes_bounds(&scene.object.shapes);
    let size = object.map_or(FALLBACK_SIZE_M, |b| b.size().max(1e-9));
    let reach = object
        .map(|b| {
            let support_from_world = TransformRecord::from(&world_from_support.to_isometry().inverse());
            let in_support = b.transformed(&scene.object.world_from_body_start).transformed(&support_from_world);
            in_support.corners().iter().map(|c| c[0].abs().max(c[1].abs())).fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    2.0 * (reach + PLANE_MARGIN_SIZES * size)
}

/// The level of a line of the verdict log (Rerun's text log, Foxglove's `/verdicts`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogLevel {
    /// A pass (a rollout's).
    Info,
    /// A non-pass the scenario documents (expects), or a pose that is not optimal.
    Warn,
    /// A non-pass the scenario does not expect.
    Error,
}

/// The name of a check in the logs: `pose_<k>` or `rollout`.
#[must_use]
pub fn check_name(check: &SimCheckRecord) -> String {
    check.pose.map_or("rollout".to_string(), |k| format!("pose_{k}"))
}

/// Whether a check's verdict is listed in the verdict log: every non-pass and every rollout
/// (passing pose checks are many and say nothing new).
#[must_use]
pub fn verdict_listed(check: &SimCheckRecord, v: &VerdictRecord) -> bool {
    v.kind != "pass" || check.pose.is_none()
}

/// The line and level of a verdict, as `results.json` judges it: a pass is INFO, a non-pass the
/// scenario expects (documented) WARN with `expected X, got X`, any other ERROR.
#[must_use]
pub fn verdict_line(case: &str, check: &str, v: &VerdictRecord) -> (String, LogLevel) {
    if v.kind == "pass" {
        (format!("{case} {check}: pass ({})", v.reason), LogLevel::Info)
    } else {
        let expected = v.expected.as_deref().unwrap_or("pass");
        let level = if v.as_expected { LogLevel::Warn } else { LogLevel::Error };
        let how = if v.as_expected { "documented" } else { "not as expected" };
        (format!("{case} {check}: {} ({how}: expected {expected}, got {}): {}", v.kind, v.kind, v.reason), level)
    }
}

/// The line of a pose whose solve is not optimal (WARN), `None` for an optimal one.
#[must_use]
pub fn pose_line(case: &str, pose: &PoseRecord) -> Option<String> {
    pose.solution.eta.is_none().then(|| {
        let mut line = format!("{case} pose {}: {}", pose.index, pose.solution.status);
        // an unreachable pose: which finger, and how far its chain stays from the contact
        for c in &pose.chains {
            if let Some(r) = c.unreachable_residual_m {
                line.push_str(&format!(" ({} out of reach by {} mm)", c.finger, fmt3(1e3 * r)));
            }
        }
        line
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_significant_digits_and_no_negative_zero() {
        assert_eq!(fmt3(20.0), "20.0");
        assert_eq!(fmt3(123.4), "123");
        assert_eq!(fmt3(1.2345), "1.23");
        assert_eq!(fmt3(0.16), "0.160");
        assert_eq!(fmt3(-0.0001), "0.000");
        assert_eq!(fmt3(-0.4683), "-0.468");
    }

    #[test]
    fn the_curl_turns_right_handed_about_l() {
        let (points, (tail, v)) = curl([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 1.0, 1.0);
        // about +z, from +x towards +y
        assert!(points[1][1] > 0.0 && points[0][1] > 0.0);
        let turn = cross(tail, v);
        assert!(turn[2] > 0.0, "{turn:?}");
        let (_, (tail, v)) = curl([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 1.0, -1.0);
        assert!(cross(tail, v)[2] < 0.0);
    }

    #[test]
    fn bounds_of_a_rotated_box() {
        let s = ShapeRecord {
            kind: "box".into(),
            owner_from_shape: TransformRecord {
                translation_m: [0.1, 0.0, 0.0],
                rotation_xyzw: [0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2],
            },
            geometry: Geometry::Box { size_m: [0.2, 0.04, 0.02] },
        };
        let b = shapes_bounds(&[s]).unwrap();
        for (got, want) in b.min.iter().zip([0.08, -0.1, -0.01]).chain(b.max.iter().zip([0.12, 0.1, 0.01])) {
            assert!((got - want).abs() < 1e-12, "{b:?}");
        }
        assert!((b.size() - 0.2).abs() < 1e-12);
    }
}
