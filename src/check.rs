//! Parameter validation shared by the lights, the reflection models and the scene files.
//! Each check returns a message naming the field, e.g. `exponent: must be >= 0, got -1`,
//! which the caller wraps with its file and line.

use glam::Vec3;

/// `field: must be finite, got NaN` unless `x` is finite.
pub(crate) fn check_finite(field: &str, x: f32) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("{field}: must be finite, got {x}"))
    }
}

/// Finite and `>= 0`.
pub(crate) fn check_nonneg(field: &str, x: f32) -> Result<(), String> {
    check_finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(format!("{field}: must be >= 0, got {x}"))
    }
}

/// Finite and `> 0`.
pub(crate) fn check_positive(field: &str, x: f32) -> Result<(), String> {
    check_finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(format!("{field}: must be > 0, got {x}"))
    }
}

/// Every channel finite and `>= 0`.
pub(crate) fn check_colour(field: &str, c: Vec3) -> Result<(), String> {
    for x in c.to_array() {
        check_nonneg(field, x)?;
    }
    Ok(())
}

/// Every component finite.
pub(crate) fn check_point(field: &str, p: Vec3) -> Result<(), String> {
    if p.is_finite() {
        Ok(())
    } else {
        Err(format!("{field}: must be finite, got {}", fmt_vec(p)))
    }
}

/// Finite and of non-zero length.
pub(crate) fn check_direction(field: &str, d: Vec3) -> Result<(), String> {
    check_point(field, d)?;
    if d.length_squared() > 0.0 && d.length_squared().is_finite() {
        Ok(())
    } else {
        Err(format!("{field}: must be non-zero, got {}", fmt_vec(d)))
    }
}

/// `[x, y, z]` with `f32` Display formatting.
pub(crate) fn fmt_vec(v: Vec3) -> String {
    format!("[{}, {}, {}]", v.x, v.y, v.z)
}

/// `v` if it is already unit length (the common case: callers pass normalised vectors), else
/// `v` normalised, or zero. Skips a square root and a division per call on the hot path.
#[inline]
pub(crate) fn unit_or_zero(v: Vec3) -> Vec3 {
    if (v.length_squared() - 1.0).abs() <= 1e-6 {
        v
    } else {
        v.try_normalize().unwrap_or(Vec3::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_field() {
        assert_eq!(
            check_nonneg("exponent", -1.0).unwrap_err(),
            "exponent: must be >= 0, got -1"
        );
        assert_eq!(
            check_direction("axis", Vec3::ZERO).unwrap_err(),
            "axis: must be non-zero, got [0, 0, 0]"
        );
        assert!(check_colour("intensity", Vec3::new(1.0, f32::NAN, 0.0))
            .unwrap_err()
            .starts_with("intensity: must be finite"));
    }
}
