//! The rasterization pipeline, one stage a module, data flowing one way:
//! [`vertex`] → [`clip`] → [`setup`](mod@setup) → [`bin`] → [`raster`] (with the depth test) into a
//! tiled [`Framebuffer`].
//!
//! [`draw`] runs one draw call, a segment of 2¹⁶ triangles at a time (bounded memory): the
//! vertex stage for the segment's vertex range, 8 vertices per shader call, in parallel; the
//! front end (clip, setup, bin) in parallel over contiguous chunks of the segment, each with its
//! own bins; then every tile the segment touches in parallel, walking the chunks' bins in order
//! and shading the pixels it kept afterwards (deferred, [`raster::resolve`]). Each tile
//! therefore sees its triangles in submission order whatever the thread count, so pixels are
//! bit-identical for 1, 2 or N threads.

pub mod bin;
pub mod clip;
pub mod cluster;
pub mod framebuffer;
pub mod par;
pub mod raster;
pub mod setup;
pub mod vertex;

pub use cluster::{ClusterCones, Viewer};
pub use framebuffer::{check_size, Framebuffer, MAX_DIMENSION, MAX_PIXELS, TILE};
pub use raster::{Blend, RasterState, TileTarget};
pub use setup::{CullMode, SUBPIXEL_BITS};

use std::any::Any;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::shading::{Shader, Varyings};
use crate::simd;
use clip::{clip_triangle, MAX_CLIPPED};
use framebuffer::LocalTile;
use setup::{setup, Point, Setup, Shape, Triangle};
use vertex::{ClipVertex, NO_SCREEN};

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
    /// Of `culled`, the triangles skipped whole by cluster culling ([`draw_culled`]).
    pub cluster_culled: u64,
    /// Triangles that had to be clipped (near/far plane or guard band).
    pub clipped: u64,
    /// Fragments that passed the depth test when they were rasterized.
    pub fragments_shaded: u64,
    /// Shader invocations: pixels shaded once their tile's depth was resolved (fewer than
    /// `fragments_shaded` where triangles overlap; equal with [`Blend::Add`]).
    pub pixels_shaded: u64,
    /// Vertex stage time.
    pub vertex_ms: f64,
    /// Clip + triangle setup + binning time (each triangle is binned as it is set up).
    pub setup_ms: f64,
    /// Binning time on its own: 0, binning is part of `setup_ms` (kept for the stats format).
    pub bin_ms: f64,
    /// Rasterization + shading time.
    pub raster_ms: f64,
    /// Wall time of the parallel phases of the vertex, set-up and raster stages (most of
    /// their time; not the serial steps between them).
    pub phase_ms: f64,
    /// Time the workers spent in those phases, summed over the workers ([`par::PhaseTime`]):
    /// with `t` threads, `1 − busy_ms / (t · phase_ms)` is the share of the threads' time
    /// lost waiting in a phase, and `busy_ms` against one thread's is how much slower the
    /// same work ran on each of `t` threads.
    pub busy_ms: f64,
}

impl DrawStats {
    /// Adds another draw's counters and times.
    pub fn add(&mut self, o: &DrawStats) {
        self.triangles_in += o.triangles_in;
        self.culled += o.culled;
        self.cluster_culled += o.cluster_culled;
        self.clipped += o.clipped;
        self.fragments_shaded += o.fragments_shaded;
        self.pixels_shaded += o.pixels_shaded;
        self.vertex_ms += o.vertex_ms;
        self.setup_ms += o.setup_ms;
        self.bin_ms += o.bin_ms;
        self.raster_ms += o.raster_ms;
        self.phase_ms += o.phase_ms;
        self.busy_ms += o.busy_ms;
    }

    /// Adds a parallel phase's time.
    fn add_phase(&mut self, t: par::PhaseTime) {
        self.phase_ms += t.wall_ms;
        self.busy_ms += t.busy_ms;
    }
}

