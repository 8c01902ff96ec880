//! Point light (lecture "Point Light": position and intensity, radiates equally in
//! all directions; `L = P_light − P_surface` normalised), with Foley eq. 16.8 attenuation.

use glam::Vec3;

use crate::check::{check_colour, check_point};
use crate::light::{toward, Attenuation, Incident};

/// A point light at `position` with RGB `intensity` (`Ip`) and distance attenuation.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    /// Position of the light (world space).
    pub position: Vec3,
    /// RGB intensity `Ip`.
    pub intensity: Vec3,
    /// Distance attenuation `f_att` (default: none).
    pub attenuation: Attenuation,
}

impl PointLight {
    /// A point light with no attenuation.
    pub fn new(position: Vec3, intensity: Vec3) -> Self {
        PointLight {
            position,
            intensity,
            attenuation: Attenuation::None,
        }
    }

    /// `L = normalize(position − p)`, intensity `Ip·f_att(d)`; `None` when `p` is at the light.
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        let (l, d) = toward(self.position, p)?;
        Some(Incident {
            l,
            intensity: self.intensity * self.attenuation.factor(d),
            distance: d,
        })
    }

    /// Rejects non-finite position, negative/NaN intensity and bad attenuation.
    pub fn validate(&self) -> Result<(), String> {
        check_point("position", self.position)?;
        check_colour("intensity", self.intensity)?;
        self.attenuation.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incident_direction_and_attenuation() {
        let l = PointLight {
            position: Vec3::new(0.0, 3.0, 4.0),
            intensity: Vec3::new(2.0, 1.0, 0.5),
            attenuation: Attenuation::InverseSquare,
        };
        let inc = l.incident(Vec3::ZERO).unwrap();
        assert!((inc.l - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6);
        assert!((inc.distance - 5.0).abs() < 1e-6);
        assert!((inc.intensity - Vec3::new(2.0, 1.0, 0.5) / 25.0).length() < 1e-7);
        assert!(l.incident(l.position).is_none());
    }

    #[test]
    fn validation() {
        let mut l = PointLight::new(Vec3::ZERO, Vec3::ONE);
        assert!(l.validate().is_ok());
        l.intensity = Vec3::new(1.0, -0.5, 0.0);
        assert_eq!(
            l.validate().unwrap_err(),
            "intensity: must be >= 0, got -0.5"
        );
        l.intensity = Vec3::ONE;
        l.position = Vec3::new(f32::NAN, 0.0, 0.0);
        assert!(l
            .validate()
            .unwrap_err()
            .starts_with("position: must be finite"));
    }
}
