//! The AVX2 clones of the hot loops give the same pixels as the baseline build's code.

use illume::simd::{set_level, Level};
use illume::{render, Frequency, RenderOptions, Scene};

fn bits(scene: &Scene, f: Frequency) -> Vec<u32> {
    let o = RenderOptions {
        width: 320,
        height: 200,
        shading: Some(f),
        ..RenderOptions::default()
    };
    let img = render(scene, &o).unwrap();
    img.pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

/// The only test in this binary that changes the level, so nothing else flips it between
/// the two renders.
#[test]
fn avx2_and_baseline_render_identical_pixels() {
    if set_level(Level::Avx2) != Level::Avx2 {
        eprintln!("no AVX2 on this CPU: nothing to compare");
        return;
    }
    let scenes = [Scene::showcase()];
    for scene in &scenes {
        for f in Frequency::ALL {
            set_level(Level::Avx2);
            let fast = bits(scene, f);
            set_level(Level::Baseline);
            let base = bits(scene, f);
            assert!(fast == base, "{f:?}: AVX2 pixels differ from the baseline");
        }
    }
    set_level(Level::Avx2);
}
