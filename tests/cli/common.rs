//! What every end-to-end test module shares.

use std::path::PathBuf;

/// The repository's root (the tests run the binary from there).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}
