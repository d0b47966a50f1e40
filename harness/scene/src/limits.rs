//! The limits a scenario file must keep. Each one is checked while reading
//! and reported as a located error naming the field; they keep a run
//! bounded in time and memory and keep numbers in the range where parry's
//! geometric queries are reliable.

/// A scenario `name` (it names the output directory) is at most this many
/// characters: letters, digits, `_`, `-` and `.`, and not `.` or `..`.
pub const MAX_NAME_CHARS: usize = 100;

/// At most this many seconds for one timed `[[motion]]` segment.
pub const MAX_DURATION_S: f64 = 1e6;

/// At most this many `steps` in one `[[motion]]` segment.
pub const MAX_STEPS_PER_SEGMENT: usize = 100_000;

/// At most this many poses along the whole motion (1 + the sum of the steps).
pub const MAX_POSES: usize = 100_000;

/// At most this many cases (the product of the swept parameters' value
/// counts, times the number of tasks).
pub const MAX_CASES: usize = 10_000;

/// At most this many poses over all cases (cases times poses): every one is
/// compiled when the scenario is read.
pub const MAX_CASE_POSES: usize = 1_000_000;

/// `[validation] horizon_s` is at least one simulation step (the simulation
/// runs at 1 kHz), s.
pub const MIN_HORIZON_S: f64 = 1e-3;

/// `[validation] horizon_s` is at most this, s.
pub const MAX_HORIZON_S: f64 = 10.0;

/// An expression nests at most this deep (signs, parentheses and function calls: `-(-(x))` is 3).
pub const MAX_EXPRESSION_DEPTH: usize = 64;

/// Every length (box `size`, `radius`, cylinder and capsule `length`, a
/// mesh's extent) is at least this, m.
pub const MIN_LENGTH_M: f64 = 1e-6;

/// Every length (as above, and `contact_tolerance`) is at most this, m.
pub const MAX_LENGTH_M: f64 = 1e3;

/// Every coordinate (`at`, `center`, `position`, `point`, `center_of_mass`,
/// mesh vertices after `scale`, and the object's position along the motion)
/// is at most this in magnitude, m.
pub const MAX_COORDINATE_M: f64 = 1e3;

/// At most this many placements sampled for one finger of `[plan]`.
pub const MAX_PLAN_SAMPLES: usize = 1_000_000;

/// At most this many candidates in one plan (sampled, or in a candidates file).
pub const MAX_PLAN_CANDIDATES: usize = 1_000_000;
