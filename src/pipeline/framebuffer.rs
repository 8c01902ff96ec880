//! Colour and depth storage, kept tile by tile (64×64, as llvmpipe) so each tile's pixels
//! are one contiguous slice that a worker owns while it rasterizes.

use glam::Vec3;

use crate::error::{Error, Result};

/// Tile edge in pixels.
pub const TILE: u32 = 64;
/// Pixels per tile.
pub const TILE_PIXELS: usize = (TILE * TILE) as usize;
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
    /// Colour, tile-major: tile `t` occupies `[t·4096, (t+1)·4096)`, rows of 64 inside.
    pub(crate) color: Vec<Vec3>,
    /// Depth, same layout as `color`.
    pub(crate) depth: Vec<f32>,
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
            color: vec![Vec3::ZERO; n],
            depth: vec![1.0; n],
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

    /// Sets every pixel to `color` and every depth to 1 (the far plane).
    pub fn clear(&mut self, color: Vec3) {
        super::par::for_each_chunk2(&mut self.color, &mut self.depth, TILE_PIXELS, |_, c, d| {
            c.fill(color);
            d.fill(1.0);
        });
    }

    #[inline]
    fn offset(&self, x: u32, y: u32) -> usize {
        let t = (y / TILE) * self.tiles_x + x / TILE;
        t as usize * TILE_PIXELS + ((y % TILE) * TILE + x % TILE) as usize
    }

    /// Colour of pixel (x, y), row 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        self.color[self.offset(x, y)]
    }

    /// Depth of pixel (x, y).
    pub fn depth_at(&self, x: u32, y: u32) -> f32 {
        self.depth[self.offset(x, y)]
    }

    /// Row-major linear colour, `width × height` values.
    pub fn to_rows(&self) -> Vec<Vec3> {
        let mut out = Vec::with_capacity((self.width * self.height) as usize);
        for y in 0..self.height {
            for tx in 0..self.tiles_x {
                let x0 = tx * TILE;
                let n = (self.width - x0).min(TILE) as usize;
                let start = self.offset(x0, y);
                out.extend_from_slice(&self.color[start..start + n]);
            }
        }
        out
    }
}
