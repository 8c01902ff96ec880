//! The cost of texture maps: the spot cow (its `map_Kd`, 1024² with 11 mip levels) in the
//! common scene at 1920×1080, one frame per iteration, at each fixed frequency, textured and
//! with its maps removed (the same mesh, material and uvs).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use illume::{Frequency, RenderOptions, Renderer, Scene};

fn spot(c: &mut Criterion) {
    let textured = Scene::from_obj(Path::new("models/spot/spot_textured.obj")).unwrap();
    let mut plain = textured.clone();
    for o in &mut plain.objects {
        o.textures = Default::default();
    }
    let mut g = c.benchmark_group("spot_1920x1080");
    g.sample_size(20);
    for f in [Frequency::Face, Frequency::Vertex, Frequency::Fragment] {
        let opts = RenderOptions {
            width: 1920,
            height: 1080,
            shading: Some(f),
            ..Default::default()
        };
        for (name, scene) in [("textured", &textured), ("untextured", &plain)] {
            let mut r = Renderer::new(scene, &opts).unwrap();
            g.bench_function(format!("{}/{name}", f.name()), |b| b.iter(|| r.frame()));
        }
    }
    g.finish();
}

criterion_group!(benches, spot);
criterion_main!(benches);
