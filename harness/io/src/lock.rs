//! One writer per output: an exclusive lock on `DIR/.NAME.lock`, taken before
//! anything of `DIR/NAME` is touched and held until the writer is done (the
//! OS releases it when the process ends, however it ends).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::IoError;
use crate::names::lock_name;

/// The lock of one output (a folder or a file). A second process asking for
/// it fails at once with [`IoError::Busy`] naming the holder's pid.
#[derive(Debug)]
pub struct OutputLock {
    target: PathBuf,
    _file: File,
}

impl OutputLock {
    /// Locks the output `target` (`DIR/NAME`): creates `DIR/.NAME.lock` if
    /// needed and takes its exclusive lock without waiting.
    pub fn acquire(target: &Path) -> Result<Self, IoError> {
        let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().to_string());
        let path = target.with_file_name(lock_name(&name));
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| IoError::write(&path, &e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(IoError::Busy { path: target.to_path_buf(), pid: text.trim().parse().ok() });
            }
            Err(TryLockError::Error(e)) => return Err(IoError::write(&path, &e)),
        }
        // the holder's pid, for the message a second writer prints
        let _ = file.set_len(0);
        let _ = file.seek(SeekFrom::Start(0));
        let _ = write!(file, "{}", std::process::id());
        let _ = file.flush();
        Ok(Self { target: target.to_path_buf(), _file: file })
    }

    /// The output this lock guards.
    #[must_use]
    pub fn target(&self) -> &Path {
        &self.target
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
        // a second open file description of the lock file conflicts even within one process
        match OutputLock::acquire(&target) {
            Err(IoError::Busy { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("{other:?}"),
        }
        drop(held);
        OutputLock::acquire(&target).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}
