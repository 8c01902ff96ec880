//! glTF 2.0 (`.gltf` with its files, or `.glb`) through the `gltf` crate: the default scene's
//! nodes with their transforms, triangle primitives, `pbrMetallicRoughness` materials
//! ([`Reflection::MetallicRoughness`]), the first camera and the `KHR_lights_punctual` lights.
//!
//! Every byte range is checked before the crate's readers see it (they subtract one from an
//! accessor's count and multiply it by the stride unchecked), buffers and images are read only
//! from the file itself, data URIs or files inside the glTF's folder, and a cycle in the node
//! graph is an error: bad input is a one-line error naming the file, never a panic.
//!
//! Conventions: texture coordinates are flipped to illume's (and OBJ's) `v` up; normals that
//! the file lacks are flat, as the specification requires ("client implementations MUST
//! calculate flat normals") and three.js does; tangents are always MikkTSpace's (the
//! specification's fallback), file tangents are not read.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use base64::Engine as _;
use glam::{Mat4, Vec2, Vec3};

use super::{camera::Projection, mesh::Mesh, obj::AMBIENT_OF_KD, Camera, Object};
use crate::brdf::{Material, MetallicRoughness, Reflection};
use crate::error::{Error, Result};
use crate::light::{
    Attenuation, Cone, ConeFalloff, DirectionalLight, Light, PointLight, SpotLight,
};
use crate::texture::{Encoding, MapOptions, Texture, TextureMap, Textures, Wrap};

/// Extensions a file may require that this loader implements (emission is not drawn yet, so
/// `KHR_materials_emissive_strength` is not among them).
const SUPPORTED_REQUIRED: [&str; 2] = ["KHR_lights_punctual", "KHR_materials_unlit"];

/// Deepest node hierarchy followed (a chain deeper than this is refused, not recursed).
const MAX_DEPTH: usize = 1024;

/// What a glTF file holds for a scene: its objects (one per triangle primitive, with the
/// node's world transform), its first camera and its lights (empty when it has none).
#[derive(Clone, Debug)]
pub struct GltfScene {
    /// One object per triangle primitive.
    pub objects: Vec<Object>,
    /// The first camera met walking the default scene's nodes.
    pub camera: Option<Camera>,
    /// `KHR_lights_punctual` lights, in world space.
    pub lights: Vec<Light>,
}

/// Loads a `.gltf` or `.glb` file; buffers and images are read relative to its folder.
pub fn load_gltf_file(path: &Path) -> Result<GltfScene> {
    let bytes = super::read_input(path)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let read = |rel: &Path| super::read_input(&dir.join(rel)).map_err(|e| e.to_string());
    load_gltf_bytes(path, &bytes, &read)
}

/// Loads glTF bytes named `path` (for messages); `read` gives the bytes of a file the glTF
/// names, relative to its folder (the web page passes the dropped files).
pub fn load_gltf_bytes(
    path: &Path,
    bytes: &[u8],
    read: &impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> Result<GltfScene> {
    let fail = |message: String| Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message,
    };
    check_glb_header(bytes).map_err(&fail)?;
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| fail(format!("not valid glTF: {e}")))?;
    validate(gltf.document.as_json()).map_err(&fail)?;
    for ext in gltf.document.extensions_required() {
        if !SUPPORTED_REQUIRED.contains(&ext) {
            return Err(fail(format!(
                "requires the extension {ext}, which illume does not support"
            )));
        }
    }
    let buffers = buffers(&gltf, read).map_err(&fail)?;
    let mut loader = Loader {
        buffers: &buffers,
        read,
        images: Default::default(),
        out: GltfScene {
            objects: Vec::new(),
            camera: None,
            lights: Vec::new(),
        },
    };
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or_else(|| fail("has no scene".into()))?;
    let mut seen = HashSet::new();
    for node in scene.nodes() {
        loader
            .node(&node, Mat4::IDENTITY, 0, &mut seen)
            .map_err(&fail)?;
    }
    if loader.out.objects.is_empty() {
        return Err(fail("its scene has no triangles".into()));
    }
    Ok(loader.out)
}

