//! Reflection models (lecture "Simpler Reflection Models"; Foley §16.1–16.2, §16.7):
//! unlit, Lambert, Phong, Blinn–Phong and Cook–Torrance, with RGB coefficients.
//!
//! [`Material::response`] gives, for one light direction, the weights that
//! [`crate::illumination::shade`] multiplies by the light's intensity `Ip·f`:
//! `Ip·f·(kd·diffuse + specular)`.
//!
//! # One- and two-sided lighting
//! One-sided (default): `(N·L)` means `max(N·L, 0)` and there is no specular term
//! where `N·L ≤ 0` (lecture "Important Note"). Two-sided: `abs(N·L)` is used, by
//! flipping `N` toward `L` before evaluating both terms. For Phong this leaves
//! `R = 2(N·L)N − L` unchanged (the sign cancels), for Blinn–Phong it uses `(−N·H)`
//! when lit from behind, and for Cook–Torrance the flipped normal is used throughout
//! (so a viewer on the other side of the surface than the light sees no highlight).
//!
//! # Scene files
//! [`Material`] deserialises from a flat TOML table:
//! ```toml
//! model = "cook-torrance"   # phong (default) | blinn-phong | lambert | cook-torrance
//!                           # | metallic-roughness (glTF's: kd = base colour, metallic = 0,
//!                           #   roughness = 0.5, ks = 1 for glTF's own) | unlit
//! ka = 0.1                  # defaults: ka 0.1, kd 0.7, ks 0.5 (number = grey, or [r, g, b])
//! kd = [0.7, 0.3, 0.2]
//! ks = 1.0
//! two-sided = false
//! # phong / blinn-phong only: n = 32, normalized = false
//! # cook-torrance only:
//! roughness = 0.3
//! distribution = "beckmann" # or "ggx"
//! fresnel = { metal = "copper" }   # or { ior = 1.5 } (default) or { n = [..], k = [..] }
//! fresnel-approx = "exact"  # or "schlick"
//! geometry = "cook-torrance" # or "smith"
//! ```
//! Keys that do not apply to the chosen model are errors, as are unknown keys and
//! invalid values (validation runs during parsing).

pub mod cook_torrance;
pub mod fresnel;
pub mod metallic_roughness;
pub mod microfacet;
pub mod phong;

pub use cook_torrance::{CookTorrance, Distribution, Geometry};
pub use fresnel::{Fresnel, FresnelApprox, METALS};
pub use metallic_roughness::MetallicRoughness;

use glam::Vec3;
use serde::Deserialize;

use crate::check::{check_colour, check_nonneg};
use crate::colour::Colour;

/// A surface's reflection coefficients and model.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "MaterialSpec")]
pub struct Material {
    /// Ambient coefficient `ka` (RGB), multiplies `Ia`.
    pub ka: Vec3,
    /// Diffuse coefficient `kd` (RGB); also the constant colour of [`Reflection::Unlit`].
    pub kd: Vec3,
    /// Specular coefficient `ks` (RGB).
    pub ks: Vec3,
    /// Reflection model.
    pub model: Reflection,
    /// Two-sided lighting (`abs(N·L)`); default one-sided (`max(N·L, 0)`).
    pub two_sided: bool,
}

/// Reflection model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reflection {
    /// Constant colour `kd`, lights and ambient ignored (MTL `illum 0`).
    Unlit,
    /// Ambient + diffuse only: `Ia·ka + Σ Ip·kd·(N·L)` (Foley eq. 16.5).
    Lambert,
    /// Phong: specular `ks·(R·V)^n` (Foley eq. 16.14); `normalized` multiplies the lobe
    /// by `(n + 2)/(2π)`.
    Phong {
        /// Specular exponent `n` (>= 0).
        n: f32,
        /// Multiply the lobe by `(n + 2)/(2π)`.
        normalized: bool,
    },
    /// Blinn–Phong: specular `ks·(N·H)^n`; `normalized` multiplies by `(n + 8)/(8π)`.
    BlinnPhong {
        /// Specular exponent `n` (>= 0).
        n: f32,
        /// Multiply the lobe by `(n + 8)/(8π)`.
        normalized: bool,
    },
    /// Cook–Torrance: specular `ks·(N·L)·ρs`, `ρs = F·D·G/(π (N·V)(N·L))`.
    CookTorrance(CookTorrance),
    /// glTF 2.0 metallic-roughness ([`MetallicRoughness`]): `kd` is the base colour, the
    /// diffuse `kd·(1 − m)(1 − F_d)/π·(N·L)`, the specular `ks·F·D·V·(N·L)` (GGX, separable
    /// Smith, Schlick with F0 = lerp(0.04, kd, m)); `ks` is 1 for a glTF material.
    MetallicRoughness(MetallicRoughness),
}