/// One chunk's share of the front end.
struct Chunk<V, F> {
    tris: Vec<Triangle<V, F>>,
    /// One-sample triangles, reduced to their fragment; listed in the bins as
    /// `POINT | index`.
    points: Vec<Point<V, F>>,
    /// Per-tile lists of indices into `tris`, filled as each triangle is set up (while it is
    /// still in cache).
    bins: bin::Bins,
    culled: u64,
    cluster_culled: u64,
    clipped: u64,
}

impl<V, F> Default for Chunk<V, F> {
    fn default() -> Self {
        Chunk {
            tris: Vec::new(),
            points: Vec::new(),
            bins: bin::Bins::new(0),
            culled: 0,
            cluster_culled: 0,
            clipped: 0,
        }
    }
}

/// How many bin entries ahead the tile raster prefetches set-up triangles.
const PREFETCH: usize = 4;

/// How many set-up triangles or points ahead of its stores the front end hints lines for
/// writing when [`bin::Bins::ahead`] is set (~2.7 KB ahead for per-fragment Phong's triangles).
const AHEAD: usize = 16;

/// Bin-list tag of an index into [`Chunk::points`].
const POINT: u32 = 1 << 31;

impl<V: Varyings, F: Copy> Chunk<V, F> {
    /// Bins a set-up triangle — as its one fragment when it covers a single sample of a small
    /// box ([`Point::of`]); false when it turns out to cover nothing.
    #[inline]
    fn push(&mut self, tri: Triangle<V, F>, tiles_x: u32) -> bool {
        match Point::of(&tri) {
            None => self.push_triangle(tri, tiles_x),
            Some(Ok(p)) => self.push_point(p, tiles_x),
            Some(Err(())) => false,
        }
    }

    /// [`Chunk::push`] for the triangle of `shape` on the shared vertices `idx`, whose
    /// varyings (in `order`, see [`setup::shape`]) and face value are fetched only now, for
    /// what is kept, straight into the triangle or point (not through a set-up copy).
    #[inline(always)]
    fn push_shape<S: Shader<Varyings = V, Face = F>>(
        &mut self,
        (shape, order): (Shape, [usize; 3]),
        idx: &[u32; 3],
        verts: &vertex::Vertices<V>,
        shader: &S,
        tiles_x: u32,
    ) -> bool {
        let at = order.map(|k| idx[k]);
        match shape.sample() {
            None => {
                let tri = Triangle {
                    shape,
                    var: at.map(|i| verts.var(i, shader)),
                    face: shader.face(*idx),
                };
                self.push_triangle(tri, tiles_x)
            }
            Some(Ok(s)) => {
                let var = at.map(|i| verts.var(i, shader));
                self.push_point(s.point(var.each_ref(), shader.face(*idx)), tiles_x)
            }
            Some(Err(())) => false,
        }
    }

    #[inline(always)]
    fn push_triangle(&mut self, tri: Triangle<V, F>, tiles_x: u32) -> bool {
        bin::bin(&mut self.bins, self.tris.len() as u32, &tri, tiles_x);
        simd::WriteAhead::past_end(self.bins.ahead, &self.tris, AHEAD);
        self.tris.push(tri);
        true
    }

    #[inline(always)]
    fn push_point(&mut self, p: Point<V, F>, tiles_x: u32) -> bool {
        let [x, y] = p.xy.map(|c| c as u32 / framebuffer::TILE);
        self.bins
            .push((y * tiles_x + x) as usize, POINT | self.points.len() as u32);
        simd::WriteAhead::past_end(self.bins.ahead, &self.points, AHEAD);
        self.points.push(p);
        true
    }
}

/// Where the front end's chunks start within each worker's share of a segment, in
/// sixteenths of the share, on one thread: four equal chunks.
const PIECES_ONE: &[usize] = &[0, 4, 8, 12];
/// The same on more threads: decreasing sizes, so that the chunks still waiting when a
/// worker has run out of its own (it then takes the others' next ones) are small and the
/// pass ends with every worker busy. With four equal chunks a worker, the 2-thread front
/// end of the 256×512 sphere (1080p, per-fragment) waited ~60 µs a segment, ~0.25 ms a
/// frame, for the last chunk; with these, set-up medians of alternated runs went 1.570 →
/// 1.536 ms (eight pairs), 4.19 M sphere 19.28 → 18.91 (twelve), bunny 1.063 → 0.804 (six).
const PIECES_MANY: &[usize] = &[0, 6, 10, 12, 14, 15];
/// Triangles per segment: the unit the pipeline streams a draw in (working memory about
/// 64 Ki × the set-up triangle size, e.g. ~14 MB for per-fragment Phong).
const SEGMENT: usize = 1 << 16;
// Clusters never straddle segments.
const _: () = assert!(SEGMENT.is_multiple_of(cluster::CLUSTER));