/// A GLB's 12-byte header, checked before the crate reads it: found by fuzz/gltf, gltf 1.4.1
/// computes `header.length − 12` unchecked (an overflow panic with overflow checks on, for a
/// declared length below 12).
fn check_glb_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let Some(len) = bytes.get(8..12) else {
        return Err(format!(
            "not valid glTF: a GLB of {} bytes, shorter than its 12-byte header",
            bytes.len()
        ));
    };
    let len = u32::from_le_bytes(len.try_into().expect("4 bytes"));
    if len < 12 {
        return Err(format!(
            "not valid glTF: the GLB header gives a length of {len} bytes, less than the header"
        ));
    }
    Ok(())
}

/// The crate's validation (`Gltf::from_slice` runs the same), after the one check it relies on
/// without making: found by fuzz/gltf, gltf-json 1.4.1's primitive hook indexes
/// `root.accessors[POSITION]` unchecked, so a POSITION naming a missing accessor panicked.
fn validate(root: &gltf::json::Root) -> std::result::Result<(), String> {
    use gltf::json::validation::Validate;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "mesh {m} primitive {p}: attribute {semantic:?} names accessor {}, and \
                         the file has {}",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, e| {
        errors.push(format!("{}: {e}", path()))
    });
    match errors.first() {
        None => Ok(()),
        Some(e) => Err(format!(
            "not valid glTF: {e}{}",
            if errors.len() > 1 {
                format!(" (and {} more)", errors.len() - 1)
            } else {
                String::new()
            }
        )),
    }
}

/// The bytes of every buffer: the GLB's binary chunk, a data URI, or a file in the folder.
fn buffers(
    gltf: &gltf::Gltf,
    read: &impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    gltf.document
        .buffers()
        .map(|b| {
            let data = match b.source() {
                gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                    format!(
                        "buffer {} is the GLB's binary chunk, which is missing",
                        b.index()
                    )
                })?,
                gltf::buffer::Source::Uri(uri) => {
                    uri_bytes(uri, read).map_err(|e| format!("buffer {}: {e}", b.index()))?
                }
            };
            if (data.len() as u64) < b.length() as u64 {
                return Err(format!(
                    "buffer {}: {} bytes, shorter than its byteLength {}",
                    b.index(),
                    data.len(),
                    b.length()
                ));
            }
            Ok(data)
        })
        .collect()
}

/// The bytes a URI names: a base64 data URI, or a relative path inside the glTF's folder
/// (percent-decoded; absolute paths, `..` and other schemes are refused).
fn uri_bytes(
    uri: &str,
    read: &impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> std::result::Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or("a data URI that is not base64")?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| format!("bad base64 in a data URI: {e}"));
    }
    let decoded = urlencoding::decode(uri).map_err(|e| format!("URI {uri:?}: {e}"))?;
    let rel = PathBuf::from(decoded.as_ref());
    let inside = !uri.contains(':')
        && rel
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
    if !inside {
        return Err(format!(
            "URI {uri:?} points outside the glTF's folder (only relative paths inside it, or data URIs)"
        ));
    }
    read(&rel).map_err(|e| format!("{uri}: {e}"))
}

/// The walk over the node graph.
struct Loader<'a, R> {
    buffers: &'a [Vec<u8>],
    read: &'a R,
    /// Decoded images by (index, encoding).
    images: std::collections::HashMap<(usize, Encoding), Arc<Texture>>,
    out: GltfScene,
}