/// The weights of one light direction: reflected intensity = `Ip·f·(kd·diffuse + specular)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Response {
    /// The diffuse weight to be multiplied by `kd`: the cosine `(N·L)` (for glTF's
    /// metallic-roughness, `(1 − m)(1 − F_d)/π·(N·L)`).
    pub diffuse: f32,
    /// The whole specular term including `ks` (RGB).
    pub specular: Vec3,
}

impl Default for Material {
    /// `ka = 0.1`, `kd = 0.7`, `ks = 0.5`, Phong with `n = 32`, one-sided.
    fn default() -> Self {
        Material::phong(Vec3::splat(0.1), Vec3::splat(0.7), Vec3::splat(0.5), 32.0)
    }
}

impl Material {
    /// One-sided, unnormalised Phong material (Foley eq. 16.14).
    pub fn phong(ka: Vec3, kd: Vec3, ks: Vec3, n: f32) -> Self {
        Material {
            ka,
            kd,
            ks,
            model: Reflection::Phong {
                n,
                normalized: false,
            },
            two_sided: false,
        }
    }

    /// Unlit material of constant `colour` (stored as `kd`; `ka = ks = 0`).
    pub fn unlit(colour: Vec3) -> Self {
        Material {
            ka: Vec3::ZERO,
            kd: colour,
            ks: Vec3::ZERO,
            model: Reflection::Unlit,
            two_sided: false,
        }
    }

    /// What multiplies `kd·radiance·Φ` (the projected solid angle) for an area light's
    /// diffuse term: 1, except glTF's metallic-roughness, whose diffuse BRDF is
    /// `(1 − m)(1 − F_d)·c/π`, taken with `F_d` at normal incidence (0.04) since the area's
    /// directions vary.
    pub fn area_diffuse_weight(&self) -> f32 {
        match self.model {
            Reflection::MetallicRoughness(mr) => {
                (1.0 - mr.metallic) * (1.0 - metallic_roughness::DIELECTRIC_F0)
                    / std::f32::consts::PI
            }
            _ => 1.0,
        }
    }

    /// Whether the model has a specular term with non-zero `ks`.
    pub fn has_specular(&self) -> bool {
        !matches!(self.model, Reflection::Unlit | Reflection::Lambert) && self.ks != Vec3::ZERO
    }

    /// Diffuse and specular weights for unit normal `n`, unit `l` toward the light
    /// and unit `v` toward the viewer (a zero `v` gives no specular). Zero when the
    /// light is below the (one-sided) horizon; see the module docs for two-sided.
    pub fn response(&self, n: Vec3, l: Vec3, v: Vec3) -> Response {
        let mut n = n;
        let mut cos = n.dot(l);
        if self.two_sided && cos < 0.0 {
            n = -n;
            cos = -cos;
        }
        if cos.is_nan() || cos <= 0.0 {
            return Response::default();
        }
        let cos = cos.min(1.0);
        let spec_ok = v != Vec3::ZERO && self.ks != Vec3::ZERO;
        let specular = match &self.model {
            Reflection::Unlit => return Response::default(),
            Reflection::Lambert => Vec3::ZERO,
            _ if !spec_ok => Vec3::ZERO,
            Reflection::Phong { n: e, normalized } => {
                let mut s = phong::phong_lobe(n, l, v, *e);
                if *normalized {
                    s *= phong::phong_normalization(*e);
                }
                self.ks * s
            }
            Reflection::BlinnPhong { n: e, normalized } => {
                let mut s = phong::blinn_lobe(n, l, v, *e);
                if *normalized {
                    s *= phong::blinn_normalization(*e);
                }
                self.ks * s
            }
            Reflection::CookTorrance(ct) => ct.specular(self.ks, n, l, v),
            Reflection::MetallicRoughness(mr) => {
                let (diffuse, specular) = mr.response(self.kd, n, l, v);
                return Response {
                    diffuse,
                    specular: if spec_ok {
                        self.ks * specular
                    } else {
                        Vec3::ZERO
                    },
                };
            }
        };
        Response {
            diffuse: cos,
            specular,
        }
    }

