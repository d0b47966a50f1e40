//! Contact modes as drawn: a mode's colour and the marks of the environment
//! contacts that do not stick.

use grasp_metric::ModeKind;

use crate::model::PoseRecord;

/// The colour of an environment contact's mode, RGBA: sticking the supports' blue, sliding
/// orange, separating grey, blocked dark red.
#[must_use]
pub fn mode_rgba(mode: Option<ModeKind>) -> [u8; 4] {
    match mode {
        Some(ModeKind::Sliding) => [240, 140, 20, 255],
        Some(ModeKind::Separating) => [150, 150, 150, 255],
        Some(ModeKind::Blocked) => [150, 20, 60, 255],
        Some(ModeKind::Sticking) | None => [25, 102, 230, 255],
    }
}

/// An environment contact that does not stick, marked at its contact.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeMark {
    /// The contact's name.
    pub name: String,
    /// Its mode: `sliding`, `separating` or `blocked`.
    pub mode: ModeKind,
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
        .filter(|m| m.mode != ModeKind::Sticking)
        .filter_map(|m| {
            let c = pose.problem.environment.iter().find(|c| c.name == m.name)?;
            let has_arrow = pose.solution.environment.iter().any(|w| w.name == m.name);
            Some(ModeMark {
                name: m.name.clone(),
                mode: m.mode,
                contact_m: c.body_from_contact.translation_m,
                label: if has_arrow { String::new() } else { format!("{} {}", m.name, m.mode) },
            })
        })
        .collect()
}

/// The mode the solve reports for an environment contact.
pub(super) fn mode_of(pose: &PoseRecord, name: &str) -> Option<ModeKind> {
    pose.solution.modes.iter().find(|m| m.name == name).map(|m| m.mode)
}
