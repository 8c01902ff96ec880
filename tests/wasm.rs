//! The browser API (`illume::web`) in a real browser (headless Chromium through
//! wasm-bindgen-test-runner + chromedriver):
//!
//! ```sh
//! CHROMEDRIVER=/usr/bin/chromedriver CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
//!   cargo test --manifest-path web/wasm-tests/Cargo.toml --release --target wasm32-unknown-unknown
//! ```
//!
//! Expected pixel values are closed forms worked out by hand below, encoded to 8-bit sRGB
//! (code = round(255·(1.055·c^(1/2.4) − 0.055))): they hold whatever the platform's libm.
#![cfg(target_arch = "wasm32")]

use illume::web::WebRenderer;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

/// RGBA at (x, y).
fn px(r: &WebRenderer, x: u32, y: u32) -> [u8; 4] {
    let p = r.pixels();
    let i = ((y * r.width() + x) * 4) as usize;
    [p[i], p[i + 1], p[i + 2], p[i + 3]]
}

/// The unit sphere (16 × 32), 65 × 65 so that the centre pixel's ray hits the vertex (0, 0, 1)
/// where N = V = +Z; Phong ka 0.1, kd 0.4, ks 0.3, n 32; Ia = 1; a white light of intensity 1.
fn sphere() -> WebRenderer {
    let mut r = WebRenderer::new();
    r.load_builtin("sphere").unwrap();
    r.set_size(65, 65).unwrap();
    r.set_coefficients(0.1, 0.4, 0.4, 0.4, 0.3, 32.0).unwrap();
    r
}

// sRGB codes of the linear values used below (by hand):
// 0.8: 0.8^(1/2.4) = 0.911213 → 1.055·0.911213 − 0.055 = 0.906330 → ·255 = 231.1 → 231
// 0.1: 0.1^(1/2.4) = 0.383119 → 0.349191 → 89.04 → 89
// 0.6: 0.6^(1/2.4) = 0.808322 → 0.797780 → 203.4 → 203
const LIT: u8 = 231; // ka·Ia + kd·(N·L) + ks·(R·V)^n = 0.1 + 0.4 + 0.3 with N·L = R·V = 1
const AMBIENT: u8 = 89; // ka·Ia = 0.1 (unlit by the spot)

#[wasm_bindgen_test]
fn default_view_is_the_teapot_on_the_common_background() {
    let mut r = WebRenderer::new();
    assert_eq!(r.model_name(), "teapot");
    let ms = r.render().unwrap();
    assert!(ms.is_finite() && ms > 0.0, "frame time {ms}");
    assert!(r.frame_ms() > 0.0 && r.frame_ms() <= ms);
    assert_eq!(r.pixels_len(), 640 * 480 * 4);
    assert_eq!(r.pixels().len(), r.pixels_len());
    // The common background, sRGB (32, 32, 48), in the corners.
    assert_eq!(px(&r, 0, 0), [32, 32, 48, 255]);
    assert_eq!(px(&r, 639, 479), [32, 32, 48, 255]);
    // The teapot covers the centre and is lit.
    let c = px(&r, 320, 240);
    assert_ne!(c, [32, 32, 48, 255]);
    assert!(r.fragments_shaded() > 10_000.0);
}

#[wasm_bindgen_test]
fn centre_of_the_sphere_has_the_closed_form_value() {
    let mut r = sphere();
    r.set_light_direction(0.0, 0.0, 1.0).unwrap(); // L = V = N at the centre
    for freq in ["phong", "gouraud"] {
        r.set_shading(freq).unwrap();
        r.render().unwrap();
        assert_eq!(px(&r, 32, 32), [LIT, LIT, LIT, 255], "{freq}");
    }
    // Flat shading evaluates at the face centroid with the face normal: darker than the peak.
    r.set_shading("flat").unwrap();
    r.render().unwrap();
    assert!(px(&r, 32, 32)[0] < LIT);
    // Lambert, kd 0.6, ka 0: kd·(N·L) = 0.6 → 203.
    r.set_reflection("lambert").unwrap();
    r.set_coefficients(0.0, 0.6, 0.6, 0.6, 0.0, 1.0).unwrap();
    r.set_shading("phong").unwrap();
    r.render().unwrap();
    assert_eq!(px(&r, 32, 32), [203, 203, 203, 255]);
}

