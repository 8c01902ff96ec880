//! Rasterization rules against independently derived truth: exact integer coverage with the
//! top-left rule, watertight shared edges, clipping, depth order, perspective-correct
//! interpolation and thread-count determinism.

use glam::{Vec2, Vec3, Vec4};
use illume::raster::{draw, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::{Shader, Varyings};

use crate::common;
use common::{counts, reference_covered, Flat, Lcg, COUNT};

/// Draws one triangle and checks every pixel against the exact reference; returns how many
/// pixels it covers.
fn assert_coverage_exact(v: [[f64; 2]; 3], w: u32, h: u32, k: usize) -> u32 {
    let got = counts(&[v], w, h, CullMode::None);
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let want = reference_covered(v, x, y) as u32;
            assert_eq!(
                got[(y * w + x) as usize],
                want,
                "triangle {k} {v:?} pixel ({x},{y})"
            );
            covered += want;
        }
    }
    covered
}

#[test]
fn coverage_matches_exact_reference_for_random_triangles() {
    let (w, h) = (64, 64);
    let mut rng = Lcg(7);
    let mut covered_total = 0;
    for k in 0..600 {
        let mut v = [[0.0; 2]; 3];
        for p in &mut v {
            *p = if k % 2 == 0 {
                [rng.coord(-8.0, 72.0), rng.coord(-8.0, 72.0)]
            } else {
                [rng.lattice(-4.0, 68.0), rng.lattice(-4.0, 68.0)]
            };
        }
        covered_total += assert_coverage_exact(v, w, h, k);
    }
    assert!(
        covered_total > 10_000,
        "the random triangles must cover something"
    );
}

/// Triangles taller than ~2000 px take the rasterizer's i64 edge path (a block row's edge
/// values no longer fit the i32 lanes); both paths must agree with the exact reference.
#[test]
fn coverage_matches_exact_reference_for_tall_triangles() {
    let (w, h) = (40, 3000);
    let mut rng = Lcg(11);
    let mut covered_total = 0;
    for k in 0..24 {
        let tall = k % 3 != 0;
        let v: [[f64; 2]; 3] = std::array::from_fn(|_| {
            // Odd triangles on the half-pixel lattice, so samples fall exactly on edges.
            let c = |rng: &mut Lcg, lo, hi| {
                if k % 2 == 0 {
                    rng.coord(lo, hi)
                } else {
                    rng.lattice(lo, hi)
                }
            };
            let y = if tall {
                c(&mut rng, -200.0, 3200.0)
            } else {
                c(&mut rng, 1400.0, 1500.0)
            };
            [c(&mut rng, -10.0, 50.0), y]
        });
        covered_total += assert_coverage_exact(v, w, h, k);
    }
    assert!(
        covered_total > 100_000,
        "the tall triangles must cover something"
    );
}

#[test]
fn shared_edge_is_drawn_exactly_once() {
    let (w, h) = (64, 64);
    let mut rng = Lcg(11);
    for _ in 0..200 {
        let a = [rng.lattice(0.0, 64.0), rng.lattice(0.0, 64.0)];
        let b = [rng.lattice(0.0, 64.0), rng.lattice(0.0, 64.0)];
        let c = [rng.coord(0.0, 64.0), rng.coord(0.0, 64.0)];
        let d = [rng.coord(0.0, 64.0), rng.coord(0.0, 64.0)];
        // c and d on opposite sides of ab make the pair a (possibly non-convex) quad.
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if side(c) * side(d) >= 0.0 {
            continue;
        }
        let got = counts(&[[a, b, c], [b, a, d]], w, h, CullMode::None);
        for y in 0..h {
            for x in 0..w {
                let want = reference_covered([a, b, c], x, y) as u32
                    + reference_covered([b, a, d], x, y) as u32;
                assert!(want <= 1, "the reference itself must not double-count");
                assert_eq!(got[(y * w + x) as usize], want);
            }
        }
    }
}