impl<R: Fn(&Path) -> std::result::Result<Vec<u8>, String>> Loader<'_, R> {
    fn node(
        &mut self,
        node: &gltf::Node,
        parent: Mat4,
        depth: usize,
        seen: &mut HashSet<usize>,
    ) -> std::result::Result<(), String> {
        if !seen.insert(node.index()) {
            return Err(format!(
                "node {} is reached twice (a cycle, or two parents)",
                node.index()
            ));
        }
        if depth > MAX_DEPTH {
            return Err(format!("the node hierarchy is deeper than {MAX_DEPTH}"));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(format!(
                "node {}: its transform is not finite",
                node.index()
            ));
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let what = format!("mesh {} primitive {}", mesh.index(), prim.index());
                let object = self.primitive(&prim).map_err(|e| format!("{what}: {e}"))?;
                if let Some(mut o) = object {
                    o.name = mesh.name().map(str::to_owned).unwrap_or(what);
                    o.transform = world;
                    self.out.objects.push(o);
                }
            }
        }
        if let (Some(cam), None) = (node.camera(), &self.out.camera) {
            self.out.camera =
                Some(camera(&cam, world).map_err(|e| format!("camera {}: {e}", cam.index()))?);
        }
        if let Some(light) = node.light() {
            self.out.lights.push(punctual(&light, world));
        }
        for child in node.children() {
            self.node(&child, world, depth + 1, seen)?;
        }
        Ok(())
    }

    /// The accessor's bytes are inside its view and the view inside its buffer.
    fn check_accessor(&self, a: &gltf::Accessor, role: &str) -> std::result::Result<(), String> {
        let what = || format!("{role} accessor {}", a.index());
        if a.sparse().is_some() {
            return Err(format!("{}: sparse accessors are not supported", what()));
        }
        let view = a
            .view()
            .ok_or_else(|| format!("{}: has no bufferView", what()))?;
        if a.count() == 0 {
            return Err(format!("{}: count is 0", what()));
        }
        let size = a.size() as u64;
        let stride = view.stride().map_or(size, |s| s as u64);
        if stride < size {
            return Err(format!(
                "{}: byteStride {stride} below the element size {size}",
                what()
            ));
        }
        let end = (a.count() as u64 - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(size))
            .and_then(|x| x.checked_add(a.offset() as u64));
        let buffer = self.buffers[view.buffer().index()].len() as u64;
        let view_end = view.offset() as u64 + view.length() as u64;
        match end {
            Some(end) if end <= view.length() as u64 && view_end <= buffer => Ok(()),
            _ => Err(format!(
                "{}: {} elements of {size} bytes (stride {stride}) at offset {} run past its \
                 bufferView ({} bytes) or buffer",
                what(),
                a.count(),
                a.offset(),
                view.length()
            )),
        }
    }

    fn primitive(&mut self, prim: &gltf::Primitive) -> std::result::Result<Option<Object>, String> {
        use gltf::mesh::Mode;
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Err(format!(
                "mode {mode:?} is not drawn (only triangles, strips and fans)"
            ));
        }
        let pos = prim
            .get(&gltf::Semantic::Positions)
            .ok_or("has no POSITION")?;
        self.check_accessor(&pos, "POSITION")?;
        for (semantic, role) in [
            (gltf::Semantic::Normals, "NORMAL"),
            (gltf::Semantic::TexCoords(0), "TEXCOORD_0"),
        ] {
            if let Some(a) = prim.get(&semantic) {
                self.check_accessor(&a, role)?;
            }
        }
        if let Some(a) = prim.indices() {
            self.check_accessor(&a, "indices")?;
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or("POSITION cannot be read")?
            .map(Vec3::from_array)
            .collect();
        if positions.iter().any(|p| !p.is_finite()) {
            return Err("a POSITION is not finite".into());
        }
        let n = positions.len();
        let order: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if let Some(&bad) = order.iter().find(|&&i| i as usize >= n) {
            return Err(format!("index {bad} is past its {n} vertices"));
        }
        let indices = triangles(mode, &order);
        if indices.is_empty() {
            return Ok(None);
        }
        let normals = reader
            .read_normals()
            .map(|it| it.map(Vec3::from_array).collect::<Vec<_>>());
        if normals
            .as_ref()
            .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err("a NORMAL is not finite".into());
        }
        let uvs = reader.read_tex_coords(0).map(|t| {
            // glTF's v runs down the image; illume's (OBJ's) up.
            t.into_f32()
                .map(|[u, v]| Vec2::new(u, 1.0 - v))
                .collect::<Vec<_>>()
        });
        if uvs
            .as_ref()
            .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err("a TEXCOORD_0 is not finite".into());
        }
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            uvs,
            indices,
        };
        match normals {
            Some(v) => mesh.normals = v.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect(),
            None => {
                // Flat, as the specification requires for a primitive without normals.
                mesh.normals = vec![Vec3::Z; n];
                mesh = mesh.to_flat();
            }
        }
        let (material, textures, cut) = self.material(&prim.material())?;
        if cut {
            return Ok(None);
        }
        let mut o = Object::new("", mesh, material);
        o.textures = textures;
        Ok(Some(o))
    }

    /// The material, its maps, and whether the whole primitive is cut out (alpha mask with a
    /// constant alpha below the cutoff).
    fn material(
        &mut self,
        m: &gltf::Material,
    ) -> std::result::Result<(Material, Textures, bool), String> {
        let pbr = m.pbr_metallic_roughness();
        let [r, g, b, alpha] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let metallic = pbr.metallic_factor().clamp(0.0, 1.0);
        let roughness = pbr.roughness_factor().clamp(0.0, 1.0);
        let model = if m.unlit() {
            Reflection::Unlit
        } else {
            Reflection::MetallicRoughness(MetallicRoughness {
                metallic,
                roughness,
            })
        };
        let material = Material {
            ka: base * ((1.0 - metallic) * AMBIENT_OF_KD),
            kd: base,
            ks: if m.unlit() { Vec3::ZERO } else { Vec3::ONE },
            model,
            two_sided: m.double_sided(),
        };
        material
            .validate()
            .map_err(|e| format!("material {}: {e}", m.index().map_or(-1, |i| i as i64)))?;
        let mut textures = Textures::default();
        if let Some(info) = pbr.base_color_texture().filter(|i| i.tex_coord() == 0) {
            textures.kd = Some(self.map(&info.texture(), Encoding::Srgb)?);
        }
        if let Some(info) = pbr
            .metallic_roughness_texture()
            .filter(|i| i.tex_coord() == 0)
        {
            textures.metallic_roughness = Some(self.map(&info.texture(), Encoding::Linear)?);
        }
        if let Some(info) = m.normal_texture().filter(|i| i.tex_coord() == 0) {
            textures.normal = Some(self.map(&info.texture(), Encoding::Linear)?);
        }
        let mut cut = false;
        if m.alpha_mode() == gltf::material::AlphaMode::Mask {
            let cutoff = m.alpha_cutoff().unwrap_or(0.5);
            textures.cutoff = cutoff / alpha.max(f32::MIN_POSITIVE);
            match pbr.base_color_texture().filter(|i| i.tex_coord() == 0) {
                Some(info) => textures.alpha = Some(self.map(&info.texture(), Encoding::Matte)?),
                None => cut = alpha < cutoff,
            }
        }
        Ok((material, textures, cut))
    }

    fn map(
        &mut self,
        t: &gltf::Texture,
        encoding: Encoding,
    ) -> std::result::Result<TextureMap, String> {
        let image = t.source();
        let key = (image.index(), encoding);
        let texture = match self.images.get(&key) {
            Some(t) => t.clone(),
            None => {
                let bytes = match image.source() {
                    gltf::image::Source::View { view, .. } => {
                        let data = &self.buffers[view.buffer().index()];
                        let (start, len) = (view.offset(), view.length());
                        data.get(start..start.saturating_add(len))
                            .ok_or_else(|| {
                                format!(
                                    "image {}: its bufferView runs past the buffer",
                                    image.index()
                                )
                            })?
                            .to_vec()
                    }
                    gltf::image::Source::Uri { uri, .. } => uri_bytes(uri, self.read)
                        .map_err(|e| format!("image {}: {e}", image.index()))?,
                };
                let tex = Texture::decode(&bytes, encoding)
                    .map_err(|e| format!("image {}: {e}", image.index()))?;
                let tex = Arc::new(tex);
                self.images.insert(key, tex.clone());
                tex
            }
        };
        use gltf::texture::WrappingMode;
        let s = t.sampler();
        let wrap = match (s.wrap_s(), s.wrap_t()) {
            (WrappingMode::ClampToEdge, WrappingMode::ClampToEdge) => Wrap::Clamp,
            // Mirrored repeat is read as repeat; mixed modes as repeat.
            _ => Wrap::Repeat,
        };
        Ok(TextureMap {
            texture,
            options: MapOptions {
                wrap,
                ..Default::default()
            },
        })
    }
}

