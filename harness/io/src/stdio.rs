//! Standard output and standard error, checked: `println!` panics when a
//! write fails ("failed printing to stdout"). Here a closed pipe is
//! [`IoError::BrokenPipe`] (the binary exits 141, quietly) and every other
//! failure an [`IoError::Stream`] (exit 3, one line).

use std::fmt;
use std::io::{self, Write};

use crate::error::IoError;

/// The error of a failed write to `stream`.
#[must_use]
pub fn stream_error(stream: &'static str, e: &io::Error) -> IoError {
    if e.kind() == io::ErrorKind::BrokenPipe {
        IoError::BrokenPipe
    } else {
        let message = e.to_string();
        let message = message.find(" (os error ").map_or(message.clone(), |i| message[..i].to_string());
        IoError::Stream { stream, kind: e.kind(), message }
    }
}

/// Writes to standard output (what [`crate::outln!`] calls).
pub fn write_stdout(args: fmt::Arguments<'_>) -> Result<(), IoError> {
    let mut out = io::stdout().lock();
    out.write_fmt(args).map_err(|e| stream_error("standard output", &e))
}

/// Writes to standard error (what [`crate::errln!`] calls).
pub fn write_stderr(args: fmt::Arguments<'_>) -> Result<(), IoError> {
    let mut err = io::stderr().lock();
    err.write_fmt(args).map_err(|e| stream_error("standard error", &e))
}

/// Flushes standard output (before the process exits: what is still
/// buffered would otherwise be lost without an error).
pub fn flush_stdout() -> Result<(), IoError> {
    io::stdout().lock().flush().map_err(|e| stream_error("standard output", &e))
}

/// A writer onto standard output for printers that take `impl Write`; map
/// its errors with [`stream_error`]`("standard output", ..)`.
pub fn stdout() -> io::StdoutLock<'static> {
    io::stdout().lock()
}

/// `println!` that returns `Result<(), grasp_io::IoError>` instead of panicking.
#[macro_export]
macro_rules! outln {
    () => { $crate::stdio::write_stdout(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::stdio::write_stdout(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` that returns `Result<(), grasp_io::IoError>`.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::stdio::write_stdout(format_args!($($arg)*)) };
}

/// `eprintln!` that returns `Result<(), grasp_io::IoError>`.
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => { $crate::stdio::write_stderr(format_args!("{}\n", format_args!($($arg)*))) };
}