#[test]
fn fan_around_a_vertex_covers_each_pixel_once() {
    let (w, h) = (64, 64);
    let c = [32.0, 32.0];
    let n = 17;
    let ring: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64 * std::f64::consts::TAU;
            // Snap to the 1/256 grid so both neighbours see the same vertex.
            let s = |v: f64| (v * 256.0).round() / 256.0;
            [s(32.0 + 27.0 * t.cos()), s(32.0 + 27.0 * t.sin())]
        })
        .collect();
    let tris: Vec<_> = (0..n).map(|i| [c, ring[i], ring[(i + 1) % n]]).collect();
    let got = counts(&tris, w, h, CullMode::None);
    for y in 0..h {
        for x in 0..w {
            let want: u32 = tris
                .iter()
                .map(|&t| reference_covered(t, x, y) as u32)
                .sum();
            assert!(want <= 1);
            assert_eq!(got[(y * w + x) as usize], want, "pixel ({x},{y})");
            let (dx, dy) = (x as f64 + 0.5 - 32.0, y as f64 + 0.5 - 32.0);
            if dx * dx + dy * dy < 24.0 * 24.0 {
                assert_eq!(want, 1, "interior pixel ({x},{y}) must be covered");
            }
        }
    }
}

/// A world-space mesh through a perspective camera, counting fragments.
fn count_mesh(mesh: &illume::Mesh, cull: CullMode, w: u32, h: u32) -> Vec<u32> {
    let cam = illume::Camera::perspective(Vec3::new(0.3, 0.4, 3.0), Vec3::ZERO, 45.0, 0.1, 10.0);
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let clip: Vec<Vec4> = mesh.positions.iter().map(|p| vp * p.extend(1.0)).collect();
    let mut fb = Framebuffer::new(w, h).unwrap();
    let s = Flat {
        clip: &clip,
        value: Vec3::ONE,
    };
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &s,
        &DrawCall::new(clip.len(), &mesh.indices).with_state(RasterState { cull, ..COUNT }),
    );
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| fb.pixel(x, y).x as u32)
        .collect()
}

#[test]
fn closed_mesh_is_watertight() {
    // A closed convex mesh: every pixel inside its silhouette is covered exactly once by the
    // front faces and once by the back faces; nothing is covered twice from one side.
    for mesh in [
        illume::internals::scene::primitives::uv_sphere(24, 48),
        illume::internals::scene::primitives::cube(),
    ] {
        let both = count_mesh(&mesh, CullMode::None, 200, 150);
        let front = count_mesh(&mesh, CullMode::Back, 200, 150);
        let back = count_mesh(&mesh, CullMode::Front, 200, 150);
        let inside = front.iter().filter(|&&c| c == 1).count();
        assert!(inside > 2000);
        for i in 0..both.len() {
            assert!(front[i] <= 1 && back[i] <= 1, "pixel {i} drawn twice");
            assert_eq!(
                front[i], back[i],
                "pixel {i}: front and back silhouettes differ"
            );
            assert_eq!(both[i], front[i] + back[i]);
        }
    }
}

/// Camera at height 1 over the plane y = 0 looking horizontally down −Z.
fn ground_camera() -> illume::Camera {
    illume::Camera::perspective(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, -1.0),
        60.0,
        0.05,
        100.0,
    )
}

/// Interpolates world (x, z) across the ground and outputs it as the colour.
struct Uv<'a> {
    clip: &'a [Vec4],
    uv: &'a [Vec2],
}
impl Shader for Uv<'_> {
    type Varyings = Vec2;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, Vec2) {
        (self.clip[i as usize], self.uv[i as usize])
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, uv: &Vec2, _: &()) -> Vec3 {
        Vec3::new(uv.x, uv.y, 1.0)
    }
}

/// The analytic ground point seen through pixel (x, y), if any.
fn ground_hit(cam: &illume::Camera, x: u32, y: u32, w: u32, h: u32) -> Option<Vec3> {
    let tan = (60f64.to_radians() / 2.0).tan();
    let nx = 2.0 * (x as f64 + 0.5) / w as f64 - 1.0;
    let ny = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
    let dir = [nx * tan * w as f64 / h as f64, ny * tan, -1.0];
    if dir[1] >= 0.0 {
        return None;
    }
    let t = -(cam.eye.y as f64) / dir[1];
    Some(Vec3::new((dir[0] * t) as f32, 0.0, (-t) as f32))
}

