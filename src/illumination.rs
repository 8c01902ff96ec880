//! The shading equation shared by every shading frequency (flat, Gouraud, Phong
//! interpolation) and by the analytic ray-cast reference renderer.
//!
//! For a material with coefficients `ka`, `kd`, `ks` lit by ambient intensity `Ia`
//! and lights `i` whose intensity at the point (after attenuation, Warn falloff,
//! cone and flaps) is `Ip_i·f_i`, [`shade`] evaluates Foley eq. 16.14 per RGB channel:
//!
//! ```text
//! I = Ia·ka + Σ_i Ip_i·f_i·[kd·(N·L_i) + S_i]
//! ```
//!
//! where the specular term `S_i` is `ks·(R·V)^n` (Phong), `ks·(N·H)^n` (Blinn–Phong)
//! or `ks·(N·L)·ρs` (Cook–Torrance), see [`crate::brdf`]. Area lights replace the
//! diffuse sum by the exact Lambert polygon formula `kd·radiance·Φ` and estimate the
//! specular term with deterministic stratified samples, see [`crate::light::AreaLight`].

use glam::Vec3;

use crate::brdf::{Material, Reflection};
use crate::check::unit_or_zero;
use crate::light::{Light, Lighting};

/// Shades surface point `p` with normal `n` seen from unit direction `v` (toward the
/// viewer): `I = Ia·ka + Σ Ip·f·[kd·(N·L) + specular]` (Foley eq. 16.14).
///
/// * `n` may be unnormalised; a zero, NaN or infinite normal yields the ambient term only.
/// * `v` is normalised defensively; a zero `v` disables the specular terms.
/// * [`Reflection::Unlit`] returns `kd` and ignores every light (MTL `illum 0`).
///
/// The result is linear RGB, unclamped above except that it is always finite and
/// every channel is `>= 0` (NaN becomes 0, +inf becomes `f32::MAX`).
pub fn shade(material: &Material, lighting: &Lighting, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
    if let Reflection::Unlit = material.model {
        return sanitize(material.kd);
    }
    let mut out = lighting.ambient * material.ka;
    let Some(n) = n.try_normalize() else {
        return sanitize(out);
    };
    let v = unit_or_zero(v);
    for light in &lighting.lights {
        out += light_contribution(material, light, p, n, v);
    }
    sanitize(out)
}

/// One light's term `Ip·f·[kd·(N·L) + specular]` of eq. 16.14 (no ambient); `n` and
/// `v` must already be unit (or zero `v`). Area lights use `kd·radiance·Φ` for the
/// diffuse part (Lambert's polygon formula) plus sampled specular.
pub fn light_contribution(material: &Material, light: &Light, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
    if let Reflection::Unlit = material.model {
        return Vec3::ZERO;
    }
    match light {
        Light::Area(area) => {
            let mut phi = area.projected_solid_angle(p, n);
            if material.two_sided {
                // abs(N·L) analogue: light arriving from either side of the surface.
                phi += area.projected_solid_angle(p, -n);
            }
            let mut out = material.kd * area.radiance * (phi * material.area_diffuse_weight());
            if material.has_specular() && v != Vec3::ZERO {
                area.for_each_incident(p, |inc| {
                    out += inc.intensity * material.response(n, inc.l, v).specular;
                });
            }
            out
        }
        other => match other.incident(p) {
            Some(inc) => {
                let r = material.response(n, inc.l, v);
                inc.intensity * (material.kd * r.diffuse + r.specular)
            }
            None => Vec3::ZERO,
        },
    }
}

/// The three terms of eq. 16.14 apart, each with its coefficient: `ambient = Ia·ka`,
/// `diffuse = Σ Ip·f·kd·(N·L)` and `specular = Σ Ip·f·S`. Every model is linear in `ka`,
/// `kd` and `ks`, so a texture that scales a coefficient at a pixel scales its term
/// ([`Terms::modulated`]); this is how per-vertex and per-face shading take texture maps
/// sampled per fragment (OpenGL's modulate with a separate specular colour).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms {
    /// `Ia·ka` (zero for an unlit material).
    pub ambient: Vec3,
    /// The diffuse sum with `kd` (the constant colour `kd` for an unlit material).
    pub diffuse: Vec3,
    /// The specular sum with `ks`.
    pub specular: Vec3,
}

