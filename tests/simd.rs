//! The AVX2 and AVX-512 clones of the hot loops give the same pixels as the baseline build's code.

use illume::internals::simd::{set_level, Level};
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

/// The only test in this binary (its own, not `tests/main.rs`'s) and the only one that changes the
/// process-wide level, so nothing flips it between the renders. Every level the CPU has (AVX2; AVX2 compiled with AVX-512VL) against the
/// baseline.
#[test]
fn every_instruction_set_renders_the_baseline_pixels() {
    let best = set_level(Level::Avx512);
    if best == Level::Baseline {
        eprintln!("no AVX2 on this CPU: nothing to compare");
        return;
    }
    let scenes = [Scene::showcase()];
    for scene in &scenes {
        for f in Frequency::ALL {
            set_level(Level::Baseline);
            let base = bits(scene, f);
            for level in [Level::Avx2, Level::Avx512] {
                if set_level(level) != level {
                    eprintln!("{level:?}: not on this CPU");
                    continue;
                }
                let fast = bits(scene, f);
                assert!(
                    fast == base,
                    "{f:?}: {level:?} pixels differ from the baseline"
                );
            }
        }
    }
    set_level(best);
}
