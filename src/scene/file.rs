//! TOML scene files: camera, lights, materials and objects (OBJ files or primitives with
//! transforms), each object with its own shading frequency. The format is documented in the
//! README; `models/showcase.toml` is an example. Unknown keys are errors naming the key, the
//! file and the line.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;

use super::{obj, primitives, Camera, Object, Projection, Scene};
use crate::brdf::Material;
use crate::colour::Colour;
use crate::error::{Error, Result};
use crate::light::{Light, Lighting};
use crate::pipeline::CullMode;
use crate::scene::Frequency;
use crate::texture::{Encoding, Texture, TextureMap};

/// A number (uniform) or `[x, y, z]`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f32),
    Axes([f32; 3]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct SceneSpec {
    size: Option<[u32; 2]>,
    background: Option<Colour>,
    shading: Option<Frequency>,
    cull: Option<CullMode>,
    ambient: Option<Colour>,
    camera: Option<CameraSpec>,
    #[serde(default)]
    materials: HashMap<String, Material>,
    #[serde(default, rename = "light")]
    lights: Vec<Light>,
    #[serde(default, rename = "object")]
    objects: Vec<ObjectSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct CameraSpec {
    #[serde(rename = "type", default = "perspective")]
    kind: String,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
    left: Option<f32>,
    right: Option<f32>,
    bottom: Option<f32>,
    top: Option<f32>,
}

fn perspective() -> String {
    "perspective".into()
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum MaterialRef {
    Named(String),
    Inline(Material),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct ObjectSpec {
    name: Option<String>,
    mesh: Option<PathBuf>,
    primitive: Option<String>,
    stacks: Option<u32>,
    slices: Option<u32>,
    divisions: Option<u32>,
    material: Option<MaterialRef>,
    #[serde(default)]
    flat_normals: bool,
    /// Crease angle (degrees) of the normals generated for an OBJ without `vn`.
    crease: Option<f32>,
    /// Texture maps (image files relative to the scene file), replacing the MTL's.
    kd_map: Option<PathBuf>,
    ks_map: Option<PathBuf>,
    ka_map: Option<PathBuf>,
    normal_map: Option<PathBuf>,
    /// A cut-out map (alpha, else grey) and its threshold.
    alpha_map: Option<PathBuf>,
    alpha_cutoff: Option<f32>,
    shading: Option<Frequency>,
    translate: Option<[f32; 3]>,
    rotate: Option<[f32; 3]>,
    scale: Option<Scale>,
}

/// Loads and validates a scene file.
pub fn load(path: &Path) -> Result<Scene> {
    load_with(path, &obj::ObjOptions::default())
}

/// [`load`] with the OBJ options for meshes that do not set their own (`crease`,
/// `flat-normals`).
pub fn load_with(path: &Path, defaults: &obj::ObjOptions) -> Result<Scene> {
    // Regular files of bounded size only (see `read_input`); text must be UTF-8.
    let bytes = super::read_input(path)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        Error::Parse {
            path: path.to_path_buf(),
            line: Some(valid.iter().filter(|&&b| b == b'\n').count() + 1),
            message: "not UTF-8 text".into(),
        }
    })?;
    parse_with(&text, path, defaults)
}

/// Parses scene text; `path` locates relative mesh paths and names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<Scene> {
    parse_with(text, path, &obj::ObjOptions::default())
}

/// [`parse`] with default OBJ options.
pub fn parse_with(text: &str, path: &Path, defaults: &obj::ObjOptions) -> Result<Scene> {
    let perr = |line: Option<usize>, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let spec: SceneSpec = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        perr(line, e.message().trim().to_string())
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();

    let mut objects = Vec::new();
    let mut prims: HashMap<String, Arc<super::Mesh>> = HashMap::new();
    // Running memory estimate, checked before each primitive is generated.
    let mut memory = MemoryEstimate::default();
    for (i, o) in spec.objects.iter().enumerate() {
        let what = format!("object[{i}]");
        let material = match &o.material {
            None => None,
            Some(MaterialRef::Inline(m)) => Some(m.clone()),
            Some(MaterialRef::Named(n)) => {
                Some(spec.materials.get(n).cloned().ok_or_else(|| {
                    perr(
                        None,
                        format!("{what}.material: no material named {n:?} in [materials]"),
                    )
                })?)
            }
        };
        let mut parts: Vec<Object> = match (&o.mesh, &o.primitive) {
            (Some(_), Some(_)) => {
                return Err(perr(
                    None,
                    format!("{what}: give either mesh or primitive, not both"),
                ))
            }
            (None, None) => return Err(perr(None, format!("{what}: needs mesh or primitive"))),
            (Some(mesh), None) => {
                let opts = obj::ObjOptions {
                    flat: o.flat_normals || defaults.flat,
                    crease_deg: o.crease.unwrap_or(defaults.crease_deg),
                    ..*defaults
                };
                if let Some(c) = o.crease.filter(|c| !(0.0..=180.0).contains(c)) {
                    return Err(perr(
                        key_line(text, i, "crease"),
                        format!("{what}.crease: must be in 0..=180 degrees, got {c}"),
                    ));
                }
                let file = obj::resolve(&base, mesh);
                let gltf = file.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb")
                });
                // A glTF's meshes and materials; the scene file's camera and lights rule.
                let parts = if gltf {
                    super::gltf::load_gltf_file(&file)?.objects
                } else {
                    obj::load_obj_file_with(&file, &opts)?
                };
                for part in &parts {
                    let m = &part.mesh;
                    memory.add(m.positions.len() as u64, m.triangle_count() as u64, true);
                }
                memory
                    .check(&format!("{what}.mesh"), "this mesh")
                    .map_err(|m| perr(None, m))?;
                parts
            }
            (None, Some(p)) => {
                let mesh = primitive_mesh(o, p, &what, &mut prims, &mut memory)
                    .map_err(|m| perr(None, m))?;
                vec![Object {
                    name: String::new(),
                    mesh,
                    material: obj::default_material(),
                    transform: Mat4::IDENTITY,
                    shading: None,
                    textures: Default::default(),
                }]
            }
        };
        name_parts(&mut parts, o, &what, material.as_ref(), transform_of(o));
        for (key, file, slot, encoding) in [
            ("kd-map", &o.kd_map, 0, Encoding::Srgb),
            ("ks-map", &o.ks_map, 1, Encoding::Srgb),
            ("ka-map", &o.ka_map, 2, Encoding::Srgb),
            ("normal-map", &o.normal_map, 3, Encoding::Linear),
            ("alpha-map", &o.alpha_map, 4, Encoding::Matte),
        ] {
            let Some(file) = file else { continue };
            let map = super::read_input(&obj::resolve(&base, file))
                .map_err(|e| e.to_string())
                .and_then(|b| Texture::decode(&b, encoding))
                .map_err(|e| perr(key_line(text, i, key), format!("{what}.{key}: {e}")))?;
            let map = TextureMap::new(map);
            for part in &mut parts {
                let t = &mut part.textures;
                *[&mut t.kd, &mut t.ks, &mut t.ka, &mut t.normal, &mut t.alpha][slot] =
                    Some(map.clone());
            }
        }
        if let Some(c) = o.alpha_cutoff {
            if !(0.0..=1.0).contains(&c) {
                let line = key_line(text, i, "alpha-cutoff");
                return Err(perr(
                    line,
                    format!("{what}.alpha-cutoff: {c} is not in 0..=1"),
                ));
            }
            for part in &mut parts {
                part.textures.cutoff = c;
            }
        }
        objects.extend(parts);
    }

    // No [[light]]: the common scene's white directional light.
    let lighting = Lighting {
        ambient: spec.ambient.map(|c| c.0).unwrap_or(Vec3::ONE),
        lights: if spec.lights.is_empty() {
            super::default_lighting().lights
        } else {
            spec.lights
        },
    };
    if lighting.ambient.min_element() < 0.0 || !lighting.ambient.is_finite() {
        return Err(perr(None, "ambient: must be finite and >= 0".into()));
    }
    let mut scene = Scene::around(objects).map_err(|e| perr(None, e.to_string()))?;
    scene.lighting = lighting;
    if let Some(c) = spec.camera {
        scene.camera = camera_of(c, &scene.camera).map_err(|m| perr(None, m))?;
    }
    if let Some(bg) = spec.background {
        scene.background = bg.0;
    }
    scene.shading = spec.shading.unwrap_or(Frequency::Fragment);
    scene.cull = spec.cull.unwrap_or(CullMode::Back);
    if let Some([w, h]) = spec.size {
        crate::pipeline::check_size(w, h).map_err(|e| perr(None, format!("size: {e}")))?;
        scene.size = Some((w, h));
    }
    scene.validate().map_err(|e| perr(None, e.to_string()))?;
    Ok(scene)
}

