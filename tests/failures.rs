//! Where shading methods fail, measured against the analytic reference renderer
//! (`illume::reference`), with the remedy shown alongside. Thresholds are stated per test.

use glam::{Mat4, Vec3, Vec4};
use illume::brdf::{CookTorrance, Reflection};
use illume::internals::metrics::{compare, ErrorStats};
use illume::internals::scene::primitives;
use illume::light::{Attenuation, Cone, DirectionalLight, PointLight, SpotLight};
use illume::reference::{self, Shape, Surface};
use illume::Renderer;
use illume::Shader;
use illume::{Camera, Frequency, Light, Lighting, Material, Object, RenderOptions, Scene};

const N: u32 = 128;

fn scene(
    mesh: illume::Mesh,
    shape: Shape,
    transform: Mat4,
    material: Material,
    lights: Vec<Light>,
    camera: Camera,
) -> (Scene, Vec<Surface>) {
    let s = Scene {
        camera,
        lighting: Lighting {
            ambient: Vec3::ONE,
            lights,
        },
        background: Vec3::ZERO,
        objects: vec![Object::new("o", mesh, material.clone()).with_transform(transform)],
        cull: illume::internals::pipeline::CullMode::Back,
        shading: Frequency::Fragment,
        size: None,
    };
    (
        s,
        vec![Surface {
            shape,
            transform,
            material,
        }],
    )
}

fn error(s: &Scene, surf: &[Surface], f: Frequency) -> ErrorStats {
    let r = reference::render(s, surf, N, N);
    let mut ren = Renderer::new(
        s,
        &RenderOptions {
            width: N,
            height: N,
            shading: Some(f),
            ..Default::default()
        },
    )
    .unwrap();
    ren.frame();
    let img = ren.image();
    assert!(
        img.pixels
            .iter()
            .all(|p| p.is_finite() && p.min_element() >= 0.0),
        "non-finite or negative pixels"
    );
    compare(&img, &r.image, Some(&ren.coverage()), Some(&r.coverage))
}

fn above_plane() -> Camera {
    Camera::perspective(Vec3::new(0.0, 2.5, 0.01), Vec3::ZERO, 50.0, 0.1, 10.0)
}

#[test]
fn gouraud_misses_a_highlight_inside_large_triangles() {
    // A plane (exact at any tessellation) of 2 triangles, a point light whose n = 200 highlight
    // lies inside them. Thresholds: per vertex max error > 0.3; per fragment < 2e-3.
    let m = Material::phong(Vec3::splat(0.05), Vec3::splat(0.3), Vec3::splat(0.8), 200.0);
    let light = Light::Point(PointLight {
        position: Vec3::new(0.1, 1.5, 0.2),
        intensity: Vec3::ONE,
        attenuation: Attenuation::None,
    });
    let (s, surf) = scene(
        primitives::plane(1),
        Shape::Plane,
        Mat4::IDENTITY,
        m,
        vec![light],
        above_plane(),
    );
    let g = error(&s, &surf, Frequency::Vertex);
    let p = error(&s, &surf, Frequency::Fragment);
    println!(
        "highlight on a 1-cell plane: gouraud max {:.4} rmse {:.4}; phong max {:.2e}",
        g.max_abs, g.rmse, p.max_abs
    );
    assert!(g.max_abs > 0.3, "{g:?}");
    assert!(p.max_abs < 2e-3, "{p:?}");
    // auto sees the highlight inside the triangle and shades it per fragment.
    let a = error(&s, &surf, Frequency::Auto);
    assert!(a.max_abs < 2e-3, "{a:?}");
}

#[test]
fn gouraud_misses_a_spot_cone_inside_large_triangles() {
    let m = Material {
        model: Reflection::Lambert,
        ..Material::phong(Vec3::splat(0.05), Vec3::splat(0.8), Vec3::ZERO, 1.0)
    };
    let spot = Light::Spot(SpotLight {
        position: Vec3::new(0.0, 2.0, 0.0),
        axis: -Vec3::Y,
        exponent: 2.0,
        intensity: Vec3::ONE,
        attenuation: Attenuation::None,
        cone: Some(Cone {
            half_angle_deg: 18.0,
            soft_edge_deg: 0.0,

            falloff: Default::default(),
        }),
        flaps: None,
    });
    for cells in [1, 2] {
        let (s, surf) = scene(
            primitives::plane(cells),
            Shape::Plane,
            Mat4::IDENTITY,
            m.clone(),
            vec![spot.clone()],
            above_plane(),
        );
        let g = error(&s, &surf, Frequency::Vertex);
        let p = error(&s, &surf, Frequency::Fragment);
        let a = error(&s, &surf, Frequency::Auto);
        // A hard cutoff: a pixel centre a hair's breadth from the edge may fall on the other
        // side in one of the two renderers, so the measure is RMSE and the share of pixels
        // off by more than 1/255 (thresholds: gouraud rmse > 0.05; per fragment < 0.01 and
        // under 1 % of pixels).
        println!("18° cone on a {cells}² plane: gouraud rmse {:.3}; phong rmse {:.2e} ({:.2} % off); auto rmse {:.2e}", g.rmse, p.rmse, 100.0 * p.frac_over_1_255, a.rmse);
        assert!(g.rmse > 0.05, "{g:?}");
        for e in [p, a] {
            assert!(e.rmse < 1e-2 && e.frac_over_1_255 < 0.01, "{e:?}");
        }
    }
}

