//! Texture maps, generated normals, exposure and float outputs (issue 38), against closed
//! forms and ray-cast geometry computed here, not against the renderer's own output.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use illume::internals::scene::obj::{load_obj_file, load_obj_file_with, ObjOptions};
use illume::texture::{Encoding, MapOptions, Texture, TextureMap, Textures, Wrap};
use illume::{
    primitives, Camera, CullMode, Frequency, Lighting, Material, Object, RenderOptions, Renderer,
    Scene,
};

use crate::common::Scratch;

fn scene_of(objects: Vec<Object>, camera: Camera) -> Scene {
    Scene {
        camera,
        lighting: Lighting {
            ambient: Vec3::ONE,
            lights: vec![],
        },
        background: Vec3::ZERO,
        objects,
        cull: CullMode::None,
        shading: Frequency::Fragment,
        size: None,
    }
}

fn render(scene: &Scene, w: u32, h: u32, f: Frequency) -> (illume::Image, Vec<bool>) {
    let opts = RenderOptions {
        width: w,
        height: h,
        shading: Some(f),
        ..Default::default()
    };
    let mut r = Renderer::new(scene, &opts).unwrap();
    r.frame();
    (r.image(), r.coverage())
}

/// An unlit plane under a one-texel map: every covered pixel is kd × the texel (sRGB code 188
/// is linear 0.502886, IEC 61966-2-1), bit for bit, at every frequency — the map multiplies
/// the coefficient, and per-vertex and per-face shading scale their interpolated terms by it.
#[test]
fn a_map_multiplies_the_coefficient_at_every_frequency() {
    let texel = Texture::from_rgba8(1, 1, &[188, 255, 0, 255], Encoding::Srgb).unwrap();
    let want_texel = Vec3::new(0.502_886, 1.0, 0.0);
    assert!(
        (texel.texel(0, 0, 0).truncate() - want_texel)
            .abs()
            .max_element()
            < 1e-5
    );
    let kd = Vec3::new(0.5, 1.0, 0.25);
    let mut plane = Object::new("plane", primitives::plane(4), Material::unlit(kd));
    plane.textures.kd = Some(TextureMap::new(texel.clone()));
    let cam = Camera::perspective(Vec3::new(0.0, 2.0, 2.5), Vec3::ZERO, 50.0, 0.1, 20.0);
    let scene = scene_of(vec![plane], cam);
    let want = kd * texel.texel(0, 0, 0).truncate();
    for f in [Frequency::Fragment, Frequency::Vertex, Frequency::Face] {
        let (img, cov) = render(&scene, 64, 48, f);
        let covered = cov.iter().filter(|&&c| c).count();
        assert!(covered > 500, "{f:?}: {covered} pixels");
        // Per fragment the product itself; interpolated terms to rounding.
        let tol = if f == Frequency::Fragment { 0.0 } else { 2e-7 };
        for (p, _) in img.pixels.iter().zip(&cov).filter(|(_, &c)| c) {
            assert!(
                (*p - want).abs().max_element() <= tol,
                "{f:?}: {p} vs {want}"
            );
        }
    }
}

/// The ray through pixel position (px, py) of a perspective camera, built here from the
/// camera's definition (eye, target, up, vertical field of view), not from its matrices.
fn ray(eye: Vec3, target: Vec3, fov_deg: f32, w: u32, h: u32, px: f64, py: f64) -> Vec3 {
    let fwd = (target - eye).normalize();
    let right = fwd.cross(Vec3::Y).normalize();
    let up = right.cross(fwd);
    let t = (fov_deg.to_radians() / 2.0).tan();
    let a = w as f32 / h as f32;
    let x = (2.0 * px / w as f64 - 1.0) as f32 * t * a;
    let y = (1.0 - 2.0 * py / h as f64) as f32 * t;
    (fwd + right * x + up * y).normalize()
}