#[test]
fn near_plane_crossing_and_perspective_correct_interpolation() {
    // One huge quad under the camera, from 50 units behind it to 90 ahead: it crosses the
    // camera plane, so it must be clipped at the near plane, and its far part stretches over
    // many depths so that affine interpolation would be visibly wrong.
    let (w, h) = (128, 96);
    let cam = ground_camera();
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let corners = [
        Vec3::new(-60.0, 0.0, 50.0),
        Vec3::new(60.0, 0.0, 50.0),
        Vec3::new(60.0, 0.0, -90.0),
        Vec3::new(-60.0, 0.0, -90.0),
    ];
    let clip: Vec<Vec4> = corners.iter().map(|p| vp * p.extend(1.0)).collect();
    let uv: Vec<Vec2> = corners.iter().map(|p| Vec2::new(p.x, p.z)).collect();
    let mut fb = Framebuffer::new(w, h).unwrap();
    fb.clear(Vec3::ZERO);
    let stats = draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &Uv {
            clip: &clip,
            uv: &uv,
        },
        &DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(RasterState {
            cull: CullMode::None,
            ..Default::default()
        }),
    );
    assert!(stats.clipped >= 1, "the quad crosses the near plane");
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            let c = fb.pixel(x, y);
            match ground_hit(&cam, x, y, w, h) {
                Some(p) if p.z > -88.0 && p.x.abs() < 58.0 => {
                    assert_eq!(c.z, 1.0, "pixel ({x},{y}) should show the ground");
                    // Perspective-correct: the interpolated (x, z) is the analytic hit point.
                    // Compared as x/z and 1/z, which are linear in screen space, so the
                    // tolerance is a fixed sub-pixel error even near the horizon (affine
                    // interpolation is off by far more).
                    let ok = (c.x / c.y - p.x / p.z).abs() < 2e-4
                        && (1.0 / c.y - 1.0 / p.z).abs() < 2e-4;
                    assert!(
                        ok,
                        "pixel ({x},{y}): got ({}, {}), want ({}, {})",
                        c.x, c.y, p.x, p.z
                    );
                    // Depth is the projection of the analytic point.
                    let q = vp * p.extend(1.0);
                    assert!((fb.depth_at(x, y) - q.z / q.w).abs() < 1e-4);
                    checked += 1;
                }
                None => assert_eq!(c, Vec3::ZERO, "pixel ({x},{y}) above the horizon"),
                _ => {}
            }
        }
    }
    assert!(checked > 3000);
}

#[test]
fn checkerboard_on_receding_plane_matches_analytic_texels() {
    let (w, h) = (160, 120);
    let cam = ground_camera();
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let corners = [
        Vec3::new(-20.0, 0.0, -0.5),
        Vec3::new(20.0, 0.0, -0.5),
        Vec3::new(20.0, 0.0, -40.0),
        Vec3::new(-20.0, 0.0, -40.0),
    ];
    let clip: Vec<Vec4> = corners.iter().map(|p| vp * p.extend(1.0)).collect();
    let uv: Vec<Vec2> = corners.iter().map(|p| Vec2::new(p.x, p.z)).collect();
    struct Checker<'a>(Uv<'a>);
    impl Shader for Checker<'_> {
        type Varyings = Vec2;
        type Face = ();
        fn vertex(&self, i: u32) -> (Vec4, Vec2) {
            self.0.vertex(i)
        }
        fn face(&self, _: [u32; 3]) {}
        fn fragment(&self, uv: &Vec2, _: &()) -> Vec3 {
            Vec3::splat(((uv.x.floor() + uv.y.floor()) as i64).rem_euclid(2) as f32)
        }
    }
    let mut fb = Framebuffer::new(w, h).unwrap();
    let s = Checker(Uv {
        clip: &clip,
        uv: &uv,
    });
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &s,
        &DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(RasterState {
            cull: CullMode::None,
            ..Default::default()
        }),
    );
    let (mut same, mut total) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let Some(p) = ground_hit(&cam, x, y, w, h) else {
                continue;
            };
            if p.z < -39.0 || p.z > -0.6 || p.x.abs() > 19.0 {
                continue;
            }
            // Skip texels within 2 % of a checker edge, where rounding may flip the cell.
            let fr = |v: f32| (v - v.round()).abs();
            if fr(p.x) < 0.02 || fr(p.z) < 0.02 {
                continue;
            }
            let want = ((p.x.floor() + p.z.floor()) as i64).rem_euclid(2) as f32;
            total += 1;
            same += (fb.pixel(x, y).x == want) as usize;
        }
    }
    assert!(total > 2000);
    assert_eq!(same, total, "every texel away from cell edges must match");
}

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

