//! OBJ/MTL loading of the shipped models, against counts stated in shared/models/SOURCES.md
//! and values read from the MTL files by eye.

use std::path::Path;

use glam::Vec3;
use illume::internals::scene::obj::load_obj_file;
use illume::Reflection;

use crate::common::Scratch;

fn tris(path: &str) -> usize {
    load_obj_file(Path::new(path), false)
        .unwrap()
        .iter()
        .map(|o| o.mesh.triangle_count())
        .sum()
}

#[test]
fn triangle_counts_match_the_sources_table() {
    assert_eq!(tris("models/stanford-bunny/stanford-bunny.obj"), 69451);
    assert_eq!(tris("models/teapot/teapot.obj"), 6320);
    assert_eq!(tris("models/spot/spot_textured.obj"), 5856);
    // Quads and triangles, fan-triangulated.
    assert_eq!(tris("models/suzanne/suzanne.obj"), 968);
    assert_eq!(tris("models/cornell-box/CornellBox-Original.obj"), 36);
}

#[test]
fn generated_normals_are_unit_and_outward() {
    // The bunny has no normals: they are generated, area-weighted.
    let objs = load_obj_file(Path::new("models/stanford-bunny/stanford-bunny.obj"), false).unwrap();
    let m = &objs[0].mesh;
    assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));
    let (lo, hi) = m.bounds().unwrap();
    let c = (lo + hi) * 0.5;
    // The topmost vertex of a closed-ish scan faces up.
    let top = (0..m.positions.len())
        .max_by(|&a, &b| m.positions[a].y.total_cmp(&m.positions[b].y))
        .unwrap();
    assert!(
        m.normals[top].y > 0.5,
        "normal at the top {:?}",
        m.normals[top]
    );
    let _ = c;
}

#[test]
fn mtl_maps_onto_phong() {
    let objs = load_obj_file(Path::new("models/spot/spot_textured.obj"), false).unwrap();
    let m = &objs[0].material;
    // spot.mtl: Ka 1 1 1 (ignored: ka = 0.1·Kd), Kd 1 1 1, Ks 0.1 0.1 0.1, Ns 32, illum 2.
    assert_eq!(m.ka, Vec3::splat(0.1));
    assert_eq!(m.kd, Vec3::ONE);
    assert_eq!(m.ks, Vec3::splat(0.1));
    assert!(matches!(m.model, Reflection::Phong { n, .. } if n == 32.0));
    let cornell = load_obj_file(
        Path::new("models/cornell-box/CornellBox-Original.obj"),
        false,
    )
    .unwrap();
    // leftWall: Kd 0.63 0.065 0.05.
    let red = cornell
        .iter()
        .find(|o| o.material.kd == Vec3::new(0.63, 0.065, 0.05));
    assert!(red.is_some(), "the red wall's Kd must come through");
}

#[test]
fn illum_0_is_unlit_kd() {
    let t = Scratch::new("illum0");
    let dir = t.path();
    std::fs::write(dir.join("a.mtl"), "newmtl c\nKd 0.2 0.4 0.6\nillum 0\n").unwrap();
    std::fs::write(
        dir.join("a.obj"),
        "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl c\nf 1 2 3\n",
    )
    .unwrap();
    let objs = load_obj_file(&dir.join("a.obj"), false).unwrap();
    assert!(matches!(objs[0].material.model, Reflection::Unlit));
    assert_eq!(objs[0].material.kd, Vec3::new(0.2, 0.4, 0.6));
    // The unlit colour comes out unchanged whatever the light.
    let scene = illume::Scene::around(objs).unwrap();
    let img = illume::render(
        &scene,
        &illume::RenderOptions {
            width: 64,
            height: 64,
            ..Default::default()
        },
    )
    .unwrap();
    let c = img.get(20, 40);
    assert!(
        (c - Vec3::new(0.2, 0.4, 0.6)).abs().max_element() < 1e-6,
        "{c:?}"
    );
}

#[test]
fn flat_normals_on_request() {
    let objs = load_obj_file(Path::new("models/teapot/teapot.obj"), true).unwrap();
    let m = &objs[0].mesh;
    assert_eq!(m.positions.len(), 3 * m.triangle_count());
    for t in m.indices.iter().take(100) {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let n = (b - a).cross(c - a).normalize();
        assert!(n.dot(m.normals[t[0] as usize]) > 0.9999);
    }
}

#[test]
fn bad_files_name_file_and_line() {
    let err = load_obj_file(Path::new("tests/data/test-nan.obj"), false)
        .unwrap_err()
        .to_string();
    // `nan` and `inf` parse as floats (line 12 and 13); `1.#IND` on line 14 does not.
    assert!(err.contains("test-nan.obj:14"), "{err}");
    assert!(err.contains("position parse error"), "{err}");
    let err = load_obj_file(Path::new("tests/data/invalid_index.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("invalid_index.obj"), "{err}");
    let err = load_obj_file(Path::new("tests/data/no-such-file.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no-such-file.obj"), "{err}");
    let t = Scratch::new("bad");
    let dir = t.path();
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 zz 0\nf 1 2 3\n").unwrap();
    let err = load_obj_file(&dir.join("bad.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.obj:3"), "{err}");
    std::fs::write(
        dir.join("nan.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n",
    )
    .unwrap();
    let err = load_obj_file(&dir.join("nan.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("nan.obj:3") && err.contains("non-finite"),
        "{err}"
    );
    std::fs::write(
        dir.join("nomtl.obj"),
        "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let err = load_obj_file(&dir.join("nomtl.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing.mtl"), "{err}");
}

/// A UV sphere written as an OBJ with its faces shuffled (a fixed xorshift permutation) loads
/// reordered for locality — coherent, the same number of faces — and renders the very pixels
/// of the shuffled order (a sphere has no two faces at one depth; normals come from the file's
/// order in both).
#[test]
fn scattered_faces_load_reordered_and_render_the_same() {
    use illume::internals::scene::{primitives::uv_sphere, Mesh, Object, Scene};
    let mut sphere = uv_sphere(24, 48);
    let mut r = 0x2545_F491u32;
    for i in (1..sphere.indices.len()).rev() {
        r ^= r << 13;
        r ^= r >> 17;
        r ^= r << 5;
        sphere.indices.swap(i, r as usize % (i + 1));
    }
    assert!(sphere.is_scattered());
    // Positions only: the loader derives the normals, as for the reference below.
    let mut obj = String::new();
    for p in &sphere.positions {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &sphere.indices {
        let [a, b, c] = t.map(|i| i + 1);
        obj += &format!("f {a} {b} {c}\n");
    }
    let no_mtl = |_: &Path| Err("no MTL".to_string());
    let loaded = illume::internals::scene::obj::load_obj_bytes(
        Path::new("shuffled.obj"),
        obj.as_bytes(),
        false,
        no_mtl,
    )
    .unwrap();
    let m = &loaded[0].mesh;
    assert!(!m.is_scattered());
    assert_eq!(m.triangle_count(), sphere.triangle_count());
    sphere.compute_smooth_normals();
    let material = loaded[0].material.clone();
    let render = |mesh: Mesh| {
        let scene = Scene::around(vec![Object::new("s", mesh, material.clone())]).unwrap();
        let opts = illume::RenderOptions {
            width: 200,
            height: 150,
            ..Default::default()
        };
        illume::render(&scene, &opts).unwrap().pixels
    };
    assert!(
        render((**m).clone()) == render(sphere),
        "reordering changed pixels"
    );
}