/// A floor seen at a grazing angle under a 2 × 2 black-and-white checker repeated 512 times
/// (`-s 512`): every level above 0 of its pyramid is uniform 0.5, so a pixel whose footprint
/// is at least two texels (λ ≥ 1, computed here by ray casting the pixel's neighbours) must
/// read exactly 0.5 — it would show the checker if the level were too fine — and pixels near
/// the camera (λ < 0, magnified) show the checker's full contrast.
#[test]
fn the_mip_level_follows_the_pixel_footprint() {
    let checker = Texture::from_linear(
        2,
        2,
        vec![
            Vec4::new(0.0, 0.0, 0.0, 1.0),
            Vec4::ONE,
            Vec4::ONE,
            Vec4::new(0.0, 0.0, 0.0, 1.0),
        ],
    )
    .unwrap();
    assert_eq!(checker.texel(1, 0, 0), Vec4::new(0.5, 0.5, 0.5, 1.0));
    let half = 20.0;
    let repeats = 512.0;
    let mut floor = Object::new("floor", primitives::plane(1), Material::unlit(Vec3::ONE))
        .with_transform(Mat4::from_scale(Vec3::splat(half)));
    floor.textures.kd = Some(TextureMap {
        texture: Arc::new(checker),
        options: MapOptions {
            scale: Vec2::splat(repeats),
            ..Default::default()
        },
    });
    let (eye, target, fov) = (Vec3::new(0.0, 1.0, 19.0), Vec3::new(0.0, 0.0, 9.0), 60.0);
    let scene = scene_of(
        vec![floor],
        Camera::perspective(eye, target, fov, 0.05, 100.0),
    );
    let (w, h) = (160, 120);
    let (img, cov) = render(&scene, w, h, Frequency::Fragment);
    // Texel coordinates of the floor point seen through (px, py): uv = (x + 20, z + 20)/40
    // (the plane's uv, flipped in v by the image convention, which does not change lengths),
    // times 512 repeats of 2 texels.
    let texels = |px: f64, py: f64| {
        let d = ray(eye, target, fov, w, h, px, py);
        let p = eye + d * (-eye.y / d.y);
        (Vec2::new(p.x, p.z) + half) / (2.0 * half) * repeats * 2.0
    };
    let (mut coarse, mut fine_min, mut fine_max) = (0, f32::MAX, f32::MIN);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
            if !cov[i] || ray(eye, target, fov, w, h, cx, cy - 1.0).y >= -1e-3 {
                continue; // background, or a row next to the horizon
            }
            let dx = (texels(cx + 0.5, cy) - texels(cx - 0.5, cy)).length();
            let dy = (texels(cx, cy + 0.5) - texels(cx, cy - 0.5)).length();
            let lod = dx.max(dy).log2();
            let v = img.pixels[i].x;
            if lod >= 1.25 {
                assert!((v - 0.5).abs() < 1e-5, "pixel ({x}, {y}) at λ = {lod}: {v}");
                coarse += 1;
            } else if lod < -0.5 {
                fine_min = fine_min.min(v);
                fine_max = fine_max.max(v);
            }
        }
    }
    assert!(coarse > 500, "{coarse} pixels at λ ≥ 1.25");
    assert!(
        fine_max - fine_min > 0.9,
        "near the camera: {fine_min} .. {fine_max}"
    );
}

/// Clamp against repeat at the scene level: a map with `-clamp on` shifted by `-o 0.5` reads
/// its right column over the right half of the plane; repeat wraps to the left column.
#[test]
fn clamp_and_repeat_wrap_the_offset_coordinates() {
    let two = Texture::from_linear(
        2,
        1,
        vec![Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 1.0, 1.0)],
    )
    .unwrap();
    let cam = Camera::perspective(Vec3::new(0.0, 3.0, 0.01), Vec3::ZERO, 40.0, 0.1, 20.0);
    let pixel = |wrap: Wrap, x: u32| {
        let mut plane = Object::new("plane", primitives::plane(2), Material::unlit(Vec3::ONE));
        plane.textures.kd = Some(TextureMap {
            texture: Arc::new(two.clone()),
            options: MapOptions {
                offset: Vec2::new(0.5, 0.0),
                wrap,
                ..Default::default()
            },
        });
        let (img, cov) = render(&scene_of(vec![plane], cam), 100, 100, Frequency::Fragment);
        assert!(cov[(50 * 100 + x) as usize]);
        img.get(x, 50)
    };
    // Seen from above, x = 80 is at u ≈ 0.85, + 0.5 = 1.35: clamped → blue; repeated → 0.35,
    // between the texel centres 0.25 (red) and 0.75 (blue), mostly red.
    assert_eq!(pixel(Wrap::Clamp, 80), Vec3::new(0.0, 0.0, 1.0));
    let r = pixel(Wrap::Repeat, 80);
    assert!(
        r.x > 0.5 && r.z < 0.5 && (r.x + r.z - 1.0).abs() < 1e-5,
        "{r}"
    );
}

