//! Triangle setup in fixed point: snap to a 1/256-pixel grid, orient, cull, and build the three
//! integer edge functions with the top-left fill rule.
//!
//! Conventions (Direct3D 10+ rasterization rules): image row 0 is at the top, pixel (x, y)
//! is sampled at its centre (x + 0.5, y + 0.5), coordinates carry [`SUBPIXEL_BITS`] = 8
//! fractional bits, and a sample exactly on an edge belongs to the triangle only when that
//! edge is a *top* edge (horizontal, interior below) or a *left* edge.

use glam::Vec4;

use super::shader::{Varyings, LANES};
use crate::simd::{Float, Isa, Mask};

/// Fractional bits of the snapped vertex coordinates.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed-point units.
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Offset from a pixel's corner to its sample point (the centre).
pub const HALF: i64 = ONE / 2;
/// Largest |coordinate| in fixed-point units a vertex may have (2²⁹, i.e. 2²¹ px): well
/// above the guard band (at most 32.5 × 16384 px = 1.4·10⁸ units) and small enough that
/// every edge-function product and sum stays below 2⁶² in i64.
const MAX_FIXED: f32 = (1u64 << 29) as f32;
/// Largest 1/w accepted: vertices with clip-space w below 1e-30 are dropped.
const MAX_INV_W: f32 = 1e30;

/// Which faces to discard.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CullMode {
    /// Keep every triangle.
    None,
    /// Discard triangles whose vertices appear clockwise on screen (back faces).
    #[default]
    Back,
    /// Discard front faces.
    Front,
}

/// An edge function `E(x, y) = a·x + b·y + c` over fixed-point sample coordinates, positive
/// inside. A sample is covered when `E ≥ bias` ([`Edge::bias`]: 0 on top/left edges, 1
/// otherwise). 16 bytes: `a` and `b` are coordinate differences, below 2³⁰ in magnitude
/// (|coordinate| ≤ 2²⁹), and the bias follows from them, so a set-up triangle stays small (it
/// is written by the front end and read back by every tile it touches).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// ∂E/∂x per fixed-point unit.
    pub a: i32,
    /// ∂E/∂y per fixed-point unit.
    pub b: i32,
    /// Constant term.
    pub c: i64,
}

impl Edge {
    /// The edge from `p` to `q` (fixed point, |coordinate| ≤ 2²⁹), interior on its left in
    /// y-down coordinates.
    #[inline]
    pub fn new(p: [i64; 2], q: [i64; 2]) -> Edge {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        debug_assert!(dx.abs() <= 1 << 30 && dy.abs() <= 1 << 30);
        Edge {
            a: -dy as i32,
            b: dx as i32,
            c: dy * p[0] - dx * p[1],
        }
    }

    /// 0 for a top or left edge, 1 otherwise. With the interior on the positive side,
    /// ∇E = (a, b) = (−dy, dx): a left edge has the interior to its right (a > 0); a top edge
    /// is horizontal with the interior below (a = 0, b > 0).
    #[inline(always)]
    pub fn bias(&self) -> i64 {
        let top_left = self.a > 0 || (self.a == 0 && self.b > 0);
        (!top_left) as i64
    }

    /// E at fixed-point coordinates.
    #[inline(always)]
    pub fn eval(&self, x: i64, y: i64) -> i64 {
        self.a as i64 * x + self.b as i64 * y + self.c
    }
}

/// A set-up triangle's geometry: everything a tile needs but its varyings and face value.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    /// Edges opposite vertex 0, 1, 2 (so `E_i / area` is the barycentric weight of vertex i).
    pub edges: [Edge; 3],
    /// Inclusive pixel bounding box of the covered samples, clamped to the viewport.
    pub min: [i32; 2],
    /// Inclusive upper corner.
    pub max: [i32; 2],
    /// z/w at the vertices (screen-space linear).
    pub z: [f32; 3],
    /// 1/w at the vertices, for perspective-correct weights.
    pub inv_w: [f32; 3],
    /// 1 / (2·area) in fixed-point units².
    pub inv_area: f32,
}

