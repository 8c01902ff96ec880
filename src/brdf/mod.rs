//! Reflection models (placeholder until the full illumination module lands).
use glam::Vec3;
/// Material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// ka.
    pub ka: Vec3,
    /// kd.
    pub kd: Vec3,
    /// ks.
    pub ks: Vec3,
    /// Model.
    pub model: Reflection,
    /// Two-sided.
    pub two_sided: bool,
}
/// Reflection model.
#[derive(Clone, Debug, PartialEq)]
pub enum Reflection {
    /// Unlit.
    Unlit,
    /// Phong.
    Phong {
        /// n.
        n: f32,
        /// normalized.
        normalized: bool,
    },
}
impl Material {
    /// Phong material.
    pub fn phong(ka: Vec3, kd: Vec3, ks: Vec3, n: f32) -> Self {
        Material { ka, kd, ks, model: Reflection::Phong { n, normalized: false }, two_sided: false }
    }
    /// Unlit.
    pub fn unlit(c: Vec3) -> Self {
        Material { ka: Vec3::ZERO, kd: c, ks: Vec3::ZERO, model: Reflection::Unlit, two_sided: false }
    }
}
