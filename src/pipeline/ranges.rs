//! The vertex range of each segment of an index list, what a draw's vertex stage runs over.

use super::front::SEGMENT;
use crate::{par, simd};

/// Which vertices each segment of a draw uses: per segment of the index list, the range
/// from its smallest to its largest index — what `glDrawRangeElements` is told, and what
/// Mesa caches per index buffer. A mesh drawn frame after frame computes it once
/// ([`IndexRanges::new`]) and passes it to its draws ([`DrawCall::with_ranges`](super::DrawCall::with_ranges)),
/// which spares every frame a pass over all the indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IndexRanges {
    /// The vertex range of each segment (empty when no index is below `vertex_count`).
    pub(super) ranges: Vec<std::ops::Range<usize>>,
    /// The draw these ranges are for: its vertex and triangle counts.
    pub(super) vertex_count: usize,
    pub(super) triangles: usize,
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
    pub(super) fn whole(&self) -> bool {
        let span: usize = self.ranges.iter().map(|r| r.len()).sum();
        span > self.vertex_count + self.vertex_count / 2
    }
}

/// The smallest and largest of some vertex indices (`[u32::MAX, 0]` for none), compiled per
/// instruction set: an unsigned min/max that vectorises needs SSE4.1 or AVX2, and this scan
/// reads every index of a draw once more.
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
}