/// A triangle ready to rasterize: its [`Shape`] (reached through `Deref`: `tri.edges`) and
/// what is interpolated or shared across it.
#[derive(Clone, Copy, Debug)]
pub struct Triangle<V, F> {
    /// The geometry.
    pub shape: Shape,
    /// Vertex varyings.
    pub var: [V; 3],
    /// Per-face value (flat shading).
    pub face: F,
}

impl<V, F> std::ops::Deref for Triangle<V, F> {
    type Target = Shape;
    #[inline(always)]
    fn deref(&self) -> &Shape {
        &self.shape
    }
}

/// A triangle whose bounding box holds a single sample, reduced to the one fragment it
/// covers: most triangles of a dense mesh are this small, and a point costs a depth test
/// instead of a raster pass (llvmpipe and GPUs special-case tiny triangles the same way).
#[derive(Clone, Copy, Debug)]
pub struct Point<V, F> {
    /// The pixel.
    pub xy: [u16; 2],
    /// z/w at the sample.
    pub z: f32,
    /// Perspective-correct varyings at the sample.
    pub var: V,
    /// The triangle's per-face value.
    pub face: F,
}

/// The one sample a small triangle covers ([`Shape::sample`]): its pixel, depth and the
/// perspective-correct weights of the three vertices there.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// The pixel.
    pub xy: [u16; 2],
    /// z/w at the sample.
    pub z: f32,
    /// Weights of vertices 0, 1, 2 (they sum to ~1).
    pub w: [f32; 3],
}

impl Sample {
    /// The fragment of the triangle with these vertex varyings and face value.
    #[inline(always)]
    pub fn point<V: Varyings, F>(&self, var: [&V; 3], face: F) -> Point<V, F> {
        let w = self.w;
        Point {
            xy: self.xy,
            z: self.z,
            var: V::from_components(|c| {
                let v = var.map(|v| v.component(c));
                v[0] * w[0] + v[1] * w[1] + v[2] * w[2]
            }),
            face,
        }
    }
}

impl Shape {
    /// The sample the triangle covers if it covers exactly one and its bounding box is at
    /// most 2×2 samples: `Some(Ok)` then, `Some(Err(()))` when it covers none (it draws
    /// nothing), `None` otherwise. Depth and weights are computed with exactly the operations
    /// (and order) of the block rasterizer, whose 8-pixel rows start at a multiple of 8, so
    /// the fragment is bit-identical to the one rasterizing would produce. Needs no
    /// varyings: the front end fetches them only for what it keeps.
    #[inline(always)]
    pub fn sample(&self) -> Option<Result<Sample, ()>> {
        let (dx, dy) = (self.max[0] - self.min[0], self.max[1] - self.min[1]);
        if dx > 1 || dy > 1 {
            return None;
        }
        // Coverage of the (up to) 2×2 samples at once, branch-free: bit dx + 2·dy for the
        // sample (min + (dx, dy)); a sample is covered when E_k − bias_k ≥ 0 for each edge, and
        // E steps by a·ONE across and b·ONE down exactly.
        let [x0, y0] = self.min;
        let mut bits: u32 = [[0b0001, 0b0011], [0b0101, 0b1111]][dy as usize][dx as usize];
        for e in &self.edges {
            let e0 = e.eval(x0 as i64 * ONE + HALF, y0 as i64 * ONE + HALF) - e.bias();
            let (ax, by) = (e.a as i64 * ONE, e.b as i64 * ONE);
            bits &= (e0 >= 0) as u32
                | ((e0 + ax >= 0) as u32) << 1
                | ((e0 + by >= 0) as u32) << 2
                | ((e0 + ax + by >= 0) as u32) << 3;
        }
        match bits.count_ones() {
            0 => return Some(Err(())),
            1 => {}
            _ => return None,
        }
        let at = bits.trailing_zeros() as i32;
        let (x, y) = (x0 + (at & 1), y0 + (at >> 1));
        let sy = y as i64 * ONE + HALF;
        // The row's first sample and this pixel's lane in it (rasterizer: RowSteps, block).
        let (bx, lane) = (x & !7, (x & 7) as f32);
        let l: [f32; 3] = std::array::from_fn(|k| {
            let e = &self.edges[k];
            let base = e.eval(bx as i64 * ONE + HALF, sy);
            base as f32 * self.inv_area + (e.a as i64 * ONE) as f32 * self.inv_area * lane
        });
        let z = l[0] * self.z[0] + l[1] * self.z[1] + l[2] * self.z[2];
        let q: [f32; 3] = std::array::from_fn(|k| l[k] * self.inv_w[k]);
        let s = 1.0 / (q[0] + q[1] + q[2]);
        Some(Ok(Sample {
            xy: [x as u16, y as u16],
            z,
            w: q.map(|q| q * s),
        }))
    }
}

