//! Light sources (placeholder until the full illumination module lands).
use glam::Vec3;

/// A light source.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Point light.
    Point(PointLight),
    /// Directional light.
    Directional(DirectionalLight),
}
/// Point light.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// RGB intensity.
    pub intensity: Vec3,
    /// Attenuation.
    pub attenuation: Attenuation,
}
/// Attenuation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Attenuation {
    /// None.
    #[default]
    None,
}
/// Directional light.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Direction light travels.
    pub direction: Vec3,
    /// RGB intensity.
    pub intensity: Vec3,
}
/// Ambient + lights.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Lighting {
    /// Ia.
    pub ambient: Vec3,
    /// Lights.
    pub lights: Vec<Light>,
}
