//! Builds a scene in code (a Phong plastic sphere and a Cook–Torrance copper one under a
//! point and a Warn spot light), renders it per vertex and per fragment, and measures each
//! against the analytic reference: the exact spheres ray-cast through the same pixel centres
//! and shaded by the same equation. The README's library section shows this code.
//!
//! ```text
//! cargo run --release --example accuracy
//! ```

use glam::{Mat4, Vec3};
use illume::brdf::{CookTorrance, Fresnel};
use illume::light::{Attenuation, Cone, PointLight, SpotLight};
use illume::reference::{self, Shape, Surface};
use illume::{
    primitives, Camera, Frequency, Light, Lighting, Material, Object, Reflection, RenderOptions,
    Renderer, Scene,
};

fn main() -> Result<(), illume::Error> {
    let plastic = Material::phong(
        Vec3::splat(0.1),
        Vec3::new(0.2, 0.4, 0.8),
        Vec3::splat(0.6),
        40.0,
    );
    // A metal: little diffuse, its colour from the conductor's Fresnel term.
    let copper = Material {
        ka: Vec3::new(0.02, 0.01, 0.005),
        kd: Vec3::new(0.1, 0.04, 0.02),
        ks: Vec3::ONE,
        model: Reflection::CookTorrance(CookTorrance {
            roughness: 0.25,
            fresnel: Fresnel::metal("copper").expect("a built-in metal"),
            ..Default::default()
        }),
        ..Material::default()
    };
    let left = Mat4::from_translation(Vec3::new(-1.2, 0.0, 0.0));
    let right = Mat4::from_translation(Vec3::new(1.2, 0.0, 0.0));
    let objects = vec![
        Object::new("plastic", primitives::uv_sphere(16, 32), plastic.clone()).with_transform(left),
        Object::new("copper", primitives::uv_sphere(16, 32), copper.clone()).with_transform(right),
    ];
    let mut scene = Scene::around(objects)?;
    scene.camera = Camera::perspective(Vec3::new(0.0, 1.0, 6.0), Vec3::ZERO, 40.0, 0.1, 100.0);
    scene.lighting = Lighting {
        ambient: Vec3::splat(0.2),
        lights: vec![
            Light::Point(PointLight::new(Vec3::new(-4.0, 4.0, 6.0), Vec3::splat(0.8))),
            Light::Spot(SpotLight {
                position: Vec3::new(0.0, 5.0, 2.0),
                axis: Vec3::new(0.0, -1.0, -0.4),
                exponent: 8.0,
                intensity: Vec3::ONE,
                attenuation: Attenuation::None,
                cone: Some(Cone {
                    half_angle_deg: 24.0,
                    soft_edge_deg: 2.0,

                    falloff: Default::default(),
                }),
                flaps: None,
            }),
        ],
    };
    // The exact surfaces the tessellated spheres approximate.
    let surfaces = [
        Surface {
            shape: Shape::Sphere,
            transform: left,
            material: plastic,
        },
        Surface {
            shape: Shape::Sphere,
            transform: right,
            material: copper,
        },
    ];
    let (w, h) = (512, 384);
    let exact = reference::render(&scene, &surfaces, w, h);
    for frequency in [Frequency::Vertex, Frequency::Fragment] {
        let opts = RenderOptions {
            width: w,
            height: h,
            shading: Some(frequency),
            ..Default::default()
        };
        let mut renderer = Renderer::new(&scene, &opts)?;
        let stats = renderer.median_frame(2, 11);
        let e = illume::compare(
            &renderer.image(),
            &exact.image,
            Some(&renderer.coverage()),
            Some(&exact.coverage),
        );
        println!(
            "{:8} {:6.2} ms  RMSE {:.2e}  PSNR {:.1} dB (sRGB)  {} silhouette pixels apart",
            frequency.name(),
            stats.frame_ms,
            e.rmse,
            e.psnr_srgb,
            e.coverage_mismatch
        );
        renderer
            .image()
            .save_png(format!("accuracy-{}.png", frequency.name()), false)?;
    }
    Ok(())
}
