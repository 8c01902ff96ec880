//! Shared by the integration tests: a constant-colour clip-space shader, the additive
//! counting state, and the exact integer coverage reference with the top-left rule
//! (independent of the rasterizer's code), plus a small deterministic generator.

use glam::{Vec3, Vec4};
use illume::raster::{draw, Blend, CullMode, DrawBuffers, DrawCall, Framebuffer, RasterState};
use illume::Shader;

/// Positions given directly in clip space; the fragment colour is constant `value`.
pub struct Flat<'a> {
    pub clip: &'a [Vec4],
    pub value: Vec3,
}

impl Shader for Flat<'_> {
    type Varyings = ();
    type Face = ();
    fn vertex(&self, i: u32) -> (Vec4, ()) {
        (self.clip[i as usize], ())
    }
    fn face(&self, _: [u32; 3]) {}
    fn fragment(&self, _: &(), _: &()) -> Vec3 {
        self.value
    }
}

pub const COUNT: RasterState = RasterState {
    cull: CullMode::None,
    depth_test: false,
    depth_write: false,
    blend: Blend::Add,
    keep_depth: true,
};

/// Pixel coordinates (y down) → clip space with w = 1 for a `w × h` image. With power-of-two
/// sizes and coordinates on the 1/256 grid this is exact, so the rasterizer sees exactly the
/// fixed-point vertices the reference sees.
pub fn to_clip(p: [f64; 2], w: u32, h: u32) -> Vec4 {
    Vec4::new(
        (2.0 * p[0] / w as f64 - 1.0) as f32,
        (1.0 - 2.0 * p[1] / h as f64) as f32,
        0.5,
        1.0,
    )
}

/// Count of fragments per pixel after drawing `tris` (pixel coordinates) additively.
pub fn counts(tris: &[[[f64; 2]; 3]], w: u32, h: u32, cull: CullMode) -> Vec<u32> {
    let clip: Vec<Vec4> = tris.iter().flatten().map(|&p| to_clip(p, w, h)).collect();
    let idx: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    let mut fb = Framebuffer::new(w, h).unwrap();
    let shader = Flat {
        clip: &clip,
        value: Vec3::ONE,
    };
    draw(
        &mut DrawBuffers::new(),
        &mut fb,
        &shader,
        &DrawCall::new(clip.len(), &idx).with_state(RasterState { cull, ..COUNT }),
    );
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            out.push(fb.pixel(x, y).x as u32);
        }
    }
    out
}

/// The reference: a sample is covered when it is strictly inside, or on an edge that is a
/// top edge (exactly horizontal, the third vertex below it) or a left edge (not horizontal,
/// the triangle to its right) — the Direct3D rule stated geometrically, evaluated with exact
/// integer arithmetic on the 1/256 grid (coordinates scaled by 512 so pixel centres are
/// integers too).
pub fn reference_covered(t: [[f64; 2]; 3], px: u32, py: u32) -> bool {
    let q = |v: [f64; 2]| {
        [
            (v[0] * 512.0).round() as i128,
            (v[1] * 512.0).round() as i128,
        ]
    };
    let [a, b, c] = t.map(q);
    let s = [px as i128 * 512 + 256, py as i128 * 512 + 256];
    let cross = |p: [i128; 2], q: [i128; 2], r: [i128; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let area = cross(a, b, c);
    if area == 0 {
        return false;
    }
    for (p, q, r) in [(a, b, c), (b, c, a), (c, a, b)] {
        let side_r = cross(p, q, r).signum();
        let side_s = cross(p, q, s).signum();
        if side_s == 0 {
            let top = p[1] == q[1] && r[1] > p[1];
            // Third vertex to the right of the line at its own height: x_line(r.y) < r.x.
            let left = p[1] != q[1] && {
                let num = (q[0] - p[0]) * (r[1] - p[1]); // (x_line(r.y) − p.x)·(q.y − p.y)
                let dy = q[1] - p[1];
                // x_line(r.y) < r.x  ⇔  num/dy < r.x − p.x
                if dy > 0 {
                    num < (r[0] - p[0]) * dy
                } else {
                    num > (r[0] - p[0]) * dy
                }
            };
            if !(top || left) {
                return false;
            }
        } else if side_s != side_r {
            return false;
        }
    }
    true
}

/// A small deterministic generator (64-bit LCG, Knuth's MMIX constants).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    /// A coordinate on the 1/256 grid in [lo, hi).
    pub fn coord(&mut self, lo: f64, hi: f64) -> f64 {
        let steps = ((hi - lo) * 256.0) as u64;
        lo + (self.next() % steps) as f64 / 256.0
    }
    /// A coordinate on the pixel-centre or pixel-edge lattice, to provoke ties.
    pub fn lattice(&mut self, lo: f64, hi: f64) -> f64 {
        let steps = ((hi - lo) * 2.0) as u64;
        lo + (self.next() % steps) as f64 / 2.0
    }
}

/// A fresh directory under the system's temporary directory for one test's files, removed
/// with everything in it when dropped, so a test run leaves nothing behind in /tmp.
pub struct Scratch(tempfile::TempDir);

impl Scratch {
    pub fn new(tag: &str) -> Scratch {
        let dir = tempfile::Builder::new()
            .prefix(&format!("illume-{tag}-"))
            .tempdir()
            .expect("create a temporary directory");
        Scratch(dir)
    }

    pub fn path(&self) -> &std::path::Path {
        self.0.path()
    }

    /// `name` inside the directory.
    pub fn file(&self, name: impl AsRef<std::path::Path>) -> std::path::PathBuf {
        self.0.path().join(name)
    }
}
