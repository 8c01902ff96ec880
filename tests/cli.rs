//! The `illume` binary end to end: renders, statistics, and every error case — exit code ≠ 0,
//! one clear line on stderr, no panic, no output file left behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn illume(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_illume"))
        .args(args)
        .output()
        .expect("run illume")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("illume-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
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
    let out = tmp("show.png");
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
        "\"vertex_ms\":",
        "\"clip_setup_ms\":",
        "\"bin_ms\":",
        "\"raster_shade_ms\":",
        "\"encode_ms\":",
        "\"triangles_in\":",
        "\"culled\":",
        "\"clipped\":",
        "\"fragments_shaded\":",
    ] {
        assert!(line.contains(key), "{key} missing in {line}");
    }
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (96, 64));

    let out = tmp("teapot.png");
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
    let out = tmp("never.png");
    let o = illume(&["render", "no/such/mesh.obj", "-o", out.to_str().unwrap()]);
    assert_clean_failure(&o, "no/such/mesh.obj", &out);

    let bad = tmp("bad.obj");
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

    let o = illume(&["render", "Cargo.lock", "-o", out.to_str().unwrap()]);
    assert_clean_failure(&o, "expected an .obj mesh or a .toml scene file", &out);
}

#[test]
fn sizes_are_refused_before_allocating() {
    let out = tmp("size.png");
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
    let out = tmp("scene.png");
    let scene = tmp("unknown-key.toml");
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

    let empty = tmp("empty.toml");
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
