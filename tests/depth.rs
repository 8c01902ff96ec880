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

/// Keeps the fragments of even pixel columns only, from an interpolated varying that is the
/// pixel's x in pixels (exactly `k + ½` at column `k`'s centres, up to rounding far from an
/// integer), and gives them one colour.
struct EvenColumns<'a> {
    clip: &'a [Vec4],
    width: u32,
    value: Vec3,
}

impl illume::Shader for EvenColumns<'_> {
    type Varyings = f32;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, f32) {
        let c = self.clip[i as usize];
        (c, (c.x / c.w + 1.0) * 0.5 * self.width as f32)
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, _: &f32, _: &()) -> Vec3 {
        self.value
    }
    fn cuts(&self) -> bool {
        true
    }
    fn keep<A: illume::raster::Isa>(
        &self,
        _: A,
        v: illume::raster::Lanes<'_, f32>,
        _: &(),
        mask: u8,
    ) -> u8 {
        (0..8).fold(0, |m, i| {
            let even = (v.get(i).floor() as i64).rem_euclid(2) == 0;
            m | ((mask >> i & 1 != 0 && even) as u8) << i
        })
    }
}

/// A cut fragment leaves colour and depth as they were, so the farther surface shows through
/// and keeps its depth: a green far quad, then a red near one whose shader keeps only even
/// columns, drawn as one large quad (the stepped-plane path), as 4 × 4-pixel quads (the small
/// triangle path) and as one-sample triangles (the single-fragment path).
#[test]
fn cut_fragments_leave_depth_and_colour_behind() {
    let (w, h) = (64u32, 64u32);
    let px = |x: f32, y: f32, z: f32| {
        Vec4::new(2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32, z, 1.0)
    };
    let far: Vec<Vec4> = [(0.0, 0.0), (64.0, 0.0), (64.0, 64.0), (0.0, 64.0)]
        .map(|(x, y)| px(x, y, 0.6))
        .to_vec();
    type Tris = (Vec<Vec4>, Vec<[u32; 3]>);
    let quads = |step: f32| -> Tris {
        let (mut v, mut t) = (Vec::new(), Vec::new());
        let n = (48.0 / step) as u32;
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (8.0 + j as f32 * step, 8.0 + i as f32 * step);
                let b = v.len() as u32;
                v.extend(
                    [(x, y), (x + step, y), (x + step, y + step), (x, y + step)]
                        .map(|(x, y)| px(x, y, 0.3)),
                );
                t.extend([[b, b + 2, b + 1], [b, b + 3, b + 2]]);
            }
        }
        (v, t)
    };
    let samples = || -> Tris {
        let (mut v, mut t) = (Vec::new(), Vec::new());
        for y in 8..56 {
            for x in 8..56 {
                let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
                let b = v.len() as u32;
                v.extend(
                    [(cx - 0.25, cy - 0.25), (cx + 0.25, cy), (cx, cy + 0.25)]
                        .map(|(x, y)| px(x, y, 0.3)),
                );
                t.push([b, b + 2, b + 1]);
            }
        }
        (v, t)
    };
    for (what, (near, tris)) in [
        ("one quad", quads(48.0)),
        ("4x4 quads", quads(4.0)),
        ("one-sample triangles", samples()),
    ] {
        let mut fb = Framebuffer::new(w, h).unwrap();
        let state = RasterState {
            cull: illume::CullMode::None,
            ..RasterState::default()
        };
        let green = Flat {
            clip: &far,
            value: Vec3::Y,
        };
        let call = DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(state);
        draw(&mut DrawBuffers::new(), &mut fb, &green, &call);
        let red = EvenColumns {
            clip: &near,
            width: w,
            value: Vec3::X,
        };
        let call = DrawCall::new(near.len(), &tris).with_state(state);
        draw(&mut DrawBuffers::new(), &mut fb, &red, &call);
        for y in 8..56 {
            for x in 8..56 {
                let (want, z) = if x % 2 == 0 {
                    (Vec3::X, 0.3)
                } else {
                    (Vec3::Y, 0.6)
                };
                assert_eq!(fb.pixel(x, y), want, "{what}: ({x}, {y})");
                assert!((fb.depth_at(x, y) - z).abs() < 1e-6, "{what}: ({x}, {y})");
            }
        }
        assert_eq!(fb.pixel(4, 30), Vec3::Y, "{what}");
    }
}
