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
//!
//! A draw of one segment (the pipeline's `SEGMENT` triangles) rasterizes each tile once: it
//! works in a per-worker copy of the tile kept in cache (`LocalTile`) and then streams the
//! rows that hold a written pixel out with non-temporal stores ([`crate::simd::Streamer`]), so
//! the frame's colour and depth lines are written to memory without first being read from it
//! (a frame's 16 bytes a pixel outgrow the cache). Rows without a written pixel are then not
//! stored at all: a row's stored colour and depth are current only when one of its pixels is
//! written, and its depth then holds 1 at the unwritten pixels.
//!
//! A draw whose depth nothing reads afterwards ([`RasterState::keep_depth`] off, the last draw
//! of a frame that is only looked at) streams colour only, a quarter fewer bytes — as a tiler
//! GPU discards its depth at the end of a render pass; one of one segment that colours in place
//! (per-fragment) keeps its depth in the worker's copy only. Its tiles are then marked
//! `depth_lost`: their depth reads as NaN, and a draw into one before the next clear sees the
//! far plane there.
//!
//! [`RasterState::keep_depth`]: super::RasterState::keep_depth

use glam::Vec3;

use super::shader::{ColorLanes, LANES};
use crate::error::{Error, Result};
use crate::simd;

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
/// Cache lines of colour in a tile.
pub(crate) const TILE_COLOR_LINES: usize = TILE_RUNS * std::mem::size_of::<ColorLanes>() / 64;
/// Cache lines of depth in a tile.
pub(crate) const TILE_DEPTH_LINES: usize = TILE_PIXELS * 4 / 64;

/// One cache line of storage, aligned to one, the unit colour and depth are allocated in: a
/// tile's rows (768 bytes of colour, 256 of depth) then start and end on line boundaries, so
/// streaming them out writes whole lines.
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C, align(64))]
pub(crate) struct Line([f32; 16]);

/// A linear-RGB f32 colour buffer and an f32 depth buffer (clip-space z/w, 0 = near).
#[derive(Clone, Debug)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    tiles_x: u32,
    tiles_y: u32,
    /// Colour, tile-major: tile `t` occupies runs `[t·512, (t+1)·512)`, 8 runs a row;
    /// pixel `i` of a tile is lane `i % 8` of run `i / 8` ([`Framebuffer::color_runs`]).
    pub(crate) color: Vec<Line>,
    /// Depth, tile-major: tile `t` occupies `[t·4096, (t+1)·4096)`, rows of 64 inside
    /// ([`Framebuffer::depths`]).
    pub(crate) depth: Vec<Line>,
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
    /// Colour is current only at the pixels whose bit is set here (bit `x` of row `y`), the
    /// others hold the clear colour; depth is current in the rows with a bit set, the others
    /// hold 1 (see the module's note on streamed tiles). All ones: fully current.
    pub written: [u64; TILE as usize],
    /// A one-segment draw left depth out of the tile's storage (`keep_depth` off): the
    /// written rows' depth is unknown until the next clear.
    pub depth_lost: bool,
}

impl TileState {
    const FULL: [u64; TILE as usize] = [u64::MAX; TILE as usize];
}

/// A worker's copy of one tile, which stays in its cache while it rasterizes the tile (see
/// the module's note on streamed tiles). Allocated once per worker, reused for every tile.
pub(crate) struct LocalTile {
    pub color: Box<[ColorLanes; TILE_RUNS]>,
    pub depth: Box<[f32; TILE_PIXELS]>,
}

