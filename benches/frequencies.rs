//! Baseline: the Stanford bunny in the common scene at 1920×1080, one frame per iteration,
//! at each shading frequency (clear + one draw; no file I/O).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use illume::Renderer;
use illume::{Frequency, RenderOptions, Scene};

fn bunny(c: &mut Criterion) {
    let scene = Scene::from_obj(Path::new("models/stanford-bunny/stanford-bunny.obj")).unwrap();
    let mut g = c.benchmark_group("bunny_1920x1080");
    g.sample_size(20);
    for f in Frequency::ALL {
        let opts = RenderOptions {
            width: 1920,
            height: 1080,
            shading: Some(f),
            ..Default::default()
        };
        let mut r = Renderer::new(&scene, &opts).unwrap();
        g.bench_function(f.name(), |b| b.iter(|| r.frame()));
    }
    g.finish();
}

criterion_group!(benches, bunny);
criterion_main!(benches);
