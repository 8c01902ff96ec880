//! Counters and stage times of draws, summed over draws into a frame's.

use crate::par;

/// Counters and stage times of one or more draws (times in milliseconds).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct DrawStats {
    /// Triangles submitted.
    pub triangles_in: u64,
    /// Discarded by face culling, by lying outside the view volume, or by zero area.
    pub culled: u64,
    /// Of `culled`, the triangles skipped whole by cluster culling ([`DrawCall::with_clusters`](super::DrawCall::with_clusters)).
    pub cluster_culled: u64,
    /// Triangles that had to be clipped (near/far plane or guard band).
    pub clipped: u64,
    /// Fragments that passed the depth test when they were rasterized.
    pub fragments_shaded: u64,
    /// Shader invocations: pixels shaded once their tile's depth was resolved (fewer than
    /// `fragments_shaded` where triangles overlap; equal with [`Blend::Add`](super::Blend::Add)).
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
    /// Time the workers spent in those phases, summed over the workers:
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
    pub(super) fn add_phase(&mut self, t: par::PhaseTime) {
        self.phase_ms += t.wall_ms;
        self.busy_ms += t.busy_ms;
    }
}
