//! The shader stage: the [`Shader`] trait the rasterizer is generic over (monomorphised, so
//! nothing is dispatched dynamically per fragment), and the three shading frequencies built on
//! [`crate::illumination::shade`].

mod auto;
mod frequency;
mod varyings;

pub use auto::{prefers_fragments, AutoShader, DEFAULT_BUDGET};
pub use frequency::{FlatShader, Frequency, GouraudShader, PhongShader, SurfaceInputs};
pub use varyings::Varyings;

use glam::{Vec3, Vec4};

/// A programmable vertex + fragment stage, in the spirit of euc's `Pipeline`.
///
/// The rasterizer calls [`Shader::vertex`] once per vertex index, [`Shader::face`] once per
/// triangle that survives trivial rejection (its value is constant over the face — the flat
/// "provoking" value), and [`Shader::fragment`] once per fragment that passes the early
/// depth test, with the varyings interpolated perspective-correctly.
pub trait Shader: Sync {
    /// Values interpolated across triangles.
    type Varyings: Varyings;
    /// A value computed once per face and handed unchanged to each of its fragments.
    type Face: Copy + Send + Sync;

    /// Clip-space position and varyings of vertex `index`.
    fn vertex(&self, index: u32) -> (Vec4, Self::Varyings);
    /// The per-face value of the triangle with these vertex indices.
    fn face(&self, indices: [u32; 3]) -> Self::Face;
    /// Linear RGB colour of a fragment.
    fn fragment(&self, varyings: &Self::Varyings, face: &Self::Face) -> Vec3;
}
