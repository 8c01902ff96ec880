//! Nothing here: the tests are `tests/wasm.rs` of the repository root (see Cargo.toml).
