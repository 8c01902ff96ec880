//! What is drawn: camera, lights, materials and objects, from code, OBJ files or TOML scene
//! files ([`file`](mod@file)).

pub mod camera;
pub mod file;
mod frequency;
pub mod gltf;
pub mod mesh;
pub mod obj;
mod obj_indices;
pub mod primitives;
pub mod tangents;

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

pub use camera::{Camera, Projection};
pub use frequency::Frequency;
pub use mesh::Mesh;

use crate::brdf::Material;
use crate::error::{Error, Result};
use crate::light::{DirectionalLight, Light, Lighting};
use crate::pipeline::CullMode;
use crate::texture::Textures;

/// One mesh with its material, placement and (optionally) its own shading frequency.
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for messages.
    pub name: String,
    /// The geometry (shared between objects that instance it).
    pub mesh: Arc<Mesh>,
    /// Its material.
    pub material: Material,
    /// Object → world.
    pub transform: Mat4,
    /// Shading frequency of this object; `None` uses the scene's.
    pub shading: Option<Frequency>,
    /// Texture maps scaling the material's coefficients (used when the mesh has texture
    /// coordinates).
    pub textures: Textures,
}

impl Object {
    /// An object at the origin with the scene's shading frequency.
    pub fn new(name: impl Into<String>, mesh: Mesh, material: Material) -> Self {
        Object {
            name: name.into(),
            mesh: Arc::new(mesh),
            material,
            transform: Mat4::IDENTITY,
            shading: None,
            textures: Textures::default(),
        }
    }

    /// The same object placed by `m` (applied after its current transform).
    pub fn with_transform(mut self, m: Mat4) -> Self {
        self.transform = m * self.transform;
        self
    }
}

/// A complete scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Ambient intensity and lights.
    pub lighting: Lighting,
    /// Linear RGB clear colour.
    pub background: Vec3,
    /// What to draw, in order.
    pub objects: Vec<Object>,
    /// Face culling for every object.
    pub cull: CullMode,
    /// Shading frequency for objects that do not set their own.
    pub shading: Frequency,
    /// Image size the scene asks for (`None`: the renderer's default).
    pub size: Option<(u32, u32)>,
}

/// The peers' background: sRGB (32, 32, 48), as linear RGB.
pub fn default_background() -> Vec3 {
    let lin = |c: f32| crate::output::srgb_to_linear(c / 255.0);
    Vec3::new(lin(32.0), lin(32.0), lin(48.0))
}

/// The peers' light: white, directional, shining from normalize(−1, 1, 1) (that is, L).
pub fn default_lighting() -> Lighting {
    Lighting {
        ambient: Vec3::ONE,
        lights: vec![Light::Directional(DirectionalLight {
            direction: -Vec3::new(-1.0, 1.0, 1.0).normalize(),
            intensity: Vec3::ONE,
        })],
    }
}