#[test]
fn faceting_and_mach_bands_shrink_with_tessellation() {
    // Per-vertex against per-fragment error on a sphere, by tessellation: per vertex is always
    // worse, and both converge. Printed as a table (`--nocapture`).
    let m = Material::phong(Vec3::splat(0.1), Vec3::splat(0.6), Vec3::splat(0.3), 20.0);
    let light = Light::Directional(DirectionalLight {
        direction: -Vec3::new(-1.0, 1.0, 1.0).normalize(),
        intensity: Vec3::ONE,
    });
    let cam = Camera::perspective(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 50.0, 0.5, 10.0);
    let mut prev = (f64::MAX, f64::MAX);
    println!("| stacks | flat rmse | gouraud rmse | phong rmse | gouraud/phong |");
    for stacks in [6, 12, 24, 48, 96] {
        let (s, surf) = scene(
            primitives::uv_sphere(stacks, 2 * stacks),
            Shape::Sphere,
            Mat4::IDENTITY,
            m.clone(),
            vec![light.clone()],
            cam,
        );
        let f = error(&s, &surf, Frequency::Face);
        let g = error(&s, &surf, Frequency::Vertex);
        let p = error(&s, &surf, Frequency::Fragment);
        println!(
            "| {stacks} | {:.2e} | {:.2e} | {:.2e} | {:.2} |",
            f.rmse,
            g.rmse,
            p.rmse,
            g.rmse / p.rmse
        );
        assert!(
            f.rmse > g.rmse && g.rmse > p.rmse,
            "flat > gouraud > phong at {stacks}"
        );
        assert!(
            g.rmse < prev.0 && p.rmse < prev.1,
            "errors shrink with tessellation"
        );
        prev = (g.rmse, p.rmse);
    }
    assert!(
        prev.1 < 2e-3,
        "fine per-fragment shading is close to exact: {}",
        prev.1
    );
}

/// Per-fragment Lambert with the interpolated normal used as is (`normalize = false`) or
/// renormalised, to show what skipping the renormalisation costs.
struct Lambert<'a> {
    pos: &'a [Vec3],
    nrm: &'a [Vec3],
    vp: Mat4,
    l: Vec3,
    normalize: bool,
}
impl Shader for Lambert<'_> {
    type Varyings = Vec3;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, Vec3) {
        (
            self.vp * self.pos[i as usize].extend(1.0),
            self.nrm[i as usize],
        )
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, n: &Vec3, _: &()) -> Vec3 {
        let n = if self.normalize { n.normalize() } else { *n };
        Vec3::splat(0.8 * n.dot(self.l).max(0.0))
    }
}