/// The acceptance scene: the spot cow at 800 × 600 in the common scene is textured
/// (its dark patches show) and not saturated (under 1 % pure white).
#[test]
fn the_spot_cow_is_textured_and_not_saturated() {
    let scene = Scene::load(Path::new("models/spot/spot_textured.obj")).unwrap();
    assert!(scene.objects[0].textures.kd.is_some());
    let (img, cov) = render(&scene, 800, 600, Frequency::Fragment);
    let rgb = img.to_rgb8(false);
    let covered: Vec<usize> = (0..cov.len()).filter(|&i| cov[i]).collect();
    let white = covered
        .iter()
        .filter(|&&i| rgb[3 * i..3 * i + 3] == [255, 255, 255])
        .count();
    let dark = covered
        .iter()
        .filter(|&&i| rgb[3 * i..3 * i + 3].iter().all(|&c| c < 80))
        .count();
    let n = covered.len() as f64;
    assert!(n > 50_000.0, "{n} pixels");
    assert!(
        (white as f64) < 0.01 * n,
        "{white} of {n} pixels pure white"
    );
    assert!(
        (dark as f64) > 0.05 * n,
        "{dark} of {n} pixels dark: the texture's patches"
    );
}

/// Welded normals: in the Utah teapot, every pair of vertices at the same position (its
/// patches duplicate their borders) gets the same normal, so patch borders show no seam; a
/// cube written without normals keeps its 90° edges (each corner's normal is its face's).
#[test]
fn generated_normals_weld_by_position_and_keep_creases() {
    let teapot = &load_obj_file(Path::new("models/teapot/teapot.obj"), false).unwrap()[0].mesh;
    // Vertices at one position whose normals differ by more than 1° (a visible seam), and
    // how many such positions there are.
    let seams = |m: &illume::Mesh| {
        let mut by_position = std::collections::HashMap::<_, Vec<Vec3>>::new();
        for (p, n) in m.positions.iter().zip(&m.normals) {
            by_position
                .entry(p.to_array().map(f32::to_bits))
                .or_default()
                .push(*n);
        }
        let shared = by_position.values().filter(|v| v.len() > 1).count();
        let split = by_position
            .values()
            .filter(|v| {
                v.iter()
                    .any(|n| n.dot(v[0]).clamp(-1.0, 1.0).acos().to_degrees() > 1.0)
            })
            .count();
        (shared, split)
    };
    let (shared, welded) = seams(teapot);
    let mut per_index = illume::Mesh::clone(teapot);
    per_index.compute_smooth_normals();
    let (_, old) = seams(&per_index);
    // Averaged per index (the old way), most shared positions split; welded, only those on
    // a crease sharper than 60° (the rim, the spout's tip, the lid's edge) may.
    assert!(shared > 100, "{shared} shared positions");
    assert!(
        old * 2 > shared,
        "per index: {old} of {shared} positions split"
    );
    assert!(
        welded * 20 < shared,
        "welded: {welded} of {shared} positions split (per index {old})"
    );

    let t = Scratch::new("crease");
    let mut obj = String::new();
    for z in [-1, 1] {
        for y in [-1, 1] {
            for x in [-1, 1] {
                obj += &format!("v {x} {y} {z}\n");
            }
        }
    }
    // Vertex k = x + 2y + 4z (0/1 per axis); six faces, counter-clockwise from outside.
    obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    std::fs::write(t.file("cube.obj"), obj).unwrap();
    for (crease, sharp) in [(60.0, true), (180.0, false)] {
        let opts = ObjOptions {
            crease_deg: crease,
            ..Default::default()
        };
        let cube = &load_obj_file_with(&t.file("cube.obj"), &opts).unwrap()[0].mesh;
        for tri in &cube.indices {
            let [a, b, c] = tri.map(|i| cube.positions[i as usize]);
            let face = (b - a).cross(c - a).normalize();
            for &i in tri {
                let n = cube.normals[i as usize];
                if sharp {
                    assert!((n - face).length() < 1e-6, "crease 60: {n} on face {face}");
                } else {
                    // Fully smooth: one normal per corner, pointing out of the corner's
                    // octant (an area-weighted mix of its three faces, not one of them).
                    let p = cube.positions[i as usize];
                    assert!((n * p).min_element() > 0.1, "crease 180: {n} at {p}");
                }
            }
        }
        assert_eq!(cube.positions.len(), if sharp { 24 } else { 8 });
    }
}