/// Triangles of a primitive's vertex order in its mode (glTF 2.0 §3.7.2.1): lists in threes,
/// strips `{v_i, v_{i+1+i%2}, v_{i+2−i%2}}` (so all keep the winding),
/// fans around the first vertex. Degenerate triangles are kept (the rasterizer drops them).
fn triangles(mode: gltf::mesh::Mode, v: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (0..v.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [v[i], v[i + 1], v[i + 2]]
                } else {
                    [v[i], v[i + 2], v[i + 1]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..v.len().saturating_sub(1))
            .map(|i| [v[0], v[i], v[i + 1]])
            .collect(),
        _ => v.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
    }
}

/// A glTF camera at a node: it looks down the node's −Z with +Y up (glTF 2.0 §3.10).
fn camera(c: &gltf::Camera, world: Mat4) -> std::result::Result<Camera, String> {
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
    let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
    let projection = match c.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let near = p.znear();
            Projection::Perspective {
                fov_y_deg: p.yfov().to_degrees(),
                near,
                // An infinite projection gets a far plane 10⁶ near planes away.
                far: p.zfar().unwrap_or(near * 1e6),
            }
        }
        gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
            left: -o.xmag(),
            right: o.xmag(),
            bottom: -o.ymag(),
            top: o.ymag(),
            near: o.znear(),
            far: o.zfar(),
        },
    };
    let cam = Camera {
        eye,
        target: eye + forward,
        up,
        projection,
    };
    cam.validate()?;
    Ok(cam)
}

