//! The crate's one error type.

/// What can go wrong writing or reading a log.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A file could not be read, written or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// An output file could not be written (names it, says the cause once).
    // its own message (not transparent): the file error stays in the error's
    // chain, where the binary finds it however deep it is wrapped
    #[error("{0}")]
    Write(#[from] grasp_io::IoError),
    /// The mcap crate refused to write.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be encoded.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The record is inconsistent (for example a case naming a missing variant).
    #[error("invalid record: {message}")]
    Invalid {
        /// What is wrong.
        message: String,
    },
    /// The file is not an MCAP file (it does not start with the MCAP magic).
    #[error("{path}: not an MCAP file")]
    NotMcap {
        /// The file.
        path: String,
    },
    /// The file is shorter than the MCAP magic (8 bytes): no MCAP file, not
    /// even a damaged one.
    #[error("{path}: not an MCAP file ({bytes} bytes: an MCAP file starts with an 8-byte magic)")]
    TooShort {
        /// The file.
        path: String,
        /// Its length.
        bytes: usize,
    },
    /// Nothing of the run could be recovered (not an MCAP file, or its `/scenario` message is lost).
    #[error("{path}: unreadable log: {message}")]
    Unreadable {
        /// The file.
        path: String,
        /// What was found.
        message: String,
    },
}
