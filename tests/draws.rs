//! Draw calls through the whole pipeline: segments, immediate against deferred shading,
//! one-sample triangles, precomputed index ranges, varyings on demand and cluster culling
//! give the pixels of the plain draw.

use glam::{Vec3, Vec4};
use illume::raster::{draw, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::Shader;

use crate::common;
use common::{counts, Flat, Lcg, COUNT};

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
pub(crate) struct Soup<'a, const D: bool, const C: bool = false> {
    pub(crate) clip: &'a [Vec4],
    pub(crate) color: &'a [Vec3],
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
pub(crate) fn soup_draw(n: usize) -> (Vec<[u32; 3]>, RasterState) {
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
