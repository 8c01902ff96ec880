//! The front end of a segment: clip, triangle setup and binning, in parallel over
//! contiguous chunks of the segment's triangles, each chunk with its own tile bins. Chunks
//! are processed in any order but kept in submission order, so each tile later walks its
//! triangles in the order they were submitted, whatever the thread count.

use std::sync::atomic::{AtomicBool, Ordering};

use super::bin;
use super::clip::{clip_triangle, ClipVertex, MAX_CLIPPED};
use super::cluster::{self, ClusterCones, Viewer};
use super::fan;
use super::framebuffer::{self, Framebuffer};
use super::raster::RasterState;
use super::setup::{self, setup_projected, CullMode, Point, Projected, Setup, Shape, Triangle};
use super::shader::{Shader, Varyings, LANES};
use super::stats::DrawStats;
use super::vertex::{self, NO_SCREEN};
use crate::{par, simd};

/// Triangles per segment: the unit the pipeline streams a draw in (working memory about
/// 64 Ki × the set-up triangle size, e.g. ~14 MB for per-fragment Phong).
pub(crate) const SEGMENT: usize = 1 << 16;
// Clusters never straddle segments.
const _: () = assert!(SEGMENT.is_multiple_of(cluster::CLUSTER));

/// One chunk's share of the front end.
pub(super) struct Chunk<V, F> {
    pub(super) tris: Vec<Triangle<V, F>>,
    /// One-sample triangles, reduced to their fragment; listed in the bins as
    /// `POINT | index`.
    pub(super) points: Vec<Point<V, F>>,
    /// Per-tile lists of indices into `tris`, filled as each triangle is set up (while it is
    /// still in cache).
    pub(super) bins: bin::Bins,
    pub(super) culled: u64,
    pub(super) cluster_culled: u64,
    pub(super) clipped: u64,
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

/// How many set-up triangles or points ahead of its stores the front end hints lines for
/// writing when [`bin::Bins::ahead`] is set (~2.7 KB ahead for per-fragment Phong's triangles).
const AHEAD: usize = 16;

/// Bin-list tag of an index into [`Chunk::points`].
pub(super) const POINT: u32 = 1 << 31;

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
/// pass ends with every worker busy rather than one worker finishing a long last chunk
/// (docs/performance.md, "front-end chunks").
const PIECES_MANY: &[usize] = &[0, 6, 10, 12, 14, 15];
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
pub(super) fn cull_clusters(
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

/// Which groups of [`LANES`](shader::LANES) vertices of `range` the triangles of
/// `seg` outside the skipped clusters use, in parallel (each triangle sets its groups' flags).
pub(super) fn mark_needed<'a>(
    seg: &[[u32; 3]],
    skip: &[bool],
    range: std::ops::Range<usize>,
    need: &'a mut Vec<AtomicBool>,
) -> &'a [AtomicBool] {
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
/// the front end next to nothing, so on a mesh whose back faces come in long runs even
/// counts would leave one worker the costly half.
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
pub(super) fn front_pass<'a, S: Shader>(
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
    // workers' tiles: hint them for writing some stores ahead ([`simd::WriteAhead`]), so the
    // store does not wait for the line to come back from the other core. On one thread there
    // is no line to take back, so no hint.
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
            // The polygon's vertices on the grid, convex there ([`fan`]).
            let mut at = [(0, Projected::default()); MAX_CLIPPED];
            let pos = poly.map(|v| v.pos);
            let m = fan::snapped_fan(&pos[..n], width, height, &mut at);
            if m >= 3 {
                // One per-face evaluation shared by all pieces of the clipped polygon.
                let mut face_value = None;
                // Fan-triangulate the convex polygon; every piece keeps its winding.
                for j in 1..m - 1 {
                    let (a, b, c) = (at[0], at[j], at[j + 1]);
                    let face = || *face_value.get_or_insert_with(|| shader.face(*idx));
                    let s = setup_projected(
                        [a.1, b.1, c.1],
                        || [poly[a.0].var, poly[b.0].var, poly[c.0].var],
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
