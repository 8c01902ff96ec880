//! Raw triangle lists — any f32 bit patterns — straight into `pipeline::draw` (see
//! [`harness::triangles`] for the input layout and what is checked).
#![no_main]

#[path = "../harness.rs"]
mod harness;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| harness::triangles(data, false));
