//! Wavefront OBJ + MTL through `tobj` (triangulated, single index), with errors that name the
//! file and, where it can be found, the line.
//!
//! MTL → Phong: `Kd` → kd, `Ks` → ks, `Ns` → n, and ka = 0.1·Kd ([`AMBIENT_OF_KD`]); `Ka` is
//! ignored, as three.js's MTLLoader does (Blender writes `Ka 1 1 1` for every material that is
//! not a mirror, so under the common scene's ambient of 1 it would saturate every asset).
//! `illum 0` is an unlit constant colour (Kd), `illum 1` has no highlight. `map_Kd`,
//! `map_Ks`, `map_Ka`, `norm` and `map_d` (a cut-out; the scalar `d` is ignored, there is no
//! blending) with `-o`, `-s`, `-clamp` become the object's [`Textures`],
//! read relative to the MTL file; a map that cannot be read or decoded is an error naming
//! the MTL file and line. Missing normals are generated, welded by position with a crease
//! angle ([`Mesh::with_welded_normals`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};

use super::{mesh::Mesh, Object};
use crate::brdf::Material;
use crate::error::{Error, Result};
use crate::texture::{parse_map_statement, Encoding, Texture, TextureMap, Textures};

/// The ambient coefficient of a lit MTL material, as a fraction of its `Kd`: the common
/// scene's default material has ka 0.1 under Ia = 1, so an MTL material lit by the same
/// ambient gets a tenth of its diffuse colour (and its diffuse map, when it has one).
pub const AMBIENT_OF_KD: f32 = 0.1;

/// How an OBJ file becomes meshes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjOptions {
    /// De-index every face so it carries its own normal (flat faces at every frequency).
    pub flat: bool,
    /// Where the file gives no normals: the crease angle in degrees of the generated ones
    /// (see [`Mesh::with_welded_normals`]; 180 = smooth everywhere, 0 = faceted).
    pub crease_deg: f32,
    /// Leave out a texture map whose image cannot be read (the browser page, where the user
    /// may drop the OBJ without its images) instead of failing; an image that is read but
    /// does not decode is still an error.
    pub skip_unreadable_maps: bool,
}

/// The default crease angle of generated normals (degrees): the teapot's patch borders and a
/// scan's gentle folds are smoothed, a cube's 90° edges stay sharp.
pub const DEFAULT_CREASE_DEG: f32 = 60.0;

impl Default for ObjOptions {
    fn default() -> Self {
        ObjOptions {
            flat: false,
            crease_deg: DEFAULT_CREASE_DEG,
            skip_unreadable_maps: false,
        }
    }
}

/// The material used where an OBJ has none: the peers' common scene (ka 0.1, kd 0.7, ks 0.5, n 32).
pub fn default_material() -> Material {
    Material::phong(Vec3::splat(0.1), Vec3::splat(0.7), Vec3::splat(0.5), 32.0)
}

fn options() -> tobj::LoadOptions {
    tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    }
}

/// Loads an OBJ file (and the MTL files it names, relative to it) as one object per OBJ
/// object/group. `flat` de-indexes the meshes so every face carries its own normal. A mesh
/// whose faces come in a scattered order ([`Mesh::is_scattered`]) is put in an order for the
/// caches ([`Mesh::reordered_for_locality`]; normals are computed before).
pub fn load_obj_file(path: &Path, flat: bool) -> Result<Vec<Object>> {
    load_obj_file_with(
        path,
        &ObjOptions {
            flat,
            ..Default::default()
        },
    )
}

/// [`load_obj_file`] with all the options.
pub fn load_obj_file_with(path: &Path, opts: &ObjOptions) -> Result<Vec<Object>> {
    // Regular files of bounded size only (see `read_input`).
    let bytes = super::read_input(path)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_obj_bytes_with(path, &bytes, opts, |name| {
        super::read_input(&dir.join(name)).map_err(|e| e.to_string())
    })
}

