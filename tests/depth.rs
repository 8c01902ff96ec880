//! Depth and determinism: the nearer fragment wins in any draw order, pixels are
//! bit-identical for any thread count, and dropping the last draw's depth changes no pixel.

use glam::{Vec3, Vec4};
use illume::raster::{draw, DrawBuffers, DrawCall, Framebuffer, RasterState};

use crate::common;
use common::Flat;

#[test]
fn nearer_fragment_wins_regardless_of_draw_order() {
    let (w, h) = (64, 64);
    // Two overlapping quads: red at z 0.3, green at z 0.6 (nearer = smaller z).
    let quad = |z: f32, x0: f32| {
        [
            Vec4::new(x0, -0.5, z, 1.0),
            Vec4::new(x0 + 1.0, -0.5, z, 1.0),
            Vec4::new(x0 + 1.0, 0.5, z, 1.0),
            Vec4::new(x0, 0.5, z, 1.0),
        ]
    };
    for order in [[0usize, 1], [1, 0]] {
        let mut fb = Framebuffer::new(w, h).unwrap();
        let items = [(quad(0.3, -0.7), Vec3::X), (quad(0.6, -0.3), Vec3::Y)];
        for &k in &order {
            let (clip, color) = &items[k];
            let s = Flat {
                clip,
                value: *color,
            };
            draw(
                &mut DrawBuffers::new(),
                &mut fb,
                &s,
                &DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(RasterState::default()),
            );
        }
        // Pixel centre in the overlap, x_ndc in (−0.3, 0.3).
        for x in 24..40 {
            assert_eq!(fb.pixel(x, 32), Vec3::X, "order {order:?} x {x}");
        }
        assert_eq!(fb.pixel(50, 32), Vec3::Y);
        assert_eq!(fb.pixel(12, 32), Vec3::X);
    }
}

#[test]
fn pixels_are_bit_identical_for_any_thread_count() {
    let scene = illume::Scene::showcase();
    let opts = illume::RenderOptions {
        width: 333,
        height: 177,
        ..Default::default()
    };
    let mut images = Vec::new();
    for threads in [1, 2, 3, 8] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for f in illume::Frequency::ALL {
            let o = illume::RenderOptions {
                shading: Some(f),
                ..opts
            };
            let img = pool.install(|| illume::render(&scene, &o)).unwrap();
            let bits: Vec<u32> = img
                .pixels
                .iter()
                .flat_map(|p| p.to_array().map(f32::to_bits))
                .collect();
            images.push((threads, f, bits));
        }
    }
    for (t, f, bits) in &images {
        let (_, _, first) = images.iter().find(|(_, g, _)| g == f).unwrap();
        assert!(
            bits == first,
            "{f:?} with {t} threads differs from 1 thread"
        );
    }
}

/// `keep_depth: false` (the CLI's setting) changes no pixel and no coverage: the showcase's
/// three objects are one-segment draws, and only the last one (the floor) leaves its depth
/// out of the framebuffer — the sphere's and cube's are still tested against. Frames
/// after the first, whose tiles start from a discarded depth, match too, on 1 and 2 threads.
#[test]
fn discarding_the_last_draws_depth_changes_no_pixel() {
    let scene = illume::Scene::showcase();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for f in illume::Frequency::ALL {
            let frame = |keep_depth: bool| {
                let o = illume::RenderOptions {
                    width: 333,
                    height: 177,
                    shading: Some(f),
                    keep_depth,
                    ..Default::default()
                };
                pool.install(|| {
                    let mut r = illume::Renderer::new(&scene, &o).unwrap();
                    let mut out = Vec::new();
                    for _ in 0..2 {
                        r.frame();
                        let bits: Vec<u32> = (r.image().pixels.iter())
                            .flat_map(|p| p.to_array().map(f32::to_bits))
                            .collect();
                        out.push((bits, r.coverage()));
                    }
                    let fb = r.framebuffer();
                    let nan = (0..fb.height())
                        .flat_map(|y| (0..fb.width()).map(move |x| (x, y)))
                        .filter(|&(x, y)| fb.depth_at(x, y).is_nan())
                        .count();
                    (out, nan)
                })
            };
            let ((kept, no_nan), (dropped, nan)) = (frame(true), frame(false));
            assert!(
                kept[0] == dropped[0] && kept[1] == dropped[1],
                "{f:?}, {threads} t"
            );
            assert_eq!(kept[0], kept[1]);
            assert!(kept[0].1.iter().any(|&c| c), "something is drawn");
            assert_eq!(no_nan, 0);
            // Per-vertex and flat stream their tiles, per-fragment (deferred) colours in place
            // with the depth in a cached copy: either way the floor's rows lose their depth.
            assert!(nan > 0, "{f:?}: the floor's depth was dropped");
        }
    }
}