#[test]
fn interpolation_is_exact_on_the_varyings_trait() {
    let a = [1.0f32, 2.0];
    let b = [3.0f32, 6.0];
    assert_eq!(<[f32; 2]>::lerp(&a, &b, 0.5), [2.0, 4.0]);
    let w = <(f32, Vec2)>::weighted(
        [&(1.0, Vec2::X), &(2.0, Vec2::Y), &(4.0, Vec2::ONE)],
        [0.5, 0.25, 0.25],
    );
    assert_eq!(w, (2.0, Vec2::new(0.75, 0.5)));
}

/// A draw of four pipeline segments (2¹⁶ triangles each): streamed segment by segment with
/// per-segment vertex ranges (indices in mesh order), or with one shared vertex pass (indices
/// shuffled, so the ranges overlap). A flat grid facing the camera covers each pixel of its
/// footprint with exactly one triangle, so the image does not depend on the order: a
/// triangle lost or doubled at a segment boundary would show.
#[test]
fn segmented_draws_match_for_any_triangle_order() {
    use illume::internals::scene::primitives::plane;
    use illume::{Frequency, Material, Object, RenderOptions, Scene};
    let mesh = plane(363);
    assert!(mesh.indices.len() > 3 << 16);
    let mut shuffled = mesh.clone();
    let mut rng = Lcg(3);
    for i in (1..shuffled.indices.len()).rev() {
        let j = (rng.next() % (i as u64 + 1)) as usize;
        shuffled.indices.swap(i, j);
    }
    let opts = RenderOptions {
        width: 1024,
        height: 1024,
        shading: Some(Frequency::Vertex),
        ..RenderOptions::default()
    };
    let render = |m: &illume::Mesh, threads: usize| {
        let face_camera = glam::Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let obj = Object::new("grid", m.clone(), Material::default()).with_transform(face_camera);
        let mut scene = Scene::around(vec![obj]).unwrap();
        scene.cull = CullMode::None;
        scene.background = Vec3::new(-1.0, 0.0, 0.0); // no shaded pixel can be negative
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| illume::render(&scene, &opts).unwrap())
    };
    let a = render(&mesh, 1);
    let covered = a.pixels.iter().filter(|p| p.x >= 0.0).count();
    assert!(
        covered > 300_000,
        "the grid must fill most of the image ({covered})"
    );
    assert!(
        a.pixels == render(&mesh, 2).pixels,
        "thread count changed the image"
    );
    assert!(
        a.pixels == render(&shuffled, 2).pixels,
        "triangle order changed the image"
    );
}

/// Random overlapping triangles with interpolated colours, for [`Shader::DEFERRED`] and
/// [`Shader::CHEAP`] on or off.
struct Soup<'a, const D: bool, const C: bool = false> {
    clip: &'a [Vec4],
    color: &'a [Vec3],
}

impl<const D: bool, const C: bool> Shader for Soup<'_, D, C> {
    type Varyings = Vec3;
    type Face = ();
    const DEFERRED: bool = D;
    const CHEAP: bool = C;
    fn vertex(&self, i: u32) -> (Vec4, Vec3) {
        (self.clip[i as usize], self.color[i as usize])
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, c: &Vec3, _: &()) -> Vec3 {
        *c * 0.5 + Vec3::splat(0.25)
    }
}

/// The soup's `n / 3` separate triangles (vertices 3t, 3t+1, 3t+2) and a state that draws
/// both windings.
fn soup_draw(n: usize) -> (Vec<[u32; 3]>, RasterState) {
    let tris = (0..n as u32 / 3)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    let state = RasterState {
        cull: CullMode::None,
        ..RasterState::default()
    };
    (tris, state)
}