impl Default for LocalTile {
    fn default() -> Self {
        let color = vec![[[0.0; LANES]; 3]; TILE_RUNS].into_boxed_slice();
        let depth = vec![1.0; TILE_PIXELS].into_boxed_slice();
        LocalTile {
            color: color.try_into().expect("a tile's runs"),
            depth: depth.try_into().expect("a tile's pixels"),
        }
    }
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
        let tile_count = (tiles_x * tiles_y) as usize;
        Ok(Framebuffer {
            width,
            height,
            tiles_x,
            tiles_y,
            color: vec![Line([0.0; 16]); tile_count * TILE_COLOR_LINES],
            depth: vec![Line([1.0; 16]); tile_count * TILE_DEPTH_LINES],
            tiles: vec![
                TileState {
                    cleared: false,
                    written: TileState::FULL,
                    depth_lost: false,
                };
                tile_count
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
            t.depth_lost = false;
        }
        self.clear_color = color;
    }

    /// The colour runs, tile-major (see [`Framebuffer`]'s `color`).
    pub(crate) fn color_runs(&self) -> &[ColorLanes] {
        bytemuck::cast_slice(&self.color)
    }

    /// The depths, tile-major (see [`Framebuffer`]'s `depth`).
    pub(crate) fn depths(&self) -> &[f32] {
        bytemuck::cast_slice(&self.depth)
    }

    /// Tile `t`'s state, colour runs and depths.
    #[cfg(test)]
    fn tile_mut(&mut self, t: usize) -> (&mut TileState, &mut [ColorLanes], &mut [f32]) {
        let color: &mut [ColorLanes] = bytemuck::cast_slice_mut(&mut self.color);
        let depth: &mut [f32] = bytemuck::cast_slice_mut(&mut self.depth);
        (
            &mut self.tiles[t],
            &mut color[t * TILE_RUNS..][..TILE_RUNS],
            &mut depth[t * TILE_PIXELS..][..TILE_PIXELS],
        )
    }

    /// Makes a tile's storage current before a worker rasterizes into it in place: depth
    /// always, colour only when `read_color` (the draw reads colour back); otherwise
    /// unwritten pixels keep reading as the clear colour through `state.written`.
    pub(crate) fn prepare_tile(
        state: &mut TileState,
        color: &mut [ColorLanes],
        depth: &mut [f32],
        clear_color: Vec3,
        read_color: bool,
    ) {
        if state.cleared || state.depth_lost {
            depth.fill(1.0);
            if std::mem::take(&mut state.cleared) {
                state.written = [0; TILE as usize];
            }
            state.depth_lost = false;
        } else {
            // Rows a streamed store left out.
            for (row, &bits) in depth.chunks_exact_mut(TILE as usize).zip(&state.written) {
                if bits == 0 {
                    row.fill(1.0);
                }
            }
        }
        Self::fill_unwritten(state, color, clear_color, read_color);
    }

    /// [`Framebuffer::prepare_tile`] with the depth in a worker's copy (`local`, from the
    /// rows of `depth` that hold a written pixel, 1 elsewhere) that is never stored: the
    /// tile's depth is then lost (`depth_lost`), its colour is rasterized in place.
    pub(crate) fn prepare_tile_local_depth(
        state: &mut TileState,
        color: &mut [ColorLanes],
        depth: &[f32],
        local: &mut [f32; TILE_PIXELS],
        clear_color: Vec3,
        read_color: bool,
    ) {
        Self::load_depth(state, depth, local);
        state.depth_lost = true;
        Self::fill_unwritten(state, color, clear_color, read_color);
    }

    /// Starts a cleared tile's written bits afresh and copies the depth of the rows with a
    /// written pixel into a worker's copy (1 in the others, and everywhere if it was lost).
    fn load_depth(state: &mut TileState, depth: &[f32], local: &mut [f32; TILE_PIXELS]) {
        if std::mem::take(&mut state.cleared) {
            state.written = [0; TILE as usize];
        }
        let lost = std::mem::take(&mut state.depth_lost);
        let rows = local
            .chunks_exact_mut(TILE as usize)
            .zip(depth.chunks_exact(TILE as usize));
        for ((ld, d), &bits) in rows.zip(&state.written) {
            if bits == 0 || lost {
                ld.fill(1.0);
            } else {
                ld.copy_from_slice(d);
            }
        }
    }

    /// [`Framebuffer::prepare_tile`] into a worker's copy of the tile: the rows with a
    /// written pixel are read from `color` and `depth` (depth only if it was kept), the
    /// others start at depth 1.
    pub(crate) fn load_tile(
        state: &mut TileState,
        color: &[ColorLanes],
        depth: &[f32],
        local: &mut LocalTile,
        clear_color: Vec3,
        read_color: bool,
    ) {
        Self::load_depth(state, depth, &mut local.depth);
        let runs_per_row = TILE as usize / LANES;
        let rows = local.color.chunks_exact_mut(runs_per_row);
        for ((lc, c), &bits) in rows
            .zip(color.chunks_exact(runs_per_row))
            .zip(&state.written)
        {
            if bits != 0 {
                lc.copy_from_slice(c);
            }
        }
        Self::fill_unwritten(state, &mut local.color[..], clear_color, read_color);
    }

    /// Streams the rows of a worker's copy of the tile that hold a written pixel out to
    /// `color` and `depth` (the tile's storage, line-aligned), past the caches; depth only
    /// with `keep_depth` (else the tile is marked `depth_lost`).
    pub(crate) fn store_tile(
        state: &mut TileState,
        local: &LocalTile,
        color: &mut [Line],
        depth: &mut [Line],
        keep_depth: bool,
    ) {
        state.depth_lost = !keep_depth;
        let row_lines = [TILE_COLOR_LINES, TILE_DEPTH_LINES].map(|n| n / TILE as usize);
        let rows = (local.color.chunks_exact(TILE as usize / LANES))
            .zip(local.depth.chunks_exact(TILE as usize))
            .zip(color.chunks_exact_mut(row_lines[0]))
            .zip(depth.chunks_exact_mut(row_lines[1]));
        simd::streaming(|s| {
            for ((((lc, ld), c), d), &bits) in rows.zip(&state.written) {
                if bits != 0 {
                    s.copy(
                        lc.as_flattened().as_flattened(),
                        bytemuck::cast_slice_mut(c),
                    );
                    if keep_depth {
                        s.copy(ld, bytemuck::cast_slice_mut(d));
                    }
                }
            }
        });
    }

    /// With `read_color`, stores the clear colour in the tile's unwritten pixels, which then
    /// all count as written.
    fn fill_unwritten(
        state: &mut TileState,
        color: &mut [ColorLanes],
        clear_color: Vec3,
        read_color: bool,
    ) {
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

    /// Whether pixel (x, y)'s colour was stored since the last clear: by a fragment, or (in a
    /// tile a blending draw touched) as the clear colour. Under `Blend::Replace`, whether a
    /// fragment was written there.
    pub(crate) fn written(&self, x: u32, y: u32) -> bool {
        self.color_current(self.offset(x, y))
    }

    /// Colour of pixel (x, y), row 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        let o = self.offset(x, y);
        if self.color_current(o) {
            get(&self.color_runs()[o / LANES], o % LANES)
        } else {
            self.clear_color
        }
    }

    /// Depth of pixel (x, y): NaN where a draw that did not keep its depth
    /// ([`RasterState::keep_depth`](super::RasterState::keep_depth)) wrote the row.
    pub fn depth_at(&self, x: u32, y: u32) -> f32 {
        let o = self.offset(x, y);
        let t = &self.tiles[o / TILE_PIXELS];
        if t.cleared || t.written[y as usize % TILE as usize] == 0 {
            1.0
        } else if t.depth_lost {
            f32::NAN
        } else {
            self.depths()[o]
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
                    let stored = &self.color_runs()[start / LANES..];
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
        let (_, color, depth) = fb.tile_mut(0);
        set(&mut color[0], 5, Vec3::ONE); // stale storage must not show through
        depth[5] = 0.5;
        fb.clear(c);
        assert_eq!(fb.pixel(5, 0), c);
        assert_eq!(fb.depth_at(5, 0), 1.0);
        assert!(fb.to_rows().iter().all(|&p| p == c));
        // A tile a draw touched: depth filled, colour current only where written.
        let (tile, color, depth) = fb.tile_mut(0);
        Framebuffer::prepare_tile(tile, color, depth, c, false);
        assert_eq!(fb.depth_at(5, 0), 1.0);
        assert_eq!(fb.pixel(5, 0), c, "stale colour of an unwritten pixel");
        set(&mut fb.tile_mut(0).1[0], 1, Vec3::X);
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
        let (tile, color, depth) = fb.tile_mut(0);
        Framebuffer::prepare_tile(tile, color, depth, c, true);
        let run = fb.color_runs()[0];
        assert_eq!((get(&run, 1), get(&run, 5)), (Vec3::X, c));
        assert_eq!(fb.to_rows(), img.pixels);
    }

    #[test]
    fn streamed_tiles_keep_written_rows_and_read_unwritten_ones_as_cleared() {
        let mut fb = Framebuffer::new(128, 64).unwrap();
        let (c, red, green) = (Vec3::splat(0.5), Vec3::X, Vec3::Y);
        for t in 0..2 {
            let (_, color, depth) = fb.tile_mut(t);
            color.fill([[7.0; LANES]; 3]); // stale storage everywhere
            depth.fill(0.25);
        }
        fb.clear(c);
        // A first draw into tile 1 through a worker's copy: pixel (3, 2) and row 9.
        let mut local = LocalTile::default();
        let (tc, td) = (TILE_COLOR_LINES, TILE_DEPTH_LINES);
        let (color, depth) = (fb.color_runs(), fb.depths());
        let (color, depth) = (
            &color[TILE_RUNS..][..TILE_RUNS],
            &depth[TILE_PIXELS..][..TILE_PIXELS],
        );
        let mut tile = fb.tiles[1].clone();
        Framebuffer::load_tile(&mut tile, color, depth, &mut local, c, false);
        assert!(
            local.depth.iter().all(|&d| d == 1.0),
            "a cleared tile starts at depth 1"
        );
        set(&mut local.color[2 * 8], 3, red);
        local.depth[2 * 64 + 3] = 0.5;
        tile.written[2] |= 1 << 3;
        for x in 0..64 {
            set(&mut local.color[9 * 8 + x / LANES], x % LANES, green);
            local.depth[9 * 64 + x] = 0.75;
        }
        tile.written[9] = u64::MAX;
        let (color, depth) = (&mut fb.color[tc..2 * tc], &mut fb.depth[td..2 * td]);
        Framebuffer::store_tile(&mut tile, &local, color, depth, true);
        fb.tiles[1] = tile;
        // Written pixels read back; the rest of a written row holds depth 1; rows without a
        // written pixel were not stored (their storage still holds 0.25) and read as cleared.
        assert_eq!((fb.pixel(64 + 3, 2), fb.depth_at(64 + 3, 2)), (red, 0.5));
        assert_eq!((fb.pixel(64 + 4, 2), fb.depth_at(64 + 4, 2)), (c, 1.0));
        assert_eq!(fb.depths()[TILE_PIXELS + 2 * 64 + 4], 1.0);
        assert_eq!(
            (fb.pixel(64 + 63, 9), fb.depth_at(64 + 63, 9)),
            (green, 0.75)
        );
        assert_eq!(fb.depths()[TILE_PIXELS + 3 * 64], 0.25);
        assert_eq!((fb.pixel(64, 3), fb.depth_at(64, 3)), (c, 1.0));
        assert_eq!(
            (fb.pixel(0, 0), fb.depth_at(0, 0)),
            (c, 1.0),
            "untouched tile"
        );
        // A second draw, through a copy: the written rows come back, the others at depth 1.
        let mut again = LocalTile::default();
        again.depth.fill(0.0);
        let mut tile = fb.tiles[1].clone();
        let (color, depth) = (fb.color_runs(), fb.depths());
        let (color, depth) = (
            &color[TILE_RUNS..][..TILE_RUNS],
            &depth[TILE_PIXELS..][..TILE_PIXELS],
        );
        Framebuffer::load_tile(&mut tile, color, depth, &mut again, c, false);
        assert_eq!(&again.depth[..], &local.depth[..]);
        assert_eq!(get(&again.color[2 * 8], 3), red);
        // ...or in place: the rows left out are filled with depth 1 first.
        let (tile, color, depth) = fb.tile_mut(1);
        Framebuffer::prepare_tile(tile, color, depth, c, false);
        assert_eq!(&fb.depths()[TILE_PIXELS..][..TILE_PIXELS], &local.depth[..]);
        assert_eq!(fb.pixel(64 + 3, 2), red);
    }

    #[test]
    fn a_streamed_tile_without_its_depth_reads_nan_there_and_far_to_the_next_draw() {
        let mut fb = Framebuffer::new(64, 64).unwrap();
        let (c, red) = (Vec3::splat(0.5), Vec3::X);
        fb.depth.fill(Line([0.25; 16])); // stale storage
        fb.clear(c);
        let mut local = LocalTile::default();
        let mut tile = fb.tiles[0].clone();
        Framebuffer::load_tile(
            &mut tile,
            fb.color_runs(),
            fb.depths(),
            &mut local,
            c,
            false,
        );
        set(&mut local.color[2 * 8], 3, red);
        local.depth[2 * 64 + 3] = 0.5;
        tile.written[2] |= 1 << 3;
        Framebuffer::store_tile(&mut tile, &local, &mut fb.color, &mut fb.depth, false);
        fb.tiles[0] = tile;
        // Colour as with depth kept; depth storage untouched, read as NaN in the written row
        // and as 1 in the others.
        assert_eq!((fb.pixel(3, 2), fb.pixel(4, 2)), (red, c));
        assert!(fb.depths().iter().all(|&d| d == 0.25));
        assert!(fb.depth_at(3, 2).is_nan() && fb.depth_at(4, 2).is_nan());
        assert_eq!(fb.depth_at(3, 3), 1.0);
        assert!(fb.written(3, 2) && !fb.written(4, 2));
        // A draw before the next clear, through a copy: the colour comes back, depth is far.
        let mut again = LocalTile::default();
        again.depth.fill(0.0);
        let mut tile = fb.tiles[0].clone();
        Framebuffer::load_tile(
            &mut tile,
            fb.color_runs(),
            fb.depths(),
            &mut again,
            c,
            false,
        );
        assert!(!tile.depth_lost);
        assert!(again.depth.iter().all(|&d| d == 1.0));
        assert_eq!(get(&again.color[2 * 8], 3), red);
        // ...or in place: depth filled with 1, written pixels kept.
        let (tile, color, depth) = fb.tile_mut(0);
        tile.depth_lost = true;
        Framebuffer::prepare_tile(tile, color, depth, c, false);
        assert!(fb.depths().iter().all(|&d| d == 1.0));
        assert_eq!(fb.pixel(3, 2), red);
        assert_eq!(fb.depth_at(3, 2), 1.0);
        // A clear ends it.
        fb.tiles[0].depth_lost = true;
        fb.clear(c);
        assert!(!fb.tiles[0].depth_lost);
        assert_eq!(fb.depth_at(3, 2), 1.0);
    }
}