/// Loads an OBJ from memory; `read_mtl` fetches an MTL file by the name the OBJ gives, and
/// texture images by their path relative to the OBJ (return `Err(message)` when it cannot).
/// `path` names the source in error messages.
pub fn load_obj_bytes(
    path: &Path,
    bytes: &[u8],
    flat: bool,
    read_mtl: impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> Result<Vec<Object>> {
    let opts = ObjOptions {
        flat,
        ..Default::default()
    };
    load_obj_bytes_with(path, bytes, &opts, read_mtl)
}

/// [`load_obj_bytes`] with all the options.
pub fn load_obj_bytes_with(
    path: &Path,
    bytes: &[u8],
    opts: &ObjOptions,
    read_mtl: impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> Result<Vec<Object>> {
    let flat = opts.flat;
    let parse_err = |line: Option<usize>, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = String::from_utf8_lossy(bytes);
    // Before tobj, whose index arithmetic wraps on huge indices (see `obj_indices`).
    super::obj_indices::check_face_indices(&text)
        .map_err(|(line, message)| parse_err(Some(line), message))?;
    let (models, materials, libraries) = run_tobj(path, bytes, &text, &read_mtl)?;
    let mut decoded = TextureCache::default();
    let mut looks: Vec<Option<(Material, Textures)>> = vec![None; materials.len()];

    let mut objects = Vec::new();
    for (mi, model) in models.into_iter().enumerate() {
        let material_id = model.mesh.material_id;
        let m = model.mesh;
        if m.indices.is_empty() {
            continue;
        }
        let name = if model.name.is_empty() {
            format!("{}#{mi}", path.display())
        } else {
            format!("{}:{}", path.display(), model.name)
        };
        let mesh = mesh_of(m, &name, flat, opts.crease_deg).map_err(|e| match e {
            Error::InvalidScene(msg) => parse_err(locate_nonfinite(&text), msg),
            other => other,
        })?;
        let (material, textures) = match material_id.filter(|&id| id < materials.len()) {
            Some(id) => {
                if looks[id].is_none() {
                    let m = &materials[id];
                    let skip = opts.skip_unreadable_maps;
                    let dir = path.parent().unwrap_or(Path::new(""));
                    let t = textures_of(m, &libraries, &read_mtl, &mut decoded, skip, dir)?;
                    looks[id] = Some((from_mtl(m), t));
                }
                looks[id].clone().unwrap_or_default()
            }
            None => (default_material(), Textures::default()),
        };
        objects.push(Object {
            name,
            mesh: Arc::new(mesh),
            material,
            transform: Mat4::IDENTITY,
            shading: None,
            textures,
        });
    }
    if objects.is_empty() {
        return Err(parse_err(None, "no triangles".into()));
    }
    // Hardening: a file whose every triangle has zero area (all vertices collinear or
    // coincident) can never show anything; it used to render an empty image with exit
    // code 0. Degenerate triangles among others are fine: setup drops them.
    let zero_area = |m: &Mesh| {
        m.indices.iter().all(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
            (b - a).cross(c - a).length_squared() == 0.0
        })
    };
    if objects.iter().all(|o| zero_area(&o.mesh)) {
        let n: usize = objects.iter().map(|o| o.mesh.triangle_count()).sum();
        return Err(parse_err(
            None,
            format!("all {n} triangles have zero area (degenerate): nothing to draw"),
        ));
    }
    Ok(objects)
}

/// A tobj mesh as illume's: positions, unit normals (smooth normals computed where the file
/// gives none or a zero one), UVs when every vertex has one; reordered for locality when its
/// triangles come scattered; split into flat faces with `flat`. `name` names it in errors.
fn mesh_of(m: tobj::Mesh, name: &str, flat: bool, crease_deg: f32) -> Result<Mesh> {
    let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(Vec3::from_slice).collect();
    let indices: Vec<[u32; 3]> = m
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let has_normals = m.normals.len() == m.positions.len();
    let mut mesh = Mesh {
        normals: if has_normals {
            m.normals
                .chunks_exact(3)
                .map(|n| Vec3::from_slice(n).normalize_or_zero())
                .collect()
        } else {
            Vec::new()
        },
        uvs: (m.texcoords.len() / 2 == positions.len() && !m.texcoords.is_empty()).then(|| {
            m.texcoords
                .chunks_exact(2)
                .map(|t| Vec2::new(t[0], t[1]))
                .collect()
        }),
        positions,
        indices,
    };
    // Validate before computing normals so a NaN is reported as such.
    mesh.normals = if has_normals {
        mesh.normals
    } else {
        vec![Vec3::Z; mesh.positions.len()]
    };
    mesh.validate(name)?;
    if !has_normals || mesh.normals.contains(&Vec3::ZERO) {
        mesh = mesh.with_welded_normals(crease_deg);
    }
    // After the normals (their sums would round differently in another order).
    if mesh.is_scattered() {
        mesh = mesh.reordered_for_locality();
    }
    if flat {
        mesh = mesh.to_flat();
    }
    Ok(mesh)
}

/// Runs tobj on `bytes` (its text `text`), turning its errors and those of the material
/// libraries `read_mtl` fetches into messages with file and line.
fn run_tobj(
    path: &Path,
    bytes: &[u8],
    text: &str,
    read_mtl: &impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
) -> Result<(Vec<tobj::Model>, Vec<tobj::Material>, Vec<Library>)> {
    let parse_err = |line: Option<usize>, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mtl_error: std::cell::RefCell<Option<String>> = Default::default();
    let libraries: std::cell::RefCell<Vec<Library>> = Default::default();
    let mut reader = std::io::Cursor::new(bytes);
    let result = tobj::load_obj_buf(&mut reader, &options(), |p| {
        let data = match read_mtl(p) {
            Ok(d) => d,
            Err(e) => {
                *mtl_error.borrow_mut() = Some(format!("cannot read material library: {e}"));
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        let data = match normalize_mtl(&data) {
            Ok(d) => d,
            Err((line, msg)) => {
                *mtl_error.borrow_mut() =
                    Some(format!("material library {}:{line}: {msg}", p.display()));
                return Err(tobj::LoadError::MaterialParseError);
            }
        };
        libraries.borrow_mut().push(Library {
            name: p.to_path_buf(),
            text: String::from_utf8_lossy(&data).into_owned(),
        });
        let r = tobj::load_mtl_buf(&mut std::io::Cursor::new(&data[..]));
        if let Err(e) = &r {
            let t = String::from_utf8_lossy(&data);
            let line = locate_mtl(&t);
            *mtl_error.borrow_mut() = Some(format!(
                "material library {}{}: {e}",
                p.display(),
                line.map(|l| format!(":{l}")).unwrap_or_default()
            ));
        }
        r
    });
    let mtl_error = mtl_error.into_inner();
    let (models, materials) = match result {
        Ok(r) => r,
        Err(e) => {
            if let Some(m) = mtl_error {
                return Err(parse_err(None, m));
            }
            // Hardening: tobj reads lines as UTF-8 and reports bytes that are not as a bare
            // "read error"; say what and where.
            if let (tobj::LoadError::ReadError, Err(u)) = (&e, std::str::from_utf8(bytes)) {
                let line = bytes[..u.valid_up_to()]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count()
                    + 1;
                return Err(parse_err(Some(line), "not UTF-8 text (read error)".into()));
            }
            return Err(parse_err(locate_obj(text, &e), e.to_string()));
        }
    };
    if let Some(m) = mtl_error {
        return Err(parse_err(None, m));
    }
    let materials = materials.map_err(|e| parse_err(None, format!("material library: {e}")))?;
    Ok((models, materials, libraries.into_inner()))
}

/// A material library as read: its name (relative to the OBJ) and text.
struct Library {
    name: PathBuf,
    text: String,
}

/// Textures decoded so far, by path relative to the OBJ and encoding.
type TextureCache = std::collections::HashMap<(PathBuf, Encoding), Arc<Texture>>;

/// The maps of MTL material `m`: each map statement's options parsed, its image read
/// relative to the library that defines the material and decoded (once per file). An error
/// names the library, the line of the statement and the file.
fn textures_of(
    m: &tobj::Material,
    libraries: &[Library],
    read: &impl Fn(&Path) -> std::result::Result<Vec<u8>, String>,
    cache: &mut TextureCache,
    skip_unreadable: bool,
    obj_dir: &Path,
) -> Result<Textures> {
    let mut out = Textures::default();
    // `norm` (not read by tobj), else `map_Bump`/`bump` when its image is a normal map.
    let norm = m.unknown_param.get("norm").cloned();
    let (bump_key, bump) = match &norm {
        Some(_) => ("norm", &norm),
        None => ("map_Bump", &m.normal_texture),
    };
    let slots = [
        ("map_Kd", &m.diffuse_texture, &mut out.kd, Encoding::Srgb),
        ("map_Ks", &m.specular_texture, &mut out.ks, Encoding::Srgb),
        ("map_Ka", &m.ambient_texture, &mut out.ka, Encoding::Srgb),
        (bump_key, bump, &mut out.normal, Encoding::Linear),
        (
            "map_d",
            &m.dissolve_texture,
            &mut out.alpha,
            Encoding::Matte,
        ),
    ];
    for (key, statement, slot, encoding) in slots {
        let Some(statement) = statement else { continue };
        // The library that defines this material, and the statement's line in it.
        let (lib, line) = locate_map(libraries, &m.name, key, statement);
        let fail = |message: String| Error::Parse {
            path: obj_dir.join(lib.map(|l| l.name.as_path()).unwrap_or(Path::new(""))),
            line,
            message: format!("{key} {statement}: {message}"),
        };
        let (options, file) = parse_map_statement(statement).map_err(fail)?;
        // Backslashes: files written on Windows name "textures\\wood.png".
        let file = PathBuf::from(file.replace('\\', "/"));
        let dir = lib.and_then(|l| l.name.parent()).unwrap_or(Path::new(""));
        let rel = dir.join(&file);
        let texture = match cache.get(&(rel.clone(), encoding)) {
            Some(t) => t.clone(),
            None => {
                let bytes = match read(&rel) {
                    Ok(b) => b,
                    Err(_) if skip_unreadable => continue,
                    Err(e) => return Err(fail(format!("cannot read the image: {e}"))),
                };
                let t = Texture::decode(&bytes, encoding)
                    .map_err(|e| fail(format!("{}: {e}", file.display())))?;
                let t = Arc::new(t);
                cache.insert((rel, encoding), t.clone());
                t
            }
        };
        // A `bump` map is a height map unless its image looks like a tangent-space normal
        // map (mean colour near (0.5, 0.5, ≥ 0.6): normals pointing out of the surface).
        if key == "map_Bump" && !looks_like_normal_map(&texture) {
            continue;
        }
        *slot = Some(TextureMap { texture, options });
    }
    Ok(out)
}

/// Whether a texture's mean colour is that of a tangent-space normal map: x and y near 0.5,
/// z well above (its last mip level is the mean).
fn looks_like_normal_map(t: &Texture) -> bool {
    let m = t.texel(t.level_count() - 1, 0, 0);
    (m.x - 0.5).abs() < 0.15 && (m.y - 0.5).abs() < 0.15 && m.z > 0.6
}

/// The library defining material `name` and the (1-based) line of its `key` statement.
fn locate_map<'a>(
    libraries: &'a [Library],
    name: &str,
    key: &str,
    statement: &str,
) -> (Option<&'a Library>, Option<usize>) {
    for lib in libraries {
        let mut current = None;
        for (i, l) in lib.text.lines().enumerate() {
            let t = l.trim_start();
            if let Some(rest) = t.strip_prefix("newmtl") {
                current = Some(rest.trim());
            } else if current == Some(name)
                && [key, "map_bump", "bump"]
                    .iter()
                    .any(|k| t.strip_prefix(k).is_some_and(|r| r.trim() == statement))
            {
                return (Some(lib), Some(i + 1));
            }
        }
    }
    (libraries.first(), None)
}

/// Hardening (found by fuzz/obj): tobj 4.0.5 panics (`try_into().unwrap()` in its
/// `parse_float3`) on a `Ka`/`Kd`/`Ks`/`Ke` line with fewer than three numbers. The MTL
/// specification allows one (`Kd r` means `Kd r r r`), so that form is expanded here; none or
/// two numbers are reported with their line instead of reaching tobj. Non-UTF-8 bytes are
/// reported too (tobj would parse, and could panic on, the lines before them). Returns the
/// bytes unchanged when nothing needs rewriting.
fn normalize_mtl(data: &[u8]) -> std::result::Result<std::borrow::Cow<'_, [u8]>, (usize, String)> {
    let text = std::str::from_utf8(data).map_err(|e| {
        let line = data[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        (line, "not UTF-8 text".to_string())
    })?;
    let mut out: Option<String> = None;
    for (i, line) in text.split('\n').enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next();
        let rewritten = match key {
            Some(k @ ("Ka" | "Kd" | "Ks" | "Ke")) => {
                let rest: Vec<&str> = words.take(3).collect();
                let numbers = rest.iter().take_while(|w| w.parse::<f32>().is_ok()).count();
                match (rest.len(), numbers) {
                    (n, m) if n == 3 || m < n => None, // tobj parses or refuses these itself
                    (1, 1) => Some(format!("{k} {0} {0} {0}", rest[0])),
                    (n, _) => {
                        return Err((i + 1, format!("{k}: expected 1 or 3 numbers, got {n}")))
                    }
                }
            }
            _ => None,
        };
        match (rewritten, &mut out) {
            (Some(r), o) => {
                let o = o.get_or_insert_with(|| {
                    text.split('\n').take(i).flat_map(|l| [l, "\n"]).collect()
                });
                o.push_str(&r);
                o.push('\n');
            }
            (None, Some(o)) => {
                o.push_str(line);
                o.push('\n');
            }
            (None, None) => {}
        }
    }
    Ok(match out {
        Some(o) => o.into_bytes().into(),
        None => data.into(),
    })
}

/// MTL parameters onto Phong (`illum 0` → unlit Kd; ka = [`AMBIENT_OF_KD`]·Kd, `Ka` ignored).
pub fn from_mtl(m: &tobj::Material) -> Material {
    let v = |c: Option<[f32; 3]>, d: f32| c.map(Vec3::from).unwrap_or(Vec3::splat(d));
    let kd = v(m.diffuse, 0.7);
    if m.illumination_model == Some(0) {
        return Material::unlit(kd);
    }
    let ks = if m.illumination_model == Some(1) {
        Vec3::ZERO // illum 1: "colour on, ambient on", no highlight
    } else {
        v(m.specular, 0.0)
    };
    Material::phong(
        kd * AMBIENT_OF_KD,
        kd,
        ks,
        m.shininess.unwrap_or(32.0).max(0.0),
    )
}

/// Best-effort line of a tobj error: the first line of the kind it complains about that does
/// not parse.
fn locate_obj(text: &str, e: &tobj::LoadError) -> Option<usize> {
    use tobj::LoadError as E;
    let (tag, arity) = match e {
        E::PositionParseError => ("v", 3),
        E::NormalParseError => ("vn", 3),
        E::TexcoordParseError => ("vt", 1),
        E::FaceParseError | E::InvalidPolygon => ("f", 0),
        E::FaceVertexOutOfBounds | E::FaceTexCoordOutOfBounds | E::FaceNormalOutOfBounds => {
            return super::obj_indices::first_index_past_read(text)
        }
        _ => return None,
    };
    text.lines()
        .position(|l| {
            let mut it = l.split_whitespace();
            if it.next() != Some(tag) {
                return false;
            }
            let rest: Vec<&str> = it.collect();
            if tag == "f" {
                rest.len() < 3
                    || rest.iter().any(|c| {
                        c.split('/')
                            .any(|x| !x.is_empty() && x.parse::<i64>().map_or(true, |i| i == 0))
                    })
            } else {
                rest.len() < arity || rest.iter().take(arity).any(|x| x.parse::<f32>().is_err())
            }
        })
        .map(|i| i + 1)
}

fn locate_nonfinite(text: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let mut it = l.split_whitespace();
            matches!(it.next(), Some("v" | "vn" | "vt"))
                && it.any(|x| {
                    x.parse::<f32>()
                        .map_or(true, |f| !f.is_finite() || f.abs() > 1e30)
                })
        })
        .map(|i| i + 1)
}

fn locate_mtl(text: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let mut it = l.split_whitespace();
            matches!(
                it.next(),
                Some("Ka" | "Kd" | "Ks" | "Ke" | "Ns" | "Ni" | "d")
            ) && it
                .take_while(|x| !x.starts_with('#'))
                .any(|x| x.parse::<f32>().is_err())
        })
        .map(|i| i + 1)
}

/// `path` made absolute against `base` (for relative mesh paths in scene files).
pub fn resolve(base: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        base.join(path)
    }
}
