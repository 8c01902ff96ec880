//! Closed forms at chosen pixels of rendered images: every light and model of the lecture,
//! checked against values derived by hand from the equations (not from the program's output).
//!
//! The camera is orthographic and looks straight down at the plane y = 0 with one world unit
//! per pixel: pixel (px, py) shows the world point (px − 31.5, 0, py − 31.5), so every
//! expected value can be computed from the geometry alone. Run with `--nocapture` to print
//! the expected/rendered table quoted in the issue notes.

use glam::{Mat4, Vec3};
use illume::brdf::{CookTorrance, Fresnel, Reflection};
use illume::internals::scene::{primitives, Projection};
use illume::light::{
    AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, FlapFrame, Flaps, PointLight,
    SpotLight,
};
use illume::{Camera, Frequency, Image, Light, Lighting, Material, Object, RenderOptions, Scene};

const N: u32 = 64;

fn world(px: u32, py: u32) -> Vec3 {
    Vec3::new(px as f32 - 31.5, 0.0, py as f32 - 31.5)
}

fn render(material: Material, lighting: Lighting, freq: Frequency, tess: u32) -> Image {
    let plane = Object::new("plane", primitives::plane(tess), material)
        .with_transform(Mat4::from_scale(Vec3::splat(40.0)));
    let scene = Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 10.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::new(0.0, 0.0, -1.0),
            projection: Projection::Orthographic {
                left: -32.0,
                right: 32.0,
                bottom: -32.0,
                top: 32.0,
                near: 0.0,
                far: 20.0,
            },
        },
        lighting,
        background: Vec3::ZERO,
        objects: vec![plane],
        cull: illume::internals::pipeline::CullMode::Back,
        shading: freq,
        size: None,
    };
    illume::render(
        &scene,
        &RenderOptions {
            width: N,
            height: N,
            ..Default::default()
        },
    )
    .unwrap()
}

fn report(what: &str, px: u32, py: u32, want: Vec3, got: Vec3, tol: f32) {
    println!(
        "| {what} | ({px},{py}) | {:.5} {:.5} {:.5} | {:.5} {:.5} {:.5} |",
        want.x, want.y, want.z, got.x, got.y, got.z
    );
    assert!(
        (want - got).abs().max_element() <= tol,
        "{what} at ({px},{py}): want {want:?}, got {got:?}"
    );
}

fn phong(ka: Vec3, kd: Vec3, ks: Vec3, n: f32) -> Material {
    Material::phong(ka, kd, ks, n)
}

#[test]
fn light_and_viewer_along_the_normal_gives_ia_ka_plus_ip_kd_plus_ks() {
    // N = L = V = +Y, so N·L = R·V = 1 and I = Ia·ka + Ip·(kd + ks), per RGB channel.
    let (ia, ip) = (Vec3::new(0.5, 0.6, 0.7), Vec3::new(0.8, 0.9, 1.0));
    let (ka, kd, ks) = (
        Vec3::new(0.1, 0.2, 0.05),
        Vec3::new(0.3, 0.2, 0.4),
        Vec3::new(0.25, 0.1, 0.3),
    );
    let lighting = Lighting {
        ambient: ia,
        lights: vec![Light::Directional(DirectionalLight {
            direction: -Vec3::Y,
            intensity: ip,
        })],
    };
    let want = ia * ka + ip * (kd + ks);
    for f in Frequency::ALL {
        let img = render(phong(ka, kd, ks, 27.0), lighting.clone(), f, 2);
        for (px, py) in [(32, 32), (5, 60), (63, 0)] {
            report(
                &format!("Phong N=L=V, {}", f.name()),
                px,
                py,
                want,
                img.get(px, py),
                1e-6,
            );
        }
    }
}

fn spot(p: f32, cone: Option<Cone>, flaps: Option<Flaps>) -> SpotLight {
    SpotLight {
        position: Vec3::new(0.0, 10.0, 0.0),
        axis: -Vec3::Y,
        exponent: p,
        intensity: Vec3::new(1.0, 0.8, 0.6),
        attenuation: Attenuation::None,
        cone,
        flaps,
    }
}

