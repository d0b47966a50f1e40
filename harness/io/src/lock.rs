//! One writer per output: an exclusive lock on `DIR/NAME`, taken before
//! anything of `DIR/NAME` is touched and held until the writer is done (the
//! OS releases it when the process ends, however it ends).
//!
//! The locks of one folder are byte ranges of one file, `DIR/.harness.lock`
//! (POSIX record locks, `fcntl(F_SETLK)`): output `NAME` is the byte at an
//! offset hashed from its name. A process holds one descriptor per folder
//! whatever the number of outputs it locks there (a sweep over thousands of
//! scenario files runs under a small open-file limit), the file stays empty,
//! and a second writer learns the holder's pid from `F_GETLK`. Record locks
//! belong to the process, not the descriptor: the descriptor is opened once
//! per folder and never closed while a lock of it is held, and two locks of
//! one output within the process are refused here.

use std::collections::{HashMap, HashSet};
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use nix::fcntl::{fcntl, FcntlArg};
use nix::libc;

use crate::error::IoError;

/// The file of a folder's locks.
pub const LOCK_FILE_NAME: &str = ".harness.lock";

/// The lock of one output (a folder or a file). A second process asking for
/// it fails at once with [`IoError::Busy`] naming the holder's pid.
#[derive(Debug)]
pub struct OutputLock {
    target: PathBuf,
    folder: PathBuf,
    offset: i64,
    file: Arc<File>,
}

/// This process's lock files (one descriptor a folder) and the outputs it holds.
#[derive(Default)]
struct Held {
    files: HashMap<PathBuf, Arc<File>>,
    outputs: HashSet<(PathBuf, i64)>,
}

static HELD: Mutex<Option<Held>> = Mutex::new(None);

/// The byte of output `name` in its folder's lock file (FNV-1a, 62 bits:
/// two names sharing a byte would only make one wait for the other).
fn offset_of(name: &str) -> i64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    i64::try_from(h >> 2).unwrap_or(0)
}

fn record(kind: libc::c_short, offset: i64) -> libc::flock {
    libc::flock { l_type: kind, l_whence: libc::SEEK_SET as libc::c_short, l_start: offset, l_len: 1, l_pid: 0 }
}

/// The pid of the process holding `offset` of `file`, if one does.
fn holder(file: &File, offset: i64) -> Option<u32> {
    let mut probe = record(libc::F_WRLCK as libc::c_short, offset);
    fcntl(file, FcntlArg::F_GETLK(&mut probe)).ok()?;
    (probe.l_type != libc::F_UNLCK as libc::c_short).then(|| u32::try_from(probe.l_pid).ok()).flatten()
}

impl OutputLock {
    /// Locks the output `target` (`DIR/NAME`) without waiting.
    pub fn acquire(target: &Path) -> Result<Self, IoError> {
        let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().to_string());
        let folder = target.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let offset = offset_of(&name);
        let busy = |pid| IoError::Busy { path: target.to_path_buf(), pid };
        let mut guard = HELD.lock().unwrap_or_else(PoisonError::into_inner);
        let held = guard.get_or_insert_with(Held::default);
        if held.outputs.contains(&(folder.clone(), offset)) {
            return Err(busy(Some(std::process::id())));
        }
        let file = match held.files.get(&folder) {
            Some(f) => Arc::clone(f),
            None => {
                let path = folder.join(LOCK_FILE_NAME);
                let f = OpenOptions::new()
                    .read(true)
                    .write(true)
                    .create(true)
                    .truncate(false)
                    .open(&path)
                    .map_err(|e| IoError::write(&path, &e))?;
                let f = Arc::new(f);
                held.files.insert(folder.clone(), Arc::clone(&f));
                f
            }
        };
        match fcntl(&*file, FcntlArg::F_SETLK(&record(libc::F_WRLCK as libc::c_short, offset))) {
            Ok(_) => {}
            Err(nix::errno::Errno::EACCES | nix::errno::Errno::EAGAIN) => return Err(busy(holder(&file, offset))),
            Err(e) => return Err(IoError::write(&folder.join(LOCK_FILE_NAME), &std::io::Error::from(e))),
        }
        held.outputs.insert((folder.clone(), offset));
        Ok(Self { target: target.to_path_buf(), folder, offset, file })
    }

    /// The output this lock guards.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let mut guard = HELD.lock().unwrap_or_else(PoisonError::into_inner);
        let _ = fcntl(&*self.file, FcntlArg::F_SETLK(&record(libc::F_UNLCK as libc::c_short, self.offset)));
        if let Some(held) = guard.as_mut() {
            held.outputs.remove(&(self.folder.clone(), self.offset));
            // the folder's descriptor closes once none of its locks is held
            // (closing it earlier would release them all: they are the process's)
            if !held.outputs.iter().any(|(f, _)| *f == self.folder) {
                held.files.remove(&self.folder);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_of_one_output_fails_at_once_naming_the_holder() {
        let d = std::env::temp_dir().join(format!("grasp-io-lock-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let target = d.join("drawer");
        let held = OutputLock::acquire(&target).unwrap();
        // within one process too
        match OutputLock::acquire(&target) {
            Err(IoError::Busy { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("{other:?}"),
        }
        // another output of the folder is free, through the same descriptor
        let other = OutputLock::acquire(&d.join("knob")).unwrap();
        drop(held);
        let again = OutputLock::acquire(&target).unwrap();
        drop((other, again));
        let names: Vec<String> =
            std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
        assert_eq!(names, [LOCK_FILE_NAME]);
        assert_eq!(std::fs::metadata(d.join(LOCK_FILE_NAME)).unwrap().len(), 0);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn names_hash_to_distinct_bytes() {
        let names = ["drawer", "drawer_00", "drawer_01", "knob", "door_handle", "plan", "a", "b"];
        let offsets: HashSet<i64> = names.iter().map(|n| offset_of(n)).collect();
        assert_eq!(offsets.len(), names.len());
        assert!(offsets.iter().all(|o| *o >= 0));
    }
}
