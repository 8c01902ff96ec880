//! The browser API (feature `web`): a [`WebRenderer`] that the page in `web/` drives through
//! wasm-bindgen.
//!
//! It holds one model (a built-in one or the user's OBJ), the settings of the controls
//! (shading frequency, material, one light, ambient, image size, camera orbit) and an RGBA8
//! framebuffer. [`WebRenderer::render`] rebuilds the scene from the settings, renders it with
//! the same single-threaded pipeline as the native library ([`crate::render::Renderer`]),
//! encodes it to 8-bit sRGB with the same codes as the PNG writer
//! ([`crate::output::linear_to_srgb8`]), and returns the time
//! it took. The page then views
//! the pixels in place: `new ImageData(new Uint8ClampedArray(memory.buffer, ptr, len), w, h)`
//! with [`WebRenderer::pixels_ptr`] and [`WebRenderer::pixels_len`], so no JavaScript touches
//! single pixels.
//!
//! # The default view is the CLI's common scene
//! With the orbit at rest (yaw 0°, pitch 0°, zoom 1), the directional light toward
//! normalize(−1, 1, 1) of intensity 1, `Ia = 1` and the custom material at its defaults
//! (Phong, ka 0.1, kd 0.7, ks 0.5, n 32), the scene is the one `illume render model.obj`
//! builds, so the page shows the pixels of the native PNG (see `web/e2e/check.mjs`).
//!
//! # Units
//! Light positions, spot aim points and flap ranges are given in bounding-sphere radii about
//! the model's centre, so one set of slider values suits every model. Directions are toward
//! the light (`L`), as in the README. Angles are in degrees.
//!
//! # Split view
//! [`WebRenderer::set_compare`] names a second frequency: [`WebRenderer::render`] then renders
//! the frame twice and composes the left part (up to [`WebRenderer::set_split`]) from the
//! first frequency and the rest from the second.

use glam::Vec3;
use wasm_bindgen::prelude::*;

mod assets;
mod bindings;
mod settings;

use crate::clock::Instant;
use crate::output::linear_to_srgb8;
use crate::render::{FrameStats, RenderOptions, Renderer};
use crate::scene::{Camera, Frequency, Object, Scene};
use assets::bounds;
use settings::{LightSettings, MaterialSettings};

/// Largest width or height the page may ask for.
pub const MAX_WEB_SIZE: u32 = 4096;

/// A renderer for the browser page: one model, the control settings and an RGBA8 image.
#[wasm_bindgen]
pub struct WebRenderer {
    model: String,
    /// The model in the common scene (camera fitted, common light).
    base: Scene,
    center: Vec3,
    radius: f32,
    has_file_materials: bool,
    use_file_materials: bool,
    warning: String,
    mtl_files: Vec<(String, Vec<u8>)>,
    width: u32,
    height: u32,
    shading: Frequency,
    compare: Option<Frequency>,
    split: f32,
    material: MaterialSettings,
    light: LightSettings,
    ambient: f32,
    yaw: f32,
    pitch: f32,
    zoom: f32,
    rgba: Vec<u8>,
    stats: FrameStats,
    setup_ms: f64,
    encode_ms: f64,
}

fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn finite(what: &str, v: &[f32]) -> Result<(), JsError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(JsError::new(&format!("{what}: must be finite")))
    }
}

fn frequency(name: &str) -> Result<Frequency, JsError> {
    name.parse().map_err(|e: String| JsError::new(&e))
}

impl WebRenderer {
    fn set_objects(
        &mut self,
        name: &str,
        objects: Vec<Object>,
        has_mtl: bool,
    ) -> Result<(), JsError> {
        let base = Scene::around(objects).map_err(js_err)?;
        base.validate().map_err(js_err)?;
        let (center, radius) = bounds(&base.objects);
        if !(center.is_finite() && radius.is_finite() && radius > 0.0) {
            return Err(JsError::new(&format!(
                "{name}: the model has no extent (all vertices at one point)"
            )));
        }
        self.model = name.to_string();
        self.base = base;
        self.center = center;
        self.radius = radius;
        self.has_file_materials = has_mtl;
        self.use_file_materials = has_mtl;
        Ok(())
    }

    /// The scene the controls describe, with one frequency for every object.
    fn scene(&self) -> Result<Scene, JsError> {
        let mut scene = self.base.clone();
        scene.camera = Camera::orbit(self.center, self.radius, self.yaw, self.pitch, self.zoom);
        scene.lighting = self.light.lighting(self.center, self.radius, self.ambient);
        scene
            .lighting
            .validate()
            .map_err(|e| JsError::new(&format!("light: {e}")))?;
        if !self.use_file_materials {
            let m = self.material.material();
            m.validate()
                .map_err(|e| JsError::new(&format!("material: {e}")))?;
            for o in &mut scene.objects {
                o.material = m.clone();
            }
        }
        Ok(scene)
    }

    /// Renders `freq` and encodes columns `x0..x1` into the RGBA buffer.
    fn render_part(
        &mut self,
        scene: &Scene,
        freq: Frequency,
        x0: u32,
        x1: u32,
    ) -> Result<FrameStats, JsError> {
        let opts = RenderOptions {
            width: self.width,
            height: self.height,
            shading: Some(freq),
            // The page shows colour only.
            keep_depth: false,
            ..RenderOptions::default()
        };
        let t0 = Instant::now();
        let mut r = Renderer::new(scene, &opts).map_err(js_err)?;
        let t1 = Instant::now();
        let stats = r.frame();
        let t2 = Instant::now();
        let rows = r.framebuffer().to_rows();
        let w = self.width as usize;
        let (x0, x1) = (x0 as usize, x1 as usize);
        for (src, dst) in rows.chunks_exact(w).zip(self.rgba.chunks_exact_mut(w * 4)) {
            for (c, px) in src[x0..x1]
                .iter()
                .zip(dst[x0 * 4..x1 * 4].chunks_exact_mut(4))
            {
                px[0] = linear_to_srgb8(c.x);
                px[1] = linear_to_srgb8(c.y);
                px[2] = linear_to_srgb8(c.z);
                px[3] = 255;
            }
        }
        self.setup_ms += (t1 - t0).as_secs_f64() * 1e3;
        self.encode_ms += t2.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }
}
