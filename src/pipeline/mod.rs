//! The rasterization pipeline, one stage a module, data flowing one way:
//! [`vertex`] → [`clip`] → [`setup`] → [`bin`] → [`raster`] (with the depth test) into a
//! tiled [`Framebuffer`].
//!
//! [`draw`] runs one draw call: the vertex stage in parallel chunks; the front end (clip,
//! setup, bin) in parallel over contiguous chunks of triangles, each with its own bins; then
//! every tile in parallel, walking the chunks' bins in order. Each tile therefore sees its
//! triangles in submission order whatever the thread count, so pixels are bit-identical
//! for 1, 2 or N threads.

pub mod bin;
pub mod clip;
pub mod framebuffer;
pub mod par;
pub mod raster;
pub mod setup;
pub mod vertex;

pub use framebuffer::{check_size, Framebuffer, MAX_DIMENSION, MAX_PIXELS, TILE};
pub use raster::{Blend, RasterState, TileTarget};
pub use setup::{CullMode, SUBPIXEL_BITS};

use crate::shading::Shader;
use clip::{clip_triangle, outcode, MAX_CLIPPED};
use setup::{setup, Setup, Triangle};
use vertex::ClipVertex;

#[cfg(not(target_arch = "wasm32"))]
pub use std::time::Instant;
/// Wall-clock time source: `performance.now()` on wasm (std's panics there), std elsewhere.
#[cfg(target_arch = "wasm32")]
pub use web_time::Instant;

/// Counters and stage times of one or more draws (times in milliseconds).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct DrawStats {
    /// Triangles submitted.
    pub triangles_in: u64,
    /// Discarded by face culling, by lying outside the view volume, or by zero area.
    pub culled: u64,
    /// Triangles that had to be clipped (near/far plane or guard band).
    pub clipped: u64,
    /// Fragments that passed the depth test when they were rasterized.
    pub fragments_shaded: u64,
    /// Shader invocations: pixels shaded once their tile's depth was resolved (fewer than
    /// `fragments_shaded` where triangles overlap; equal with [`Blend::Add`]).
    pub pixels_shaded: u64,
    /// Vertex stage time.
    pub vertex_ms: f64,
    /// Clip + triangle setup time.
    pub setup_ms: f64,
    /// Binning time.
    pub bin_ms: f64,
    /// Rasterization + shading time.
    pub raster_ms: f64,
}

impl DrawStats {
    /// Adds another draw's counters and times.
    pub fn add(&mut self, o: &DrawStats) {
        self.triangles_in += o.triangles_in;
        self.culled += o.culled;
        self.clipped += o.clipped;
        self.fragments_shaded += o.fragments_shaded;
        self.pixels_shaded += o.pixels_shaded;
        self.vertex_ms += o.vertex_ms;
        self.setup_ms += o.setup_ms;
        self.bin_ms += o.bin_ms;
        self.raster_ms += o.raster_ms;
    }
}

/// One chunk's share of the front end.
struct Chunk<V, F> {
    tris: Vec<Triangle<V, F>>,
    culled: u64,
    clipped: u64,
}

/// Triangles per front-end chunk at most; there are also at least 4 chunks per thread.
const MAX_CHUNK: usize = 16384;

