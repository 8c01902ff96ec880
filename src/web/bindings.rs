//! The methods the page calls through wasm-bindgen: loading models, the controls' setters,
//! rendering and reading the pixels back.

use std::path::Path;

use glam::Vec3;
use wasm_bindgen::prelude::*;

use super::assets::{bounds, builtin_objects, BUILTINS};
use super::settings::{LightKind, LightSettings, MaterialSettings};
use super::{finite, frequency, js_err, WebRenderer, MAX_WEB_SIZE};
use crate::clock::Instant;
use crate::render::FrameStats;
use crate::scene::{obj, Frequency, Scene};

impl Default for WebRenderer {
    fn default() -> Self {
        Self::new()
    }
}

#[wasm_bindgen]
impl WebRenderer {
    /// A renderer showing the teapot at 640×480 in the common scene.
    #[wasm_bindgen(constructor)]
    pub fn new() -> WebRenderer {
        console_error_panic_hook::set_once();
        let (objects, has_mtl) = builtin_objects("teapot").expect("teapot is built in");
        let base = Scene::around(objects).expect("teapot has vertices");
        let (center, radius) = bounds(&base.objects);
        WebRenderer {
            model: "teapot".into(),
            base,
            center,
            radius,
            has_file_materials: has_mtl,
            use_file_materials: has_mtl,
            warning: String::new(),
            mtl_files: Vec::new(),
            width: 640,
            height: 480,
            shading: Frequency::Fragment,
            compare: None,
            split: 0.5,
            material: MaterialSettings::default(),
            light: LightSettings::default(),
            ambient: 1.0,
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            rgba: vec![0; 640 * 480 * 4],
            stats: FrameStats::default(),
            setup_ms: 0.0,
            encode_ms: 0.0,
        }
    }

    /// Names of the built-in models, in menu order.
    pub fn builtin_models() -> Vec<String> {
        BUILTINS.iter().map(|b| b.0.to_string()).collect()
    }

    /// Loads a built-in model (see [`WebRenderer::builtin_models`]). Models with an MTL file
    /// switch to their file materials (and texture maps).
    pub fn load_builtin(&mut self, name: &str) -> Result<(), JsError> {
        let (objects, has_mtl) = builtin_objects(name)
            .ok_or_else(|| JsError::new(&format!("unknown built-in model {name:?}")))?;
        self.set_objects(name, objects, has_mtl)?;
        self.use_file_materials = has_mtl;
        self.warning.clear();
        Ok(())
    }

    /// Offers an MTL file that the next [`WebRenderer::load_obj`] may name in `mtllib`.
    pub fn add_mtl(&mut self, name: &str, bytes: &[u8]) {
        self.mtl_files.retain(|(n, _)| n != name);
        self.mtl_files.push((name.to_string(), bytes.to_vec()));
    }

    /// Forgets the MTL files given by [`WebRenderer::add_mtl`].
    pub fn clear_mtl(&mut self) {
        self.mtl_files.clear();
    }

    /// Loads a user's glTF (`.gltf` or `.glb`) from its bytes, with the files it names
    /// (buffers, images) given by [`WebRenderer::add_mtl`]; `name` is used in messages. Its
    /// meshes and materials are drawn under the page's camera and lights. On error (one line
    /// naming the file) the current model stays.
    pub fn load_gltf(&mut self, name: &str, bytes: &[u8]) -> Result<(), JsError> {
        let side = |p: &Path| {
            let file = p.file_name().map(|f| f.to_string_lossy().into_owned());
            self.mtl_files
                .iter()
                .find(|(n, _)| Some(n) == file.as_ref() || Path::new(n) == p)
                .map(|(_, b)| b.clone())
                .ok_or_else(|| "not given (drop it together with the glTF)".to_string())
        };
        let g =
            crate::scene::gltf::load_gltf_bytes(Path::new(name), bytes, &side).map_err(js_err)?;
        self.set_objects(name, g.objects, true)?;
        self.warning = String::new();
        Ok(())
    }