/// Shading each fragment as it passes the depth test gives the same pixels as shading each
/// pixel's nearest fragment after the tile is resolved, and as doing the one for large
/// triangles and the other for small ones in the same tiles ([`Shader::CHEAP`]); over two
/// draws into a framebuffer cleared to a colour, pixels no triangle covers read back as that
/// colour.
#[test]
fn immediate_and_deferred_shading_give_the_same_pixels() {
    let (w, h) = (301, 203);
    let mut rng = Lcg(11);
    let mut f = || (rng.next() % 2001) as f32 / 1000.0 - 1.0;
    // 400 triangles across the image (large: their planes are stepped, and a `CHEAP`
    // shader shades them at once), then 3000 of a few pixels (deferred), interleaved.
    let mut clip = Vec::new();
    for t in 0..3400 {
        let size = if t % 9 == 0 { 1.2 } else { 0.04 };
        let (cx, cy) = (f(), f());
        for _ in 0..3 {
            let (x, y) = if size > 1.0 {
                (f() * size, f() * size)
            } else {
                (cx + f() * size, cy + f() * size)
            };
            clip.push(Vec4::new(x, y, f() * 0.9, 1.0 + 0.5 * f().abs()));
        }
    }
    let n = clip.len();
    let color: Vec<Vec3> = (0..n).map(|_| Vec3::new(f(), f(), f()).abs()).collect();
    let (tris, state) = soup_draw(n);
    let clear = Vec3::new(0.1, 0.2, 0.3);
    let mut images = Vec::new();
    for mode in 0..3 {
        let mut fb = Framebuffer::new(w, h).unwrap();
        fb.clear(clear);
        let (a, b) = tris.split_at(tris.len() / 2);
        let mut stats = Vec::new();
        for half in [a, b] {
            let (clip, color) = (&clip[..], &color[..]);
            stats.push(match mode {
                0 => draw(
                    &mut DrawBuffers::new(),
                    &mut fb,
                    &Soup::<true> { clip, color },
                    &DrawCall::new(n, half).with_state(state),
                ),
                1 => draw(
                    &mut DrawBuffers::new(),
                    &mut fb,
                    &Soup::<false> { clip, color },
                    &DrawCall::new(n, half).with_state(state),
                ),
                _ => draw(
                    &mut DrawBuffers::new(),
                    &mut fb,
                    &Soup::<true, true> { clip, color },
                    &DrawCall::new(n, half).with_state(state),
                ),
            });
        }
        if mode != 1 {
            // The soup overlaps: more fragments pass the depth test than pixels get shaded
            // at the resolve.
            assert!(stats[0].fragments_shaded > stats[0].pixels_shaded);
        }
        let mut uncovered = 0;
        for y in 0..h {
            for x in 0..w {
                if fb.depth_at(x, y) == 1.0 {
                    assert_eq!(fb.pixel(x, y), clear, "({x}, {y})");
                    uncovered += 1;
                }
            }
        }
        assert!(uncovered > 0 && uncovered < w * h / 2, "{uncovered}");
        let bits: Vec<u32> = fb
            .to_rows()
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect();
        images.push(bits);
    }
    assert!(
        images[0] == images[1],
        "immediate shading differs from deferred"
    );
    assert!(
        images[0] == images[2],
        "shading large triangles at once and small ones deferred differs from deferred"
    );
}

/// A varying that is the same at the three vertices of a large triangle (interpolated as
/// planes relative to vertex 0) comes out exactly that value at every fragment, under strong
/// perspective (w from 0.3 to 3). (Small triangles weight the three vertex values, exact
/// only to rounding: `one_sample_triangles_equal_their_rasterized_fragment`.)
#[test]
fn constant_varyings_stay_exact_under_perspective() {
    let (w, h) = (256, 192);
    let mut rng = Lcg(3);
    let mut f = || (rng.next() % 2001) as f32 / 1000.0 - 1.0;
    let n = 3 * 60;
    let clip: Vec<Vec4> = (0..n)
        .map(|_| {
            let w = 0.3 + 1.35 * (f() + 1.0);
            Vec4::new(f() * w, f() * w, f().abs() * 0.9 * w, w)
        })
        .collect();
    // Each triangle one colour, shared by its three vertices.
    let color: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(0.1 + (i / 3) as f32 * 0.013, 0.7, 1.0 / 3.0))
        .collect();
    let (tris, state) = soup_draw(n);
    let want: Vec<Vec3> = color
        .iter()
        .step_by(3)
        .map(|c| *c * 0.5 + Vec3::splat(0.25))
        .collect();
    let mut covered = 0;
    for (t, tri) in tris.iter().enumerate() {
        let mut fb = Framebuffer::new(w, h).unwrap();
        fb.clear(Vec3::ZERO);
        let shader = Soup::<true> {
            clip: &clip,
            color: &color,
        };
        draw(
            &mut DrawBuffers::new(),
            &mut fb,
            &shader,
            &DrawCall::new(n, std::slice::from_ref(tri)).with_state(state),
        );
        for y in 0..h {
            for x in 0..w {
                if fb.depth_at(x, y) < 1.0 {
                    assert_eq!(fb.pixel(x, y), want[t], "triangle {t}, pixel ({x}, {y})");
                    covered += 1;
                }
            }
        }
    }
    assert!(covered > 50_000, "{covered}");
}