impl<V: Varyings, F: Copy> Point<V, F> {
    /// The fragment of `tri` if it covers exactly one sample and its bounding box is at most
    /// 2×2 samples: `Some(Ok)` then, `Some(Err(()))` when it covers none, `None` otherwise
    /// ([`Shape::sample`]).
    #[inline]
    pub fn of(tri: &Triangle<V, F>) -> Option<Result<Self, ()>> {
        let s = tri.shape.sample()?;
        Some(s.map(|s| s.point(tri.var.each_ref(), tri.face)))
    }
}

/// Outcome of setting up one triangle.
pub enum Setup<V, F> {
    /// Ready to bin.
    Ready(Triangle<V, F>),
    /// Zero area after snapping, or no covered sample inside the viewport.
    Empty,
    /// Discarded by the cull mode.
    Culled,
}

/// A vertex projected to the screen: snapped fixed-point position, z/w and 1/w.
#[derive(Clone, Copy, Debug, Default)]
pub struct Projected {
    /// Fixed-point x, y ([`SUBPIXEL_BITS`] fractional bits; |·| ≤ 2²⁹).
    pub p: [i32; 2],
    /// z/w (screen-space linear).
    pub z: f32,
    /// 1/w.
    pub inv_w: f32,
}

/// Projects a clip-space position (w > 0) to the viewport and snaps it; `None` when the
/// vertex has no usable screen position (see the hardening note inside).
#[inline(always)]
pub fn project(pos: Vec4, width: u32, height: u32) -> Option<Projected> {
    let (w, h) = (width as f32, height as f32);
    let iw = 1.0 / pos.w;
    let (nx, ny) = (pos.x * iw, pos.y * iw);
    let sx = (nx * 0.5 + 0.5) * w;
    let sy = (0.5 - ny * 0.5) * h;
    let (fx, fy) = (sx * ONE as f32, sy * ONE as f32);
    let zi = pos.z * iw;
    // Hardening (found by fuzz/triangles): after clipping |x|, |y| ≤ 64·w, so |fx|, |fy|
    // stay below 2²⁸, but a degenerate w — 0, a denormal whose reciprocal overflows, +inf,
    // or NaN from an unclippable vertex — gives inf/NaN/0 here. `as i64` would saturate to
    // ±2⁶³ and the edge functions below overflow i64 (a panic with overflow checks,
    // garbage coverage without). Such a vertex has no screen position: drop the triangle.
    // The comparisons are written so that NaN fails them. Also dropped: w below 1e-30
    // (iw above MAX_INV_W): near w ≈ 1e-37 the clipped polygon's vertices are f32
    // denormals with a few bits of precision, its fan pieces folded over each other and a
    // pixel was shaded twice by one triangle (fuzz/triangles crash-ca4c4ffe…). Real
    // cameras keep w ≥ near, far above this.
    let sane = iw > 0.0
        && iw <= MAX_INV_W
        && fx.abs() <= MAX_FIXED
        && fy.abs() <= MAX_FIXED
        && zi.is_finite();
    sane.then(|| Projected {
        p: [fx.round() as i32, fy.round() as i32],
        z: zi,
        inv_w: iw,
    })
}

