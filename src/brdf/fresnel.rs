//! Fresnel reflectance (Cook & Torrance 1982, eq. for `F`; Foley §16.7).
//!
//! Unpolarised reflectance from air (index 1) onto a dielectric of real index `η`
//! or a conductor of complex index `n + ik`, evaluated per RGB channel. `F → 1` at
//! grazing incidence for every material, which is what shifts a Cook–Torrance
//! highlight toward the light's colour at grazing angles.

use glam::Vec3;
use serde::Deserialize;

use crate::check::{check_colour, check_positive};
use crate::colour::Colour;

/// The material's Fresnel behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(try_from = "FresnelSpec")]
pub enum Fresnel {
    /// Dielectric of real refractive index `ior` (> 0), same for all channels.
    /// TOML: `{ ior = 1.5 }`.
    Dielectric {
        /// Refractive index relative to the surrounding medium.
        ior: f32,
    },
    /// Conductor with complex index `n + ik` per RGB channel (both >= 0).
    /// TOML: `{ n = [..], k = [..] }` or `{ metal = "copper" }`.
    Conductor {
        /// Real part of the index, per channel.
        n: Vec3,
        /// Extinction coefficient, per channel.
        k: Vec3,
    },
}

/// Exact Fresnel equations or Schlick's approximation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FresnelApprox {
    /// The full Fresnel equations.
    #[default]
    Exact,
    /// Schlick 1994: `F0 + (1 − F0)(1 − cos θ)^5`, with `F0` from the exact formula at 0°.
    Schlick,
}

/// Measured metals: `(name, n at 650/550/450 nm, k at 650/550/450 nm)`.
///
/// Source: measured optical constants from E. D. Palik (ed.), *Handbook of Optical
/// Constants of Solids* (Academic Press, 1985) — for Cu, Ag and Au going back to
/// P. B. Johnson and R. W. Christy, "Optical Constants of the Noble Metals",
/// Phys. Rev. B 6, 4370 (1972) — sampled at 650 nm (R), 550 nm (G) and 450 nm (B) as
/// in the RGB tables commonly derived from pbrt's measured-metal spectra and the
/// refractiveindex.info database. They were not re-checked against the primary
/// tables here; treat them as good to a few percent, which is ample for RGB rendering.
/// Normal-incidence reflectances they give (`fresnel::conductor(1, n, k)`): copper
/// ≈ (0.93, 0.72, 0.50), gold ≈ (0.94, 0.78, 0.37), silver ≈ (0.96, 0.95, 0.92),
/// aluminium ≈ (0.91, 0.92, 0.92).
pub const METALS: [(&str, [f32; 3], [f32; 3]); 4] = [
    (
        "copper",
        [0.27105, 0.67693, 1.31640],
        [3.60920, 2.62480, 2.29210],
    ),
    (
        "gold",
        [0.18299, 0.42108, 1.37340],
        [3.42420, 2.34590, 1.77040],
    ),
    (
        "silver",
        [0.15943, 0.14512, 0.13547],
        [3.92910, 3.19000, 2.38080],
    ),
    (
        "aluminium",
        [1.51960, 0.96565, 0.53124],
        [7.66350, 6.45810, 5.06990],
    ),
];

impl Fresnel {
    /// A measured metal from [`METALS`] by name (`"copper"`, `"gold"`, `"silver"`,
    /// `"aluminium"`; `"aluminum"` is accepted too).
    pub fn metal(name: &str) -> Option<Fresnel> {
        let name = if name == "aluminum" {
            "aluminium"
        } else {
            name
        };
        METALS
            .iter()
            .find(|m| m.0 == name)
            .map(|&(_, n, k)| Fresnel::Conductor {
                n: Vec3::from_array(n),
                k: Vec3::from_array(k),
            })
    }

    /// Reflectance at incidence cosine `cos_theta` (= V·H), per channel, clamped to [0, 1].
    pub fn reflectance(&self, cos_theta: f32, approx: FresnelApprox) -> Vec3 {
        match approx {
            FresnelApprox::Exact => match *self {
                Fresnel::Dielectric { ior } => Vec3::splat(dielectric(cos_theta, ior)),
                Fresnel::Conductor { n, k } => Vec3::new(
                    conductor(cos_theta, n.x, k.x),
                    conductor(cos_theta, n.y, k.y),
                    conductor(cos_theta, n.z, k.z),
                ),
            },
            FresnelApprox::Schlick => {
                let f0 = self.normal_incidence();
                Vec3::new(
                    schlick(cos_theta, f0.x),
                    schlick(cos_theta, f0.y),
                    schlick(cos_theta, f0.z),
                )
            }
        }
    }

    /// `F0`: `((η−1)/(η+1))²` or `((n−1)² + k²)/((n+1)² + k²)` per channel.
    pub fn normal_incidence(&self) -> Vec3 {
        match *self {
            Fresnel::Dielectric { ior } => Vec3::splat(dielectric(1.0, ior)),
            Fresnel::Conductor { n, k } => Vec3::new(
                conductor(1.0, n.x, k.x),
                conductor(1.0, n.y, k.y),
                conductor(1.0, n.z, k.z),
            ),
        }
    }

