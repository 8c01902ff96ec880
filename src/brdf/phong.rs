//! Phong (Foley eq. 16.14) and Blinn–Phong specular lobes.
//!
//! All vectors are unit: `n` surface normal, `l` toward the light, `v` toward the viewer.

use std::f32::consts::PI;

use glam::Vec3;

/// Phong lobe `max(R·V, 0)^n` with `R = 2(N·L)N − L` (Foley eq. 16.12–16.14). The
/// horizon test (`N·L > 0`) is the caller's; `n = 0` gives the constant lobe 1.
pub fn phong_lobe(n: Vec3, l: Vec3, v: Vec3, exponent: f32) -> f32 {
    let r = 2.0 * n.dot(l) * n - l;
    pow_clamped(r.dot(v), exponent)
}

/// Blinn–Phong lobe `max(N·H, 0)^n` with `H = normalize(L + V)` (0 if `L = −V`).
pub fn blinn_lobe(n: Vec3, l: Vec3, v: Vec3, exponent: f32) -> f32 {
    match (l + v).try_normalize() {
        Some(h) => pow_clamped(n.dot(h), exponent),
        None => 0.0,
    }
}

/// Energy normalisation of the Phong lobe, `(n + 2)/(2π)`.
pub fn phong_normalization(exponent: f32) -> f32 {
    (exponent + 2.0) / (2.0 * PI)
}

/// Energy normalisation of the Blinn–Phong lobe, `(n + 8)/(8π)`.
pub fn blinn_normalization(exponent: f32) -> f32 {
    (exponent + 8.0) / (8.0 * PI)
}

/// `max(x, 0)^e`, clamped into `[0, 1]` (x is a cosine) and finite.
fn pow_clamped(x: f32, e: f32) -> f32 {
    // Outside the lobe (most fragments): 0^e = 0 for e > 0, without a powf.
    if x <= 0.0 && e > 0.0 {
        return 0.0;
    }
    let x = x.clamp(0.0, 1.0);
    let y = x.powf(e.max(0.0));
    if y.is_finite() {
        y
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin())
    }

    /// (R·V) = 2(N·L)(N·V) − L·V is symmetric in L and V, so the lobe is reciprocal.
    #[test]
    fn phong_and_blinn_are_reciprocal() {
        let n = Vec3::Y;
        for &(a, b) in &[
            ((10.0, 0.0), (35.0, 170.0)),
            ((60.0, 40.0), (20.0, 200.0)),
            ((80.0, 5.0), (75.0, 190.0)),
        ] {
            let l = dir(a.0, a.1);
            let v = dir(b.0, b.1);
            for &e in &[1.0f32, 8.0, 100.0] {
                let x = phong_lobe(n, l, v, e);
                let y = phong_lobe(n, v, l, e);
                assert!((x - y).abs() <= 1e-6 * x.max(1e-30), "{x} {y}");
                let x = blinn_lobe(n, l, v, e);
                let y = blinn_lobe(n, v, l, e);
                assert!((x - y).abs() <= 1e-6 * x.max(1e-30), "{x} {y}");
            }
        }
    }

    #[test]
    fn closed_forms() {
        // V at 20° from the mirror direction: cos^n 20°.
        let n = Vec3::Y;
        let l = dir(30.0, 0.0);
        let v = dir(50.0, 180.0); // mirror of l is (30°, 180°)
        let want = 20f32.to_radians().cos().powf(7.0);
        assert!((phong_lobe(n, l, v, 7.0) - want).abs() < 1e-6);
        // Blinn: H halfway between l and v.
        let h = (l + v).normalize();
        assert!((blinn_lobe(n, l, v, 7.0) - h.y.powf(7.0)).abs() < 1e-6);
        // n = 0: constant 1; n = 10000 off-peak: 0; on peak: 1.
        assert_eq!(phong_lobe(n, l, -l, 0.0), 1.0);
        assert_eq!(phong_lobe(n, l, v, 10_000.0), 0.0);
        let mirror = 2.0 * n.dot(l) * n - l;
        assert!((phong_lobe(n, l, mirror, 10_000.0) - 1.0).abs() < 1e-2);
        assert_eq!(blinn_lobe(n, l, -l, 5.0), 0.0);
        assert!((phong_normalization(0.0) - 1.0 / PI).abs() < 1e-7);
        assert!((blinn_normalization(0.0) - 1.0 / PI).abs() < 1e-7);
    }

    /// Normalised Phong at normal incidence conserves energy: with L = N the lobe is
    /// cos^n θ_v, and 2π∫ (n+2)/(2π)·cos^n θ·cos θ sin θ dθ = 1.
    #[test]
    fn phong_normalization_integrates_to_one() {
        for &e in &[1.0f32, 10.0, 100.0] {
            let steps = 20_000;
            let h = std::f64::consts::FRAC_PI_2 / steps as f64;
            let mut s = 0.0f64;
            for i in 0..steps {
                let t = (i as f64 + 0.5) * h;
                let v = Vec3::new(t.sin() as f32, t.cos() as f32, 0.0);
                let f = phong_lobe(Vec3::Y, Vec3::Y, v, e) * phong_normalization(e);
                s += f as f64 * t.cos() * t.sin();
            }
            let a = s * h * std::f64::consts::TAU;
            assert!((a - 1.0).abs() < 1e-3, "n={e}: {a}");
        }
    }
}