/// A triangle that covers one sample inside a bounding box of at most 2×2 samples is binned
/// as that one fragment (`Point`); its depth and varyings must be bit-identical to what
/// rasterizing the triangle gives, and a triangle it finds empty must rasterize to nothing.
#[test]
fn one_sample_triangles_equal_their_rasterized_fragment() {
    use illume::internals::pipeline::setup::{setup_projected, Point, Projected, Setup};
    use illume::internals::pipeline::{raster, TileTarget};
    let shader = Soup::<false> {
        clip: &[],
        color: &[],
    };
    let state = RasterState {
        cull: CullMode::None,
        ..RasterState::default()
    };
    let origin = [64, 128];
    let mut rng = Lcg(5);
    let mut r = |n: u64| (rng.next() % n) as i32;
    let mut seen = [0; 3];
    for _ in 0..30_000 {
        // Vertices within a few pixels of (64 + 21, 128 + 37), 1/256-pixel grid.
        let v: [Projected; 3] = std::array::from_fn(|_| Projected {
            p: [(85 << 8) + r(900), (165 << 8) + r(900)],
            z: 0.1 + r(1000) as f32 * 7.9e-4,
            inv_w: 0.2 + r(1000) as f32 * 3.1e-3,
        });
        let col: [Vec3; 3] =
            std::array::from_fn(|_| Vec3::new(r(999) as f32, r(7) as f32, 1.0) * 1e-3);
        let Setup::Ready(tri) = setup_projected(v, || col, || (), 1920, 1080, CullMode::None)
        else {
            continue;
        };
        let mut color = [[[0.0f32; 8]; 3]; 512];
        let mut depth = [1.0f32; 4096];
        let mut written = [0u64; 64];
        let mut target = TileTarget {
            color: &mut color,
            depth: &mut depth,
            written: &mut written,
            origin,
        };
        let mut scratch = raster::TileScratch::default();
        let n = raster::rasterize(
            illume::internals::simd::Base,
            &shader,
            &tri,
            &mut target,
            &state,
            &mut scratch,
        );
        match Point::of(&tri) {
            Some(Ok(p)) => {
                assert_eq!(n, 1);
                let i = (p.xy[1] as usize - 128) * 64 + p.xy[0] as usize - 64;
                assert_eq!(depth[i].to_bits(), p.z.to_bits());
                let want = shader.fragment(&p.var, &());
                assert_eq!(
                    [0, 1, 2].map(|c| color[i / 8][c][i % 8].to_bits()),
                    want.to_array().map(f32::to_bits)
                );
                seen[0] += 1;
            }
            Some(Err(())) => {
                assert_eq!(n, 0);
                seen[1] += 1;
            }
            None => {
                let small = tri.max[0] - tri.min[0] <= 1 && tri.max[1] - tri.min[1] <= 1;
                assert!(
                    !small || n >= 2,
                    "a small triangle with {n} fragment(s) was not a point"
                );
                seen[2] += 1;
            }
        }
    }
    assert!(seen.iter().all(|&k| k > 500), "{seen:?}");
}

