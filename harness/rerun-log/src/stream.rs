//! The recording itself: its id, its properties, the builder every `.rrd` starts from.

use grasp_record::RunRecord;
use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::style::case_part;
use crate::RerunError;
use crate::APPLICATION_ID;

/// A recording id unique per written recording (`<scenario>-<ms>-<ns><pid><n>`), so that two runs
/// (or a run and its replay) opened together stay two recordings; nothing else in the recording
/// depends on it.
#[must_use]
pub fn unique_recording_id(record: &RunRecord) -> String {
    unique_id(&case_part(&record.scenario.name), record.created_unix_ms)
}

/// `<prefix>-<ms>-<ns><pid><n>`: the creation time (ms), the clock's nanoseconds, the process
/// id and a counter of the process.
pub(crate) fn unique_id(prefix: &str, created_unix_ms: u64) -> String {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    let ms = if created_unix_ms > 0 { u128::from(created_unix_ms) } else { now.as_millis() };
    format!("{prefix}-{ms}-{:09}{:x}{n}", now.subsec_nanos(), std::process::id())
}

/// The harness version written into the recording's properties.
pub const HARNESS_VERSION: &str = env!("CARGO_PKG_VERSION");

pub(crate) fn builder(record: &RunRecord) -> RecordingStreamBuilder {
    let mut b = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(unique_recording_id(record))
        // a fixed recording id switches the properties (name, start time) off: on again
        .send_properties(true)
        .recording_name(record.scenario.name.clone());
    if record.created_unix_ms > 0 {
        let ns = i64::try_from(record.created_unix_ms).unwrap_or(i64::MAX / 1_000_000).saturating_mul(1_000_000);
        b = b.recording_started(rerun::components::Timestamp::from(ns));
    }
    b
}

/// The recording's own properties (`__properties/scenario`): the scenario's name and file and
/// the harness version (the name is also the recording name).
pub(crate) fn log_properties(rec: &RecordingStream, record: &RunRecord) -> Result<(), RerunError> {
    use rerun::components::Text;
    rec.send_property(
        "scenario",
        &rerun::AnyValues::default()
            .with_component::<Text>("name", [record.scenario.name.clone()])
            .with_component::<Text>("file", [record.scenario.file.clone()])
            .with_component::<Text>("harness_version", [HARNESS_VERSION.to_string()]),
    )?;
    Ok(())
}