    /// `ior > 0`; conductor `n, k >= 0`; everything finite.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Fresnel::Dielectric { ior } => check_positive("fresnel.ior", ior),
            Fresnel::Conductor { n, k } => {
                check_colour("fresnel.n", n)?;
                check_colour("fresnel.k", k)
            }
        }
    }
}

/// Exact unpolarised Fresnel reflectance of a dielectric of relative index `eta`
/// (Cook & Torrance 1982): with `c = cos θ` and `g² = η² + c² − 1`,
/// `F = ½·(g−c)²/(g+c)²·{1 + [c(g+c) − 1]²/[c(g−c) + 1]²}`; `F = 1` under total
/// internal reflection (`g² < 0`, only for `η < 1`).
pub fn dielectric(cos_theta: f32, eta: f32) -> f32 {
    let c = (cos_theta as f64).clamp(1e-9, 1.0);
    let eta = eta as f64;
    let g2 = eta * eta + c * c - 1.0;
    if g2 < 0.0 {
        return 1.0;
    }
    let g = g2.sqrt();
    let a = (g - c) / (g + c);
    let num = c * (g + c) - 1.0;
    let den = c * (g - c) + 1.0;
    let b = if den.abs() > 1e-300 { num / den } else { 0.0 };
    let f = 0.5 * a * a * (1.0 + b * b);
    finite01(f)
}

/// Exact unpolarised Fresnel reflectance of a conductor with complex index
/// `n + ik` (from Maxwell's equations, e.g. Born & Wolf §13.2): with `s² = sin²θ`,
/// `a² + b² = √((n² − k² − s²)² + 4n²k²)`, `a² = ½(a² + b² + n² − k² − s²)`,
/// `Rs = (a²+b² − 2a·c + c²)/(a²+b² + 2a·c + c²)`,
/// `Rp = Rs·(a²+b²·c² − 2a·c·s² + s⁴)/(a²+b²·c² + 2a·c·s² + s⁴)`, `F = (Rs + Rp)/2`.
/// At `θ = 0` this is `((n−1)² + k²)/((n+1)² + k²)`; at `θ = 90°` it is 1.
pub fn conductor(cos_theta: f32, n: f32, k: f32) -> f32 {
    let c = (cos_theta as f64).clamp(0.0, 1.0);
    let (n, k) = (n as f64, k as f64);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let t = n * n - k * k - s2;
    let a2b2 = (t * t + 4.0 * n * n * k * k).sqrt();
    let a = (0.5 * (a2b2 + t)).max(0.0).sqrt();
    let rs_den = a2b2 + 2.0 * a * c + c2;
    let rs = if rs_den > 0.0 {
        (a2b2 - 2.0 * a * c + c2) / rs_den
    } else {
        1.0
    };
    let p_num = a2b2 * c2 - 2.0 * a * c * s2 + s2 * s2;
    let p_den = a2b2 * c2 + 2.0 * a * c * s2 + s2 * s2;
    let rp = if p_den > 0.0 { rs * p_num / p_den } else { rs };
    finite01(0.5 * (rs + rp))
}

/// Schlick's approximation `F0 + (1 − F0)(1 − cos θ)^5`.
pub fn schlick(cos_theta: f32, f0: f32) -> f32 {
    let m = (1.0 - cos_theta.clamp(0.0, 1.0)).powi(5);
    (f0 + (1.0 - f0) * m).clamp(0.0, 1.0)
}

fn finite01(f: f64) -> f32 {
    if f.is_finite() {
        f.clamp(0.0, 1.0) as f32
    } else {
        1.0
    }
}

/// Flat `fresnel = { .. }` table: exactly one of `ior`, `n`+`k`, `metal`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FresnelSpec {
    ior: Option<f32>,
    n: Option<Colour>,
    k: Option<Colour>,
    metal: Option<String>,
}

impl TryFrom<FresnelSpec> for Fresnel {
    type Error = String;

