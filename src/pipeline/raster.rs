//! Tile rasterization: 8×8 blocks classified whole (reject / accept / test each pixel), an
//! early depth test before the fragment shader, perspective-correct interpolation.

use glam::Vec3;

use super::bin::{classify, Coverage};
use super::framebuffer::TILE;
use super::setup::{Triangle, HALF, ONE};
use crate::shading::{Shader, Varyings};

/// Block edge for whole-block accept/reject.
pub const BLOCK: i32 = 8;

/// How fragments combine with what is already in the framebuffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Blend {
    /// The fragment replaces the pixel.
    #[default]
    Replace,
    /// The fragment is added to the pixel (used to count coverage).
    Add,
}

/// Fixed-function state of a draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RasterState {
    /// Face culling.
    pub cull: super::CullMode,
    /// Keep only fragments nearer than the stored depth (`z < depth`).
    pub depth_test: bool,
    /// Store the depth of accepted fragments.
    pub depth_write: bool,
    /// Colour combination.
    pub blend: Blend,
}

impl Default for RasterState {
    fn default() -> Self {
        RasterState {
            cull: super::CullMode::Back,
            depth_test: true,
            depth_write: true,
            blend: Blend::Replace,
        }
    }
}

/// One tile's pixels, borrowed for the duration of its rasterization.
pub struct TileTarget<'a> {
    /// Colour, 64×64 row-major.
    pub color: &'a mut [Vec3],
    /// Depth, 64×64 row-major.
    pub depth: &'a mut [f32],
    /// Pixel coordinates of the tile's top-left corner.
    pub origin: [i32; 2],
}

/// Rasterizes `tri` into the tile; returns the number of fragments shaded.
#[inline]
pub fn rasterize<S: Shader>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
) -> u64 {
    let [ox, oy] = tile.origin;
    let t = TILE as i32;
    let x0 = tri.min[0].max(ox);
    let y0 = tri.min[1].max(oy);
    let x1 = tri.max[0].min(ox + t - 1);
    let y1 = tri.max[1].min(oy + t - 1);
    if x0 > x1 || y0 > y1 {
        return 0;
    }
    let mut shaded = 0;
    // Blocks aligned to the tile grid.
    let mut by = oy + ((y0 - oy) / BLOCK) * BLOCK;
    while by <= y1 {
        let (py0, py1) = (by.max(y0), (by + BLOCK - 1).min(y1));
        let mut bx = ox + ((x0 - ox) / BLOCK) * BLOCK;
        while bx <= x1 {
            let (px0, px1) = (bx.max(x0), (bx + BLOCK - 1).min(x1));
            match classify(tri, px0, py0, px1, py1) {
                Coverage::Outside => {}
                Coverage::Inside => {
                    shaded += block::<S, true>(shader, tri, tile, state, [px0, py0, px1, py1])
                }
                Coverage::Partial => {
                    shaded += block::<S, false>(shader, tri, tile, state, [px0, py0, px1, py1])
                }
            }
            bx += BLOCK;
        }
        by += BLOCK;
    }
    shaded
}

/// Walks the pixels of one block; `FULL` skips the per-pixel edge test.
#[inline(always)]
fn block<S: Shader, const FULL: bool>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
    [px0, py0, px1, py1]: [i32; 4],
) -> u64 {
    let [ox, oy] = tile.origin;
    let [e0, e1, e2] = &tri.edges;
    let sx = px0 as i64 * ONE + HALF;
    let mut shaded = 0;
    for py in py0..=py1 {
        let sy = py as i64 * ONE + HALF;
        let mut w = [e0.eval(sx, sy), e1.eval(sx, sy), e2.eval(sx, sy)];
        let row = ((py - oy) * TILE as i32) as usize;
        for px in px0..=px1 {
            let covered = FULL || (w[0] >= e0.bias && w[1] >= e1.bias && w[2] >= e2.bias);
            if covered {
                let idx = row + (px - ox) as usize;
                let l = [
                    w[0] as f32 * tri.inv_area,
                    w[1] as f32 * tri.inv_area,
                    w[2] as f32 * tri.inv_area,
                ];
                let z = l[0] * tri.z[0] + l[1] * tri.z[1] + l[2] * tri.z[2];
                if !state.depth_test || z < tile.depth[idx] {
                    if state.depth_write {
                        tile.depth[idx] = z;
                    }
                    // Perspective-correct weights: interpolate attribute/w and 1/w linearly
                    // in screen space, then divide (Heckbert & Moreton 1991).
                    let q = [
                        l[0] * tri.inv_w[0],
                        l[1] * tri.inv_w[1],
                        l[2] * tri.inv_w[2],
                    ];
                    let s = 1.0 / (q[0] + q[1] + q[2]);
                    let var = S::Varyings::weighted(
                        [&tri.var[0], &tri.var[1], &tri.var[2]],
                        [q[0] * s, q[1] * s, q[2] * s],
                    );
                    let c = shader.fragment(&var, &tri.face);
                    match state.blend {
                        Blend::Replace => tile.color[idx] = c,
                        Blend::Add => tile.color[idx] += c,
                    }
                    shaded += 1;
                }
            }
            w[0] += e0.a * ONE;
            w[1] += e1.a * ONE;
            w[2] += e2.a * ONE;
        }
    }
    shaded
}