/// Warn (Foley eq. 16.14's light term): Ip·cos^p γ·kd·(N·L) with cos γ = N·L = h/d here.
fn warn_expected(s: &SpotLight, ia: Vec3, ka: Vec3, kd: Vec3, q: Vec3) -> Vec3 {
    let d = (s.position - q).length() as f64;
    let c = (s.position.y as f64) / d;
    ia * ka + s.intensity * kd * (c.powf(s.exponent as f64) * c) as f32
}

#[test]
fn warn_spot_falloff_cone_and_flaps() {
    let (ia, ka, kd) = (Vec3::splat(0.2), Vec3::splat(0.1), Vec3::new(0.9, 0.7, 0.5));
    let m = Material {
        model: Reflection::Lambert,
        ..phong(ka, kd, Vec3::ZERO, 1.0)
    };
    for p in [0.0, 1.0, 4.0, 32.0] {
        let s = spot(p, None, None);
        let img = render(
            m.clone(),
            Lighting {
                ambient: ia,
                lights: vec![Light::Spot(s.clone())],
            },
            Frequency::Fragment,
            1,
        );
        for (px, py) in [(32, 32), (40, 30), (50, 50), (10, 55)] {
            let want = warn_expected(&s, ia, ka, kd, world(px, py));
            report(&format!("Warn p={p}"), px, py, want, img.get(px, py), 2e-5);
        }
    }

    // Cone δ = 18°: zero beyond, the Warn value within (the light is at height 10).
    let s = spot(
        4.0,
        Some(Cone {
            half_angle_deg: 18.0,
            soft_edge_deg: 0.0,

            falloff: Default::default(),
        }),
        None,
    );
    let img = render(
        m.clone(),
        Lighting {
            ambient: ia,
            lights: vec![Light::Spot(s.clone())],
        },
        Frequency::Fragment,
        1,
    );
    let (mut inside, mut outside) = (0, 0);
    for py in 0..N {
        for px in 0..N {
            let q = world(px, py);
            let angle = (q.x.hypot(q.z) / 10.0).atan().to_degrees();
            let got = img.get(px, py);
            if angle < 17.8 {
                assert!((got - warn_expected(&s, ia, ka, kd, q)).abs().max_element() < 2e-5);
                inside += 1;
            } else if angle > 18.2 {
                assert_eq!(got, ia * ka, "outside the cone at ({px},{py}), {angle}°");
                outside += 1;
            }
        }
    }
    assert!(
        inside > 20 && outside > 1000,
        "{inside} inside, {outside} outside"
    );
    // Just inside / just outside along +x: tan 18° · 10 = 3.249.
    report(
        "cone 18°, 17.2° off axis",
        34,
        31,
        warn_expected(&s, ia, ka, kd, world(34, 31)),
        img.get(34, 31),
        2e-5,
    );
    report(
        "cone 18°, 19.3° off axis",
        35,
        31,
        ia * ka,
        img.get(35, 31),
        0.0,
    );

    // Flaps: x in [−5, 5], z in [−3, 8] (world frame).
    let flaps = Flaps {
        x: Some([-5.0, 5.0]),
        y: None,
        z: Some([-3.0, 8.0]),
        frame: FlapFrame::World,
    };
    let s = spot(2.0, None, Some(flaps));
    let img = render(
        m,
        Lighting {
            ambient: ia,
            lights: vec![Light::Spot(s.clone())],
        },
        Frequency::Fragment,
        1,
    );
    for py in 0..N {
        for px in 0..N {
            let q = world(px, py);
            let within = (-5.0..=5.0).contains(&q.x) && (-3.0..=8.0).contains(&q.z);
            let want = if within {
                warn_expected(&s, ia, ka, kd, q)
            } else {
                ia * ka
            };
            assert!(
                (img.get(px, py) - want).abs().max_element() < 2e-5,
                "flaps at ({px},{py})"
            );
        }
    }
    report(
        "flaps, x = 4.5 inside",
        36,
        32,
        warn_expected(&s, ia, ka, kd, world(36, 32)),
        img.get(36, 32),
        2e-5,
    );
    report(
        "flaps, x = 5.5 outside",
        37,
        32,
        ia * ka,
        img.get(37, 32),
        0.0,
    );
}

