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

/// Writes `dir/file_name` with what `fill` writes (first as
/// `dir/.file_name.partial`, renamed once finished). Returns its path.
pub(crate) fn write_json_mcap(
    dir: &Path,
    file_name: &str,
    fill: impl FnOnce(&mut Writer<std::io::BufWriter<std::fs::File>>) -> Result<(), RecordError>,
) -> Result<PathBuf, RecordError> {
    let path = dir.join(file_name);
    let partial = dir.join(format!(".{file_name}.partial"));
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |source| RecordError::Io { path: p, source }
    };
    let file = std::fs::File::create(&partial).map_err(io(&partial))?;
    let mut w = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .profile("grasp-harness")
        .create(std::io::BufWriter::new(file))?;
    fill(&mut w)?;
    w.finish()?;
    drop(w);
    std::fs::rename(&partial, &path).map_err(io(&path))?;
    Ok(path)
}
