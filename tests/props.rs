//! Property tests (proptest) of the rasterizer's invariants on random input:
//!
//! | property | cases |
//! |---|---|
//! | coverage = the exact integer top-left reference, random triangles | 256 |
//! | random jittered meshes are watertight: no pixel twice, none missed | 64 |
//! | the same bits for 1, 2 and 5 threads | 24 |
//! | depth order independent of draw order | 64 |
//! | clipped and unclipped renders agree on the visible region | 128 |
//! | a triangle through or next to the eye covers no pixel twice | 512 |
//! | a cube around the eye covers every pixel exactly once | 48 |
//!
//! The counts are kept modest so the whole file runs in a few seconds in release mode.

use std::sync::OnceLock;

use glam::{Vec3, Vec4};
use illume::raster::{draw, Blend, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::Shader;
use proptest::prelude::*;

use crate::common::{counts, reference_covered, to_clip};

/// Clip-space positions with a `Vec3` varying per vertex; the fragment colour is the
/// interpolated varying.
struct Var<'a> {
    clip: &'a [Vec4],
    var: &'a [Vec3],
}

impl Shader for Var<'_> {
    type Varyings = Vec3;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, Vec3) {
        (self.clip[i as usize], self.var[i as usize])
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, v: &Vec3, _: &()) -> Vec3 {
        *v
    }
}

fn render(
    w: u32,
    h: u32,
    clip: &[Vec4],
    var: &[Vec3],
    idx: &[[u32; 3]],
    state: &RasterState,
) -> Framebuffer {
    let mut fb = Framebuffer::new(w, h).unwrap();
    fb.clear(Vec3::splat(-1.0));
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &Var { clip, var },
        &DrawCall::new(clip.len(), idx).with_state(*state),
    );
    fb
}

const DEPTH: RasterState = RasterState {
    cull: CullMode::None,
    depth_test: true,
    depth_write: true,
    blend: Blend::Replace,
    keep_depth: true,
};

/// A point on the 1/256 sub-pixel grid, or (to provoke ties with pixel centres and edges) on
/// the half-pixel lattice, in pixel coordinates within [lo, hi).
fn point(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 2]> {
    let grid = ((lo * 256.0) as i64)..((hi * 256.0) as i64);
    let lattice = ((lo * 2.0) as i64)..((hi * 2.0) as i64);
    prop_oneof![
        (grid.clone(), grid).prop_map(|(x, y)| [x as f64 / 256.0, y as f64 / 256.0]),
        (lattice.clone(), lattice).prop_map(|(x, y)| [x as f64 / 2.0, y as f64 / 2.0]),
    ]
}

fn pool(n: usize) -> &'static rayon::ThreadPool {
    static POOLS: OnceLock<Vec<rayon::ThreadPool>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| {
        [1, 2, 5]
            .iter()
            .map(|&t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
            })
            .collect()
    });
    pools.iter().find(|p| p.current_num_threads() == n).unwrap()
}

/// A random clip-space vertex: x, y within ±1.5·w (some off-screen), z/w in (−0.3, 1.2) so
/// some cross the near or far plane, w in [0.2, 4) (perspective).
fn clip_vertex() -> impl Strategy<Value = Vec4> {
    (-1.5f32..1.5, -1.5f32..1.5, -0.3f32..1.2, 0.2f32..4.0)
        .prop_map(|(x, y, z, w)| Vec4::new(x * w, y * w, z * w, w))
}

