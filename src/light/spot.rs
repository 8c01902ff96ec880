//! Warn spot light (Foley §16.1.6, Figs. 16.14–16.15; lecture "Spot (Warn) Light").
//!
//! The light is a point source whose intensity is shaped like the specular lobe of
//! a reflector: `I = Ip·(−L·L′)^p` (Warn 1983) with `L′` the unit axis, plus the two
//! ways the lecture lists to truncate the region of effect: a cone (as the OpenGL
//! spot cutoff) and flaps (axis-aligned slabs, like a photographer's barn doors).

use glam::Vec3;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

use crate::check::{check_colour, check_direction, check_finite, check_nonneg, check_point};
use crate::light::{toward, Attenuation, Incident};

/// Warn spot light.
#[derive(Clone, Debug, PartialEq)]
pub struct SpotLight {
    /// Position of the point source.
    pub position: Vec3,
    /// Spot axis `L′` (normalised internally; a zero axis emits nothing).
    pub axis: Vec3,
    /// Warn exponent `p` in `(−L·L′)^p`; `p = 0` is a uniform point source.
    pub exponent: f32,
    /// RGB intensity `Ip`.
    pub intensity: Vec3,
    /// Distance attenuation `f_att`.
    pub attenuation: Attenuation,
    /// Optional cone cutoff.
    pub cone: Option<Cone>,
    /// Optional flaps.
    pub flaps: Option<Flaps>,
}

/// Cone cutoff: zero outside half-angle `δ` about the axis (like `GL_SPOT_CUTOFF`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Half-angle `δ` in degrees, in `(0, 90]`. Points with `γ > δ` get no light.
    pub half_angle_deg: f32,
    /// Width in degrees of a fade inside the edge, from `δ − soft` (full) to `δ` (zero);
    /// `0` is a hard edge. In `[0, δ]`.
    pub soft_edge_deg: f32,
    /// The fade's shape.
    pub falloff: ConeFalloff,
}

/// How a [`Cone`]'s soft edge fades, with `t = (cos γ − cos δ)/(cos(δ − soft) − cos δ)`
/// clamped to `[0, 1]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConeFalloff {
    /// `3t² − 2t³` (smooth step).
    #[default]
    SmoothStep,
    /// `t²`: glTF's `KHR_lights_punctual` spot, whose inner and outer cone angles are
    /// `δ − soft` and `δ`.
    Square,
}

/// Flaps: the light reaches only points whose coordinates lie within `[min, max]` on
/// each given axis (Foley Fig. 16.15d).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Flaps {
    /// Allowed `[min, max]` range of the x coordinate, if limited.
    pub x: Option<[f32; 2]>,
    /// Allowed `[min, max]` range of the y coordinate, if limited.
    pub y: Option<[f32; 2]>,
    /// Allowed `[min, max]` range of the z coordinate, if limited.
    pub z: Option<[f32; 2]>,
    /// Frame the coordinates are measured in.
    #[serde(default)]
    pub frame: FlapFrame,
}

/// Coordinate frame of [`Flaps`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlapFrame {
    /// World coordinates, as in Warn's model and Foley.
    #[default]
    World,
    /// The light's own frame: origin at `position`, z along the axis, x and y from
    /// [`SpotLight::frame`].
    Light,
}

impl SpotLight {
    /// The orthonormal light frame `(x, y, z)`: `z = normalize(axis)`,
    /// `x = normalize(up × z)` with `up = +Y` (or `+Z` when the axis is within ~2.6°
    /// of ±Y), `y = z × x`. For an axis of `−Y` this gives x = +X, y = +Z.
    /// `None` for a zero axis.
    pub fn frame(&self) -> Option<(Vec3, Vec3, Vec3)> {
        let z = self.axis.try_normalize()?;
        let up = if z.y.abs() < 0.999 { Vec3::Y } else { Vec3::Z };
        let x = up.cross(z).normalize();
        Some((x, z.cross(x), z))
    }

    /// The Warn factor `max(−L·L′, 0)^p` for unit `l` (1 when `p = 0`).
    pub fn warn_factor(&self, l: Vec3, axis: Vec3) -> f32 {
        if self.exponent == 0.0 {
            return 1.0;
        }
        (-l.dot(axis)).max(0.0).powf(self.exponent)
    }

