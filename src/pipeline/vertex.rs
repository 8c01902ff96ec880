//! Vertex stage: every vertex through the shader once (indexed shading: a vertex shared by
//! six triangles is transformed and, for Gouraud, lit once).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

use glam::Vec4;

use super::clip::{outcode, PLANES};
use super::setup::{project, project_lanes, Projected};
use super::shader::{Shader, Varyings, LANES};
use crate::par::{self, PhaseTime};
use crate::simd::{Float, Isa, Mask};

/// A vertex's screen position, computed once for all triangles that share it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ScreenVertex {
    /// Projected and snapped position (meaningful when `code` is 0).
    pub proj: Projected,
    /// Clip outcode ([`outcode`]), plus [`NO_SCREEN`] when the vertex cannot be projected.
    pub code: u8,
}

/// Outcode bit: inside the clip volume but without a usable screen position.
pub const NO_SCREEN: u8 = 0x80;

/// Outcode and screen position of a clip-space position.
#[inline(always)]
pub fn to_screen(pos: Vec4, width: u32, height: u32) -> ScreenVertex {
    let code = outcode(pos);
    if code != 0 {
        return ScreenVertex {
            proj: Projected::default(),
            code,
        };
    }
    match project(pos, width, height) {
        Some(proj) => ScreenVertex { proj, code: 0 },
        None => ScreenVertex {
            proj: Projected::default(),
            code: NO_SCREEN,
        },
    }
}

/// [`to_screen`] for [`LANES`] positions at once with the vectors of `isa`, the same bits
/// lane by lane (the outcode's plane distances in glam's order of operations).
#[inline(always)]
pub fn to_screen_lanes<A: Isa>(
    isa: A,
    pos: &[Vec4; LANES],
    width: u32,
    height: u32,
) -> [ScreenVertex; LANES] {
    let c: [A::F; 4] = std::array::from_fn(|k| isa.load(std::array::from_fn(|i| pos[i][k])));
    to_screen_soa(isa, c, width, height)
}

/// [`to_screen_lanes`] for positions already component by component (x, y, z, w lanes), as
/// [`Shader::vertices`] returns them.
#[inline(always)]
pub fn to_screen_soa<A: Isa>(
    isa: A,
    c: [A::F; 4],
    width: u32,
    height: u32,
) -> [ScreenVertex; LANES] {
    let [x, y, z, w] = c;
    // Outcode bit i as the float 2^i (exact), summed over the planes.
    let s = |v: f32| isa.splat(v);
    let mut code = s(0.0);
    for (i, pl) in PLANES.iter().enumerate() {
        let d = (x * s(pl.x) + z * s(pl.z)) + (y * s(pl.y) + w * s(pl.w));
        let outside = !d.simd_ge(s(0.0));
        code += outside.select(s((1u32 << i) as f32), s(0.0));
    }
    // Outside the clip volume the vertex gets Projected::default(): zeros.
    let inside = code.simd_le(s(0.0));
    let proj = project_lanes(isa, c, inside, width, height);
    // In the clip volume but not projectable: NO_SCREEN.
    let code = (inside & !proj.sane)
        .select(s(NO_SCREEN as f32), code)
        .to_i32();
    let (z, inv_w) = (proj.z.to_array(), proj.inv_w.to_array());
    std::array::from_fn(|i| ScreenVertex {
        proj: Projected {
            p: [proj.x[i], proj.y[i]],
            z: z[i],
            inv_w: inv_w[i],
        },
        code: code[i] as u8,
    })
}

