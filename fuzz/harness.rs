//! The fuzz targets' bodies, shared by `fuzz/fuzz_targets/*.rs` and the replay of seeds and
//! crash inputs in `tests/regressions.rs` (both include this file with `#[path]`), so the
//! replay runs exactly what the fuzzer ran.

// Each fuzz target uses one of these functions; the replay test uses them all.
#![allow(dead_code)]

use std::path::Path;

use glam::{Vec3, Vec4};
use illume::raster::{draw, Blend, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::{Frequency, RenderOptions, Scene, Shader};

/// Separates the OBJ text from the bytes every `mtllib` resolves to.
const SEP: &[u8] = b"\n#MTL\n";

/// OBJ (+ MTL) bytes → mesh → the common scene → a 32×32 render at every shading frequency.
///
/// Input layout: the OBJ text, optionally followed by `\n#MTL\n` and the bytes every
/// `mtllib` resolves to (no separator: every `mtllib` is a missing file). The first byte's
/// low bit asks for flat normals. Any outcome but a panic, a hang or a wrong-sized image is fine.
pub fn obj(data: &[u8]) {
    let (obj, mtl) = match data.windows(SEP.len()).position(|w| w == SEP) {
        Some(i) => (&data[..i], Some(&data[i + SEP.len()..])),
        None => (data, None),
    };
    let flat = data.first().is_some_and(|b| b & 1 == 1);
    let loaded =
        illume::internals::scene::obj::load_obj_bytes(Path::new("fuzz.obj"), obj, flat, |_| {
            mtl.map(<[u8]>::to_vec)
                .ok_or_else(|| "no MTL in this input".to_string())
        });
    let Ok(objects) = loaded else { return };
    let Ok(scene) = Scene::around(objects) else {
        return;
    };
    render_small(&scene);
}

/// A 32×32 render at every fixed frequency: any error is fine, a wrong-sized image is not.
fn render_small(scene: &Scene) {
    for f in Frequency::ALL {
        let opts = RenderOptions {
            width: 32,
            height: 32,
            shading: Some(f),
            ..Default::default()
        };
        if let Ok(img) = illume::render(scene, &opts) {
            assert_eq!(img.pixels.len(), 32 * 32);
            assert_eq!(img.to_rgb8(false).len(), 32 * 32 * 3);
        }
    }
}

/// glTF or GLB bytes → scene → a 32×32 render at every shading frequency. Every file the
/// glTF names by URI is missing (data URIs and the GLB chunk are the buffers). Any outcome but
/// a panic, a hang or a wrong-sized image is fine.
pub fn gltf(data: &[u8]) {
    let loaded = illume::internals::scene::gltf::load_gltf_bytes(
        Path::new("fuzz.gltf"),
        data,
        &|_: &Path| Err("no files beside a fuzz input".to_string()),
    );
    let Ok(g) = loaded else { return };
    let Ok(scene) = Scene::from_gltf(g) else {
        return;
    };
    render_small(&scene);
}

/// Clip-space positions straight through; each fragment is 1 (`count`, for additive coverage
/// counts) or its interpolated clip-space xyz.
pub struct Probe<'a> {
    pub clip: &'a [Vec4],
    pub count: bool,
}

impl Shader for Probe<'_> {
    type Varyings = Vec3;
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, Vec3) {
        let p = self.clip[i as usize];
        (p, p.truncate())
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, v: &Vec3, _: &()) -> Vec3 {
        if self.count {
            Vec3::ONE
        } else {
            *v
        }
    }
}

/// Raw triangle lists — any f32 bit patterns, NaN, ±inf, denormals, 1e38 — straight into
/// `pipeline::draw` on a small framebuffer.
///
/// Input layout: 4 header bytes (state flags, width, height, explicit index triples), then
/// 16-byte clip-space vertices (x, y, z, w as little-endian f32 bits), then the index triples
/// (one byte per index, so some point past the vertex list). Without explicit indices the
/// vertices are taken three by three. `force_count` counts coverage whatever the flags say.
///
/// Checked: no panic (in particular no i64 overflow in the fixed-point edge functions: fuzz
/// builds have overflow checks on), counters consistent, and with additive blending and no
/// depth test no pixel is covered more often than there are triangles (the pieces a clipped
/// triangle is cut into never overlap).
pub fn triangles(data: &[u8], force_count: bool) {
    if data.len() < 4 {
        return;
    }
    let (hdr, rest) = data.split_at(4);
    let flags = hdr[0];
    // Up to 130 px: crosses the 64-px tile and 8-px block boundaries.
    let (w, h) = (1 + hdr[1] as u32 % 130, 1 + hdr[2] as u32 % 130);
    let idx_len = (hdr[3] as usize * 3).min(rest.len());
    let (vbytes, ibytes) = rest.split_at(rest.len() - idx_len);
    let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let clip: Vec<Vec4> = vbytes
        .chunks_exact(16)
        .map(|c| Vec4::new(f(&c[0..]), f(&c[4..]), f(&c[8..]), f(&c[12..])))
        .collect();
    let indices: Vec<[u32; 3]> = if ibytes.is_empty() {
        (0..clip.len() as u32 / 3)
            .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
            .collect()
    } else {
        ibytes
            .chunks_exact(3)
            .map(|c| [c[0] as u32, c[1] as u32, c[2] as u32])
            .collect()
    };
    let count = force_count || flags & 0x20 != 0;
    let state = RasterState {
        cull: match flags & 3 {
            _ if force_count => CullMode::None,
            0 => CullMode::None,
            1 => CullMode::Back,
            _ => CullMode::Front,
        },
        depth_test: !count && flags & 4 != 0,
        depth_write: !force_count && flags & 8 != 0,
        blend: if count || flags & 16 != 0 {
            Blend::Add
        } else {
            Blend::Replace
        },
        keep_depth: flags & 0x40 == 0,
    };
    let mut fb = Framebuffer::new(w, h).unwrap();
    let shader = Probe { clip: &clip, count };
    let stats = draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &shader,
        &DrawCall::new(clip.len(), &indices).with_state(state),
    );
    assert_eq!(stats.triangles_in, indices.len() as u64);
    assert!(stats.culled <= stats.triangles_in);
    assert!(stats.fragments_shaded <= stats.triangles_in * (w * h) as u64);
    if count {
        for y in 0..h {
            for x in 0..w {
                let n = fb.pixel(x, y).x;
                assert!(
                    n <= indices.len() as f32,
                    "pixel ({x},{y}) covered {n} times by {} triangles",
                    indices.len()
                );
            }
        }
    }
}
