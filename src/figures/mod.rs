//! `illume figures`: the lecture's figures (Foley, van Dam, Feiner & Hughes, *Computer
//! Graphics: Principles and Practice*, 2nd ed., Figs. 16.3, 16.4, 16.10, 16.14, 16.15, 16.44)
//! rendered by illume and composed into labelled sheets.
//!
//! Every panel is a [`Scene`] built in code by the functions of this module ([`fig16_3`]
//! and friends return them), so a reader can copy one and change a parameter. Sheets are
//! written with **linear** values (no sRGB encoding): the book's pictures are photographs of
//! frame buffers whose values drove the CRT directly, so unencoded output is what matches
//! them; `--srgb` encodes instead.

pub mod polar;
pub mod sheet;
pub mod text;

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use crate::brdf::{CookTorrance, Fresnel, Material, Reflection};
use crate::error::Result;
use crate::light::{
    Attenuation, Cone, DirectionalLight, FlapFrame, Flaps, Light, Lighting, SpotLight,
};
use crate::output::Image;
use crate::pipeline::CullMode;
use crate::render::{render, RenderOptions};
use crate::scene::Frequency;
use crate::scene::{primitives, Camera, Object, Projection, Scene};
use sheet::{Panel, Row, Sheet};

/// The figures, in the order of the lecture.
pub const IDS: [&str; 6] = ["16.3", "16.4", "16.10", "16.14", "16.15", "16.44"];

/// One labelled scene of a figure.
pub struct PanelScene {
    /// The scene.
    pub scene: Scene,
    /// The label under the panel.
    pub label: String,
}

/// What was written for one figure.
#[derive(Debug, Clone)]
pub struct Written {
    /// Figure number, e.g. "16.3".
    pub id: String,
    /// The PNG file.
    pub path: PathBuf,
    /// Sheet size in pixels.
    pub size: (u32, u32),
    /// Caption lines (also in the index page).
    pub caption: Vec<String>,
}

/// The directional light of the sphere figures: toward normalize(−1, 1, 1) (upper left, in
/// front), intensity 1.
pub fn sphere_light_dir() -> Vec3 {
    Vec3::new(-1.0, 1.0, 1.0).normalize()
}

/// A unit sphere seen orthographically head-on (view along −Z), filling 90 % of the panel.
pub fn sphere_scene(material: Material, lighting: Lighting) -> Scene {
    let s = 1.0 / 0.9;
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Orthographic {
                left: -s,
                right: s,
                bottom: -s,
                top: s,
                near: 0.1,
                far: 10.0,
            },
        },
        lighting,
        background: Vec3::ZERO,
        objects: vec![Object::new(
            "sphere",
            primitives::uv_sphere(96, 192),
            material,
        )],
        cull: CullMode::Back,
        shading: Frequency::Fragment,
        size: None,
    }
}

fn point_light_lighting(ia: f32) -> Lighting {
    Lighting {
        ambient: Vec3::splat(ia),
        lights: vec![Light::Directional(DirectionalLight {
            direction: -sphere_light_dir(),
            intensity: Vec3::ONE,
        })],
    }
}

fn lambert(ka: f32, kd: f32) -> Material {
    Material {
        ka: Vec3::splat(ka),
        kd: Vec3::splat(kd),
        ks: Vec3::ZERO,
        model: Reflection::Lambert,
        two_sided: false,
    }
}

/// Fig. 16.3: diffuse only, I = Ip·kd·(N·L), Ip = 1, kd = 0.4 … 1.0.
pub fn fig16_3() -> Vec<PanelScene> {
    [0.4, 0.55, 0.7, 0.85, 1.0]
        .iter()
        .map(|&kd| PanelScene {
            scene: sphere_scene(lambert(0.0, kd), point_light_lighting(1.0)),
            label: format!("kd = {kd:.2}"),
        })
        .collect()
}

