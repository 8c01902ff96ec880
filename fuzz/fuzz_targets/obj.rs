//! OBJ (+ MTL) bytes → mesh → the common scene → a 32×32 render at every shading frequency.
//!
//! Input layout: the OBJ text, optionally followed by `\n#MTL\n` and the bytes every
//! `mtllib` resolves to (no separator: every `mtllib` is a missing file). The first byte's
//! low bit asks for flat normals. Any outcome but a panic, a hang or a wrong-sized image is fine.
#![no_main]

use std::path::Path;

use illume::{Frequency, RenderOptions, Scene};
use libfuzzer_sys::fuzz_target;

const SEP: &[u8] = b"\n#MTL\n";

fuzz_target!(|data: &[u8]| {
    let (obj, mtl) = match data.windows(SEP.len()).position(|w| w == SEP) {
        Some(i) => (&data[..i], Some(&data[i + SEP.len()..])),
        None => (data, None),
    };
    let flat = data.first().is_some_and(|b| b & 1 == 1);
    let loaded = illume::scene::obj::load_obj_bytes(Path::new("fuzz.obj"), obj, flat, |_| {
        mtl.map(<[u8]>::to_vec)
            .ok_or_else(|| "no MTL in this input".to_string())
    });
    let Ok(objects) = loaded else { return };
    let Ok(scene) = Scene::around(objects) else {
        return;
    };
    for f in Frequency::ALL {
        let opts = RenderOptions {
            width: 32,
            height: 32,
            shading: Some(f),
            ..Default::default()
        };
        if let Ok(img) = illume::render(&scene, &opts) {
            assert_eq!(img.pixels.len(), 32 * 32);
            assert_eq!(img.to_rgb8(false).len(), 32 * 32 * 3);
        }
    }
});
