//! Vertex stage: every vertex through the shader once (indexed shading: a vertex shared by
//! six triangles is transformed and, for Gouraud, lit once).

use glam::Vec4;

use crate::shading::Shader;

/// A vertex after the vertex shader: clip-space position and its varyings.
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex<V> {
    /// Homogeneous clip-space position.
    pub pos: Vec4,
    /// Values to interpolate.
    pub var: V,
}

/// Runs `shader.vertex` for indices `0..count` in parallel, results in index order.
pub fn run<S: Shader>(shader: &S, count: usize) -> Vec<ClipVertex<S::Varyings>> {
    let mut out = Vec::new();
    super::par::map_into(count, &mut out, |i| {
        let (pos, var) = shader.vertex(i as u32);
        ClipVertex { pos, var }
    });
    out
}