/// Fig. 16.4: ambient + diffuse, Ia = Ip = 1, kd = 0.4, ka = 0 … 0.6.
pub fn fig16_4() -> Vec<PanelScene> {
    [0.0, 0.15, 0.3, 0.45, 0.6]
        .iter()
        .map(|&ka| PanelScene {
            scene: sphere_scene(lambert(ka, 0.4), point_light_lighting(1.0)),
            label: format!("ka = {ka:.2}"),
        })
        .collect()
}

/// Fig. 16.10: Phong, Ia = Ip = 1, ka = 0.1, kd = 0.45; n = 3 … 200 across, ks = 0.1, 0.25, 0.5 down.
pub fn fig16_10() -> Vec<Vec<PanelScene>> {
    [0.1, 0.25, 0.5]
        .iter()
        .map(|&ks| {
            [3.0, 5.0, 10.0, 27.0, 200.0]
                .iter()
                .map(|&n| PanelScene {
                    scene: sphere_scene(
                        Material::phong(Vec3::splat(0.1), Vec3::splat(0.45), Vec3::splat(ks), n),
                        point_light_lighting(1.0),
                    ),
                    label: format!("ks = {ks:.2}, n = {n}"),
                })
                .collect()
        })
        .collect()
}

/// The Warn light of Fig. 16.15 above and in front of the cube, aimed at the floor beside it.
fn warn(p: f32, cone: Option<f32>, flaps: Option<Flaps>) -> SpotLight {
    let position = Vec3::new(-1.2, 3.2, 1.6);
    SpotLight {
        position,
        axis: Vec3::new(0.3, 0.0, 0.1) - position,
        exponent: p,
        intensity: Vec3::ONE,
        attenuation: Attenuation::None,
        cone: cone.map(|d| Cone {
            half_angle_deg: d,
            soft_edge_deg: 0.0,

            falloff: Default::default(),
        }),
        flaps,
    }
}

/// Fig. 16.15: a cube on a plane under a Warn light, (a) p = 0, (b) p = 4, (c) p = 32,
/// (d) flaps, (e) cone δ = 18°, on a plane of `plane_cells`² cells at `freq`.
pub fn fig16_15(freq: Frequency, plane_cells: u32) -> Vec<PanelScene> {
    let flaps = Flaps {
        x: Some([-1.2, 1.0]),
        y: None,
        z: Some([-1.4, 0.9]),
        frame: FlapFrame::World,
    };
    let cases: [(&str, SpotLight); 5] = [
        ("(a) p = 0 (uniform)", warn(0.0, None, None)),
        ("(b) p = 4", warn(4.0, None, None)),
        ("(c) p = 32", warn(32.0, None, None)),
        ("(d) flaps, p = 4", warn(4.0, None, Some(flaps))),
        ("(e) cone δ = 18°, p = 4", warn(4.0, Some(18.0), None)),
    ];
    let floor = Material::phong(
        Vec3::splat(0.1),
        Vec3::new(0.75, 0.75, 0.7),
        Vec3::splat(0.2),
        10.0,
    );
    let cube = Material::phong(
        Vec3::splat(0.1),
        Vec3::new(0.8, 0.3, 0.25),
        Vec3::splat(0.4),
        20.0,
    );
    cases
        .into_iter()
        .map(|(label, light)| {
            let mut plane = Object::new("floor", primitives::plane(plane_cells), floor.clone())
                .with_transform(Mat4::from_scale(Vec3::splat(2.5)));
            plane.shading = Some(freq);
            let mut c = Object::new("cube", primitives::cube(), cube.clone()).with_transform(
                Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0))
                    * Mat4::from_rotation_y(0.5)
                    * Mat4::from_scale(Vec3::splat(0.5)),
            );
            c.shading = Some(freq);
            PanelScene {
                scene: Scene {
                    camera: Camera::perspective(
                        Vec3::new(0.0, 3.4, 4.6),
                        Vec3::new(0.0, 0.2, 0.0),
                        40.0,
                        0.1,
                        30.0,
                    ),
                    lighting: Lighting {
                        ambient: Vec3::ONE,
                        lights: vec![Light::Spot(light)],
                    },
                    background: Vec3::ZERO,
                    objects: vec![plane, c],
                    cull: CullMode::Back,
                    shading: freq,
                    size: None,
                },
                label: label.to_string(),
            }
        })
        .collect()
}

