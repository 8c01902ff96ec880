//! Light sources (lecture "Simpler Light Models"; Foley §16.1): point, directional,
//! Warn spot (Foley §16.1.6, Figs. 16.14–16.15) and area lights.
//!
//! Every non-area light reduces, at a surface point `p`, to an [`Incident`]: a unit
//! direction `L` toward the light and the intensity `Ip·f` that arrives from it after
//! attenuation, Warn falloff, cone and flaps. Area lights are handled by
//! [`AreaLight::projected_solid_angle`] (exact diffuse) and
//! [`AreaLight::for_each_incident`] (sampled specular).
//!
//! # Scene files
//! [`Light`] and [`Lighting`] deserialise from TOML tables such as
//! ```toml
//! [[light]]
//! type = "spot"             # point | directional | spot | area
//! position = [0, 4, 0]
//! axis = [0, -1, 0]
//! exponent = 4
//! intensity = [1, 0.9, 0.8] # or one number (grey)
//! attenuation = { c1 = 1, c2 = 0.1, c3 = 0.01 }  # or "inverse-square", or { range = 10 }
//!                           # (glTF's windowed 1/d²); omitted = none
//! cone = { half-angle = 18, soft-edge = 0 }      # or cone = 18
//! flaps = { x = [-1, 1], z = [-1, 1], frame = "world" }
//! ```
//! Unknown keys, keys that do not belong to the given `type`, and invalid values are
//! errors naming the key (validation runs during parsing).

mod area;
mod directional;
mod point;
mod spot;

pub use area::{stratified, AreaLight, AreaShape, EmitterSample, DISK_POLYGON_SIDES};
pub use directional::DirectionalLight;
pub use point::PointLight;
pub use spot::{Cone, ConeFalloff, FlapFrame, Flaps, SpotLight};

use glam::Vec3;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

use crate::check::{check_colour, check_nonneg};
use crate::colour::Colour;

/// A light source of any kind.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "LightSpec")]
pub enum Light {
    /// Point light radiating equally in all directions.
    Point(PointLight),
    /// Directional light (point light at infinity).
    Directional(DirectionalLight),
    /// Warn spot light with optional cone and flaps.
    Spot(SpotLight),
    /// Area light (rectangle, disk or convex polygon), no shadows.
    Area(AreaLight),
}

/// Distance attenuation `f_att` of point and spot lights.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Attenuation {
    /// `f_att = 1` (Foley's default point source).
    #[default]
    None,
    /// `f_att = min(1, 1/(c1 + c2·d + c3·d²))` (Foley eq. 16.8).
    Polynomial {
        /// Constant coefficient.
        c1: f32,
        /// Linear coefficient.
        c2: f32,
        /// Quadratic coefficient.
        c3: f32,
    },
    /// `f_att = 1/d²` (physical falloff; `d` is clamped to at least [`MIN_DISTANCE`]).
    InverseSquare,
    /// `f_att = clamp(1 − (d/range)⁴, 0, 1)²/d²`: glTF `KHR_lights_punctual`'s inverse square
    /// with its `range` window (zero from `range` on, `d` clamped as for `InverseSquare`).
    Windowed {
        /// Distance beyond which the light has no effect (> 0).
        range: f32,
    },
}

/// Smallest distance used by [`Attenuation::InverseSquare`], so `1/d²` stays finite.
pub const MIN_DISTANCE: f32 = 1e-6;

impl Attenuation {
    /// The attenuation factor at distance `d` (eq. 16.8 for the polynomial form).
    pub fn factor(&self, d: f32) -> f32 {
        match *self {
            Attenuation::None => 1.0,
            Attenuation::Polynomial { c1, c2, c3 } => {
                let denom = c1 + c2 * d + c3 * d * d;
                if denom > 1.0 {
                    1.0 / denom
                } else if denom >= 0.0 {
                    1.0 // min(1, 1/denom) with denom in [0, 1]
                } else {
                    0.0 // only reachable with invalid negative coefficients
                }
            }
            Attenuation::InverseSquare => {
                let d = d.max(MIN_DISTANCE);
                1.0 / (d * d)
            }
            Attenuation::Windowed { range } => {
                let d = d.max(MIN_DISTANCE);
                let r = d / range;
                let w = (1.0 - (r * r) * (r * r)).clamp(0.0, 1.0);
                w * w / (d * d)
            }
        }
    }

