//! Every `.rrd` is logged into memory and written whole ([`grasp_io`]): the
//! Rerun SDK's file sink writes from a thread of its own and, on a full disk,
//! only says "File-writer thread shut down prematurely".

use std::path::{Path, PathBuf};

use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::RerunError;

/// Logs with `log` into a recording from `builder` and writes it to `path`.
pub(crate) fn save_rrd(
    path: &Path,
    builder: RecordingStreamBuilder,
    log: impl FnOnce(&RecordingStream) -> Result<(), RerunError>,
) -> Result<PathBuf, RerunError> {
    let (rec, storage) = builder.memory()?;
    log(&rec)?;
    rec.flush_blocking().map_err(|e| RerunError::Flush { path: path.display().to_string(), message: e.to_string() })?;
    let bytes = storage
        .drain_as_bytes()
        .map_err(|e| RerunError::Flush { path: path.display().to_string(), message: e.to_string() })?;
    grasp_io::write_file(path, &bytes)?;
    Ok(path.to_path_buf())
}
