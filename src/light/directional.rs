//! Directional light (lecture "Directional Light": a point light at infinity, all
//! rays parallel, `L = −direction`).

use glam::Vec3;

use crate::check::{check_colour, check_direction};
use crate::light::Incident;

/// A directional light: parallel rays travelling along `direction`, no attenuation.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Direction the light travels (need not be unit); `L = −direction`.
    pub direction: Vec3,
    /// RGB intensity `Ip`.
    pub intensity: Vec3,
}

impl DirectionalLight {
    /// `L = −normalize(direction)` everywhere; `None` for a zero or non-finite direction.
    pub fn incident(&self, _p: Vec3) -> Option<Incident> {
        let l = crate::check::unit_or_zero(-self.direction);
        if l == Vec3::ZERO {
            return None;
        }
        Some(Incident {
            l,
            intensity: self.intensity,
            distance: f32::INFINITY,
        })
    }

    /// Rejects a zero/non-finite direction and negative/NaN intensity.
    pub fn validate(&self) -> Result<(), String> {
        check_direction("direction", self.direction)?;
        check_colour("intensity", self.intensity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn l_is_minus_direction() {
        let d = DirectionalLight {
            direction: Vec3::new(0.0, -2.0, 0.0),
            intensity: Vec3::ONE,
        };
        assert_eq!(d.incident(Vec3::splat(9.0)).unwrap().l, Vec3::Y);
        let z = DirectionalLight {
            direction: Vec3::ZERO,
            intensity: Vec3::ONE,
        };
        assert!(z.incident(Vec3::ZERO).is_none());
        assert_eq!(
            z.validate().unwrap_err(),
            "direction: must be non-zero, got [0, 0, 0]"
        );
    }
}