/// [`project`] for [`LANES`] positions at once (components `x`, `y`, `z`, `w` lane by lane)
/// with the vectors of `isa`: the same operations in the same order, so the same bits. Lanes
/// in `keep` that are [`ProjectedLanes::sane`] hold `project`'s value, the others
/// [`Projected::default`]'s zeros.
#[inline(always)]
pub fn project_lanes<A: Isa>(
    isa: A,
    [x, y, z, w]: [A::F; 4],
    keep: A::M,
    width: u32,
    height: u32,
) -> ProjectedLanes<A> {
    let s = |v: f32| isa.splat(v);
    let iw = s(1.0) / w;
    let (nx, ny) = (x * iw, y * iw);
    let sx = (nx * s(0.5) + s(0.5)) * s(width as f32);
    let sy = (s(0.5) - ny * s(0.5)) * s(height as f32);
    let (fx, fy) = (sx * s(ONE as f32), sy * s(ONE as f32));
    let zi = z * iw;
    // As in `project`, every comparison fails on NaN.
    let sane = iw.simd_gt(s(0.0))
        & iw.simd_le(s(MAX_INV_W))
        & fx.abs().simd_le(s(MAX_FIXED))
        & fy.abs().simd_le(s(MAX_FIXED))
        & zi.is_finite();
    let (ok, zero) = (keep & sane, s(0.0));
    ProjectedLanes {
        x: round_lanes(isa, ok.select(fx, zero)),
        y: round_lanes(isa, ok.select(fy, zero)),
        z: ok.select(zi, zero),
        inv_w: ok.select(iw, zero),
        sane,
    }
}

/// [`project_lanes`]' result, component by component.
pub struct ProjectedLanes<A: Isa> {
    /// Snapped fixed-point x.
    pub x: [i32; LANES],
    /// Snapped fixed-point y.
    pub y: [i32; LANES],
    /// z/w.
    pub z: A::F,
    /// 1/w.
    pub inv_w: A::F,
    /// The lanes with a usable screen position.
    pub sane: A::M,
}

/// `f32::round` (half away from zero) of lanes with |x| ≤ 2²⁹, converted to `i32`: exact, as
/// the truncation and the fraction `x − trunc(x)` are.
#[inline(always)]
fn round_lanes<A: Isa>(isa: A, x: A::F) -> [i32; LANES] {
    let t = x.trunc_small();
    let away = x
        .simd_lt(isa.splat(0.0))
        .select(isa.splat(-1.0), isa.splat(1.0));
    let up = (x - t).abs().simd_ge(isa.splat(0.5));
    (t + up.select(away, isa.splat(0.0))).to_i32()
}

/// Projects clip-space positions (w > 0), snaps them and builds the triangle. `face` is
/// called only for a triangle that survives culling and has covered samples, so per-face
/// work (flat shading, `auto`'s estimate) is not spent on back faces or slivers.
#[inline]
pub fn setup<V: Copy, F: Copy>(
    pos: [Vec4; 3],
    var: [V; 3],
    face: impl FnOnce() -> F,
    width: u32,
    height: u32,
    cull: CullMode,
) -> Setup<V, F> {
    let (Some(a), Some(b), Some(c)) = (
        project(pos[0], width, height),
        project(pos[1], width, height),
        project(pos[2], width, height),
    ) else {
        return Setup::Empty;
    };
    setup_projected([a, b, c], || var, face, width, height, cull)
}

/// [`setup`] from vertices already projected (the vertex stage projects each vertex once
/// for all the triangles that share it). `var` is called only for a triangle that is kept.
#[inline]
pub fn setup_projected<V: Copy, F: Copy>(
    v: [Projected; 3],
    var: impl FnOnce() -> [V; 3],
    face: impl FnOnce() -> F,
    width: u32,
    height: u32,
    cull: CullMode,
) -> Setup<V, F> {
    match shape(v, width, height, cull) {
        Ok((shape, order)) => {
            let var = var();
            Setup::Ready(Triangle {
                shape,
                var: order.map(|k| var[k]),
                face: face(),
            })
        }
        Err(Rejected::Empty) => Setup::Empty,
        Err(Rejected::Culled) => Setup::Culled,
    }
}