    /// Rejects bad parameters with a message naming the field, e.g.
    /// `"n: must be >= 0, got -1"`, `"roughness: must be > 0, got 0"`.
    pub fn validate(&self) -> Result<(), String> {
        check_colour("ka", self.ka)?;
        check_colour("kd", self.kd)?;
        check_colour("ks", self.ks)?;
        match &self.model {
            Reflection::Unlit | Reflection::Lambert => Ok(()),
            Reflection::Phong { n, .. } | Reflection::BlinnPhong { n, .. } => check_nonneg("n", *n),
            Reflection::CookTorrance(ct) => ct.validate(),
            Reflection::MetallicRoughness(mr) => mr.validate(),
        }
    }
}

#[derive(Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
enum ModelName {
    Phong,
    BlinnPhong,
    Lambert,
    CookTorrance,
    MetallicRoughness,
    Unlit,
}

/// Flat material table; converted (and validated) by `TryFrom`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct MaterialSpec {
    model: Option<ModelName>,
    ka: Option<Colour>,
    kd: Option<Colour>,
    ks: Option<Colour>,
    two_sided: Option<bool>,
    n: Option<f32>,
    normalized: Option<bool>,
    roughness: Option<f32>,
    metallic: Option<f32>,
    distribution: Option<Distribution>,
    fresnel: Option<Fresnel>,
    fresnel_approx: Option<FresnelApprox>,
    geometry: Option<Geometry>,
}

impl TryFrom<MaterialSpec> for Material {
    type Error = String;