/// Memory a draw needs between its stages (transformed vertices, set-up triangles, tile
/// bins), kept from one draw to the next so that repeated frames do not allocate, and
/// page-fault in, tens of megabytes each time. One set per shader type.
#[derive(Default)]
pub struct DrawBuffers {
    slots: Vec<Box<dyn Any + Send>>,
}

/// The buffers of one shader type.
struct Stages<V, F> {
    verts: vertex::Vertices<V>,
    front: Vec<Chunk<V, F>>,
    /// Per cluster of the segment, whether cluster culling skips it.
    skip: Vec<bool>,
    /// Per group of the segment's vertices, whether a triangle outside the skipped clusters
    /// uses it.
    need: Vec<AtomicBool>,
}

impl<V, F> Default for Stages<V, F> {
    fn default() -> Self {
        Stages {
            verts: vertex::Vertices::default(),
            front: Vec::new(),
            skip: Vec::new(),
            need: Vec::new(),
        }
    }
}

impl DrawBuffers {
    /// No buffers yet; they grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    fn stages<V: Send + 'static, F: Send + 'static>(&mut self) -> &mut Stages<V, F> {
        let i = match self.slots.iter().position(|b| b.is::<Stages<V, F>>()) {
            Some(i) => i,
            None => {
                self.slots.push(Box::new(Stages::<V, F>::default()));
                self.slots.len() - 1
            }
        };
        self.slots[i].downcast_mut().expect("slot holds this type")
    }
}

/// Draws indexed triangles with `shader` into `fb`. Triangles with a vertex index at or
/// beyond `vertex_count` count as culled. Allocates its stage buffers afresh; use
/// [`draw_with`] to keep them across draws.
pub fn draw<S: Shader>(
    fb: &mut Framebuffer,
    shader: &S,
    vertex_count: usize,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    draw_with(
        &mut DrawBuffers::new(),
        fb,
        shader,
        vertex_count,
        indices,
        state,
    )
}

/// [`draw`] reusing `buffers` for the intermediate data.
pub fn draw_with<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    vertex_count: usize,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    let t0 = Instant::now();
    let ranges = IndexRanges::new(vertex_count, indices);
    let scan_ms = (Instant::now() - t0).as_secs_f64() * 1e3;
    let mut stats = draw_ranged(buffers, fb, shader, &ranges, indices, state);
    stats.vertex_ms += scan_ms;
    stats
}

/// Which vertices each segment of a draw uses: per segment of the index list, the range
/// from its smallest to its largest index — what `glDrawRangeElements` is told, and what
/// Mesa caches per index buffer. A mesh drawn frame after frame computes it once
/// ([`IndexRanges::new`]) and passes it to [`draw_ranged`], which spares every frame a pass
/// over all the indices (on the 4.19 M-triangle sphere 6 ms of a ~95 ms frame).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IndexRanges {
    /// The vertex range of each segment (empty when no index is below `vertex_count`).
    ranges: Vec<std::ops::Range<usize>>,
    /// The draw these ranges are for: its vertex and triangle counts.
    vertex_count: usize,
    triangles: usize,
}

