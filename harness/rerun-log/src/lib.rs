//! Rerun recordings (`.rrd`) of grasp-harness runs, drawn from the
//! [`grasp_record::RunRecord`] alone, so that a live run and a replay of its
//! MCAP log give the same recording.
//!
//! ```no_run
//! # fn demo(record: &grasp_record::RunRecord) -> Result<(), grasp_rerun::RerunError> {
//! grasp_rerun::write_rrd(std::path::Path::new("out/door_handle/run.rrd"), record)?;
//! # Ok(()) }
//! ```
//!
//! Entity paths (`<case>` is the case id with every character outside
//! `[A-Za-z0-9_.-]` replaced by `_`, e.g. `x_c_0.05_turn`). Lengths follow
//! the object ([`grasp_record::drawing::CaseScale`]): the longest force
//! arrow of a case is half the object's size.
//!
//! | path | what | timeline |
//! | --- | --- | --- |
//! | `__properties` | the recording's name (the scenario's) and start time (the run's) | static |
//! | `__properties/scenario` | `name`, `file`, `harness_version` (text) | static |
//! | `world` | `ViewCoordinates` right-handed, z up | static |
//! | `scenario` | `TextDocument`: the scenario file | static |
//! | `world/<case>/object` | `Transform3D` world_from_body | `pose` |
//! | `world/<case>/object/shape/<i>` | the object's shapes (`Boxes3D`, `Ellipsoids3D`, `Cylinders3D`, `Capsules3D`, `Mesh3D`) in `{b}`, translucent | static |
//! | `world/<case>/object/fingers/<finger>` | `Transform3D` body_from_fingertip, `/shape/<i>` and `/marker` (a `Points3D` of fixed screen size, so a fingertip of millimetres is seen) | static |
//! | `world/<case>/object/contacts/<contact>` | `Transform3D` body_from_contact; `/axes`: `Arrows3D` t, o, n (muted red, green, blue), a fifth of the object's size | `pose` |
//! | `world/<case>/object/forces/fingers` | `Arrows3D`: the optimal finger forces in `{b}`, outside the object, each ending at its contact (labelled in `/labels`) | `pose` |
//! | `world/<case>/object/forces/environment` | `Arrows3D`: the support reactions, the same way, coloured by their contact's mode (sticking blue, sliding orange, separating grey, blocked dark red) | `pose` |
//! | `world/<case>/object/forces/fingers/labels`, `…/environment/labels` | `Points3D`: the forces' labels (`c1 20.0 N`; a support's moment; a mode that is not sticking), beyond the tails, apart as the blueprint's camera sees them ([`CaseView::label_view`]) | `pose` |
//! | `world/<case>/object/modes` | `Points3D`: the environment contacts that do not stick, coloured by mode | `pose` |
//! | `world/<case>/arms/<finger>/links`, `/joints`, `/joints/labels`, `/fingertip` | a finger's chain in the world (with manipulators): `LineStrips3D` from the first joint through each joint to the fingertip, `Points3D` joints (red where a torque limit binds) and their labels (`elbow -4.00 N·m (min)`), the fingertip (red and labelled where out of reach) | `pose` |
//! | `world/<case>/object/task_screw/direction` | `Arrows3D`: `l` at `q` | `pose` |
//! | `world/<case>/object/task_screw/label` | `Points3D`: the label naming the task and `eta` with its unit, at the curl's head (a moment) or the arrow's tip | `pose` |
//! | `world/<case>/object/task_screw/curl` | `LineStrips3D` and `/curl/head` `Arrows3D`: a pure moment's (or a screw's) turning sense about its axis through `q` | `pose` |
//! | `world/<case>/object/task_screw/line` | `LineStrips3D`: the line of action through `q` of a force or a screw of finite pitch (empty for a pure moment) | `pose` |
//! | `world/<case>/supports/<support>` | `Transform3D` world_from_support, and `/shape` (a ground: a square around the object) or `/axis` (a joint: its axis, labelled) | static |
//! | `world/<case>/sim/<check>/object` | `Transform3D` of the simulated object (`<check>` is `pose_<k>` or `rollout`), and `/shape` in its verdict's colour (pass green, documented amber, not as expected red); a pose check only at pose `k` (a recursive `Clear` of `sim/pose_<k>` at pose `k + 1`), each check cleared on `sim_time` when it ends | `sim_time` (and `pose` for pose checks) |
//! | `world/<case>/sim/<check>/applied` | `Arrows3D`: the forces the harness applies, world, ending at their points | `sim_time` |
//! | `world/<case>/sim/<check>/unmodelled` | `Points3D`: a non-passing check's contacts the metric does not have where the motion drives the object into the support (its figures' `unmodelled_blocking_world_m`), in the verdict's colour, labelled with the force there | `sim_time` (and `pose`) |
//! | `world/<case>/sim/<check>/environment` | `Arrows3D`: the environment's contact forces as the simulation resolves them (teal), world, ending at their points | `sim_time` |
//! | `world/<case>/sim/labels/applied`, `…/environment`, `…/verdict` | `Points3D`: the current check's force labels in N and its verdict (`pose_0: model_disagrees (documented)`, above the object), at its last step, emptied when it ends (one entity for every check of the case) | `sim_time` (and `pose`) |
//! | `eta/<case>` | `Scalars`: the local `eta` (`SeriesLines` named by the case id, coloured by [`case_color`]: a tab10 hue per variant, a lighter shade for a second task) | `pose`, motion coordinate |
//! | `eta/zero` | `Scalars` 0 at the first and the last pose: the `eta = 0` line | `pose`, motion coordinate |
//! | `eta/<case>/sim` | `Scalars` + `SeriesPoints`: a mark at each checked pose's `eta`, coloured by its verdict (pass small and green, documented amber, not as expected red) | `pose`, motion coordinate |
//! | `timing/<case>/{t_s, s_dot, s_ddot, inertial_force_n, inertial_moment_nm}` | `Scalars`: a timed pose's time, `s'`, `s''` and the inertial wrench's magnitudes (docs/timed-motions.md) | `pose`, motion coordinate, `profile_time` |
//! | `world/<case>/object/forces/inertial` | `Arrows3D`: a timed pose's inertial force `f_in = m a_com` in `{b}`, outside the object along `f_in`, ending where its line through the centre of mass enters the object, labelled with `|f_in|` and `|tau_in|` (purple) | `pose`, `profile_time` |
//! | `verdicts` | `TextLog`: the non-passing simulation verdicts (WARN where the scenario expects them, ERROR where not), the rollouts' verdicts (a pass INFO) and the non-optimal poses (WARN) | `pose` |
//!
//! Timelines: `pose` (sequence: the pose index), the motion coordinate `s`
//! (degrees where the motion turns, else millimetres, in the coarsest
//! decimal unit that puts every pose on a whole number: `s_deg` down to
//! [`S_MDEG`], `s_mm` down to [`S_UM`], [`MotionAxis::of`]; a sequence, since Rerun 0.36's time-series x axis is a
//! timeline and timelines are integers or times; every entity on `pose` is
//! on it too) and `sim_time` (duration, s:
//! the checks one after the other, each starting [`SIM_GAP_S`] after the
//! previous one ended, in case order). The default blueprint:
//! per case a tab with the model at the current pose over that pose's
//! simulation check (each 3D view's camera on the object's sweep, looking
//! along the motion's axis); the `eta` curves (x: the whole motion; y: room
//! for the legend at the top) over the verdict log (level and text) and the
//! scenario's text; the time panel on the motion coordinate, paused.
#![warn(missing_docs)]

