//! What each reflection model and light type costs per evaluation of the shading equation
//! (`illume::internals::illumination::shade`), the unit of work of every frequency: per face, per vertex
//! or per fragment. A scene pays only for what it holds — a Lambert material skips the
//! specular term, a scene without area lights never runs their code — and these numbers show
//! by how much. The second group runs the same points through the 8-lane batch path
//! ([`illume::internals::shading::BatchPlan`]) for the models and lights it covers.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::Vec3;
use illume::brdf::{CookTorrance, Fresnel, Reflection};
use illume::internals::illumination::shade;
use illume::internals::shading::{BatchPlan, BatchRun};
use illume::light::{
    AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, PointLight, SpotLight,
};
use illume::raster::LANES;
use illume::{Camera, Light, Lighting, Material};

fn materials() -> Vec<(&'static str, Material)> {
    let phong = Material::phong(Vec3::splat(0.1), Vec3::splat(0.6), Vec3::splat(0.4), 32.0);
    vec![
        (
            "lambert",
            Material {
                model: Reflection::Lambert,
                ..phong.clone()
            },
        ),
        ("phong", phong.clone()),
        (
            "blinn-phong",
            Material {
                model: Reflection::BlinnPhong {
                    n: 32.0,
                    normalized: false,
                },
                ..phong.clone()
            },
        ),
        (
            "cook-torrance",
            Material {
                model: Reflection::CookTorrance(CookTorrance {
                    fresnel: Fresnel::metal("copper").unwrap(),
                    ..CookTorrance::default()
                }),
                ..phong
            },
        ),
    ]
}

fn lights() -> Vec<(&'static str, Light)> {
    vec![
        (
            "directional",
            Light::Directional(DirectionalLight {
                direction: Vec3::new(0.3, -1.0, -0.5),
                intensity: Vec3::ONE,
            }),
        ),
        (
            "point",
            Light::Point(PointLight {
                position: Vec3::new(1.0, 3.0, 2.0),
                intensity: Vec3::ONE,
                attenuation: Attenuation::InverseSquare,
            }),
        ),
        (
            "spot-cone",
            Light::Spot(SpotLight {
                position: Vec3::new(0.0, 3.0, 0.0),
                axis: -Vec3::Y,
                exponent: 8.0,
                intensity: Vec3::ONE,
                attenuation: Attenuation::None,
                cone: Some(Cone {
                    half_angle_deg: 40.0,
                    soft_edge_deg: 0.0,

                    falloff: Default::default(),
                }),
                flaps: None,
            }),
        ),
        (
            "area-16",
            Light::Area(AreaLight {
                shape: AreaShape::Rect {
                    corner: Vec3::new(-0.5, 2.0, -0.5),
                    edge_u: Vec3::X,
                    edge_v: Vec3::Z,
                },
                radiance: Vec3::ONE,
                samples: 16,
                two_sided: false,
            }),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("shade");
    // 64 surface points over a hemisphere-ish patch, so branches see varied inputs.
    let pts: Vec<(Vec3, Vec3)> = (0..64)
        .map(|i| {
            let t = i as f32 / 64.0 * std::f32::consts::TAU;
            let n = Vec3::new(0.4 * t.cos(), 1.0, 0.4 * t.sin()).normalize();
            (Vec3::new(t.cos(), 0.0, t.sin()) * 0.5, n)
        })
        .collect();
    let v = Vec3::new(0.0, 1.0, 1.0).normalize();
    for (ln, light) in lights() {
        let lighting = Lighting {
            ambient: Vec3::ONE,
            lights: vec![light],
        };
        for (mn, m) in materials() {
            g.bench_function(format!("{mn}/{ln}"), |b| {
                b.iter(|| {
                    let mut acc = Vec3::ZERO;
                    for (p, n) in &pts {
                        acc += shade(std::hint::black_box(&m), &lighting, *p, *n, v);
                    }
                    acc
                })
            });
        }
    }
    g.finish();

    // The same 64 points through the batch path (8 lanes a call) where it applies: what a
    // per-fragment or per-vertex Phong/Blinn/Lambert shader pays per point.
    let mut g = c.benchmark_group("shade_batch8");
    let camera = Camera::perspective(Vec3::new(0.0, 3.0, 3.0), Vec3::ZERO, 45.0, 0.1, 100.0);
    let lanes: Vec<[[[f32; LANES]; 3]; 2]> = pts
        .chunks_exact(LANES)
        .map(|c| {
            let p = std::array::from_fn(|k| std::array::from_fn(|i| c[i].0[k]));
            let n = std::array::from_fn(|k| std::array::from_fn(|i| c[i].1[k]));
            [p, n]
        })
        .collect();
    for (ln, light) in lights() {
        let lighting = Lighting {
            ambient: Vec3::ONE,
            lights: vec![light],
        };
        for (mn, m) in materials() {
            let Some(plan) = BatchPlan::new(&m, &lighting, &camera) else {
                continue;
            };
            g.bench_function(format!("{mn}/{ln}"), |b| {
                b.iter(|| {
                    let mut acc = Vec3::ZERO;
                    let mut out = [[0.0f32; LANES]; 3];
                    for [p, n] in &lanes {
                        plan.shade(
                            std::hint::black_box(&m),
                            &lighting,
                            &camera,
                            [&p[0], &p[1], &p[2]],
                            [&n[0], &n[1], &n[2]],
                            0xFF,
                            &mut out,
                        );
                        acc += Vec3::from_array(out.map(|c| c.iter().sum()));
                    }
                    acc
                })
            });
            // Two runs per call, interleaved (what the resolve pass does).
            g.bench_function(format!("{mn}/{ln}/pairs"), |b| {
                b.iter(|| {
                    let mut acc = Vec3::ZERO;
                    let mut out = [[[0.0f32; LANES]; 3]; 2];
                    for pair in lanes.chunks_exact(2) {
                        let [oa, ob] = &mut out;
                        let [[pa, na], [pb, nb]] = [&pair[0], &pair[1]];
                        plan.shade_pair(
                            std::hint::black_box(&m),
                            &lighting,
                            &camera,
                            [
                                BatchRun::new(pa, na, 0xFF, oa),
                                BatchRun::new(pb, nb, 0xFF, ob),
                            ],
                        );
                        for o in &out {
                            acc += Vec3::from_array(o.map(|c| c.iter().sum()));
                        }
                    }
                    acc
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