impl IndexRanges {
    /// The ranges of `indices` over `vertex_count` vertices (indices past the end are culled
    /// by the draw anyway); the segments are scanned in parallel.
    pub fn new(vertex_count: usize, indices: &[[u32; 3]]) -> Self {
        let ranges = match vertex_count.checked_sub(1) {
            None => Vec::new(),
            Some(last) => {
                let last = last.min(u32::MAX as usize) as u32;
                par::map(indices.len().div_ceil(SEGMENT), |g| {
                    let seg = &indices[g * SEGMENT..((g + 1) * SEGMENT).min(indices.len())];
                    let [lo, hi] = simd::dispatch(IndexBounds(seg.as_flattened()));
                    let hi = hi.min(last);
                    if lo > hi {
                        0..0
                    } else {
                        lo as usize..hi as usize + 1
                    }
                })
            }
        };
        IndexRanges {
            ranges,
            vertex_count,
            triangles: indices.len(),
        }
    }

    /// The ranges overlap a lot (a mesh without index locality): shading every vertex once
    /// for all segments is cheaper than each segment's range.
    fn whole(&self) -> bool {
        let span: usize = self.ranges.iter().map(|r| r.len()).sum();
        span > self.vertex_count + self.vertex_count / 2
    }
}

/// [`draw_with`] with the vertex ranges of `indices` computed beforehand
/// ([`IndexRanges::new`]), over the vertex count they were made for. Ranges made for a
/// different number of triangles are recomputed; ranges of other indices of the same length
/// count the triangles whose vertices fall outside them as culled, nothing worse.
pub fn draw_ranged<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    ranges: &IndexRanges,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    draw_inner(buffers, fb, shader, ranges, None, indices, state)
}

/// [`draw_ranged`] that first skips every cluster of [`cluster::CLUSTER`] triangles whose
/// faces `state.cull` discards as seen from `viewer`. `cones` must be made
/// ([`ClusterCones::new`]) from these `indices` and the positions `shader` transforms: cones
/// for a different number of triangles are ignored, but cones of other geometry with as many
/// triangles would skip the wrong clusters (missing pixels; nothing worse). The skipped
/// triangles count as culled.
#[allow(clippy::too_many_arguments)]
pub fn draw_culled<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    ranges: &IndexRanges,
    cones: &ClusterCones,
    viewer: Viewer,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    let cones = (cones.triangles() == indices.len()).then_some((cones, viewer));
    draw_inner(buffers, fb, shader, ranges, cones, indices, state)
}

/// Cluster cones and the viewer they are tested against, when a draw culls clusters.
type Culling<'a> = Option<(&'a ClusterCones, Viewer)>;

