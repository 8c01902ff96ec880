//! Interpolation against analytic values: clipping at the near plane with perspective-correct
//! varyings, texels on a receding plane, constant varyings under perspective, the
//! `Varyings` trait's arithmetic.

use glam::{Vec2, Vec3, Vec4};
use illume::raster::{draw, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::{Shader, Varyings};

use crate::common;
use crate::draws::{soup_draw, Soup};
use common::Lcg;

/// Camera at height 1 over the plane y = 0 looking horizontally down −Z.
fn ground_camera() -> illume::Camera {
    illume::Camera::perspective(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, -1.0),
        60.0,
        0.05,
        100.0,
    )
}

/// Interpolates world (x, z) across the ground and outputs it as the colour.
struct Uv<'a> {
    clip: &'a [Vec4],
    uv: &'a [Vec2],
}
impl Shader for Uv<'_> {
    type Varyings = Vec2;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, Vec2) {
        (self.clip[i as usize], self.uv[i as usize])
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, uv: &Vec2, _: &()) -> Vec3 {
        Vec3::new(uv.x, uv.y, 1.0)
    }
}

/// The analytic ground point seen through pixel (x, y), if any.
fn ground_hit(cam: &illume::Camera, x: u32, y: u32, w: u32, h: u32) -> Option<Vec3> {
    let tan = (60f64.to_radians() / 2.0).tan();
    let nx = 2.0 * (x as f64 + 0.5) / w as f64 - 1.0;
    let ny = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
    let dir = [nx * tan * w as f64 / h as f64, ny * tan, -1.0];
    if dir[1] >= 0.0 {
        return None;
    }
    let t = -(cam.eye.y as f64) / dir[1];
    Some(Vec3::new((dir[0] * t) as f32, 0.0, (-t) as f32))
}

#[test]
fn near_plane_crossing_and_perspective_correct_interpolation() {
    // One huge quad under the camera, from 50 units behind it to 90 ahead: it crosses the
    // camera plane, so it must be clipped at the near plane, and its far part stretches over
    // many depths so that affine interpolation would be visibly wrong.
    let (w, h) = (128, 96);
    let cam = ground_camera();
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let corners = [
        Vec3::new(-60.0, 0.0, 50.0),
        Vec3::new(60.0, 0.0, 50.0),
        Vec3::new(60.0, 0.0, -90.0),
        Vec3::new(-60.0, 0.0, -90.0),
    ];
    let clip: Vec<Vec4> = corners.iter().map(|p| vp * p.extend(1.0)).collect();
    let uv: Vec<Vec2> = corners.iter().map(|p| Vec2::new(p.x, p.z)).collect();
    let mut fb = Framebuffer::new(w, h).unwrap();
    fb.clear(Vec3::ZERO);
    let stats = draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &Uv {
            clip: &clip,
            uv: &uv,
        },
        &DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(RasterState {
            cull: CullMode::None,
            ..Default::default()
        }),
    );
    assert!(stats.clipped >= 1, "the quad crosses the near plane");
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            let c = fb.pixel(x, y);
            match ground_hit(&cam, x, y, w, h) {
                Some(p) if p.z > -88.0 && p.x.abs() < 58.0 => {
                    assert_eq!(c.z, 1.0, "pixel ({x},{y}) should show the ground");
                    // Perspective-correct: the interpolated (x, z) is the analytic hit point.
                    // Compared as x/z and 1/z, which are linear in screen space, so the
                    // tolerance is a fixed sub-pixel error even near the horizon (affine
                    // interpolation is off by far more).
                    let ok = (c.x / c.y - p.x / p.z).abs() < 2e-4
                        && (1.0 / c.y - 1.0 / p.z).abs() < 2e-4;
                    assert!(
                        ok,
                        "pixel ({x},{y}): got ({}, {}), want ({}, {})",
                        c.x, c.y, p.x, p.z
                    );
                    // Depth is the projection of the analytic point.
                    let q = vp * p.extend(1.0);
                    assert!((fb.depth_at(x, y) - q.z / q.w).abs() < 1e-4);
                    checked += 1;
                }
                None => assert_eq!(c, Vec3::ZERO, "pixel ({x},{y}) above the horizon"),
                _ => {}
            }
        }
    }
    assert!(checked > 3000);
}