impl Terms {
    /// `ambient·fa + diffuse·fd + specular·fs` for the factors `[fa, fd, fs]`, made safe to
    /// store as [`shade`]'s result is.
    #[inline]
    pub fn modulated(&self, [fa, fd, fs]: [Vec3; 3]) -> Vec3 {
        sanitize(self.ambient * fa + self.diffuse * fd + self.specular * fs)
    }
}

/// [`shade`]'s equation with its three terms kept apart (same arguments and conventions).
pub fn shade_terms(material: &Material, lighting: &Lighting, p: Vec3, n: Vec3, v: Vec3) -> Terms {
    if let Reflection::Unlit = material.model {
        return Terms {
            diffuse: sanitize(material.kd),
            ..Default::default()
        };
    }
    let mut t = Terms {
        ambient: lighting.ambient * material.ka,
        ..Default::default()
    };
    let Some(n) = n.try_normalize() else {
        return t;
    };
    let v = unit_or_zero(v);
    for light in &lighting.lights {
        match light {
            Light::Area(area) => {
                let mut phi = area.projected_solid_angle(p, n);
                if material.two_sided {
                    phi += area.projected_solid_angle(p, -n);
                }
                t.diffuse += material.kd * area.radiance * (phi * material.area_diffuse_weight());
                if material.has_specular() && v != Vec3::ZERO {
                    area.for_each_incident(p, |inc| {
                        t.specular += inc.intensity * material.response(n, inc.l, v).specular;
                    });
                }
            }
            other => {
                if let Some(inc) = other.incident(p) {
                    let r = material.response(n, inc.l, v);
                    t.diffuse += inc.intensity * material.kd * r.diffuse;
                    t.specular += inc.intensity * r.specular;
                }
            }
        }
    }
    t
}