/// A `primitive = ...` object's shape, its defaults applied (written here only).
#[derive(Clone, Copy)]
enum PrimitiveSpec {
    Sphere { stacks: u32, slices: u32 },
    Cube,
    Plane { divisions: u32 },
}

impl PrimitiveSpec {
    /// The primitive `name` of object `o` (`what` in messages), its tessellation checked.
    fn of(o: &ObjectSpec, name: &str, what: &str) -> std::result::Result<Self, String> {
        match name {
            "sphere" => {
                let stacks = o.stacks.unwrap_or(32);
                let slices = o.slices.unwrap_or(2 * stacks);
                check_tessellation(what, stacks, slices)?;
                Ok(PrimitiveSpec::Sphere { stacks, slices })
            }
            "plane" => {
                let divisions = o.divisions.unwrap_or(1);
                check_tessellation(what, divisions, divisions)?;
                Ok(PrimitiveSpec::Plane { divisions })
            }
            "cube" => Ok(PrimitiveSpec::Cube),
            other => Err(format!(
                "{what}.primitive: unknown {other:?} (sphere, cube, plane)"
            )),
        }
    }

    /// The field that sizes it, a description, and its vertex and triangle counts, known
    /// before it is generated (as `primitives` generates them).
    fn size(self) -> (&'static str, String, u64, u64) {
        match self {
            PrimitiveSpec::Sphere { stacks, slices } => {
                let (s, l) = (stacks.max(2) as u64, slices.max(3) as u64);
                (
                    "stacks/slices",
                    format!("a {stacks}x{slices} sphere"),
                    2 + (s - 1) * l,
                    2 * l * (s - 1),
                )
            }
            PrimitiveSpec::Plane { divisions: d } => {
                let n = d.max(1) as u64;
                (
                    "divisions",
                    format!("a {d}x{d} plane"),
                    (n + 1) * (n + 1),
                    2 * n * n,
                )
            }
            PrimitiveSpec::Cube => ("primitive", "a cube".into(), 24, 12),
        }
    }