#[test]
fn unnormalised_interpolated_normals_darken_between_vertices() {
    let l = Vec3::new(-1.0, 1.0, 1.0).normalize();
    let cam = Camera::perspective(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 50.0, 0.5, 10.0);
    let mesh = primitives::uv_sphere(8, 16);
    let vp = cam.projection(1.0) * cam.view();
    let m = Material {
        model: Reflection::Lambert,
        ..Material::phong(Vec3::ZERO, Vec3::splat(0.8), Vec3::ZERO, 1.0)
    };
    let light = Light::Directional(DirectionalLight {
        direction: -l,
        intensity: Vec3::ONE,
    });
    let (s, surf) = scene(
        mesh.clone(),
        Shape::Sphere,
        Mat4::IDENTITY,
        m,
        vec![light],
        cam,
    );
    let r = reference::render(&s, &surf, N, N);
    let mut errs = Vec::new();
    let mut images = Vec::new();
    for normalize in [false, true] {
        let mut fb = illume::Framebuffer::new(N, N).unwrap();
        let sh = Lambert {
            pos: &mesh.positions,
            nrm: &mesh.normals,
            vp,
            l,
            normalize,
        };
        illume::raster::draw(
            &mut illume::raster::DrawBuffers::new(),
            &mut fb,
            &sh,
            &illume::raster::DrawCall::new(mesh.positions.len(), &mesh.indices)
                .with_state(Default::default()),
        );
        let img = illume::Image {
            width: N,
            height: N,
            pixels: fb.to_rows(),
        };
        let cov: Vec<bool> = (0..N * N)
            .map(|i| fb.depth_at(i % N, i / N) < 1.0)
            .collect();
        errs.push(compare(&img, &r.image, Some(&cov), Some(&r.coverage)));
        images.push(img);
    }
    // Between vertices |n| = cos(half the angle between the normals) < 1, so the unnormalised
    // image is never brighter and darker by up to 1 − cos(θ/2): for this mesh the widest
    // pair (a quad's diagonal) spans about 32°, i.e. at most ~4 %.
    let mut darkest = 0.0f32;
    for (u, n) in images[0].pixels.iter().zip(&images[1].pixels) {
        assert!(u.x <= n.x + 1e-6, "unnormalised is never brighter");
        if n.x > 0.1 {
            darkest = darkest.max((n.x - u.x) / n.x);
        }
    }
    println!(
        "8×16 sphere, per-fragment Lambert: rmse unnormalised {:.4}, renormalised {:.4}; darkest {:.2} %",
        errs[0].rmse, errs[1].rmse, 100.0 * darkest
    );
    assert!(errs[0].rmse > 1.3 * errs[1].rmse, "{errs:?}");
    assert!(darkest > 0.015 && darkest < 0.05, "{darkest}");
}

#[test]
fn extremes_stay_finite_and_bounded() {
    let cam = Camera::perspective(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 50.0, 0.5, 10.0);
    let light = Light::Directional(DirectionalLight {
        direction: -Vec3::new(1.0, 0.1, -0.2).normalize(),
        intensity: Vec3::ONE,
    });
    let ct = |m: f32| Material {
        ka: Vec3::splat(0.05),
        kd: Vec3::splat(0.2),
        ks: Vec3::ONE,
        model: Reflection::CookTorrance(CookTorrance {
            roughness: m,
            ..CookTorrance::default()
        }),
        two_sided: false,
    };
    let materials = [
        Material::phong(Vec3::splat(0.1), Vec3::splat(0.5), Vec3::splat(0.5), 0.0),
        Material::phong(
            Vec3::splat(0.1),
            Vec3::splat(0.5),
            Vec3::splat(0.5),
            10_000.0,
        ),
        ct(1e-3),
        ct(1.0),
    ];
    for m in materials {
        for f in [
            Frequency::Face,
            Frequency::Vertex,
            Frequency::Fragment,
            Frequency::Auto,
        ] {
            let (s, surf) = scene(
                primitives::uv_sphere(48, 96),
                Shape::Sphere,
                Mat4::IDENTITY,
                m.clone(),
                vec![light.clone()],
                cam,
            );
            let e = error(&s, &surf, f);
            // Grazing light (the terminator faces the viewer): bounded even at m → 0.
            assert!(
                e.max_abs.is_finite() && e.rmse < 0.2,
                "{:?} {f:?}: {e:?}",
                m.model
            );
        }
    }
    // Sub-pixel triangles: a 1024×2048 sphere in a 128² image.
    let (s, surf) = scene(
        primitives::uv_sphere(1024, 2048),
        Shape::Sphere,
        Mat4::IDENTITY,
        materials_phong(),
        vec![light.clone()],
        cam,
    );
    let e = error(&s, &surf, Frequency::Fragment);
    assert!(e.rmse < 5e-3, "sub-pixel triangles: {e:?}");
    // A huge plane crossing the near plane, seen from just above it.
    let cam = Camera::perspective(
        Vec3::new(0.0, 0.3, 0.0),
        Vec3::new(0.0, 0.0, -1.0),
        60.0,
        0.01,
        1e4,
    );
    let big = Mat4::from_scale(Vec3::splat(1000.0));
    let (s, surf) = scene(
        primitives::plane(4),
        Shape::Plane,
        big,
        materials_phong(),
        vec![light],
        cam,
    );
    let e = error(&s, &surf, Frequency::Fragment);
    assert!(
        e.rmse < 1e-2 && e.pixels > (N * N / 3) as u64,
        "huge plane: {e:?}"
    );
}

fn materials_phong() -> Material {
    Material::phong(Vec3::splat(0.1), Vec3::splat(0.5), Vec3::splat(0.4), 30.0)
}
