//! Builds a scene in code — three spheres, one per shading frequency, under a point light —
//! and writes `spheres.png`.
//!
//! ```text
//! cargo run --release --example spheres
//! ```

use glam::{Mat4, Vec3};
use illume::light::{Attenuation, PointLight};
use illume::primitives::uv_sphere;
use illume::{Camera, Frequency, Light, Lighting, Material, Object, RenderOptions, Scene};

fn main() -> Result<(), illume::Error> {
    let material = Material::phong(
        Vec3::splat(0.1),
        Vec3::new(0.2, 0.4, 0.8),
        Vec3::splat(0.6),
        40.0,
    );
    // A coarse sphere shows the difference between the frequencies.
    let objects = Frequency::ALL
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            let mut o = Object::new(f.name(), uv_sphere(8, 16), material.clone()).with_transform(
                Mat4::from_translation(Vec3::new(2.2 * (i as f32 - 1.0), 0.0, 0.0)),
            );
            o.shading = Some(f);
            o
        })
        .collect();
    let scene = Scene {
        camera: Camera::perspective(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, 38.0, 0.1, 100.0),
        lighting: Lighting {
            ambient: Vec3::ONE,
            lights: vec![Light::Point(PointLight {
                position: Vec3::new(-4.0, 4.0, 6.0),
                intensity: Vec3::ONE,
                attenuation: Attenuation::None,
            })],
        },
        background: Vec3::splat(0.02),
        objects,
        cull: illume::CullMode::Back,
        shading: Frequency::Fragment,
        size: None,
    };
    let image = illume::render(
        &scene,
        &RenderOptions {
            width: 900,
            height: 320,
            ..Default::default()
        },
    )?;
    image.save_png("spheres.png", false)?;
    println!("wrote spheres.png (flat, gouraud, phong from left to right)");
    Ok(())
}
