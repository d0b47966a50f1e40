//! Output folders replaced without ever losing the earlier one.
//!
//! A [`StagedDir`] is written under `DIR/.NAME.partial-<pid>` while its
//! writer holds the output's [`OutputLock`]. [`StagedDir::commit`] swaps it
//! with `DIR/NAME` in one step (`renameat2(RENAME_EXCHANGE)`) and only then
//! deletes the earlier output, now under the staging name; killed at any
//! moment, `DIR/NAME` is either the earlier output or the new one, whole.
//! Where the file system cannot swap (EINVAL, ENOSYS), the earlier output is
//! renamed to `DIR/.NAME.old-<pid>` first; a writer killed between the two
//! renames leaves it there, and the next writer of `NAME` moves it back
//! before it starts. Every leftover of a killed writer (`.NAME.partial*`,
//! `.NAME.old-*`) is cleaned by the next writer of `NAME`, which holds the
//! lock, so none of them belongs to a live writer.

use std::path::{Path, PathBuf};

use rustix::fs::{renameat_with, RenameFlags, CWD};

use crate::error::IoError;
use crate::file::sync_parent;
use crate::lock::OutputLock;
use crate::names::{leftover, old_name, partial_name, Leftover};

/// A folder being written; see the module's documentation.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    lock: Option<OutputLock>,
    committed: bool,
}

impl StagedDir {
    /// Locks `target` (`DIR/NAME`; `DIR` is created if missing), recovers or
    /// cleans what a killed writer left, and creates the empty staging folder.
    pub fn create(target: &Path) -> Result<Self, IoError> {
        if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| IoError::write(dir, &e))?;
        }
        let lock = OutputLock::acquire(target)?;
        Self::create_locked(target, Some(lock))
    }

    /// [`StagedDir::create`] for a folder inside an output whose lock the caller
    /// holds (`OUT/<scenario>/plan` under the lock of `OUT/<scenario>`).
    pub fn create_under(target: &Path, _held: &OutputLock) -> Result<Self, IoError> {
        if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| IoError::write(dir, &e))?;
        }
        Self::create_locked(target, None)
    }

    fn create_locked(target: &Path, lock: Option<OutputLock>) -> Result<Self, IoError> {
        recover(target)?;
        let name = file_name(target);
        let staging = target.with_file_name(partial_name(&name));
        std::fs::create_dir(&staging).map_err(|e| IoError::write(target, &e))?;
        Ok(Self { target: target.to_path_buf(), staging, lock, committed: false })
    }

    /// Where to write.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder it will replace.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The output's lock (None for a folder inside another locked output).
    #[must_use]
    pub fn lock(&self) -> Option<&OutputLock> {
        self.lock.as_ref()
    }

    /// Syncs what was written and swaps it into place, then deletes the
    /// earlier output.
    pub fn commit(mut self) -> Result<(), IoError> {
        sync_tree(&self.staging)?;
        let target = self.target.clone();
        let write = |e: &std::io::Error| IoError::write(&target, e);
        if std::fs::symlink_metadata(&self.target).is_ok() {
            match renameat_with(CWD, &self.staging, CWD, &self.target, RenameFlags::EXCHANGE) {
                Ok(()) => {
                    self.committed = true;
                    sync_parent(&self.target);
                    // the staging name now holds the earlier output
                    remove_any(&self.staging).map_err(|e| write(&e))?;
                }
                Err(rustix::io::Errno::INVAL | rustix::io::Errno::NOSYS | rustix::io::Errno::OPNOTSUPP) => {
                    let old = self.target.with_file_name(old_name(&file_name(&self.target)));
                    std::fs::rename(&self.target, &old).map_err(|e| write(&e))?;
                    std::fs::rename(&self.staging, &self.target).map_err(|e| write(&e))?;
                    self.committed = true;
                    sync_parent(&self.target);
                    remove_any(&old).map_err(|e| write(&e))?;
                }
                Err(e) => return Err(write(&e.into())),
            }
        } else {
            std::fs::rename(&self.staging, &self.target).map_err(|e| write(&e))?;
            self.committed = true;
            sync_parent(&self.target);
        }
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().to_string())
}

/// What a killed writer of `target` left: an earlier output set aside is moved
/// back when `target` is missing (else deleted); partial outputs are deleted.
fn recover(target: &Path) -> Result<(), IoError> {
    let Some(dir) = target.parent() else { return Ok(()) };
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    let name = file_name(target);
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    let mut found: Vec<(PathBuf, Leftover)> = entries
        .filter_map(Result::ok)
        .filter_map(|e| leftover(&e.file_name().to_string_lossy(), &name).map(|l| (e.path(), l)))
        .collect();
    found.sort_by(|a, b| a.0.cmp(&b.0));
    for (path, kind) in found {
        let removed = match kind {
            Leftover::Old if std::fs::symlink_metadata(target).is_err() => std::fs::rename(&path, target),
            _ => remove_any(&path),
        };
        removed.map_err(|e| IoError::write(&path, &e))?;
    }
    Ok(())
}

fn remove_any(path: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
        Ok(_) => std::fs::remove_file(path),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

/// Syncs every file under `dir` and the folders themselves.
fn sync_tree(dir: &Path) -> Result<(), IoError> {
    let entries = std::fs::read_dir(dir).map_err(|e| IoError::write(dir, &e))?;
    for entry in entries {
        let entry = entry.map_err(|e| IoError::write(dir, &e))?;
        let path = entry.path();
        let kind = entry.file_type().map_err(|e| IoError::write(&path, &e))?;
        if kind.is_dir() {
            sync_tree(&path)?;
        } else if kind.is_file() {
            std::fs::File::open(&path).and_then(|f| f.sync_all()).map_err(|e| IoError::write(&path, &e))?;
        }
    }
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("grasp-io-dir-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_staged_folder_replaces_the_earlier_one_whole() {
        let d = scratch("swap");
        let target = d.join("box");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("old.txt"), "old").unwrap();
        let staged = StagedDir::create(&target).unwrap();
        std::fs::write(staged.path().join("new.txt"), "new").unwrap();
        assert_eq!(names(&target), ["old.txt"]);
        staged.commit().unwrap();
        assert_eq!(names(&target), ["new.txt"]);
        assert_eq!(names(&d), [crate::lock::LOCK_FILE_NAME, "box"]);
        // dropped without a commit: nothing changes
        let staged = StagedDir::create(&target).unwrap();
        std::fs::write(staged.path().join("lost.txt"), "x").unwrap();
        drop(staged);
        assert_eq!(names(&target), ["new.txt"]);
        assert_eq!(names(&d), [crate::lock::LOCK_FILE_NAME, "box"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_killed_writers_leftovers_are_recovered_or_cleaned() {
        let d = scratch("recover");
        let target = d.join("box");
        // killed between the fallback's two renames: the earlier output is set aside
        std::fs::create_dir(d.join(".box.old-4242")).unwrap();
        std::fs::write(d.join(".box.old-4242/results.json"), "old").unwrap();
        std::fs::create_dir(d.join(".box.partial-4243")).unwrap();
        std::fs::create_dir(d.join(".box.partial")).unwrap();
        std::fs::create_dir(d.join("box2")).unwrap();
        let staged = StagedDir::create(&target).unwrap();
        assert_eq!(std::fs::read_to_string(target.join("results.json")).unwrap(), "old");
        let staging = staged.path().file_name().unwrap().to_string_lossy().to_string();
        assert_eq!(names(&d), [staging, crate::lock::LOCK_FILE_NAME.to_string(), "box".into(), "box2".into()]);
        drop(staged);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