/// Vertex ranges computed once and passed with every draw (`with_ranges`, as the renderer
/// does) give `draw`'s pixels; ranges made for another number of triangles are recomputed;
/// ranges of other indices of the same length lose triangles (counted as culled) and never
/// add a fragment.
#[test]
fn precomputed_index_ranges_give_the_draws_pixels() {
    use illume::raster::IndexRanges;
    let (w, h) = (256, 256);
    let mut rng = Lcg(11);
    // More than one segment of triangles, no shared vertices.
    let tris: Vec<[[f64; 2]; 3]> = (0..70_000)
        .map(|_| {
            let (x, y) = (rng.coord(0.0, 250.0), rng.coord(0.0, 250.0));
            [[x, y], [x + 2.5, y + 0.5], [x + 0.75, y + 3.0]]
        })
        .collect();
    let clip: Vec<Vec4> = tris
        .iter()
        .flatten()
        .map(|&p| common::to_clip(p, w, h))
        .collect();
    let idx: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    let shader = Flat {
        clip: &clip,
        value: Vec3::ONE,
    };
    let run = |ranges: &IndexRanges| {
        let mut fb = Framebuffer::new(w, h).unwrap();
        let mut buffers = DrawBuffers::new();
        let call = DrawCall::new(clip.len(), &idx)
            .with_state(COUNT)
            .with_ranges(ranges);
        let stats = draw(&mut buffers, &mut fb, &shader, &call);
        let px: Vec<u32> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| fb.pixel(x, y).x as u32)
            .collect();
        (px, stats.culled)
    };
    let want = counts(&tris, w, h, CullMode::None);
    assert!(want.iter().filter(|&&c| c > 0).count() > 40_000);
    let (fresh, culled) = run(&IndexRanges::new(clip.len(), &idx));
    assert!(
        fresh == want && culled == 0,
        "cached ranges changed the draw"
    );
    let (other, _) = run(&IndexRanges::new(clip.len(), &idx[..1000]));
    assert!(other == want, "ranges for another triangle count were used");
    let reversed: Vec<[u32; 3]> = idx.iter().rev().copied().collect();
    let (stale, culled) = run(&IndexRanges::new(clip.len(), &reversed));
    assert!(culled > 0, "stale ranges cover every vertex here");
    assert!(stale.iter().zip(&want).all(|(s, w)| s <= w));
}

/// Gouraud with its varyings on demand (the vertex stage computes positions, the front end
/// lights a group of vertices when a kept triangle first needs it) gives the pixels of the
/// same shader with every vertex lit up front (as `PerVertexShader` is), for 1 and 2 threads.
#[test]
fn varyings_on_demand_give_the_pixels_of_eager_varyings() {
    use illume::internals::shading::{PerVertexShader, SurfaceInputs};
    use illume::internals::simd::Isa;
    use illume::raster::LANES;
    use illume::raster::{draw, DrawBuffers, DrawCall, RasterState};
    use illume::{Material, Object, Scene};

    /// `PerVertexShader` with its vertices lit on demand.
    struct Lazy<'a>(PerVertexShader<'a>);
    impl Shader for Lazy<'_> {
        type Varyings = Vec3;
        type Face = ();
        const VARYINGS_ON_DEMAND: bool = true;
        fn vertex(&self, i: u32) -> (Vec4, Vec3) {
            self.0.vertex(i)
        }
        fn vertices<A: Isa>(&self, isa: A, i: [u32; LANES], v: &mut [Vec3; LANES]) -> [A::F; 4] {
            self.0.vertices(isa, i, v)
        }
        fn positions<A: Isa>(&self, isa: A, i: [u32; LANES]) -> [A::F; 4] {
            self.0.positions(isa, i)
        }
        fn varyings<A: Isa>(&self, isa: A, i: [u32; LANES], v: &mut [Vec3; LANES]) {
            self.0.varyings(isa, i, v)
        }
        fn face(&self, _: [u32; 3]) {}
        fn fragment(&self, c: &Vec3, f: &()) -> Vec3 {
            self.0.fragment(c, f)
        }
    }
    const { assert!(!PerVertexShader::VARYINGS_ON_DEMAND) };
    // A dense sphere: more than one segment of triangles, with index locality.
    let mesh = illume::internals::scene::primitives::uv_sphere(200, 400);
    assert!(mesh.indices.len() > 1 << 17);
    let scene = Scene::around(vec![Object::new("s", mesh, Material::default())]).unwrap();
    let (w, h) = (640, 480);
    let (mesh, material) = (&scene.objects[0].mesh, &scene.objects[0].material);
    let vp = scene.camera.projection(w as f32 / h as f32) * scene.camera.view();
    let inputs = SurfaceInputs::new(mesh, material, &scene, vp);
    let image = |shader: &(dyn Fn(&mut Framebuffer) + Sync), threads: usize| {
        let mut fb = Framebuffer::new(w, h).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| shader(&mut fb));
        fb.to_rows()
    };
    let n = mesh.positions.len();
    let state = RasterState::default();
    let lazy = |fb: &mut Framebuffer| {
        draw(
            &mut DrawBuffers::new(),
            fb,
            &Lazy(PerVertexShader::new(inputs)),
            &DrawCall::new(n, &mesh.indices).with_state(state),
        );
    };
    let eager = |fb: &mut Framebuffer| {
        draw(
            &mut DrawBuffers::new(),
            fb,
            &PerVertexShader::new(inputs),
            &DrawCall::new(n, &mesh.indices).with_state(state),
        );
    };
    let want = image(&eager, 1);
    let lit = want.iter().filter(|p| p.x > 0.0).count();
    assert!(
        lit > 50_000,
        "the sphere must fill much of the image ({lit})"
    );
    for threads in [1, 2] {
        assert!(image(&lazy, threads) == want, "{threads} threads");
    }
}