    /// `L`, and intensity `Ip·f_att·(−L·L′)^p·cone·flaps` (Foley 16.1.6). `None` when
    /// `p` is at the light, the axis is zero, or the point is cut off.
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        let (l, d) = toward(self.position, p)?;
        let axis = self.axis.try_normalize()?;
        let mut f = self.warn_factor(l, axis);
        if let Some(cone) = &self.cone {
            f *= cone.factor(-l.dot(axis));
        }
        if let Some(flaps) = &self.flaps {
            let q = match flaps.frame {
                FlapFrame::World => p,
                FlapFrame::Light => {
                    let (x, y, z) = self.frame()?;
                    let r = p - self.position;
                    Vec3::new(r.dot(x), r.dot(y), r.dot(z))
                }
            };
            if !flaps.contains(q) {
                return None;
            }
        }
        if f <= 0.0 {
            return None;
        }
        Some(Incident {
            l,
            intensity: self.intensity * (self.attenuation.factor(d) * f),
            distance: d,
        })
    }

    /// Rejects bad parameters: `p < 0`, `δ ∉ (0°, 90°]`, zero axis, etc.
    pub fn validate(&self) -> Result<(), String> {
        check_point("position", self.position)?;
        check_direction("axis", self.axis)?;
        check_nonneg("exponent", self.exponent)?;
        check_colour("intensity", self.intensity)?;
        self.attenuation.validate()?;
        if let Some(c) = &self.cone {
            c.validate()?;
        }
        if let Some(f) = &self.flaps {
            f.validate()?;
        }
        Ok(())
    }
}

impl Cone {
    /// A hard-edged cone of half-angle `δ` degrees.
    pub fn hard(half_angle_deg: f32) -> Self {
        Cone {
            half_angle_deg,
            soft_edge_deg: 0.0,

            falloff: Default::default(),
        }
    }

    /// Cone factor for `cos γ = −L·L′`: 0 when `γ > δ`, 1 when `γ ≤ δ − soft`, smooth
    /// step (3t² − 2t³ in cos γ) in between.
    pub fn factor(&self, cos_gamma: f32) -> f32 {
        let delta = self.half_angle_deg.to_radians();
        let cos_outer = delta.cos();
        if cos_gamma.is_nan() || cos_gamma < cos_outer {
            return 0.0;
        }
        if self.soft_edge_deg <= 0.0 {
            return 1.0;
        }
        let inner = (self.half_angle_deg - self.soft_edge_deg)
            .max(0.0)
            .to_radians();
        let cos_inner = inner.cos();
        let width = cos_inner - cos_outer;
        if width.is_nan() || width <= 0.0 {
            return 1.0;
        }
        let t = ((cos_gamma - cos_outer) / width).clamp(0.0, 1.0);
        match self.falloff {
            ConeFalloff::SmoothStep => t * t * (3.0 - 2.0 * t),
            ConeFalloff::Square => t * t,
        }
    }

    /// `δ ∈ (0, 90]`, `soft ∈ [0, δ]`.
    pub fn validate(&self) -> Result<(), String> {
        check_finite("cone.half-angle", self.half_angle_deg)?;
        if !(self.half_angle_deg > 0.0 && self.half_angle_deg <= 90.0) {
            return Err(format!(
                "cone.half-angle: must be in (0, 90], got {}",
                self.half_angle_deg
            ));
        }
        check_finite("cone.soft-edge", self.soft_edge_deg)?;
        if !(0.0..=self.half_angle_deg).contains(&self.soft_edge_deg) {
            return Err(format!(
                "cone.soft-edge: must be in [0, half-angle = {}], got {}",
                self.half_angle_deg, self.soft_edge_deg
            ));
        }
        Ok(())
    }
}

impl Flaps {
    /// Whether `q` (already in the flaps' frame) lies inside every given `[min, max]`
    /// (inclusive).
    pub fn contains(&self, q: Vec3) -> bool {
        let ok = |r: Option<[f32; 2]>, c: f32| r.is_none_or(|[lo, hi]| c >= lo && c <= hi);
        ok(self.x, q.x) && ok(self.y, q.y) && ok(self.z, q.z)
    }

    /// Each range finite with `min <= max`.
    pub fn validate(&self) -> Result<(), String> {
        for (name, r) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if let Some([lo, hi]) = r {
                let field = format!("flaps.{name}");
                check_finite(&field, lo)?;
                check_finite(&field, hi)?;
                if lo > hi {
                    return Err(format!("{field}: min must be <= max, got [{lo}, {hi}]"));
                }
            }
        }
        Ok(())
    }
}

