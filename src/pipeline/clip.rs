//! Homogeneous clipping (Sutherland–Hodgman in clip space, Blinn & Newell 1978).
//!
//! Triangles are clipped against the near plane `z ≥ 0` (so nothing behind the eye reaches
//! the projective divide), the far plane `z ≤ w`, and a guard band `|x|, |y| ≤ G·w` with
//! [`GUARD_BAND`] = 64: inside it screen coordinates stay below 33 × 16384 px, which keeps
//! the fixed-point edge functions exactly representable in i64. Triangles that only poke
//! past the screen edges but stay within the guard band are not clipped; the rasterizer's
//! bounding box clamps them to the viewport.

use glam::Vec4;

use super::vertex::ClipVertex;
use crate::shading::Varyings;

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
pub fn clip_triangle<V: Varyings>(
    tri: [ClipVertex<V>; 3],
    planes: u8,
    out: &mut [ClipVertex<V>; MAX_CLIPPED],
) -> usize {
    let mut buf_a = [tri[0]; MAX_CLIPPED];
    let mut buf_b = [tri[0]; MAX_CLIPPED];
    buf_a[..3].copy_from_slice(&tri);
    let mut n = 3;
    let (mut src, mut dst) = (&mut buf_a, &mut buf_b);
    for (i, plane) in PLANES.iter().enumerate() {
        if planes & (1 << i) == 0 {
            continue;
        }
        let mut m = 0;
        // Hardening (found by fuzz/triangles): distances, t and the new position in f64.
        // With vertices of very different magnitude (w = 6e-16 on one, x = 3e32 on another)
        // t underflowed f32 (1e-46 → 0), the new vertex landed on the inside vertex instead
        // of the plane, the clipped polygon came out non-convex and its fan pieces overlapped
        // (a pixel shaded twice by one triangle). f64 costs little: only clipped triangles
        // come here. The result is rounded back to f32 once.
        let plane = plane.as_dvec4();
        for k in 0..n {
            let a = src[k];
            let b = src[(k + 1) % n];
            let da = plane.dot(a.pos.as_dvec4());
            let db = plane.dot(b.pos.as_dvec4());
            let (ina, inb) = (da >= 0.0, db >= 0.0);
            if ina {
                dst[m] = a;
                m += 1;
            }
            if ina != inb {
                // Inside endpoint first so both triangles sharing this edge agree.
                let (i_v, o_v, di, do_) = if ina { (a, b, da, db) } else { (b, a, db, da) };
                let t = di / (di - do_);
                let (pi, po) = (i_v.pos.as_dvec4(), o_v.pos.as_dvec4());
                dst[m] = ClipVertex {
                    pos: (pi + (po - pi) * t).as_vec4(),
                    var: V::lerp(&i_v.var, &o_v.var, t as f32),
                };
                m += 1;
            }
        }
        n = m;
        std::mem::swap(&mut src, &mut dst);
        if n < 3 {
            return 0;
        }
    }
    out[..n].copy_from_slice(&src[..n]);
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
}
