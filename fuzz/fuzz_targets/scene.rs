//! Scene TOML text → `scene::file::parse` → a 32×32 render.
//!
//! Inputs that could name a file on the fuzzing host (`mesh = ...`, or a key spelled with
//! `\u` escapes) are skipped: OBJ parsing has its own target, and reading arbitrary host files
//! (devices, huge files) would measure the host, not illume. Scenes above 200k triangles are
//! parsed (so the memory budget is exercised) but not rendered, to keep executions fast.
#![no_main]

use std::path::Path;

use illume::RenderOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if text.contains("mesh") || text.contains("\\u") || text.contains("\\U") {
        return;
    }
    let Ok(scene) = illume::internals::scene::file::parse(text, Path::new("/nonexistent-fuzz/scene.toml"))
    else {
        return;
    };
    let tris: usize = scene.objects.iter().map(|o| o.mesh.triangle_count()).sum();
    if tris > 200_000 {
        return;
    }
    let opts = RenderOptions {
        width: 32,
        height: 32,
        ..Default::default()
    };
    if let Ok(img) = illume::render(&scene, &opts) {
        assert_eq!(img.pixels.len(), 32 * 32);
    }
});
