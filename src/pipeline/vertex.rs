//! Vertex stage: every vertex through the shader once (indexed shading: a vertex shared by
//! six triangles is transformed and, for Gouraud, lit once).

use glam::Vec4;

use super::clip::outcode;
use super::setup::{project, Projected};
use crate::shading::{Shader, Varyings, LANES};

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
/// produces them: in each group the screen positions, then the varyings (structure of arrays
/// per group), so the front end, which reads every triangle's screen positions but the
/// varyings only of the few it keeps, does not pull the varyings through the cache.
pub struct Vertices<V> {
    groups: Vec<VertexGroup<V>>,
    /// The vertex indices held: `range.start + k` is in group `k / LANES`.
    range: std::ops::Range<usize>,
}

/// [`LANES`] consecutive vertices after the vertex stage.
#[derive(Clone, Copy)]
struct VertexGroup<V> {
    screen: [ScreenVertex; LANES],
    var: [V; LANES],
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
    /// Where vertex `i` lands on screen, or `None` outside the range run last.
    #[inline(always)]
    pub fn screen(&self, i: u32) -> Option<&ScreenVertex> {
        let k = (i as usize).wrapping_sub(self.range.start);
        if k < self.range.len() {
            Some(&self.groups[k / LANES].screen[k % LANES])
        } else {
            None
        }
    }

    /// The varyings of vertex `i`, which must be in the range run last (its
    /// [`Vertices::screen`] is `Some`).
    #[inline(always)]
    pub fn var(&self, i: u32) -> V {
        let k = i as usize - self.range.start;
        self.groups[k / LANES].var[k % LANES]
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
    // Each group is written in place: returned by value, 8 vertices would be copied again.
    let groups = range.len().div_ceil(LANES);
    let blank = VertexGroup {
        screen: [ScreenVertex::default(); LANES],
        var: [S::Varyings::from_components(|_| 0.0); LANES],
    };
    out.groups.resize(groups, blank);
    super::par::for_each_mut(&mut out.groups, |g, group| {
        let first = (range.start + g * LANES) as u32;
        let last = range.end as u32 - 1;
        crate::simd::dispatch(Group {
            shader,
            indices: std::array::from_fn(|k| (first + k as u32).min(last)),
            size: [width, height],
            out: group,
        })
    });
}

/// One group of [`LANES`] vertices through the shader and onto the screen, compiled per
/// instruction set.
struct Group<'a, S: Shader> {
    shader: &'a S,
    indices: [u32; LANES],
    size: [u32; 2],
    out: &'a mut VertexGroup<S::Varyings>,
}

impl<S: Shader> crate::simd::Kernel for Group<'_, S> {
    type Output = ();

    #[inline(always)]
    fn run<A: crate::simd::Isa>(self, _: A) {
        let [width, height] = self.size;
        let v = self.shader.vertices(self.indices);
        for (k, (pos, var)) in v.into_iter().enumerate() {
            self.out.screen[k] = to_screen(pos, width, height);
            self.out.var[k] = var;
        }
    }
}
