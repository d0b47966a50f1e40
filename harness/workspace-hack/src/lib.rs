//! No code: this crate exists for its `Cargo.toml`, which `cargo hakari
//! generate` writes from `.config/hakari.toml`. It lists every dependency
//! whose features differ between building the binary alone and building the
//! whole workspace with its tests, with the union of those features; the
//! binary depends on it, so `cargo build --release` and `cargo test --release
//! --workspace` compile each dependency once, with one feature set
//! (ARCHITECTURE.md, pitfalls). Regenerate it after a dependency changes.
