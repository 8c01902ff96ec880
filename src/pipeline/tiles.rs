//! The tile stage of a segment: every tile its triangles touch, in parallel, rasterized from
//! its bins in submission order (with the depth test) and then shaded (deferred resolve).

use super::framebuffer::{self, Framebuffer, LocalTile, TILE};
use super::front::{Chunk, POINT};
use super::raster::{self, Blend, RasterState, TileTarget};
use super::shader::Shader;
use super::stats::DrawStats;
use crate::{par, simd};

/// How many bin entries ahead the tile raster prefetches set-up triangles.
const PREFETCH: usize = 4;

/// Every tile in parallel: rasterize its binned triangles in submission order, then shade
/// the fragments it kept (deferred, [`raster::resolve`]). [`TileMode::Streamed`] (a draw of
/// one segment, so each tile's only pass): in a worker's cached copy of the tile, streamed
/// out at the end ([`framebuffer`]'s note); [`TileMode::LocalDepth`]: colour in place, depth
/// in the copy, dropped; otherwise in place, as the tile's next segment will likely find it
/// still in this core's cache.
pub(super) fn raster_pass<S: Shader>(
    shader: &S,
    front: &[Chunk<S::Varyings, S::Face>],
    fb: &mut Framebuffer,
    state: &RasterState,
    mode: TileMode,
    stats: &mut DrawStats,
) {
    let tiles_x = fb.tiles_x() as i32;
    let t = TILE as i32;
    let clear_color = fb.clear_color;
    let read_color = state.blend == Blend::Add;
    let (counts, time) = par::for_each_active_chunk(
        &mut fb.color,
        &mut fb.depth,
        &mut fb.tiles,
        [framebuffer::TILE_COLOR_LINES, framebuffer::TILE_DEPTH_LINES],
        // Tiles with triangles binned; their home workers in diagonal stripes (a checkerboard
        // on 2 threads), so the tiles one segment touches, a band of the image, fall to every
        // worker about equally.
        |i| {
            let used = front.iter().any(|ch| !ch.bins.lists[i].is_empty());
            used.then_some(i % tiles_x as usize + i / tiles_x as usize)
        },
        // The cached tile copy is made only by a worker that streams or keeps its depth
        // locally (64 KiB, zeroed).
        <(raster::TileScratch<_, _>, Option<LocalTile>)>::default,
        |(scratch, local), i, color_lines, depth_lines, tile| {
            let origin = [(i as i32 % tiles_x) * t, (i as i32 / tiles_x) * t];
            let target = match mode {
                TileMode::LocalDepth => {
                    let color = bytemuck::cast_slice_mut(color_lines);
                    let local = local.get_or_insert_with(LocalTile::default);
                    let depth = bytemuck::cast_slice(depth_lines);
                    Framebuffer::prepare_tile_local_depth(
                        tile,
                        color,
                        depth,
                        &mut local.depth,
                        clear_color,
                        read_color,
                    );
                    TileTarget {
                        color: color.try_into().expect("a tile's pixels"),
                        depth: &mut local.depth,
                        written: &mut tile.written,
                        origin,
                    }
                }
                TileMode::Streamed => {
                    let (color, depth) = (
                        bytemuck::cast_slice(color_lines),
                        bytemuck::cast_slice(depth_lines),
                    );
                    let local = local.get_or_insert_with(LocalTile::default);
                    Framebuffer::load_tile(tile, color, depth, local, clear_color, read_color);
                    TileTarget {
                        color: &mut local.color,
                        depth: &mut local.depth,
                        written: &mut tile.written,
                        origin,
                    }
                }
                TileMode::InPlace => {
                    let color = bytemuck::cast_slice_mut(color_lines);
                    let depth = bytemuck::cast_slice_mut(depth_lines);
                    Framebuffer::prepare_tile(tile, color, depth, clear_color, read_color);
                    TileTarget {
                        color: color.try_into().expect("a tile's pixels"),
                        depth: depth.try_into().expect("a tile's pixels"),
                        written: &mut tile.written,
                        origin,
                    }
                }
            };
            let counts = simd::dispatch(TileKernel {
                shader,
                front,
                tile: i,
                target,
                state,
                scratch,
            });
            if mode == TileMode::Streamed {
                let local = local.as_ref().expect("made above when streaming");
                Framebuffer::store_tile(tile, local, color_lines, depth_lines, state.keep_depth);
            }
            counts
        },
    );
    stats.add_phase(time);
    for &(_, (kept, shaded)) in &counts {
        stats.fragments_shaded += kept;
        stats.pixels_shaded += shaded;
    }
}

/// Where [`raster_pass`] rasterizes a tile.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum TileMode {
    /// In the framebuffer's storage.
    InPlace,
    /// In a worker's cached copy, streamed out after.
    Streamed,
    /// Colour in place, depth in a worker's cached copy that is dropped after.
    LocalDepth,
}

/// One tile's raster and resolve, compiled per instruction set ([`simd::dispatch`]).
struct TileKernel<'a, 'b, S: Shader> {
    shader: &'a S,
    front: &'a [Chunk<S::Varyings, S::Face>],
    tile: usize,
    target: TileTarget<'b>,
    state: &'a RasterState,
    scratch: &'a mut raster::TileScratch<S::Varyings, S::Face>,
}

impl<S: Shader> simd::Kernel for TileKernel<'_, '_, S> {
    /// Fragments kept, pixels shaded.
    type Output = (u64, u64);

    #[inline(always)]
    fn run<A: simd::Isa>(self, isa: A) -> (u64, u64) {
        let TileKernel {
            shader,
            front,
            tile,
            mut target,
            state,
            scratch,
        } = self;
        let mut kept = 0;
        // The set-up triangles were written long before (a segment's outgrow the cache) and
        // a tile reads a sparse subset: fetch a few ahead. With more than one thread, also
        // the points and the first few, and non-temporally: each is read once a tile, and
        // the next segment's front end rewrites the lines, perhaps on the other core, which
        // would first have to take back lines kept in this core's caches. On one thread the
        // lines are rewritten where they are, so they are kept, and the points are left to
        // the hardware prefetcher.
        let once = par::threads() > 1;
        let fetch = |ch: &Chunk<S::Varyings, S::Face>, k: u32| {
            if k & POINT == 0 {
                simd::prefetch(&ch.tris[k as usize], once);
            } else if once {
                simd::prefetch(&ch.points[(k & !POINT) as usize], true);
            }
        };
        for ch in front {
            let list = &ch.bins.lists[tile];
            if once {
                for &k in list.iter().take(PREFETCH) {
                    fetch(ch, k);
                }
            }
            for (j, &k) in list.iter().enumerate() {
                if let Some(&ahead) = list.get(j + PREFETCH) {
                    fetch(ch, ahead);
                }
                kept += if k & POINT != 0 {
                    let p = &ch.points[(k & !POINT) as usize];
                    raster::point(isa, shader, p, &mut target, state, scratch)
                } else {
                    let tri = &ch.tris[k as usize];
                    raster::rasterize(isa, shader, tri, &mut target, state, scratch)
                };
            }
        }
        let shaded = if state.defers::<S>() {
            raster::resolve(isa, shader, &mut target, scratch)
        } else {
            kept
        };
        (kept, shaded)
    }
}