#[test]
fn checkerboard_on_receding_plane_matches_analytic_texels() {
    let (w, h) = (160, 120);
    let cam = ground_camera();
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let corners = [
        Vec3::new(-20.0, 0.0, -0.5),
        Vec3::new(20.0, 0.0, -0.5),
        Vec3::new(20.0, 0.0, -40.0),
        Vec3::new(-20.0, 0.0, -40.0),
    ];
    let clip: Vec<Vec4> = corners.iter().map(|p| vp * p.extend(1.0)).collect();
    let uv: Vec<Vec2> = corners.iter().map(|p| Vec2::new(p.x, p.z)).collect();
    struct Checker<'a>(Uv<'a>);
    impl Shader for Checker<'_> {
        type Varyings = Vec2;
        type Face = ();
        fn vertex(&self, i: u32) -> (Vec4, Vec2) {
            self.0.vertex(i)
        }
        fn face(&self, _: [u32; 3]) {}
        fn fragment(&self, uv: &Vec2, _: &()) -> Vec3 {
            Vec3::splat(((uv.x.floor() + uv.y.floor()) as i64).rem_euclid(2) as f32)
        }
    }
    let mut fb = Framebuffer::new(w, h).unwrap();
    let s = Checker(Uv {
        clip: &clip,
        uv: &uv,
    });
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &s,
        &DrawCall::new(4, &[[0, 1, 2], [0, 2, 3]]).with_state(RasterState {
            cull: CullMode::None,
            ..Default::default()
        }),
    );
    let (mut same, mut total) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let Some(p) = ground_hit(&cam, x, y, w, h) else {
                continue;
            };
            if p.z < -39.0 || p.z > -0.6 || p.x.abs() > 19.0 {
                continue;
            }
            // Skip texels within 2 % of a checker edge, where rounding may flip the cell.
            let fr = |v: f32| (v - v.round()).abs();
            if fr(p.x) < 0.02 || fr(p.z) < 0.02 {
                continue;
            }
            let want = ((p.x.floor() + p.z.floor()) as i64).rem_euclid(2) as f32;
            total += 1;
            same += (fb.pixel(x, y).x == want) as usize;
        }
    }
    assert!(total > 2000);
    assert_eq!(same, total, "every texel away from cell edges must match");
}

#[test]
fn interpolation_is_exact_on_the_varyings_trait() {
    let a = [1.0f32, 2.0];
    let b = [3.0f32, 6.0];
    assert_eq!(<[f32; 2]>::lerp(&a, &b, 0.5), [2.0, 4.0]);
    let w = <(f32, Vec2)>::weighted(
        [&(1.0, Vec2::X), &(2.0, Vec2::Y), &(4.0, Vec2::ONE)],
        [0.5, 0.25, 0.25],
    );
    assert_eq!(w, (2.0, Vec2::new(0.75, 0.5)));
}

/// A varying that is the same at the three vertices of a large triangle (interpolated as
/// planes relative to vertex 0) comes out exactly that value at every fragment, under strong
/// perspective (w from 0.3 to 3). (Small triangles weight the three vertex values, exact
/// only to rounding: `one_sample_triangles_equal_their_rasterized_fragment`.)
#[test]
fn constant_varyings_stay_exact_under_perspective() {
    let (w, h) = (256, 192);
    let mut rng = Lcg(3);
    let mut f = || (rng.next() % 2001) as f32 / 1000.0 - 1.0;
    let n = 3 * 60;
    let clip: Vec<Vec4> = (0..n)
        .map(|_| {
            let w = 0.3 + 1.35 * (f() + 1.0);
            Vec4::new(f() * w, f() * w, f().abs() * 0.9 * w, w)
        })
        .collect();
    // Each triangle one colour, shared by its three vertices.
    let color: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(0.1 + (i / 3) as f32 * 0.013, 0.7, 1.0 / 3.0))
        .collect();
    let (tris, state) = soup_draw(n);
    let want: Vec<Vec3> = color
        .iter()
        .step_by(3)
        .map(|c| *c * 0.5 + Vec3::splat(0.25))
        .collect();
    let mut covered = 0;
    for (t, tri) in tris.iter().enumerate() {
        let mut fb = Framebuffer::new(w, h).unwrap();
        fb.clear(Vec3::ZERO);
        let shader = Soup::<true> {
            clip: &clip,
            color: &color,
        };
        draw(
            &mut DrawBuffers::new(),
            &mut fb,
            &shader,
            &DrawCall::new(n, std::slice::from_ref(tri)).with_state(state),
        );
        for y in 0..h {
            for x in 0..w {
                if fb.depth_at(x, y) < 1.0 {
                    assert_eq!(fb.pixel(x, y), want[t], "triangle {t}, pixel ({x}, {y})");
                    covered += 1;
                }
            }
        }
    }
    assert!(covered > 50_000, "{covered}");
}