/// Fig. 16.44: Phong against Cook–Torrance (Torrance–Sparrow) for light at 70° incidence.
/// Viewer on +Z, light 140° away from it in the x-z plane, so the highlight sits where
/// N = H, at 70° incidence. Copper: Phong with ks = the copper's normal-incidence Fresnel
/// colour F(0°) and n = 2/m² − 2; Cook–Torrance with the exact conductor Fresnel F(θ), Beckmann m.
/// `specular_only` zeroes ka and kd (used to locate the highlight).
pub fn fig16_44(specular_only: bool) -> Vec<PanelScene> {
    let m = 0.3f32;
    let n = 2.0 / (m * m) - 2.0;
    let fresnel = Fresnel::metal("copper").expect("copper in the metal table");
    let f0 = fresnel.normal_incidence();
    let (ka, kd) = if specular_only {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (Vec3::new(0.06, 0.03, 0.02), Vec3::new(0.25, 0.1, 0.06))
    };
    let theta = 140f32.to_radians();
    let l = Vec3::new(theta.sin(), 0.0, theta.cos());
    let lighting = Lighting {
        ambient: Vec3::ONE,
        lights: vec![Light::Directional(DirectionalLight {
            direction: -l,
            intensity: Vec3::ONE,
        })],
    };
    let phong = Material::phong(ka, kd, f0, n);
    let ct = Material {
        ka,
        kd,
        ks: Vec3::ONE,
        model: Reflection::CookTorrance(CookTorrance {
            roughness: m,
            fresnel,
            ..CookTorrance::default()
        }),
        two_sided: false,
    };
    vec![
        PanelScene {
            scene: sphere_scene(phong, lighting.clone()),
            label: format!("(a) Phong, ks = F(0°), n = {n:.1}"),
        },
        PanelScene {
            scene: sphere_scene(ct, lighting),
            label: format!("(b) Cook–Torrance, copper, m = {m}"),
        },
    ]
}

/// Where a panel's highlight peaks: pixel, colour, and brightness.
#[derive(Debug, Clone, Copy)]
pub struct Peak {
    /// Pixel with the largest specular luminance.
    pub pixel: (u32, u32),
    /// Its linear colour.
    pub color: Vec3,
}

/// The brightest pixel of an image (Rec. 709 luminance).
pub fn peak(img: &Image) -> Peak {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let (i, c) = img
        .pixels
        .iter()
        .enumerate()
        .max_by(|a, b| lum(*a.1).total_cmp(&lum(*b.1)))
        .map(|(i, c)| (i, *c))
        .unwrap_or((0, Vec3::ZERO));
    Peak {
        pixel: (i as u32 % img.width, i as u32 / img.width),
        color: c,
    }
}

fn render_panel(ps: &PanelScene, w: u32, h: u32, linear: bool) -> Result<Panel> {
    let img = render(
        &ps.scene,
        &RenderOptions {
            width: w,
            height: h,
            ..Default::default()
        },
    )?;
    Ok(Panel {
        pixmap: sheet::to_pixmap(&img, linear),
        label: ps.label.clone(),
    })
}

fn row(
    panels: &[PanelScene],
    w: u32,
    h: u32,
    linear: bool,
    heading: Option<String>,
) -> Result<Row> {
    Ok(Row {
        heading,
        panels: panels
            .iter()
            .map(|p| render_panel(p, w, h, linear))
            .collect::<Result<_>>()?,
    })
}