    /// Loads a user's OBJ from its bytes; `name` is used in messages. On error (a message
    /// naming the file and, where known, the line) the current model stays. A material
    /// library that was not given with [`WebRenderer::add_mtl`] is left out (the default
    /// material is used) and reported by [`WebRenderer::warning`].
    pub fn load_obj(&mut self, name: &str, bytes: &[u8]) -> Result<(), JsError> {
        let missing = std::cell::RefCell::new(Vec::new());
        let opts = obj::ObjOptions {
            skip_unreadable_maps: true,
            ..Default::default()
        };
        let objects = obj::load_obj_bytes_with(Path::new(name), bytes, &opts, |p| {
            let file = p.file_name().map(|f| f.to_string_lossy().into_owned());
            match self
                .mtl_files
                .iter()
                .find(|(n, _)| Some(n) == file.as_ref() || Path::new(n) == p)
            {
                Some((_, b)) => Ok(b.clone()),
                None => {
                    missing.borrow_mut().push(p.display().to_string());
                    // A library left out is read as empty (default material); an image
                    // left out is skipped (`skip_unreadable_maps`): the model renders
                    // untextured, with the warning below.
                    let mtl = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("mtl"));
                    if mtl {
                        Ok(Vec::new())
                    } else {
                        Err("not given".into())
                    }
                }
            }
        })
        .map_err(js_err)?;
        let missing = missing.into_inner();
        let has_mtl = objects
            .iter()
            .any(|o| o.material != obj::default_material());
        self.set_objects(name, objects, has_mtl)?;
        self.warning = if missing.is_empty() {
            String::new()
        } else {
            format!(
                "{} not given: left out (drop the .mtl and its images together with the .obj)",
                missing.join(", ")
            )
        };
        Ok(())
    }

    /// A note about the last load (e.g. a missing material library), or "".
    pub fn warning(&self) -> String {
        self.warning.clone()
    }

    /// Name of the loaded model.
    pub fn model_name(&self) -> String {
        self.model.clone()
    }

    /// Triangles in the loaded model.
    pub fn triangle_count(&self) -> u32 {
        self.base
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count() as u32)
            .sum()
    }

    /// Whether the loaded model brought its own (MTL) materials.
    pub fn has_file_materials(&self) -> bool {
        self.has_file_materials
    }

    /// Whether the file's materials are used (else the custom material).
    pub fn uses_file_materials(&self) -> bool {
        self.use_file_materials
    }

    /// Use the file's MTL materials (`true`, where it has them) or the custom material.
    pub fn set_file_materials(&mut self, on: bool) {
        self.use_file_materials = on && self.has_file_materials;
    }

    /// Image size, 1..=4096 on each side.
    pub fn set_size(&mut self, width: u32, height: u32) -> Result<(), JsError> {
        if !(1..=MAX_WEB_SIZE).contains(&width) || !(1..=MAX_WEB_SIZE).contains(&height) {
            return Err(JsError::new(&format!(
                "size {width}x{height}: each side must be 1 to {MAX_WEB_SIZE}"
            )));
        }
        self.width = width;
        self.height = height;
        self.rgba = vec![0; (width * height * 4) as usize];
        Ok(())
    }

    /// Shading frequency: `flat`, `gouraud` or `phong`.
    pub fn set_shading(&mut self, name: &str) -> Result<(), JsError> {
        self.shading = frequency(name)?;
        Ok(())
    }

    /// Second frequency for the split view (`""` turns the split off).
    pub fn set_compare(&mut self, name: &str) -> Result<(), JsError> {
        self.compare = if name.is_empty() {
            None
        } else {
            Some(frequency(name)?)
        };
        Ok(())
    }

    /// Where the split view divides, as a fraction of the width (clamped to [0, 1]).
    pub fn set_split(&mut self, fraction: f32) {
        if fraction.is_finite() {
            self.split = fraction.clamp(0.0, 1.0);
        }
    }

    /// The column where the split view's second frequency starts.
    pub fn split_column(&self) -> u32 {
        ((self.split * self.width as f32).round() as u32).min(self.width)
    }

    /// Reflection model of the custom material: `phong`, `blinn-phong`, `lambert` or
    /// `cook-torrance`.
    pub fn set_reflection(&mut self, name: &str) -> Result<(), JsError> {
        self.material.model = match name {
            "phong" => "phong",
            "blinn-phong" => "blinn-phong",
            "lambert" => "lambert",
            "cook-torrance" => "cook-torrance",
            _ => {
                return Err(JsError::new(&format!(
                    "unknown reflection model {name:?} (phong, blinn-phong, lambert, cook-torrance)"
                )))
            }
        };
        Ok(())
    }

    /// Coefficients of the custom material: grey ka and ks, RGB kd, exponent n (Phong,
    /// Blinn–Phong).
    pub fn set_coefficients(
        &mut self,
        ka: f32,
        kd_r: f32,
        kd_g: f32,
        kd_b: f32,
        ks: f32,
        n: f32,
    ) -> Result<(), JsError> {
        finite("material", &[ka, kd_r, kd_g, kd_b, ks, n])?;
        let m = &mut self.material;
        m.ka = ka;
        m.kd = Vec3::new(kd_r, kd_g, kd_b);
        m.ks = ks;
        m.n = n;
        Ok(())
    }

    /// Cook–Torrance: roughness m (Beckmann RMS slope, or GGX α), `metal` one of `copper`,
    /// `gold`, `silver`, `aluminium`, or `""` for a dielectric of index `ior`.
    pub fn set_cook_torrance(
        &mut self,
        roughness: f32,
        ggx: bool,
        metal: &str,
        ior: f32,
    ) -> Result<(), JsError> {
        finite("cook-torrance", &[roughness, ior])?;
        let m = &mut self.material;
        m.roughness = roughness;
        m.ggx = ggx;
        m.ior = ior;
        m.metal = if metal.is_empty() {
            None
        } else {
            Some(
                crate::brdf::METALS
                    .iter()
                    .find(|x| x.0 == metal)
                    .map(|x| x.0)
                    .ok_or_else(|| JsError::new(&format!("unknown metal {metal:?}")))?,
            )
        };
        Ok(())
    }

    /// Two-sided lighting (`abs(N·L)`) for the custom material.
    pub fn set_two_sided(&mut self, on: bool) {
        self.material.two_sided = on;
    }

    /// Ambient intensity `Ia` (grey).
    pub fn set_ambient(&mut self, ia: f32) -> Result<(), JsError> {
        finite("ambient", &[ia])?;
        self.ambient = ia;
        Ok(())
    }

    /// Light type: `directional`, `point`, `spot` or `area`.
    pub fn set_light_type(&mut self, name: &str) -> Result<(), JsError> {
        self.light.kind = match name {
            "directional" => LightKind::Directional,
            "point" => LightKind::Point,
            "spot" => LightKind::Spot,
            "area" => LightKind::Area,
            _ => {
                return Err(JsError::new(&format!(
                    "unknown light type {name:?} (directional, point, spot, area)"
                )))
            }
        };
        Ok(())
    }

    /// Direction toward the directional light (L, need not be unit).
    pub fn set_light_direction(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsError> {
        finite("light direction", &[x, y, z])?;
        self.light.toward = Vec3::new(x, y, z);
        Ok(())
    }

    /// Position of the point, spot or area light, in radii about the model's centre.
    pub fn set_light_position(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsError> {
        finite("light position", &[x, y, z])?;
        self.light.position = Vec3::new(x, y, z);
        Ok(())
    }

    /// Point the spot light aims at, in radii about the model's centre (default the centre).
    pub fn set_spot_aim(&mut self, x: f32, y: f32, z: f32) -> Result<(), JsError> {
        finite("spot aim", &[x, y, z])?;
        self.light.aim = Vec3::new(x, y, z);
        Ok(())
    }

    /// Light colour (RGB) and intensity (a factor on it).
    pub fn set_light_intensity(
        &mut self,
        intensity: f32,
        r: f32,
        g: f32,
        b: f32,
    ) -> Result<(), JsError> {
        finite("light intensity", &[intensity, r, g, b])?;
        self.light.intensity = intensity;
        self.light.colour = Vec3::new(r, g, b);
        Ok(())
    }

    /// Warn spot: exponent p of (−L·L′)^p, cone half-angle δ in degrees (0 = no cone) and
    /// its soft edge in degrees.
    pub fn set_spot(
        &mut self,
        exponent: f32,
        cone_deg: f32,
        soft_edge_deg: f32,
    ) -> Result<(), JsError> {
        finite("spot", &[exponent, cone_deg, soft_edge_deg])?;
        self.light.exponent = exponent;
        self.light.cone = cone_deg;
        self.light.soft_edge = soft_edge_deg;
        Ok(())
    }

    /// Warn flaps in world axes, in radii about the centre: light reaches only points with
    /// x ∈ [x0, x1], y ∈ [y0, y1], z ∈ [z0, z1]. `on = false` removes them.
    #[allow(clippy::too_many_arguments)]
    pub fn set_flaps(
        &mut self,
        on: bool,
        x0: f32,
        x1: f32,
        y0: f32,
        y1: f32,
        z0: f32,
        z1: f32,
    ) -> Result<(), JsError> {
        finite("flaps", &[x0, x1, y0, y1, z0, z1])?;
        self.light.flaps = on.then_some([[x0, x1], [y0, y1], [z0, z1]]);
        Ok(())
    }

    /// Area light: side of the square in radii, and specular samples (1..=256).
    pub fn set_area(&mut self, size: f32, samples: u32) -> Result<(), JsError> {
        finite("area size", &[size])?;
        if size <= 0.0 {
            return Err(JsError::new("area size: must be > 0"));
        }
        self.light.area_size = size;
        self.light.area_samples = samples.clamp(1, 256);
        Ok(())
    }

    /// Camera orbit about the model's centre: yaw and pitch in degrees (pitch clamped to
    /// ±89°), zoom a factor on the fitted distance (clamped to [0.2, 20]). (0, 0, 1) is the
    /// common scene's camera.
    pub fn set_orbit(&mut self, yaw_deg: f32, pitch_deg: f32, zoom: f32) -> Result<(), JsError> {
        finite("orbit", &[yaw_deg, pitch_deg, zoom])?;
        self.yaw = yaw_deg.rem_euclid(360.0);
        self.pitch = pitch_deg.clamp(-89.0, 89.0);
        self.zoom = zoom.clamp(0.2, 20.0);
        Ok(())
    }

    /// Renders the frame (twice in the split view) into the RGBA buffer and returns the
    /// wall time in milliseconds, scene set-up and sRGB encoding included. An error (bad
    /// light or material parameters) leaves the previous image.
    pub fn render(&mut self) -> Result<f64, JsError> {
        let t0 = Instant::now();
        let scene = self.scene()?;
        let w = self.width;
        self.setup_ms = 0.0;
        self.encode_ms = 0.0;
        self.stats = match self.compare {
            None => self.render_part(&scene, self.shading, 0, w)?,
            Some(second) => {
                let split = self.split_column();
                let mut a = self.render_part(&scene, self.shading, 0, split)?;
                let b = self.render_part(&scene, second, split, w)?;
                a.clear_ms += b.clear_ms;
                a.frame_ms += b.frame_ms;
                a.draw.add(&b.draw);
                a
            }
        };
        Ok(t0.elapsed().as_secs_f64() * 1e3)
    }

    /// The pipeline time of the last render in milliseconds (clear + draws, as the CLI's
    /// `--stats` `frame_ms`; both halves in the split view).
    pub fn frame_ms(&self) -> f64 {
        self.stats.frame_ms
    }

    /// Of the last render: time in [`crate::render::Renderer::new`] (world-space meshes,
    /// framebuffer allocation), in milliseconds.
    pub fn setup_ms(&self) -> f64 {
        self.setup_ms
    }

    /// Of the last render: time spent encoding the framebuffer to RGBA8 sRGB, in milliseconds.
    pub fn encode_ms(&self) -> f64 {
        self.encode_ms
    }

    /// Fragments shaded in the last render.
    pub fn fragments_shaded(&self) -> f64 {
        self.stats.draw.fragments_shaded as f64
    }

    /// Triangles culled (back faces, outside the view, zero area) in the last render.
    pub fn triangles_culled(&self) -> f64 {
        self.stats.draw.culled as f64
    }

    /// Image width.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Address of the RGBA8 image (row 0 at the top) in wasm memory. It moves when the
    /// memory grows or the size changes: take it after every [`WebRenderer::render`].
    pub fn pixels_ptr(&self) -> *const u8 {
        self.rgba.as_ptr()
    }

    /// Length of the RGBA8 image in bytes (width × height × 4).
    pub fn pixels_len(&self) -> usize {
        self.rgba.len()
    }

    /// A copy of the RGBA8 image (for tests; the page uses [`WebRenderer::pixels_ptr`]).
    pub fn pixels(&self) -> Vec<u8> {
        self.rgba.clone()
    }
}
