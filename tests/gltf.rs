//! glTF 2.0 scenes (issue 40), from files this test writes: pixels against the glTF
//! specification's BRDF (Appendix B) and `KHR_lights_punctual`'s falloffs evaluated here,
//! independently of the renderer; the node hierarchy, primitive modes, GLB packing, and bad
//! input as one-line errors.

use base64::Engine as _;
use glam::Vec3;
use illume::{RenderOptions, Renderer, Scene};

use crate::common::Scratch;

/// A unit quad `[-1, 1]²` in z = 0 facing +Z, as one buffer: positions, normals, u16 indices.
fn quad_buffer() -> Vec<u8> {
    let mut b = Vec::new();
    for p in [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        p.iter().for_each(|x| b.extend(x.to_le_bytes()));
    }
    for _ in 0..4 {
        [0.0f32, 0.0, 1.0]
            .iter()
            .for_each(|x| b.extend(x.to_le_bytes()));
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// The glTF JSON of the quad under `nodes_extra` (more nodes after the quad's node 0 and the
/// orthographic camera's node 1, which looks down −Z from z = 5 over x, y in [−1.25, 1.25]),
/// with material `material` and `lights` (KHR_lights_punctual array, may be empty).
fn gltf_json(
    buffer_uri: &str,
    material: &str,
    lights: &str,
    nodes_extra: &str,
    roots: &str,
) -> String {
    let ext = if lights.is_empty() {
        String::new()
    } else {
        format!(
            r#","extensionsUsed":["KHR_lights_punctual"],"extensions":{{"KHR_lights_punctual":{{"lights":[{lights}]}}}}"#
        )
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[{roots}]}}],
"nodes":[{{"mesh":0}},{{"camera":0,"translation":[0,0,5]}}{nodes_extra}],
"cameras":[{{"type":"orthographic","orthographic":{{"xmag":1.25,"ymag":1.25,"znear":0.1,"zfar":10}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}},"indices":2,"material":0}}]}}],
"materials":[{material}],
"buffers":[{{"byteLength":108{buffer_uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":48}},{{"buffer":0,"byteOffset":96,"byteLength":12}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"}},
{{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}}]{ext}}}"#
    )
}

fn data_uri(b: &[u8]) -> String {
    format!(
        r#","uri":"data:application/octet-stream;base64,{}""#,
        base64::engine::general_purpose::STANDARD.encode(b)
    )
}

fn render(path: &std::path::Path, size: u32) -> (illume::Image, Vec<bool>) {
    let scene = Scene::load(path).unwrap();
    let opts = RenderOptions {
        width: size,
        height: size,
        ..Default::default()
    };
    let mut r = Renderer::new(&scene, &opts).unwrap();
    r.frame();
    (r.image(), r.coverage())
}

/// The world point of pixel (px, py)'s centre on the quad (the orthographic camera above).
fn world(px: u32, py: u32, size: u32) -> Vec3 {
    let s = size as f32;
    Vec3::new(
        (2.0 * (px as f32 + 0.5) / s - 1.0) * 1.25,
        (1.0 - 2.0 * (py as f32 + 0.5) / s) * 1.25,
        0.0,
    )
}

