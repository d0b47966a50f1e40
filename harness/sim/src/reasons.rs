//! The physical reasons the judge names when a run does not do what `eta`
//! says (`model_disagrees`, docs/simulation.md): contacts the metric does not
//! model that carry force, or that the task motion drives the object into,
//! at the start or closing during the run. Pure functions of a
//! [`PoseMeasurement`], used by `judge.rs`.

use crate::measure::{Constraint, PoseMeasurement};

/// Whether a normal force is more than a trace of the environment's total on
/// the object (2% of it, and 1 mN).
pub(crate) fn carries_force(normal_n: f64, total_normal_n: f64) -> bool {
    normal_n > 0.02 * total_normal_n + 1e-3
}

/// The environment's total normal force on the object over the run's window, N.
pub(crate) fn total_normal_n(m: &PoseMeasurement) -> f64 {
    m.contact_forces.iter().map(|f| f.normal_n.max(0.0)).sum()
}

/// The physical reason a run does not do what `eta` says, when the metric's
/// model leaves out what decides it; `None`: no such reason (a `fail`).
pub(crate) fn model_reason(m: &PoseMeasurement) -> Option<String> {
    if m.constraint == Constraint::SlidingContacts {
        return Some(format!(
            "the metric treats the environment contacts as sticking friction cones, but the task motion slides them: \
             physics gives kinetic friction opposing the motion (environment force along the task: model {}, simulation {:.3} N)",
            m.model_environment_force_along_task_n.map_or("n/a".to_string(), |f| format!("{f:.3} N")),
            m.sim_environment_force_along_task_n
        ));
    }
    let total = total_normal_n(m);
    if let Some(u) = m.contact_forces.iter().find(|f| !f.modelled && carries_force(f.normal_n, total)) {
        return Some(format!(
            "the support carries {:.3} N at {} contact point(s) the metric does not model (of {:.3} N on the object)",
            u.normal_n, u.points, total
        ));
    }
    if let Some(p) = m.unmodelled_blocking_world_m.first() {
        return Some(format!(
            "the task motion drives the object into the support at {} contact point(s) the metric does not model \
             (first at ({:.3}, {:.3}, {:.3}) m): the motion is blocked there",
            m.unmodelled_blocking_world_m.len(),
            p[0],
            p[1],
            p[2]
        ));
    }
    None
}

/// Why the modes the metric assumed do not hold over a bracket run that
/// otherwise holds: a contact the metric does not have, which the task
/// motion drives the object into (a blocking contact), closed during the run
/// (at any step, not only within the acceleration window). A blocking
/// contact that touches at the start but does not close (a timed pose whose
/// profile carries the object away from it) does not decide a pass.
pub(crate) fn blocking_reason(m: &PoseMeasurement) -> Option<String> {
    let c = m.blocking_closed?;
    let p = c.point_world_m;
    Some(format!(
        "the task motion drives the object into the support at a contact point the metric does not model: the gap \
         at ({:.3}, {:.3}, {:.3}) m closes at {:.1} ms{}, so the motion is blocked there (the modes the metric \
         assumed do not hold over the run)",
        p[0],
        p[1],
        p[2],
        c.t_s * 1e3,
        if m.unmodelled_blocking_world_m.is_empty() {
            String::new()
        } else {
            format!(
                " ({} such point(s) within {:.1} mm of the support at the start)",
                m.unmodelled_blocking_world_m.len(),
                crate::measure::TOUCHING_M * 1e3
            )
        }
    ))
}