impl Scene {
    /// The common scene of the peer renderers around the given objects: camera fitted to their
    /// bounding sphere (45° fov, looking down −Z), one white directional light toward
    /// normalize(−1, 1, 1), Ia = 1, back faces culled, per-fragment shading.
    pub fn around(objects: Vec<Object>) -> Result<Scene> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for o in &objects {
            check_world_positions(o)?;
            for p in &o.mesh.positions {
                let q = o.transform.transform_point3(*p);
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::InvalidScene("the scene has no vertices".into()));
        }
        let center = (lo + hi) * 0.5;
        // Hardening: the distance in f64. In f32 the squared distance overflows for
        // coordinates above ~1.8e19, well inside the accepted 1e30, and the fitted camera
        // came out infinite ("camera: eye, target and up must be finite").
        let c64 = center.as_dvec3();
        let radius = objects
            .iter()
            .flat_map(|o| {
                o.mesh
                    .positions
                    .iter()
                    .map(|p| o.transform.transform_point3(*p))
            })
            .map(|p| p.as_dvec3().distance(c64))
            .fold(0.0f64, f64::max) as f32;
        Ok(Scene {
            camera: Camera::fit_sphere(center, radius),
            lighting: default_lighting(),
            background: default_background(),
            objects,
            cull: CullMode::Back,
            shading: Frequency::Fragment,
            size: None,
        })
    }

    /// A bare OBJ file in the common scene (its MTL materials where it has them, else the
    /// common Phong material ka 0.1, kd 0.7, ks 0.5, n 32).
    pub fn from_obj(path: &Path) -> Result<Scene> {
        Scene::around(obj::load_obj_file(path, false)?)
    }

    /// Loads an `.obj` (common scene) or a `.toml` scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        Scene::load_with(path, &obj::ObjOptions::default())
    }

    /// [`Scene::load`] with OBJ options (the crease angle of generated normals; flat faces),
    /// which a scene file's objects may override.
    pub fn load_with(path: &Path, opts: &obj::ObjOptions) -> Result<Scene> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("obj") => {
                Scene::around(obj::load_obj_file_with(path, opts)?)
            }
            Some(e) if e.eq_ignore_ascii_case("toml") => file::load_with(path, opts),
            Some(e) if e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb") => {
                Scene::from_gltf(gltf::load_gltf_file(path)?)
            }
            _ => Err(Error::Parse {
                path: path.to_path_buf(),
                line: None,
                message: "expected an .obj or .gltf/.glb mesh or a .toml scene file".into(),
            }),
        }
    }

    /// A glTF scene: its camera, or the common scene's fitted one; its `KHR_lights_punctual`
    /// lights with no ambient (glTF has none), or, without lights, the common light at
    /// intensity π (so a white dielectric facing it, whose diffuse BRDF is `c/π`, shows about
    /// `c`, as an OBJ's `kd` does) with the common ambient. Back faces are culled unless a
    /// material is double-sided.
    pub fn from_gltf(g: gltf::GltfScene) -> Result<Scene> {
        let two_sided = g.objects.iter().any(|o| o.material.two_sided);
        let mut scene = Scene::around(g.objects)?;
        if let Some(c) = g.camera {
            scene.camera = c;
        }
        if g.lights.is_empty() {
            for l in &mut scene.lighting.lights {
                if let Light::Directional(d) = l {
                    d.intensity *= std::f32::consts::PI;
                }
            }
        } else {
            scene.lighting = Lighting {
                ambient: Vec3::ZERO,
                lights: g.lights,
            };
        }
        if two_sided {
            scene.cull = CullMode::None;
        }
        Ok(scene)
    }

    /// The built-in showcase: a red plastic sphere, a grey cube and a floor under a point and
    /// a directional light.
    pub fn showcase() -> Scene {
        let plastic = Material::phong(
            Vec3::new(0.1, 0.02, 0.02),
            Vec3::new(0.7, 0.1, 0.1),
            Vec3::splat(0.6),
            60.0,
        );
        let grey = Material::phong(Vec3::splat(0.05), Vec3::splat(0.5), Vec3::splat(0.2), 16.0);
        let floor = Material::phong(
            Vec3::splat(0.05),
            Vec3::new(0.35, 0.4, 0.45),
            Vec3::ZERO,
            1.0,
        );
        let objects = vec![
            Object::new("sphere", primitives::uv_sphere(48, 96), plastic)
                .with_transform(Mat4::from_translation(Vec3::new(-0.9, 1.0, 0.0))),
            Object::new("cube", primitives::cube(), grey).with_transform(
                Mat4::from_translation(Vec3::new(1.2, 0.7, -0.3))
                    * Mat4::from_rotation_y(0.6)
                    * Mat4::from_scale(Vec3::splat(0.7)),
            ),
            Object::new("floor", primitives::plane(8), floor)
                .with_transform(Mat4::from_scale(Vec3::splat(4.0))),
        ];
        Scene {
            camera: Camera::perspective(
                Vec3::new(0.0, 2.6, 5.5),
                Vec3::new(0.0, 0.6, 0.0),
                45.0,
                0.1,
                50.0,
            ),
            lighting: Lighting {
                ambient: Vec3::ONE,
                lights: vec![
                    Light::Point(crate::light::PointLight {
                        position: Vec3::new(-3.0, 5.0, 4.0),
                        intensity: Vec3::new(0.8, 0.78, 0.7),
                        attenuation: Default::default(),
                    }),
                    Light::Directional(DirectionalLight {
                        direction: Vec3::new(0.5, -1.0, -0.4),
                        intensity: Vec3::new(0.2, 0.22, 0.3),
                    }),
                ],
            },
            background: default_background(),
            objects,
            cull: CullMode::Back,
            shading: Frequency::Fragment,
            size: None,
        }
    }

    /// Checks camera, meshes and parameters; an empty scene is an error.
    pub fn validate(&self) -> Result<()> {
        if self.objects.is_empty() {
            return Err(Error::InvalidScene("the scene has no objects".into()));
        }
        self.camera.validate().map_err(Error::InvalidScene)?;
        for o in &self.objects {
            o.mesh.validate(&o.name)?;
            if !o.transform.is_finite() {
                return Err(Error::InvalidScene(format!(
                    "{}: transform is not finite",
                    o.name
                )));
            }
            check_world_positions(o)?;
        }
        if !self.background.is_finite() {
            return Err(Error::InvalidScene("background is not finite".into()));
        }
        // Hardening: the memory budget, checked before the renderer copies the meshes to
        // world space and allocates its per-frame buffers (scene files check it earlier,
        // before generating primitives; this catches OBJ files and scenes built in code).
        let bytes = file::scene_memory(self);
        if bytes > file::MEMORY_BUDGET {
            let tris: usize = self.objects.iter().map(|o| o.mesh.triangle_count()).sum();
            return Err(Error::InvalidScene(format!(
                "{tris} triangles in {} objects need about {} to store and draw, above the {} budget",
                self.objects.len(),
                file::gib(bytes),
                file::gib(file::MEMORY_BUDGET)
            )));
        }
        Ok(())
    }
}