/// Vertices after the vertex stage: every vertex's screen position, and the varyings in groups
/// of [`LANES`] (the last group padded) — computed by the vertex stage, or only when a kept
/// triangle first needs them ([`Vertices::var`]): most vertices of a dense mesh belong only to
/// back faces or to triangles that cover no sample, and costly per-vertex work on them (a
/// shader's lighting) would be wasted. The front end reads every triangle's screen positions
/// but the varyings only of the few it keeps.
pub struct Vertices<V> {
    /// The screen positions, vertex by vertex (`range.start + k` at `k`, exactly
    /// `range.len()` of them between draws) and apart from the varyings: one bounds check
    /// finds a vertex, and the front end's pass over every triangle reads a dense 20-byte
    /// stride instead of striding over groups shared with the (much larger) varyings.
    screen: Vec<ScreenVertex>,
    /// Per group, the varyings computed by the vertex stage (empty when on demand).
    var: Vec<[V; LANES]>,
    /// Per group, when the varyings are computed on demand (else empty, and `var` holds
    /// them): set once, by whichever front-end chunk needs the group first (every chunk would
    /// compute the same values: [`Shader::varyings`] is a function of the indices).
    on_demand: Vec<OnceLock<[V; LANES]>>,
    /// The vertex indices held: `range.start + k` is in group `k / LANES`.
    range: std::ops::Range<usize>,
}

impl<V> Default for Vertices<V> {
    fn default() -> Self {
        Vertices {
            screen: Vec::new(),
            var: Vec::new(),
            on_demand: Vec::new(),
            range: 0..0,
        }
    }
}

impl<V: Varyings> Vertices<V> {
    /// Where vertex `i` lands on screen, or `None` outside the range run last.
    #[inline(always)]
    pub fn screen(&self, i: u32) -> Option<&ScreenVertex> {
        self.screen.get((i as usize).wrapping_sub(self.range.start))
    }

    /// The varyings of vertex `i`, which must be in the range run last (its
    /// [`Vertices::screen`] is `Some`); computed with `shader` for its whole group on first
    /// use when they are on demand.
    #[inline(always)]
    pub fn var<S: Shader<Varyings = V>>(&self, i: u32, shader: &S) -> V {
        let k = i as usize - self.range.start;
        let g = k / LANES;
        if !S::VARYINGS_ON_DEMAND || self.on_demand.is_empty() {
            return self.var[g][k % LANES];
        }
        let var = self.on_demand[g].get_or_init(|| {
            let first = (self.range.start + g * LANES) as u32;
            let last = self.range.end as u32 - 1;
            crate::simd::dispatch(GroupVaryings {
                shader,
                indices: std::array::from_fn(|j| (first + j as u32).min(last)),
            })
        });
        var[k % LANES]
    }
}

/// One group's [`Shader::varyings`], compiled per instruction set.
struct GroupVaryings<'a, S> {
    shader: &'a S,
    indices: [u32; LANES],
}

impl<S: Shader> crate::simd::Kernel for GroupVaryings<'_, S> {
    type Output = [S::Varyings; LANES];

    #[inline(always)]
    fn run<A: Isa>(self, isa: A) -> [S::Varyings; LANES] {
        let mut var = [S::Varyings::from_components(|_| 0.0); LANES];
        self.shader.varyings(isa, self.indices, &mut var);
        var
    }
}

/// Runs the vertex shader for the vertex indices `range`, [`LANES`] at a time, and projects
/// each vertex once; in parallel, results in index order. `eager`: through
/// [`Shader::vertices`], varyings included; otherwise through [`Shader::positions`] alone, and
/// [`Vertices::var`] computes a group's varyings when they are first asked for. With `need`
/// (a flag per group of [`LANES`] vertices of `range`), only the flagged groups are run, the
/// others left as they were: a draw that skips every triangle using them (cluster culling)
/// never reads them. Returns the parallel phase's time.
pub fn run<S: Shader>(
    shader: &S,
    range: std::ops::Range<usize>,
    width: u32,
    height: u32,
    eager: bool,
    need: Option<&[AtomicBool]>,
    out: &mut Vertices<S::Varyings>,
) -> PhaseTime {
    out.range = range.clone();
    if range.is_empty() {
        out.screen.clear();
        return PhaseTime::default();
    }
    let groups = range.len().div_ceil(LANES);
    out.screen.resize(groups * LANES, ScreenVertex::default());
    let last = range.end as u32 - 1;
    // Two groups per call: a shader may interleave their work (`Shader::vertices_pair`).
    let stage =
        |p: usize, screen: &mut [[ScreenVertex; LANES]], var: &mut [[S::Varyings; LANES]]| {
            // Groups no kept triangle uses (cluster culling) are left as they were.
            if let Some(need) = need {
                let used = |g: usize| need.get(g).is_some_and(|n| n.load(Ordering::Relaxed));
                if !used(2 * p) && !used(2 * p + 1) {
                    return;
                }
            }
            crate::simd::dispatch(Positions {
                shader,
                first: (range.start + 2 * p * LANES) as u32,
                last,
                size: [width, height],
                screen,
                var,
            })
        };
    let screen = out.screen.as_chunks_mut::<LANES>().0;
    let time = if eager {
        out.on_demand.clear();
        out.var
            .resize(groups, [S::Varyings::from_components(|_| 0.0); LANES]);
        in_parts(screen, &mut out.var, stage)
    } else {
        out.var.clear();
        out.on_demand.resize_with(groups, OnceLock::new);
        in_parts(screen, &mut out.on_demand, |p, screen, lazy| {
            // Varyings left from the previous range are forgotten.
            for l in lazy {
                l.take();
            }
            stage(p, screen, &mut [])
        })
    };
    // The padding of the last group goes: `screen` holds exactly the range.
    out.screen.truncate(range.len());
    time
}

