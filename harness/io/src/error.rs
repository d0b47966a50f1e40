//! The crate's one error type: what could not be written (or read), said once.

use std::io;
use std::path::{Path, PathBuf};

/// What went wrong writing an output. Its message names the file and says the
/// cause once ("disk full while writing out/drawer/run.rrd"); the OS error is
/// folded into it, not chained behind it.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// Creating, writing, syncing or renaming a file or folder failed.
    #[error("{}", describe(*.kind, "writing", path, message))]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// The OS error's kind.
        kind: io::ErrorKind,
        /// The OS error's text.
        message: String,
    },
    /// Reading a file failed.
    #[error("{}", describe(*.kind, "reading", path, message))]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error's kind.
        kind: io::ErrorKind,
        /// The OS error's text.
        message: String,
    },
    /// Another process holds the output folder's lock.
    #[error("{}: another harness{} is writing it; wait for it to finish, or give another --out", path.display(), pid.map_or(String::new(), |p| format!(" (pid {p})")))]
    Busy {
        /// The output folder.
        path: PathBuf,
        /// The other writer's process id, when it could be read.
        pid: Option<u32>,
    },
    /// Standard output was closed by its reader (`harness ... | head`).
    #[error("standard output was closed")]
    BrokenPipe,
    /// Writing to standard output or standard error failed otherwise.
    #[error("{}", describe(*.kind, "writing", Path::new(stream), message))]
    Stream {
        /// `standard output` or `standard error`.
        stream: &'static str,
        /// The OS error's kind.
        kind: io::ErrorKind,
        /// The OS error's text.
        message: String,
    },
}

impl IoError {
    /// A failed write of `path`.
    #[must_use]
    pub fn write(path: &Path, e: &io::Error) -> Self {
        IoError::Write { path: crate::names::shown(path), kind: e.kind(), message: os_text(e) }
    }

    /// A failed read of `path`.
    #[must_use]
    pub fn read(path: &Path, e: &io::Error) -> Self {
        IoError::Read { path: crate::names::shown(path), kind: e.kind(), message: os_text(e) }
    }

    /// The error an [`crate::AtomicFile`] put inside `e` (it names its file), or a
    /// write error of `path`: for writers (gzip, PNG, MCAP encoders) that hand
    /// back the `io::Error` of the file they write.
    #[must_use]
    pub fn from_io(e: io::Error, path: &Path) -> Self {
        let fallback = IoError::write(path, &e);
        if e.get_ref().is_some_and(|inner| inner.is::<IoError>()) {
            if let Some(Ok(inner)) = e.into_inner().map(|b| b.downcast::<IoError>()) {
                return *inner;
            }
        }
        fallback
    }

    /// True when standard output was closed by its reader: the harness stops
    /// quietly with exit code 141, as a program ended by SIGPIPE.
    #[must_use]
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, IoError::BrokenPipe)
    }
}

/// `write_file`-style helper: `map_err(IoError::writing(path))`.
pub fn writing(path: &Path) -> impl FnOnce(io::Error) -> IoError + '_ {
    move |e| IoError::write(path, &e)
}

/// `map_err(IoError::reading(path))`.
pub fn reading(path: &Path) -> impl FnOnce(io::Error) -> IoError + '_ {
    move |e| IoError::read(path, &e)
}

/// The OS error's own text without Rust's ` (os error 28)` suffix.
fn os_text(e: &io::Error) -> String {
    let text = e.to_string();
    match text.find(" (os error ") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

fn describe(kind: io::ErrorKind, doing: &str, path: &Path, message: &str) -> String {
    let p = path.display();
    match kind {
        io::ErrorKind::StorageFull => format!("disk full while {doing} {p}"),
        io::ErrorKind::QuotaExceeded => format!("disk quota exceeded while {doing} {p}"),
        io::ErrorKind::ReadOnlyFilesystem => format!("read-only file system: cannot write {p}"),
        io::ErrorKind::PermissionDenied if doing == "writing" => format!("permission denied: cannot write {p}"),
        io::ErrorKind::PermissionDenied => format!("permission denied: cannot read {p}"),
        io::ErrorKind::NotFound if doing == "writing" => {
            format!("cannot write {p}: its folder does not exist (or was removed while writing)")
        }
        io::ErrorKind::NotFound => format!("{p}: no such file"),
        _ => format!("{doing} {p}: {message}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_is_said_once_with_the_file() {
        let e = io::Error::from_raw_os_error(28);
        let text = IoError::write(Path::new("out/drawer/run.rrd"), &e).to_string();
        assert_eq!(text, "disk full while writing out/drawer/run.rrd");
        let other = IoError::write(Path::new("x"), &io::Error::other("boom")).to_string();
        assert_eq!(other, "writing x: boom");
        let busy = IoError::Busy { path: "out/a".into(), pid: Some(42) }.to_string();
        assert!(busy.contains("pid 42") && busy.starts_with("out/a: "), "{busy}");
    }
}
