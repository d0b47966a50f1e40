//! A small MCAP file of JSON messages, written whole (the grasp wrench
//! space's `gws.mcap`, the placement map's `map.mcap`): zstd chunks, the
//! project's profile, first under a temporary name, renamed when complete.

use std::path::{Path, PathBuf};

use mcap::{Compression, WriteOptions, Writer};
use schemars::JsonSchema;

use crate::RecordError;

/// The JSON schema of `T` titled `title` (an MCAP `jsonschema` schema).
pub(crate) fn schema<T: JsonSchema>(title: &str) -> Vec<u8> {
    let mut v = serde_json::to_value(schemars::schema_for!(T)).expect("schemas serialise");
    if let Some(o) = v.as_object_mut() {
        o.insert("title".into(), serde_json::Value::String(title.into()));
    }
    serde_json::to_vec(&v).expect("schemas serialise")
}

/// Writes `dir/file_name` with what `fill` writes, whole or not at all
/// ([`grasp_io::AtomicFile`]). Returns its path.
pub(crate) fn write_json_mcap(
    dir: &Path,
    file_name: &str,
    fill: impl FnOnce(&mut Writer<grasp_io::AtomicFile>) -> Result<(), RecordError>,
) -> Result<PathBuf, RecordError> {
    let path = dir.join(file_name);
    let mut w = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .profile("grasp-harness")
        .create(grasp_io::AtomicFile::create(&path)?)?;
    fill(&mut w)?;
    w.finish()?;
    let file = w.into_inner();
    Ok(file.commit()?)
}
