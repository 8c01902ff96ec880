//! Colour and depth storage, kept tile by tile (64×64, as llvmpipe) so each tile's pixels
//! are one contiguous slice that a worker owns while it rasterizes. Colour is stored per run
//! of [`LANES`] pixels as three component arrays ([`ColorLanes`], "AoSoA"), the layout the
//! rasterizer's lanes compute, so a run is written with three vector stores and no shuffle.
//!
//! Clearing is deferred ("fast clear", as GPUs and llvmpipe's per-tile clear command do):
//! [`Framebuffer::clear`] only marks every tile. The worker that first rasterizes into a
//! marked tile fills its depth (16 KiB) but not its colour (48 KiB): from then on a per-pixel
//! *written* bit says whether the stored colour is current, and an unwritten pixel reads as
//! the clear colour. Only a draw that reads colour back (additive blending) fills the
//! remaining pixels. Tiles no triangle touches are never written at all.

use glam::Vec3;

use crate::error::{Error, Result};
use crate::shading::{ColorLanes, LANES};

/// Tile edge in pixels.
pub const TILE: u32 = 64;
/// Pixels per tile.
pub const TILE_PIXELS: usize = (TILE * TILE) as usize;
/// Runs of [`LANES`] pixels per tile.
pub const TILE_RUNS: usize = TILE_PIXELS / LANES;
/// Largest width or height accepted.
pub const MAX_DIMENSION: u32 = 16384;
/// Largest pixel count accepted (64 Mpx: 1 GiB of colour + depth at 16 bytes a pixel).
pub const MAX_PIXELS: u64 = 1 << 26;

/// A linear-RGB f32 colour buffer and an f32 depth buffer (clip-space z/w, 0 = near).
#[derive(Clone, Debug)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    tiles_x: u32,
    tiles_y: u32,
    /// Colour, tile-major: tile `t` occupies runs `[t·512, (t+1)·512)`, 8 runs a row;
    /// pixel `i` of a tile is lane `i % 8` of run `i / 8`.
    pub(crate) color: Vec<ColorLanes>,
    /// Depth, tile-major: tile `t` occupies `[t·4096, (t+1)·4096)`, rows of 64 inside.
    pub(crate) depth: Vec<f32>,
    /// What each tile's storage holds.
    pub(crate) tiles: Vec<TileState>,
    /// The colour of cleared tiles.
    pub(crate) clear_color: Vec3,
}

/// How much of a tile's storage is current.
#[derive(Clone, Debug)]
pub(crate) struct TileState {
    /// The tile logically holds the clear colour and depth 1; its storage is stale.
    pub cleared: bool,
    /// Depth is current; colour is current only at the pixels whose bit is set here
    /// (bit `x` of row `y`), the others hold the clear colour. All ones: fully current.
    pub written: [u64; TILE as usize],
}

impl TileState {
    const FULL: [u64; TILE as usize] = [u64::MAX; TILE as usize];
}

/// Checks an image size against the documented limits before anything is allocated.
pub fn check_size(width: u32, height: u32) -> Result<()> {
    let err = |reason: String| {
        Err(Error::InvalidSize {
            width,
            height,
            reason,
        })
    };
    if width == 0 || height == 0 {
        return err("width and height must be at least 1".into());
    }
    if width > MAX_DIMENSION || height > MAX_DIMENSION {
        return err(format!("width and height are limited to {MAX_DIMENSION}"));
    }
    if width as u64 * height as u64 > MAX_PIXELS {
        return err(format!("at most {MAX_PIXELS} pixels"));
    }
    Ok(())
}