    fn try_from(s: MaterialSpec) -> Result<Material, String> {
        let model_name = s.model.unwrap_or(ModelName::Phong);
        let label = match model_name {
            ModelName::Phong => "phong",
            ModelName::BlinnPhong => "blinn-phong",
            ModelName::Lambert => "lambert",
            ModelName::CookTorrance => "cook-torrance",
            ModelName::MetallicRoughness => "metallic-roughness",
            ModelName::Unlit => "unlit",
        };
        let unused = |present: bool, field: &str| -> Result<(), String> {
            if present {
                Err(format!("{field}: not used by model = \"{label}\""))
            } else {
                Ok(())
            }
        };
        let is_phong = matches!(model_name, ModelName::Phong | ModelName::BlinnPhong);
        if !is_phong {
            unused(s.n.is_some(), "n")?;
            unused(s.normalized.is_some(), "normalized")?;
        }
        if model_name != ModelName::MetallicRoughness {
            unused(s.metallic.is_some(), "metallic")?;
        }
        if !matches!(
            model_name,
            ModelName::CookTorrance | ModelName::MetallicRoughness
        ) {
            unused(s.roughness.is_some(), "roughness")?;
        }
        if model_name != ModelName::CookTorrance {
            unused(s.distribution.is_some(), "distribution")?;
            unused(s.fresnel.is_some(), "fresnel")?;
            unused(s.fresnel_approx.is_some(), "fresnel-approx")?;
            unused(s.geometry.is_some(), "geometry")?;
        }
        let n = s.n.unwrap_or(32.0);
        let normalized = s.normalized.unwrap_or(false);
        let model = match model_name {
            ModelName::Phong => Reflection::Phong { n, normalized },
            ModelName::BlinnPhong => Reflection::BlinnPhong { n, normalized },
            ModelName::Lambert => Reflection::Lambert,
            ModelName::Unlit => Reflection::Unlit,
            ModelName::MetallicRoughness => Reflection::MetallicRoughness(MetallicRoughness {
                metallic: s.metallic.unwrap_or(0.0),
                roughness: s.roughness.unwrap_or(0.5),
            }),
            ModelName::CookTorrance => {
                let d = CookTorrance::default();
                Reflection::CookTorrance(CookTorrance {
                    roughness: s.roughness.unwrap_or(d.roughness),
                    distribution: s.distribution.unwrap_or(d.distribution),
                    fresnel: s.fresnel.unwrap_or(d.fresnel),
                    fresnel_approx: s.fresnel_approx.unwrap_or(d.fresnel_approx),
                    geometry: s.geometry.unwrap_or(d.geometry),
                })
            }
        };
        let m = Material {
            ka: s.ka.map(|c| c.0).unwrap_or(Vec3::splat(0.1)),
            kd: s.kd.map(|c| c.0).unwrap_or(Vec3::splat(0.7)),
            ks: s.ks.map(|c| c.0).unwrap_or(Vec3::splat(0.5)),
            model,
            two_sided: s.two_sided.unwrap_or(false),
        };
        m.validate()?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Material, String> {
        toml::from_str::<Material>(s).map_err(|e| e.to_string())
    }

    #[test]
    fn toml_metallic_roughness() {
        let m = parse("model = \"metallic-roughness\"\nmetallic = 1\nroughness = 0.3\nks = 1\n")
            .unwrap();
        assert_eq!(
            m.model,
            Reflection::MetallicRoughness(MetallicRoughness {
                metallic: 1.0,
                roughness: 0.3
            })
        );
        let e = parse("metallic = 0.5\n").unwrap_err();
        assert!(e.contains("metallic: not used by model = \"phong\""), "{e}");
        let e = parse("model = \"metallic-roughness\"\nmetallic = 2\n").unwrap_err();
        assert!(e.contains("metallic: must be in [0, 1], got 2"), "{e}");
    }

    #[test]
    fn toml_defaults_and_models() {
        assert_eq!(parse("").unwrap(), Material::default());
        let m = parse("model = \"blinn-phong\"\nn = 100\nnormalized = true\nks = [1, 0.5, 0.25]\ntwo-sided = true\n").unwrap();
        assert_eq!(
            m.model,
            Reflection::BlinnPhong {
                n: 100.0,
                normalized: true
            }
        );
        assert_eq!(m.ks, Vec3::new(1.0, 0.5, 0.25));
        assert!(m.two_sided);
        assert_eq!(
            parse("model = \"lambert\"").unwrap().model,
            Reflection::Lambert
        );
        assert_eq!(
            parse("model = \"unlit\"\nkd = 0.3").unwrap().kd,
            Vec3::splat(0.3)
        );
        let ct = parse(
            "model = \"cook-torrance\"\nroughness = 0.2\ndistribution = \"ggx\"\nfresnel = { metal = \"copper\" }\nfresnel-approx = \"schlick\"\ngeometry = \"smith\"\n",
        )
        .unwrap();
        assert_eq!(
            ct.model,
            Reflection::CookTorrance(CookTorrance {
                roughness: 0.2,
                distribution: Distribution::Ggx,
                fresnel: Fresnel::metal("copper").unwrap(),
                fresnel_approx: FresnelApprox::Schlick,
                geometry: Geometry::Smith,
            })
        );
        let ct = parse("model = \"cook-torrance\"\nfresnel = { ior = 1.33 }").unwrap();
        match ct.model {
            Reflection::CookTorrance(c) => {
                assert_eq!(c.fresnel, Fresnel::Dielectric { ior: 1.33 });
                assert_eq!(c.roughness, 0.3);
                assert_eq!(c.geometry, Geometry::CookTorrance);
            }
            other => panic!("{other:?}"),
        }
        let ct =
            parse("model = \"cook-torrance\"\nfresnel = { n = [0.2, 0.4, 1.4], k = 3 }").unwrap();
        match ct.model {
            Reflection::CookTorrance(c) => assert_eq!(
                c.fresnel,
                Fresnel::Conductor {
                    n: Vec3::new(0.2, 0.4, 1.4),
                    k: Vec3::splat(3.0)
                }
            ),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn toml_errors_name_the_field() {
        let e = parse("shininess = 3").unwrap_err();
        assert!(e.contains("unknown field `shininess`"), "{e}");
        let e = parse("n = -1").unwrap_err();
        assert!(e.contains("n: must be >= 0, got -1"), "{e}");
        let e = parse("kd = [0.5, -0.1, 0.2]").unwrap_err();
        assert!(e.contains("kd: must be >= 0, got -0.1"), "{e}");
        let e = parse("kd = [0.5, 0.2]").unwrap_err();
        assert!(e.contains("kd") || e.contains("[r, g, b]"), "{e}");
        let e = parse("model = \"cook-torrance\"\nroughness = 0").unwrap_err();
        assert!(e.contains("roughness: must be > 0, got 0"), "{e}");
        let e =
            parse("model = \"cook-torrance\"\nfresnel = { n = [1, -1, 1], k = 1 }").unwrap_err();
        assert!(e.contains("fresnel.n: must be >= 0, got -1"), "{e}");
        let e = parse("model = \"cook-torrance\"\nfresnel = { metal = \"tin\" }").unwrap_err();
        assert!(e.contains("fresnel.metal: unknown metal \"tin\""), "{e}");
        let e = parse("model = \"cook-torrance\"\nfresnel = { ior = 1.5, k = 1 }").unwrap_err();
        assert!(e.contains("fresnel: give exactly one"), "{e}");
        let e = parse("model = \"cook-torrance\"\nfresnel = { eta = 1.5 }").unwrap_err();
        assert!(e.contains("unknown field `eta`"), "{e}");
        let e = parse("model = \"phong\"\nroughness = 0.5").unwrap_err();
        assert!(
            e.contains("roughness: not used by model = \"phong\""),
            "{e}"
        );
        let e = parse("model = \"cook-torrance\"\nn = 5").unwrap_err();
        assert!(
            e.contains("n: not used by model = \"cook-torrance\""),
            "{e}"
        );
        let e = parse("model = \"toon\"").unwrap_err();
        assert!(e.contains("toon"), "{e}");
        let e = parse("model = \"cook-torrance\"\ndistribution = \"phong\"").unwrap_err();
        assert!(e.contains("phong") && e.contains("distribution"), "{e}");
    }

    #[test]
    fn validation() {
        let mut m = Material::phong(Vec3::splat(0.1), Vec3::splat(0.7), Vec3::splat(0.5), -1.0);
        assert_eq!(m.validate().unwrap_err(), "n: must be >= 0, got -1");
        m.model = Reflection::Phong {
            n: f32::NAN,
            normalized: false,
        };
        assert_eq!(m.validate().unwrap_err(), "n: must be finite, got NaN");
        m.model = Reflection::Lambert;
        m.ka = Vec3::new(0.0, -2.0, 0.0);
        assert_eq!(m.validate().unwrap_err(), "ka: must be >= 0, got -2");
        m.ka = Vec3::ZERO;
        m.ks = Vec3::NAN;
        assert!(m.validate().unwrap_err().starts_with("ks: must be finite"));
        assert!(Material::unlit(Vec3::ONE).validate().is_ok());
    }

    #[test]
    fn response_one_sided_and_two_sided() {
        let m = Material::default();
        let n = Vec3::Y;
        let l = Vec3::new(0.6, 0.8, 0.0);
        let v = Vec3::new(-0.6, 0.8, 0.0);
        let r = m.response(n, l, v);
        assert!((r.diffuse - 0.8).abs() < 1e-6);
        assert!((r.specular - Vec3::splat(0.5)).abs().max_element() < 1e-5);
        // Light below: nothing one-sided.
        let r = m.response(n, -l, v);
        assert_eq!(r, Response::default());
        // Two-sided: abs(N·L); the specular uses N flipped toward L.
        let two = Material {
            two_sided: true,
            ..m
        };
        let r = two.response(n, Vec3::new(0.6, -0.8, 0.0), Vec3::new(-0.6, -0.8, 0.0));
        assert!((r.diffuse - 0.8).abs() < 1e-6);
        assert!((r.specular - Vec3::splat(0.5)).abs().max_element() < 1e-5);
        // Zero view vector: diffuse only.
        let r = m.response(n, l, Vec3::ZERO);
        assert_eq!(r.specular, Vec3::ZERO);
        assert!((r.diffuse - 0.8).abs() < 1e-6);
    }

    /// Normalised Phong/Blinn multiply the lobe by (n+2)/(2π) and (n+8)/(8π).
    #[test]
    fn normalized_lobes() {
        let l = Vec3::Y;
        let v = Vec3::Y;
        let mut m = Material {
            model: Reflection::Phong {
                n: 10.0,
                normalized: true,
            },
            ..Material::default()
        };
        let r = m.response(Vec3::Y, l, v);
        assert!((r.specular.x - 0.5 * 12.0 / (2.0 * std::f32::consts::PI)).abs() < 1e-5);
        m.model = Reflection::BlinnPhong {
            n: 10.0,
            normalized: true,
        };
        let r = m.response(Vec3::Y, l, v);
        assert!((r.specular.x - 0.5 * 18.0 / (8.0 * std::f32::consts::PI)).abs() < 1e-5);
    }
}

/// A reflection model chosen on the command line (`--reflection`), applied over a scene's
/// materials by [`Material::with_model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Phong, (R·V)^n.
    Phong,
    /// Blinn–Phong, (N·H)^n.
    BlinnPhong,
    /// Cook–Torrance with Beckmann D.
    CookTorrance,
}

impl std::str::FromStr for ModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "phong" => Ok(ModelKind::Phong),
            "blinn-phong" => Ok(ModelKind::BlinnPhong),
            "cook-torrance" => Ok(ModelKind::CookTorrance),
            _ => Err(format!(
                "unknown reflection model {s:?} (phong, blinn-phong, cook-torrance)"
            )),
        }
    }
}

