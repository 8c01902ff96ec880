//! glTF / GLB bytes → scene → a 32×32 render at every shading frequency (see
//! [`harness::gltf`]).
#![no_main]

#[path = "../harness.rs"]
mod harness;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| harness::gltf(data));