/// Draws indexed triangles with `shader` into `fb`. Triangles with a vertex index at or
/// beyond `vertex_count` count as culled.
pub fn draw<S: Shader>(
    fb: &mut Framebuffer,
    shader: &S,
    vertex_count: usize,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    let mut stats = DrawStats {
        triangles_in: indices.len() as u64,
        ..Default::default()
    };
    if vertex_count == 0 || indices.is_empty() {
        stats.culled = indices.len() as u64;
        return stats;
    }
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    let t0 = Instant::now();
    let verts = vertex::run(shader, vertex_count);
    let t1 = Instant::now();

    let (width, height, tiles_x) = (fb.width(), fb.height(), fb.tiles_x());
    let tiles = (fb.tiles_x() * fb.tiles_y()) as usize;
    let per = indices
        .len()
        .div_ceil(4 * par::threads())
        .clamp(1, MAX_CHUNK);
    let chunks = indices.len().div_ceil(per);
    let front: Vec<Chunk<S::Varyings, S::Face>> = par::map(chunks, |c| {
        let range = c * per..((c + 1) * per).min(indices.len());
        front_end(shader, &verts, &indices[range], width, height, state.cull)
    });
    drop(verts);
    let t2 = Instant::now();
    let bins: Vec<bin::Bins> = par::map(front.len(), |c| {
        let mut b = bin::Bins::new(tiles);
        for (k, tri) in front[c].tris.iter().enumerate() {
            bin::bin(&mut b, k as u32, tri, tiles_x);
        }
        b
    });
    let t3 = Instant::now();
    for ch in &front {
        stats.culled += ch.culled;
        stats.clipped += ch.clipped;
    }

    let tiles_x = fb.tiles_x() as i32;
    let t = TILE as i32;
    let (cleared, clear_color) = (&fb.cleared, fb.clear_color);
    let counts = par::for_each_chunk2_init(
        &mut fb.color,
        &mut fb.depth,
        framebuffer::TILE_PIXELS,
        raster::TileScratch::default,
        |scratch, i, color, depth| {
            if bins.iter().all(|b| b.lists[i].is_empty()) {
                return (0, 0, false);
            }
            if cleared[i] {
                Framebuffer::materialize(color, depth, clear_color);
            }
            let mut target = TileTarget {
                color,
                depth,
                origin: [(i as i32 % tiles_x) * t, (i as i32 / tiles_x) * t],
            };
            let mut kept = 0;
            for (ch, b) in front.iter().zip(&bins) {
                for &k in &b.lists[i] {
                    let tri = &ch.tris[k as usize];
                    kept += raster::rasterize(shader, tri, &mut target, state, scratch);
                }
            }
            let shaded = if state.blend == Blend::Replace {
                raster::resolve(shader, &mut target, scratch)
            } else {
                kept
            };
            (kept, shaded, true)
        },
    );
    for (i, &(kept, shaded, touched)) in counts.iter().enumerate() {
        stats.fragments_shaded += kept;
        stats.pixels_shaded += shaded;
        fb.cleared[i] &= !touched;
    }
    let t4 = Instant::now();
    stats.vertex_ms = ms(t0, t1);
    stats.setup_ms = ms(t1, t2);
    stats.bin_ms = ms(t2, t3);
    stats.raster_ms = ms(t3, t4);
    stats
}

/// Clip and set up one contiguous run of triangles.
fn front_end<S: Shader>(
    shader: &S,
    verts: &[ClipVertex<S::Varyings>],
    indices: &[[u32; 3]],
    width: u32,
    height: u32,
    cull: CullMode,
) -> Chunk<S::Varyings, S::Face> {
    let mut ch = Chunk {
        tris: Vec::with_capacity(indices.len() / 2),
        culled: 0,
        clipped: 0,
    };
    let mut poly = [verts[0]; MAX_CLIPPED];
    for idx in indices {
        let Some(v) = fetch(verts, idx) else {
            ch.culled += 1;
            continue;
        };
        let codes = [outcode(v[0].pos), outcode(v[1].pos), outcode(v[2].pos)];
        if codes[0] & codes[1] & codes[2] != 0 {
            ch.culled += 1;
            continue;
        }
        let any = codes[0] | codes[1] | codes[2];
        if any == 0 {
            let face = || shader.face(*idx);
            let pos = [v[0].pos, v[1].pos, v[2].pos];
            match setup(
                pos,
                [v[0].var, v[1].var, v[2].var],
                face,
                width,
                height,
                cull,
            ) {
                Setup::Ready(tri) => ch.tris.push(tri),
                Setup::Empty | Setup::Culled => ch.culled += 1,
            }
            continue;
        }
        ch.clipped += 1;
        let n = clip_triangle(v, any, &mut poly);
        let before = ch.tris.len();
        if n >= 3 {
            // One per-face evaluation shared by all pieces of the clipped polygon.
            let mut face_value = None;
            // Fan-triangulate the convex polygon; every piece keeps the face's orientation.
            for j in 1..n - 1 {
                let (a, b, c) = (poly[0], poly[j], poly[j + 1]);
                let face = || *face_value.get_or_insert_with(|| shader.face(*idx));
                let s = setup(
                    [a.pos, b.pos, c.pos],
                    [a.var, b.var, c.var],
                    face,
                    width,
                    height,
                    cull,
                );
                if let Setup::Ready(tri) = s {
                    ch.tris.push(tri);
                }
            }
        }
        if ch.tris.len() == before {
            ch.culled += 1;
        }
    }
    ch
}

#[inline]
fn fetch<V: Copy>(verts: &[ClipVertex<V>], idx: &[u32; 3]) -> Option<[ClipVertex<V>; 3]> {
    Some([
        *verts.get(idx[0] as usize)?,
        *verts.get(idx[1] as usize)?,
        *verts.get(idx[2] as usize)?,
    ])
}