mod blueprint;
mod checks;
mod gws;
mod layout;
mod plan;
mod pose;
mod run;
mod save;
mod shapes;
mod stream;
mod style;
mod timeline;
mod view;

pub use checks::{verdict_line, NON_PASS_MARK_SIZE, PASS_MARK_SIZE, SIM_GAP_S, SIM_LABEL_MIN_N};
pub use gws::{write_gws_rrd, GWS_RRD_FILE_NAME};
pub use plan::{write_plan_rrd, PLAN_RRD_FILE_NAME};
pub use pose::zero_line_entity;
pub use run::log_run;
pub use shapes::vertex_normals;
pub use stream::{unique_recording_id, HARNESS_VERSION};
pub use style::{
    case_color, case_part, ARM_JOINT_UI, ARM_LINK_UI, FINGER_MARKER_UI, FORCE_ARROW_UI, FRAME_AXIS_UI, LABEL_DOT_UI,
    MODE_MARK_UI, TAB10,
};
pub use timeline::{MotionAxis, POSES_PER_SECOND, SLIDE_TIMELINES, S_MDEG, S_UM, TURN_TIMELINES};
pub use view::{CaseView, LABEL_CHAR_PX, LABEL_LINE_PX, MODEL_VIEW_PX, VIEW_FOV_DEG};

use std::path::{Path, PathBuf};

use grasp_record::RunRecord;
use stream::builder;

/// The application id of every recording.
pub const APPLICATION_ID: &str = "grasp-harness";

/// The Rerun SDK version these recordings are written with; the viewer must be the same version.
pub const RERUN_VERSION: &str = "0.36.3";

/// File name of the recording in a run's output directory.
pub const RRD_FILE_NAME: &str = "run.rrd";

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    /// The recording stream failed (sink, serialisation, spawn).
    #[error("rerun: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    /// Flushing the file sink failed.
    #[error("rerun: flushing {path}: {message}")]
    Flush {
        /// The file.
        path: String,
        /// The sink's message.
        message: String,
    },
    /// A file could not be written (names it, says the cause once).
    // its own message (not transparent): the file error stays in the error's
    // chain, where the binary finds it however deep it is wrapped
    #[error("{0}")]
    Write(#[from] grasp_io::IoError),
}

/// Writes `path` whole or not at all.
pub fn write_rrd(path: &Path, record: &RunRecord) -> Result<PathBuf, RerunError> {
    save::save_rrd(path, builder(record), |rec| log_run(rec, record))
}

/// Streams the run to a Rerun viewer it starts (`rerun` must be on `PATH`,
/// version [`RERUN_VERSION`]); fails when no viewer can be started.
pub fn spawn(record: &RunRecord) -> Result<(), RerunError> {
    let rec = builder(record).spawn()?;
    log_run(&rec, record)?;
    rec.flush_blocking().map_err(|e| RerunError::Flush { path: "viewer".into(), message: e.to_string() })?;
    Ok(())
}