/// Pixels (x, y) of a `w × h` framebuffer.
fn pixels(w: u32, h: u32) -> impl Iterator<Item = (u32, u32)> {
    (0..h).flat_map(move |y| (0..w).map(move |x| (x, y)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Every pixel of a 64×64 image is covered exactly when the integer reference says so.
    #[test]
    fn coverage_equals_exact_reference(a in point(-8.0, 72.0), b in point(-8.0, 72.0), c in point(-8.0, 72.0)) {
        let got = counts(&[[a, b, c]], 64, 64, CullMode::None);
        for (x, y) in pixels(64, 64) {
            let want = reference_covered([a, b, c], x, y) as u32;
            prop_assert_eq!(got[(y * 64 + x) as usize], want, "pixel ({}, {})", x, y);
        }
    }
}

/// A jittered grid over the rectangle [x0, x1] × [y0, y1] (pixel coordinates), each cell split
/// along a random diagonal, vertex order randomly rotated and reflected. Boundary vertices
/// only slide along the boundary, so the triangles tile the rectangle exactly.
#[derive(Debug, Clone)]
struct GridMesh {
    rect: [f64; 4],
    n: [usize; 2],
    jitter: Vec<(f64, f64)>,
    diag: Vec<bool>,
    order: Vec<u8>,
}

impl GridMesh {
    fn vertex(&self, i: usize, j: usize) -> [f64; 2] {
        let [x0, y0, x1, y1] = self.rect;
        let (cw, ch) = ((x1 - x0) / self.n[0] as f64, (y1 - y0) / self.n[1] as f64);
        let (jx, jy) = self.jitter[j * (self.n[0] + 1) + i];
        let jx = if i == 0 || i == self.n[0] { 0.0 } else { jx };
        let jy = if j == 0 || j == self.n[1] { 0.0 } else { jy };
        // Jitter below 0.2 of a cell keeps every triangle non-degenerate and unfolded; snap
        // to the 1/256 grid so neighbours see one vertex.
        let s = |v: f64| (v * 256.0).round() / 256.0;
        [
            s(x0 + (i as f64 + 0.2 * jx) * cw),
            s(y0 + (j as f64 + 0.2 * jy) * ch),
        ]
    }

    fn triangles(&self) -> Vec<[[f64; 2]; 3]> {
        let mut out = Vec::new();
        for j in 0..self.n[1] {
            for i in 0..self.n[0] {
                let k = j * self.n[0] + i;
                let (a, b, c, d) = (
                    self.vertex(i, j),
                    self.vertex(i + 1, j),
                    self.vertex(i + 1, j + 1),
                    self.vertex(i, j + 1),
                );
                let pair = if self.diag[k] {
                    [[a, b, c], [a, c, d]]
                } else {
                    [[a, b, d], [b, c, d]]
                };
                for (t, mut tri) in pair.into_iter().enumerate() {
                    let o = self.order[2 * k + t];
                    tri.rotate_left((o % 3) as usize);
                    if o >= 3 {
                        tri.swap(1, 2);
                    }
                    out.push(tri);
                }
            }
        }
        out
    }
}

fn grid_mesh() -> impl Strategy<Value = GridMesh> {
    (
        (-12.0f64..20.0, -12.0f64..20.0, 40.0f64..80.0, 40.0f64..80.0),
        (1usize..7, 1usize..7),
    )
        .prop_flat_map(|((x0, y0, x1, y1), (nx, ny))| {
            let verts = (nx + 1) * (ny + 1);
            (
                Just([x0, y0, x1, y1]),
                Just([nx, ny]),
                prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), verts),
                prop::collection::vec(any::<bool>(), nx * ny),
                prop::collection::vec(0u8..6, 2 * nx * ny),
            )
        })
        .prop_map(|(rect, n, jitter, diag, order)| GridMesh {
            // On the 1/256 grid, like the vertices, so the boundary is exactly the rectangle.
            rect: rect.map(|v: f64| (v * 256.0).round() / 256.0),
            n,
            jitter,
            diag,
            order,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Shared edges of a random mesh: no pixel drawn twice, none missed inside it, and each
    /// pixel's count is the reference's sum over the triangles.
    #[test]
    fn random_meshes_are_watertight(m in grid_mesh()) {
        let tris = m.triangles();
        let got = counts(&tris, 64, 64, CullMode::None);
        let [x0, y0, x1, y1] = m.rect;
        for (x, y) in pixels(64, 64) {
            let n = got[(y * 64 + x) as usize];
            prop_assert!(n <= 1, "pixel ({}, {}) drawn {} times", x, y, n);
            let want: u32 = tris.iter().map(|&t| reference_covered(t, x, y) as u32).sum();
            prop_assert_eq!(n, want, "pixel ({}, {})", x, y);
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            if cx > x0 && cx < x1 && cy > y0 && cy < y1 {
                prop_assert_eq!(n, 1, "pixel ({}, {}) inside the mesh missed", x, y);
            }
            if cx < x0 || cx > x1 || cy < y0 || cy > y1 {
                prop_assert_eq!(n, 0, "pixel ({}, {}) outside the mesh drawn", x, y);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Perspective triangles (some clipped by the near or far plane, some off-screen) with
    /// interpolated colours and the depth test: bit-identical colour and depth for 1, 2 and
    /// 5 threads, over enough triangles for several front-end chunks and tiles.
    #[test]
    fn same_pixels_for_any_thread_count(
        verts in prop::collection::vec((clip_vertex(), (0f32..1.0, 0f32..1.0, 0f32..1.0)), 30..300),
        (w, h) in (1u32..200, 1u32..150),
    ) {
        let clip: Vec<Vec4> = verts.iter().map(|v| v.0).collect();
        let var: Vec<Vec3> = verts.iter().map(|v| Vec3::from(v.1)).collect();
        let idx: Vec<[u32; 3]> = (0..clip.len() as u32 / 3).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let bits = |t: usize| {
            let fb = pool(t).install(|| render(w, h, &clip, &var, &idx, &DEPTH));
            pixels(w, h)
                .flat_map(|(x, y)| {
                    let c = fb.pixel(x, y).to_array().map(f32::to_bits);
                    [c[0], c[1], c[2], fb.depth_at(x, y).to_bits()]
                })
                .collect::<Vec<u32>>()
        };
        let one = bits(1);
        prop_assert!(one == bits(2), "2 threads differ from 1");
        prop_assert!(one == bits(5), "5 threads differ from 1");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Interpenetrating sloped triangles, each its own colour, drawn with the depth test in
    /// two orders: the depth buffer is the per-pixel minimum either way, and wherever one
    /// triangle is strictly nearest both images show its colour (found by drawing each
    /// triangle alone).
    #[test]
    fn depth_order_is_independent_of_draw_order(
        tris in prop::collection::vec(
            prop::array::uniform3((-1.2f32..1.2, -1.2f32..1.2, 0.05f32..0.95)), 2..9),
        perm_seed in any::<u64>(),
    ) {
        let (w, h) = (64, 64);
        let clip: Vec<Vec4> = tris.iter().flatten().map(|&(x, y, z)| Vec4::new(x, y, z, 1.0)).collect();
        // Triangle k has colour (k + 1, 0, 0): unique, exact in f32.
        let var: Vec<Vec3> = (0..clip.len()).map(|i| Vec3::new((i / 3 + 1) as f32, 0.0, 0.0)).collect();
        let idx: Vec<[u32; 3]> = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let mut shuffled = idx.clone();
        let mut s = perm_seed | 1;
        for i in (1..shuffled.len()).rev() {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            shuffled.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let mut reversed = idx.clone();
        reversed.reverse();
        let alone: Vec<Framebuffer> = idx.iter().map(|t| render(w, h, &clip, &var, &[*t], &DEPTH)).collect();
        let a = render(w, h, &clip, &var, &shuffled, &DEPTH);
        let b = render(w, h, &clip, &var, &reversed, &DEPTH);
        for (x, y) in pixels(w, h) {
            let zs: Vec<f32> = alone.iter().map(|f| f.depth_at(x, y)).collect();
            let zmin = zs.iter().copied().fold(1.0f32, f32::min);
            prop_assert_eq!(a.depth_at(x, y), zmin, "pixel ({}, {})", x, y);
            prop_assert_eq!(b.depth_at(x, y), zmin, "pixel ({}, {})", x, y);
            let nearest: Vec<usize> = (0..zs.len()).filter(|&k| zs[k] == zmin && zmin < 1.0).collect();
            if nearest.len() == 1 {
                // The colour that triangle gets alone (bit-exact: the same arithmetic; its
                // constant varying may come out as 2.0000002 from weights summing to 1 ± ulp).
                let want = alone[nearest[0]].pixel(x, y);
                prop_assert!((want.x - (nearest[0] + 1) as f32).abs() < 1e-5);
                prop_assert_eq!(a.pixel(x, y), want, "pixel ({}, {})", x, y);
                prop_assert_eq!(b.pixel(x, y), want, "pixel ({}, {})", x, y);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// A triangle T inside the view volume (drawn unclipped) against T′, the same plane in
    /// homogeneous clip space scaled by `s` about T's centroid so it pokes past the screen,
    /// the guard band (|x| > 64·w), the near plane (z < 0) and/or the far plane — clipped.
    /// Wherever T covers a pixel, T′ must cover it too with the same interpolated varying
    /// (attributes are linear in clip space, so perspective-correct interpolation of T′'s
    /// extrapolated attributes gives T's) and the same depth.
    ///
    /// z comes from a perspective projection, z = A·w − B with the near plane at w = 1/4 and
    /// the far one at w = 4 (an affine relation, so T′ keeps it). With z drawn independently
    /// of w the near plane could cut T′ where w → 0 (w = 0.01 in the case that failed in
    /// CI), and there the 1/512-px snapping of the cut corner, weighted by its 1/w, moves
    /// what T's pixels see by more than a bound in terms of T alone: at s = 5000, 3 of 19 780
    /// random cases exceeded it even with 2.5× its f32 term; with z from a projection, none
    /// of 9 900 at each of s = 1.5, 60, 300 and 5000. A camera's near plane keeps w ≥ near.
    #[test]
    fn clipped_and_unclipped_renders_agree(
        t in prop::array::uniform3((30f32..98.0, 30f32..98.0, 0.5f32..2.0)),
        s in prop_oneof![Just(1.5f32), Just(4.0), 10f32..60.0, Just(300.0), Just(5000.0)],
    ) {
        let (w, h) = (128, 128);
        // Snapping to the 1/256 grid moves T's and T′'s (clipped) vertices by up to 1/512 px
        // in x and in y, √2/512 px in all, which shifts what a pixel sees by up to
        // |∇attribute|·√2/256 px. Bound the gradient of the barycentric weights on screen:
        // |opposite edge| / (2·area) per pixel, times 4 for the perspective (w varies by at
        // most 4×).
        let q = t.map(|(x, y, _)| glam::Vec2::new(x, y));
        let area2 = (q[1] - q[0]).perp_dot(q[2] - q[0]).abs();
        prop_assume!(area2 >= 8.0);
        let longest = (0..3).map(|i| (q[(i + 1) % 3] - q[i]).length()).fold(0.0f32, f32::max);
        let grad = 4.0 * longest / area2;
        // Pixel position + w → clip space (x, y scaled by w; z = A·w − B puts z/w = 0 at
        // w = near and 1 at w = far).
        let (near, far) = (0.25f32, 4.0f32);
        let a = far / (far - near);
        let clip: Vec<Vec4> = t
            .iter()
            .map(|&(px, py, cw)| {
                let c = to_clip([px as f64, py as f64], w, h);
                Vec4::new(c.x * cw, c.y * cw, a * cw - a * near, cw)
            })
            .collect();
        let var: Vec<Vec3> = vec![Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)];
        let (gc, gv) = (
            (clip[0] + clip[1] + clip[2]) / 3.0,
            (var[0] + var[1] + var[2]) / 3.0,
        );
        let big_clip: Vec<Vec4> = clip.iter().map(|&p| gc + (p - gc) * s).collect();
        let big_var: Vec<Vec3> = var.iter().map(|&v| gv + (v - gv) * s).collect();
        let small = render(w, h, &clip, &var, &[[0, 1, 2]], &DEPTH);
        let big = render(w, h, &big_clip, &big_var, &[[0, 1, 2]], &DEPTH);
        let mut seen = 0;
        for (x, y) in pixels(w, h) {
            let c = small.pixel(x, y);
            if c.x < 0.0 {
                continue; // not covered by T
            }
            seen += 1;
            let d = big.pixel(x, y);
            prop_assert!(d.x >= -0.5 || d.y >= -0.5, "pixel ({}, {}) covered by T, missed by T' (s = {})", x, y, s);
            // Plus f32 rounding: T′'s vertices are s times farther out, so the clipper's new
            // vertices (lerped from coordinates of size ~s) carry errors of about 1e-7·s.
            let tol = 1e-4 + 4e-7 * s + 4.0 * std::f32::consts::SQRT_2 * grad / 256.0;
            prop_assert!((c - d).abs().max_element() <= tol, "pixel ({}, {}): {} vs {} (s = {})", x, y, c, d, s);
            let (zs, zb) = (small.depth_at(x, y), big.depth_at(x, y));
            prop_assert!((zs - zb).abs() <= tol, "pixel ({}, {}): depth {} vs {} (s = {})", x, y, zs, zb, s);
        }
        let _ = seen;
    }
}

/// A clip-space vertex near the eye: coordinates of one scale (1e-12 … 1), so w is near 0,
/// sometimes exactly 0, sometimes with x = y = z = w (a frustum corner), z of either sign.
fn near_eye_vertex() -> impl Strategy<Value = Vec4> {
    let scale = prop_oneof![
        Just(1e-12f32),
        Just(1e-10),
        Just(1e-6),
        Just(1e-3),
        Just(1.0)
    ];
    let c = -1.5f32..1.5;
    prop_oneof![
        (scale.clone(), c.clone(), c.clone(), c.clone(), c.clone())
            .prop_map(|(s, x, y, z, w)| Vec4::new(x, y, z, w) * s),
        (scale.clone(), c.clone(), c.clone(), c.clone())
            .prop_map(|(s, x, y, z)| Vec4::new(x, y, z, 0.0) * s),
        (scale, 0.5f32..1.5, -1.01f32..1.01).prop_map(|(s, a, k)| Vec4::new(
            a,
            a,
            a,
            a * k.abs().max(0.99)
        ) * s),
    ]
}

/// Clip-space positions; every fragment is exactly 1 (not an interpolated 1, which strong
/// perspective rounds to 0.99999994), so additive blending counts coverage exactly.
struct Count<'a>(&'a [Vec4]);

impl Shader for Count<'_> {
    type Varyings = ();
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, ()) {
        (self.0[i as usize], ())
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, _: &(), _: &()) -> Vec3 {
        Vec3::ONE
    }
}

/// The additive coverage count of `tris` (clip-space vertices, three a triangle) on a
/// `w × h` image, no depth test: how many pieces covered each pixel.
fn coverage_counts(w: u32, h: u32, clip: &[Vec4], cull: CullMode) -> Vec<u32> {
    let idx: Vec<[u32; 3]> = (0..clip.len() as u32 / 3)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    let state = RasterState {
        cull,
        depth_test: false,
        depth_write: false,
        blend: Blend::Add,
        keep_depth: true,
    };
    let mut fb = Framebuffer::new(w, h).unwrap();
    fb.clear(Vec3::ZERO);
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &Count(clip),
        &DrawCall::new(clip.len(), &idx).with_state(state),
    );
    pixels(w, h).map(|(x, y)| fb.pixel(x, y).x as u32).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Issue 44: the pieces one clipped triangle is cut into never overlap, for triangles
    /// through or next to the eye (w ≈ 0, across the near plane): no pixel counted twice.
    #[test]
    fn a_clipped_triangle_covers_no_pixel_twice(
        a in near_eye_vertex(),
        b in near_eye_vertex(),
        c in prop_oneof![near_eye_vertex(), clip_vertex()],
        (w, h) in (1u32..130, 1u32..130),
    ) {
        let counts = coverage_counts(w, h, &[a, b, c], CullMode::None);
        if let Some(k) = counts.iter().position(|&n| n > 1) {
            prop_assert!(false, "pixel {} covered {} times by one triangle {:?}", k, counts[k], [a, b, c]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A closed mesh around the eye — a cube of half-size 1, turned and shifted, the eye inside
    /// it — is clipped at the near plane on every side face, and still covers every pixel
    /// exactly once (watertight across the clipped edges).
    #[test]
    fn a_cube_around_the_eye_covers_every_pixel_once(
        yaw in 0.0f32..6.3, pitch in -1.5f32..1.5,
        eye in (-0.6f32..0.6, -0.6f32..0.6, -0.6f32..0.6),
        near in prop_oneof![Just(1e-3f32), Just(0.05), Just(0.2)],
    ) {
        let (w, h) = (96, 64);
        let cube = illume::primitives::cube();
        let eye = Vec3::new(eye.0, eye.1, eye.2);
        let dir = Vec3::new(yaw.sin() * pitch.cos(), pitch.sin(), yaw.cos() * pitch.cos());
        let cam = illume::Camera::perspective(eye, eye + dir, 70.0, near, 100.0);
        let vp = cam.projection(w as f32 / h as f32) * cam.view();
        let clip: Vec<Vec4> = cube
            .indices
            .iter()
            .flatten()
            .map(|&i| vp * cube.positions[i as usize].extend(1.0))
            .collect();
        let counts = coverage_counts(w, h, &clip, CullMode::None);
        for (k, &n) in counts.iter().enumerate() {
            prop_assert_eq!(n, 1, "pixel ({}, {})", k as u32 % w, k as u32 / w);
        }
    }
}
