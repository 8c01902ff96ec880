//! The screen-space footprint of a texture coordinate, exactly, per pixel.
//!
//! With the triangle's clip-space vertices `(x, y, w)` mapped to homogeneous pixel coordinates
//! `s = (px·w, py·w, w)`, any attribute `a` of the plane satisfies: `a/w` and `1/w` are affine
//! in `(px, py)` (2D homogeneous rasterization, Olano & Greer 1997). With `M` the matrix of
//! rows `s₀, s₁, s₂`, the coefficients of `a/w` are `g_a = M⁻¹·(a₀, a₁, a₂)` and those of `1/w`
//! are `g₁ = M⁻¹·(1, 1, 1)`. So `∂a/∂px = w·(g_a.x − a·g₁.x)` (and likewise for `py`), exact
//! at every pixel of the triangle, clipped or not, given the pixel's `w` and `a`.

use glam::{DMat3, DVec3, Vec2, Vec4};

/// The derivative planes of one triangle's texture coordinates, in pixel units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// `∂(u/w)/∂px, ∂(u/w)/∂py, ∂(v/w)/∂px, ∂(v/w)/∂py, ∂(1/w)/∂px, ∂(1/w)/∂py`.
    g: [f32; 6],
}

impl Footprint {
    /// The footprint of a triangle with clip-space vertices `clip` (D3D conventions: NDC `x`
    /// right, `y` up; row 0 of the image at the top) and texture coordinates `uv`, drawn at
    /// `width × height` pixels. A triangle whose plane passes through the eye (singular `M`)
    /// gets a zero footprint, which samples level 0.
    pub fn new(clip: [Vec4; 3], uv: [Vec2; 3], width: u32, height: u32) -> Footprint {
        let (wi, hi) = (width as f64, height as f64);
        // px = (x/w + 1)/2·W and py = (1 − y/w)/2·H, so px·w and py·w are linear in (x, y, w).
        let row = |c: Vec4| {
            let c = c.as_dvec4();
            DVec3::new(
                (0.5 * c.x + 0.5 * c.w) * wi,
                (0.5 * c.w - 0.5 * c.y) * hi,
                c.w,
            )
        };
        let m = DMat3::from_cols(row(clip[0]), row(clip[1]), row(clip[2])).transpose();
        let det = m.determinant();
        if !(det.is_finite() && det != 0.0) {
            return Footprint::default();
        }
        let inv = m.inverse();
        let gu = inv * DVec3::new(uv[0].x as f64, uv[1].x as f64, uv[2].x as f64);
        let gv = inv * DVec3::new(uv[0].y as f64, uv[1].y as f64, uv[2].y as f64);
        let g1 = inv * DVec3::ONE;
        let g = [gu.x, gu.y, gv.x, gv.y, g1.x, g1.y].map(|x| x as f32);
        if g.iter().all(|x| x.is_finite()) {
            Footprint { g }
        } else {
            Footprint::default()
        }
    }

    /// `[∂u/∂px, ∂u/∂py, ∂v/∂px, ∂v/∂py]` at a pixel where the clip-space `w` is `w` and the
    /// texture coordinate `uv`.
    #[inline]
    pub fn derivatives(&self, w: f32, uv: Vec2) -> [f32; 4] {
        let g = &self.g;
        [
            w * (g[0] - uv.x * g[4]),
            w * (g[1] - uv.x * g[5]),
            w * (g[2] - uv.y * g[4]),
            w * (g[3] - uv.y * g[5]),
        ]
    }

