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

const CHUNK: usize = 4096;

/// Runs `shader.vertex` for indices `0..count`, in parallel chunks, results in index order.
pub fn run<S: Shader>(shader: &S, count: usize) -> Vec<ClipVertex<S::Varyings>> {
    let chunks = count.div_ceil(CHUNK);
    let parts = super::par::map(chunks, |c| {
        let lo = c * CHUNK;
        let hi = (lo + CHUNK).min(count);
        (lo..hi)
            .map(|i| {
                let (pos, var) = shader.vertex(i as u32);
                ClipVertex { pos, var }
            })
            .collect::<Vec<_>>()
    });
    let mut out = Vec::with_capacity(count);
    for p in parts {
        out.extend(p);
    }
    out
}
