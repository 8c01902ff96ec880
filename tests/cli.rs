//! The `illume` binary end to end: renders, statistics, and every error case — exit code ≠ 0,
//! one clear line on stderr, no panic, no output file left behind.

use std::path::Path;
use std::process::{Command, Output};

use crate::common::Scratch;

fn illume(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illume"))
        .args(args)
        .output()
        .expect("run illume")
}

/// Fails with `needle` in a single stderr line, writes nothing to `out`, does not panic.
fn assert_clean_failure(o: &Output, needle: &str, out: &Path) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "should fail: {err}");
    assert_eq!(o.status.code(), Some(1), "exit code for {err}");
    assert!(err.contains(needle), "stderr {err:?} lacks {needle:?}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{} must not be written", out.display());
}

#[test]
fn renders_showcase_and_obj_with_stats() {
    let t = Scratch::new("cli");
    let out = t.file("show.png");
    let o = illume(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "96x64",
        "--stats",
        "--frames",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = String::from_utf8_lossy(&o.stdout);
    for key in [
        "\"median_frame_ms\":",
        "\"min_frame_ms\":",
        "\"vertex_ms\":",
        "\"clip_setup_ms\":",
        "\"bin_ms\":",
        "\"raster_shade_ms\":",
        "\"phase_ms\":",
        "\"busy_ms\":",
        "\"encode_ms\":",
        "\"triangles_in\":",
        "\"culled\":",
        "\"clipped\":",
        "\"fragments_shaded\":",
    ] {
        assert!(line.contains(key), "{key} missing in {line}");
    }
    // The median and fastest frames are those of the per-frame times listed.
    let v: serde_json::Value = serde_json::from_str(line.trim()).expect("one JSON line");
    let mut times: Vec<f64> = v["frames_ms"]
        .as_array()
        .expect("frames_ms")
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(times.len(), 3, "one time per timed frame: {line}");
    times.sort_by(f64::total_cmp);
    assert_eq!(v["median_frame_ms"].as_f64(), Some(times[1]), "{line}");
    assert_eq!(v["min_frame_ms"].as_f64(), Some(times[0]), "{line}");
    // The parallel phases lie within the frame, and each thread's time in them within the
    // phases (printed to 1 µs, hence the slack).
    let f = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {line}"));
    let threads = f("threads");
    assert!(f("phase_ms") <= f("median_frame_ms") + 0.002, "{line}");
    assert!(
        f("busy_ms") <= threads * f("phase_ms") + 0.002 * threads,
        "{line}"
    );
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (96, 64));

    let out = t.file("teapot.png");
    let o = illume(&[
        "render",
        "models/teapot/teapot.obj",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64x48",
        "--shading",
        "gouraud",
        "--threads",
        "1",
        "--linear",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
}

#[test]
fn missing_and_malformed_inputs() {
    let t = Scratch::new("cli");
    let out = t.file("never.png");
    let o = illume(&["render", "no/such/mesh.obj", "-o", out.to_str().unwrap()]);
    assert_clean_failure(&o, "no/such/mesh.obj", &out);

    let bad = t.file("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 0 1 oops\nf 1 2 3\n").unwrap();
    let o = illume(&["render", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_clean_failure(&o, "bad.obj:3", &out);

    let o = illume(&[
        "render",
        "tests/data/test-nan.obj",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, "test-nan.obj:14", &out);

    let o = illume(&[
        "render",
        "tests/data/invalid_index.obj",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, "invalid_index.obj", &out);

    // Issue 45: an index whose tobj offset wraps (a panic, exit 101, before the check).
    let o = illume(&[
        "render",
        "tests/data/obj-normal-index-wrap.obj",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(
        &o,
        "obj-normal-index-wrap.obj:6: face normal index out of bounds",
        &out,
    );

    let o = illume(&["render", "Cargo.lock", "-o", out.to_str().unwrap()]);
    assert_clean_failure(
        &o,
        "expected an .obj or .gltf/.glb mesh or a .toml scene file",
        &out,
    );

    // glTF: a GLB cut short, and one whose buffer names a file outside its folder.
    let glb = std::fs::read("fuzz/seeds/gltf/quad-lights.glb").unwrap();
    let cut = t.file("cut.glb");
    std::fs::write(&cut, &glb[..glb.len() / 2]).unwrap();
    let o = illume(&["render", cut.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_clean_failure(&o, "cut.glb: not valid glTF", &out);
    let outside = t.file("outside.gltf");
    let text = std::fs::read_to_string("fuzz/seeds/gltf/strip.gltf").unwrap();
    let start = text.find("\"uri\":\"").unwrap() + 7;
    let end = start + text[start..].find('"').unwrap();
    std::fs::write(
        &outside,
        format!("{}../../etc/x.bin{}", &text[..start], &text[end..]),
    )
    .unwrap();
    let o = illume(&[
        "render",
        outside.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, "points outside the glTF's folder", &out);
    // And a good one renders.
    let good = t.file("good.png");
    let o = illume(&[
        "render",
        "fuzz/seeds/gltf/quad-lights.glb",
        "-o",
        good.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(good.exists());
}

#[test]
fn sizes_are_refused_before_allocating() {
    let t = Scratch::new("cli");
    let out = t.file("size.png");
    for (size, needle) in [
        ("0x10", "at least 1"),
        ("100000x100000", "limited to 16384"),
        ("16384x16384", "pixels"),
    ] {
        let o = illume(&["render", "--size", size, "-o", out.to_str().unwrap()]);
        assert_clean_failure(&o, needle, &out);
    }
}

#[test]
fn scene_file_errors_name_key_file_and_line() {
    let t = Scratch::new("cli");
    let out = t.file("scene.png");
    let scene = t.file("unknown-key.toml");
    std::fs::write(
        &scene,
        "shading = \"phong\"\n\n[[object]]\nprimitive = \"sphere\"\ncolour = 3\n",
    )
    .unwrap();
    let o = illume(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, "unknown-key.toml:5", &out);
    assert!(String::from_utf8_lossy(&o.stderr).contains("colour"));

    let empty = t.file("empty.toml");
    std::fs::write(&empty, "shading = \"flat\"\n").unwrap();
    let o = illume(&[
        "render",
        empty.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, "no vertices", &out);

    let o = illume(&["render", "-o", "/nonexistent-dir/x.png", "--size", "8x8"]);
    assert_clean_failure(
        &o,
        "/nonexistent-dir/x.png",
        Path::new("/nonexistent-dir/x.png"),
    );
}

#[test]
fn help_explains_every_flag() {
    let o = illume(&["render", "--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "--output",
        "--size",
        "--shading",
        "--threads",
        "--linear",
        "--frames",
        "--stats",
        "[INPUT]",
    ] {
        assert!(h.contains(flag), "{flag} missing from help:\n{h}");
    }
    let o = illume(&["--help"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("render"));
}

/// Runs `illume` with OS-string arguments (for non-UTF-8 paths).
fn illume_os(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illume"))
        .args(args)
        .output()
        .expect("run illume")
}

/// No temporary `.*.tmp` file left beside `out`.
fn assert_no_leftovers(out: &Path) {
    let Some(dir) = out.parent().filter(|d| d.is_dir()) else {
        return;
    };
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// The bad-input table (issue 8): every case exits with code 1 and one line on stderr that
/// contains the needle, does not panic, and leaves no output (nor temporary) file.
#[test]
fn bad_input_table() {
    let t = Scratch::new("cli");
    let d = t.path();
    let file = |name: &str, body: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, body).unwrap();
        p.to_str().unwrap().to_string()
    };
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    std::fs::write(d.join("plain-file"), "x").unwrap();
    let cases: Vec<(&str, Vec<String>, &str)> = vec![
        ("truncated OBJ", vec![file("trunc.obj", b"v 0 0 0\nv 1 0 0\nv 0 1")], "trunc.obj:3: position parse error"),
        ("garbage OBJ", vec![file("garbage.obj", b"\x00\xff\xfe\x01garbage\n")], "garbage.obj:1: not UTF-8 text"),
        ("empty OBJ", vec![file("empty.obj", b"")], "empty.obj: no triangles"),
        ("face past the vertex list", vec![file("past.obj", format!("{tri}f 1 2 4\n").as_bytes())], "past.obj:4: face vertex index out of bounds"),
        ("relative face index past the start", vec![file("neg.obj", format!("{tri}f -1 -2 -4\n").as_bytes())], "neg.obj:4: face vertex index out of bounds"),
        ("missing MTL", vec![file("nomtl.obj", format!("mtllib gone.mtl\n{tri}f 1 2 3\n").as_bytes())], "cannot read material library"),
        ("MTL Kd with two numbers", vec![
            { file("two.mtl", b"newmtl m\nKd 0.5 0.5\n"); file("kd2.obj", format!("mtllib two.mtl\n{tri}usemtl m\nf 1 2 3\n").as_bytes()) }
        ], "two.mtl:2: Kd: expected 1 or 3 numbers, got 2"),
        ("NaN coordinate", vec![file("nan.obj", b"v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n")], "nan.obj:3"),
        ("infinite coordinate", vec![file("inf.obj", b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n")], "non-finite coordinate"),
        ("huge coordinate", vec![file("huge.obj", b"v 0 0 0\nv 1e31 0 0\nv 0 1 0\nf 1 2 3\n")], "a vertex coordinate exceeds 1e30"),
        ("zero-area triangles only", vec![file("line.obj", b"v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n")], "all 1 triangles have zero area"),
        ("size 0", vec!["--size".into(), "0x64".into()], "width and height must be at least 1"),
        ("size above 16384", vec!["--size".into(), "16385x8".into()], "limited to 16384"),
        ("size above 2^26 pixels", vec!["--size".into(), "16384x8192".into()], "at most 67108864 pixels"),
        ("size not a number", vec!["--size".into(), "8x8x8".into()], "bad number"),
        ("scene size 0", vec![file("s0.toml", b"size = [0, 8]\n[[object]]\nprimitive = \"cube\"\n")], "s0.toml: size: invalid image size 0x8"),
        ("memory budget", vec![file("huge.toml", b"[[object]]\nprimitive = \"sphere\"\nstacks = 4096\nslices = 4096\n")], "huge.toml: object[0].stacks/slices: a 4096x4096 sphere (33546240 triangles) brings the scene to about 9.7 GiB"),
        ("memory budget, plane", vec![file("plane.toml", b"[[object]]\nprimitive = \"plane\"\ndivisions = 4000\n")], "object[0].divisions: a 4000x4000 plane"),
        ("tessellation 0", vec![file("t0.toml", b"[[object]]\nprimitive = \"sphere\"\nstacks = 0\n")], "object[0]: tessellation 0x0 outside 1..=4096"),
        ("unknown top-level key", vec![file("k1.toml", b"shading = \"flat\"\nzoom = 2\n")], "k1.toml:2: unknown field `zoom`"),
        ("unknown object key", vec![file("k2.toml", b"[[object]]\nprimitive = \"cube\"\n\ncolour = 1\n")], "k2.toml:4: unknown field `colour`"),
        ("unknown camera key", vec![file("k3.toml", b"[camera]\nlens = 3\n[[object]]\nprimitive = \"cube\"\n")], "k3.toml:2: unknown field `lens`"),
        ("truncated scene", vec![file("tr.toml", b"[[object]]\nprimitive = \"cu")], "tr.toml:2:"),
        ("non-UTF-8 scene", vec![file("latin1.toml", b"# caf\xe9\n")], "latin1.toml:1: not UTF-8 text"),
        ("mesh is a device", vec![file("dev.toml", b"[[object]]\nmesh = \"/dev/zero\"\n")], "/dev/zero: not a regular file"),
        ("mesh is missing", vec![file("gone.toml", b"[[object]]\nmesh = \"gone.obj\"\n")], "gone.obj: No such file"),
        ("transform overflows", vec![file("big.toml", b"[[object]]\nprimitive = \"cube\"\nscale = 1e30\ntranslate = [1e30, 0, 0]\n")], "after the object's transform"),
        ("transform not finite", vec![file("inf.toml", b"[[object]]\nprimitive = \"cube\"\nscale = 1e39\n")], "transform (scale/rotate/translate) is not finite"),
        ("input is a directory", vec![d.join("sub.obj").to_str().unwrap().to_string()], "sub.obj: is a directory"),
        ("output parent is a file", vec!["-o".into(), d.join("plain-file/x.png").to_str().unwrap().into()], "plain-file/x.png: Not a directory"),
        ("output is a directory", vec!["-o".into(), d.to_str().unwrap().into()], "Is a directory"),
        ("output directory missing", vec!["-o".into(), "/nonexistent-dir/x.png".into()], "/nonexistent-dir/x.png"),
        ("too many threads", vec!["--threads".into(), "100000".into()], "--threads: at most 1024, got 100000"),
        ("zero frames", vec!["--frames".into(), "0".into()], "--frames must be at least 1"),
        ("unknown flag", vec!["--bogus".into()], "unexpected argument '--bogus'"),
        ("missing flag value", vec!["--shading".into()], "a value is required for '--shading"),
        ("bad enum value", vec!["--shading".into(), "smooth".into()], "smooth"),
    ];
    std::fs::create_dir_all(d.join("sub.obj")).unwrap();
    for (what, args, needle) in &cases {
        let out = d.join(format!("out-{}.png", what.replace(' ', "-")));
        let mut argv: Vec<String> = vec!["render".into()];
        argv.extend(args.iter().cloned());
        if !args.iter().any(|a| a == "-o") {
            argv.extend(["-o".into(), out.to_str().unwrap().into()]);
            if !args.iter().any(|a| a == "--size") {
                argv.extend(["--size".into(), "16x16".into()]);
            }
        }
        let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
        let o = illume(&argv);
        let err = String::from_utf8_lossy(&o.stderr);
        // The table of messages (`cargo test --test integration bad_input_table -- --nocapture`).
        eprintln!("| {what} | `{}` |", err.trim_end());
        assert_eq!(
            o.status.code(),
            Some(1),
            "{what}: exit code, stderr {err:?}"
        );
        assert!(err.starts_with("illume: error: "), "{what}: {err:?}");
        assert!(
            err.contains(needle),
            "{what}: stderr {err:?} lacks {needle:?}"
        );
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{what}: one line: {err:?}"
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(
            o.stdout.is_empty(),
            "{what}: stdout {:?}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert!(
            !out.exists(),
            "{what}: {} must not be written",
            out.display()
        );
        assert_no_leftovers(&out);
    }
}

/// Inputs that look wrong but are legal render (exit 0): a missing texture (illume reads no
/// textures), degenerate triangles among good ones, coordinates of 1e20, non-UTF-8 paths.
#[cfg(unix)]
#[test]
fn awkward_but_legal_inputs_render() {
    use std::os::unix::ffi::OsStrExt;
    let t = Scratch::new("cli");
    let d = t.path();
    std::fs::write(d.join("tex.mtl"), "newmtl m\nKd 1 0 0\nmap_Kd gone.png\n").unwrap();
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    // Issue 38: a map whose image is missing is an error naming the MTL line and the file.
    let input = d.join("tex.obj");
    std::fs::write(&input, format!("mtllib tex.mtl\n{tri}usemtl m\nf 1 2 3\n")).unwrap();
    let out = d.join("tex.png");
    let o = illume(&[
        "render",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(
        &o,
        "tex.mtl:3: map_Kd gone.png: cannot read the image",
        &out,
    );
    for (name, body) in [
        (
            "degen.obj",
            format!("{tri}v 2 0 0\nf 1 2 3\nf 1 2 4\nf 2 2 2\n"),
        ),
        (
            "big.obj",
            "v 0 0 0\nv 1e20 0 0\nv 0 1e20 0\nf 1 2 3\n".into(),
        ),
    ] {
        let input = d.join(name);
        std::fs::write(&input, body).unwrap();
        let out = d.join(format!("{name}.png"));
        let o = illume(&[
            "render",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "16x16",
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(out.exists(), "{name}");
    }
    // Non-UTF-8 input and output names.
    let input = d.join(std::ffi::OsStr::from_bytes(b"tri\xff.obj"));
    std::fs::write(&input, format!("{tri}f 1 2 3\n")).unwrap();
    let out = d.join(std::ffi::OsStr::from_bytes(b"out\xfe.png"));
    let o = illume_os(&[
        "render".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--size".as_ref(),
        "16x16".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    // A missing non-UTF-8 input: one line naming it (lossily), exit 1.
    let gone = d.join(std::ffi::OsStr::from_bytes(b"gone\xff.obj"));
    let out = d.join("never.png");
    let o = illume_os(&[
        "render".as_ref(),
        gone.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert_clean_failure(&o, "gone\u{fffd}.obj", &out);
    // Writing to /dev/null writes into it and leaves the device alone.
    let o = illume(&["render", "--size", "16x16", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
}
