//! Outputs written whole or not at all, and standard streams that fail cleanly.
//!
//! - [`AtomicFile`] and [`write_file`]: a file appears under its name only
//!   complete (written beside it as `.<name>.partial-<pid>`, synced, renamed).
//! - [`StagedDir`]: an output folder written under a staging name and swapped
//!   with the earlier one in one step, the earlier one deleted only after; a
//!   killed writer's leftovers are recovered or cleaned by the next writer.
//! - [`OutputLock`]: one writer per output; a second fails at once naming the
//!   first's pid.
//! - [`outln!`], [`errln!`]: printing that returns an error instead of
//!   panicking (a closed pipe is [`IoError::BrokenPipe`]).
//! - [`IoError`]: every failure names the file and says its cause once
//!   ("disk full while writing out/drawer/run.rrd").
//!
//! ```
//! use grasp_io::{write_file, StagedDir};
//! let out = std::env::temp_dir().join(format!("grasp-io-doc-{}", std::process::id()));
//! let staged = StagedDir::create(&out.join("drawer"))?;
//! write_file(&staged.path().join("results.json"), b"{}")?;
//! staged.commit()?; // out/drawer now holds results.json, the earlier out/drawer is gone
//! assert!(out.join("drawer/results.json").is_file());
//! # std::fs::remove_dir_all(&out).unwrap();
//! # Ok::<(), grasp_io::IoError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod file;
mod folder;
mod lock;
mod names;
pub mod stdio;

pub use error::{reading, writing, IoError};
pub use file::{display_path, partial_path, write_file, write_via, AtomicFile};
pub use folder::StagedDir;
pub use lock::{OutputLock, LOCK_FILE_NAME};
pub use names::partial_name;
