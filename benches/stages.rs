//! Per-stage cost of one frame of the Stanford bunny at 1920×1080 with per-fragment shading,
//! on one thread: vertex stage (shading + projection), setup, binning, raster + shade (the
//! pipeline fuses setup and binning; they are timed apart here). Each stage runs on the
//! previous stage's output, prepared outside the timed loop, so a change shows where it helped.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use illume::internals::pipeline::bin::{bin, Bins};
use illume::internals::pipeline::setup::{setup_projected, CullMode, Setup};
use illume::internals::pipeline::{raster, vertex, Framebuffer, RasterState, TileTarget, TILE};
use illume::internals::shading::{PerFragmentShader, SurfaceInputs};
use illume::internals::simd;
use illume::Scene;

fn stages(c: &mut Criterion) {
    let scene = Scene::from_obj(Path::new("models/stanford-bunny/stanford-bunny.obj")).unwrap();
    let (w, h) = (1920u32, 1080u32);
    let mesh = &scene.objects[0].mesh;
    let vp = scene.camera.projection(w as f32 / h as f32) * scene.camera.view();
    let inputs = SurfaceInputs::new(mesh, &scene.objects[0].material, &scene, vp);
    let shader = PerFragmentShader::new(inputs);
    let n = mesh.positions.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("bunny_1080p_phong_1_thread");
    g.sample_size(20);

    // Filled once here too, so that a filtered run (`-- raster`) has the later stages' input.
    let mut verts = vertex::Vertices::default();
    pool.install(|| vertex::run(&shader, 0..n, w, h, true, None, &mut verts));
    g.bench_function("vertex", |b| {
        b.iter(|| pool.install(|| vertex::run(&shader, 0..n, w, h, true, None, &mut verts)))
    });
    let set_up = || {
        let mut tris = Vec::new();
        for t in &mesh.indices {
            let v = t.map(|i| verts.screen(i).unwrap().proj);
            if let Setup::Ready(tri) = setup_projected(
                v,
                || t.map(|i| verts.var(i, &shader)),
                || (),
                w,
                h,
                CullMode::Back,
            ) {
                tris.push(tri);
            }
        }
        tris
    };
    // The bunny lies inside the view volume, so no triangle needs clipping.
    g.bench_function("setup", |b| b.iter(set_up));
    let tris = set_up();
    let fb = Framebuffer::new(w, h).unwrap();
    let tiles = (fb.tiles_x() * fb.tiles_y()) as usize;
    let binned = || {
        let mut bins = Bins::new(tiles);
        for (k, t) in tris.iter().enumerate() {
            bin(&mut bins, k as u32, t, fb.tiles_x());
        }
        bins
    };
    g.bench_function("bin", |b| b.iter(binned));
    let bins = binned();
    let state = RasterState::default();
    let mut color = [[[0.0f32; 8]; 3]; 512];
    let mut depth = [1.0f32; 4096];
    let mut written = [0u64; TILE as usize];
    let mut scratch = raster::TileScratch::default();
    // One tile's triangles, rasterized and resolved with the instruction set `draw` uses.
    struct Tile<'a, S: illume::Shader> {
        shader: &'a S,
        tris: &'a [illume::internals::pipeline::setup::Triangle<S::Varyings, S::Face>],
        list: &'a [u32],
        target: TileTarget<'a>,
        state: &'a RasterState,
        scratch: &'a mut raster::TileScratch<S::Varyings, S::Face>,
    }
    impl<S: illume::Shader> simd::Kernel for Tile<'_, S> {
        type Output = u64;
        #[inline(always)]
        fn run<A: simd::Isa>(mut self, isa: A) -> u64 {
            let mut frags = 0;
            for &k in self.list {
                let tri = &self.tris[k as usize];
                frags += raster::rasterize(
                    isa,
                    self.shader,
                    tri,
                    &mut self.target,
                    self.state,
                    self.scratch,
                );
            }
            frags + raster::resolve(isa, self.shader, &mut self.target, self.scratch)
        }
    }
    g.bench_function("raster+shade", |b| {
        b.iter(|| {
            let mut frags = 0;
            for (i, list) in bins.lists.iter().enumerate() {
                depth.fill(1.0);
                let t = TILE as i32;
                let target = TileTarget {
                    color: &mut color,
                    depth: &mut depth,
                    written: &mut written,
                    origin: [
                        (i as i32 % fb.tiles_x() as i32) * t,
                        (i as i32 / fb.tiles_x() as i32) * t,
                    ],
                };
                frags += simd::dispatch(Tile {
                    shader: &shader,
                    tris: &tris,
                    list,
                    target,
                    state: &state,
                    scratch: &mut scratch,
                });
            }
            frags
        })
    });
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
