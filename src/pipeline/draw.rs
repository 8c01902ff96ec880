//! One draw call: the [`DrawCall`] a user (or the renderer) describes, and [`draw`], which
//! streams it through the stages a segment of [`SEGMENT`] triangles at a time: the vertex
//! stage over the segment's vertex range, the front end ([`super::front`]), the tiles
//! ([`super::tiles`]).

use std::any::Any;
use std::sync::atomic::AtomicBool;

use super::cluster::{ClusterCones, Viewer};
use super::framebuffer::Framebuffer;
use super::front::{cull_clusters, front_pass, mark_needed, Chunk, SEGMENT};
use super::ranges::IndexRanges;
use super::raster::RasterState;
use super::shader::Shader;
use super::stats::DrawStats;
use super::tiles::{raster_pass, TileMode};
use super::vertex;
use crate::clock::Instant;
use crate::par;

/// One draw: indexed triangles over `vertex_count` vertices (triangles with an index at or
/// beyond it count as culled), the raster state, and optionally what a mesh drawn frame
/// after frame computes once: its segments' vertex ranges and its cluster cones.
///
/// ```
/// # use illume::internals::pipeline::{DrawCall, RasterState, CullMode};
/// let indices = [[0, 1, 2]];
/// let call = DrawCall::new(3, &indices).with_state(RasterState {
///     cull: CullMode::None,
///     ..Default::default()
/// });
/// # let _ = call;
/// ```
#[derive(Clone, Copy, Debug)]
pub struct DrawCall<'a> {
    vertex_count: usize,
    indices: &'a [[u32; 3]],
    state: RasterState,
    ranges: Option<&'a IndexRanges>,
    clusters: Option<(&'a ClusterCones, Viewer)>,
}

impl<'a> DrawCall<'a> {
    /// The triangles `indices` over `vertex_count` vertices, under the default
    /// [`RasterState`] (back faces culled, depth tested and written).
    pub fn new(vertex_count: usize, indices: &'a [[u32; 3]]) -> Self {
        DrawCall {
            vertex_count,
            indices,
            state: RasterState::default(),
            ranges: None,
            clusters: None,
        }
    }

    /// Under `state`.
    pub fn with_state(mut self, state: RasterState) -> Self {
        self.state = state;
        self
    }

    /// With the vertex ranges of these indices made beforehand ([`IndexRanges::new`]).
    /// Ranges made for another vertex or triangle count are ignored (computed afresh);
    /// ranges of other indices of the same length count the triangles whose vertices fall
    /// outside them as culled, nothing worse.
    pub fn with_ranges(mut self, ranges: &'a IndexRanges) -> Self {
        self.ranges = Some(ranges);
        self
    }

    /// Skipping first every cluster of [`CLUSTER`](super::cluster::CLUSTER) triangles whose
    /// faces the state's cull mode discards as seen from `viewer`. `cones` must be made
    /// ([`ClusterCones::new`]) from these indices and the positions the shader transforms:
    /// cones for another number of triangles are ignored, but cones of other geometry with
    /// as many triangles would skip the wrong clusters (missing pixels; nothing worse). The
    /// skipped triangles count as culled.
    pub fn with_clusters(mut self, cones: &'a ClusterCones, viewer: Viewer) -> Self {
        self.clusters = Some((cones, viewer));
        self
    }
}

/// Memory a draw needs between its stages (transformed vertices, set-up triangles, tile
/// bins), kept from one draw to the next so that repeated frames do not allocate, and
/// page-fault in, tens of megabytes each time. One set per shader type.
#[derive(Default)]
pub struct DrawBuffers {
    slots: Vec<Box<dyn Any + Send>>,
}

/// The buffers of one shader type.
pub(super) struct Stages<V, F> {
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

/// Draws `call` with `shader` into `fb`, reusing `buffers` for the data between the stages
/// (a fresh [`DrawBuffers::new`] works, but allocates them again).
pub fn draw<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    call: &DrawCall<'_>,
) -> DrawStats {
    let DrawCall {
        vertex_count,
        indices,
        ref state,
        ranges,
        clusters,
    } = *call;
    let cones = clusters.filter(|(c, _)| c.triangles() == indices.len());
    match ranges {
        Some(r) if r.vertex_count == vertex_count && r.triangles == indices.len() => {
            draw_segments(buffers, fb, shader, r, cones, indices, state)
        }
        _ => {
            let t0 = Instant::now();
            let fresh = IndexRanges::new(vertex_count, indices);
            let scan_ms = t0.elapsed().as_secs_f64() * 1e3;
            let mut stats = draw_segments(buffers, fb, shader, &fresh, cones, indices, state);
            stats.vertex_ms += scan_ms;
            stats
        }
    }
}

fn draw_segments<S: Shader>(
    buffers: &mut DrawBuffers,
    fb: &mut Framebuffer,
    shader: &S,
    ranges: &IndexRanges,
    cones: Option<(&ClusterCones, Viewer)>,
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
    // (one segment) by a shader that writes colour as fragments pass the depth test: its
    // scattered stores to lines not in cache would hold the raster up. Not for a deferred
    // shader, whose resolve writes each tile's colour in order while it computes, so the
    // copy costs more than the stalls it spares. A one-segment draw whose depth is dropped
    // ([`RasterState::keep_depth`]) and that colours in place keeps its depth in the
    // worker's cached copy only. (docs/performance.md, "tile modes", has the measurements.)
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