/// Largest |coordinate| accepted, in object and in world space.
pub const MAX_COORDINATE: f32 = 1e30;

/// Hardening: a finite mesh under a finite transform can still land outside the accepted
/// range (e.g. `scale = 1e20` on a mesh with coordinates of 1e20 gives inf), which used to
/// surface as the misleading "the scene has no vertices". Identity transforms are skipped
/// (the mesh itself is checked by [`Mesh::validate`]).
fn check_world_positions(o: &Object) -> Result<()> {
    if o.transform == Mat4::IDENTITY {
        return Ok(());
    }
    if !o.transform.is_finite() {
        return Err(Error::InvalidScene(format!(
            "{}: transform (scale/rotate/translate) is not finite",
            o.name
        )));
    }
    let bad = o.mesh.positions.iter().position(|p| {
        let q = o.transform.transform_point3(*p);
        let ok = q.is_finite() && q.abs().max_element() <= MAX_COORDINATE;
        !ok
    });
    match bad {
        None => Ok(()),
        Some(i) => Err(Error::InvalidScene(format!(
            "{}: vertex {} is at {:?} after the object's transform (scale/rotate/translate); \
             world coordinates must be finite and at most {MAX_COORDINATE:e}",
            o.name,
            i + 1,
            o.transform.transform_point3(o.mesh.positions[i])
        ))),
    }
}

/// Largest OBJ, MTL or scene file read, in bytes (512 MiB).
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// Reads a whole input file. Hardening: only regular files (a FIFO or `/dev/zero` named as a
/// mesh would block or grow without end) of at most [`MAX_FILE_BYTES`]; both checked with
/// `stat` before the file is opened.
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    let refuse = |message: String| {
        Err(Error::Parse {
            path: path.to_path_buf(),
            line: None,
            message,
        })
    };
    if !meta.is_file() {
        return refuse(if meta.is_dir() {
            "is a directory, not a file".into()
        } else {
            "not a regular file".into()
        });
    }
    if meta.len() > MAX_FILE_BYTES {
        return refuse(format!(
            "{} bytes, above the {} MiB input file limit",
            meta.len(),
            MAX_FILE_BYTES >> 20
        ));
    }
    std::fs::read(path).map_err(io)
}
