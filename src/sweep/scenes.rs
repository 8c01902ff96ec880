//! The sweep's built-in scenes. Each gives the rasterized scene at a tessellation level and
//! the exact surfaces the analytic reference ray-casts.

use glam::{Mat4, Vec3};

use crate::brdf::{CookTorrance, Fresnel, Material, Reflection};
use crate::light::{
    AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, Light, Lighting, PointLight,
    SpotLight,
};
use crate::pipeline::CullMode;
use crate::reference::{Shape, Surface};
use crate::scene::Frequency;
use crate::scene::{primitives, Camera, Object, Scene};

/// A built-in sweep scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuiltIn {
    /// A sphere with a tight Phong highlight (n = 200) under a point light.
    Highlight,
    /// A plane under a Warn spot light with an 18° cone.
    Spot,
    /// A Cook–Torrance copper sphere lit at grazing incidence.
    Copper,
    /// A plane under a rectangular area light.
    Area,
}

impl BuiltIn {
    /// Every built-in scene.
    pub const ALL: [BuiltIn; 4] = [
        BuiltIn::Highlight,
        BuiltIn::Spot,
        BuiltIn::Copper,
        BuiltIn::Area,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BuiltIn::Highlight => "highlight",
            BuiltIn::Spot => "spot",
            BuiltIn::Copper => "copper",
            BuiltIn::Area => "area",
        }
    }

    /// Looks a scene up by name.
    pub fn from_name(s: &str) -> Option<BuiltIn> {
        BuiltIn::ALL.into_iter().find(|b| b.name() == s)
    }

    /// Tessellation levels: sphere stacks (slices = 2·stacks) or plane cells per side.
    pub fn levels(self, quick: bool) -> Vec<u32> {
        let sphere: &[u32] = if quick {
            &[8, 16, 32, 64, 128, 256]
        } else {
            &[8, 16, 32, 64, 128, 256, 512, 1024]
        };
        let plane: &[u32] = if quick {
            &[1, 2, 4, 8, 16, 32, 64, 128]
        } else {
            &[1, 2, 4, 8, 16, 32, 64, 128, 256, 512]
        };
        match self {
            BuiltIn::Highlight | BuiltIn::Copper => sphere.to_vec(),
            BuiltIn::Spot | BuiltIn::Area => plane.to_vec(),
        }
    }

    /// A label for a level ("64×128" or "16²").
    pub fn level_label(self, level: u32) -> String {
        match self {
            BuiltIn::Highlight | BuiltIn::Copper => format!("{level}×{}", 2 * level),
            BuiltIn::Spot | BuiltIn::Area => format!("{level}²"),
        }
    }

    /// The rasterized scene at `level` and the exact surfaces of the reference.
    pub fn build(self, level: u32) -> (Scene, Vec<Surface>) {
        let (material, lighting, camera, shape, transform) = match self {
            BuiltIn::Highlight => (
                Material::phong(
                    Vec3::splat(0.1),
                    Vec3::new(0.6, 0.15, 0.1),
                    Vec3::splat(0.7),
                    200.0,
                ),
                Lighting {
                    ambient: Vec3::ONE,
                    lights: vec![Light::Point(PointLight {
                        position: Vec3::new(2.0, 2.5, 4.0),
                        intensity: Vec3::ONE,
                        attenuation: Attenuation::None,
                    })],
                },
                Camera::perspective(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0, 0.5, 10.0),
                Shape::Sphere,
                Mat4::IDENTITY,
            ),
            BuiltIn::Spot => (
                Material::phong(Vec3::splat(0.05), Vec3::splat(0.8), Vec3::splat(0.2), 20.0),
                Lighting {
                    ambient: Vec3::ONE,
                    lights: vec![Light::Spot(SpotLight {
                        position: Vec3::new(0.3, 2.0, 0.2),
                        axis: Vec3::new(-0.1, -1.0, -0.05),
                        exponent: 8.0,
                        intensity: Vec3::ONE,
                        attenuation: Attenuation::None,
                        cone: Some(Cone {
                            half_angle_deg: 18.0,
                            soft_edge_deg: 0.0,

                            falloff: Default::default(),
                        }),
                        flaps: None,
                    })],
                },
                Camera::perspective(Vec3::new(0.0, 2.2, 2.2), Vec3::ZERO, 45.0, 0.5, 10.0),
                Shape::Plane,
                Mat4::from_scale(Vec3::splat(1.5)),
            ),
            BuiltIn::Copper => {
                let fresnel = Fresnel::metal("copper").expect("copper in the table");
                let theta = 150f32.to_radians();
                (
                    Material {
                        ka: Vec3::splat(0.02),
                        kd: Vec3::new(0.05, 0.02, 0.01),
                        ks: Vec3::ONE,
                        model: Reflection::CookTorrance(CookTorrance {
                            roughness: 0.2,
                            fresnel,
                            ..CookTorrance::default()
                        }),
                        two_sided: false,
                    },
                    Lighting {
                        ambient: Vec3::ONE,
                        // 150° from the viewer: the highlight sits at 75° incidence.
                        lights: vec![Light::Directional(DirectionalLight {
                            direction: -Vec3::new(theta.sin(), 0.2, theta.cos()).normalize(),
                            intensity: Vec3::splat(2.0),
                        })],
                    },
                    Camera::perspective(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0, 0.5, 10.0),
                    Shape::Sphere,
                    Mat4::IDENTITY,
                )
            }
            BuiltIn::Area => (
                Material::phong(
                    Vec3::splat(0.05),
                    Vec3::new(0.7, 0.7, 0.65),
                    Vec3::splat(0.3),
                    50.0,
                ),
                Lighting {
                    ambient: Vec3::ONE,
                    lights: vec![Light::Area(AreaLight {
                        shape: AreaShape::Rect {
                            corner: Vec3::new(-0.5, 0.6, -0.3),
                            edge_u: Vec3::new(0.8, 0.0, 0.0),
                            edge_v: Vec3::new(0.0, 0.0, 0.5),
                        },
                        radiance: Vec3::splat(1.5),
                        samples: 16,
                        two_sided: false,
                    })],
                },
                Camera::perspective(Vec3::new(0.0, 2.0, 2.0), Vec3::ZERO, 45.0, 0.5, 10.0),
                Shape::Plane,
                Mat4::from_scale(Vec3::splat(1.5)),
            ),
        };
        let mesh = match shape {
            Shape::Sphere => primitives::uv_sphere(level, 2 * level),
            Shape::Plane => primitives::plane(level),
            Shape::Cube => primitives::cube(),
        };
        let object = Object::new(self.name(), mesh, material.clone()).with_transform(transform);
        let scene = Scene {
            camera,
            lighting,
            background: Vec3::ZERO,
            objects: vec![object],
            cull: CullMode::Back,
            shading: Frequency::Fragment,
            size: None,
        };
        (
            scene,
            vec![Surface {
                shape,
                transform,
                material,
            }],
        )
    }
}
