//! Homogeneous clipping (Sutherland–Hodgman in clip space, Blinn & Newell 1978).
//!
//! Triangles are clipped against the near plane `z ≥ 0` (so nothing behind the eye reaches
//! the projective divide), the far plane `z ≤ w`, and a guard band `|x|, |y| ≤ G·w` with
//! [`GUARD_BAND`] = 64: inside it screen coordinates stay below 33 × 16384 px, which keeps
//! the fixed-point edge functions exactly representable in i64. Triangles that only poke
//! past the screen edges but stay within the guard band are not clipped; the rasterizer's
//! bounding box clamps them to the viewport.

use glam::{DVec3, DVec4, Vec4};

use super::shader::Varyings;

/// A vertex after the vertex shader: clip-space position and its varyings.
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex<V> {
    /// Homogeneous clip-space position.
    pub pos: Vec4,
    /// Values to interpolate.
    pub var: V,
}

/// Guard-band half extent in units of w.
pub const GUARD_BAND: f32 = 64.0;

/// Plane coefficients: a vertex is inside when `dot(plane, pos) ≥ 0`.
pub(crate) const PLANES: [Vec4; 6] = [
    Vec4::new(0.0, 0.0, 1.0, 0.0),         // near: z ≥ 0
    Vec4::new(0.0, 0.0, -1.0, 1.0),        // far: z ≤ w
    Vec4::new(1.0, 0.0, 0.0, GUARD_BAND),  // x ≥ −G·w
    Vec4::new(-1.0, 0.0, 0.0, GUARD_BAND), // x ≤ G·w
    Vec4::new(0.0, 1.0, 0.0, GUARD_BAND),  // y ≥ −G·w
    Vec4::new(0.0, -1.0, 0.0, GUARD_BAND), // y ≤ G·w
];

/// Bit i set when the position is outside plane i.
#[inline]
pub fn outcode(p: Vec4) -> u8 {
    let mut code = 0;
    for (i, plane) in PLANES.iter().enumerate() {
        // NaN compares false, so it counts as outside.
        let inside = plane.dot(p) >= 0.0;
        if !inside {
            code |= 1 << i;
        }
    }
    code
}

/// At most 3 + 6 vertices survive clipping a triangle against six planes.
pub const MAX_CLIPPED: usize = 9;