/// Builds one figure's sheet; `panel` is the panel edge in pixels.
pub fn sheet(id: &str, panel: u32, linear: bool) -> Result<Sheet> {
    let p = panel;
    let l = sphere_light_dir();
    let light = format!(
        "directional light toward L = ({:.3}, {:.3}, {:.3}), orthographic view along −Z",
        l.x, l.y, l.z
    );
    let enc = if linear {
        "linear values, unencoded"
    } else {
        "sRGB-encoded"
    };
    Ok(match id {
        "16.3" => Sheet {
            title: "Fig. 16.3 — Diffuse reflection (Eq. 16.4): I = Ip·kd·(N·L)".into(),
            rows: vec![row(&fig16_3(), p, p, linear, None)?],
            caption: vec![
                "Ip = 1.0 (Ia irrelevant, ka = 0); left to right kd = 0.4, 0.55, 0.7, 0.85, 1.0.".into(),
                format!("{light}; per-fragment shading of a 96×192 UV sphere; {enc}."),
            ],
        },
        "16.4" => Sheet {
            title: "Fig. 16.4 — Ambient and diffuse reflection (Eq. 16.5): I = Ia·ka + Ip·kd·(N·L)".into(),
            rows: vec![row(&fig16_4(), p, p, linear, None)?],
            caption: vec![
                "Ia = Ip = 1.0, kd = 0.4; left to right ka = 0.0, 0.15, 0.30, 0.45, 0.60 (the lecture's caption says ks).".into(),
                format!("{light}; {enc}."),
            ],
        },
        "16.10" => Sheet {
            title: "Fig. 16.10 — Phong illumination (Eq. 16.14): I = Ia·ka + Ip·[kd·(N·L) + ks·(R·V)^n]".into(),
            rows: fig16_10()
                .iter()
                .map(|r| row(r, p, p, linear, None))
                .collect::<Result<_>>()?,
            caption: vec![
                "Ia = Ip = 1.0, ka = 0.1, kd = 0.45; left to right n = 3, 5, 10, 27, 200; top to bottom ks = 0.1, 0.25, 0.5.".into(),
                format!("{light}; {enc}."),
            ],
        },
        "16.14" => Sheet {
            title: "Fig. 16.14 — Warn light intensity distributions: I(γ) = Ip·cos^p γ".into(),
            rows: vec![Row {
                heading: None,
                panels: vec![Panel {
                    pixmap: polar::plot(&[0.0, 1.0, 4.0, 16.0, 64.0], 2 * p),
                    label: "uniform point source (p = 0) and Warn lights, p = 1, 4, 16, 64; Ip = 1".into(),
                }],
            }],
            caption: vec![
                "γ is the angle between the light's axis L′ and the direction −L to the lit point; drawn with tiny-skia.".into(),
            ],
        },
        "16.15" => {
            let coarse = 2;
            let fine = 48;
            Sheet {
                title: "Fig. 16.15 — Cube and plane lit with Warn lighting controls".into(),
                rows: vec![
                    row(
                        &fig16_15(Frequency::Fragment, fine),
                        p,
                        p * 3 / 4,
                        linear,
                        Some(format!("per fragment (Phong shading), floor of {fine}×{fine} cells")),
                    )?,
                    row(
                        &fig16_15(Frequency::Vertex, coarse),
                        p,
                        p * 3 / 4,
                        linear,
                        Some(format!("per vertex (Gouraud shading), floor of {coarse}×{coarse} cells: the spot falls inside large triangles and is lost or smeared")),
                    )?,
                ],
                caption: vec![
                    "Warn light at (−1.2, 3.2, 1.6) aimed at (0.3, 0, 0.1), Ip = 1, Ia = 1; floor ka 0.1, kd 0.75, ks 0.2, n 10; cube ka 0.1, kd (0.8, 0.3, 0.25), ks 0.4, n 20.".into(),
                    format!("(d) flaps: x in [−1.2, 1.0], z in [−1.4, 0.9] (world); (e) cone: hard cutoff at 18°; {enc}."),
                ],
            }
        }
        "16.44" => {
            let panels = fig16_44(false);
            let spec = fig16_44(true);
            let mut peaks = Vec::new();
            for s in &spec {
                let img = render(&s.scene, &RenderOptions { width: p, height: p, ..Default::default() })?;
                peaks.push(peak(&img));
            }
            let desc = |k: usize| {
                let pk = peaks[k];
                let c = pk.color / pk.color.max_element().max(1e-9);
                // Pixel → sphere normal at the peak (orthographic, 90 % fill).
                let s = 1.0 / 0.9;
                let x = ((pk.pixel.0 as f32 + 0.5) / p as f32 * 2.0 - 1.0) * s;
                let y = (1.0 - (pk.pixel.1 as f32 + 0.5) / p as f32 * 2.0) * s;
                let z = (1.0 - x * x - y * y).max(0.0).sqrt();
                let angle = z.acos().to_degrees();
                format!(
                    "peak at pixel ({}, {}), normal {:.1}° from the view axis, colour ({:.2}, {:.2}, {:.2}) relative",
                    pk.pixel.0, pk.pixel.1, angle, c.x, c.y, c.z
                )
            };
            Sheet {
                title: "Fig. 16.44 — Phong vs. Torrance–Sparrow / Cook–Torrance, light at 70° incidence".into(),
                rows: vec![row(&panels, p, p, linear, None)?],
                caption: vec![
                    "Copper sphere; viewer on +Z, directional light 140° from the viewer, so the mirror point has 70° incidence.".into(),
                    format!("(a) Phong: {}.", desc(0)),
                    format!("(b) Cook–Torrance: {}.", desc(1)),
                    "Cook–Torrance's off-specular peak moves toward grazing and F(θ) brightens it and shifts its colour toward the light's (white).".into(),
                    format!("Beckmann D, V-cavity G, exact conductor Fresnel (n, k per channel); {enc}."),
                ],
            }
        }
        other => {
            return Err(crate::Error::InvalidScene(format!(
                "unknown figure {other:?} (one of {})",
                IDS.join(", ")
            )))
        }
    })
}