// serde: `cone = 18` or `cone = { half-angle = 18, soft-edge = 2 }`.
impl<'de> Deserialize<'de> for Cone {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ConeVisitor)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct ConeTable {
    half_angle: f32,
    #[serde(default)]
    soft_edge: f32,
}

struct ConeVisitor;

impl<'de> Visitor<'de> for ConeVisitor {
    type Value = Cone;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a half-angle in degrees or a table { half-angle, soft-edge }")
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<Cone, E> {
        Ok(Cone::hard(x as f32))
    }

    fn visit_i64<E: de::Error>(self, x: i64) -> Result<Cone, E> {
        Ok(Cone::hard(x as f32))
    }

    fn visit_u64<E: de::Error>(self, x: u64) -> Result<Cone, E> {
        Ok(Cone::hard(x as f32))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Cone, A::Error> {
        let t = ConeTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
        Ok(Cone {
            half_angle_deg: t.half_angle,
            soft_edge_deg: t.soft_edge,

            falloff: Default::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::{Material, Reflection};
    use crate::illumination::shade;
    use crate::light::{Light, Lighting};

    fn spot(exponent: f32) -> SpotLight {
        SpotLight {
            position: Vec3::new(0.0, 4.0, 0.0),
            axis: Vec3::new(0.0, -2.0, 0.0),
            exponent,
            intensity: Vec3::new(1.0, 0.8, 0.6),
            attenuation: Attenuation::None,
            cone: None,
            flaps: None,
        }
    }

    fn diffuse() -> Material {
        Material {
            ka: Vec3::ZERO,
            kd: Vec3::splat(0.7),
            ks: Vec3::ZERO,
            model: Reflection::Lambert,
            two_sided: false,
        }
    }

    /// Floor point at angle γ off the axis of a spot 4 units up, normal +Y.
    fn floor_point(gamma_deg: f32) -> Vec3 {
        Vec3::new(4.0 * gamma_deg.to_radians().tan(), 0.0, 0.0)
    }

    fn shade_with(s: SpotLight, p: Vec3) -> Vec3 {
        let lighting = Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Spot(s)],
        };
        shade(&diffuse(), &lighting, p, Vec3::Y, Vec3::Y)
    }

    /// At angle γ off-axis on the floor: −L·L′ = cos γ and N·L = cos γ, so
    /// I = Ip·cos^p γ·kd·cos γ (Foley 16.1.6).
    #[test]
    fn warn_falloff_closed_form() {
        for &(p, g) in &[(4.0f32, 30.0f32), (32.0, 10.0), (1.0, 60.0), (0.0, 75.0)] {
            let got = shade_with(spot(p), floor_point(g));
            let c = g.to_radians().cos();
            let want = Vec3::new(1.0, 0.8, 0.6) * c.powf(p) * 0.7 * c;
            assert!(
                (got - want).abs().max_element() < 1e-5,
                "p={p} γ={g}: {got} vs {want}"
            );
        }
        // γ = 30°, p = 4 written out: (√3/2)^5·0.7.
        let got = shade_with(spot(4.0), floor_point(30.0));
        let want = (3f32.sqrt() / 2.0).powi(5) * 0.7;
        assert!((got.x - want).abs() < 1e-5);
    }

    /// p = 0 is a uniform point source, even behind the spot.
    #[test]
    fn exponent_zero_is_point_source() {
        let s = spot(0.0);
        let inc = s.incident(Vec3::new(0.0, 8.0, 0.0)).unwrap();
        assert_eq!(inc.intensity, s.intensity);
        // With p > 0 the back half-space is dark ((−L·L′) clamped to 0).
        assert!(spot(2.0).incident(Vec3::new(0.0, 8.0, 0.0)).is_none());
    }

    #[test]
    fn cone_just_inside_and_outside() {
        let mut s = spot(4.0);
        s.cone = Some(Cone::hard(18.0));
        let inside = shade_with(s.clone(), floor_point(17.9));
        let c = 17.9f32.to_radians().cos();
        let want = 0.7 * c.powf(4.0) * c;
        assert!((inside.x - want).abs() < 1e-5, "{inside} vs {want}");
        assert_eq!(shade_with(s.clone(), floor_point(18.1)), Vec3::ZERO);
        // Soft edge: full at δ − soft, half-way value of the smooth step in the middle.
        s.cone = Some(Cone {
            half_angle_deg: 18.0,
            soft_edge_deg: 4.0,

            falloff: Default::default(),
        });
        let c = s.cone.unwrap();
        assert_eq!(c.factor(13.9f32.to_radians().cos()), 1.0);
        assert_eq!(c.factor(18.1f32.to_radians().cos()), 0.0);
        let mid = (18f32.to_radians().cos() + 14f32.to_radians().cos()) / 2.0;
        assert!((c.factor(mid) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn flaps_world_and_light_frame() {
        let mut s = spot(0.0);
        s.flaps = Some(Flaps {
            x: Some([-1.0, 1.0]),
            y: None,
            z: Some([-1.0, 1.0]),
            frame: FlapFrame::World,
        });
        // Just inside x = 0.99: uniform source straight above-ish → 0.7·Ip·(N·L).
        let p = Vec3::new(0.99, 0.0, 0.0);
        let nl = 4.0 / (4.0f32 * 4.0 + 0.99 * 0.99).sqrt();
        let got = shade_with(s.clone(), p);
        assert!((got.x - 0.7 * nl).abs() < 1e-5, "{got}");
        assert_eq!(shade_with(s.clone(), Vec3::new(1.01, 0.0, 0.0)), Vec3::ZERO);
        assert_eq!(
            shade_with(s.clone(), Vec3::new(0.0, 0.0, -1.01)),
            Vec3::ZERO
        );
        // Light frame for axis −Y: x = +X, y = +Z, z = depth below the light.
        let (x, y, z) = s.frame().unwrap();
        assert!((x - Vec3::X).length() < 1e-6);
        assert!((y - Vec3::Z).length() < 1e-6);
        assert!((z - Vec3::NEG_Y).length() < 1e-6);
        s.flaps = Some(Flaps {
            x: None,
            y: Some([0.0, 5.0]),
            z: Some([0.0, 3.0]),
            frame: FlapFrame::Light,
        });
        // Floor is at depth 4 > 3: cut off. A point at depth 2.9 (y = 1.1) with
        // light-frame y = world z = 0.5 is lit.
        assert_eq!(shade_with(s.clone(), Vec3::ZERO), Vec3::ZERO);
        let q = Vec3::new(0.0, 1.1, 0.5);
        assert!(s.incident(q).is_some());
        assert!(s.incident(Vec3::new(0.0, 1.1, -0.01)).is_none());
    }

    #[test]
    fn zero_axis_is_stable() {
        let mut s = spot(4.0);
        s.axis = Vec3::ZERO;
        s.cone = Some(Cone::hard(90.0));
        s.flaps = Some(Flaps {
            x: Some([-1.0, 1.0]),
            y: None,
            z: None,
            frame: FlapFrame::Light,
        });
        assert!(s.incident(Vec3::ZERO).is_none());
        let c = shade_with(s.clone(), Vec3::ZERO);
        assert!(c.is_finite());
        assert_eq!(
            s.validate().unwrap_err(),
            "axis: must be non-zero, got [0, 0, 0]"
        );
    }

    #[test]
    fn validation() {
        let mut s = spot(-1.0);
        assert_eq!(s.validate().unwrap_err(), "exponent: must be >= 0, got -1");
        s.exponent = f32::NAN;
        assert_eq!(
            s.validate().unwrap_err(),
            "exponent: must be finite, got NaN"
        );
        s.exponent = 2.0;
        for bad in [0.0, -5.0, 90.5, f32::NAN] {
            s.cone = Some(Cone::hard(bad));
            assert!(
                s.validate().unwrap_err().starts_with("cone.half-angle"),
                "{bad}"
            );
        }
        s.cone = Some(Cone::hard(90.0));
        assert!(s.validate().is_ok());
        s.cone = Some(Cone {
            half_angle_deg: 20.0,
            soft_edge_deg: 25.0,

            falloff: Default::default(),
        });
        assert!(s.validate().unwrap_err().starts_with("cone.soft-edge"));
        s.cone = None;
        s.flaps = Some(Flaps {
            x: None,
            y: Some([2.0, 1.0]),
            z: None,
            frame: FlapFrame::World,
        });
        assert_eq!(
            s.validate().unwrap_err(),
            "flaps.y: min must be <= max, got [2, 1]"
        );
    }
}
