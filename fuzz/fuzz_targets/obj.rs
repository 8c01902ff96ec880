//! OBJ (+ MTL) bytes → mesh → the common scene → a 32×32 render at every shading frequency
//! (see [`harness::obj`] for the input layout).
#![no_main]

#[path = "../harness.rs"]
mod harness;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| harness::obj(data));