/// An EXR written by the CLI holds the library's linear values bit for bit, and
/// `--exposure 1` doubles the linear values of a PNG written with `--linear`.
#[test]
fn exr_output_and_exposure_through_the_cli() {
    let t = Scratch::new("exr");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_illume"))
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let exr = t.file("spot.exr");
    run(&[
        "render",
        "models/spot/spot_textured.obj",
        "--size",
        "120x90",
        "-o",
        exr.to_str().unwrap(),
    ]);
    let (back, float) = illume::Image::load(&exr).unwrap();
    assert!(float);
    let scene = Scene::load(Path::new("models/spot/spot_textured.obj")).unwrap();
    let opts = RenderOptions {
        width: 120,
        height: 90,
        ..Default::default()
    };
    let want = illume::render(&scene, &opts).unwrap();
    assert_eq!(back.pixels.len(), want.pixels.len());
    for (a, b) in back.pixels.iter().zip(&want.pixels) {
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits)
        );
    }
    // Exposure: a dim material (kd 0.2) so that doubling stays below 1.
    let dim = t.file("dim.toml");
    std::fs::write(
        &dim,
        "[[object]]\nprimitive = \"sphere\"\nmaterial = { kd = 0.2, ka = 0.05, ks = 0.1 }\n",
    )
    .unwrap();
    let (a, b) = (t.file("a.png"), t.file("b.png"));
    for (p, ev) in [(&a, "0"), (&b, "1")] {
        run(&[
            "render",
            dim.to_str().unwrap(),
            "--size",
            "64x48",
            "--linear",
            "--exposure",
            ev,
            "-o",
            p.to_str().unwrap(),
        ]);
    }
    let (a, b) = (
        image::open(&a).unwrap().to_rgb8(),
        image::open(&b).unwrap().to_rgb8(),
    );
    let mut checked = 0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        for k in 0..3 {
            if p.0[k] > 20 && p.0[k] < 120 {
                // Each code is round(255 c): doubling c gives 2·code ± 1.
                assert!(
                    (q.0[k] as i32 - 2 * p.0[k] as i32).abs() <= 1,
                    "{} → {}",
                    p.0[k],
                    q.0[k]
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "{checked} channels checked");
}

/// Bad maps: each a one-line error naming the MTL file, its line and the image; nothing
/// panics. Texture coordinates that are NaN are refused with the OBJ line.
#[test]
fn bad_maps_are_clear_errors() {
    let t = Scratch::new("badmaps");
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n";
    std::fs::write(t.file("m.obj"), obj).unwrap();
    let check = |mtl: &str, needle: &str| {
        std::fs::write(t.file("m.mtl"), mtl).unwrap();
        let e = load_obj_file(&t.file("m.obj"), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{e:?} lacks {needle:?}");
        assert_eq!(e.lines().count(), 1, "{e}");
    };
    check(
        "newmtl a\nKd 1 1 1\nmap_Kd missing.png\n",
        "m.mtl:3: map_Kd missing.png: cannot read the image",
    );
    std::fs::write(t.file("text.png"), "just text\n").unwrap();
    check(
        "newmtl a\n\nmap_Kd text.png\n",
        "m.mtl:3: map_Kd text.png: text.png: not an image file",
    );
    check(
        "newmtl a\nmap_Ks -clamp maybe x.png\n",
        "m.mtl:2: map_Ks -clamp maybe x.png: -clamp: expected on or off",
    );
    // 1 × 65536: refused from the header, before decoding.
    let tall = image::RgbImage::new(1, 65536);
    tall.save(t.file("tall.png")).unwrap();
    check(
        "newmtl a\nmap_Kd tall.png\n",
        "1x65536: above the 16384 texel limit",
    );
    // A map on a material that is not used, and an image that is fine.
    image::RgbImage::from_pixel(2, 2, image::Rgb([10, 20, 30]))
        .save(t.file("ok.png"))
        .unwrap();
    std::fs::write(t.file("m.mtl"), "newmtl a\nmap_Kd -s 2 2 ok.png\n").unwrap();
    let o = load_obj_file(&t.file("m.obj"), false).unwrap();
    let map = o[0].textures.kd.as_ref().unwrap();
    assert_eq!(
        (map.texture.width(), map.options.scale),
        (2, Vec2::splat(2.0))
    );
    // NaN texture coordinates.
    std::fs::write(
        t.file("nan.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt nan 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let e = load_obj_file(&t.file("nan.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nan.obj:4") && e.contains("texture coordinate"),
        "{e}"
    );
    let _ = Textures::default();
}

/// A normal map of one constant tilted normal shades a plane exactly as the plane whose
/// normals are that tilted normal (to rounding): the plane's frame is T = +X (u), B = +Z (v),
/// N = +Y, so texel codes (218, 128, 218) mean n = 0.70980·T + 0.00392·B + 0.70980·N.
#[test]
fn a_constant_normal_map_tilts_the_plane() {
    let code = |c: u8| 2.0 * (c as f32 / 255.0) - 1.0;
    let tilted = (Vec3::X * code(218) + Vec3::Z * code(128) + Vec3::Y * code(218)).normalize();
    let map = Texture::from_rgba8(1, 1, &[218, 128, 218, 255], Encoding::Linear).unwrap();
    let light = illume::Light::Directional(illume::light::DirectionalLight {
        direction: Vec3::new(-0.8, -0.5, -0.3).normalize(),
        intensity: Vec3::ONE,
    });
    let material = Material::phong(Vec3::splat(0.1), Vec3::splat(0.6), Vec3::splat(0.4), 20.0);
    let cam = Camera::perspective(Vec3::new(0.5, 2.5, 2.0), Vec3::ZERO, 50.0, 0.1, 20.0);
    let mut mapped = Object::new("mapped", primitives::plane(3), material.clone());
    mapped.textures.normal = Some(TextureMap::new(map));
    let mut mesh = primitives::plane(3);
    mesh.normals = vec![tilted; mesh.positions.len()];
    let reference = Object::new("tilted", mesh, material);
    let lit = |o: Object| {
        let mut s = scene_of(vec![o], cam);
        s.lighting = Lighting {
            ambient: Vec3::splat(0.2),
            lights: vec![light.clone()],
        };
        render(&s, 80, 60, Frequency::Fragment)
    };
    let ((a, cov), (b, _)) = (lit(mapped), lit(reference));
    let mut n = 0;
    for i in (0..cov.len()).filter(|&i| cov[i]) {
        assert!(
            (a.pixels[i] - b.pixels[i]).abs().max_element() < 2e-5,
            "{} vs {}",
            a.pixels[i],
            b.pixels[i]
        );
        n += 1;
    }
    assert!(n > 1000, "{n} pixels");
    // And it is a change: the untilted plane differs.
    let (c, _) = lit(Object::new(
        "flat",
        primitives::plane(3),
        Material::phong(Vec3::splat(0.1), Vec3::splat(0.6), Vec3::splat(0.4), 20.0),
    ));
    assert!((0..cov.len())
        .filter(|&i| cov[i])
        .any(|i| (a.pixels[i] - c.pixels[i]).abs().max_element() > 0.05));
}

/// Scene files take maps per object (`kd-map`, relative to the scene file); a missing one is
/// an error naming the scene file, the key's line and the key.
#[test]
fn scene_files_take_maps() {
    let t = Scratch::new("toml-maps");
    image::RgbImage::from_pixel(1, 1, image::Rgb([188, 255, 0]))
        .save(t.file("t.png"))
        .unwrap();
    let scene = "[camera]\neye = [0, 2, 2.5]\ntarget = [0, 0, 0]\nfov = 50\n\n[[object]]\n\
                 primitive = \"plane\"\nmaterial = { model = \"unlit\", kd = 1 }\nkd-map = \"t.png\"\n";
    std::fs::write(t.file("s.toml"), scene).unwrap();
    let s = Scene::load(&t.file("s.toml")).unwrap();
    let (img, cov) = render(&s, 32, 24, Frequency::Fragment);
    let i = cov.iter().position(|&c| c).unwrap();
    assert_eq!(img.to_rgb8(false)[3 * i..3 * i + 3], [188, 255, 0]);
    std::fs::write(t.file("s.toml"), scene.replace("t.png", "gone.png")).unwrap();
    let e = Scene::load(&t.file("s.toml")).unwrap_err().to_string();
    assert!(
        e.contains("s.toml:9: object[0].kd-map:") && e.contains("gone.png"),
        "{e}"
    );
    // A cut-out map whose one texel (grey 188 = 0.737) is below a 0.8 cutoff: nothing left.
    let cut = format!("{scene}alpha-map = \"t.png\"\nalpha-cutoff = 0.8\n");
    std::fs::write(t.file("s.toml"), &cut).unwrap();
    let s = Scene::load(&t.file("s.toml")).unwrap();
    assert_eq!(s.objects[0].textures.cutoff, 0.8);
    let (_, cov) = render(&s, 32, 24, Frequency::Fragment);
    assert!(!cov.iter().any(|&c| c));
    std::fs::write(t.file("s.toml"), cut.replace("0.8", "1.5")).unwrap();
    let e = Scene::load(&t.file("s.toml")).unwrap_err().to_string();
    assert!(
        e.contains("s.toml:11: object[0].alpha-cutoff: 1.5 is not in 0..=1"),
        "{e}"
    );
}

/// A cut-out map leaves the background, and what is behind, at every frequency: a white
/// plane `-1 ≤ x, z ≤ 1` whose `-clamp` matte is two texels, 0 then 1, over a red plane
/// below it. Bilinear between the texel centres u = ¼ and ¾ the matte is `(u − ¼)·2`, so it
/// reaches the 0.5 cutoff at u = ½, the plane's x = 0 (u = (x + 1)/2). Each pixel's expected
/// colour comes from casting its centre's ray, skipping pixels within 0.03 of the cut or an
/// edge.
#[test]
fn cut_out_texels_leave_what_is_behind() {
    let matte = Texture::from_rgba8(2, 1, &[9, 9, 9, 0, 9, 9, 9, 255], Encoding::Matte).unwrap();
    assert_eq!(matte.texel(0, 1, 0), Vec4::ONE);
    assert_eq!(matte.texel(0, 0, 0), Vec4::ZERO);
    let mut front = Object::new("front", primitives::plane(3), Material::unlit(Vec3::ONE));
    front.textures.alpha = Some(TextureMap {
        texture: Arc::new(matte),
        options: MapOptions {
            wrap: Wrap::Clamp,
            ..Default::default()
        },
    });
    let back = Object::new("back", primitives::plane(1), Material::unlit(Vec3::X)).with_transform(
        Mat4::from_translation(Vec3::new(0.0, -0.5, 0.0)) * Mat4::from_scale(Vec3::splat(3.0)),
    );
    let (eye, target, fov) = (Vec3::new(0.3, 2.5, 2.0), Vec3::ZERO, 55.0);
    let scene = scene_of(
        vec![back, front],
        Camera::perspective(eye, target, fov, 0.1, 20.0),
    );
    let (w, h) = (96, 72);
    for f in [Frequency::Fragment, Frequency::Vertex, Frequency::Face] {
        let (img, _) = render(&scene, w, h, f);
        let (mut white, mut red) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                let d = ray(eye, target, fov, w, h, x as f64 + 0.5, y as f64 + 0.5);
                let on = |plane_y: f32, half: f32| {
                    let p = eye + d * ((plane_y - eye.y) / d.y);
                    (p.x.abs() < half - 0.03 && p.z.abs() < half - 0.03, p.x)
                };
                let ((in_front, px), (in_back, _)) = (on(0.0, 1.0), on(-0.5, 3.0));
                let edge = (on(0.0, 1.06).0 && !in_front) || (in_front && px.abs() < 0.03);
                if edge || !in_back {
                    continue;
                }
                let want = if in_front && px > 0.0 {
                    white += 1;
                    Vec3::ONE
                } else {
                    red += 1;
                    Vec3::X
                };
                // Interpolated terms (per vertex, per face) to rounding.
                let got = img.get(x, y);
                assert!(
                    (got - want).abs().max_element() <= 1e-6,
                    "{f:?}: pixel ({x}, {y}), plane x {px}: {got}"
                );
            }
        }
        assert!(white > 500 && red > 500, "{f:?}: {white} white, {red} red");
    }
}

/// `map_d` through the OBJ loader: a grey PNG (no alpha channel) is the matte itself, an RGBA
/// PNG gives its alpha; a missing one is an error on its MTL line.
#[test]
fn map_d_reads_grey_or_alpha() {
    let t = Scratch::new("mapd");
    let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n";
    std::fs::write(t.file("m.obj"), obj).unwrap();
    image::GrayImage::from_pixel(1, 1, image::Luma([51]))
        .save(t.file("grey.png"))
        .unwrap();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([255, 255, 255, 204]))
        .save(t.file("rgba.png"))
        .unwrap();
    for (file, want) in [("grey.png", 0.2), ("rgba.png", 0.8)] {
        std::fs::write(
            t.file("m.mtl"),
            format!("newmtl a\nKd 1 1 1\nmap_d {file}\n"),
        )
        .unwrap();
        let o = load_obj_file(&t.file("m.obj"), false).unwrap();
        let map = o[0].textures.alpha.as_ref().expect("a cut-out map");
        assert!((map.texture.texel(0, 0, 0).w - want).abs() < 1e-6, "{file}");
    }
    std::fs::write(t.file("m.mtl"), "newmtl a\n\nmap_d -clamp on gone.png\n").unwrap();
    let e = load_obj_file(&t.file("m.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("m.mtl:3: map_d -clamp on gone.png: cannot read the image"),
        "{e}"
    );
}

/// glTF's metallic-roughness map scales metallic (blue) and roughness (green) per fragment: a
/// one-texel map (0, 128, 255) over factors 1 and 1 renders exactly as the factors
/// metallic 1, roughness 128/255 (both objects textured, through the same shader).
#[test]
fn a_metallic_roughness_map_scales_the_factors() {
    use illume::brdf::{MetallicRoughness, Reflection};
    let light = illume::Light::Point(illume::light::PointLight::new(
        Vec3::new(0.3, 1.5, 0.4),
        Vec3::splat(3.0),
    ));
    let cam = Camera::perspective(Vec3::new(0.0, 2.0, 2.5), Vec3::ZERO, 50.0, 0.1, 20.0);
    let white = TextureMap::new(Texture::from_rgba8(1, 1, &[255; 4], Encoding::Srgb).unwrap());
    let plane = |metallic: f32, roughness: f32, map: Option<[u8; 4]>| {
        let m = Material {
            ka: Vec3::ZERO,
            kd: Vec3::new(0.9, 0.6, 0.5),
            ks: Vec3::ONE,
            model: Reflection::MetallicRoughness(MetallicRoughness {
                metallic,
                roughness,
            }),
            two_sided: false,
        };
        let mut o = Object::new("plane", primitives::plane(4), m);
        o.textures.kd = Some(white.clone());
        o.textures.metallic_roughness =
            map.map(|c| TextureMap::new(Texture::from_rgba8(1, 1, &c, Encoding::Linear).unwrap()));
        let mut s = scene_of(vec![o], cam);
        s.lighting.lights = vec![light.clone()];
        render(&s, 64, 48, Frequency::Fragment).0
    };
    let mapped = plane(1.0, 1.0, Some([0, 128, 255, 255]));
    let factors = plane(1.0, 128.0 / 255.0, None);
    assert_eq!(mapped.pixels, factors.pixels);
    let rough = plane(1.0, 1.0, None);
    assert_ne!(mapped.pixels, rough.pixels);
}