    fn generate(self) -> super::Mesh {
        match self {
            PrimitiveSpec::Sphere { stacks, slices } => primitives::uv_sphere(stacks, slices),
            PrimitiveSpec::Cube => primitives::cube(),
            PrimitiveSpec::Plane { divisions } => primitives::plane(divisions),
        }
    }
}

/// The mesh of primitive `name` of object `o`: generated once per distinct shape (`prims`),
/// after `memory` has counted it and found it within the budget.
fn primitive_mesh(
    o: &ObjectSpec,
    name: &str,
    what: &str,
    prims: &mut HashMap<String, Arc<super::Mesh>>,
    memory: &mut MemoryEstimate,
) -> std::result::Result<Arc<super::Mesh>, String> {
    let key = format!(
        "{name}/{:?}/{:?}/{:?}/{}",
        o.stacks, o.slices, o.divisions, o.flat_normals
    );
    let cached = prims.get(&key).cloned();
    let spec = PrimitiveSpec::of(o, name, what)?;
    let (field, desc, v, t) = spec.size();
    // flat-normals: the indexed mesh and its 3-vertices-a-face copy, briefly both.
    if cached.is_none() && o.flat_normals {
        memory.add_shared(v, t);
    }
    let v = if o.flat_normals { 3 * t } else { v };
    memory.add(v, t, cached.is_none());
    memory.check(
        &format!("{what}.{field}"),
        &format!("{desc} ({t} triangles)"),
    )?;
    if let Some(m) = cached {
        return Ok(m);
    }
    let mut m = spec.generate();
    if o.flat_normals {
        m = m.to_flat();
    }
    let m = Arc::new(m);
    prims.insert(key, m.clone());
    Ok(m)
}