fn draw_inner<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    ranges: &IndexRanges,
    cones: Culling<'_>,
    indices: &[[u32; 3]],
    state: &RasterState,
) -> DrawStats {
    let vertex_count = ranges.vertex_count;
    let mut stats = DrawStats {
        triangles_in: indices.len() as u64,
        ..Default::default()
    };
    if vertex_count == 0 || indices.is_empty() {
        stats.culled = indices.len() as u64;
        return stats;
    }
    if ranges.triangles != indices.len() {
        let fresh = IndexRanges::new(vertex_count, indices);
        return draw_inner(buffers, fb, shader, &fresh, cones, indices, state);
    }
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    let Stages {
        verts,
        front,
        skip,
        need,
    } = buffers.stages::<S::Varyings, S::Face>();
    let (width, height) = (fb.width(), fb.height());
    // Triangles go through the pipeline a segment at a time — vertices of the segment's
    // index range, set-up triangles, bins — so a draw's working memory stays bounded
    // whatever the mesh size. Segments are fixed in size, so the order every tile sees
    // (hence every pixel) is the same for any thread count.
    // Varyings on demand only with index locality: otherwise the groups of vertices are
    // shared by many chunks of triangles, and computing them up front costs less.
    let whole = ranges.whole();
    let eager = whole || !S::VARYINGS_ON_DEMAND;
    // Tiles in a cached copy, streamed out ([`raster_pass`]), when each is rasterized once
    // (one segment) by a shader that writes colour as fragments pass the depth test, whose
    // scattered stores to lines not in cache held the raster up: 32×64 sphere at 1080p,
    // per-vertex, 1 thread, medians of alternated runs 6.30 → 5.26-5.51 ms (three pairs).
    // Not for a deferred shader, whose resolve writes each tile's colour in order while it
    // computes: per-fragment Phong went 15.4-17.8 → 16.3-17.5 ms (five pairs), the copy
    // costing more than the stalls it spared.
    // A one-segment draw whose depth is dropped ([`RasterState::keep_depth`]) and that
    // colours in place keeps its depth in the worker's cached copy only: 32×64 sphere
    // per-fragment, 1 thread, four alternated pairs, 8.14-8.28 → 7.82-8.08 ms.
    let one = ranges.ranges.len() == 1;
    let mode = if one && (!S::DEFERRED || S::CHEAP) {
        TileMode::Streamed
    } else if one && !state.keep_depth {
        TileMode::LocalDepth
    } else {
        TileMode::InPlace
    };
    par::keep_awake(|| {
        if whole {
            let t0 = Instant::now();
            let time = vertex::run(shader, 0..vertex_count, width, height, eager, None, verts);
            stats.add_phase(time);
            stats.vertex_ms += ms(t0, Instant::now());
        }
        for (g, range) in ranges.ranges.iter().enumerate() {
            let seg = &indices[g * SEGMENT..((g + 1) * SEGMENT).min(indices.len())];
            let t0 = Instant::now();
            let skips =
                cones.is_some_and(|(c, v)| cull_clusters(c, v, state.cull, g, seg.len(), skip));
            let skip = skips.then_some(&skip[..]);
            if !whole {
                // With clusters skipped, only the vertex groups the others use.
                let need = skip.map(|skip| mark_needed(seg, skip, range.clone(), need));
                let time = vertex::run(shader, range.clone(), width, height, eager, need, verts);
                stats.add_phase(time);
            }
            let t1 = Instant::now();
            let front = front_pass(shader, verts, seg, skip, fb, state, front, &mut stats);
            let t2 = Instant::now();
            raster_pass(shader, front, fb, state, mode, &mut stats);
            let t3 = Instant::now();
            for ch in front {
                stats.culled += ch.culled;
                stats.cluster_culled += ch.cluster_culled;
                stats.clipped += ch.clipped;
            }
            stats.vertex_ms += ms(t0, t1);
            stats.setup_ms += ms(t1, t2);
            stats.raster_ms += ms(t2, t3);
        }
    });
    stats
}

/// The smallest and largest of some vertex indices (`[u32::MAX, 0]` for none), compiled per
/// instruction set: an unsigned min/max that vectorises needs SSE4.1 or AVX2, and this scan
/// reads every index of a draw once more (on the 4.19 M-triangle sphere it took 11.5 ms of a
/// ~100 ms frame as scalar code).
struct IndexBounds<'a>(&'a [u32]);

impl simd::Kernel for IndexBounds<'_> {
    type Output = [u32; 2];

    #[inline(always)]
    fn run<A: simd::Isa>(self, _: A) -> [u32; 2] {
        // Sixteen independent lanes, so the loop becomes vector min/max without reassociation.
        let (mut lo, mut hi) = ([u32::MAX; 16], [0u32; 16]);
        let mut runs = self.0.chunks_exact(16);
        for run in &mut runs {
            for k in 0..16 {
                lo[k] = lo[k].min(run[k]);
                hi[k] = hi[k].max(run[k]);
            }
        }
        for (k, &i) in runs.remainder().iter().enumerate() {
            lo[k] = lo[k].min(i);
            hi[k] = hi[k].max(i);
        }
        [
            lo.iter().copied().fold(u32::MAX, u32::min),
            hi.iter().copied().fold(0, u32::max),
        ]
    }
}

/// Where the front end sets triangles up for.
#[derive(Clone, Copy)]
struct Target {
    width: u32,
    height: u32,
    tiles_x: u32,
    cull: CullMode,
}

/// Marks in `skip` the clusters of segment `g` (`len` triangles) whose faces `cull` discards
/// wholly ([`ClusterCones::culled`]); whether there is any.
fn cull_clusters(
    cones: &ClusterCones,
    viewer: Viewer,
    cull: CullMode,
    g: usize,
    len: usize,
    skip: &mut Vec<bool>,
) -> bool {
    let first = g * SEGMENT / cluster::CLUSTER;
    skip.clear();
    skip.extend((0..len.div_ceil(cluster::CLUSTER)).map(|k| cones.culled(first + k, viewer, cull)));
    skip.contains(&true)
}

