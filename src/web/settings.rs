//! The page's controls as plain settings, and the material and light they describe.

use glam::Vec3;

use crate::brdf::{CookTorrance, Distribution, Fresnel, Material, Reflection};
use crate::light::{
    AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, FlapFrame, Flaps, Light, Lighting,
    PointLight, SpotLight,
};

/// Which light the single light of the page is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LightKind {
    Directional,
    Point,
    Spot,
    Area,
}

/// Settings of the custom material.
#[derive(Clone, Copy, Debug)]
pub(super) struct MaterialSettings {
    pub(super) model: &'static str,
    pub(super) ka: f32,
    pub(super) kd: Vec3,
    pub(super) ks: f32,
    pub(super) n: f32,
    pub(super) roughness: f32,
    pub(super) ggx: bool,
    /// `None`: dielectric of index `ior`; else a metal of [`crate::brdf::METALS`].
    pub(super) metal: Option<&'static str>,
    pub(super) ior: f32,
    pub(super) two_sided: bool,
}

impl Default for MaterialSettings {
    fn default() -> Self {
        MaterialSettings {
            model: "phong",
            ka: 0.1,
            kd: Vec3::splat(0.7),
            ks: 0.5,
            n: 32.0,
            roughness: 0.3,
            ggx: false,
            metal: None,
            ior: 1.5,
            two_sided: false,
        }
    }
}

/// Settings of the light.
#[derive(Clone, Copy, Debug)]
pub(super) struct LightSettings {
    pub(super) kind: LightKind,
    /// Toward the light (directional).
    pub(super) toward: Vec3,
    /// Position in radii about the centre (point, spot, area).
    pub(super) position: Vec3,
    /// Spot aim point in radii about the centre.
    pub(super) aim: Vec3,
    pub(super) colour: Vec3,
    pub(super) intensity: f32,
    pub(super) exponent: f32,
    /// Cone half-angle in degrees; 0 = no cone.
    pub(super) cone: f32,
    pub(super) soft_edge: f32,
    /// World-frame flap ranges in radii about the centre: x, y, z as [min, max].
    pub(super) flaps: Option<[[f32; 2]; 3]>,
    /// Side of the square area light in radii.
    pub(super) area_size: f32,
    pub(super) area_samples: u32,
}

impl Default for LightSettings {
    fn default() -> Self {
        LightSettings {
            kind: LightKind::Directional,
            toward: Vec3::new(-1.0, 1.0, 1.0),
            position: Vec3::new(-1.5, 2.0, 2.0),
            aim: Vec3::ZERO,
            colour: Vec3::ONE,
            intensity: 1.0,
            exponent: 8.0,
            cone: 0.0,
            soft_edge: 0.0,
            flaps: None,
            area_size: 1.5,
            area_samples: 16,
        }
    }
}

impl MaterialSettings {
    /// The material these settings describe.
    pub(super) fn material(&self) -> Material {
        let m = self;
        let model = match m.model {
            "lambert" => Reflection::Lambert,
            "blinn-phong" => Reflection::BlinnPhong {
                n: m.n,
                normalized: false,
            },
            "cook-torrance" => Reflection::CookTorrance(CookTorrance {
                roughness: m.roughness,
                distribution: if m.ggx {
                    Distribution::Ggx
                } else {
                    Distribution::Beckmann
                },
                fresnel: m
                    .metal
                    .and_then(Fresnel::metal)
                    .unwrap_or(Fresnel::Dielectric { ior: m.ior }),
                ..CookTorrance::default()
            }),
            _ => Reflection::Phong {
                n: m.n,
                normalized: false,
            },
        };
        Material {
            ka: Vec3::splat(m.ka),
            kd: m.kd,
            ks: Vec3::splat(m.ks),
            model,
            two_sided: m.two_sided,
        }
    }
}

impl LightSettings {
    /// The page's one light, placed about a bounding sphere (centre `c`, radius `r`), and
    /// ambient intensity `ambient`.
    pub(super) fn lighting(&self, c: Vec3, r: f32, ambient: f32) -> Lighting {
        let l = self;
        let at = |p: Vec3| c + p * r;
        let intensity = l.colour * l.intensity;
        let light = match l.kind {
            LightKind::Directional => Light::Directional(DirectionalLight {
                direction: -l.toward.normalize_or_zero(),
                intensity,
            }),
            LightKind::Point => Light::Point(PointLight {
                position: at(l.position),
                intensity,
                attenuation: Attenuation::None,
            }),
            LightKind::Spot => Light::Spot(SpotLight {
                position: at(l.position),
                axis: at(l.aim) - at(l.position),
                exponent: l.exponent,
                intensity,
                attenuation: Attenuation::None,
                cone: (l.cone > 0.0).then_some(Cone {
                    half_angle_deg: l.cone,
                    soft_edge_deg: l.soft_edge.min(l.cone),

                    falloff: Default::default(),
                }),
                flaps: l.flaps.map(|f| {
                    let range = |i: usize| Some([c[i] + f[i][0] * r, c[i] + f[i][1] * r]);
                    Flaps {
                        x: range(0),
                        y: range(1),
                        z: range(2),
                        frame: FlapFrame::World,
                    }
                }),
            }),
            LightKind::Area => {
                // A square facing the centre; radiance scaled by d²/A so that it lights the
                // centre about as a point light of the same intensity would.
                let p = at(l.position);
                let to_centre = c - p;
                let d = to_centre.length();
                let nrm = to_centre.normalize_or(Vec3::NEG_Y);
                let up = if nrm.y.abs() < 0.999 {
                    Vec3::Y
                } else {
                    Vec3::Z
                };
                let u = up.cross(nrm).normalize() * (l.area_size * r);
                let v = nrm.cross(u).normalize() * (l.area_size * r);
                let area = (l.area_size * r).powi(2);
                Light::Area(AreaLight {
                    shape: AreaShape::Rect {
                        corner: p - 0.5 * (u + v),
                        edge_u: u,
                        edge_v: v,
                    },
                    radiance: intensity * (d * d / area.max(1e-12)),
                    samples: l.area_samples,
                    two_sided: false,
                })
            }
        };
        Lighting {
            ambient: Vec3::splat(ambient),
            lights: vec![light],
        }
    }
}
