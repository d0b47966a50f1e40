//! How a case's 3D views look at it: the camera on the object's sweep.

use grasp_record::drawing::{self, Bounds, CaseScale};

/// How a case's 3D views look at it: the camera, its target and the case's scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseView {
    /// The drawing scale ([`CaseScale::of`]).
    pub scale: CaseScale,
    /// The object's sweep in the world: its bounds at every pose (and the arms holding its
    /// fingers), widened by the longest force arrow.
    pub sweep: Bounds,
    /// The camera's position, world, m.
    pub eye: [f64; 3],
    /// The point the camera looks at (and orbits), world, m.
    pub target: [f64; 3],
}

/// The motion's rotation axis in the world (first to last pose), if it turns.
pub(crate) fn motion_axis(case: &grasp_record::CaseRecord) -> Option<[f64; 3]> {
    let (a, b) = (case.poses.first()?, case.poses.last()?);
    let r = b.world_from_body.to_isometry().rotation * a.world_from_body.to_isometry().rotation.inverse();
    let (axis, angle) = r.axis_angle()?;
    (angle > 1e-6).then(|| [axis.x, axis.y, axis.z])
}

/// The common joint axis of the arms holding the fingers, world, when every joint of every
/// chain turns about parallel axes (planar chains: seen face-on along it).
pub(crate) fn planar_chains_axis(case: &grasp_record::CaseRecord) -> Option<[f64; 3]> {
    let pose = case.poses.first()?;
    let mut axes = pose.chains.iter().flat_map(|c| c.joint_axes_world.iter().copied());
    let first = axes.next()?;
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    axes.all(|a| dot(a, first).abs() > 1.0 - 1e-9).then_some(first)
}

impl CaseView {
    /// From the camera's target towards its eye, world (the line of sight, reversed).
    #[must_use]
    pub fn toward_eye(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.eye[i] - self.target[i])
    }

    /// How the blueprint's camera sees labels, world: up is `+z`, a character
    /// [`LABEL_CHAR_PX`] and a line [`LABEL_LINE_PX`] wide and high in a model view
    /// [`MODEL_VIEW_PX`] high, at the target's distance.
    #[must_use]
    pub fn label_view(&self) -> Option<drawing::LabelView> {
        let t = self.toward_eye();
        let dist = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        let m_per_px = 2.0 * dist * (0.5 * VIEW_FOV_DEG).to_radians().tan() / MODEL_VIEW_PX;
        drawing::LabelView::new(t, [0.0, 0.0, 1.0], LABEL_CHAR_PX * m_per_px, LABEL_LINE_PX * m_per_px)
            .map(|v| v.with_eye(self.eye, dist))
    }

    /// The view of a case: the camera looks at the centre of the object's sweep along the
    /// motion's rotation axis (for a motion that does not turn: along the joint axis of planar
    /// arms holding the fingers; from above where the axis is vertical, else from the side
    /// where `-y` is), tilted so that the third dimension shows, from far enough that the sweep
    /// fits.
    #[must_use]
    pub fn of(scene: &grasp_record::SceneRecord, case: &grasp_record::CaseRecord) -> CaseView {
        let scale = CaseScale::of(scene, &case.poses);
        let start = scale.object.transformed(&scene.object.world_from_body_start);
        let sweep = case.poses.iter().fold(start, |b, p| b.union(&scale.object.transformed(&p.world_from_body)));
        // and the arms holding the fingers, at every pose
        let arms = case.poses.iter().flat_map(|p| {
            p.chains.iter().flat_map(|c| c.joint_points_world_m.iter().copied().chain([c.fingertip_world_m]))
        });
        let sweep = Bounds::of_points(arms).map_or(sweep, |a| sweep.union(&a));
        let m = 0.25 * scale.size_m;
        let sweep = Bounds { min: sweep.min.map(|x| x - m), max: sweep.max.map(|x| x + m) };
        let target = sweep.center();
        let dir = match motion_axis(case).or_else(|| planar_chains_axis(case)) {
            Some(a) if a[2].abs() >= 0.7 => {
                let a = if a[2] < 0.0 { a.map(|x| -x) } else { a };
                [a[0] + 0.25, a[1] - 0.5, a[2]]
            }
            Some(a) => {
                let a = if 0.3 * a[0] - a[1] < 0.0 { a.map(|x| -x) } else { a };
                // sideways: z x a (horizontal, perpendicular to the axis)
                let side = [-a[1], a[0], 0.0];
                [a[0] + 0.5 * side[0], a[1] + 0.5 * side[1], a[2] + 0.8]
            }
            None => [0.6, -1.0, 0.7],
        };
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let half_diagonal = {
            let e = [0, 1, 2].map(|i| sweep.max[i] - sweep.min[i]);
            0.5 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        };
        // the viewer's default vertical field of view is about 55 degrees
        let dist = 0.8 * half_diagonal / (27.5f64).to_radians().sin();
        let eye = [0, 1, 2].map(|i| target[i] + dist * dir[i] / n);
        CaseView { scale, sweep, eye, target }
    }
}

/// The viewer's vertical field of view, degrees (Rerun's default).
pub const VIEW_FOV_DEG: f64 = 55.0;

/// The height of a case's model view at the viewer's usual window sizes, px (labels are placed
/// for it; a larger window only separates them more).
pub const MODEL_VIEW_PX: f64 = 400.0;

/// The width of a label's character in the viewer, px.
pub const LABEL_CHAR_PX: f64 = 9.0;

/// The height of a label's box in the viewer, px (with a margin).
pub const LABEL_LINE_PX: f64 = 26.0;