/// Which groups of [`LANES`](crate::shading::LANES) vertices of `range` the triangles of
/// `seg` outside the skipped clusters use, in parallel (each triangle sets its groups' flags).
fn mark_needed<'a>(
    seg: &[[u32; 3]],
    skip: &[bool],
    range: std::ops::Range<usize>,
    need: &'a mut Vec<AtomicBool>,
) -> &'a [AtomicBool] {
    use crate::shading::LANES;
    need.clear();
    need.resize_with(range.len().div_ceil(LANES), AtomicBool::default);
    let need = &need[..];
    const PER: usize = 64;
    par::map(skip.len().div_ceil(PER), |c| {
        for k in c * PER..((c + 1) * PER).min(skip.len()) {
            if skip[k] {
                continue;
            }
            let end = ((k + 1) * cluster::CLUSTER).min(seg.len());
            for &i in seg[k * cluster::CLUSTER..end].as_flattened() {
                let at = (i as usize).wrapping_sub(range.start) / LANES;
                if let Some(n) = need.get(at) {
                    n.store(true, Ordering::Relaxed);
                }
            }
        }
    });
    need
}

/// Where each of the front end's `threads × pieces.len()` chunks of a segment of `n`
/// triangles starts, and the segment's end last: piece `c % P` of share `c / P` (`P` pieces a
/// share, each share one worker's). Shares and pieces are even in the triangles that cluster
/// culling leaves (`skip`; in whole clusters), not in all triangles: a skipped cluster costs
/// the front end next to nothing, and on a mesh whose back faces come in long runs even
/// counts left one worker the costly half. The bunny at 1080p per-vertex on 2 threads, the
/// first half of its first segment mostly skipped: one share's chunks took 0.47 ms together,
/// the other share's first chunk alone 0.61; alternated with even counts (six pairs, 41
/// frames), set-up 0.80–1.08 → 0.70–0.79 ms, frames 3.97–5.01 → 3.81–4.08.
fn chunk_starts(n: usize, threads: usize, pieces: &[usize], skip: Option<&[bool]>) -> Vec<usize> {
    let chunks = threads * pieces.len();
    // Fraction of the total at which chunk c starts, in units of 1 / (16 · threads).
    let at = |c: usize| (c / pieces.len()) * 16 + pieces[c % pieces.len()];
    let whole = 16 * threads;
    let kept = skip.map_or(0, |skip| skip.iter().filter(|&&s| !s).count());
    let mut starts = Vec::with_capacity(chunks + 1);
    match skip {
        Some(skip) if kept > 0 => {
            // Walk the clusters once; chunk c starts at the first cluster before which
            // at(c) / whole of the kept clusters lie.
            let mut seen = 0;
            let mut k = 0;
            for c in 0..chunks {
                while seen * whole < at(c) * kept {
                    seen += usize::from(!skip[k]);
                    k += 1;
                }
                starts.push((k * cluster::CLUSTER).min(n));
            }
        }
        _ => starts.extend((0..chunks).map(|c| at(c) * n / whole)),
    }
    starts.push(n);
    starts
}

