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

use std::path::Path;

use glam::{Mat4, Vec3};
use wasm_bindgen::prelude::*;

use crate::brdf::{CookTorrance, Distribution, Fresnel, Material, Reflection};
use crate::light::{
    AreaLight, AreaShape, Attenuation, Cone, DirectionalLight, FlapFrame, Flaps, Light, Lighting,
    PointLight, SpotLight,
};
use crate::output::linear_to_srgb8;
use crate::pipeline::Instant;
use crate::render::{FrameStats, RenderOptions, Renderer};
use crate::scene::{obj, primitives, Camera, Object, Projection, Scene};
use crate::shading::Frequency;

/// Built-in models, in menu order: `(name, OBJ, MTL files by name)`. The primitives have no
/// OBJ and are built in code. The Stanford bunny (2.4 MB of text) is not embedded; the page
/// fetches it and passes it to [`WebRenderer::load_obj`].
type Builtin = (
    &'static str,
    Option<&'static [u8]>,
    &'static [(&'static str, &'static [u8])],
);

const BUILTINS: [Builtin; 6] = [
    (
        "teapot",
        Some(include_bytes!("../models/teapot/teapot.obj")),
        &[],
    ),
    (
        "suzanne",
        Some(include_bytes!("../models/suzanne/suzanne.obj")),
        &[],
    ),
    (
        "spot",
        Some(include_bytes!("../models/spot/spot_textured.obj")),
        &[("spot.mtl", include_bytes!("../models/spot/spot.mtl"))],
    ),
    (
        "cornell-box",
        Some(include_bytes!(
            "../models/cornell-box/CornellBox-Original.obj"
        )),
        &[(
            "CornellBox-Original.mtl",
            include_bytes!("../models/cornell-box/CornellBox-Original.mtl"),
        )],
    ),
    ("sphere", None, &[]),
    ("cube-on-plane", None, &[]),
];

/// Largest width or height the page may ask for.
pub const MAX_WEB_SIZE: u32 = 4096;

/// Which light the single light of the page is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LightKind {
    Directional,
    Point,
    Spot,
    Area,
}

/// Settings of the custom material.
#[derive(Clone, Copy, Debug)]
struct MaterialSettings {
    model: &'static str,
    ka: f32,
    kd: Vec3,
    ks: f32,
    n: f32,
    roughness: f32,
    ggx: bool,
    /// `None`: dielectric of index `ior`; else a metal of [`crate::brdf::METALS`].
    metal: Option<&'static str>,
    ior: f32,
    two_sided: bool,
}

impl Default for MaterialSettings {
    fn default() -> Self {
        MaterialSettings {
            model: "phong",
            ka: 0.1,
            kd: Vec3::splat(0.7),
            ks: 0.5,
            n: 32.0,
            roughness: 0.3,
            ggx: false,
            metal: None,
            ior: 1.5,
            two_sided: false,
        }
    }
}

/// Settings of the light.
#[derive(Clone, Copy, Debug)]
struct LightSettings {
    kind: LightKind,
    /// Toward the light (directional).
    toward: Vec3,
    /// Position in radii about the centre (point, spot, area).
    position: Vec3,
    /// Spot aim point in radii about the centre.
    aim: Vec3,
    colour: Vec3,
    intensity: f32,
    exponent: f32,
    /// Cone half-angle in degrees; 0 = no cone.
    cone: f32,
    soft_edge: f32,
    /// World-frame flap ranges in radii about the centre: x, y, z as [min, max].
    flaps: Option<[[f32; 2]; 3]>,
    /// Side of the square area light in radii.
    area_size: f32,
    area_samples: u32,
}

impl Default for LightSettings {
    fn default() -> Self {
        LightSettings {
            kind: LightKind::Directional,
            toward: Vec3::new(-1.0, 1.0, 1.0),
            position: Vec3::new(-1.5, 2.0, 2.0),
            aim: Vec3::ZERO,
            colour: Vec3::ONE,
            intensity: 1.0,
            exponent: 8.0,
            cone: 0.0,
            soft_edge: 0.0,
            flaps: None,
            area_size: 1.5,
            area_samples: 16,
        }
    }
}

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

