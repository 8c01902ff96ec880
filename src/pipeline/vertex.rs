//! Vertex stage: every vertex through the shader once (indexed shading: a vertex shared by
//! six triangles is transformed and, for Gouraud, lit once).

use glam::Vec4;

use super::clip::outcode;
use super::setup::{project, Projected};
use crate::shading::{Shader, LANES};

/// A vertex after the vertex shader: clip-space position and its varyings.
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex<V> {
    /// Homogeneous clip-space position.
    pub pos: Vec4,
    /// Values to interpolate.
    pub var: V,
}

/// A vertex's screen position, computed once for all triangles that share it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ScreenVertex {
    /// Projected and snapped position (meaningful when `code` is 0).
    pub proj: Projected,
    /// Clip outcode ([`outcode`]), plus [`NO_SCREEN`] when the vertex cannot be projected.
    pub code: u8,
}

/// Outcode bit: inside the clip volume but without a usable screen position.
pub const NO_SCREEN: u8 = 0x80;

/// A vertex after the vertex stage: where it lands on screen and its varyings. (Its
/// clip-space position is recomputed for the rare triangle that needs clipping.)
#[derive(Clone, Copy, Debug)]
pub struct ShadedVertex<V> {
    /// Screen position and outcode.
    pub screen: ScreenVertex,
    /// Values to interpolate.
    pub var: V,
}

/// Outcode and screen position of a clip-space position.
#[inline(always)]
pub fn to_screen(pos: Vec4, width: u32, height: u32) -> ScreenVertex {
    let code = outcode(pos);
    if code != 0 {
        return ScreenVertex {
            proj: Projected::default(),
            code,
        };
    }
    match project(pos, width, height) {
        Some(proj) => ScreenVertex { proj, code: 0 },
        None => ScreenVertex {
            proj: Projected::default(),
            code: NO_SCREEN,
        },
    }
}

/// Shaded vertices in groups of [`LANES`] (the last group padded), as the vertex stage
/// produces them.
pub struct Vertices<V> {
    groups: Vec<[ShadedVertex<V>; LANES]>,
    /// The vertex indices held: `range.start + k` is in group `k / LANES`.
    range: std::ops::Range<usize>,
}

impl<V> Default for Vertices<V> {
    fn default() -> Self {
        Vertices {
            groups: Vec::new(),
            range: 0..0,
        }
    }
}

impl<V: Copy> Vertices<V> {
    /// Vertex `i`, or `None` outside the range run last.
    #[inline(always)]
    pub fn get(&self, i: u32) -> Option<&ShadedVertex<V>> {
        let k = (i as usize).wrapping_sub(self.range.start);
        if k < self.range.len() {
            Some(&self.groups[k / LANES][k % LANES])
        } else {
            None
        }
    }
}

/// Runs the vertex shader for the vertex indices `range`, [`LANES`] at a time through
/// [`Shader::vertices`], and projects each vertex once; in parallel, results in index order.
pub fn run<S: Shader>(
    shader: &S,
    range: std::ops::Range<usize>,
    width: u32,
    height: u32,
    out: &mut Vertices<S::Varyings>,
) {
    out.range = range.clone();
    if range.is_empty() {
        return;
    }
    super::par::map_into(range.len().div_ceil(LANES), &mut out.groups, |g| {
        let first = (range.start + g * LANES) as u32;
        let last = range.end as u32 - 1;
        let v = shader.vertices(std::array::from_fn(|k| (first + k as u32).min(last)));
        v.map(|(pos, var)| ShadedVertex {
            screen: to_screen(pos, width, height),
            var,
        })
    });
}