/// Cluster culling skips only what the exact per-triangle test culls: on a dense sphere (seen
/// from outside, from inside, orthographically; back, front and no culling) the additive
/// fragment counts and the culled count equal the full draw's — and a viewer on the other
/// side, whose clusters face the real camera, loses pixels, so the cones do cull.
#[test]
fn cluster_culling_gives_the_pixels_of_the_full_draw() {
    use illume::raster::{ClusterCones, IndexRanges, Viewer};
    let (w, h) = (240, 160);
    let mesh = illume::internals::scene::primitives::uv_sphere(96, 192);
    let ranges = IndexRanges::new(mesh.positions.len(), &mesh.indices);
    let cones = ClusterCones::new(&mesh.positions, &mesh.indices);
    let persp =
        |eye: Vec3| illume::Camera::perspective(eye, Vec3::new(0.1, 0.0, 0.0), 60.0, 0.01, 10.0);
    let mut ortho = persp(Vec3::new(1.0, 2.0, 2.5));
    ortho.projection = illume::internals::scene::Projection::Orthographic {
        left: -1.8,
        right: 1.8,
        bottom: -1.2,
        top: 1.2,
        near: 0.01,
        far: 10.0,
    };
    let cameras = [
        persp(Vec3::new(0.3, 0.4, 2.6)),
        persp(Vec3::new(-1.5, 0.2, -1.2)),
        persp(Vec3::new(0.0, 0.0, 0.3)),
        ortho,
    ];
    let run = |cam: &illume::Camera, cull: CullMode, viewer: Option<Viewer>| {
        let vp = cam.projection(w as f32 / h as f32) * cam.view();
        let clip: Vec<Vec4> = mesh.positions.iter().map(|p| vp * p.extend(1.0)).collect();
        let shader = Flat {
            clip: &clip,
            value: Vec3::ONE,
        };
        let mut fb = Framebuffer::new(w, h).unwrap();
        let mut buffers = DrawBuffers::new();
        let state = RasterState { cull, ..COUNT };
        let call = DrawCall::new(clip.len(), &mesh.indices)
            .with_state(state)
            .with_ranges(&ranges);
        let call = match viewer {
            Some(v) => call.with_clusters(&cones, v),
            None => call,
        };
        let stats = draw(&mut buffers, &mut fb, &shader, &call);
        let px: Vec<u32> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| fb.pixel(x, y).x as u32)
            .collect();
        (px, stats.culled)
    };
    // From inside, back-face culling leaves nothing: every cluster faces away.
    let mut drawn = 0;
    for cam in &cameras {
        for cull in [CullMode::Back, CullMode::Front, CullMode::None] {
            let want = run(cam, cull, None);
            drawn += (want.0.iter().filter(|&&c| c > 0).count() > 5000) as usize;
            assert!(
                run(cam, cull, Some(cam.viewer())) == want,
                "{cam:?} {cull:?}"
            );
        }
    }
    assert_eq!(drawn, 11);
    let cam = &cameras[0];
    let want = run(cam, CullMode::Back, None).0;
    let wrong = run(cam, CullMode::Back, Some(Viewer::At(-cam.eye))).0;
    let lost = want.iter().zip(&wrong).filter(|(a, b)| b < a).count();
    assert!(
        lost > 5000,
        "a wrong viewer culled only {lost} pixels' clusters"
    );
}