#[test]
fn point_light_attenuation_at_known_distances() {
    let (ka, kd) = (Vec3::ZERO, Vec3::splat(0.8));
    let m = Material {
        model: Reflection::Lambert,
        ..phong(ka, kd, Vec3::ZERO, 1.0)
    };
    let h = 6.0f32;
    for (att, f) in [
        (
            Attenuation::Polynomial {
                c1: 1.0,
                c2: 0.1,
                c3: 0.02,
            },
            &(|d: f32| (1.0 / (1.0 + 0.1 * d + 0.02 * d * d)).min(1.0)) as &dyn Fn(f32) -> f32,
        ),
        (Attenuation::InverseSquare, &|d: f32| 1.0 / (d * d)),
        // KHR_lights_punctual's window: 1/d² · clamp(1 − (d/r)⁴, 0, 1)², here r = 7.
        (Attenuation::Windowed { range: 7.0 }, &|d: f32| {
            let w = (1.0 - (d / 7.0).powi(4)).clamp(0.0, 1.0);
            w * w / (d * d)
        }),
    ] {
        let light = PointLight {
            position: Vec3::new(0.0, h, 0.0),
            intensity: Vec3::splat(20.0),
            attenuation: att,
        };
        let img = render(
            m.clone(),
            Lighting {
                ambient: Vec3::ZERO,
                lights: vec![Light::Point(light)],
            },
            Frequency::Fragment,
            1,
        );
        for (px, py) in [(32, 32), (40, 32), (60, 10)] {
            let q = world(px, py);
            let d = (Vec3::new(0.0, h, 0.0) - q).length();
            let want = Vec3::splat(20.0) * kd * (h / d) * f(d);
            report(
                &format!("point {att:?} d={d:.2}"),
                px,
                py,
                want,
                img.get(px, py),
                2e-5 * want.max_element().max(1.0),
            );
        }
    }
}

#[test]
fn square_area_light_on_its_axis_matches_the_form_factor() {
    // A square of half-side s at height h, centred above the point: the projected solid angle
    // is Φ = 4·(X/√(1+X²))·atan(X/√(1+X²)), X = s/h (four corner rectangles of the classic
    // differential-area-to-rectangle form factor, times π). Diffuse = kd·radiance·Φ.
    let (s, h) = (3.0f32, 5.0f32);
    let shape = AreaShape::Rect {
        // Centred over (0.5, 0, 0.5), the point pixel (32, 32) shows.
        corner: Vec3::new(0.5 - s, h, 0.5 - s),
        // edge_u × edge_v = −Y: the emitter faces down, toward the plane.
        edge_u: Vec3::new(2.0 * s, 0.0, 0.0),
        edge_v: Vec3::new(0.0, 0.0, 2.0 * s),
    };
    let light = AreaLight {
        shape,
        radiance: Vec3::splat(0.5),
        samples: 16,
        two_sided: false,
    };
    let kd = Vec3::new(0.9, 0.6, 0.3);
    let m = Material {
        model: Reflection::Lambert,
        ..phong(Vec3::ZERO, kd, Vec3::ZERO, 1.0)
    };
    let img = render(
        m,
        Lighting {
            ambient: Vec3::ZERO,
            lights: vec![Light::Area(light)],
        },
        Frequency::Fragment,
        1,
    );
    let x = (s / h) as f64;
    let r = x / (1.0 + x * x).sqrt();
    let phi = (4.0 * r * r.atan()) as f32;
    let want = kd * 0.5 * phi;
    report(
        "area square, on its axis",
        32,
        32,
        want,
        img.get(32, 32),
        1e-5,
    );
    // The light must face down; one-sided, so a plane above it sees nothing: Φ ≤ π.
    assert!(phi < std::f32::consts::PI);
}

