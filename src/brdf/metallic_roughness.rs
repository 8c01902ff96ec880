//! glTF 2.0's metallic-roughness BRDF (glTF 2.0 specification, Appendix B), evaluated as the
//! specification writes it, so a glTF asset's radiance matches the reference viewers'.
//!
//! With `c` the base colour (the material's `kd`, which base-colour maps scale), `m` metallic,
//! `α = roughness²`, and `s = (1 − |V·H|)^5`:
//!
//! ```text
//! D = α²·χ⁺(N·H) / (π((N·H)²(α² − 1) + 1)²)                           (B.3.2, GGX)
//! V = 1 / ((|N·L| + √(α² + (1 − α²)(N·L)²))·(|N·V| + √(α² + (1 − α²)(N·V)²)))
//!                                      (B.3.2, separable Smith: V = G/(4|N·L||N·V|))
//! f = (1 − m)·[(1 − F_d)·c/π + F_d·D·V] + m·F_c·D·V,   F_d = 0.04 + 0.96·s,  F_c = c + (1 − c)·s
//! ```
//!
//! the mix of the dielectric (`fresnel_mix` with ior 1.5, F0 = 0.04) and metal
//! (`conductor_fresnel`) BRDFs (B.3.5). Since Schlick's F is linear in F0, the specular part
//! is `F·D·V` with `F0 = lerp(0.04, c, m)`: this *is* Cook–Torrance with GGX, separable Smith
//! and Schlick's F. In the lecture's terms (eq. 16.14 with Cook–Torrance's ρs):
//! `ρs = F·D·G/(π(N·V)(N·L)) = (4/π)·F·D·V`, so `ks·(N·L)·ρs` with `ks = π/4` is glTF's
//! specular radiance per unit irradiance; the diffuse is `kd·(N·L)` with `kd = (1 − m)(1 − F_d)·c/π`.
//! The `1/π` and `π/4` are the two conventions: glTF's BRDF is in sr⁻¹ and multiplies the
//! irradiance `E` (lux for directional lights, cd/d² for point lights), the lecture's ρs and
//! kd multiply an intensity `Ip` with no π.

use std::f32::consts::PI;

use glam::Vec3;

use crate::check::check_finite;

/// The dielectric normal-incidence reflectance of glTF's metallic-roughness model (ior 1.5).
pub const DIELECTRIC_F0: f32 = 0.04;

/// glTF 2.0 metallic-roughness parameters (the base colour is the material's `kd`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetallicRoughness {
    /// Metalness in `[0, 1]`.
    pub metallic: f32,
    /// Perceptual roughness in `[0, 1]`; the distribution's `α` is its square.
    pub roughness: f32,
}

impl MetallicRoughness {
    /// For unit `n`, `l`, `v` with `N·L > 0`: the diffuse weight that multiplies the base
    /// colour, `(1 − m)(1 − F_d)/π·(N·L)`, and the specular radiance per unit irradiance,
    /// `F·D·V·(N·L)` (zero when `N·V ≤ 0`).
    pub fn response(&self, base: Vec3, n: Vec3, l: Vec3, v: Vec3) -> (f32, Vec3) {
        let n_l = n.dot(l).clamp(0.0, 1.0);
        let m = self.metallic;
        let n_v = n.dot(v);
        let h = (l + v).try_normalize();
        let (Some(h), true) = (h, n_v > 0.0) else {
            // No half vector or the viewer below the surface: no specular; the diffuse
            // Fresnel weight at normal incidence.
            return ((1.0 - m) * (1.0 - DIELECTRIC_F0) / PI * n_l, Vec3::ZERO);
        };
        let v_h = v.dot(h).abs().min(1.0);
        let s = (1.0 - v_h).powi(5);
        let f_d = DIELECTRIC_F0 + (1.0 - DIELECTRIC_F0) * s;
        let diffuse = (1.0 - m) * (1.0 - f_d) / PI * n_l;
        let n_h = n.dot(h);
        if n_h <= 0.0 {
            return (diffuse, Vec3::ZERO);
        }
        let a = self.roughness * self.roughness;
        let a2 = (a * a).max(1e-12);
        let t = n_h * n_h * (a2 - 1.0) + 1.0;
        let d = a2 / (PI * t * t);
        let n_v = n_v.min(1.0);
        let vis = 1.0
            / ((n_l + (a2 + (1.0 - a2) * n_l * n_l).sqrt())
                * (n_v + (a2 + (1.0 - a2) * n_v * n_v).sqrt()));
        let f0 = Vec3::splat(DIELECTRIC_F0).lerp(base, m);
        let f = f0 + (Vec3::ONE - f0) * s;
        let spec = f * (d * vis * n_l);
        if spec.is_finite() {
            (diffuse, spec)
        } else {
            (diffuse, Vec3::ZERO)
        }
    }

