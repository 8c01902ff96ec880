//! `illume figures`: every sheet renders; regression against small golden sheets; closed-form
//! pixels of the sphere figures; the physics each figure is there to show.
//!
//! Golden images (`tests/golden/fig*.png`, 48-px panels) are regressions only. Tolerance: a
//! channel may differ by at most 3/255 on 99.5 % of the pixels and the mean absolute
//! difference must stay under 0.5/255 — room for a different libm's last-bit `powf`, not for
//! a changed picture. Regenerate after an intended change with
//! `ILLUME_BLESS=1 cargo test --release --test integration figures::`.

use glam::Vec3;
use illume::internals::figures::{self, PanelScene};
use illume::{Frequency, RenderOptions};

use crate::common::Scratch;

/// A closed form of the shading at a unit normal.
type Expected = Box<dyn Fn(Vec3) -> f32>;

fn render(ps: &PanelScene, n: u32) -> illume::Image {
    illume::render(
        &ps.scene,
        &RenderOptions {
            width: n,
            height: n,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The analytic unit-sphere point and normal seen through pixel (x, y) of an n×n sphere panel
/// (orthographic, the sphere fills 90 % of the height), if any.
fn sphere_normal(x: u32, y: u32, n: u32) -> Option<Vec3> {
    let s = 1.0 / 0.9;
    let u = ((x as f32 + 0.5) / n as f32 * 2.0 - 1.0) * s;
    let v = (1.0 - (y as f32 + 0.5) / n as f32 * 2.0) * s;
    let r2 = u * u + v * v;
    (r2 < 0.95 * 0.95).then(|| Vec3::new(u, v, (1.0 - r2).sqrt()))
}

#[test]
fn sphere_figures_match_the_closed_forms_at_every_pixel() {
    let l = figures::sphere_light_dir();
    let n = 96;
    // 16.3: I = Ip·kd·max(N·L, 0); 16.4: I = Ia·ka + Ip·kd·max(N·L, 0), Ia = Ip = 1, kd = 0.4.
    let cases: Vec<(PanelScene, Expected)> = figures::fig16_3()
        .into_iter()
        .zip([0.4f32, 0.55, 0.7, 0.85, 1.0])
        .map(|(p, kd)| {
            (
                p,
                Box::new(move |nn: Vec3| kd * nn.dot(l).max(0.0)) as Expected,
            )
        })
        .chain(
            figures::fig16_4()
                .into_iter()
                .zip([0.0f32, 0.15, 0.3, 0.45, 0.6])
                .map(|(p, ka)| {
                    (
                        p,
                        Box::new(move |nn: Vec3| ka + 0.4 * nn.dot(l).max(0.0)) as Expected,
                    )
                }),
        )
        .collect();
    for (ps, want) in &cases {
        let img = render(ps, n);
        let mut checked = 0;
        for y in 0..n {
            for x in 0..n {
                if let Some(nn) = sphere_normal(x, y, n) {
                    let got = img.get(x, y);
                    let w = want(nn);
                    assert!(
                        (got - Vec3::splat(w)).abs().max_element() < 3e-3,
                        "{} at ({x},{y}): {got:?} vs {w}",
                        ps.label
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 5000);
        // The lit centre: the pixel whose normal is nearest L gets Ip·kd (+ Ia·ka).
        let c = img.get(
            ((l.x / (1.0 / 0.9) + 1.0) / 2.0 * n as f32) as u32,
            ((1.0 - l.y / (1.0 / 0.9)) / 2.0 * n as f32) as u32,
        );
        println!("{}: brightest ≈ {:.4}", ps.label, c.x);
    }
}

#[test]
fn phong_grid_matches_eq_16_14() {
    let l = figures::sphere_light_dir();
    let v = Vec3::Z;
    let n = 96;
    for (ks, row) in [0.1f32, 0.25, 0.5].iter().zip(figures::fig16_10()) {
        for (e, ps) in [3.0f32, 5.0, 10.0, 27.0, 200.0].iter().zip(&row) {
            let img = render(ps, n);
            for y in (0..n).step_by(3) {
                for x in (0..n).step_by(3) {
                    let Some(nn) = sphere_normal(x, y, n) else {
                        continue;
                    };
                    let ndl = nn.dot(l);
                    let spec = if ndl > 0.0 {
                        (2.0 * ndl * nn - l).dot(v).max(0.0).powf(*e)
                    } else {
                        0.0
                    };
                    let want = 0.1 + 0.45 * ndl.max(0.0) + ks * spec;
                    // n = 200 is steep: a 1e-3 normal error moves (R·V)^n by ~0.5 %.
                    let tol = if *e > 100.0 { 2e-2 } else { 4e-3 };
                    let got = img.get(x, y).x;
                    assert!(
                        (got - want).abs() < tol,
                        "{} at ({x},{y}): {got} vs {want}",
                        ps.label
                    );
                }
            }
        }
    }
}

#[test]
fn gouraud_loses_the_cone_that_phong_keeps() {
    // 16.15 (e): the cone's footprint lies inside two big floor triangles.
    let fine = &figures::fig16_15(Frequency::Fragment, 48)[4];
    let coarse = &figures::fig16_15(Frequency::Vertex, 2)[4];
    let (a, b) = (render(fine, 128), render(coarse, 128));
    // Mean absolute difference over the image: the spot disk is where they disagree.
    let diff: f32 = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (*p - *q).abs().max_element())
        .sum::<f32>()
        / a.pixels.len() as f32;
    let lit_fine = a.pixels.iter().filter(|p| p.x > 0.5).count();
    let lit_coarse = b.pixels.iter().filter(|p| p.x > 0.5).count();
    println!("16.15(e): mean |phong − gouraud| = {diff:.4}; pixels > 0.5: phong {lit_fine}, gouraud {lit_coarse}");
    assert!(
        diff > 0.05,
        "the two frequencies should differ visibly, got {diff}"
    );
    assert!(
        lit_fine > 2 * lit_coarse.max(1),
        "per vertex loses the bright disk"
    );
}

#[test]
fn cook_torrance_peak_moves_toward_grazing_and_whitens() {
    let spec = figures::fig16_44(true);
    let n = 160;
    let (a, b) = (
        figures::peak(&render(&spec[0], n)),
        figures::peak(&render(&spec[1], n)),
    );
    println!("16.44 peaks: phong {a:?}, cook-torrance {b:?}");
    // Off-specular peak: farther right (toward the limb, larger incidence).
    assert!(b.pixel.0 > a.pixel.0, "{a:?} {b:?}");
    // Fresnel: blue/red ratio rises toward the light's white at larger incidence.
    assert!(
        b.color.z / b.color.x > a.color.z / a.color.x + 0.02,
        "{a:?} {b:?}"
    );
}

#[test]
fn every_sheet_matches_its_golden_image() {
    let t = Scratch::new("figs");
    let dir = t.path();
    let written = figures::write(dir, None, 48, true).unwrap();
    assert_eq!(written.len(), figures::IDS.len());
    assert!(dir.join("index.html").exists());
    let bless = std::env::var_os("ILLUME_BLESS").is_some();
    for w in &written {
        let name = format!("fig{}.png", w.id);
        let golden = std::path::Path::new("tests/golden").join(&name);
        if bless {
            std::fs::copy(&w.path, &golden).unwrap();
            continue;
        }
        let got = image::open(&w.path).unwrap().to_rgb8();
        let want = image::open(&golden)
            .unwrap_or_else(|e| panic!("{}: {e} (bless with ILLUME_BLESS=1)", golden.display()))
            .to_rgb8();
        assert_eq!(got.dimensions(), want.dimensions(), "{name} changed size");
        let diffs: Vec<u8> = got
            .as_raw()
            .iter()
            .zip(want.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .collect();
        let over = diffs.iter().filter(|&&d| d > 3).count() as f64 / diffs.len() as f64;
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        assert!(
            over <= 0.005 && mean < 0.5,
            "{name}: {:.3} % of channels off by > 3, mean {mean:.3}",
            over * 100.0
        );
    }
}

#[test]
fn unknown_figure_is_an_error() {
    let err =
        figures::write(std::path::Path::new("/tmp/never"), Some("16.99"), 48, true).unwrap_err();
    assert!(err.to_string().contains("16.99"));
}