#[test]
fn one_and_two_sided_lighting() {
    // The light shines from below the plane (L·N < 0): one-sided gives ambient only,
    // two-sided gives abs(N·L) = 1.
    let (ia, ka, kd) = (Vec3::splat(0.5), Vec3::splat(0.1), Vec3::new(0.6, 0.5, 0.4));
    let lighting = Lighting {
        ambient: ia,
        lights: vec![Light::Directional(DirectionalLight {
            direction: Vec3::Y,
            intensity: Vec3::ONE,
        })],
    };
    let one = Material {
        model: Reflection::Lambert,
        ..phong(ka, kd, Vec3::ZERO, 1.0)
    };
    let two = Material {
        two_sided: true,
        ..one.clone()
    };
    let a = render(one, lighting.clone(), Frequency::Fragment, 1);
    let b = render(two, lighting, Frequency::Fragment, 1);
    report(
        "one-sided, light below",
        20,
        20,
        ia * ka,
        a.get(20, 20),
        1e-6,
    );
    report(
        "two-sided, light below",
        20,
        20,
        ia * ka + kd,
        b.get(20, 20),
        1e-6,
    );
}

#[test]
fn cook_torrance_at_normal_incidence() {
    // N = L = V: α = 0, so D = 1/(π m²) (normalised Beckmann), G = 1, F = F(0) =
    // ((η−1)/(η+1))² = 0.04 for η = 1.5, and ρs = F·D·G/(π (N·V)(N·L)) = 0.04/(π² m²).
    let m = 0.4f32;
    let ct = CookTorrance {
        roughness: m,
        fresnel: Fresnel::Dielectric { ior: 1.5 },
        ..CookTorrance::default()
    };
    let (ka, kd, ks) = (Vec3::splat(0.1), Vec3::splat(0.3), Vec3::splat(0.8));
    let mat = Material {
        ka,
        kd,
        ks,
        model: Reflection::CookTorrance(ct),
        two_sided: false,
    };
    let lighting = Lighting {
        ambient: Vec3::ONE,
        lights: vec![Light::Directional(DirectionalLight {
            direction: -Vec3::Y,
            intensity: Vec3::ONE,
        })],
    };
    let img = render(mat, lighting, Frequency::Fragment, 1);
    let pi = std::f32::consts::PI;
    let want = ka + kd + ks * 0.04 / (pi * pi * m * m);
    report(
        "Cook-Torrance N=L=V, m=0.4, n=1.5",
        30,
        30,
        want,
        img.get(30, 30),
        1e-5,
    );
}

#[test]
fn gouraud_loses_a_spot_light_inside_a_large_triangle() {
    // The lecture's point about frequencies: a narrow cone (δ = 10°) whose footprint falls
    // inside the two triangles of a coarse plane. Per vertex the corners are all outside the
    // cone, so Gouraud sees only ambient; per fragment gets the spot exactly.
    let (ia, ka, kd) = (Vec3::splat(0.2), Vec3::splat(0.1), Vec3::splat(0.8));
    let m = Material {
        model: Reflection::Lambert,
        ..phong(ka, kd, Vec3::ZERO, 1.0)
    };
    let s = spot(
        1.0,
        Some(Cone {
            half_angle_deg: 10.0,
            soft_edge_deg: 0.0,

            falloff: Default::default(),
        }),
        None,
    );
    let lighting = Lighting {
        ambient: ia,
        lights: vec![Light::Spot(s.clone())],
    };
    let g = render(m.clone(), lighting.clone(), Frequency::Vertex, 1);
    let p = render(m, lighting, Frequency::Fragment, 1);
    report(
        "spot δ=10° centre, gouraud (lost)",
        32,
        32,
        ia * ka,
        g.get(32, 32),
        1e-6,
    );
    report(
        "spot δ=10° centre, phong",
        32,
        32,
        warn_expected(&s, ia, ka, kd, world(32, 32)),
        p.get(32, 32),
        2e-5,
    );
}