/// glTF 2.0 Appendix B, written out from the specification: `f·(N·L)` for base colour `c`.
fn gltf_brdf_cos(c: Vec3, metallic: f32, roughness: f32, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    let pi = std::f32::consts::PI;
    let h = (l + v).normalize();
    let (nl, nv, nh, vh) = (n.dot(l), n.dot(v), n.dot(h), v.dot(h));
    if nl <= 0.0 {
        return Vec3::ZERO;
    }
    let a = roughness * roughness;
    let a2 = a * a;
    let d = a2 / (pi * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
    let g = (2.0 * nl / (nl + (a2 + (1.0 - a2) * nl * nl).sqrt()))
        * (2.0 * nv / (nv + (a2 + (1.0 - a2) * nv * nv).sqrt()));
    let specular_brdf = g / (4.0 * nl * nv) * d;
    let diffuse_brdf = c / pi;
    let schlick = |f0: Vec3| f0 + (Vec3::ONE - f0) * (1.0 - vh.abs()).powi(5);
    let metal_brdf = specular_brdf * schlick(c);
    let fr = schlick(Vec3::splat(0.04));
    let dielectric_brdf = diffuse_brdf * (Vec3::ONE - fr) + specular_brdf * fr;
    (dielectric_brdf * (1.0 - metallic) + metal_brdf * metallic) * nl
}

/// A quad under a KHR point light (2 cd at 1.5 above (0.3, −0.2), range 4): chosen pixels
/// equal E·f·(N·L) with E = I·window(d)/d², for metallic 0 and 1 and roughness 0.3 and 0.8,
/// within 1/255.
#[test]
fn pixels_match_the_specifications_brdf_under_a_point_light() {
    let t = Scratch::new("gltf-brdf");
    let base = Vec3::new(0.8, 0.5, 0.3);
    let light_pos = Vec3::new(0.3, -0.2, 1.5);
    let (intensity, range) = (2.0f32, 4.0f32);
    let lights = r#"{"type":"point","color":[1,1,1],"intensity":2,"range":4}"#;
    let light_node =
        r#",{"extensions":{"KHR_lights_punctual":{"light":0}},"translation":[0.3,-0.2,1.5]}"#;
    let size = 64;
    let mut checked = 0;
    for (metallic, roughness) in [(0.0, 0.3), (1.0, 0.3), (0.0, 0.8), (1.0, 0.8)] {
        let material = format!(
            r#"{{"pbrMetallicRoughness":{{"baseColorFactor":[{},{},{},1],"metallicFactor":{metallic},"roughnessFactor":{roughness}}}}}"#,
            base.x, base.y, base.z
        );
        let json = gltf_json(
            &data_uri(&quad_buffer()),
            &material,
            lights,
            light_node,
            "0,1,2",
        );
        std::fs::write(t.file("q.gltf"), json).unwrap();
        let (img, cov) = render(&t.file("q.gltf"), size);
        for (px, py) in [(32, 32), (40, 36), (20, 20), (50, 12), (10, 55)] {
            assert!(cov[(py * size + px) as usize], "({px}, {py}) covered");
            let p = world(px, py, size);
            let to = light_pos - p;
            let d = to.length();
            let window = (1.0 - (d / range).powi(4)).clamp(0.0, 1.0).powi(2);
            let e = intensity * window / (d * d);
            let want = gltf_brdf_cos(base, metallic, roughness, Vec3::Z, to / d, Vec3::Z) * e;
            let got = img.get(px, py);
            assert!(
                (got - want).abs().max_element() <= 1.0 / 255.0,
                "m {metallic} r {roughness} ({px}, {py}): {got} vs {want}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 20);
}

/// A KHR spot 2 m above the quad's centre pointing down, inner 10°, outer 25°: inside the
/// inner cone the full 1/d² irradiance, in the edge `t²` with t linear in cos, outside 0.
#[test]
fn spot_cone_angles() {
    let t = Scratch::new("gltf-spot");
    let material = r#"{"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0,"roughnessFactor":1}}"#;
    let (inner, outer) = (10f32.to_radians(), 25f32.to_radians());
    let lights = format!(
        r#"{{"type":"spot","color":[1,1,1],"intensity":3,"spot":{{"innerConeAngle":{inner},"outerConeAngle":{outer}}}}}"#
    );
    // The node's −Z already points down at the quad.
    let node = r#",{"extensions":{"KHR_lights_punctual":{"light":0}},"translation":[0,0,2]}"#;
    let json = gltf_json(&data_uri(&quad_buffer()), material, &lights, node, "0,1,2");
    std::fs::write(t.file("s.gltf"), json).unwrap();
    let size = 96;
    let (img, _) = render(&t.file("s.gltf"), size);
    let (mut full, mut edge, mut dark) = (0, 0, 0);
    for py in (0..size).step_by(5) {
        for px in (0..size).step_by(5) {
            let p = world(px, py, size);
            if p.x.abs() > 1.0 || p.y.abs() > 1.0 {
                continue;
            }
            let to = Vec3::new(0.0, 0.0, 2.0) - p;
            let d = to.length();
            let l = to / d;
            let cos = l.z; // −L·axis with axis −Z
            let tt = ((cos - outer.cos()) / (inner.cos() - outer.cos())).clamp(0.0, 1.0);
            let want =
                gltf_brdf_cos(Vec3::ONE, 0.0, 1.0, Vec3::Z, l, Vec3::Z) * (3.0 * tt * tt / (d * d));
            let got = img.get(px, py);
            assert!(
                (got - want).abs().max_element() <= 1.0 / 255.0,
                "({px}, {py}) at {:.2}°: {got} vs {want}",
                cos.acos().to_degrees()
            );
            match tt {
                1.0 => full += 1,
                0.0 => dark += 1,
                _ => edge += 1,
            }
        }
    }
    assert!(
        full > 5 && edge > 5 && dark > 5,
        "{full} full, {edge} edge, {dark} dark"
    );
}

/// A child node's world position is its parent's transform times its own: the quad under a
/// node translated by (0.5, 0.25) and scaled by 0.25, as the child of a node translated by
/// (−0.5, 0) — so it covers x in [−0.25, 0.25], y in [0, 0.5] — and nothing else. Also the
/// same quad as a triangle strip and as a fan, and packed as GLB: the same pixels.
#[test]
fn hierarchy_strips_fans_and_glb() {
    let t = Scratch::new("gltf-nodes");
    let material = r#"{"pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1]}}"#;
    let nodes = r#",{"children":[3],"translation":[-0.5,0,0]},{"mesh":0,"translation":[0.5,0.25,0],"scale":[0.25,0.25,1]}"#;
    let json = gltf_json(&data_uri(&quad_buffer()), material, "", nodes, "1,2");
    std::fs::write(t.file("h.gltf"), &json).unwrap();
    let size = 80;
    let (img, cov) = render(&t.file("h.gltf"), size);
    let mut inside = 0;
    for py in 0..size {
        for px in 0..size {
            let p = world(px, py, size);
            let want = p.x.abs() < 0.25 && p.y > 0.0 && p.y < 0.5;
            let near_edge =
                (p.x.abs() - 0.25).abs() < 0.02 || p.y.abs() < 0.02 || (p.y - 0.5).abs() < 0.02;
            if !near_edge {
                assert_eq!(cov[(py * size + px) as usize], want, "({px}, {py}) at {p}");
                inside += want as u32;
            }
        }
    }
    assert!(inside > 100, "{inside}");
    // Strip (0, 1, 3, 2) and fan (0, 1, 2, 3) of the same quad, non-indexed through indices.
    let plain = json.replace(r#""indices":2,"#, r#""indices":2,"mode":4,"#);
    for (mode, order) in [(5, [0u16, 1, 3, 2]), (6, [0, 1, 2, 3])] {
        let mut b = quad_buffer();
        b.truncate(96);
        order.iter().for_each(|i| b.extend(i.to_le_bytes()));
        b.extend([0u8; 4]);
        let j = plain
            .replace(r#""mode":4"#, &format!(r#""mode":{mode}"#))
            .replace(&data_uri(&quad_buffer()), &data_uri(&b))
            .replace(
                r#""count":6,"type":"SCALAR""#,
                r#""count":4,"type":"SCALAR""#,
            );
        std::fs::write(t.file("m.gltf"), j).unwrap();
        let (other, _) = render(&t.file("m.gltf"), size);
        assert_eq!(other.pixels, img.pixels, "mode {mode}");
    }
    // GLB: the JSON chunk (padded with spaces) and the binary chunk, the buffer without a URI.
    let j = json.replace(&data_uri(&quad_buffer()), "");
    let mut jb = j.into_bytes();
    while !jb.len().is_multiple_of(4) {
        jb.push(b' ');
    }
    let mut bin = quad_buffer();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + jb.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((jb.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&jb);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&bin);
    std::fs::write(t.file("h.glb"), &glb).unwrap();
    let (packed, _) = render(&t.file("h.glb"), size);
    assert_eq!(packed.pixels, img.pixels, "GLB");
    // The buffer as a file beside the .gltf (percent-encoded name with a space): the same.
    std::fs::create_dir_all(t.file("sub dir")).unwrap();
    std::fs::write(t.file("sub dir/q.bin"), quad_buffer()).unwrap();
    let external = json.replace(&data_uri(&quad_buffer()), r#","uri":"sub%20dir/q.bin""#);
    std::fs::write(t.file("x.gltf"), external).unwrap();
    let (beside, _) = render(&t.file("x.gltf"), size);
    assert_eq!(beside.pixels, img.pixels, "external .bin");
    // In a scene file, `mesh = "h.glb"`: the glTF node's transform, then the object's.
    let toml = "[[object]]\nmesh = \"h.glb\"\ntranslate = [0.5, 0, 0]\n";
    std::fs::write(t.file("s.toml"), toml).unwrap();
    let s = Scene::load(&t.file("s.toml")).unwrap();
    let node = glam::Mat4::from_translation(Vec3::new(0.0, 0.25, 0.0))
        * glam::Mat4::from_scale(Vec3::new(0.25, 0.25, 1.0));
    let want = glam::Mat4::from_translation(Vec3::new(0.5, 0.0, 0.0)) * node;
    assert!(
        s.objects[0].transform.abs_diff_eq(want, 1e-6),
        "{}",
        s.objects[0].transform
    );
    // fuzz/gltf: a header length below the header's own 12 bytes (an overflow in gltf 1.4.1).
    let mut short = glb.clone();
    short[8..12].copy_from_slice(&4u32.to_le_bytes());
    std::fs::write(t.file("short.glb"), &short).unwrap();
    let e = Scene::load(&t.file("short.glb")).unwrap_err().to_string();
    assert!(e.contains("GLB header gives a length of 4 bytes"), "{e}");
    std::fs::write(t.file("tiny.glb"), b"glTF\x02\0\0").unwrap();
    let e = Scene::load(&t.file("tiny.glb")).unwrap_err().to_string();
    assert!(e.contains("shorter than its 12-byte header"), "{e}");
    // Truncated, it is a clear error.
    std::fs::write(t.file("cut.glb"), &glb[..glb.len() - 20]).unwrap();
    let e = Scene::load(&t.file("cut.glb")).unwrap_err().to_string();
    assert!(e.contains("cut.glb") && e.lines().count() == 1, "{e}");
}

/// Bad files: each one line naming the file, never a panic.
#[test]
fn bad_gltf_files_are_clear_errors() {
    let t = Scratch::new("gltf-bad");
    let material = r#"{"pbrMetallicRoughness":{}}"#;
    let good = gltf_json(&data_uri(&quad_buffer()), material, "", "", "0,1");
    std::fs::write(t.file("outside.bin"), quad_buffer()).unwrap();
    let mut nan = quad_buffer();
    nan[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "a buffer outside the folder",
            good.replace(&data_uri(&quad_buffer()), r#","uri":"../outside.bin""#),
            "points outside the glTF's folder",
        ),
        (
            "an accessor past its view",
            good.replacen(r#""count":4,"type":"VEC3","min""#, r#""count":5,"type":"VEC3","min""#, 1),
            "run past its bufferView",
        ),
        (
            "a 2^32 count",
            good.replacen(r#""count":6"#, r#""count":4294967296"#, 1),
            "4294967296 elements of 2 bytes (stride 2) at offset 0 run past",
        ),
        ("NaN positions", good.replace(&data_uri(&quad_buffer()), &data_uri(&nan)), "not finite"),
        (
            "a cycle",
            gltf_json(&data_uri(&quad_buffer()), material, "", r#",{"children":[0]}"#, "0,1")
                .replace(r#"{"mesh":0}"#, r#"{"mesh":0,"children":[2]}"#),
            "node 0 is reached twice",
        ),
        (
            "points",
            good.replace(r#""indices":2,"#, r#""indices":2,"mode":0,"#),
            "is not drawn",
        ),
        (
            "an unknown required extension",
            good.replacen(r#"{"asset""#, r#"{"extensionsRequired":["KHR_draco_mesh_compression"],"extensionsUsed":["KHR_draco_mesh_compression"],"asset""#, 1),
            "\"KHR_draco_mesh_compression\": Unsupported extension",
        ),
        (
            "a required extension the crate knows but illume does not draw",
            good.replacen(
                r#"{"asset""#,
                r#"{"extensionsRequired":["KHR_materials_emissive_strength"],"extensionsUsed":["KHR_materials_emissive_strength"],"asset""#,
                1,
            ),
            "requires the extension KHR_materials_emissive_strength, which illume does not support",
        ),
        (
            // fuzz/gltf: gltf-json's validation indexed the accessor list unchecked (a panic).
            "POSITION naming a missing accessor",
            good.replace(r#""POSITION":0"#, r#""POSITION":9"#),
            "mesh 0 primitive 0: attribute Valid(Positions) names accessor 9, and the file has 3",
        ),
        ("not JSON", "{\"asset\":".into(), "not valid glTF"),
    ];
    for (what, text, needle) in cases {
        std::fs::write(t.file("b.gltf"), &text).unwrap();
        let e = Scene::load(&t.file("b.gltf")).unwrap_err().to_string();
        assert!(
            e.contains("b.gltf") && e.contains(needle) && e.lines().count() == 1,
            "{what}: {e}"
        );
    }
}

/// Every shipped `.glb` (models/to-gltf.sh) loads and renders, most of its frame covered by
/// the fitted camera, lit (not black) and not saturated.
#[test]
fn the_shipped_glb_models_render() {
    let mut n = 0;
    for dir in std::fs::read_dir("models").unwrap() {
        for f in std::fs::read_dir(dir.unwrap().path()).into_iter().flatten() {
            let p = f.unwrap().path();
            if p.extension().is_none_or(|e| e != "glb") {
                continue;
            }
            let (img, cov) = render(&p, 96);
            let covered: Vec<Vec3> = img
                .pixels
                .iter()
                .zip(&cov)
                .filter(|(_, &c)| c)
                .map(|(p, _)| *p)
                .collect();
            assert!(
                covered.len() > 96 * 96 / 10,
                "{}: {} pixels",
                p.display(),
                covered.len()
            );
            let lit = covered.iter().filter(|p| p.max_element() > 0.05).count();
            let white = covered.iter().filter(|p| p.min_element() >= 1.0).count();
            assert!(
                lit > covered.len() / 2 && white < covered.len() / 100,
                "{}: {lit} lit, {white} white",
                p.display()
            );
            n += 1;
        }
    }
    assert_eq!(n, 3, "spot, teapot, suzanne");
    // The README's picture: the three in one scene file with glTF-material spheres.
    let s = Scene::load(std::path::Path::new("models/gltf.toml")).unwrap();
    assert_eq!(s.objects.len(), 7);
}