/// Calls `f(p, screen pair, var pair)` for each pair `p` of groups, in contiguous parts laid
/// out over the workers as the front end's chunks are ([`par::for_each_mut_local`]):
/// with index locality, a chunk's triangles then find most of their vertices in the cache of
/// the core that computed them.
fn in_parts<B: Send>(
    screen: &mut [[ScreenVertex; LANES]],
    var: &mut [B],
    f: impl Fn(usize, &mut [[ScreenVertex; LANES]], &mut [B]) + Sync + Send,
) -> PhaseTime {
    debug_assert_eq!(screen.len(), var.len());
    // At most 16 parts per thread, each an even number of groups (whole pairs).
    let per = screen
        .len()
        .div_ceil(2)
        .div_ceil(16 * par::threads())
        .max(1)
        * 2;
    let mut work: Vec<_> = screen
        .chunks_mut(per)
        .zip(var.chunks_mut(per))
        .enumerate()
        .map(|(k, (s, v))| (k * per / 2, s, v))
        .collect();
    par::for_each_mut_local(&mut work, |_, (first, s, v)| {
        for (j, (sp, vp)) in s.chunks_mut(2).zip(v.chunks_mut(2)).enumerate() {
            f(*first + j, sp, vp)
        }
    })
}

/// One or two groups of [`LANES`] vertices through the shader and onto the screen (see
/// [`run`] for `eager`), compiled per instruction set.
struct Positions<'a, S: Shader> {
    shader: &'a S,
    /// The first vertex index, and the last of the range (indices past it repeat it).
    first: u32,
    last: u32,
    size: [u32; 2],
    /// The groups' screen positions, and their varyings (empty: positions only).
    screen: &'a mut [[ScreenVertex; LANES]],
    var: &'a mut [[S::Varyings; LANES]],
}