    /// `metallic` and `roughness` in `[0, 1]`.
    pub fn validate(&self) -> Result<(), String> {
        for (name, x) in [("metallic", self.metallic), ("roughness", self.roughness)] {
            check_finite(name, x)?;
            if !(0.0..=1.0).contains(&x) {
                return Err(format!("{name}: must be in [0, 1], got {x}"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At normal incidence with the light at the viewer (N = L = V = H): D = 1/(πα²),
    /// V = 1/(4·1·1) (both square roots are 1), F = F0, F_d = 0.04.
    #[test]
    fn normal_incidence_closed_form() {
        for (m, r) in [(0.0, 0.3), (1.0, 0.3), (0.0, 0.8), (1.0, 0.8), (0.5, 0.5)] {
            let mr = MetallicRoughness {
                metallic: m,
                roughness: r,
            };
            let base = Vec3::new(0.9, 0.5, 0.2);
            let (kd, spec) = mr.response(base, Vec3::Z, Vec3::Z, Vec3::Z);
            let a: f32 = r * r;
            let want_spec = (Vec3::splat(0.04) * (1.0 - m) + base * m) / (PI * a * a) / 4.0;
            assert!((kd - (1.0 - m) * 0.96 / PI).abs() < 1e-6, "{m} {r}: {kd}");
            assert!(
                ((spec - want_spec) / want_spec).abs().max_element() < 1e-5,
                "{m} {r}: {spec} vs {want_spec}"
            );
        }
    }

    /// Schlick is linear in F0, so the specular of the metal/dielectric mix equals Cook–Torrance
    /// with F0 = lerp(0.04, c, m), and (π/4)·ρs = F·D·V.
    #[test]
    fn the_specular_is_cook_torrance_with_ggx_and_schlick() {
        use crate::brdf::microfacet::{ggx, smith_g1_ggx};
        let n = Vec3::Z;
        let l = Vec3::new(0.3, -0.2, 0.9).normalize();
        let v = Vec3::new(-0.5, 0.4, 0.7).normalize();
        let h = (l + v).normalize();
        let base = Vec3::new(0.95, 0.64, 0.54);
        for m in [0.0, 0.3, 1.0] {
            let mr = MetallicRoughness {
                metallic: m,
                roughness: 0.5,
            };
            let (_, spec) = mr.response(base, n, l, v);
            let a = 0.25;
            let f0 = Vec3::splat(0.04).lerp(base, m);
            let f = f0 + (Vec3::ONE - f0) * (1.0 - v.dot(h)).powi(5);
            let g = smith_g1_ggx(n.dot(l), a) * smith_g1_ggx(n.dot(v), a);
            let rho_s = f * ggx(n.dot(h), a) * g / (PI * n.dot(v) * n.dot(l));
            let ct = PI / 4.0 * rho_s * n.dot(l);
            assert!(
                ((spec - ct) / ct).abs().max_element() < 1e-4,
                "{m}: {spec} vs {ct}"
            );
        }
    }

    #[test]
    fn validation() {
        let ok = MetallicRoughness {
            metallic: 1.0,
            roughness: 0.0,
        };
        assert!(ok.validate().is_ok());
        let bad = MetallicRoughness {
            metallic: 1.5,
            ..ok
        };
        assert_eq!(
            bad.validate().unwrap_err(),
            "metallic: must be in [0, 1], got 1.5"
        );
    }
}
