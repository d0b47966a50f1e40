//! The task screw of a pose drawn where it acts: a pure moment as a curl
//! about its axis, a force or a finite pitch as its line of action with an
//! arrow along it (and a curl for a nonzero pitch).

use super::labels::fmt3;
use super::scale::CaseScale;
use super::vector::{add, cross, dot, norm, perpendicular, scale, sub, unit};
use crate::model::PoseRecord;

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