/// Names the parts of object `o` (`name#k` when a mesh has several), and gives them its
/// material (if any), transform and frequency.
fn name_parts(
    parts: &mut [Object],
    o: &ObjectSpec,
    what: &str,
    material: Option<&Material>,
    transform: Mat4,
) {
    let count = parts.len();
    for (k, part) in parts.iter_mut().enumerate() {
        if let Some(n) = &o.name {
            part.name = if count > 1 {
                format!("{n}#{k}")
            } else {
                n.clone()
            };
        } else if part.name.is_empty() {
            part.name = what.to_string();
        }
        if let Some(m) = material {
            part.material = m.clone();
        }
        // After the part's own transform (a glTF node's; identity for OBJ parts).
        part.transform = transform * part.transform;
        part.shading = o.shading;
    }
}

/// The 1-based line of `key = …` inside the `index`-th `[[object]]` table of `text`.
fn key_line(text: &str, index: usize, key: &str) -> Option<usize> {
    let mut seen = 0usize;
    let mut inside = false;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t.starts_with("[[object]]") && {
                seen += 1;
                seen == index + 1
            };
        } else if inside && t.split('=').next().map(str::trim) == Some(key) {
            return Some(n + 1);
        }
    }
    None
}

/// Largest stacks/slices/divisions accepted for a primitive (4096² ≈ 33M triangles; the
/// [`MEMORY_BUDGET`] refuses the largest ones first).
pub const MAX_TESSELLATION: u32 = 4096;

/// Memory budget of a scene's geometry, in bytes (4 GiB): the meshes, the renderer's
/// world-space copies (one per object) and the per-frame buffers of the largest draw. The
/// framebuffer is limited on its own (at most 1 GiB, see `pipeline::MAX_PIXELS`). Scenes
/// above it are refused before anything is generated or drawn.
pub const MEMORY_BUDGET: u64 = 4 << 30;

/// Bytes held by a mesh of `vertices` and `triangles`: position, normal and uv per vertex
/// (12 + 12 + 8) and three u32 indices per triangle.
pub fn mesh_bytes(vertices: u64, triangles: u64) -> u64 {
    32 * vertices + 12 * triangles
}

/// Bytes one draw of such a mesh allocates, worst case (per-fragment shading, every triangle
/// visible and unclipped): a 48-byte clip-space vertex per vertex, a 216-byte set-up triangle
/// plus its bin entries (16 bytes allowed) per triangle.
pub fn frame_bytes(vertices: u64, triangles: u64) -> u64 {
    48 * vertices + 232 * triangles
}

/// A running estimate of the memory a scene needs to be stored and drawn.
#[derive(Clone, Copy, Debug, Default)]
pub struct MemoryEstimate {
    /// Meshes (shared between objects that instance the same primitive).
    pub meshes: u64,
    /// The renderer's world-space copy of every object's mesh.
    pub world: u64,
    /// The largest draw's per-frame buffers (draws run one after the other).
    pub frame: u64,
}

impl MemoryEstimate {
    /// Adds an object of `vertices` and `triangles`; `new_mesh` when its mesh is not shared
    /// with an object already added.
    pub fn add(&mut self, vertices: u64, triangles: u64, new_mesh: bool) {
        if new_mesh {
            self.add_shared(vertices, triangles);
        }
        self.world += mesh_bytes(vertices, triangles);
        self.frame = self.frame.max(frame_bytes(vertices, triangles));
    }

    /// Adds mesh storage only.
    pub fn add_shared(&mut self, vertices: u64, triangles: u64) {
        self.meshes += mesh_bytes(vertices, triangles);
    }

