//! The force arrows of a pose: every contact's optimal force drawn outside
//! the object ending at its contact, labelled in N (a support's moment, a
//! mode that is not sticking), the labels kept apart; a timed pose's inertial arrow.

use grasp_metric::ModeKind;

use super::chains::chain_drawings_seen_from;
use super::labels::{fmt3, place_labels, LabelItem, LabelView, TASK_LABEL_CHARS};
use super::modes::mode_of;
use super::scale::{force_of, Bounds, CaseScale};
use super::task::task_drawing;
use super::vector::{norm, scale, sub};
use crate::model::{PoseRecord, TransformRecord};

/// A timed pose's inertial force (docs/timed-motions.md): `f_in = m a_com`, the
/// net force the object needs to follow the profile, drawn outside the object
/// as the finger forces are: along `f_in` (its sign), on its line of action
/// through the centre of mass, ending where that line enters the object's
/// bounds, at the case's force scale, labelled with `|f_in|` and `|tau_in|`.
#[derive(Clone, Debug, PartialEq)]
pub struct InertialArrow {
    /// The arrow's tail in `{b}`, m: outside the object, behind the head along `-f_in`.
    pub origin_m: [f64; 3],
    /// The arrow, m.
    pub vector_m: [f64; 3],
    /// `inertial f_in = m a 1.23 N, tau_in 0.456 N·m`.
    pub label: String,
}

/// The inertial arrow of a timed pose (`None` when quasi-static).
#[must_use]
pub fn inertial_arrow(pose: &PoseRecord, com_m: [f64; 3], scale: &CaseScale) -> Option<InertialArrow> {
    let w = pose.problem.timing.as_ref()?.inertial_wrench;
    let f = [w[0], w[1], w[2]];
    let vector_m = self::scale(f, scale.force_m_per_n);
    let head = entry_point(com_m, f, &scale.object);
    Some(InertialArrow {
        origin_m: sub(head, vector_m),
        vector_m,
        label: format!("inertial f_in = m a {} N, tau_in {} N·m", fmt3(norm(f)), fmt3(norm([w[3], w[4], w[5]]))),
    })
}

/// Where the line through `point_m` along `direction` enters `bounds` coming from
/// `-direction` (the point itself where the direction is zero or the point is outside).
fn entry_point(point_m: [f64; 3], direction: [f64; 3], bounds: &Bounds) -> [f64; 3] {
    let n = norm(direction);
    if n <= 0.0 {
        return point_m;
    }
    let u = self::scale(direction, 1.0 / n);
    let t = (0..3)
        .filter(|&i| u[i].abs() > 1e-12)
        .map(|i| if u[i] > 0.0 { (point_m[i] - bounds.min[i]) / u[i] } else { (point_m[i] - bounds.max[i]) / u[i] })
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    sub(point_m, self::scale(u, if t.is_finite() { t } else { 0.0 }))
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
    pub mode: Option<ModeKind>,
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
            let mode = if finger { None } else { mode_of(pose, &w.name) };
            match mode {
                // it carries nothing: the mode says it
                Some(ModeKind::Separating) => label = format!("{} separating", w.name),
                Some(m) if m != ModeKind::Sticking => label.push_str(&format!(", {m}")),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The inertial arrow's head is where its line through the centre of mass enters the
    /// object's bounds from behind: outside the object, pointing along `f_in`.
    #[test]
    fn the_inertial_arrow_ends_where_its_line_enters_the_bounds() {
        let b = Bounds { min: [-0.1, -0.05, 0.0], max: [0.1, 0.05, 0.02] };
        let c = [0.0, 0.0, 0.01];
        assert_eq!(entry_point(c, [1.0, 0.0, 0.0], &b), [-0.1, 0.0, 0.01]);
        assert_eq!(entry_point(c, [0.0, -3.0, 0.0], &b), [0.0, 0.05, 0.01]);
        // diagonal: the nearer face (z at 0.01 from the centre) first
        let p = entry_point(c, [1.0, 0.0, 1.0], &b);
        assert!((p[0] + 0.01).abs() < 1e-12 && p[2].abs() < 1e-12, "{p:?}");
        assert_eq!(entry_point(c, [0.0; 3], &b), c);
    }
}
