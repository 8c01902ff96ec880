//! Microfacet distribution `D` and geometric attenuation `G` terms
//! (Cook & Torrance 1982; Walter et al. 2007 for GGX and the Smith forms).
//!
//! Both distributions are normalised so that `∫ D(h)·(N·H) dω_h = 1` over the
//! hemisphere (the modern convention; Cook & Torrance 1982 print Beckmann without
//! the `1/π`).

use std::f32::consts::PI;

/// Roughness values below this are clamped, so `D` stays finite (peak `1/(π m²)` ≈ 3.2·10⁵).
pub const MIN_ROUGHNESS: f32 = 1e-3;

/// Beckmann `D = exp(−tan²α/m²)/(π m² cos⁴α)` with `cos α = N·H` (0 for `N·H ≤ 0`).
pub fn beckmann(cos_alpha: f32, m: f32) -> f32 {
    let m = m.max(MIN_ROUGHNESS);
    let c = cos_alpha.min(1.0);
    if c.is_nan() || c <= 0.0 {
        return 0.0;
    }
    let c2 = c * c;
    let tan2 = (1.0 - c2) / c2;
    let e = (-tan2 / (m * m)).exp();
    if e == 0.0 {
        return 0.0;
    }
    e / (PI * m * m * c2 * c2)
}

/// GGX / Trowbridge–Reitz `D = α²/(π((N·H)²(α² − 1) + 1)²)` (0 for `N·H ≤ 0`).
pub fn ggx(cos_alpha: f32, alpha: f32) -> f32 {
    let a = alpha.max(MIN_ROUGHNESS);
    let c = cos_alpha.min(1.0);
    if c.is_nan() || c <= 0.0 {
        return 0.0;
    }
    let a2 = a * a;
    let t = c * c * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

/// Cook–Torrance (Torrance–Sparrow V-cavity) geometric attenuation
/// `G = min(1, 2(N·H)(N·V)/(V·H), 2(N·H)(N·L)/(V·H))`.
pub fn g_cook_torrance(n_h: f32, n_v: f32, n_l: f32, v_h: f32) -> f32 {
    let v_h = v_h.max(1e-7);
    let g = (2.0 * n_h * n_v / v_h).min(2.0 * n_h * n_l / v_h);
    g.clamp(0.0, 1.0)
}

/// Smith masking `G1` for Beckmann, Walter et al. 2007 rational approximation in
/// `a = 1/(m·tan θ)`: `(3.535a + 2.181a²)/(1 + 2.276a + 2.577a²)` for `a < 1.6`, else 1.
pub fn smith_g1_beckmann(cos_theta: f32, m: f32) -> f32 {
    let m = m.max(MIN_ROUGHNESS);
    let c = cos_theta.min(1.0);
    if c.is_nan() || c <= 0.0 {
        return 0.0;
    }
    let s = (1.0 - c * c).max(0.0).sqrt();
    if s == 0.0 {
        return 1.0;
    }
    let a = c / (m * s);
    if a >= 1.6 {
        1.0
    } else {
        ((3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)).clamp(0.0, 1.0)
    }
}

/// Smith masking `G1` for GGX (exact): `2/(1 + √(1 + α² tan²θ))`.
pub fn smith_g1_ggx(cos_theta: f32, alpha: f32) -> f32 {
    let a = alpha.max(MIN_ROUGHNESS);
    let c = cos_theta.min(1.0);
    if c.is_nan() || c <= 0.0 {
        return 0.0;
    }
    let c2 = c * c;
    let tan2 = (1.0 - c2).max(0.0) / c2;
    2.0 / (1.0 + (1.0 + a * a * tan2).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ D(θ)·cos θ dω = 2π ∫₀^{π/2} D cos θ sin θ dθ = 1 (midpoint rule, f64 sum).
    fn projected_integral(d: impl Fn(f32) -> f32) -> f64 {
        let steps = 200_000;
        let h = std::f64::consts::FRAC_PI_2 / steps as f64;
        let mut s = 0.0f64;
        for i in 0..steps {
            let t = (i as f64 + 0.5) * h;
            s += d(t.cos() as f32) as f64 * t.cos() * t.sin();
        }
        s * h * std::f64::consts::TAU
    }

    #[test]
    fn distributions_are_normalised() {
        for &m in &[0.05f32, 0.1, 0.3, 0.7, 1.0] {
            let b = projected_integral(|c| beckmann(c, m));
            let g = projected_integral(|c| ggx(c, m));
            assert!((b - 1.0).abs() < 2e-3, "beckmann m={m}: {b}");
            assert!((g - 1.0).abs() < 2e-3, "ggx α={m}: {g}");
        }
    }

    #[test]
    fn peak_values() {
        // At N·H = 1: Beckmann 1/(π m²); GGX 1/(π α²).
        assert!((beckmann(1.0, 0.5) - 1.0 / (PI * 0.25)).abs() < 1e-5);
        assert!((ggx(1.0, 0.5) - 1.0 / (PI * 0.25)).abs() < 1e-5);
        // Beckmann at tan α = m: e^{-1}/(π m² cos⁴α).
        let m = 0.3f32;
        let c = 1.0 / (1.0 + m * m).sqrt();
        let want = (-1.0f32).exp() / (PI * m * m * c.powi(4));
        assert!((beckmann(c, m) - want).abs() < 1e-4 * want);
    }

    #[test]
    fn terms_are_finite_at_extremes() {
        for &m in &[0.0f32, 1e-9, 1e-3, 1.0, 100.0] {
            for &c in &[-1.0f32, 0.0, 1e-30, 1e-7, 0.5, 1.0, 1.0000001] {
                for v in [
                    beckmann(c, m),
                    ggx(c, m),
                    smith_g1_beckmann(c, m),
                    smith_g1_ggx(c, m),
                ] {
                    assert!(v.is_finite() && v >= 0.0, "m={m} c={c}: {v}");
                }
            }
        }
        assert_eq!(g_cook_torrance(1.0, 1.0, 1.0, 0.0), 1.0);
        assert_eq!(g_cook_torrance(0.5, 0.0, 1.0, 0.5), 0.0);
        // Smith G1 → 1 for a smooth surface seen head-on, and at grazing → 0.
        assert!((smith_g1_ggx(1.0, 0.3) - 1.0).abs() < 1e-6);
        assert!(smith_g1_beckmann(1e-4, 0.3) < 1e-2);
    }
}