/// Centre and radius of the bounding sphere, computed as [`Scene::around`] does.
fn bounds(objects: &[Object]) -> (Vec3, f32) {
    let points = || {
        objects.iter().flat_map(|o| {
            o.mesh
                .positions
                .iter()
                .map(|p| o.transform.transform_point3(*p))
        })
    };
    let (lo, hi) = points().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), q| (lo.min(q), hi.max(q)),
    );
    let center = (lo + hi) * 0.5;
    let radius = points().map(|p| p.distance(center)).fold(0.0f32, f32::max);
    (center, radius)
}

fn builtin_objects(name: &str) -> Option<(Vec<Object>, bool)> {
    let &(name, obj_bytes, mtls) = BUILTINS.iter().find(|b| b.0 == name)?;
    let material = obj::default_material();
    let objects = match (name, obj_bytes) {
        (_, Some(bytes)) => {
            let file = format!("{name}.obj");
            let objects = obj::load_obj_bytes(Path::new(&file), bytes, false, |p| {
                mtls.iter()
                    .find(|(n, _)| Path::new(n) == p)
                    .map(|(_, b)| b.to_vec())
                    .ok_or_else(|| format!("{} is not built in", p.display()))
            })
            .expect("built-in models load");
            return Some((objects, !mtls.is_empty()));
        }
        ("sphere", None) => vec![Object::new(
            "sphere",
            primitives::uv_sphere(16, 32),
            material,
        )],
        _ => {
            let grey = Material::phong(Vec3::splat(0.05), Vec3::splat(0.5), Vec3::ZERO, 1.0);
            vec![
                Object::new("cube", primitives::cube(), material).with_transform(
                    Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0))
                        * Mat4::from_rotation_y(0.5)
                        * Mat4::from_scale(Vec3::splat(0.5)),
                ),
                Object::new("plane", primitives::plane(8), grey)
                    .with_transform(Mat4::from_scale(Vec3::splat(1.5))),
            ]
        }
    };
    Some((objects, false))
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

    /// The camera: the common scene's at rest, else orbiting the bounding-sphere centre.
    fn camera(&self) -> Camera {
        let fitted = Camera::fit_sphere(self.center, self.radius);
        if self.yaw == 0.0 && self.pitch == 0.0 && self.zoom == 1.0 {
            return fitted;
        }
        let r = self.radius.max(1e-6);
        let d = r / 22.5f32.to_radians().sin() / self.zoom;
        let (sy, cy) = self.yaw.to_radians().sin_cos();
        let (sp, cp) = self.pitch.to_radians().sin_cos();
        let eye = self.center + Vec3::new(sy * cp, sp, cy * cp) * d;
        Camera {
            eye,
            target: self.center,
            up: Vec3::Y,
            projection: Projection::Perspective {
                fov_y_deg: 45.0,
                near: (0.9 * (d - r)).max(d * 1e-3),
                far: 1.1 * (d + r),
            },
        }
    }

    fn custom_material(&self) -> Material {
        let m = &self.material;
        let model = match m.model {
            "lambert" => Reflection::Lambert,
            "blinn-phong" => Reflection::BlinnPhong {
                n: m.n,
                normalized: false,
            },
            "cook-torrance" => Reflection::CookTorrance(CookTorrance {
                roughness: m.roughness,
                distribution: if m.ggx {
                    Distribution::Ggx
                } else {
                    Distribution::Beckmann
                },
                fresnel: m
                    .metal
                    .and_then(Fresnel::metal)
                    .unwrap_or(Fresnel::Dielectric { ior: m.ior }),
                ..CookTorrance::default()
            }),
            _ => Reflection::Phong {
                n: m.n,
                normalized: false,
            },
        };
        Material {
            ka: Vec3::splat(m.ka),
            kd: m.kd,
            ks: Vec3::splat(m.ks),
            model,
            two_sided: m.two_sided,
        }
    }

    fn lighting(&self) -> Lighting {
        let l = &self.light;
        let (c, r) = (self.center, self.radius);
        let at = |p: Vec3| c + p * r;
        let intensity = l.colour * l.intensity;
        let light = match l.kind {
            LightKind::Directional => Light::Directional(DirectionalLight {
                direction: -l.toward.normalize_or_zero(),
                intensity,
            }),
            LightKind::Point => Light::Point(PointLight {
                position: at(l.position),
                intensity,
                attenuation: Attenuation::None,
            }),
            LightKind::Spot => Light::Spot(SpotLight {
                position: at(l.position),
                axis: at(l.aim) - at(l.position),
                exponent: l.exponent,
                intensity,
                attenuation: Attenuation::None,
                cone: (l.cone > 0.0).then_some(Cone {
                    half_angle_deg: l.cone,
                    soft_edge_deg: l.soft_edge.min(l.cone),
                }),
                flaps: l.flaps.map(|f| {
                    let range = |i: usize| Some([c[i] + f[i][0] * r, c[i] + f[i][1] * r]);
                    Flaps {
                        x: range(0),
                        y: range(1),
                        z: range(2),
                        frame: FlapFrame::World,
                    }
                }),
            }),
            LightKind::Area => {
                // A square facing the centre; radiance scaled by d²/A so that it lights the
                // centre about as a point light of the same intensity would.
                let p = at(l.position);
                let to_centre = c - p;
                let d = to_centre.length();
                let nrm = to_centre.normalize_or(Vec3::NEG_Y);
                let up = if nrm.y.abs() < 0.999 {
                    Vec3::Y
                } else {
                    Vec3::Z
                };
                let u = up.cross(nrm).normalize() * (l.area_size * r);
                let v = nrm.cross(u).normalize() * (l.area_size * r);
                let area = (l.area_size * r).powi(2);
                Light::Area(AreaLight {
                    shape: AreaShape::Rect {
                        corner: p - 0.5 * (u + v),
                        edge_u: u,
                        edge_v: v,
                    },
                    radiance: intensity * (d * d / area.max(1e-12)),
                    samples: l.area_samples,
                    two_sided: false,
                })
            }
        };
        Lighting {
            ambient: Vec3::splat(self.ambient),
            lights: vec![light],
        }
    }

    /// The scene the controls describe, with one frequency for every object.
    fn scene(&self) -> Result<Scene, JsError> {
        let mut scene = self.base.clone();
        scene.camera = self.camera();
        scene.lighting = self.lighting();
        scene
            .lighting
            .validate()
            .map_err(|e| JsError::new(&format!("light: {e}")))?;
        if !self.use_file_materials {
            let m = self.custom_material();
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
            shading: Frequency::Phong,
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
    /// switch to their file materials, except `spot`, whose MTL is meant for a texture.
    pub fn load_builtin(&mut self, name: &str) -> Result<(), JsError> {
        let (objects, has_mtl) = builtin_objects(name)
            .ok_or_else(|| JsError::new(&format!("unknown built-in model {name:?}")))?;
        self.set_objects(name, objects, has_mtl)?;
        self.use_file_materials = has_mtl && name != "spot";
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

    /// Loads a user's OBJ from its bytes; `name` is used in messages. On error (a message
    /// naming the file and, where known, the line) the current model stays. A material
    /// library that was not given with [`WebRenderer::add_mtl`] is left out (the default
    /// material is used) and reported by [`WebRenderer::warning`].
    pub fn load_obj(&mut self, name: &str, bytes: &[u8]) -> Result<(), JsError> {
        let missing = std::cell::RefCell::new(Vec::new());
        let objects = obj::load_obj_bytes(Path::new(name), bytes, false, |p| {
            let file = p.file_name().map(|f| f.to_string_lossy().into_owned());
            match self
                .mtl_files
                .iter()
                .find(|(n, _)| Some(n) == file.as_ref() || Path::new(n) == p)
            {
                Some((_, b)) => Ok(b.clone()),
                None => {
                    missing.borrow_mut().push(p.display().to_string());
                    Ok(Vec::new())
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
                "{} not given: default material used (drop the .mtl together with the .obj)",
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
