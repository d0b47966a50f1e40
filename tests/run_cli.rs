//! End-to-end tests of the harness binary.