/// Makes a colour safe to store: NaN → 0, negative → 0, +inf → `f32::MAX`.
pub fn sanitize(c: Vec3) -> Vec3 {
    let f = |x: f32| {
        if x.is_nan() {
            0.0
        } else {
            x.clamp(0.0, f32::MAX)
        }
    };
    Vec3::new(f(c.x), f(c.y), f(c.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::{CookTorrance, Distribution, Fresnel, Geometry};
    use crate::light::{
        AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, FlapFrame, Flaps, PointLight,
        SpotLight,
    };

    fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).abs().max_element() <= tol * (1.0 + b.abs().max_element())
    }

    fn lit(lights: Vec<Light>) -> Lighting {
        Lighting {
            ambient: Vec3::splat(0.2),
            lights,
        }
    }

    fn point(pos: Vec3, i: Vec3) -> Light {
        Light::Point(PointLight {
            position: pos,
            intensity: i,
            attenuation: Attenuation::None,
        })
    }

    /// N = L = V: R = N so (R·V)^n = 1 and N·L = 1, hence I = Ia·ka + Ip·(kd + ks).
    #[test]
    fn facing_light_and_viewer_gives_ka_kd_ks_sum() {
        let ka = Vec3::new(0.1, 0.2, 0.3);
        let kd = Vec3::new(0.5, 0.4, 0.3);
        let ks = Vec3::new(0.3, 0.3, 0.2);
        let ip = Vec3::new(1.0, 0.9, 0.8);
        let l = lit(vec![point(Vec3::new(0.0, 0.0, 7.0), ip)]);
        for model in [
            Reflection::Phong {
                n: 32.0,
                normalized: false,
            },
            Reflection::BlinnPhong {
                n: 32.0,
                normalized: false,
            },
        ] {
            let m = Material {
                ka,
                kd,
                ks,
                model,
                two_sided: false,
            };
            let got = shade(&m, &l, Vec3::ZERO, Vec3::Z * 3.0, Vec3::Z);
            let want = Vec3::splat(0.2) * ka + ip * (kd + ks);
            assert!(close(got, want, 1e-5), "{got} vs {want}");
        }
    }

    /// Foley eq. 16.14 at a 60° light, viewer on the mirror direction: R·V = 1,
    /// N·L = cos 60° = 0.5, so I = Ia·ka + Ip·(kd·0.5 + ks).
    #[test]
    fn phong_mirror_direction_closed_form() {
        let m = Material::phong(Vec3::splat(0.1), Vec3::splat(0.7), Vec3::splat(0.5), 10.0);
        let a = 60f32.to_radians();
        let l = Vec3::new(a.sin(), a.cos(), 0.0);
        let v = Vec3::new(-a.sin(), a.cos(), 0.0);
        let lighting = Lighting {
            ambient: Vec3::ONE,
            lights: vec![Light::Directional(DirectionalLight {
                direction: -l,
                intensity: Vec3::ONE,
            })],
        };
        let got = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, v);
        assert!(close(got, Vec3::splat(0.1 + 0.35 + 0.5), 1e-5), "{got}");
        // Off the mirror direction by 10°: (R·V)^10 = cos^10(10°).
        let b = 50f32.to_radians();
        let v2 = Vec3::new(-b.sin(), b.cos(), 0.0);
        let got = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, v2);
        let want = 0.1 + 0.35 + 0.5 * 10f32.to_radians().cos().powi(10);
        assert!(close(got, Vec3::splat(want), 1e-5), "{got} vs {want}");
    }

    #[test]
    fn lambert_and_unlit() {
        let lighting = lit(vec![point(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE)]);
        let lam = Material {
            model: Reflection::Lambert,
            ..Material::default()
        };
        let got = shade(&lam, &lighting, Vec3::ZERO, Vec3::Y, Vec3::Y);
        assert!(close(got, Vec3::splat(0.2 * 0.1 + 0.7), 1e-6));
        let un = Material::unlit(Vec3::new(0.3, 0.6, 0.9));
        let got = shade(&un, &lighting, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        assert_eq!(got, Vec3::new(0.3, 0.6, 0.9));
    }

    /// One-sided: light behind the surface gives ambient only. Two-sided: |N·L|.
    #[test]
    fn one_and_two_sided() {
        let lighting = lit(vec![point(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE)]);
        let mut m = Material::phong(Vec3::splat(0.1), Vec3::splat(0.7), Vec3::splat(0.5), 8.0);
        let got = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, -Vec3::Y);
        assert!(close(got, Vec3::splat(0.02), 1e-6), "{got}");
        m.two_sided = true;
        // N flipped toward L: N·L = 1, R = -Y = V so (R·V)^n = 1.
        let got = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, -Vec3::Y);
        assert!(close(got, Vec3::splat(0.02 + 0.7 + 0.5), 1e-5), "{got}");
    }

    fn all_materials() -> Vec<Material> {
        let mut v = Vec::new();
        for &n in &[0.0, 1.0, 32.0, 10_000.0] {
            for normalized in [false, true] {
                v.push(Material {
                    model: Reflection::Phong { n, normalized },
                    ..Material::default()
                });
                v.push(Material {
                    model: Reflection::BlinnPhong { n, normalized },
                    ..Material::default()
                });
            }
        }
        for &roughness in &[1e-6, 1e-3, 0.05, 0.3, 1.0, 5.0] {
            for distribution in [Distribution::Beckmann, Distribution::Ggx] {
                for geometry in [Geometry::CookTorrance, Geometry::Smith] {
                    for fresnel in [
                        Fresnel::Dielectric { ior: 1.5 },
                        Fresnel::metal("gold").unwrap(),
                    ] {
                        v.push(Material {
                            model: Reflection::CookTorrance(CookTorrance {
                                roughness,
                                distribution,
                                fresnel,
                                geometry,
                                ..CookTorrance::default()
                            }),
                            ..Material::default()
                        });
                    }
                }
            }
        }
        v.push(Material {
            model: Reflection::Lambert,
            ..Material::default()
        });
        let two: Vec<Material> = v
            .iter()
            .map(|m| Material {
                two_sided: true,
                ..m.clone()
            })
            .collect();
        v.extend(two);
        v
    }

    fn all_lights() -> Vec<Light> {
        vec![
            point(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE),
            Light::Point(PointLight {
                position: Vec3::new(0.3, 0.01, 0.0),
                intensity: Vec3::ONE,
                attenuation: Attenuation::InverseSquare,
            }),
            Light::Directional(DirectionalLight {
                direction: Vec3::new(-1.0, -1e-7, 0.0),
                intensity: Vec3::ONE,
            }),
            Light::Spot(SpotLight {
                position: Vec3::new(0.0, 3.0, 0.0),
                axis: Vec3::NEG_Y,
                exponent: 4.0,
                intensity: Vec3::ONE,
                attenuation: Attenuation::Polynomial {
                    c1: 0.0,
                    c2: 0.0,
                    c3: 1.0,
                },
                cone: Some(Cone {
                    half_angle_deg: 30.0,
                    soft_edge_deg: 5.0,

                    falloff: Default::default(),
                }),
                flaps: Some(Flaps {
                    x: Some([-1.0, 1.0]),
                    y: None,
                    z: None,
                    frame: FlapFrame::Light,
                }),
            }),
            Light::Area(AreaLight {
                shape: AreaShape::Rect {
                    corner: Vec3::new(-1.0, -1.0, 0.5),
                    edge_u: Vec3::new(0.0, 2.0, 0.0),
                    edge_v: Vec3::new(2.0, 0.0, 0.0),
                },
                radiance: Vec3::ONE,
                samples: 9,
                two_sided: true,
            }),
            Light::Area(AreaLight {
                shape: AreaShape::Disk {
                    center: Vec3::new(0.0, 0.0, 0.0),
                    normal: Vec3::Z,
                    radius: 1.0,
                },
                radiance: Vec3::ONE,
                samples: 5,
                two_sided: false,
            }),
        ]
    }

    fn assert_sane(c: Vec3, what: &str) {
        assert!(c.is_finite(), "{what}: {c}");
        assert!(c.min_element() >= 0.0, "{what}: {c}");
        // Worst case: roughness clamped to 1e-3 at the grazing mirror direction,
        // D_max/(π·MIN_COSINE) ≈ 1e8 (see CookTorrance::dg_term); everything else is far lower.
        assert!(c.max_element() < 1e9, "{what}: {c}");
    }

    /// Grazing N·V, N·L, V·H; degenerate normals; light at the point; every
    /// material and light kind: finite, >= 0 and bounded.
    #[test]
    fn stability_sweep() {
        let eps = [0.0f32, 1e-8, 1e-4, 1e-2];
        let mut normals = vec![
            Vec3::ZERO,
            Vec3::NAN,
            Vec3::INFINITY,
            -Vec3::Y,
            Vec3::Y * 1e-30,
        ];
        for &e in &eps {
            normals.push(Vec3::new(e, 1.0, 0.0));
            normals.push(Vec3::new(1.0, e, 0.0));
        }
        let mut views = vec![Vec3::ZERO, Vec3::Y, -Vec3::Y];
        for &e in &eps {
            views.push(Vec3::new(-1.0, e, 0.0).normalize());
            views.push(Vec3::new(1.0, e, 0.0).normalize());
            views.push(Vec3::new(0.0, e, 1.0).normalize());
        }
        let lighting = Lighting {
            ambient: Vec3::splat(0.1),
            lights: all_lights(),
        };
        let points = [
            Vec3::ZERO,
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.3, 0.01, 0.0),
        ];
        for m in all_materials() {
            for &n in &normals {
                for &v in &views {
                    for &p in &points {
                        let c = shade(&m, &lighting, p, n, v);
                        assert_sane(c, &format!("{m:?} n={n} v={v} p={p}"));
                    }
                }
            }
        }
    }

    /// Phong-family output is bounded by Ia·ka + Ip·(kd + ks·norm) with norm the lobe
    /// normalisation (1, (n+2)/(2π) or (n+8)/(8π)), at any angle, including grazing.
    #[test]
    fn phong_family_bounded_at_grazing() {
        let angles = [0.0f32, 45.0, 89.0, 89.999, 90.0, 90.001, 179.0];
        for &n in &[0.0f32, 3.0, 10_000.0] {
            for normalized in [false, true] {
                for (model, norm) in [
                    (
                        Reflection::Phong { n, normalized },
                        crate::brdf::phong::phong_normalization(n),
                    ),
                    (
                        Reflection::BlinnPhong { n, normalized },
                        crate::brdf::phong::blinn_normalization(n),
                    ),
                ] {
                    for two_sided in [false, true] {
                        let m = Material {
                            model,
                            two_sided,
                            ..Material::default()
                        };
                        let norm = if normalized { norm } else { 1.0 };
                        let bound = 0.1 + 0.7 + 0.5 * norm + 1e-5;
                        for &a in &angles {
                            for &b in &angles {
                                let (a, b) = (a.to_radians(), b.to_radians());
                                let l = Vec3::new(a.sin(), a.cos(), 0.0);
                                let v = Vec3::new(-b.sin(), b.cos(), 0.0);
                                let lighting = Lighting {
                                    ambient: Vec3::ONE,
                                    lights: vec![Light::Directional(DirectionalLight {
                                        direction: -l,
                                        intensity: Vec3::ONE,
                                    })],
                                };
                                let c = shade(&m, &lighting, Vec3::ZERO, Vec3::Y, v);
                                assert!(c.is_finite() && c.min_element() >= 0.0);
                                assert!(c.max_element() <= bound, "{m:?} {l} {v}: {c}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// A light exactly at the surface point contributes nothing (L undefined).
    #[test]
    fn light_at_surface_point() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let lighting = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Point(PointLight {
                position: p,
                intensity: Vec3::ONE,
                attenuation: Attenuation::InverseSquare,
            })],
        };
        let c = shade(&Material::default(), &lighting, p, Vec3::Y, Vec3::Y);
        assert_eq!(c, Vec3::ZERO);
    }

    #[test]
    fn sanitize_clamps() {
        let c = sanitize(Vec3::new(f32::NAN, f32::INFINITY, -1.0));
        assert_eq!(c, Vec3::new(0.0, f32::MAX, 0.0));
    }
    /// The terms at N = L = V under one point light: ambient Ia·ka, diffuse Ip·kd, specular
    /// Ip·ks (the closed form of `facing_light_and_viewer_gives_ka_kd_ks_sum`, term by term),
    /// and their sum is `shade` for Phong, Cook–Torrance, Lambert, unlit and an area light.
    #[test]
    fn terms_split_the_equation() {
        let ka = Vec3::new(0.1, 0.2, 0.3);
        let kd = Vec3::new(0.5, 0.4, 0.3);
        let ks = Vec3::new(0.3, 0.3, 0.2);
        let ip = Vec3::new(1.0, 0.9, 0.8);
        let l = lit(vec![point(Vec3::new(0.0, 0.0, 7.0), ip)]);
        let m = Material::phong(ka, kd, ks, 32.0);
        let t = shade_terms(&m, &l, Vec3::ZERO, Vec3::Z, Vec3::Z);
        assert!(close(t.ambient, Vec3::splat(0.2) * ka, 1e-6));
        assert!(close(t.diffuse, ip * kd, 1e-6));
        assert!(close(t.specular, ip * ks, 1e-5));
        let half = Vec3::splat(0.5);
        assert!(close(
            t.modulated([Vec3::ONE, half, Vec3::ZERO]),
            t.ambient + t.diffuse * 0.5,
            1e-6
        ));
        let area = Light::Area(AreaLight {
            shape: AreaShape::Rect {
                corner: Vec3::new(-0.5, 2.0, -0.5),
                edge_u: Vec3::X,
                edge_v: Vec3::Z,
            },
            radiance: Vec3::splat(3.0),
            samples: 16,
            two_sided: true,
        });
        let ct = Material {
            model: Reflection::CookTorrance(CookTorrance {
                roughness: 0.3,
                distribution: Distribution::Beckmann,
                fresnel: Fresnel::Dielectric { ior: 1.5 },
                fresnel_approx: Default::default(),
                geometry: Geometry::CookTorrance,
            }),
            ..Material::phong(ka, kd, ks, 1.0)
        };
        for (m, l) in [
            (m.clone(), lit(vec![point(Vec3::new(1.0, 3.0, 2.0), ip)])),
            (ct, lit(vec![point(Vec3::new(1.0, 3.0, 2.0), ip), area])),
            (
                Material {
                    model: Reflection::Lambert,
                    ..m.clone()
                },
                l.clone(),
            ),
            (Material::unlit(kd), l.clone()),
        ] {
            let (p, n, v) = (
                Vec3::new(0.1, 0.0, 0.2),
                Vec3::new(0.1, 1.0, 0.2),
                Vec3::new(0.3, 1.0, 0.5),
            );
            let sum = shade_terms(&m, &l, p, n, v).modulated([Vec3::ONE; 3]);
            assert!(close(sum, shade(&m, &l, p, n, v), 1e-5), "{:?}", m.model);
        }
    }
}