    /// Rejects negative or non-finite coefficients, or all three zero.
    pub fn validate(&self) -> Result<(), String> {
        if let Attenuation::Windowed { range } = *self {
            crate::check::check_positive("attenuation.range", range)?;
        }
        if let Attenuation::Polynomial { c1, c2, c3 } = *self {
            check_nonneg("attenuation.c1", c1)?;
            check_nonneg("attenuation.c2", c2)?;
            check_nonneg("attenuation.c3", c3)?;
            if c1 + c2 + c3 <= 0.0 {
                return Err("attenuation: c1, c2 and c3 must not all be 0".into());
            }
        }
        Ok(())
    }
}

/// Light arriving at a surface point from one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incident {
    /// Unit vector from the surface point toward the light (`L`).
    pub l: Vec3,
    /// Intensity `Ip·f` after attenuation, Warn falloff, cone and flaps (RGB).
    pub intensity: Vec3,
    /// Distance to the light (`f32::INFINITY` for directional lights).
    pub distance: f32,
}

/// Everything that lights a scene: ambient intensity `Ia` and the light list.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "LightingSpec")]
pub struct Lighting {
    /// Ambient intensity `Ia` (Foley eq. 16.1); TOML key `ambient`, default 1 as in
    /// Foley's figures (`Ia = 1`, with the material's `ka` setting the level).
    pub ambient: Vec3,
    /// The lights; TOML key `light` (an array of tables `[[light]]`) or `lights`.
    pub lights: Vec<Light>,
}

impl Default for Lighting {
    /// `Ia = 1`, no lights.
    fn default() -> Self {
        Lighting {
            ambient: Vec3::ONE,
            lights: Vec::new(),
        }
    }
}

impl Lighting {
    /// Validates `ambient` and every light; light errors are prefixed `light[i].`.
    pub fn validate(&self) -> Result<(), String> {
        check_colour("ambient", self.ambient)?;
        for (i, l) in self.lights.iter().enumerate() {
            l.validate().map_err(|e| format!("light[{i}].{e}"))?;
        }
        Ok(())
    }
}

impl Light {
    /// Rejects bad parameters with a message naming the field, e.g.
    /// `"exponent: must be >= 0, got -1"`.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Light::Point(l) => l.validate(),
            Light::Directional(l) => l.validate(),
            Light::Spot(l) => l.validate(),
            Light::Area(l) => l.validate(),
        }
    }

    /// The light arriving at `p`, or `None` if none does (or `L` is undefined, e.g. the
    /// light sits exactly at `p`). Area lights return `None`: use
    /// [`AreaLight::projected_solid_angle`] and [`AreaLight::for_each_incident`].
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        match self {
            Light::Point(l) => l.incident(p),
            Light::Directional(l) => l.incident(p),
            Light::Spot(l) => l.incident(p),
            Light::Area(_) => None,
        }
    }
}

/// Unit direction and distance from `p` to `position`, `None` if they coincide or
/// are not finite.
pub(crate) fn toward(position: Vec3, p: Vec3) -> Option<(Vec3, f32)> {
    let to = position - p;
    let d = to.length();
    if d > 0.0 && d.is_finite() {
        let l = to / d;
        l.is_finite().then_some((l, d))
    } else {
        None
    }
}

// ---------------------------------------------------------------------------
// serde
// ---------------------------------------------------------------------------

impl<'de> Deserialize<'de> for Attenuation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(AttenuationVisitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PolynomialSpec {
    #[serde(default)]
    c1: f32,
    #[serde(default)]
    c2: f32,
    #[serde(default)]
    c3: f32,
    range: Option<f32>,
}

struct AttenuationVisitor;

impl<'de> Visitor<'de> for AttenuationVisitor {
    type Value = Attenuation;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("\"none\", \"inverse-square\", a table { c1, c2, c3 } or { range }")
    }

    fn visit_str<E: de::Error>(self, s: &str) -> Result<Attenuation, E> {
        match s {
            "none" => Ok(Attenuation::None),
            "inverse-square" => Ok(Attenuation::InverseSquare),
            other => Err(E::unknown_variant(other, &["none", "inverse-square"])),
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Attenuation, A::Error> {
        let p = PolynomialSpec::deserialize(de::value::MapAccessDeserializer::new(map))?;
        let a = match p.range {
            Some(range) if p.c1 == 0.0 && p.c2 == 0.0 && p.c3 == 0.0 => {
                Attenuation::Windowed { range }
            }
            Some(_) => {
                return Err(de::Error::custom(
                    "attenuation: range (glTF's windowed 1/d²) takes no c1, c2, c3",
                ))
            }
            None => Attenuation::Polynomial {
                c1: p.c1,
                c2: p.c2,
                c3: p.c3,
            },
        };
        a.validate().map_err(de::Error::custom)?;
        Ok(a)
    }
}

#[derive(Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum LightType {
    Point,
    Directional,
    Spot,
    Area,
}

impl LightType {
    fn name(self) -> &'static str {
        match self {
            LightType::Point => "point",
            LightType::Directional => "directional",
            LightType::Spot => "spot",
            LightType::Area => "area",
        }
    }
}