#[wasm_bindgen_test]
fn warn_spot_cone_and_flaps_cut_the_light_off() {
    let mut r = sphere();
    r.set_light_type("spot").unwrap();
    r.set_light_position(0.0, 0.0, 3.0).unwrap(); // on the axis, aimed at the centre
    r.set_spot(4.0, 10.0, 0.0).unwrap();
    r.render().unwrap();
    // Centre: on the axis, (−L·L′)^p = 1, so the same as the directional light.
    assert_eq!(px(&r, 32, 32), [LIT, LIT, LIT, 255]);
    // 20 px right of the centre the surface point is about 15° off the axis seen from the
    // light: outside the 10° cone, only ambient.
    assert_eq!(px(&r, 52, 32), [AMBIENT, AMBIENT, AMBIENT, 255]);
    // A wide cone lights it again.
    r.set_spot(0.0, 60.0, 0.0).unwrap();
    r.render().unwrap();
    assert!(px(&r, 52, 32)[0] > AMBIENT + 20);
    // Flaps x ∈ [0.2, 2] radii: the centre (x = 0) is cut off, the right side is not.
    r.set_flaps(true, 0.2, 2.0, -2.0, 2.0, -2.0, 2.0).unwrap();
    r.render().unwrap();
    assert_eq!(px(&r, 32, 32), [AMBIENT, AMBIENT, AMBIENT, 255]);
    assert!(px(&r, 52, 32)[0] > AMBIENT + 20);
}

#[wasm_bindgen_test]
fn split_view_composes_the_two_frequencies() {
    let mut r = WebRenderer::new();
    r.set_size(160, 120).unwrap();
    r.set_shading("flat").unwrap();
    r.render().unwrap();
    let flat = r.pixels();
    r.set_shading("phong").unwrap();
    r.render().unwrap();
    let phong = r.pixels();
    assert_ne!(flat, phong, "the frequencies differ");
    r.set_shading("flat").unwrap();
    r.set_compare("phong").unwrap();
    r.set_split(0.5);
    assert_eq!(r.split_column(), 80);
    r.render().unwrap();
    let split = r.pixels();
    for y in 0..120usize {
        for x in 0..160usize {
            let i = (y * 160 + x) * 4;
            let want = if x < 80 { &flat } else { &phong };
            assert_eq!(&split[i..i + 4], &want[i..i + 4], "pixel ({x}, {y})");
        }
    }
    r.set_compare("").unwrap();
    r.render().unwrap();
    assert_eq!(r.pixels(), flat);
}