/// Clips the triangle to the planes flagged in `planes` and writes the resulting convex
/// polygon into `out`, returning its vertex count (0 when nothing is left).
///
/// New vertices are always interpolated *from the inside vertex toward the outside one*, so
/// an edge shared by two triangles is cut at bit-identical points in both (watertightness).
///
/// Hardening: the whole clip runs in f64 and rounds to f32 once, at the end. Per-plane
/// rounding failed twice: with vertices of very different magnitude (found by
/// fuzz/triangles: w = 6e-16 on one, x = 3e32 on another) t underflowed f32, the new vertex
/// landed on the inside vertex, the polygon came out non-convex and its fan pieces overlapped;
/// and with a triangle 5000× larger than its visible part (props.rs,
/// `clipped_and_unclipped_renders_agree`) a cut corner's x, lerped from values ~10³ down to
/// ~64·w with w ~ 10⁻², kept an absolute error of f32 rounding at 10³: the corner sat 0.075 px
/// off on a 128-px screen (now 2·10⁻⁴) and colours inside were 0.006 from the exact
/// interpolation (now 0.0024). Varyings are carried as barycentric
/// weights of the three input vertices (a clipped vertex is a convex combination of them)
/// and blended once, in f64. f64 costs little: only clipped triangles come here.
pub fn clip_triangle<V: Varyings>(
    tri: [ClipVertex<V>; 3],
    planes: u8,
    out: &mut [ClipVertex<V>; MAX_CLIPPED],
) -> usize {
    // Position and barycentric weights of each polygon vertex.
    let mut buf_a = [(DVec4::ZERO, DVec3::ZERO); MAX_CLIPPED];
    let mut buf_b = buf_a;
    for (k, (v, e)) in tri.iter().zip([DVec3::X, DVec3::Y, DVec3::Z]).enumerate() {
        buf_a[k] = (v.pos.as_dvec4(), e);
    }
    let mut n = 3;
    let (mut src, mut dst) = (&mut buf_a, &mut buf_b);
    for (i, plane) in PLANES.iter().enumerate() {
        if planes & (1 << i) == 0 {
            continue;
        }
        let mut m = 0;
        let plane = plane.as_dvec4();
        for k in 0..n {
            let a = src[k];
            let b = src[(k + 1) % n];
            let (da, db) = (plane.dot(a.0), plane.dot(b.0));
            let (ina, inb) = (da >= 0.0, db >= 0.0);
            if ina {
                dst[m] = a;
                m += 1;
            }
            if ina != inb {
                // Inside endpoint first so both triangles sharing this edge agree.
                let (i_v, o_v, di, do_) = if ina { (a, b, da, db) } else { (b, a, db, da) };
                let t = di / (di - do_);
                dst[m] = (i_v.0 + (o_v.0 - i_v.0) * t, i_v.1 + (o_v.1 - i_v.1) * t);
                m += 1;
            }
        }
        n = m;
        std::mem::swap(&mut src, &mut dst);
        if n < 3 {
            return 0;
        }
    }
    for (o, &(pos, w)) in out.iter_mut().zip(&src[..n]) {
        let var = V::from_components(|c| {
            let v = tri.map(|t| t.var.component(c) as f64);
            (w.x * v[0] + w.y * v[1] + w.z * v[2]) as f32
        });
        *o = ClipVertex {
            pos: pos.as_vec4(),
            var,
        };
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, w: f32) -> ClipVertex<f32> {
        ClipVertex {
            pos: Vec4::new(x, y, z, w),
            var: z,
        }
    }

    #[test]
    fn near_plane_cut_keeps_front_part() {
        // One vertex behind the near plane (z < 0): the quad that remains has z ≥ 0 everywhere.
        let tri = [
            v(0.0, 0.0, -1.0, 1.0),
            v(1.0, 0.0, 1.0, 2.0),
            v(0.0, 1.0, 1.0, 2.0),
        ];
        let mut out = [tri[0]; MAX_CLIPPED];
        let n = clip_triangle(tri, outcode(tri[0].pos), &mut out);
        assert_eq!(n, 4);
        for p in &out[..n] {
            assert!(p.pos.z >= -1e-6);
            // The varying is z itself, so it must equal the interpolated position's z.
            assert!((p.var - p.pos.z).abs() < 1e-6);
        }
    }

    #[test]
    fn fully_outside_is_empty() {
        let tri = [
            v(0.0, 0.0, -1.0, 1.0),
            v(1.0, 0.0, -1.0, 2.0),
            v(0.0, 1.0, -2.0, 2.0),
        ];
        let mut out = [tri[0]; MAX_CLIPPED];
        assert_eq!(clip_triangle(tri, 1, &mut out), 0);
    }

    /// A triangle 5000× larger than its visible part (the case props.rs found): two planes
    /// cut it at a corner where w ≈ 0.01 while the input coordinates are ~10³. Each corner of
    /// the clipped polygon must land where the exact corner is — the point of the triangle's
    /// plane on both clip planes, solved here in f64 — to well under the 1/256-px snapping
    /// step on a 128-px screen (64 px per NDC unit). Rounding to f32 after each plane put the
    /// near/guard-band corner 0.075 px off (now 10⁻⁴).
    #[test]
    fn far_cut_corners_are_exact() {
        let tri = [
            Vec4::new(-1331.5319, -698.2463, 1154.0676, 2468.6826),
            Vec4::new(674.53754, 1230.866, 24.84043, -1353.2487),
            Vec4::new(657.43335, -532.3279, -1177.624, -1112.6372),
        ]
        .map(|pos| ClipVertex { pos, var: 0.0f32 });
        let code = tri.iter().fold(0, |c, v| c | outcode(v.pos));
        let mut out = [tri[0]; MAX_CLIPPED];
        let n = clip_triangle(tri, code, &mut out);
        let p = tri.map(|v| v.pos.as_dvec4());
        // β with Σβ = 1 and both planes through Σβ·p: a 3×3 solve (Cramer's rule).
        let corner = |a: DVec4, b: DVec4| {
            let row = |pl: DVec4| DVec3::new(pl.dot(p[0]), pl.dot(p[1]), pl.dot(p[2]));
            let m = glam::DMat3::from_cols(row(a), row(b), DVec3::ONE).transpose();
            let beta = m.inverse() * DVec3::new(0.0, 0.0, 1.0);
            p[0] * beta.x + p[1] * beta.y + p[2] * beta.z
        };
        let screen = |q: DVec4| glam::DVec2::new(q.x / q.w, q.y / q.w) * 64.0;
        for (a, b) in [(0, 3), (1, 3)] {
            let want = screen(corner(PLANES[a].as_dvec4(), PLANES[b].as_dvec4()));
            let got = out[..n]
                .iter()
                .map(|v| (screen(v.pos.as_dvec4()) - want).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                got < 1.0 / 2048.0,
                "planes {a}, {b}: nearest corner {got} px off"
            );
        }
    }
}
