//! The integration tests, one file a module, built as one binary: each integration-test file
//! is a crate of its own, and every crate instantiates and optimises the pipeline's generic
//! code for its shaders again (on a 2-core host each took 12–155 s of `cargo test --release`,
//! ten of them 551 s, about half the build's compile time; one binary takes 197 s).
//! `tests/simd.rs` stays apart: it changes the process-wide SIMD level. `tests/wasm.rs` runs
//! in the browser through web/wasm-tests.

mod common;

mod antialias;

mod cli;
mod coverage;
mod depth;
mod draws;
mod failures;
mod figures;
mod gltf;
mod illumination;
mod interpolation;
mod obj;
mod props;
mod regressions;
mod sweep;
mod textures;