#[wasm_bindgen_test]
fn a_bad_obj_is_an_error_and_the_model_stays() {
    let mut r = WebRenderer::new();
    r.set_size(80, 60).unwrap();
    r.render().unwrap();
    let before = r.pixels();
    let err = r
        .load_obj("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
        .map(|_| ())
        .unwrap_err();
    let msg: String = js_sys::Error::from(wasm_bindgen::JsValue::from(err))
        .message()
        .into();
    // The file, the line of the bad face, and what is wrong.
    assert!(msg.starts_with("bad.obj:4:"), "{msg}");
    assert_eq!(r.model_name(), "teapot");
    r.render().unwrap();
    assert_eq!(r.pixels(), before);
    // Text that is not an OBJ at all.
    assert!(r.load_obj("notes.obj", b"hello\nworld\n").is_err());
    assert_eq!(r.model_name(), "teapot");
    // A good one loads (a missing MTL is a warning, not an error).
    r.load_obj(
        "tri.obj",
        b"mtllib missing.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    assert_eq!(r.model_name(), "tri.obj");
    assert_eq!(r.triangle_count(), 1);
    assert!(r.warning().contains("missing.mtl"), "{}", r.warning());
    r.render().unwrap();
    assert_ne!(r.pixels(), before);
}

#[wasm_bindgen_test]
fn obj_with_its_mtl_uses_the_file_material() {
    let mut r = WebRenderer::new();
    r.set_size(33, 33).unwrap();
    r.add_mtl("red.mtl", b"newmtl red\nillum 0\nKd 1 0 0\n");
    r.load_obj(
        "quad.obj",
        b"mtllib red.mtl\nusemtl red\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
    assert!(r.has_file_materials() && r.uses_file_materials());
    assert_eq!(r.warning(), "");
    r.render().unwrap();
    assert_eq!(px(&r, 16, 16), [255, 0, 0, 255]); // unlit Kd (1, 0, 0)
    r.set_file_materials(false); // the custom Phong material instead
    r.render().unwrap();
    assert_ne!(px(&r, 16, 16), [255, 0, 0, 255]);
}

/// Issue 38: an OBJ with its MTL and image, given to the page, renders textured. Unlit Kd 1
/// under a one-texel map of sRGB (188, 255, 0): the pixel shows the texel's codes again.
#[wasm_bindgen_test]
fn obj_with_its_mtl_and_image_renders_textured() {
    let mut r = WebRenderer::new();
    r.set_size(33, 33).unwrap();
    r.add_mtl("t.mtl", b"newmtl t\nillum 0\nKd 1 1 1\nmap_Kd texel.png\n");
    let quad = b"mtllib t.mtl\nusemtl t\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
                 vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    r.load_obj("quad.obj", quad).unwrap();
    assert!(r.warning().contains("texel.png"), "{}", r.warning());
    r.render().unwrap();
    assert_eq!(px(&r, 16, 16), [255, 255, 255, 255]); // the image was not given: untextured
    r.add_mtl("texel.png", include_bytes!("data/texel-188-255-0.png"));
    r.load_obj("quad.obj", quad).unwrap();
    assert_eq!(r.warning(), "");
    r.render().unwrap();
    assert_eq!(px(&r, 16, 16), [188, 255, 0, 255]);
}

#[wasm_bindgen_test]
fn every_builtin_renders_and_orbit_returns_to_the_same_pixels() {
    let mut r = WebRenderer::new();
    r.set_size(96, 72).unwrap();
    for name in WebRenderer::builtin_models() {
        r.load_builtin(&name).unwrap();
        r.render().unwrap();
        let p = r.pixels();
        let covered = p.chunks_exact(4).filter(|c| c[..3] != [32, 32, 48]).count();
        assert!(covered > 300, "{name}: {covered} pixels covered");
        r.set_orbit(40.0, 20.0, 1.5).unwrap();
        r.render().unwrap();
        assert_ne!(r.pixels(), p, "{name}: orbit changes the view");
        r.set_orbit(0.0, 0.0, 1.0).unwrap();
        r.render().unwrap();
        assert_eq!(r.pixels(), p, "{name}: back at rest");
    }
    assert!(r.load_builtin("no-such-model").is_err());
}

#[wasm_bindgen_test]
fn every_light_and_model_renders_and_bad_parameters_are_errors() {
    let mut r = WebRenderer::new();
    r.set_size(64, 48).unwrap();
    for light in ["directional", "point", "spot", "area"] {
        r.set_light_type(light).unwrap();
        for model in ["phong", "blinn-phong", "lambert", "cook-torrance"] {
            r.set_reflection(model).unwrap();
            r.render().unwrap_or_else(|_| panic!("{light} {model}"));
        }
    }
    r.set_cook_torrance(0.2, true, "gold", 1.5).unwrap();
    r.render().unwrap();
    assert!(r.set_cook_torrance(0.2, false, "brass", 1.5).is_err());
    let before = r.pixels();
    r.set_light_type("spot").unwrap();
    r.set_spot(8.0, 120.0, 0.0).unwrap(); // δ must be in (0, 90]
    assert!(r.render().is_err());
    assert_eq!(r.pixels(), before, "an error keeps the previous image");
    r.set_spot(8.0, 30.0, 2.0).unwrap();
    r.render().unwrap();
    assert!(r.set_size(0, 10).is_err());
    assert!(r.set_shading("smooth").is_err());
    assert!(r.set_light_type("laser").is_err());
    assert!(r.set_orbit(f32::NAN, 0.0, 1.0).is_err());
}

#[wasm_bindgen_test]
fn the_srgb_encoder_matches_its_thresholds_here_too() {
    // The code of c is the number of thresholds T[k] = srgb⁻¹((k + 0.5)/255) (as f32) at or
    // below c, computed here directly in f64; checked on a dense grid, at every bucket
    // boundary and around every threshold.
    use illume::internals::output::linear_to_srgb8;
    let thresholds: Vec<f32> = (0..255)
        .map(|k| {
            let s = (k as f64 + 0.5) / 255.0;
            (if s <= 0.040_45 {
                s / 12.92
            } else {
                ((s + 0.055) / 1.055).powf(2.4)
            }) as f32
        })
        .collect();
    let code = |c: f32| thresholds.iter().filter(|&&t| t <= c).count() as u8;
    let mut points: Vec<f32> = (0..=200_000).map(|i| i as f32 / 200_000.0).collect();
    points.extend((0..=4096).map(|b| b as f32 / 4096.0));
    for &t in &thresholds {
        points.extend([t, t.next_down(), t.next_up()]);
    }
    for c in points {
        assert_eq!(linear_to_srgb8(c), code(c), "{c:e}");
    }
    for c in [-1.0, 0.0, 2.0, f32::NAN, f32::INFINITY] {
        assert_eq!(linear_to_srgb8(c), if c >= 1.0 { 255 } else { 0 }, "{c:e}");
    }
}