/// Clip, set up and bin `indices` in parallel chunks; returns the chunks in use (the phase's
/// time added to `stats`).
#[allow(clippy::too_many_arguments)]
fn front_pass<'a, S: Shader>(
    shader: &S,
    verts: &vertex::Vertices<S::Varyings>,
    indices: &[[u32; 3]],
    skip: Option<&[bool]>,
    fb: &Framebuffer,
    state: &RasterState,
    front: &'a mut Vec<Chunk<S::Varyings, S::Face>>,
    stats: &mut DrawStats,
) -> &'a [Chunk<S::Varyings, S::Face>] {
    let tiles = (fb.tiles_x() * fb.tiles_y()) as usize;
    let threads = par::threads();
    let pieces = if threads > 1 { PIECES_MANY } else { PIECES_ONE };
    let starts = chunk_starts(indices.len(), threads, pieces, skip);
    let chunks = starts.len() - 1;
    if front.len() < chunks {
        front.resize_with(chunks, Chunk::default);
    }
    let target = Target {
        width: fb.width(),
        height: fb.height(),
        tiles_x: fb.tiles_x(),
        cull: state.cull,
    };
    // With more than one thread, the lines the front end writes were last read by the other
    // workers' tiles: hint them for writing some stores ahead ([`simd::WriteAhead`]). Measured
    // on the README's host, 2 threads, 1920×1080 per-fragment, alternated with the build
    // before (eight pairs a mesh): 256×512 sphere set-up 1.81–2.04 → 1.51–1.75 ms (vCPUs
    // close); bunny 2.34–2.98 → 1.21–1.56 with the vCPUs far apart, 0.93–1.11 → 0.95–1.18
    // close. One thread: unchanged (no line to take back), so not hinted.
    let ahead = (par::threads() > 1)
        .then(simd::WriteAhead::detect)
        .flatten();
    let time = par::for_each_mut_local(&mut front[..chunks], |c, ch| {
        let range = starts[c]..starts[c + 1];
        ch.bins.reset(tiles);
        ch.bins.ahead = ahead;
        front_end(
            shader,
            verts,
            &indices[range.clone()],
            range.start,
            skip,
            target,
            ch,
        )
    });
    stats.add_phase(time);
    &front[..chunks]
}

