//! The page's built-in models (embedded OBJ/MTL bytes and primitives) and their bounds.

use std::path::Path;

use glam::{Mat4, Vec3};

use crate::brdf::Material;
use crate::scene::{obj, primitives, Object};

/// Built-in models, in menu order: `(name, OBJ, MTL files by name)`. The primitives have no
/// OBJ and are built in code. The Stanford bunny (2.4 MB of text) is not embedded; the page
/// fetches it and passes it to [`WebRenderer::load_obj`].
type Builtin = (
    &'static str,
    Option<&'static [u8]>,
    &'static [(&'static str, &'static [u8])],
);

pub(super) const BUILTINS: [Builtin; 6] = [
    (
        "teapot",
        Some(include_bytes!("../../models/teapot/teapot.obj")),
        &[],
    ),
    (
        "suzanne",
        Some(include_bytes!("../../models/suzanne/suzanne.obj")),
        &[],
    ),
    (
        "spot",
        Some(include_bytes!("../../models/spot/spot_textured.obj")),
        &[
            ("spot.mtl", include_bytes!("../../models/spot/spot.mtl")),
            (
                "spot_texture.png",
                include_bytes!("../../models/spot/spot_texture.png"),
            ),
        ],
    ),
    (
        "cornell-box",
        Some(include_bytes!(
            "../../models/cornell-box/CornellBox-Original.obj"
        )),
        &[(
            "CornellBox-Original.mtl",
            include_bytes!("../../models/cornell-box/CornellBox-Original.mtl"),
        )],
    ),
    ("sphere", None, &[]),
    ("cube-on-plane", None, &[]),
];

pub(super) fn builtin_objects(name: &str) -> Option<(Vec<Object>, bool)> {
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

/// Centre and radius of the bounding sphere, computed as [`Scene::around`] does.
pub(super) fn bounds(objects: &[Object]) -> (Vec3, f32) {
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
