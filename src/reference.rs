//! The analytic reference renderer: ray-casts the exact surfaces that the procedural
//! primitives approximate (unit sphere, cube [−1, 1]³, square [−1, 1]² in y = 0) through the
//! same camera and pixel centres as the rasterizer, with exact hit points and normals, and
//! shades them with the very same [`crate::illumination::shade`]. It shares nothing with the
//! rasterizer but the camera matrices and the shading equation, so its pictures are the ground
//! truth for the shading-frequency sweep.

use glam::{Mat3, Mat4, Vec3, Vec4Swizzles};

use crate::brdf::Material;
use crate::illumination::shade;
use crate::output::Image;
use crate::scene::{Camera, Projection, Scene};

/// An exact surface in object space; its object → world transform is given alongside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// The unit sphere (what [`crate::scene::primitives::uv_sphere`] tessellates).
    Sphere,
    /// The cube [−1, 1]³ ([`crate::scene::primitives::cube`]).
    Cube,
    /// The square [−1, 1]² in the plane y = 0, facing +Y ([`crate::scene::primitives::plane`]).
    Plane,
}

/// An exact surface placed in the world with its material.
#[derive(Clone, Debug)]
pub struct Surface {
    /// The shape.
    pub shape: Shape,
    /// Object → world (affine).
    pub transform: Mat4,
    /// Its material.
    pub material: Material,
}

/// A reference image: the linear colours and which pixels a surface covers.
pub struct Reference {
    /// Linear colours (background where nothing is hit).
    pub image: Image,
    /// `true` where a surface is hit.
    pub coverage: Vec<bool>,
}

/// Ray–shape intersection in object space: the nearest `t > 0` and the object-space normal.
fn intersect(shape: Shape, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
    match shape {
        Shape::Sphere => {
            // |o + t d|² = 1, solved in f64 for a stable root near tangency.
            let (o, d) = (o.as_dvec3(), d.as_dvec3());
            let a = d.dot(d);
            let b = o.dot(d);
            let c = o.dot(o) - 1.0;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            let s = disc.sqrt();
            let q = -b - s.copysign(b);
            let (t0, t1) = (q / a, c / q);
            let t = [t0.min(t1), t0.max(t1)].into_iter().find(|&t| t > 1e-9)?;
            let p = o + d * t;
            Some((t as f32, p.as_vec3()))
        }
        Shape::Plane => {
            if d.y == 0.0 {
                return None;
            }
            let t = -o.y / d.y;
            let p = o + d * t;
            (t > 0.0 && p.x.abs() <= 1.0 && p.z.abs() <= 1.0).then_some((t, Vec3::Y))
        }
        Shape::Cube => {
            // Slab method; the entry face gives the normal.
            let mut t_near = f32::NEG_INFINITY;
            let mut t_far = f32::INFINITY;
            let mut axis = 0;
            for k in 0..3 {
                if d[k] == 0.0 {
                    if o[k].abs() > 1.0 {
                        return None;
                    }
                    continue;
                }
                let (a, b) = ((-1.0 - o[k]) / d[k], (1.0 - o[k]) / d[k]);
                let (lo, hi) = (a.min(b), a.max(b));
                if lo > t_near {
                    t_near = lo;
                    axis = k;
                }
                t_far = t_far.min(hi);
            }
            if t_near > t_far || t_near <= 0.0 {
                return None;
            }
            let mut n = Vec3::ZERO;
            n[axis] = -d[axis].signum();
            Some((t_near, n))
        }
    }
}

/// The world-space ray through the centre of pixel (x, y): origin and direction.
pub fn pixel_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let aspect = width as f32 / height as f32;
    let inv = (camera.projection(aspect) * camera.view()).inverse();
    let nx = 2.0 * (x as f32 + 0.5) / width as f32 - 1.0;
    let ny = 1.0 - 2.0 * (y as f32 + 0.5) / height as f32;
    let unproject = |z: f32| {
        let p = inv * glam::Vec4::new(nx, ny, z, 1.0);
        p.xyz() / p.w
    };
    match camera.projection {
        Projection::Perspective { .. } => {
            let far = unproject(1.0);
            (camera.eye, (far - camera.eye).normalize())
        }
        Projection::Orthographic { .. } => {
            let a = unproject(0.0);
            let b = unproject(1.0);
            (a, (b - a).normalize())
        }
    }
}

/// Renders `surfaces` under the scene's camera and lighting at `width × height`.
pub fn render(scene: &Scene, surfaces: &[Surface], width: u32, height: u32) -> Reference {
    let prepared: Vec<(Mat4, Mat3)> = surfaces
        .iter()
        .map(|s| {
            let inv = s.transform.inverse();
            (inv, Mat3::from_mat4(inv).transpose())
        })
        .collect();
    let rows = crate::par::map(height as usize, |y| {
        let mut row = Vec::with_capacity(width as usize);
        for x in 0..width {
            let (o, d) = pixel_ray(&scene.camera, width, height, x, y as u32);
            let mut best: Option<(f32, usize, Vec3)> = None;
            for (k, s) in surfaces.iter().enumerate() {
                let (inv, nmat) = prepared[k];
                let (lo, ld) = (inv.transform_point3(o), inv.transform_vector3(d));
                if let Some((t, n_obj)) = intersect(s.shape, lo, ld) {
                    // `t` is in units of the object-space direction, which is the world t.
                    if best.is_none_or(|(bt, _, _)| t < bt) {
                        best = Some((t, k, (nmat * n_obj).normalize()));
                    }
                }
            }
            row.push(match best {
                Some((t, k, n)) => {
                    let p = o + d * t;
                    let v = scene.camera.view_dir(p);
                    (shade(&surfaces[k].material, &scene.lighting, p, n, v), true)
                }
                None => (scene.background, false),
            });
        }
        row
    });
    let mut pixels = Vec::with_capacity((width * height) as usize);
    let mut coverage = Vec::with_capacity(pixels.capacity());
    for (c, hit) in rows.into_iter().flatten() {
        pixels.push(c);
        coverage.push(hit);
    }
    Reference {
        image: Image {
            width,
            height,
            pixels,
        },
        coverage,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_hits() {
        let (t, n) = intersect(Shape::Sphere, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z).unwrap();
        assert!((t - 4.0).abs() < 1e-6 && n == Vec3::Z);
        let (t, n) = intersect(Shape::Cube, Vec3::new(0.3, 0.2, 5.0), -Vec3::Z).unwrap();
        assert!((t - 4.0).abs() < 1e-6 && n == Vec3::Z);
        let (t, n) = intersect(Shape::Plane, Vec3::new(0.5, 2.0, 0.5), -Vec3::Y).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && n == Vec3::Y);
        assert!(intersect(Shape::Sphere, Vec3::new(2.0, 0.0, 5.0), -Vec3::Z).is_none());
        assert!(intersect(Shape::Plane, Vec3::new(1.5, 2.0, 0.5), -Vec3::Y).is_none());
    }
}