/// Every tile in parallel: rasterize its binned triangles in submission order, then shade
/// the fragments it kept (deferred, [`raster::resolve`]). [`TileMode::Streamed`] (a draw of
/// one segment, so each tile's only pass): in a worker's cached copy of the tile, streamed
/// out at the end ([`framebuffer`]'s note); [`TileMode::LocalDepth`]: colour in place, depth
/// in the copy, dropped; otherwise in place, as the tile's next segment will likely find it
/// still in this core's cache.
fn raster_pass<S: Shader>(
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
enum TileMode {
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
        // must first take back lines kept in this core's caches. On this VM, when its two
        // vCPUs are placed far apart (a core-to-core round trip of ~470 ns instead of ~110),
        // that took the 4.19 M-triangle sphere's 2-thread frame from ~40 to ~60 ms; ~44 with
        // these hints, which cost nothing measurable when the vCPUs are close. On one thread
        // the lines are rewritten where they are: kept (non-temporal cost ~2 % there), and
        // the points left to the hardware prefetcher.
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

/// Clip, set up and bin one contiguous run of triangles into `ch` (emptied first; its bins
/// already reset).
fn front_end<S: Shader>(
    shader: &S,
    verts: &vertex::Vertices<S::Varyings>,
    indices: &[[u32; 3]],
    first: usize,
    skip: Option<&[bool]>,
    target: Target,
    ch: &mut Chunk<S::Varyings, S::Face>,
) {
    let Target {
        width,
        height,
        tiles_x,
        cull,
    } = target;
    ch.tris.clear();
    ch.points.clear();
    ch.culled = 0;
    ch.cluster_culled = 0;
    ch.clipped = 0;
    let mut poly = None;
    // Cluster by cluster (`first` is the index of `indices[0]` in the segment), skipping
    // those cluster culling found facing the culled way.
    let mut at = 0;
    while at < indices.len() {
        let g = (first + at) / cluster::CLUSTER;
        let end = ((g + 1) * cluster::CLUSTER - first).min(indices.len());
        let run = &indices[at..end];
        at = end;
        if let Some(skip) = skip {
            if skip[g] {
                ch.culled += run.len() as u64;
                ch.cluster_culled += run.len() as u64;
                continue;
            }
        }
        for idx in run {
            let (Some(a), Some(b), Some(c)) = (
                verts.screen(idx[0]),
                verts.screen(idx[1]),
                verts.screen(idx[2]),
            ) else {
                ch.culled += 1;
                continue;
            };
            let sv = [*a, *b, *c];
            let codes = [sv[0].code, sv[1].code, sv[2].code];
            if codes[0] & codes[1] & codes[2] != 0 {
                ch.culled += 1;
                continue;
            }
            let any = codes[0] | codes[1] | codes[2];
            if any & !NO_SCREEN == 0 {
                // Inside the clip volume: set up from the shared projected vertices, fetching
                // the varyings only for a triangle that is kept.
                let kept = any == 0
                    && match setup::shape([sv[0].proj, sv[1].proj, sv[2].proj], width, height, cull)
                    {
                        Ok(s) => ch.push_shape(s, idx, verts, shader, tiles_x),
                        Err(_) => false,
                    };
                ch.culled += !kept as u64;
                continue;
            }
            // The clip-space positions are not kept: recompute them for this rare triangle.
            let v = idx.map(|i| {
                let (pos, var) = shader.vertex(i);
                ClipVertex { pos, var }
            });
            let poly = poly.get_or_insert([v[0]; MAX_CLIPPED]);
            ch.clipped += 1;
            let n = clip_triangle(v, any & !NO_SCREEN, poly);
            let mut kept = false;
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
                        kept |= ch.push(tri, tiles_x);
                    }
                }
            }
            ch.culled += !kept as u64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::Kernel;

    /// The scan equals the iterators' min and max, for lengths around the 16-lane runs and on
    /// every instruction set.
    #[test]
    fn index_bounds_are_min_and_max() {
        let mut x = 0x1234_5678u32;
        let data: Vec<u32> = (0..1000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x
            })
            .collect();
        for n in [0, 1, 15, 16, 17, 33, 999, 1000] {
            let s = &data[..n];
            let want = [
                s.iter().copied().min().unwrap_or(u32::MAX),
                s.iter().copied().max().unwrap_or(0),
            ];
            assert_eq!(IndexBounds(s).run(simd::Base), want, "n = {n}");
            assert_eq!(simd::dispatch(IndexBounds(s)), want, "n = {n}");
        }
    }

    /// Without skipped clusters the chunks are even in triangles: share s, piece p starts at
    /// (16 s + PIECES[p]) / (16 · threads) of the segment.
    #[test]
    fn chunks_without_culling_split_the_triangles() {
        let n = 3200;
        assert_eq!(
            chunk_starts(n, 1, PIECES_ONE, None),
            [0, 800, 1600, 2400, 3200]
        );
        // 32nds of 3200 = 100 triangles: 0, 6, 10, 12, 14, 15 | 16, 22, 26, 28, 30, 31.
        assert_eq!(
            chunk_starts(n, 2, PIECES_MANY, None),
            [0, 600, 1000, 1200, 1400, 1500, 1600, 2200, 2600, 2800, 3000, 3100, 3200]
        );
    }

    /// With the first half of the clusters skipped, the 32 kept clusters are what the chunks
    /// split: chunk c starts after the first at(c) kept ones (at as above, in 32nds), so the
    /// skipped half falls in the first chunk with its six kept clusters.
    #[test]
    fn chunks_split_the_clusters_culling_keeps() {
        let c = cluster::CLUSTER;
        let n = 64 * c;
        let skip: Vec<bool> = (0..64).map(|k| k < 32).collect();
        let want: Vec<usize> = [0, 38, 42, 44, 46, 47, 48, 54, 58, 60, 62, 63]
            .iter()
            .map(|k| k * c)
            .chain([n])
            .collect();
        assert_eq!(chunk_starts(n, 2, PIECES_MANY, Some(&skip)), want);
        // Every other cluster kept, a short last one (kept): still ordered, ending at n.
        let n = 10 * c + 5;
        let skip: Vec<bool> = (0..11).map(|k| k % 2 == 1).collect();
        let starts = chunk_starts(n, 2, PIECES_MANY, Some(&skip));
        assert!(starts.windows(2).all(|w| w[0] <= w[1]), "{starts:?}");
        assert_eq!((starts[0], starts[12]), (0, n));
        // Six kept clusters (0, 2, .., 10), half of them before the second share starts.
        assert_eq!(starts[6], 5 * c);
        // Nothing kept: even in triangles again.
        let all = vec![true; 11];
        assert_eq!(
            chunk_starts(n, 2, PIECES_MANY, Some(&all)),
            chunk_starts(n, 2, PIECES_MANY, None)
        );
    }
}
