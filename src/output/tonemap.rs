//! Exposure and tone mapping: linear scene values → display values in [0, 1], before the
//! sRGB encode of 8-bit outputs (float outputs keep the renderer's values).

use glam::Vec3;

/// How values above 1 reach the display.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToneMap {
    /// Clamp to [0, 1] (the textbook figures' default: what the equation gives, cut at white).
    #[default]
    None,
    /// Reinhard et al. 2002, eq. 3, per channel: `c / (1 + c)`.
    Reinhard,
    /// Narkowicz's 2015 fit of the ACES filmic curve, per channel:
    /// `c(2.51c + 0.03) / (c(2.43c + 0.59) + 0.14)`, clamped.
    Aces,
}

impl ToneMap {
    /// Every operator with its command-line name.
    pub const ALL: [(ToneMap, &'static str); 3] = [
        (ToneMap::None, "none"),
        (ToneMap::Reinhard, "reinhard"),
        (ToneMap::Aces, "aces"),
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        ToneMap::ALL
            .iter()
            .find(|(t, _)| *t == self)
            .map_or("none", |(_, n)| n)
    }

    #[inline]
    fn curve(self, c: f32) -> f32 {
        match self {
            ToneMap::None => c,
            ToneMap::Reinhard => c / (1.0 + c),
            ToneMap::Aces => (c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14),
        }
    }
}

impl std::str::FromStr for ToneMap {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ToneMap::ALL
            .iter()
            .find(|(_, n)| n.eq_ignore_ascii_case(s))
            .map(|(t, _)| *t)
            .ok_or_else(|| format!("unknown tone map {s:?} (none, reinhard, aces)"))
    }
}

/// Exposure in stops and a tone map: `display = clamp(tone(c·2^ev))`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exposure {
    /// Stops: +1 doubles every linear value, −1 halves it.
    pub ev: f32,
    /// The curve applied after the exposure.
    pub tone: ToneMap,
}

impl Exposure {
    /// Whether this changes nothing (0 EV, clamp).
    pub fn is_identity(&self) -> bool {
        self.ev == 0.0 && self.tone == ToneMap::None
    }

    /// The display value of linear colour `c`, in [0, 1] (NaN → 0).
    #[inline]
    pub fn apply(&self, c: Vec3) -> Vec3 {
        let gain = self.ev.exp2();
        let f = |x: f32| {
            let y = self.tone.curve(x * gain);
            if y.is_nan() {
                0.0
            } else {
                y.clamp(0.0, 1.0)
            }
        };
        Vec3::new(f(c.x), f(c.y), f(c.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_stop_doubles_linear_values() {
        let e = Exposure {
            ev: 1.0,
            tone: ToneMap::None,
        };
        assert_eq!(e.apply(Vec3::new(0.1, 0.25, 0.4)), Vec3::new(0.2, 0.5, 0.8));
        let e = Exposure {
            ev: -2.0,
            tone: ToneMap::None,
        };
        assert_eq!(e.apply(Vec3::new(2.0, 1.0, 8.0)), Vec3::new(0.5, 0.25, 1.0));
        assert!(Exposure::default().is_identity());
    }

    #[test]
    fn curves_closed_forms() {
        let r = Exposure {
            ev: 0.0,
            tone: ToneMap::Reinhard,
        };
        assert_eq!(r.apply(Vec3::new(1.0, 3.0, 0.0)), Vec3::new(0.5, 0.75, 0.0));
        let a = Exposure {
            ev: 0.0,
            tone: ToneMap::Aces,
        };
        // At 1: 2.54 / 3.16; large values approach 2.51/2.43 > 1, clamped to 1.
        assert!((a.apply(Vec3::ONE).x - 2.54 / 3.16).abs() < 1e-6);
        assert_eq!(a.apply(Vec3::splat(1e6)).x, 1.0);
        assert_eq!(a.apply(Vec3::splat(f32::NAN)), Vec3::ZERO);
        for (t, n) in ToneMap::ALL {
            assert_eq!(n.parse::<ToneMap>().unwrap(), t);
            assert_eq!(t.name(), n);
        }
        assert!("filmic".parse::<ToneMap>().is_err());
    }
}
