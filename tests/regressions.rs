//! Crash reproducers from fuzzing and bad-input cases at the library level: every one ends in
//! a clear `Err` (or, where the input is legal, a render), never a panic.
//!
//! `fuzz/seeds/<target>/` (the committed seed corpus) and `fuzz/regressions/<target>/` (crash
//! inputs found by `fuzz/run.sh`, kept after the fix) are replayed through the same steps as
//! the fuzz targets.

use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4};
use illume::internals::pipeline::setup::{setup, Setup};
use illume::internals::scene::{file, obj};
use illume::raster::{draw, Blend, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::{Frequency, RenderOptions, Scene};

use crate::common::Scratch;

#[path = "../fuzz/harness.rs"]
mod harness;

fn small(scene: &Scene) -> illume::Result<illume::Image> {
    illume::render(
        scene,
        &RenderOptions {
            width: 32,
            height: 32,
            ..Default::default()
        },
    )
}

/// Loads OBJ text through the file loader (so MTL files resolve beside it).
fn obj_err(name: &str, text: &[u8]) -> String {
    let t = Scratch::new("regressions");
    let p = t.file(name);
    std::fs::write(&p, text).unwrap();
    match obj::load_obj_file(&p, false) {
        Ok(_) => panic!("{name} should be refused"),
        Err(e) => e.to_string(),
    }
}

fn scene_err(text: &str) -> String {
    match file::parse(text, Path::new("dir/scene.toml")) {
        Ok(_) => panic!("scene should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

// ---------------------------------------------------------------------------------------
// Fuzz crash reproducers.

/// fuzz/triangles, crash-342e1378…: a vertex with w = 1e-40 (a denormal whose reciprocal
/// overflows to inf), one at w = 0 and one at 1e38 reached setup; `as i64` saturated and
/// `Edge::new` overflowed i64 (a panic in the fuzz build, garbage coverage in release).
#[test]
fn fuzz_triangles_degenerate_w_is_dropped_not_overflowed() {
    let cases = [
        [
            Vec4::new(1e38, 1e38, 1e38, 1e38),
            Vec4::new(1e-40, 1e-40, 1e-40, 1e-40),
            Vec4::ZERO,
        ],
        [
            Vec4::new(0.0, 0.0, 0.5, 1.0),
            Vec4::new(1e-40, 0.0, 1e-40, 1e-40),
            Vec4::new(0.0, 1.0, 0.5, 1.0),
        ],
        [
            Vec4::new(0.0, 0.0, 0.5, f32::INFINITY),
            Vec4::new(1.0, 0.0, 0.5, 1.0),
            Vec4::new(0.0, 1.0, 0.5, 1.0),
        ],
        [
            Vec4::new(f32::NAN, 0.0, 0.5, 1.0),
            Vec4::new(1.0, 0.0, 0.5, 1.0),
            Vec4::new(0.0, 1.0, 0.5, 1.0),
        ],
    ];
    for pos in cases {
        // Setup refuses each directly (this holds in release too, where the old code wrapped).
        let s = setup(pos, [(); 3], || (), 31, 31, CullMode::None);
        assert!(matches!(s, Setup::Empty), "{pos:?} must be dropped");
        // And through the whole pipeline, clipped or not, nothing panics.
        let clip: Vec<Vec4> = pos.to_vec();
        let mut fb = Framebuffer::new(31, 31).unwrap();
        let st = draw(
            &mut DrawBuffers::new(),
            &mut fb,
            &harness::Probe {
                clip: &clip,
                count: false,
            },
            &DrawCall::new(3, &[[0, 1, 2]]).with_state(RasterState {
                cull: CullMode::None,
                depth_test: false,
                depth_write: false,
                blend: Blend::Add,
                keep_depth: true,
            }),
        );
        assert_eq!(st.triangles_in, 1);
    }
}

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn fuzz_seeds_and_crash_inputs_replay_cleanly() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut n = 0;
    for kind in ["seeds", "regressions"] {
        for p in files(&format!("{root}/fuzz/{kind}/obj")) {
            harness::obj(&std::fs::read(&p).unwrap());
            n += 1;
        }
        for p in files(&format!("{root}/fuzz/{kind}/scene")) {
            let text = std::fs::read_to_string(&p).unwrap();
            if let Ok(scene) = file::parse(&text, Path::new("/nonexistent-fuzz/scene.toml")) {
                let _ = small(&scene);
            }
            n += 1;
        }
        for p in files(&format!("{root}/fuzz/{kind}/gltf")) {
            harness::gltf(&std::fs::read(&p).unwrap());
            n += 1;
        }
        for p in files(&format!("{root}/fuzz/{kind}/triangles")) {
            // Counting coverage whatever the input's flags (crash-0e9611a4…: a triangle whose
            // clipped polygon folded over itself covered a pixel twice).
            harness::triangles(&std::fs::read(&p).unwrap(), true);
            n += 1;
        }
    }
    assert!(n >= 10, "only {n} fuzz inputs found");
}

// ---------------------------------------------------------------------------------------
// OBJ / MTL.

#[test]
fn truncated_and_garbage_obj() {
    let e = obj_err("trunc.obj", b"v 0 0 0\nv 1 0 0\nv 0 1");
    assert!(
        e.contains("trunc.obj:3") && e.contains("position parse error"),
        "{e}"
    );
    let e = obj_err("garbage.obj", b"\x00\xff\xfegarbage\x01 f 1 2 3\n");
    assert!(
        e.contains("garbage.obj:1") && e.contains("not UTF-8"),
        "{e}"
    );
    let e = obj_err(
        "latin1.obj",
        b"v 0 0 0\nv 1 0 0\n# caf\xe9\nv 0 1 0\nf 1 2 3\n",
    );
    assert!(e.contains("latin1.obj:3") && e.contains("not UTF-8"), "{e}");
    let e = obj_err("empty.obj", b"");
    assert!(e.contains("no triangles"), "{e}");
    let e = obj_err("two.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    assert!(e.contains("no triangles"), "{e}");
    let e = obj_err("half-face.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
    assert!(e.contains("half-face.obj:4"), "{e}");
}

#[test]
fn faces_indexing_past_the_vertex_list() {
    for (name, f) in [
        ("past.obj", "f 1 2 7"),
        ("neg.obj", "f 1 2 -9"),
        ("zero.obj", "f 0 1 2"),
    ] {
        let e = obj_err(name, format!("v 0 0 0\nv 1 0 0\nv 0 1 0\n{f}\n").as_bytes());
        assert!(e.contains(&format!("{name}:4")), "{e}");
    }
    let e = obj_err(
        "vt.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/5 3/1\n",
    );
    assert!(e.contains("vt.obj:5") && e.contains("out of bounds"), "{e}");
}

#[test]
fn missing_mtl_and_texture() {
    let t = Scratch::new("regressions");
    let e = obj_err(
        "nomtl.obj",
        b"mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    assert!(
        e.contains("cannot read material library") && e.contains("missing.mtl"),
        "{e}"
    );
    // An MTL naming a directory or a device is refused, not read.
    let e = obj_err(
        "devmtl.obj",
        b"mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    assert!(e.contains("not a regular file"), "{e}");
    // Textures are read (issue 38): a missing map_Kd is an error naming the MTL's line.
    std::fs::write(
        t.file("tex.mtl"),
        "newmtl m\nKd 1 0 0\nmap_Kd no-such.png\n",
    )
    .unwrap();
    let p = t.file("tex.obj");
    std::fs::write(
        &p,
        "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n",
    )
    .unwrap();
    let e = obj::load_obj_file(&p, false).unwrap_err().to_string();
    assert!(
        e.contains("tex.mtl:3: map_Kd no-such.png: cannot read the image"),
        "{e}"
    );
}

#[test]
fn non_finite_and_huge_coordinates() {
    let t = Scratch::new("regressions");
    let e = obj_err("nan.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 nan\nf 1 2 3\n");
    assert!(e.contains("nan.obj:3") && e.contains("non-finite"), "{e}");
    let e = obj_err("inf.obj", b"v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n");
    assert!(e.contains("inf.obj:3") && e.contains("non-finite"), "{e}");
    let e = obj_err("huge.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 1e31\nf 1 2 3\n");
    assert!(
        e.contains("huge.obj:3") && e.contains("exceeds 1e30"),
        "{e}"
    );
    // A NaN (or zero) normal is not an error: unusable normals are regenerated.
    let p = t.file("nanvn.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 nan\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let objs = obj::load_obj_file(&p, false).unwrap();
    assert!(
        objs[0].mesh.normals.iter().all(|n| *n == Vec3::Z),
        "{:?}",
        objs[0].mesh.normals
    );
    // Regression: coordinates of 1e20 (inside the accepted 1e30) used to overflow the f32
    // bounding-sphere distance, and the fitted camera came out infinite.
    for scale in ["1e20", "1e29", "1e-30"] {
        let p = t.file(format!("big{scale}.obj"));
        std::fs::write(
            &p,
            format!("v 0 0 0\nv {scale} 0 0\nv 0 {scale} 0\nf 1 2 3\n"),
        )
        .unwrap();
        let scene = Scene::from_obj(&p).unwrap_or_else(|e| panic!("{scale}: {e}"));
        let img = small(&scene).unwrap_or_else(|e| panic!("{scale}: {e}"));
        let lit = img
            .pixels
            .iter()
            .filter(|c| **c != scene.background)
            .count();
        assert!(
            lit > 50,
            "{scale}: the triangle must fill the view, {lit} px"
        );
    }
}

#[test]
fn degenerate_and_zero_area_triangles() {
    let t = Scratch::new("regressions");
    let e = obj_err("line.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 3 2 1\n");
    assert!(e.contains("all 2 triangles have zero area"), "{e}");
    let e = obj_err("point.obj", b"v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n");
    assert!(e.contains("zero area"), "{e}");
    let e = obj_err("repeat.obj", b"v 0 0 0\nv 1 0 0\nf 1 1 2\n");
    assert!(e.contains("zero area"), "{e}");
    // Degenerate triangles among good ones render (setup drops them).
    let p = t.file("mixed.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 1\n",
    )
    .unwrap();
    let scene = Scene::from_obj(&p).unwrap();
    for f in Frequency::ALL {
        let img = illume::render(
            &scene,
            &RenderOptions {
                width: 32,
                height: 32,
                shading: Some(f),
                ..Default::default()
            },
        )
        .unwrap();
        assert!(img.pixels.iter().all(|c| c.is_finite()), "{f:?}");
    }
}

#[test]
fn files_that_are_not_regular_files() {
    let e = obj::load_obj_file(Path::new("/dev/zero"), false)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "/dev/zero: not a regular file");
    let e = obj::load_obj_file(&std::env::temp_dir(), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is a directory"), "{e}");
    let e = file::load(Path::new("/dev/zero")).unwrap_err().to_string();
    assert_eq!(e, "/dev/zero: not a regular file");
    let e = scene_err("[[object]]\nmesh = \"/dev/zero\"\n");
    assert!(e.contains("not a regular file"), "{e}");
}

#[cfg(unix)]
#[test]
fn non_utf8_paths() {
    use std::os::unix::ffi::OsStrExt;
    let t = Scratch::new("regressions");
    let name = std::ffi::OsStr::from_bytes(b"tri\xff.obj");
    let p = t.file(name);
    // Missing: an error naming the file (lossily), no panic.
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("tri\u{fffd}.obj"), "{e}");
    // Present: loads and renders like any other.
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene = Scene::load(&p).unwrap();
    let out = t.file(std::ffi::OsStr::from_bytes(b"out\xfe.png"));
    small(&scene).unwrap().save_png(&out, false).unwrap();
    assert!(out.exists());
    // A non-UTF-8 extension is none of .obj, .gltf, .glb, .toml.
    let odd = t.file(std::ffi::OsStr::from_bytes(b"mesh.ob\xff"));
    let e = Scene::load(&odd).unwrap_err().to_string();
    assert!(
        e.contains("expected an .obj or .gltf/.glb mesh or a .toml scene file"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------
// Scene files.

#[test]
fn scene_files_name_key_file_and_line() {
    let t = Scratch::new("regressions");
    let e = scene_err("shading = \"phong\"\nfoo = 1\n");
    assert!(
        e.starts_with("dir/scene.toml:2: unknown field `foo`"),
        "{e}"
    );
    let e = scene_err("[[object]]\nprimitive = \"sphere\"\ncolour = 3\n");
    assert!(
        e.starts_with("dir/scene.toml:3: unknown field `colour`"),
        "{e}"
    );
    let e = scene_err("[camera]\nzoom = 2\n[[object]]\nprimitive = \"cube\"\n");
    assert!(
        e.starts_with("dir/scene.toml:2: unknown field `zoom`"),
        "{e}"
    );
    let e = scene_err("[[object]]\nprimitive = \"sph");
    assert!(e.starts_with("dir/scene.toml:2:"), "{e}");
    let e = scene_err("[[object]]\nprimitive = \"torus\"\n");
    assert!(e.contains("object[0].primitive: unknown \"torus\""), "{e}");
    let p = t.file("latin1.toml");
    std::fs::write(&p, b"# ok\n# caf\xe9\n[[object]]\nprimitive = \"cube\"\n").unwrap();
    let e = file::load(&p).unwrap_err().to_string();
    assert!(e.ends_with("latin1.toml:2: not UTF-8 text"), "{e}");
}

#[test]
fn transforms_that_overflow_are_named() {
    let e =
        scene_err("[[object]]\nprimitive = \"sphere\"\nscale = 1e30\ntranslate = [1e30, 0, 0]\n");
    assert!(
        e.contains("object[0]: vertex") && e.contains("after the object's transform"),
        "{e}"
    );
    // 1e39 is inf in f32; NaN rotations: the transform itself is not finite.
    for t in [
        "scale = 1e39",
        "rotate = [nan, 0, 0]",
        "translate = [0, inf, 0]",
    ] {
        let e = scene_err(&format!("[[object]]\nprimitive = \"cube\"\n{t}\n"));
        assert!(
            e.contains("object[0]: transform (scale/rotate/translate) is not finite"),
            "{t}: {e}"
        );
    }
}

#[test]
fn memory_budget_is_enforced_before_allocating() {
    let e = scene_err("[[object]]\nprimitive = \"sphere\"\nstacks = 4096\nslices = 4096\n");
    assert!(
        e.starts_with(
            "dir/scene.toml: object[0].stacks/slices: a 4096x4096 sphere (33546240 triangles)"
        ) && e.contains("above the 4.0 GiB memory budget"),
        "{e}"
    );
    let e = scene_err("[[object]]\nprimitive = \"plane\"\ndivisions = 4096\n");
    assert!(e.contains("object[0].divisions: a 4096x4096 plane"), "{e}");
    let e = scene_err(
        "[[object]]\nprimitive = \"sphere\"\nstacks = 2048\nslices = 4096\nflat-normals = true\n",
    );
    assert!(e.contains("object[0].stacks/slices"), "{e}");
    // Refused from the estimate (the message gives the estimated triangle count), before
    // any primitive is generated. No timing here: speed belongs in the benches.
    // Beyond the tessellation limit, and zero.
    let e = scene_err("[[object]]\nprimitive = \"sphere\"\nstacks = 5000\n");
    assert!(e.contains("outside 1..=4096"), "{e}");
    let e = scene_err("[[object]]\nprimitive = \"sphere\"\nslices = 0\n");
    assert!(e.contains("outside 1..=4096"), "{e}");

    // Instances share one mesh but each gets a world-space copy: the sum is what counts.
    // A 512×1024 sphere (1,046,528 triangles) estimates at 0.3 GiB, about 28 MiB a further
    // instance; the budget is reached around the 137th instance.
    let one = "[[object]]\nprimitive = \"sphere\"\nstacks = 512\nslices = 1024\n";
    let e = scene_err(&one.repeat(200));
    assert!(e.contains("above the 4.0 GiB memory budget"), "{e}");
    let k: usize = e
        .split("object[")
        .nth(1)
        .and_then(|s| s.split(']').next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((100..200).contains(&k), "refused at object[{k}]: {e}");

    // The estimate itself: mesh + world copy + one draw's buffers.
    let mut m = file::MemoryEstimate::default();
    m.add(523_266, 1_046_528, true);
    let want = 2 * file::mesh_bytes(523_266, 1_046_528) + file::frame_bytes(523_266, 1_046_528);
    assert_eq!(m.total(), want);
    assert!(want < 400 << 20, "{want}");
    // Scenes built in code are held to the same budget when rendered.
    let s = Scene::around(vec![illume::Object::new(
        "s",
        illume::internals::scene::primitives::uv_sphere(8, 16),
        obj::default_material(),
    )])
    .unwrap();
    assert!(file::scene_memory(&s) < 1 << 20);
}

#[test]
fn sizes_zero_or_above_the_limit() {
    use illume::internals::pipeline::check_size;
    for (w, h, needle) in [
        (0, 10, "at least 1"),
        (10, 0, "at least 1"),
        (16385, 1, "limited to 16384"),
        (1, u32::MAX, "limited to 16384"),
        (16384, 16384, "at most 67108864 pixels"),
    ] {
        let e = check_size(w, h).unwrap_err().to_string();
        assert!(e.contains(needle), "{w}x{h}: {e}");
        let e = Framebuffer::new(w, h).unwrap_err().to_string();
        assert!(e.contains(needle), "{w}x{h}: {e}");
        let r = illume::render(
            &Scene::showcase(),
            &RenderOptions {
                width: w,
                height: h,
                ..Default::default()
            },
        );
        assert!(r.unwrap_err().to_string().contains(needle));
    }
    assert!(check_size(16384, 4096).is_ok());
}

// ---------------------------------------------------------------------------------------
// Output.

#[test]
fn unwritable_outputs_leave_nothing_behind() {
    let t = Scratch::new("regressions");
    let img = small(&Scene::showcase()).unwrap();
    // The parent is a file, not a directory (fails for root too).
    let file = t.file("plain-file");
    std::fs::write(&file, "x").unwrap();
    let e = img
        .save_png(file.join("out.png"), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("plain-file/out.png"), "{e}");
    // The target is a directory.
    let dir = t.file("a-dir");
    std::fs::create_dir_all(&dir).unwrap();
    let e = img.save_png(&dir, false).unwrap_err().to_string();
    assert!(e.contains("a-dir"), "{e}");
    assert!(dir.is_dir());
    let parent = dir.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(parent)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// Regression: writing to an existing non-regular file (here a FIFO, as `-o /dev/null` is)
/// renamed a temporary PNG over it — as root that replaced the device node itself.
#[cfg(unix)]
#[test]
fn output_to_a_fifo_writes_into_it() {
    use std::os::unix::fs::FileTypeExt;
    let t = Scratch::new("regressions");
    let fifo = t.file("out.fifo");
    let _ = std::fs::remove_file(&fifo);
    let ok = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("mkfifo unavailable; skipped");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let img = small(&Scene::showcase()).unwrap();
    img.save_png(&fifo, false).unwrap();
    // Checked before joining: had the FIFO been renamed over, the reader would never finish.
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    let bytes = reader.join().unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

/// Issue 45: `f 1//6148914691236517206 …` (the normal index times 3 wraps past 2⁶⁴ inside
/// tobj, passing its bounds check) panicked the renderer; the fuzz input behind it overflowed
/// under overflow checks. Both end in an error naming file, line and what is out of range.
#[test]
fn huge_face_indices_are_refused_before_tobj() {
    let e = obj::load_obj_file(Path::new("tests/data/obj-normal-index-wrap.obj"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("obj-normal-index-wrap.obj:6: face normal index out of bounds"),
        "{e}"
    );
    // The same through the byte loader (the browser's path).
    let bytes = std::fs::read("tests/data/obj-normal-index-wrap.obj").unwrap();
    let e = obj::load_obj_bytes(Path::new("dropped.obj"), &bytes, false, |_| {
        Err("no MTL".into())
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("dropped.obj:6: face normal index out of bounds"),
        "{e}"
    );
    let fuzz = std::fs::read("fuzz/regressions/obj/crash-obj-overflow-vn-times-3").unwrap();
    let e = obj::load_obj_bytes(
        Path::new("fuzz.obj"),
        &fuzz,
        false,
        |_| Err("no MTL".into()),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("index out of bounds"), "{e}");
}
