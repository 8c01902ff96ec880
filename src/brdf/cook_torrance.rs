//! Cook–Torrance specular reflection (Cook & Torrance 1982; lecture "Cook and
//! Torrance Illumination"; Foley §16.7).
//!
//! # Normalisation used by `shade`
//! The specular term is `ks·Ip·(N·L)·ρs` with the lecture's (and the 1982 paper's)
//!
//! ```text
//! ρs = F·D·G / (π·(N·V)(N·L))
//! ```
//!
//! and `D` **normalised** (`∫ D (N·H) dω_h = 1`, i.e. Beckmann with the `1/π`:
//! `D = exp(−tan²α/m²)/(π m² cos⁴α)`, see [`crate::brdf::microfacet`]).
//!
//! Relation to the modern microfacet BRDF `f = F·D·G/(4(N·L)(N·V))` (Walter et al.
//! 2007), which is energy-conserving (`∫ f (N·L) dω_L ≤ 1` when `F = 1`):
//!
//! * with the normalised `D` used here, `ρs = (4/π)·f`;
//! * with the 1982 paper's Beckmann without `π` (`D₁₉₈₂ = π·D`), `ρs = 4·f`.
//!
//! So `shade`'s Cook–Torrance highlight is `ks·Ip·(N·L)·(4/π)·f`. The white-furnace
//! test integrates `(π/4)·ρs = f` and checks that its directional albedo is `≤ 1`
//! and close to 1 for smooth surfaces, which exercises the normalisation of `D` and
//! `G` for real.

use glam::Vec3;
use serde::Deserialize;

use crate::brdf::fresnel::{Fresnel, FresnelApprox};
use crate::brdf::microfacet::{beckmann, g_cook_torrance, ggx, smith_g1_beckmann, smith_g1_ggx};
use crate::check::check_positive;

/// Cook–Torrance parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CookTorrance {
    /// Roughness: Beckmann RMS slope `m`, or GGX `α` (> 0; values below
    /// [`crate::brdf::microfacet::MIN_ROUGHNESS`] are clamped when evaluating).
    pub roughness: f32,
    /// Microfacet distribution `D`.
    pub distribution: Distribution,
    /// Fresnel term `F`.
    pub fresnel: Fresnel,
    /// Exact Fresnel or Schlick.
    pub fresnel_approx: FresnelApprox,
    /// Geometric attenuation `G`.
    pub geometry: Geometry,
}

/// Microfacet normal distribution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Beckmann (Cook & Torrance 1982).
    #[default]
    Beckmann,
    /// GGX / Trowbridge–Reitz (Walter et al. 2007).
    Ggx,
}

/// Geometric attenuation (masking–shadowing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Geometry {
    /// `min(1, 2(N·H)(N·V)/(V·H), 2(N·H)(N·L)/(V·H))` (Torrance–Sparrow V-cavities).
    #[default]
    CookTorrance,
    /// Separable Smith `G1(L)·G1(V)` matched to the distribution.
    Smith,
}

impl Default for CookTorrance {
    /// `m = 0.3`, Beckmann, glass-like dielectric (η = 1.5), exact Fresnel, V-cavity G.
    fn default() -> Self {
        CookTorrance {
            roughness: 0.3,
            distribution: Distribution::Beckmann,
            fresnel: Fresnel::Dielectric { ior: 1.5 },
            fresnel_approx: FresnelApprox::Exact,
            geometry: Geometry::CookTorrance,
        }
    }
}

/// Lower clamp of `N·V` and `N·L` in the denominator of `ρs` (affects only
/// directions within 0.06° of the horizon).
pub const MIN_COSINE: f32 = 1e-3;

/// `N·H`, `N·V`, `N·L`, `V·H` for unit vectors, or `None` when the configuration
/// has no specular (below either horizon, or `L = −V`).
fn cosines(n: Vec3, l: Vec3, v: Vec3) -> Option<(f32, f32, f32, f32)> {
    let n_l = n.dot(l);
    let n_v = n.dot(v);
    if !(n_l > 0.0 && n_v > 0.0) {
        return None;
    }
    let h = (l + v).try_normalize()?;
    let n_h = n.dot(h).clamp(0.0, 1.0);
    let v_h = v.dot(h).clamp(0.0, 1.0);
    Some((n_h, n_v.min(1.0), n_l.min(1.0), v_h))
}

impl CookTorrance {
    /// Microfacet distribution `D(N·H)` (normalised).
    pub fn d(&self, n_h: f32) -> f32 {
        match self.distribution {
            Distribution::Beckmann => beckmann(n_h, self.roughness),
            Distribution::Ggx => ggx(n_h, self.roughness),
        }
    }

    /// Geometric attenuation `G`.
    pub fn g(&self, n_h: f32, n_v: f32, n_l: f32, v_h: f32) -> f32 {
        match self.geometry {
            Geometry::CookTorrance => g_cook_torrance(n_h, n_v, n_l, v_h),
            Geometry::Smith => match self.distribution {
                Distribution::Beckmann => {
                    smith_g1_beckmann(n_l, self.roughness) * smith_g1_beckmann(n_v, self.roughness)
                }
                Distribution::Ggx => {
                    smith_g1_ggx(n_l, self.roughness) * smith_g1_ggx(n_v, self.roughness)
                }
            },
        }
    }