impl<S: Shader> crate::simd::Kernel for Positions<'_, S> {
    type Output = ();

    #[inline(always)]
    fn run<A: Isa>(self, isa: A) {
        let [w, h] = self.size;
        let idx = |g: usize| -> [u32; LANES] {
            let first = self.first + (g * LANES) as u32;
            std::array::from_fn(|k| (first + k as u32).min(self.last))
        };
        match (self.screen, self.var) {
            ([sa, sb], [va, vb]) => {
                let [ca, cb] = self.shader.vertices_pair(isa, [idx(0), idx(1)], [va, vb]);
                *sa = to_screen_soa(isa, ca, w, h);
                *sb = to_screen_soa(isa, cb, w, h);
            }
            ([sa], [va]) => {
                let c = self.shader.vertices(isa, idx(0), va);
                *sa = to_screen_soa(isa, c, w, h);
            }
            (screen, _) => {
                for (g, s) in screen.iter_mut().enumerate() {
                    let c = self.shader.positions(isa, idx(g));
                    *s = to_screen_soa(isa, c, w, h);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::{Base, Kernel};

    /// Clip-space positions that exercise every outcome: inside, outside each plane, on the
    /// planes, w ≤ 0, tiny and huge w, NaN and infinities in each component, rounding ties.
    fn positions() -> Vec<Vec4> {
        let special = [
            0.0,
            -0.0,
            0.5,
            -1.0,
            1.0,
            63.9,
            64.0,
            65.0,
            -64.0,
            1e-38,
            1e-31,
            3e38,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            2.0,
        ];
        let mut v = Vec::new();
        let mut r = 0x9E37_79B9u32;
        let mut next = || {
            r ^= r << 13;
            r ^= r >> 17;
            r ^= r << 5;
            r
        };
        for _ in 0..4000 {
            let mut c = [0.0f32; 4];
            for x in &mut c {
                let k = next();
                *x = if k % 4 == 0 {
                    special[(k >> 8) as usize % special.len()]
                } else {
                    // Mostly on screen: |x|, |y| < w, 0 < z < w.
                    ((k >> 8) as f32 / (1 << 24) as f32) * 4.0 - 2.0
                };
            }
            v.push(Vec4::from(c));
        }
        // In the clip volume without a usable screen position (w = 0, w < 1e-30).
        v.push(Vec4::new(0.0, 0.0, 0.0, 0.0));
        v.push(Vec4::new(0.0, -0.0, 0.0, 1e-31));
        v.push(Vec4::new(1e-32, 1e-32, 1e-32, 1e-31));
        v.push(Vec4::new(-1e-37, 0.0, 1e-38, 1e-38));
        // One non-finite component each.
        v.push(Vec4::new(f32::INFINITY, 0.0, 0.5, 1.0));
        v.push(Vec4::new(0.0, f32::NAN, 0.5, 1.0));
        v.push(Vec4::new(0.0, 0.0, f32::INFINITY, 1.0));
        v.push(Vec4::new(0.0, 0.0, 0.5, f32::NEG_INFINITY));
        // Pixel-centre ties: x/w = (k / 256 + 0.5) / width · 2 − 1 for some k.
        for k in 0..64 {
            let px = (k as f32 + 0.5) / 256.0;
            v.push(Vec4::new(px / 320.0 * 2.0 - 1.0, 0.25, 0.5, 1.0));
        }
        v
    }

    struct Lanes8(Vec<Vec4>);
    impl Kernel for Lanes8 {
        type Output = Vec<ScreenVertex>;
        fn run<A: Isa>(self, isa: A) -> Vec<ScreenVertex> {
            self.0
                .chunks_exact(LANES)
                .flat_map(|c| to_screen_lanes(isa, c.try_into().unwrap(), 320, 200))
                .collect()
        }
    }

    fn key(s: &ScreenVertex) -> (u8, [i32; 2], u32, u32) {
        (s.code, s.proj.p, s.proj.z.to_bits(), s.proj.inv_w.to_bits())
    }

    /// The vector path equals the scalar `to_screen` bit for bit, on every instruction set.
    #[test]
    fn to_screen_lanes_matches_scalar() {
        let pos = positions();
        let want: Vec<_> = pos.iter().map(|&p| key(&to_screen(p, 320, 200))).collect();
        // Every kind of outcome is present.
        assert!(want.iter().any(|k| k.0 == 0));
        assert!(want.iter().any(|k| k.0 == NO_SCREEN));
        assert!(want.iter().any(|k| k.0 != 0 && k.0 != NO_SCREEN));
        let base: Vec<_> = Lanes8(pos.clone()).run(Base).iter().map(key).collect();
        for (i, (b, w)) in base.iter().zip(&want).enumerate() {
            assert_eq!(b, w, "position {:?}", pos[i]);
        }
        assert_eq!(base.len(), want.len(), "a whole number of groups");
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2::detected() {
            let avx: Vec<_> = crate::simd::avx2::run(Lanes8(pos))
                .iter()
                .map(key)
                .collect();
            assert_eq!(avx, want);
        }
    }
}