impl Framebuffer {
    /// A cleared framebuffer; refuses sizes beyond [`MAX_DIMENSION`] / [`MAX_PIXELS`].
    pub fn new(width: u32, height: u32) -> Result<Self> {
        check_size(width, height)?;
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let n = (tiles_x * tiles_y) as usize * TILE_PIXELS;
        Ok(Framebuffer {
            width,
            height,
            tiles_x,
            tiles_y,
            color: vec![[[0.0; LANES]; 3]; n / LANES],
            depth: vec![1.0; n],
            tiles: vec![
                TileState {
                    cleared: false,
                    written: TileState::FULL,
                };
                (tiles_x * tiles_y) as usize
            ],
            clear_color: Vec3::ZERO,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Tiles across.
    pub fn tiles_x(&self) -> u32 {
        self.tiles_x
    }
    /// Tiles down.
    pub fn tiles_y(&self) -> u32 {
        self.tiles_y
    }

    /// Sets every pixel to `color` and every depth to 1 (the far plane). Constant time per
    /// tile: the pixels are written when a draw first touches the tile.
    pub fn clear(&mut self, color: Vec3) {
        for t in &mut self.tiles {
            t.cleared = true;
        }
        self.clear_color = color;
    }

    /// Makes a tile's storage current before a worker rasterizes into it: depth always,
    /// colour only when `read_color` (the draw reads colour back); otherwise unwritten
    /// pixels keep reading as the clear colour through `state.written`.
    pub(crate) fn prepare_tile(
        state: &mut TileState,
        color: &mut [ColorLanes],
        depth: &mut [f32],
        clear_color: Vec3,
        read_color: bool,
    ) {
        if state.cleared {
            depth.fill(1.0);
            state.cleared = false;
            state.written = [0; TILE as usize];
        }
        if read_color && state.written != TileState::FULL {
            let runs_per_row = TILE as usize / LANES;
            for (row, bits) in color.chunks_exact_mut(runs_per_row).zip(&state.written) {
                for (x, c) in (0..TILE as usize).map(|x| (x, x / LANES)) {
                    if bits >> x & 1 == 0 {
                        set(&mut row[c], x % LANES, clear_color);
                    }
                }
            }
            state.written = TileState::FULL;
        }
    }

    #[inline]
    fn offset(&self, x: u32, y: u32) -> usize {
        let t = (y / TILE) * self.tiles_x + x / TILE;
        t as usize * TILE_PIXELS + ((y % TILE) * TILE + x % TILE) as usize
    }

    /// Whether the colour stored at `offset` is current (else the pixel reads as the clear
    /// colour).
    #[inline]
    fn color_current(&self, offset: usize) -> bool {
        let t = &self.tiles[offset / TILE_PIXELS];
        let p = offset % TILE_PIXELS;
        !t.cleared && t.written[p / TILE as usize] >> (p % TILE as usize) & 1 != 0
    }

    /// Colour of pixel (x, y), row 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        let o = self.offset(x, y);
        if self.color_current(o) {
            get(&self.color[o / LANES], o % LANES)
        } else {
            self.clear_color
        }
    }

    /// Depth of pixel (x, y).
    pub fn depth_at(&self, x: u32, y: u32) -> f32 {
        let o = self.offset(x, y);
        if self.tiles[o / TILE_PIXELS].cleared {
            1.0
        } else {
            self.depth[o]
        }
    }

    /// Calls `f` with each row's pixels, left to right, one tile-wide run at a time (pixels
    /// not written since the clear yield the clear colour).
    fn for_each_row_run(&self, mut f: impl FnMut(&[Vec3])) {
        let cleared_run = [self.clear_color; TILE as usize];
        let mut run = [self.clear_color; TILE as usize];
        for y in 0..self.height {
            for tx in 0..self.tiles_x {
                let x0 = tx * TILE;
                let n = (self.width - x0).min(TILE) as usize;
                let start = self.offset(x0, y);
                let t = &self.tiles[start / TILE_PIXELS];
                let bits = t.written[(y % TILE) as usize];
                if t.cleared || bits == 0 {
                    f(&cleared_run[..n]);
                } else {
                    let stored = &self.color[start / LANES..];
                    for (x, r) in run.iter_mut().enumerate().take(n) {
                        *r = if bits >> x & 1 != 0 {
                            get(&stored[x / LANES], x % LANES)
                        } else {
                            self.clear_color
                        };
                    }
                    f(&run[..n]);
                }
            }
        }
    }

    /// Row-major 8-bit RGB, sRGB-encoded or (with `linear`) the linear values unencoded —
    /// what [`crate::Image::to_rgb8`] gives for [`Framebuffer::to_rows`], without the
    /// intermediate f32 image (12 bytes a pixel).
    pub fn to_rgb8(&self, linear: bool) -> Vec<u8> {
        let encode = |c: f32| {
            if linear {
                crate::output::to_u8(c)
            } else {
                crate::output::linear_to_srgb8(c)
            }
        };
        let mut out = Vec::with_capacity((self.width * self.height * 3) as usize);
        self.for_each_row_run(|run| {
            for p in run {
                out.extend(p.to_array().map(encode));
            }
        });
        out
    }

    /// Row-major linear colour, `width × height` values.
    pub fn to_rows(&self) -> Vec<Vec3> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        self.for_each_row_run(|run| out.extend_from_slice(run));
        out
    }
}

/// Pixel `lane` of a run.
#[inline]
pub(crate) fn get(run: &ColorLanes, lane: usize) -> Vec3 {
    Vec3::new(run[0][lane], run[1][lane], run[2][lane])
}

/// Sets pixel `lane` of a run.
#[inline]
pub(crate) fn set(run: &mut ColorLanes, lane: usize, c: Vec3) {
    [run[0][lane], run[1][lane], run[2][lane]] = c.to_array();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deferred_clear_reads_back_as_cleared() {
        let mut fb = Framebuffer::new(70, 3).unwrap();
        let c = Vec3::new(0.25, 0.5, 1.0);
        set(&mut fb.color[0], 5, Vec3::ONE); // stale storage must not show through
        fb.depth[5] = 0.5;
        fb.clear(c);
        assert_eq!(fb.pixel(5, 0), c);
        assert_eq!(fb.depth_at(5, 0), 1.0);
        assert!(fb.to_rows().iter().all(|&p| p == c));
        // A tile a draw touched: depth filled, colour current only where written.
        let (color, depth) = (&mut fb.color[..TILE_RUNS], &mut fb.depth[..TILE_PIXELS]);
        Framebuffer::prepare_tile(&mut fb.tiles[0], color, depth, c, false);
        assert_eq!(fb.depth_at(5, 0), 1.0);
        assert_eq!(fb.pixel(5, 0), c, "stale colour of an unwritten pixel");
        set(&mut fb.color[0], 1, Vec3::X);
        fb.tiles[0].written[0] |= 1 << 1;
        assert_eq!(fb.pixel(1, 0), Vec3::X);
        assert_eq!(fb.pixel(0, 0), c);
        assert_eq!(fb.pixel(69, 2), c);
        let rows = fb.to_rows();
        assert_eq!(rows.len(), 210);
        assert_eq!(rows[1], Vec3::X);
        assert_eq!(rows.iter().filter(|&&p| p == c).count(), 209);
        let img = crate::Image {
            width: 70,
            height: 3,
            pixels: rows,
        };
        assert_eq!(fb.to_rgb8(false), img.to_rgb8(false));
        assert_eq!(fb.to_rgb8(true), img.to_rgb8(true));
        // A draw that reads colour back gets the clear colour stored in unwritten pixels.
        let (color, depth) = (&mut fb.color[..TILE_RUNS], &mut fb.depth[..TILE_PIXELS]);
        Framebuffer::prepare_tile(&mut fb.tiles[0], color, depth, c, true);
        assert_eq!((get(&fb.color[0], 1), get(&fb.color[0], 5)), (Vec3::X, c));
        assert_eq!(fb.to_rows(), img.pixels);
    }
}