    /// `ρs / F = D·G/(π (N·V)(N·L))` for unit `n`, `l`, `v` (0 below either horizon).
    /// The cosines in the denominator are clamped to at least [`MIN_COSINE`]
    /// (symmetrically, so reciprocity holds), which bounds the specular term
    /// `(N·L)·ρs ≤ D_max/(π·MIN_COSINE)` with `D_max = 1/(π m²)` even in the grazing
    /// mirror configuration where the V-cavity `G` stays 1 while `N·V → 0`.
    pub fn dg_term(&self, n: Vec3, l: Vec3, v: Vec3) -> f32 {
        let Some((n_h, n_v, n_l, v_h)) = cosines(n, l, v) else {
            return 0.0;
        };
        let dg = self.d(n_h) * self.g(n_h, n_v, n_l, v_h);
        if dg == 0.0 {
            return 0.0;
        }
        let r = dg / (std::f32::consts::PI * n_v.max(MIN_COSINE) * n_l.max(MIN_COSINE));
        if r.is_finite() {
            r
        } else {
            0.0
        }
    }

    /// The Cook–Torrance specular BRDF `ρs = F(V·H)·D·G/(π (N·V)(N·L))` per channel.
    pub fn rho_s(&self, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
        let Some((_, _, _, v_h)) = cosines(n, l, v) else {
            return Vec3::ZERO;
        };
        let dg = self.dg_term(n, l, v);
        if dg == 0.0 {
            return Vec3::ZERO;
        }
        self.fresnel.reflectance(v_h, self.fresnel_approx) * dg
    }

    /// `ks·(N·L)·ρs`, the Cook–Torrance specular term per unit light intensity.
    pub fn specular(&self, ks: Vec3, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
        ks * self.rho_s(n, l, v) * n.dot(l).max(0.0)
    }

    /// `roughness > 0` and a valid Fresnel term.
    pub fn validate(&self) -> Result<(), String> {
        check_positive("roughness", self.roughness)?;
        self.fresnel.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(
            (t.sin() * p.cos()) as f32,
            t.cos() as f32,
            (t.sin() * p.sin()) as f32,
        )
    }

    fn all_variants(roughness: f32, fresnel: Fresnel) -> Vec<CookTorrance> {
        let mut v = Vec::new();
        for distribution in [Distribution::Beckmann, Distribution::Ggx] {
            for geometry in [Geometry::CookTorrance, Geometry::Smith] {
                for fresnel_approx in [FresnelApprox::Exact, FresnelApprox::Schlick] {
                    v.push(CookTorrance {
                        roughness,
                        distribution,
                        fresnel,
                        fresnel_approx,
                        geometry,
                    });
                }
            }
        }
        v
    }

    /// D(N·H), G and F(V·H) are symmetric in L and V, so ρs(L, V) = ρs(V, L).
    #[test]
    fn reciprocity() {
        let pairs = [
            ((10.0, 0.0), (35.0, 170.0)),
            ((60.0, 40.0), (20.0, 200.0)),
            ((85.0, 5.0), (40.0, 100.0)),
            ((45.0, 0.0), (45.0, 180.0)),
        ];
        for ct in all_variants(0.3, Fresnel::metal("copper").unwrap()) {
            for &(a, b) in &pairs {
                let l = dir(a.0, a.1);
                let v = dir(b.0, b.1);
                let x = ct.rho_s(Vec3::Y, l, v);
                let y = ct.rho_s(Vec3::Y, v, l);
                assert!(
                    (x - y).abs().max_element() <= 1e-5 * x.max_element().max(1e-6),
                    "{ct:?}: {x} vs {y}"
                );
            }
        }
    }

    /// Directional albedo of the modern BRDF f = (π/4)·ρs with F = 1:
    /// A(V) = ∫ f (N·L) dω_L. Integrated over half-vectors (dω_L = 4(V·H) dω_h) so
    /// narrow lobes are resolved: A = ∫ (π/4)·ρs(L(h))·(N·L)·4(V·H) dω_h.
    fn albedo(ct: &CookTorrance, theta_v: f64) -> f64 {
        let v = dir(theta_v, 0.0);
        let theta_max = PI / 2.0;
        let nt = 800;
        let np = 240;
        let dt = theta_max / nt as f64;
        let dp = 2.0 * PI / np as f64;
        let mut s = 0.0f64;
        for i in 0..nt {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..np {
                let p = (j as f64 + 0.5) * dp;
                let h = Vec3::new(
                    (t.sin() * p.cos()) as f32,
                    t.cos() as f32,
                    (t.sin() * p.sin()) as f32,
                );
                let v_h = v.dot(h);
                if v_h <= 0.0 {
                    continue;
                }
                let l = 2.0 * v_h * h - v;
                let n_l = l.y;
                if n_l <= 0.0 {
                    continue;
                }
                let f = std::f32::consts::FRAC_PI_4 as f64 * ct.dg_term(Vec3::Y, l, v) as f64;
                s += f * n_l as f64 * 4.0 * v_h as f64 * t.sin() * dt * dp;
            }
        }
        s
    }