    /// The level of detail `λ = log2 ρ` for a `width × height` texture, from a pixel's
    /// [`Footprint::derivatives`] `d`: `ρ` the longer of the two screen-axis derivative vectors
    /// in texels (OpenGL 4.6 eq. 8.6), with the map's `scale` applied to the coordinates first.
    /// −∞ for a zero footprint (level 0).
    #[inline]
    pub fn lod(d: &[f32; 4], scale: Vec2, width: u32, height: u32) -> f32 {
        let [ux, uy, vx, vy] = *d;
        let (sw, sh) = (scale.x.abs() * width as f32, scale.y.abs() * height as f32);
        // log2 ρ = ½·log2 ρ² (no square root; squares of texel counts cannot overflow).
        let rx = (ux * sw) * (ux * sw) + (vx * sh) * (vx * sh);
        let ry = (uy * sw) * (uy * sw) + (vy * sh) * (vy * sh);
        0.5 * rx.max(ry).log2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A floor y = −1 seen from the origin by a 60° camera, uv = (x, −z)/4: the derivative
    /// at pixel centres by ray casting (central differences of the hit point's uv, an
    /// independent computation) against the footprint's closed form.
    #[test]
    fn derivatives_match_ray_cast_differences_on_a_receding_plane() {
        let (w, h) = (320u32, 240u32);
        let proj = glam::camera::rh::proj::directx::perspective(
            60f32.to_radians(),
            w as f32 / h as f32,
            0.1,
            100.0,
        );
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::ZERO, Vec3::new(0.0, -0.3, -1.0), Vec3::Y);
        let vp = proj * view;
        let inv = vp.inverse();
        let uv_of = |p: Vec3| Vec2::new(p.x, p.z) / 4.0;
        // A big triangle of the floor in front of the camera.
        let tri = [
            Vec3::new(30.0, -1.0, -1.0),
            Vec3::new(-30.0, -1.0, -1.0),
            Vec3::new(0.0, -1.0, -60.0),
        ];
        let fp = Footprint::new(tri.map(|p| vp * p.extend(1.0)), tri.map(uv_of), w, h);
        // The floor point seen through pixel position (px, py), by intersecting the ray.
        let hit = |px: f64, py: f64| -> Vec3 {
            let ndc = Vec3::new(
                (2.0 * px / w as f64 - 1.0) as f32,
                (1.0 - 2.0 * py / h as f64) as f32,
                0.5,
            );
            let far = inv.project_point3(ndc);
            let d = far.normalize();
            d * (-1.0 / d.y)
        };
        let mut checked = 0;
        for &(px, py) in &[
            (160.5, 200.5),
            (40.5, 230.5),
            (300.5, 150.5),
            (160.5, 140.5),
        ] {
            let p = hit(px, py);
            if p.z >= -1.0 || p.z.is_nan() {
                continue;
            }
            let clip_w = (vp * p.extend(1.0)).w;
            let e = 0.01;
            let du = (uv_of(hit(px + e, py)) - uv_of(hit(px - e, py))) / (2.0 * e as f32);
            let dv = (uv_of(hit(px, py + e)) - uv_of(hit(px, py - e))) / (2.0 * e as f32);
            let [ux, uy, vx, vy] = fp.derivatives(clip_w, uv_of(p));
            for (got, want) in [(ux, du.x), (vx, du.y), (uy, dv.x), (vy, dv.y)] {
                assert!(
                    (got - want).abs() <= 2e-3 * want.abs() + 1e-5,
                    "({px}, {py}): {got} vs {want}"
                );
            }
            // And the level for a 1024² texture is log2 of the longer derivative, in texels.
            let rho = (du * 1024.0).length().max((dv * 1024.0).length());
            let lod = Footprint::lod(&fp.derivatives(clip_w, uv_of(p)), Vec2::ONE, 1024, 1024);
            assert!((lod - rho.log2()).abs() < 0.01, "{lod} vs {}", rho.log2());
            checked += 1;
        }
        assert_eq!(checked, 4);
    }

    #[test]
    fn a_plane_through_the_eye_has_no_footprint() {
        let c = [
            Vec4::new(0.0, 0.0, 0.0, 0.0),
            Vec4::new(1.0, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 1.0, 0.0, 0.0),
        ];
        let fp = Footprint::new(c, [Vec2::ZERO, Vec2::X, Vec2::Y], 100, 100);
        assert_eq!(fp, Footprint::default());
        assert_eq!(
            Footprint::lod(&fp.derivatives(1.0, Vec2::ZERO), Vec2::ONE, 64, 64),
            f32::NEG_INFINITY
        );
    }
}