/// Twice the signed area of the triangle on snapped positions `p` (the edge function of
/// `p₀p₁` at `p₂`): negative for a front face (counter-clockwise in NDC, since y flips between
/// NDC and the image). Exact: coordinates below 2²⁹ in magnitude keep every product below 2⁶¹.
#[inline(always)]
pub fn signed_area(p: [[i32; 2]; 3]) -> i64 {
    let [a, b, c] = p.map(|v| [v[0] as i64, v[1] as i64]);
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Why [`shape`] set no triangle up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejected {
    /// Zero area after snapping, or no covered sample inside the viewport.
    Empty,
    /// Discarded by the cull mode.
    Culled,
}

/// The geometry of the triangle on projected vertices `v`, and the order in which its
/// vertices' varyings belong to it (`[0, 1, 2]`, or `[0, 2, 1]` for a front face, whose
/// winding is turned so that the edge functions are positive inside).
#[inline(always)]
pub fn shape(
    v: [Projected; 3],
    width: u32,
    height: u32,
    cull: CullMode,
) -> Result<(Shape, [usize; 3]), Rejected> {
    let area = signed_area(v.map(|v| v.p));
    if area == 0 {
        return Err(Rejected::Empty);
    }
    let front = area < 0;
    match cull {
        CullMode::Back if !front => return Err(Rejected::Culled),
        CullMode::Front if front => return Err(Rejected::Culled),
        _ => {}
    }
    let mut p = v.map(|v| [v.p[0] as i64, v.p[1] as i64]);
    let mut z = v.map(|v| v.z);
    let mut inv_w = v.map(|v| v.inv_w);
    let area = if front {
        p.swap(1, 2);
        z.swap(1, 2);
        inv_w.swap(1, 2);
        -area
    } else {
        area
    };
    // Covered samples lie at k·ONE + HALF; the bounding box of those inside the vertex hull.
    let lo_x = p.iter().map(|v| v[0]).min().unwrap();
    let hi_x = p.iter().map(|v| v[0]).max().unwrap();
    let lo_y = p.iter().map(|v| v[1]).min().unwrap();
    let hi_y = p.iter().map(|v| v[1]).max().unwrap();
    let first = |lo: i64| (lo - HALF + ONE - 1).div_euclid(ONE);
    let last = |hi: i64| (hi - HALF).div_euclid(ONE);
    let min = [first(lo_x).max(0), first(lo_y).max(0)];
    let max = [
        last(hi_x).min(width as i64 - 1),
        last(hi_y).min(height as i64 - 1),
    ];
    if min[0] > max[0] || min[1] > max[1] {
        return Err(Rejected::Empty);
    }
    let shape = Shape {
        edges: [
            Edge::new(p[1], p[2]),
            Edge::new(p[2], p[0]),
            Edge::new(p[0], p[1]),
        ],
        min: [min[0] as i32, min[1] as i32],
        max: [max[0] as i32, max[1] as i32],
        z,
        inv_w,
        inv_area: 1.0 / area as f32,
    };
    Ok((shape, if front { [0, 2, 1] } else { [0, 1, 2] }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-product area equals the edge function of p₀p₁ at p₂ (the definition the
    /// coverage test uses), up to the coordinate limit; a counter-clockwise-in-NDC triangle
    /// (clockwise in the y-down image) is negative.
    #[test]
    fn signed_area_is_the_edge_function_at_the_third_vertex() {
        let m = (1 << 29) - 1;
        let mut r = 0x2545_F491u32;
        let mut next = || {
            r ^= r << 13;
            r ^= r >> 17;
            r ^= r << 5;
            // Mostly small coordinates, some at ±2²⁹.
            match r % 8 {
                0 => m,
                1 => -m,
                _ => (r >> 3) as i32 % 4096 - 2048,
            }
        };
        for _ in 0..10_000 {
            let p: [[i32; 2]; 3] = std::array::from_fn(|_| [next(), next()]);
            let wide = p.map(|v| [v[0] as i64, v[1] as i64]);
            let want = Edge::new(wide[0], wide[1]).eval(wide[2][0], wide[2][1]);
            assert_eq!(signed_area(p), want, "{p:?}");
        }
        // NDC counter-clockwise (0,0) → (1,0) → (0,1) is (0,0) → (1,0) → (0,−1) in the image.
        assert!(signed_area([[0, 0], [256, 0], [0, -256]]) < 0);
        assert_eq!(signed_area([[0, 0], [256, 0], [0, 256]]), 256 * 256);
    }
}