    #[test]
    fn white_furnace() {
        let mirror = Fresnel::Conductor {
            n: Vec3::ZERO,
            k: Vec3::ZERO,
        }; // |r| = 1: F = 1 at all angles.
        assert_eq!(mirror.reflectance(0.3, FresnelApprox::Exact), Vec3::ONE);
        for &m in &[0.1f32, 0.3, 0.6, 1.0] {
            for distribution in [Distribution::Beckmann, Distribution::Ggx] {
                for geometry in [Geometry::CookTorrance, Geometry::Smith] {
                    let ct = CookTorrance {
                        roughness: m,
                        distribution,
                        fresnel: mirror,
                        fresnel_approx: FresnelApprox::Exact,
                        geometry,
                    };
                    for &tv in &[0.0f64, 30.0, 60.0, 80.0] {
                        let a = albedo(&ct, tv);
                        assert!(
                            a <= 1.01,
                            "{distribution:?} {geometry:?} m={m} θv={tv}: {a}"
                        );
                        assert!(a > 0.2, "{distribution:?} {geometry:?} m={m} θv={tv}: {a}");
                        if m <= 0.1 && tv <= 30.0 {
                            // Smooth surface seen near normal: almost nothing is lost.
                            assert!(a > 0.95, "{distribution:?} {geometry:?} m={m} θv={tv}: {a}");
                        }
                    }
                }
            }
        }
    }

    /// N = L = V: N·H = 1, G = 1, so ρs = F0·D(1)/π = F0/(π² m²) (Beckmann, normalised D).
    #[test]
    fn head_on_closed_form() {
        let ct = CookTorrance {
            roughness: 0.2,
            ..CookTorrance::default()
        };
        let got = ct.rho_s(Vec3::Y, Vec3::Y, Vec3::Y);
        let want = 0.04 / (std::f32::consts::PI.powi(2) * 0.04);
        assert!((got.x - want).abs() < 1e-5 * want, "{got} vs {want}");
    }

    /// F → 1 at grazing: the copper highlight turns toward the light's (white) colour.
    #[test]
    fn grazing_highlight_takes_light_colour() {
        let ct = CookTorrance {
            roughness: 0.2,
            fresnel: Fresnel::metal("copper").unwrap(),
            ..CookTorrance::default()
        };
        let head = ct.rho_s(Vec3::Y, Vec3::Y, Vec3::Y);
        let l = dir(89.0, 0.0);
        let v = dir(89.0, 180.0);
        let graze = ct.rho_s(Vec3::Y, l, v);
        let spread = |c: Vec3| (c.max_element() - c.min_element()) / c.max_element();
        assert!(spread(graze) < 0.5 * spread(head), "{head} {graze}");
    }

    #[test]
    fn stable_at_grazing_and_extreme_roughness() {
        let dirs = [
            dir(0.0, 0.0),
            dir(89.9999, 0.0),
            dir(89.9999, 180.0),
            dir(90.0, 0.0),
            dir(60.0, 90.0),
            dir(89.0, 180.0),
            Vec3::new(1.0, 1e-7, 0.0).normalize(),
            Vec3::new(-1.0, 1e-7, 0.0).normalize(),
        ];
        for &m in &[1e-9f32, 1e-4, 1e-3, 0.5, 1.0, 10.0] {
            // F, G <= 1 and D <= 1/(π m²): (N·L)·ρs <= 1/(π² m² MIN_COSINE).
            let me = m.max(crate::brdf::microfacet::MIN_ROUGHNESS);
            let bound = 1.0 / (std::f32::consts::PI.powi(2) * me * me * MIN_COSINE);
            for ct in all_variants(m, Fresnel::metal("gold").unwrap()) {
                for &l in &dirs {
                    for &v in &dirs {
                        let s = ct.specular(Vec3::ONE, Vec3::Y, l, v);
                        assert!(
                            s.is_finite() && s.min_element() >= 0.0,
                            "{ct:?} {l} {v}: {s}"
                        );
                        assert!(s.max_element() <= bound * 1.001, "{ct:?} {l} {v}: {s}");
                    }
                }
            }
        }
    }

    #[test]
    fn validation() {
        let mut ct = CookTorrance {
            roughness: 0.0,
            ..CookTorrance::default()
        };
        assert_eq!(ct.validate().unwrap_err(), "roughness: must be > 0, got 0");
        ct.roughness = -0.5;
        assert_eq!(
            ct.validate().unwrap_err(),
            "roughness: must be > 0, got -0.5"
        );
        ct.roughness = f32::NAN;
        assert!(ct
            .validate()
            .unwrap_err()
            .starts_with("roughness: must be finite"));
        ct.roughness = 0.5;
        assert!(ct.validate().is_ok());
    }
}