/// Renders the figures (`only`: one id) into `out` as `fig<ID>.png` plus `index.html`.
pub fn write(out: &Path, only: Option<&str>, panel: u32, linear: bool) -> Result<Vec<Written>> {
    if !(16..=1024).contains(&panel) {
        return Err(crate::Error::InvalidScene(format!(
            "panel size {panel} outside 16..=1024"
        )));
    }
    let ids: Vec<&str> = match only {
        Some(id) => {
            if !IDS.contains(&id) {
                return Err(crate::Error::InvalidScene(format!(
                    "unknown figure {id:?} (one of {})",
                    IDS.join(", ")
                )));
            }
            vec![id]
        }
        None => IDS.to_vec(),
    };
    std::fs::create_dir_all(out).map_err(|source| crate::Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    for id in ids {
        let s = sheet(id, panel, linear)?;
        let pm = s.compose();
        let path = out.join(format!("fig{id}.png"));
        let rgb: Vec<u8> = pm
            .data()
            .chunks_exact(4)
            .flat_map(|px| [px[0], px[1], px[2]])
            .collect();
        let png = crate::output::encode_png(pm.width(), pm.height(), &rgb, &path)?;
        crate::output::write_atomic(&path, &png)?;
        written.push(Written {
            id: id.to_string(),
            path,
            size: (pm.width(), pm.height()),
            caption: std::iter::once(s.title.clone())
                .chain(s.caption.clone())
                .collect(),
        });
    }
    let mut html = String::from(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>illume — the lecture's figures</title>\n\
         <style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}figure{margin:2em 0}img{max-width:100%}figcaption p{margin:.2em 0}</style>\n\
         </head><body>\n<h1>Illumination models — Foley et al. figures rendered by illume</h1>\n",
    );
    for w in &written {
        let file = w
            .path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        html.push_str(&format!(
            "<figure><img src=\"{file}\" alt=\"Fig. {}\"><figcaption>",
            w.id
        ));
        for c in &w.caption {
            html.push_str(&format!("<p>{}</p>", escape(c)));
        }
        html.push_str("</figcaption></figure>\n");
    }
    html.push_str("</body></html>\n");
    crate::output::write_atomic(&out.join("index.html"), html.as_bytes())?;
    Ok(written)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