    fn try_from(s: FresnelSpec) -> Result<Fresnel, String> {
        let f = match (s.ior, s.n, s.k, s.metal) {
            (Some(ior), None, None, None) => Fresnel::Dielectric { ior },
            (None, Some(n), Some(k), None) => Fresnel::Conductor { n: n.0, k: k.0 },
            (None, None, None, Some(m)) => Fresnel::metal(&m).ok_or_else(|| {
                let known: Vec<&str> = METALS.iter().map(|m| m.0).collect();
                format!(
                    "fresnel.metal: unknown metal \"{m}\" (known: {})",
                    known.join(", ")
                )
            })?,
            _ => {
                return Err(
                    "fresnel: give exactly one of { ior }, { n, k } or { metal }".to_string(),
                )
            }
        };
        f.validate()?;
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_normal_incidence_and_grazing() {
        for &eta in &[1.0f32, 1.33, 1.5, 2.4, 4.0] {
            let want = ((eta - 1.0) / (eta + 1.0)).powi(2);
            assert!((dielectric(1.0, eta) - want).abs() < 1e-6, "{eta}");
            assert!(dielectric(1e-7, eta) > 0.999 || eta == 1.0, "{eta}");
            assert!((dielectric(0.0, eta) - 1.0).abs() < 1e-3 || eta == 1.0);
            let s = Fresnel::Dielectric { ior: eta };
            assert!(
                (s.reflectance(1.0, FresnelApprox::Schlick).x - want).abs() < 1e-6,
                "schlick F0 {eta}"
            );
        }
        // Known value: glass (1.5) at 0° is 0.04.
        assert!((dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        // Total internal reflection for η < 1 beyond the critical angle.
        assert_eq!(dielectric(0.1, 1.0 / 1.5), 1.0);
        // Monotone increase toward grazing for η > 1 past Brewster is not required, but
        // F stays in [0, 1] everywhere.
        for i in 0..=100 {
            let f = dielectric(i as f32 / 100.0, 1.5);
            assert!((0.0..=1.0).contains(&f));
        }
    }

    /// Brewster's angle: Rp = 0 so F = Rs/2, with Rs = ((η²−1)/(η²+1))² there.
    #[test]
    fn dielectric_brewster() {
        let eta = 1.5f32;
        let tb = eta.atan();
        let rs = ((eta * eta - 1.0) / (eta * eta + 1.0)).powi(2);
        assert!((dielectric(tb.cos(), eta) - rs / 2.0).abs() < 1e-6);
    }

    #[test]
    fn conductor_normal_incidence_and_grazing() {
        for &(n, k) in &[
            (0.27f32, 3.6f32),
            (1.5, 7.6),
            (0.0, 0.0),
            (2.0, 0.0),
            (0.2, 0.0),
        ] {
            let want = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
            assert!((conductor(1.0, n, k) - want).abs() < 1e-6, "{n} {k}");
            assert!((conductor(0.0, n, k) - 1.0).abs() < 1e-6, "{n} {k}");
            let f = Fresnel::Conductor {
                n: Vec3::splat(n),
                k: Vec3::splat(k),
            };
            assert!((f.reflectance(1.0, FresnelApprox::Schlick).x - want).abs() < 1e-6);
            assert!((f.reflectance(0.0, FresnelApprox::Schlick).x - 1.0).abs() < 1e-6);
        }
    }

    /// With k = 0 the conductor equations reduce to the dielectric ones (two
    /// independent derivations of the same physics).
    #[test]
    fn conductor_with_k_zero_equals_dielectric() {
        for &eta in &[1.2f32, 1.5, 2.4] {
            for i in 0..=50 {
                let c = i as f32 / 50.0;
                let a = conductor(c, eta, 0.0);
                let b = dielectric(c, eta);
                assert!((a - b).abs() < 1e-5, "η={eta} c={c}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn metals_table() {
        for name in ["copper", "gold", "silver", "aluminium", "aluminum"] {
            let f = Fresnel::metal(name).unwrap();
            assert!(f.validate().is_ok());
            let f0 = f.normal_incidence();
            assert!(
                f0.min_element() > 0.3 && f0.max_element() < 1.0,
                "{name} {f0}"
            );
            // F → 1 at grazing: the highlight takes the light's colour.
            let g = f.reflectance(1e-4, FresnelApprox::Exact);
            assert!(g.min_element() > 0.99, "{name} {g}");
        }
        let gold = Fresnel::metal("gold").unwrap().normal_incidence();
        assert!(gold.x > gold.y && gold.y > gold.z);
        let cu = Fresnel::metal("copper").unwrap().normal_incidence();
        assert!(cu.x > cu.y && cu.x > cu.z);
        assert!(Fresnel::metal("tin").is_none());
    }

    #[test]
    fn validation() {
        assert_eq!(
            Fresnel::Dielectric { ior: 0.0 }.validate().unwrap_err(),
            "fresnel.ior: must be > 0, got 0"
        );
        let c = Fresnel::Conductor {
            n: Vec3::new(0.2, -1.0, 0.3),
            k: Vec3::ONE,
        };
        assert_eq!(c.validate().unwrap_err(), "fresnel.n: must be >= 0, got -1");
        let c = Fresnel::Conductor {
            n: Vec3::ONE,
            k: Vec3::new(0.2, 1.0, -3.0),
        };
        assert_eq!(c.validate().unwrap_err(), "fresnel.k: must be >= 0, got -3");
        let c = Fresnel::Conductor {
            n: Vec3::ONE,
            k: Vec3::NAN,
        };
        assert!(c
            .validate()
            .unwrap_err()
            .starts_with("fresnel.k: must be finite"));
    }
}
