//! Supersampling (issue 39, item 2): each pixel is the mean of its N × N samples, against the
//! exact integer coverage reference (tests/common) at N times the resolution.

use glam::Vec3;
use illume::internals::scene::Projection;
use illume::raster::CullMode;
use illume::{Camera, Frequency, Lighting, Material, Mesh, Object, RenderOptions, Renderer, Scene};

use crate::common;

/// A scene whose world units are pixels: an orthographic camera down −Z mapping x ∈ [0, W] to
/// the columns and y ∈ [0, H] to the rows (y down), white unlit triangles on black.
fn scene(tris: &[[[f64; 2]; 3]], w: u32, h: u32) -> Scene {
    let mut mesh = Mesh::default();
    for t in tris {
        let b = mesh.positions.len() as u32;
        for p in t {
            mesh.positions
                .push(Vec3::new(p[0] as f32, p[1] as f32, 0.0));
            mesh.normals.push(Vec3::Z);
        }
        mesh.indices.push([b, b + 1, b + 2]);
    }
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 1.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Orthographic {
                left: 0.0,
                right: w as f32,
                bottom: h as f32,
                top: 0.0,
                near: 0.0,
                far: 2.0,
            },
        },
        lighting: Lighting {
            ambient: Vec3::ZERO,
            lights: vec![],
        },
        background: Vec3::ZERO,
        objects: vec![Object::new("tris", mesh, Material::unlit(Vec3::ONE))],
        cull: CullMode::None,
        shading: Frequency::Fragment,
        size: None,
    }
}

/// Triangles with vertices on the 1/256 grid (so the fixed-point vertices are exact at every
/// sampling factor), not overlapping: a fan of thin slivers and a few larger ones.
fn triangles() -> Vec<[[f64; 2]; 3]> {
    let mut r = common::Lcg(0x55aa);
    (0..6)
        .map(|i| {
            // Each in its own 10-pixel column band, so none overlaps another.
            let x0 = 2.0 + 10.0 * i as f64;
            [
                [r.coord(x0, x0 + 4.0), r.coord(2.0, 10.0)],
                [r.coord(x0 + 4.0, x0 + 9.0), r.coord(2.0, 30.0)],
                [r.coord(x0, x0 + 9.0), r.coord(30.0, 46.0)],
            ]
        })
        .collect()
}

#[test]
fn each_pixel_is_the_fraction_of_its_covered_samples() {
    let (w, h) = (64u32, 48u32);
    let tris = triangles();
    let s = scene(&tris, w, h);
    for n in [1u32, 2, 3, 4] {
        let scaled: Vec<[[f64; 2]; 3]> = tris
            .iter()
            .map(|t| t.map(|p| [p[0] * n as f64, p[1] * n as f64]))
            .collect();
        let counts = common::counts(&scaled, w * n, h * n, CullMode::None);
        let opts = RenderOptions {
            width: w,
            height: h,
            ssaa: n,
            ..Default::default()
        };
        let mut r = Renderer::new(&s, &opts).unwrap();
        r.frame();
        let (img, cov) = (r.image(), r.coverage());
        assert_eq!((img.width, img.height), (w, h));
        let (mut partial, mut checked) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                let mut k = 0;
                for sy in 0..n {
                    for sx in 0..n {
                        let c = counts[((y * n + sy) * w * n + x * n + sx) as usize];
                        assert!(c <= 1, "the triangles do not overlap");
                        k += c;
                    }
                }
                let want = k as f32 / (n * n) as f32;
                let got = img.get(x, y);
                // N = 3: the mean is k · (1/9), within an ulp of k/9.
                assert!(
                    (got - Vec3::splat(want)).abs().max_element() <= 1e-7,
                    "N = {n}, pixel ({x}, {y}): {got} vs {k}/{}",
                    n * n
                );
                assert_eq!(cov[(y * w + x) as usize], k > 0);
                partial += (k > 0 && k < n * n) as u32;
                checked += 1;
            }
        }
        assert_eq!(checked, w * h);
        if n > 1 {
            assert!(partial > 50, "N = {n}: {partial} edge pixels");
        }
    }
}

#[test]
fn supersampling_refuses_bad_factors_before_allocating() {
    let s = scene(&triangles(), 64, 48);
    for (n, w) in [(0, 64), (9, 64), (2, 16384)] {
        let opts = RenderOptions {
            width: w,
            height: 48,
            ssaa: n,
            ..Default::default()
        };
        let e = Renderer::new(&s, &opts).err().expect("refused").to_string();
        assert!(
            e.contains("supersampling must be 1 to 8") || e.contains("limited to 16384"),
            "{n} {w}: {e}"
        );
    }
}
