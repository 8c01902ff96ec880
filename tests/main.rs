//! The integration tests, one file a module, built as one binary: each integration-test file
//! is a crate of its own, and every crate instantiates and optimises the pipeline's generic
//! code for its shaders again (one file took ~30 s in `cargo test --release` on a 2-core
//! host, ten of them most of the build). `tests/simd.rs` stays apart: it changes the
//! process-wide SIMD level. `tests/wasm.rs` runs in the browser through web/wasm-tests.

mod common;

mod cli;
mod failures;
mod figures;
mod illumination;
mod obj;
mod props;
mod raster;
mod regressions;
mod sweep;