/// A `KHR_lights_punctual` light at a node: position from its translation, direction its
/// −Z; RGB intensity `color × intensity` (candela for point and spot, lux for directional);
/// point and spot attenuate by 1/d², windowed by `range` when given. The spot's cone is
/// `outerConeAngle` with a `t²` edge from `innerConeAngle` ([`ConeFalloff::Square`]), and no
/// Warn falloff (`p = 0`).
fn punctual(l: &gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
    use gltf::khr_lights_punctual::Kind;
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
    let intensity = Vec3::from_array(l.color()) * l.intensity();
    let attenuation = match l.range() {
        Some(range) if range > 0.0 => Attenuation::Windowed { range },
        _ => Attenuation::InverseSquare,
    };
    match l.kind() {
        Kind::Directional => Light::Directional(DirectionalLight {
            direction,
            intensity,
        }),
        Kind::Point => Light::Point(PointLight {
            position,
            intensity,
            attenuation,
        }),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let outer = outer_cone_angle.to_degrees().clamp(1e-3, 90.0);
            let inner = inner_cone_angle.to_degrees().clamp(0.0, outer);
            Light::Spot(SpotLight {
                position,
                axis: direction,
                exponent: 0.0,
                intensity,
                attenuation,
                cone: Some(Cone {
                    half_angle_deg: outer,
                    soft_edge_deg: outer - inner,
                    falloff: ConeFalloff::Square,
                }),
                flaps: None,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_winding() {
        use gltf::mesh::Mode;
        let v = [0, 1, 2, 3, 4];
        assert_eq!(
            triangles(Mode::TriangleStrip, &v),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            triangles(Mode::TriangleFan, &v),
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
        );
        assert_eq!(triangles(Mode::Triangles, &v), vec![[0, 1, 2]]);
        assert!(triangles(Mode::TriangleStrip, &v[..2]).is_empty());
    }

    #[test]
    fn uris_stay_inside_the_folder() {
        let read = |p: &Path| Ok(p.to_string_lossy().as_bytes().to_vec());
        assert_eq!(uri_bytes("a%20b/c.bin", &read).unwrap(), b"a b/c.bin");
        for bad in [
            "../x.bin",
            "/etc/passwd",
            "http://example.com/x.bin",
            "a/../../x",
        ] {
            let e = uri_bytes(bad, &read).unwrap_err();
            assert!(e.contains("outside"), "{bad}: {e}");
        }
        assert_eq!(
            uri_bytes("data:application/octet-stream;base64,AAEC", &read).unwrap(),
            vec![0, 1, 2]
        );
        assert!(uri_bytes("data:text/plain,hello", &read).is_err());
    }
}