    /// The estimate in bytes.
    pub fn total(&self) -> u64 {
        self.meshes + self.world + self.frame
    }

    /// `Err` naming `field` (and what it asked for) when the total is above the budget.
    pub fn check(&self, field: &str, what: &str) -> std::result::Result<(), String> {
        if self.total() <= MEMORY_BUDGET {
            return Ok(());
        }
        Err(format!(
            "{field}: {what} brings the scene to about {} of meshes and per-frame buffers, \
             above the {} memory budget",
            gib(self.total()),
            gib(MEMORY_BUDGET)
        ))
    }
}

/// The estimate for a scene already built (meshes shared through `Arc` counted once).
pub fn scene_memory(scene: &Scene) -> u64 {
    let mut seen = std::collections::HashSet::new();
    let mut m = MemoryEstimate::default();
    for o in &scene.objects {
        let (v, t) = (
            o.mesh.positions.len() as u64,
            o.mesh.triangle_count() as u64,
        );
        m.add(v, t, seen.insert(Arc::as_ptr(&o.mesh)));
    }
    m.total()
}

/// Bytes as GiB with one decimal, for messages.
pub fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
}

fn check_tessellation(what: &str, a: u32, b: u32) -> std::result::Result<(), String> {
    if a == 0 || b == 0 || a > MAX_TESSELLATION || b > MAX_TESSELLATION {
        return Err(format!(
            "{what}: tessellation {a}x{b} outside 1..={MAX_TESSELLATION}"
        ));
    }
    Ok(())
}

/// Scale, then rotate (degrees about X, then Y, then Z), then translate.
fn transform_of(o: &ObjectSpec) -> Mat4 {
    let s = match o.scale {
        None => Vec3::ONE,
        Some(Scale::Uniform(s)) => Vec3::splat(s),
        Some(Scale::Axes(a)) => Vec3::from(a),
    };
    let r = o.rotate.map(|[x, y, z]| {
        Quat::from_euler(
            EulerRot::ZYX,
            z.to_radians(),
            y.to_radians(),
            x.to_radians(),
        )
    });
    Mat4::from_scale_rotation_translation(
        s,
        r.unwrap_or(Quat::IDENTITY),
        o.translate.map(Vec3::from).unwrap_or(Vec3::ZERO),
    )
}

fn camera_of(c: CameraSpec, fitted: &Camera) -> std::result::Result<Camera, String> {
    let eye = c.eye.map(Vec3::from).unwrap_or(fitted.eye);
    let target = c.target.map(Vec3::from).unwrap_or(fitted.target);
    let up = c.up.map(Vec3::from).unwrap_or(Vec3::Y);
    let (fit_near, fit_far) = match fitted.projection {
        Projection::Perspective { near, far, .. } => (near, far),
        Projection::Orthographic { near, far, .. } => (near, far),
    };
    let projection = match c.kind.as_str() {
        "perspective" => {
            if c.left.or(c.right).or(c.bottom).or(c.top).is_some() {
                return Err("camera: left/right/bottom/top are for type = \"orthographic\"".into());
            }
            Projection::Perspective {
                fov_y_deg: c.fov.unwrap_or(45.0),
                near: c.near.unwrap_or(fit_near),
                far: c.far.unwrap_or(fit_far),
            }
        }
        "orthographic" => {
            let need = |v: Option<f32>, n: &str| {
                v.ok_or(format!("camera.{n}: required for an orthographic camera"))
            };
            if c.fov.is_some() {
                return Err("camera.fov: only for type = \"perspective\"".into());
            }
            Projection::Orthographic {
                left: need(c.left, "left")?,
                right: need(c.right, "right")?,
                bottom: need(c.bottom, "bottom")?,
                top: need(c.top, "top")?,
                near: c.near.unwrap_or(0.0),
                far: c.far.unwrap_or(fit_far.max(100.0)),
            }
        }
        other => {
            return Err(format!(
                "camera.type: unknown {other:?} (perspective, orthographic)"
            ))
        }
    };
    let cam = Camera {
        eye,
        target,
        up,
        projection,
    };
    cam.validate()?;
    Ok(cam)
}
