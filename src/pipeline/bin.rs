//! Binning: each set-up triangle is listed in every 64×64 tile it may touch. Tiles inside
//! the bounding box that lie wholly outside one edge are skipped (the same corner test the
//! rasterizer uses for 8×8 blocks).

use super::framebuffer::TILE;
use super::setup::{Triangle, HALF, ONE};
use crate::simd::WriteAhead;

/// Per-tile lists of triangle indices, in submission order.
pub struct Bins {
    /// `lists[tile]` holds indices into the chunk's triangle vector.
    pub lists: Vec<Vec<u32>>,
    /// Set with more than one thread: each push hints the list's next line (16 entries on)
    /// for writing ([`WriteAhead`]); the chunk's triangle and point pushes use it too.
    pub ahead: Option<WriteAhead>,
}

impl Bins {
    /// Empty lists for `tiles` tiles.
    pub fn new(tiles: usize) -> Self {
        Bins {
            lists: (0..tiles).map(|_| Vec::new()).collect(),
            ahead: None,
        }
    }

    /// Appends `index` to list `tile`.
    #[inline(always)]
    pub fn push(&mut self, tile: usize, index: u32) {
        let list = &mut self.lists[tile];
        list.push(index);
        WriteAhead::past_end(self.ahead, list, 16);
    }

    /// Empties every list (keeping its memory) for `tiles` tiles.
    pub fn reset(&mut self, tiles: usize) {
        self.lists.resize_with(tiles, Vec::new);
        for l in &mut self.lists {
            l.clear();
        }
    }
}

/// Classification of a pixel rectangle against a triangle's three edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coverage {
    /// No sample of the rectangle is inside.
    Outside,
    /// Every sample is inside.
    Inside,
    /// Some may be inside.
    Partial,
}

/// Classifies the samples of the inclusive pixel rectangle `[x0, x1] × [y0, y1]`. An edge
/// function is linear, so its extremes over the rectangle are at two of its corners.
/// Inlined: it runs once per 8×8 block inside the tile raster's instruction-set clone.
#[inline(always)]
pub fn classify<V, F>(tri: &Triangle<V, F>, x0: i32, y0: i32, x1: i32, y1: i32) -> Coverage {
    let sx = x0 as i64 * ONE + HALF;
    let sy = y0 as i64 * ONE + HALF;
    let dx = (x1 - x0) as i64 * ONE;
    let dy = (y1 - y0) as i64 * ONE;
    let mut inside = true;
    for e in &tri.edges {
        let e0 = e.eval(sx, sy);
        let (ax, by, bias) = (e.a as i64 * dx, e.b as i64 * dy, e.bias());
        let hi = e0 + ax.max(0) + by.max(0);
        if hi < bias {
            return Coverage::Outside;
        }
        let lo = e0 + ax.min(0) + by.min(0);
        inside &= lo >= bias;
    }
    if inside {
        Coverage::Inside
    } else {
        Coverage::Partial
    }
}

/// Adds triangle `index` to the lists of the tiles it touches.
pub fn bin<V, F>(bins: &mut Bins, index: u32, tri: &Triangle<V, F>, tiles_x: u32) {
    let t = TILE as i32;
    let (tx0, ty0) = (tri.min[0] / t, tri.min[1] / t);
    let (tx1, ty1) = (tri.max[0] / t, tri.max[1] / t);
    let single = tx0 == tx1 && ty0 == ty1;
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            if !single {
                let x0 = (tx * t).max(tri.min[0]);
                let y0 = (ty * t).max(tri.min[1]);
                let x1 = (tx * t + t - 1).min(tri.max[0]);
                let y1 = (ty * t + t - 1).min(tri.max[1]);
                if classify(tri, x0, y0, x1, y1) == Coverage::Outside {
                    continue;
                }
            }
            bins.push((ty as u32 * tiles_x + tx as u32) as usize, index);
        }
    }
}
