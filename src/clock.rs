//! The wall-clock time source for frame statistics: std's `Instant`, or `performance.now()`
//! on wasm, where `std::time::Instant::now` panics.

#[cfg(not(target_arch = "wasm32"))]
pub use std::time::Instant;
#[cfg(target_arch = "wasm32")]
pub use web_time::Instant;