impl Material {
    /// The same material under another reflection model, keeping ka, kd, ks and the sides.
    /// Exponent and roughness are converted with the usual Beckmann–Phong correspondence
    /// n = 2/m² − 2 (Walter et al. 2007, eq. 33); unlit and Lambert materials stay as they are.
    pub fn with_model(&self, kind: ModelKind) -> Material {
        let n = match self.model {
            Reflection::Unlit | Reflection::Lambert => return self.clone(),
            Reflection::Phong { n, .. } | Reflection::BlinnPhong { n, .. } => n,
            Reflection::CookTorrance(ct) => {
                let m = ct.roughness.max(1e-3);
                (2.0 / (m * m) - 2.0).max(0.0)
            }
            // GGX α = roughness² against Beckmann m: the same correspondence (α ≈ m).
            Reflection::MetallicRoughness(mr) => {
                let m = (mr.roughness * mr.roughness).max(1e-3);
                (2.0 / (m * m) - 2.0).max(0.0)
            }
        };
        let model = match (kind, self.model) {
            (ModelKind::Phong, Reflection::Phong { .. })
            | (ModelKind::BlinnPhong, Reflection::BlinnPhong { .. })
            | (ModelKind::CookTorrance, Reflection::CookTorrance(_)) => self.model,
            (ModelKind::Phong, _) => Reflection::Phong {
                n,
                normalized: false,
            },
            (ModelKind::BlinnPhong, _) => Reflection::BlinnPhong {
                n,
                normalized: false,
            },
            (ModelKind::CookTorrance, _) => Reflection::CookTorrance(CookTorrance {
                roughness: (2.0 / (n + 2.0)).sqrt(),
                ..CookTorrance::default()
            }),
        };
        Material {
            model,
            ..self.clone()
        }
    }
}
