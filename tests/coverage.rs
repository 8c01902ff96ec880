//! Coverage against independently derived truth: exact integer coverage with the top-left
//! rule for random and tall triangles, shared edges drawn once, fans and closed meshes
//! watertight.

use glam::{Vec3, Vec4};
use illume::raster::{draw, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};

use crate::common;
use common::{counts, reference_covered, Flat, Lcg, COUNT};

/// Draws one triangle and checks every pixel against the exact reference; returns how many
/// pixels it covers.
fn assert_coverage_exact(v: [[f64; 2]; 3], w: u32, h: u32, k: usize) -> u32 {
    let got = counts(&[v], w, h, CullMode::None);
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let want = reference_covered(v, x, y) as u32;
            assert_eq!(
                got[(y * w + x) as usize],
                want,
                "triangle {k} {v:?} pixel ({x},{y})"
            );
            covered += want;
        }
    }
    covered
}

#[test]
fn coverage_matches_exact_reference_for_random_triangles() {
    let (w, h) = (64, 64);
    let mut rng = Lcg(7);
    let mut covered_total = 0;
    for k in 0..600 {
        let mut v = [[0.0; 2]; 3];
        for p in &mut v {
            *p = if k % 2 == 0 {
                [rng.coord(-8.0, 72.0), rng.coord(-8.0, 72.0)]
            } else {
                [rng.lattice(-4.0, 68.0), rng.lattice(-4.0, 68.0)]
            };
        }
        covered_total += assert_coverage_exact(v, w, h, k);
    }
    assert!(
        covered_total > 10_000,
        "the random triangles must cover something"
    );
}

/// Triangles taller than ~2000 px take the rasterizer's i64 edge path (a block row's edge
/// values no longer fit the i32 lanes); both paths must agree with the exact reference.
#[test]
fn coverage_matches_exact_reference_for_tall_triangles() {
    let (w, h) = (40, 3000);
    let mut rng = Lcg(11);
    let mut covered_total = 0;
    for k in 0..24 {
        let tall = k % 3 != 0;
        let v: [[f64; 2]; 3] = std::array::from_fn(|_| {
            // Odd triangles on the half-pixel lattice, so samples fall exactly on edges.
            let c = |rng: &mut Lcg, lo, hi| {
                if k % 2 == 0 {
                    rng.coord(lo, hi)
                } else {
                    rng.lattice(lo, hi)
                }
            };
            let y = if tall {
                c(&mut rng, -200.0, 3200.0)
            } else {
                c(&mut rng, 1400.0, 1500.0)
            };
            [c(&mut rng, -10.0, 50.0), y]
        });
        covered_total += assert_coverage_exact(v, w, h, k);
    }
    assert!(
        covered_total > 100_000,
        "the tall triangles must cover something"
    );
}

#[test]
fn shared_edge_is_drawn_exactly_once() {
    let (w, h) = (64, 64);
    let mut rng = Lcg(11);
    for _ in 0..200 {
        let a = [rng.lattice(0.0, 64.0), rng.lattice(0.0, 64.0)];
        let b = [rng.lattice(0.0, 64.0), rng.lattice(0.0, 64.0)];
        let c = [rng.coord(0.0, 64.0), rng.coord(0.0, 64.0)];
        let d = [rng.coord(0.0, 64.0), rng.coord(0.0, 64.0)];
        // c and d on opposite sides of ab make the pair a (possibly non-convex) quad.
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if side(c) * side(d) >= 0.0 {
            continue;
        }
        let got = counts(&[[a, b, c], [b, a, d]], w, h, CullMode::None);
        for y in 0..h {
            for x in 0..w {
                let want = reference_covered([a, b, c], x, y) as u32
                    + reference_covered([b, a, d], x, y) as u32;
                assert!(want <= 1, "the reference itself must not double-count");
                assert_eq!(got[(y * w + x) as usize], want);
            }
        }
    }
}

#[test]
fn fan_around_a_vertex_covers_each_pixel_once() {
    let (w, h) = (64, 64);
    let c = [32.0, 32.0];
    let n = 17;
    let ring: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let t = i as f64 / n as f64 * std::f64::consts::TAU;
            // Snap to the 1/256 grid so both neighbours see the same vertex.
            let s = |v: f64| (v * 256.0).round() / 256.0;
            [s(32.0 + 27.0 * t.cos()), s(32.0 + 27.0 * t.sin())]
        })
        .collect();
    let tris: Vec<_> = (0..n).map(|i| [c, ring[i], ring[(i + 1) % n]]).collect();
    let got = counts(&tris, w, h, CullMode::None);
    for y in 0..h {
        for x in 0..w {
            let want: u32 = tris
                .iter()
                .map(|&t| reference_covered(t, x, y) as u32)
                .sum();
            assert!(want <= 1);
            assert_eq!(got[(y * w + x) as usize], want, "pixel ({x},{y})");
            let (dx, dy) = (x as f64 + 0.5 - 32.0, y as f64 + 0.5 - 32.0);
            if dx * dx + dy * dy < 24.0 * 24.0 {
                assert_eq!(want, 1, "interior pixel ({x},{y}) must be covered");
            }
        }
    }
}

/// A world-space mesh through a perspective camera, counting fragments.
fn count_mesh(mesh: &illume::Mesh, cull: CullMode, w: u32, h: u32) -> Vec<u32> {
    let cam = illume::Camera::perspective(Vec3::new(0.3, 0.4, 3.0), Vec3::ZERO, 45.0, 0.1, 10.0);
    let vp = cam.projection(w as f32 / h as f32) * cam.view();
    let clip: Vec<Vec4> = mesh.positions.iter().map(|p| vp * p.extend(1.0)).collect();
    let mut fb = Framebuffer::new(w, h).unwrap();
    let s = Flat {
        clip: &clip,
        value: Vec3::ONE,
    };
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &s,
        &DrawCall::new(clip.len(), &mesh.indices).with_state(RasterState { cull, ..COUNT }),
    );
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| fb.pixel(x, y).x as u32)
        .collect()
}

#[test]
fn closed_mesh_is_watertight() {
    // A closed convex mesh: every pixel inside its silhouette is covered exactly once by the
    // front faces and once by the back faces; nothing is covered twice from one side.
    for mesh in [
        illume::internals::scene::primitives::uv_sphere(24, 48),
        illume::internals::scene::primitives::cube(),
    ] {
        let both = count_mesh(&mesh, CullMode::None, 200, 150);
        let front = count_mesh(&mesh, CullMode::Back, 200, 150);
        let back = count_mesh(&mesh, CullMode::Front, 200, 150);
        let inside = front.iter().filter(|&&c| c == 1).count();
        assert!(inside > 2000);
        for i in 0..both.len() {
            assert!(front[i] <= 1 && back[i] <= 1, "pixel {i} drawn twice");
            assert_eq!(
                front[i], back[i],
                "pixel {i}: front and back silhouettes differ"
            );
            assert_eq!(both[i], front[i] + back[i]);
        }
    }
}