/// Flat `[[light]]` table; converted (and validated) by `TryFrom`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct LightSpec {
    #[serde(rename = "type")]
    kind: LightType,
    position: Option<Vec3>,
    direction: Option<Vec3>,
    axis: Option<Vec3>,
    intensity: Option<Colour>,
    attenuation: Option<Attenuation>,
    exponent: Option<f32>,
    cone: Option<Cone>,
    flaps: Option<Flaps>,
    shape: Option<AreaShape>,
    radiance: Option<Colour>,
    samples: Option<u32>,
    two_sided: Option<bool>,
}

fn required<T>(v: Option<T>, field: &str, kind: LightType) -> Result<T, String> {
    v.ok_or_else(|| format!("{field}: required for type = \"{}\"", kind.name()))
}

fn unused(present: bool, field: &str, kind: LightType) -> Result<(), String> {
    if present {
        Err(format!("{field}: not used by type = \"{}\"", kind.name()))
    } else {
        Ok(())
    }
}

impl TryFrom<LightSpec> for Light {
    type Error = String;

    fn try_from(s: LightSpec) -> Result<Light, String> {
        let k = s.kind;
        let intensity = s.intensity.map(|c| c.0).unwrap_or(Vec3::ONE);
        let light = match k {
            LightType::Point | LightType::Directional | LightType::Spot => {
                unused(s.shape.is_some(), "shape", k)?;
                unused(s.radiance.is_some(), "radiance", k)?;
                unused(s.samples.is_some(), "samples", k)?;
                unused(s.two_sided.is_some(), "two-sided", k)?;
                if k != LightType::Spot {
                    unused(s.axis.is_some(), "axis", k)?;
                    unused(s.exponent.is_some(), "exponent", k)?;
                    unused(s.cone.is_some(), "cone", k)?;
                    unused(s.flaps.is_some(), "flaps", k)?;
                }
                match k {
                    LightType::Point => {
                        unused(s.direction.is_some(), "direction", k)?;
                        Light::Point(PointLight {
                            position: required(s.position, "position", k)?,
                            intensity,
                            attenuation: s.attenuation.unwrap_or_default(),
                        })
                    }
                    LightType::Directional => {
                        unused(s.position.is_some(), "position", k)?;
                        unused(s.attenuation.is_some(), "attenuation", k)?;
                        Light::Directional(DirectionalLight {
                            direction: required(s.direction, "direction", k)?,
                            intensity,
                        })
                    }
                    _ => {
                        unused(s.direction.is_some(), "direction", k)?;
                        Light::Spot(SpotLight {
                            position: required(s.position, "position", k)?,
                            axis: required(s.axis, "axis", k)?,
                            // OpenGL's GL_SPOT_EXPONENT default: uniform inside the cone.
                            exponent: s.exponent.unwrap_or(0.0),
                            intensity,
                            attenuation: s.attenuation.unwrap_or_default(),
                            cone: s.cone,
                            flaps: s.flaps,
                        })
                    }
                }
            }
            LightType::Area => {
                for (present, f) in [
                    (s.position.is_some(), "position"),
                    (s.direction.is_some(), "direction"),
                    (s.axis.is_some(), "axis"),
                    (s.intensity.is_some(), "intensity"),
                    (s.attenuation.is_some(), "attenuation"),
                    (s.exponent.is_some(), "exponent"),
                    (s.cone.is_some(), "cone"),
                    (s.flaps.is_some(), "flaps"),
                ] {
                    unused(present, f, k)?;
                }
                Light::Area(AreaLight {
                    shape: required(s.shape, "shape", k)?,
                    radiance: s.radiance.map(|c| c.0).unwrap_or(Vec3::ONE),
                    samples: s.samples.unwrap_or(16),
                    two_sided: s.two_sided.unwrap_or(false),
                })
            }
        };
        light.validate()?;
        Ok(light)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightingSpec {
    ambient: Option<Colour>,
    #[serde(default, alias = "lights")]
    light: Vec<Light>,
}

impl TryFrom<LightingSpec> for Lighting {
    type Error = String;

    fn try_from(s: LightingSpec) -> Result<Lighting, String> {
        let l = Lighting {
            ambient: s.ambient.map(|c| c.0).unwrap_or(Vec3::ONE),
            lights: s.light,
        };
        l.validate()?;
        Ok(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_attenuation_known_distances() {
        let a = Attenuation::Polynomial {
            c1: 1.0,
            c2: 0.1,
            c3: 0.01,
        };
        // d = 10: 1 + 1 + 1 = 3.
        assert!((a.factor(10.0) - 1.0 / 3.0).abs() < 1e-6);
        // d = 0: 1/(1) = 1.
        assert_eq!(a.factor(0.0), 1.0);
        // d = 20: 1 + 2 + 4 = 7.
        assert!((a.factor(20.0) - 1.0 / 7.0).abs() < 1e-6);
        // min(1, ·): c1 = 0.5 would give 2, clamped to 1.
        let b = Attenuation::Polynomial {
            c1: 0.5,
            c2: 0.0,
            c3: 0.0,
        };
        assert_eq!(b.factor(0.3), 1.0);
        // c1 = 0 at d = 0 is 1/0 -> min(1, inf) = 1.
        let c = Attenuation::Polynomial {
            c1: 0.0,
            c2: 0.0,
            c3: 1.0,
        };
        assert_eq!(c.factor(0.0), 1.0);
        assert!((c.factor(4.0) - 1.0 / 16.0).abs() < 1e-7);
    }

    #[test]
    fn inverse_square_known_distances() {
        let a = Attenuation::InverseSquare;
        assert!((a.factor(2.0) - 0.25).abs() < 1e-7);
        assert!((a.factor(0.5) - 4.0).abs() < 1e-6);
        assert!(a.factor(0.0).is_finite());
        assert_eq!(Attenuation::None.factor(1e9), 1.0);
    }

    #[test]
    fn attenuation_validation() {
        let bad = Attenuation::Polynomial {
            c1: -1.0,
            c2: 0.0,
            c3: 0.0,
        };
        assert_eq!(
            bad.validate().unwrap_err(),
            "attenuation.c1: must be >= 0, got -1"
        );
        let zero = Attenuation::Polynomial {
            c1: 0.0,
            c2: 0.0,
            c3: 0.0,
        };
        assert!(zero.validate().unwrap_err().starts_with("attenuation:"));
        let nan = Attenuation::Polynomial {
            c1: 1.0,
            c2: f32::NAN,
            c3: 0.0,
        };
        assert!(nan.validate().unwrap_err().starts_with("attenuation.c2"));
    }

    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    struct Scene {
        #[serde(default)]
        light: Vec<Light>,
    }

    fn parse(s: &str) -> Result<Vec<Light>, String> {
        toml::from_str::<Scene>(s)
            .map(|s| s.light)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn toml_good_tables() {
        let lights = parse(
            r#"
            [[light]]
            type = "point"
            position = [0, 5, 5]
            intensity = 1.0
            attenuation = { c1 = 1, c2 = 0.1, c3 = 0.01 }
            [[light]]
            type = "point"
            position = [1, 2, 3]
            intensity = [1, 0.9, 0.8]
            attenuation = "inverse-square"
            [[light]]
            type = "directional"
            direction = [0, -1, 0]
            [[light]]
            type = "spot"
            position = [0, 4, 0]
            axis = [0, -1, 0]
            exponent = 4
            cone = { half-angle = 18, soft-edge = 0 }
            flaps = { x = [-1, 1], z = [-1, 1], frame = "world" }
            [[light]]
            type = "spot"
            position = [0, 4, 0]
            axis = [0, -1, 0]
            cone = 20
            flaps = { y = [0, 2], frame = "light" }
            [[light]]
            type = "area"
            shape = { rect = { corner = [-1, 3, -1], edge-u = [2, 0, 0], edge-v = [0, 0, 2] } }
            radiance = 1.0
            samples = 16
            [[light]]
            type = "area"
            shape = { disk = { center = [0, 3, 0], normal = [0, -1, 0], radius = 0.5 } }
            radiance = [2, 2, 1]
            two-sided = true
            [[light]]
            type = "area"
            shape = { polygon = { vertices = [[0, 3, 0], [0, 3, 1], [1, 3, 0]] } }
            "#,
        )
        .unwrap();
        assert_eq!(lights.len(), 8);
        assert_eq!(
            lights[0],
            Light::Point(PointLight {
                position: Vec3::new(0.0, 5.0, 5.0),
                intensity: Vec3::ONE,
                attenuation: Attenuation::Polynomial {
                    c1: 1.0,
                    c2: 0.1,
                    c3: 0.01
                },
            })
        );
        match &lights[1] {
            Light::Point(p) => {
                assert_eq!(p.intensity, Vec3::new(1.0, 0.9, 0.8));
                assert_eq!(p.attenuation, Attenuation::InverseSquare);
            }
            other => panic!("{other:?}"),
        }
        match &lights[3] {
            Light::Spot(s) => {
                assert_eq!(s.exponent, 4.0);
                assert_eq!(
                    s.cone,
                    Some(Cone {
                        half_angle_deg: 18.0,
                        soft_edge_deg: 0.0,

                        falloff: Default::default()
                    })
                );
                let f = s.flaps.unwrap();
                assert_eq!(f.x, Some([-1.0, 1.0]));
                assert_eq!(f.y, None);
                assert_eq!(f.frame, FlapFrame::World);
            }
            other => panic!("{other:?}"),
        }
        match &lights[4] {
            Light::Spot(s) => {
                assert_eq!(s.exponent, 0.0);
                assert_eq!(s.cone.unwrap().half_angle_deg, 20.0);
                assert_eq!(s.flaps.unwrap().frame, FlapFrame::Light);
            }
            other => panic!("{other:?}"),
        }
        match &lights[5] {
            Light::Area(a) => {
                assert_eq!(a.samples, 16);
                assert!(!a.two_sided);
                assert_eq!(
                    a.shape,
                    AreaShape::Rect {
                        corner: Vec3::new(-1.0, 3.0, -1.0),
                        edge_u: Vec3::new(2.0, 0.0, 0.0),
                        edge_v: Vec3::new(0.0, 0.0, 2.0),
                    }
                );
            }
            other => panic!("{other:?}"),
        }
        match &lights[6] {
            Light::Area(a) => {
                assert!(a.two_sided);
                assert_eq!(a.radiance, Vec3::new(2.0, 2.0, 1.0));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn toml_lighting_table() {
        let l: Lighting = toml::from_str(
            r#"
            ambient = [0.1, 0.1, 0.2]
            [[light]]
            type = "point"
            position = [0, 1, 0]
            "#,
        )
        .unwrap();
        assert_eq!(l.ambient, Vec3::new(0.1, 0.1, 0.2));
        assert_eq!(l.lights.len(), 1);
        let d: Lighting = toml::from_str("").unwrap();
        assert_eq!(d, Lighting::default());
    }

    fn err_of(s: &str) -> String {
        parse(s).unwrap_err()
    }

    #[test]
    fn toml_unknown_key_errors_naming_it() {
        let e = err_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\ncolour = 1\n");
        assert!(e.contains("unknown field `colour`"), "{e}");
        let e = err_of(
            "[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\naxis = [0, -1, 0]\ncone = { half-angle = 10, width = 2 }\n",
        );
        assert!(e.contains("unknown field `width`"), "{e}");
        let e = err_of(
            "[[light]]\ntype = \"area\"\nshape = { rect = { corner = [0, 0, 0], edge-u = [1, 0, 0], edge-w = [0, 0, 1] } }\n",
        );
        assert!(e.contains("edge-w"), "{e}");
        let e = err_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\naxis = [0, 1, 0]\n");
        assert!(e.contains("axis: not used by type = \"point\""), "{e}");
        let e = err_of("[[light]]\ntype = \"torch\"\n");
        assert!(e.contains("torch"), "{e}");
    }

    #[test]
    fn toml_bad_value_errors_naming_field() {
        let e = err_of(
            "[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\naxis = [0, -1, 0]\nexponent = -1\n",
        );
        assert!(e.contains("exponent: must be >= 0, got -1"), "{e}");
        let e = err_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nintensity = -2\n");
        assert!(e.contains("intensity: must be >= 0, got -2"), "{e}");
        let e = err_of("[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n");
        assert!(e.contains("direction: must be non-zero"), "{e}");
        let e = err_of(
            "[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\naxis = [0, -1, 0]\ncone = 95\n",
        );
        assert!(
            e.contains("cone.half-angle: must be in (0, 90], got 95"),
            "{e}"
        );
        let e = err_of(
            "[[light]]\ntype = \"area\"\nsamples = 0\nshape = { disk = { center = [0, 0, 0], normal = [0, 1, 0], radius = 1 } }\n",
        );
        assert!(e.contains("samples: must be >= 1, got 0"), "{e}");
        let e = err_of("[[light]]\ntype = \"point\"\n");
        assert!(e.contains("position: required"), "{e}");
        let e =
            err_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nintensity = \"bright\"\n");
        assert!(e.contains("intensity"), "{e}");
        let e = err_of(
            "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nattenuation = { c1 = -1 }\n",
        );
        assert!(e.contains("attenuation.c1: must be >= 0, got -1"), "{e}");
        let e =
            err_of("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nattenuation = \"cubic\"\n");
        assert!(e.contains("cubic"), "{e}");
    }
}
