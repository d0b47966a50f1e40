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

//!
//! Files: `scale.rs` the bounds and the case's scale, `arrows.rs` the force
//! and inertial arrows, `labels.rs` numbers and where labels go, `modes.rs`
//! the contact modes' colours and marks, `chains.rs` the manipulators,
//! `task.rs` the task screw, `log.rs` the verdict log's lines, `vector.rs`
//! the three-vector arithmetic.

mod arrows;
mod chains;
mod labels;
mod log;
mod modes;
mod scale;
mod task;
mod vector;

pub use arrows::{
    force_arrows, force_arrows_seen_from, inertial_arrow, ForceArrow, InertialArrow, MOMENT_LABEL_MIN_NM,
};
pub use chains::{chain_drawings, chain_drawings_seen_from, ChainDrawing, JointMark, JOINT_LABEL_FRACTION};
pub use labels::{fmt3, place_labels, LabelItem, LabelView, LABEL_GAP_FRACTION, TASK_LABEL_CHARS};
pub use log::{check_name, pose_line, verdict_label, verdict_line, verdict_listed, LogLevel};
pub use modes::{mode_marks, mode_rgba, ModeMark};
pub use scale::{
    plane_size_m, shapes_bounds, Bounds, CaseScale, FALLBACK_SIZE_M, FORCE_ARROW_FRACTION, FRAME_AXIS_FRACTION,
    PLANE_MARGIN_SIZES,
};
pub use task::{task_drawing, Arrow, TaskDrawing};
