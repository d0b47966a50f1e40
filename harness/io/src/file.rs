//! Files written whole or not at all: under a name of their own beside the
//! final path (`.<name>.partial-<pid>`), synced, then renamed over it.

use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::IoError;
use crate::names::{partial_name, shown};

/// A file being written. Write to it like any file; [`AtomicFile::commit`]
/// moves it into place once complete. Dropped without a commit, the partial
/// file is removed and the earlier file (if any) is untouched. Every write
/// error names the final path (see [`IoError`]).
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist).
    pub fn create(path: &Path) -> Result<Self, IoError> {
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(|e| IoError::write(path, &e))?;
        Ok(Self { path: path.to_path_buf(), partial, file: Some(BufWriter::with_capacity(1 << 16, file)) })
    }

    /// The file's final path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the file into place; returns its path.
    pub fn commit(mut self) -> Result<PathBuf, IoError> {
        let Some(buf) = self.file.take() else { return Ok(self.path.clone()) };
        let file = buf.into_inner().map_err(|e| IoError::write(&self.path, e.error()))?;
        file.sync_all().map_err(|e| IoError::write(&self.path, &e))?;
        drop(file);
        std::fs::rename(&self.partial, &self.path).map_err(|e| IoError::write(&self.path, &e))?;
        sync_parent(&self.path);
        Ok(self.path.clone())
    }

    fn wrap(&self, e: io::Error) -> io::Error {
        io::Error::new(e.kind(), IoError::write(&self.path, &e))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self.file.as_mut().map(|f| f.write(buf)) {
            Some(Ok(n)) => Ok(n),
            Some(Err(e)) => Err(self.wrap(e)),
            None => Err(io::Error::other("write after commit")),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self.file.as_mut().map(|f| f.write_all(buf)) {
            Some(Ok(())) => Ok(()),
            Some(Err(e)) => Err(self.wrap(e)),
            None => Err(io::Error::other("write after commit")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self.file.as_mut().map(BufWriter::flush) {
            Some(Err(e)) => Err(self.wrap(e)),
            _ => Ok(()),
        }
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match self.file.as_mut().map(|f| f.seek(pos)) {
            Some(Ok(n)) => Ok(n),
            Some(Err(e)) => Err(self.wrap(e)),
            None => Err(io::Error::other("seek after commit")),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// Writes `bytes` to `path` whole or not at all ([`AtomicFile`]).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| IoError::write(path, &e))?;
    f.commit().map(|_| ())
}

/// The partial name of `path`: `.<name>.partial-<pid>` beside it.
#[must_use]
pub fn partial_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().to_string());
    path.with_file_name(partial_name(&name))
}

/// Writes a file whose writer only takes a path (the Rerun SDK's file sink,
/// say): `fill` writes `partial`, which is then synced and renamed to `path`;
/// on an error the partial file is removed.
pub fn write_via<E>(path: &Path, fill: impl FnOnce(&Path) -> Result<(), E>) -> Result<Result<(), IoError>, E> {
    let partial = partial_path(path);
    if let Err(e) = fill(&partial) {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    let done = File::open(&partial)
        .and_then(|f| f.sync_all())
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| IoError::write(path, &e));
    if done.is_err() {
        let _ = std::fs::remove_file(&partial);
    } else {
        sync_parent(path);
    }
    Ok(done)
}

/// Syncs the folder holding `path` (so that a rename survives a power cut);
/// best effort: some file systems refuse to sync a folder.
pub(crate) fn sync_parent(path: &Path) {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
}

/// How a path is shown in messages: a staging folder's name as its final name.
#[must_use]
pub fn display_path(path: &Path) -> String {
    shown(path).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("grasp-io-file-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_file_appears_only_when_committed_and_replaces_the_old_one_whole() {
        let d = scratch("commit");
        let path = d.join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"new text").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new text");
        let mut dropped = AtomicFile::create(&path).unwrap();
        dropped.write_all(b"lost").unwrap();
        drop(dropped);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new text");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no partial file is left");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_full_disk_names_the_final_file() {
        // /dev/full refuses every write with ENOSPC
        if !Path::new("/dev/full").exists() {
            return;
        }
        let mut f = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let e = f.write_all(&[0u8; 1 << 16]).and_then(|()| f.flush()).unwrap_err();
        let text = IoError::write(Path::new("out/.drawer.partial-12/run.rrd"), &e).to_string();
        assert_eq!(text, "disk full while writing out/drawer/run.rrd");
    }
}
