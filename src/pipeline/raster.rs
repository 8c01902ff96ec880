//! Tile rasterization, deferred: [`rasterize`] walks each triangle's 8×8 blocks (classified
//! whole: reject / accept / test each pixel), evaluates a block row as [`LANES`] pixels at once
//! (integer edge test, depth test, depth write), and stores the perspective-correct varyings of
//! the surviving fragments in the tile's [`TileScratch`]; [`resolve`] then shades every pixel
//! that kept a fragment exactly once, [`LANES`] neighbours per call of
//! [`Shader::fragments`]. A pixel covered by several triangles is therefore shaded once (no
//! overdraw shading) and tiny triangles still fill whole shading batches. A large triangle's
//! depth and varyings are stepped as planes from row to row (`Planes`); a small one's are
//! computed at every row from its exact edge values (which [`Point::of`] reproduces).
//!
//! One file on purpose (about 900 lines): the block loops, the point path and the resolve
//! share the lane layout and the scratch, and are compiled together into each instruction
//! set's clone.

use super::bin::Coverage;
use super::framebuffer::{TILE, TILE_PIXELS, TILE_RUNS};
use super::setup::{Point, Triangle, HALF, ONE};
use super::shader::{ColorLanes, Lanes, Run, Shader, Varyings, LANES, MAX_COMPONENTS};

use crate::simd::{Float, Int, Isa, Mask};

/// Block edge for whole-block accept/reject; one block row is one batch of [`LANES`] pixels.
pub const BLOCK: i32 = LANES as i32;

/// How fragments combine with what is already in the framebuffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Blend {
    /// The fragment replaces the pixel.
    #[default]
    Replace,
    /// The fragment is added to the pixel (used to count coverage).
    Add,
}

/// Fixed-function state of a draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RasterState {
    /// Face culling.
    pub cull: super::CullMode,
    /// Keep only fragments nearer than the stored depth (`z < depth`).
    pub depth_test: bool,
    /// Store the depth of accepted fragments.
    pub depth_write: bool,
    /// Colour combination.
    pub blend: Blend,
    /// Keep the draw's depth in the framebuffer (default). Off, the draw promises that
    /// nothing reads its depth afterwards (no depth test before the next clear, no
    /// [`Framebuffer::depth_at`](super::Framebuffer::depth_at)), and a one-segment draw then
    /// stores colour only: 12 of a pixel's 16 bytes (see [`super::framebuffer`]).
    pub keep_depth: bool,
}

impl Default for RasterState {
    fn default() -> Self {
        RasterState {
            cull: super::CullMode::Back,
            depth_test: true,
            depth_write: true,
            blend: Blend::Replace,
            keep_depth: true,
        }
    }
}

impl RasterState {
    /// Whether `S`'s fragments wait for [`resolve`] (deferred shading) under this state, or
    /// are shaded as they pass the depth test.
    #[inline(always)]
    pub fn defers<S: Shader>(&self) -> bool {
        S::DEFERRED && self.blend == Blend::Replace
    }
}

impl Blend {
    /// Combines the colours `rgb` of the lanes `mask` into the stored run `dst`, all eight
    /// pixels at once for [`Blend::Replace`].
    #[inline(always)]
    fn apply<A: Isa>(self, isa: A, rgb: &ColorLanes, mask: u8, dst: &mut ColorLanes) {
        match self {
            Blend::Replace => {
                for (d, c) in dst.iter_mut().zip(rgb) {
                    isa.store_lanes(mask, isa.load(*c), d);
                }
            }
            Blend::Add => {
                let mut bits = mask;
                while bits != 0 {
                    let i = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    for (d, c) in dst.iter_mut().zip(rgb) {
                        d[i] += c[i];
                    }
                }
            }
        }
    }
}

/// One tile's pixels, borrowed for the duration of its rasterization.
pub struct TileTarget<'a> {
    /// Colour, 64×64 row-major in runs of [`LANES`] pixels (see [`super::Framebuffer`]).
    pub color: &'a mut [ColorLanes; TILE_RUNS],
    /// Depth, 64×64 row-major.
    pub depth: &'a mut [f32; TILE_PIXELS],
    /// Bit `x` of row `y` set once pixel (x, y) has been written (see
    /// [`super::Framebuffer`]'s fast clear): every colour write sets its bit.
    pub written: &'a mut [u64; TILE as usize],
    /// Pixel coordinates of the tile's top-left corner.
    pub origin: [i32; 2],
}

/// Per-worker storage of the fragments a tile keeps until [`resolve`] shades them: the
/// varyings (component-major per run of [`LANES`] pixels) and face value of the nearest
/// fragment so far at each pixel, and a bit per pixel saying whether there is one. Allocated
/// once per worker, reused for every tile.
pub struct TileScratch<V, F> {
    /// `soa[g·N + c][lane]`: component `c` of pixel `g·LANES + lane` (N = V::COMPONENTS).
    soa: Vec<[f32; LANES]>,
    faces: Vec<F>,
    /// Bit `x` of `pending[y]`: pixel (x, y) of the tile holds an unshaded fragment.
    pending: [u64; TILE as usize],
    _v: std::marker::PhantomData<V>,
}

impl<V: Varyings, F: Copy> Default for TileScratch<V, F> {
    fn default() -> Self {
        TileScratch {
            soa: Vec::new(),
            faces: Vec::new(),
            pending: [0; TILE as usize],
            _v: std::marker::PhantomData,
        }
    }
}

impl<V: Varyings, F: Copy> TileScratch<V, F> {
    /// Fills the buffers on first use (any value will do: only pending pixels are read back).
    #[inline]
    fn prepare(&mut self, f: &F) {
        if self.faces.len() < TILE_PIXELS {
            self.soa = vec![[0.0; LANES]; TILE_PIXELS / LANES * V::COMPONENTS];
            self.faces = vec![*f; TILE_PIXELS];
        }
    }

    /// Where in `soa` the component arrays of the run of [`LANES`] pixels from `idx` (a
    /// multiple of [`LANES`]) lie.
    #[inline(always)]
    fn span(idx: usize) -> std::ops::Range<usize> {
        let (g, n) = (idx / LANES, V::COMPONENTS);
        g * n..g * n + n
    }

    /// The stored varyings (component arrays) of the run of [`LANES`] pixels from `idx`.
    #[inline(always)]
    fn varyings(&mut self, idx: usize) -> &mut [[f32; LANES]] {
        &mut self.soa[Self::span(idx)]
    }

    /// The run from `idx` (a multiple of [`LANES`]) as [`Shader::fragments`]' arguments.
    #[inline(always)]
    fn run<'a>(&'a self, idx: usize, mask: u8, out: &'a mut ColorLanes) -> Run<'a, V, F> {
        Run {
            varyings: Lanes::new(&self.soa[Self::span(idx)]),
            faces: self.faces[idx..idx + LANES].try_into().unwrap(),
            mask,
            out,
        }
    }
}

impl TileTarget<'_> {
    /// The colours of the run of [`LANES`] pixels from `idx` (a multiple of [`LANES`]).
    #[inline(always)]
    fn color_run(&mut self, idx: usize) -> &mut ColorLanes {
        &mut self.color[(idx / LANES) % TILE_RUNS]
    }
}

/// Rasterizes `tri` into the tile; returns the number of fragments that passed the depth
/// test. With [`Blend::Replace`] their shading waits for [`resolve`]; with [`Blend::Add`]
/// every fragment is shaded and added at once.
#[inline(always)]
pub fn rasterize<S: Shader, A: Isa>(
    isa: A,
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
    scratch: &mut TileScratch<S::Varyings, S::Face>,
) -> u64 {
    let [ox, oy] = tile.origin;
    let t = TILE as i32;
    let x0 = tri.min[0].max(ox);
    let y0 = tri.min[1].max(oy);
    let x1 = tri.max[0].min(ox + t - 1);
    let y1 = tri.max[1].min(oy + t - 1);
    if x0 > x1 || y0 > y1 {
        return 0;
    }
    const {
        assert!(<S::Varyings as Varyings>::COMPONENTS <= MAX_COMPONENTS);
    }
    scratch.prepare(&tri.face);
    let rs = RowSteps::new(isa, tri);
    let mut kept = 0;
    // A small triangle (most of a dense mesh's): its box is at most 16 rows by 24 columns and
    // mostly partly covered, so its rows are edge-tested directly, the whole box as one row of
    // blocks, without classifying 8×8 blocks first (measured on the bunny's raster stage:
    // boxes up to 8×16 gain ~7 %, 16×24 a few % more, larger no more).
    //
    // A large triangle (its whole box beyond that size; judged on the whole box, so that its
    // pixels are computed alike in every tile) is walked block by block and has its
    // interpolants stepped from row to row as planes ([`Planes`]): far fewer operations a row.
    let planar = tri.max[1] - tri.min[1] >= 2 * BLOCK || tri.max[0] - tri.min[0] >= 3 * BLOCK;
    let planes = planar.then(|| Planes::new(isa, tri));
    let deferred = state.defers::<S>() && !(planar && S::CHEAP);
    let corners = planar.then(|| BlockCorners::new(&rs));
    // Blocks aligned to the tile grid.
    let mut by = if planar {
        oy + ((y0 - oy) / BLOCK) * BLOCK
    } else {
        y0
    };
    while by <= y1 {
        let (py0, py1) = if planar {
            (by.max(y0), (by + BLOCK - 1).min(y1))
        } else {
            (y0, y1)
        };
        let mut bx = ox + ((x0 - ox) / BLOCK) * BLOCK;
        // E_k at the block's first sample (row py0), stepped exactly from block to block.
        // Classified from there as an 8×8 block, which holds the rows py0..=py1.
        let sx = bx as i64 * ONE + HALF;
        let mut ef = if planar {
            tri.edges.map(|e| e.eval(sx, py0 as i64 * ONE + HALF))
        } else {
            [0; 3]
        };
        while bx <= x1 {
            let rect = Rect::new(bx, [x0, x1], [py0, py1], ef);
            let coverage = match &corners {
                Some(c) => {
                    let coverage = c.classify(ef);
                    ef = std::array::from_fn(|k| ef[k] + rs.steps[k] * BLOCK as i64);
                    coverage
                }
                None => Coverage::Partial,
            };
            let (t, pl) = ((&mut *tile, state, &mut *scratch), planes.as_ref());
            kept += match coverage {
                Coverage::Outside => 0,
                Coverage::Inside => {
                    any_block::<S, A, true>(shader, tri, t, &rs, rect, deferred, pl)
                }
                Coverage::Partial => {
                    any_block::<S, A, false>(shader, tri, t, &rs, rect, deferred, pl)
                }
            };
            bx += BLOCK;
        }
        by = py1 + 1;
    }
    kept
}

/// Whole-block accept/reject of 8×8 blocks: E_k is linear, so over a block its extremes lie
/// at two corners, a fixed offset from its value at the first sample.
struct BlockCorners {
    /// max over the block of E_k − E_k(first sample), less bias_k.
    hi: [i64; 3],
    /// min over the block of E_k − E_k(first sample), less bias_k.
    lo: [i64; 3],
}

impl BlockCorners {
    #[inline(always)]
    fn new<A: Isa>(rs: &RowSteps<A>) -> Self {
        let span = (BLOCK - 1) as i64;
        let d = |k: usize| [rs.steps[k] * span, rs.row_steps[k] * span];
        BlockCorners {
            hi: std::array::from_fn(|k| d(k)[0].max(0) + d(k)[1].max(0) - rs.bias[k]),
            lo: std::array::from_fn(|k| d(k)[0].min(0) + d(k)[1].min(0) - rs.bias[k]),
        }
    }

    /// Whether the 8×8 block whose first sample has edge values `e0` lies outside an edge,
    /// inside all three, or across one (a conservative answer for the part inside the
    /// bounding box).
    #[inline(always)]
    fn classify(&self, e0: [i64; 3]) -> Coverage {
        let mut inside = true;
        for (k, e0) in e0.into_iter().enumerate() {
            if e0 + self.hi[k] < 0 {
                return Coverage::Outside;
            }
            inside &= e0 + self.lo[k] >= 0;
        }
        if inside {
            Coverage::Inside
        } else {
            Coverage::Partial
        }
    }
}

/// One block through [`plane_block`] (with `planes`) or [`block`], `DEFER` as `deferred`.
#[inline(always)]
fn any_block<S: Shader, A: Isa, const FULL: bool>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    t: Target<'_, '_, S>,
    rs: &RowSteps<A>,
    rect: Rect,
    deferred: bool,
    planes: Option<&Planes<A>>,
) -> u64 {
    let (tile, state, scratch) = t;
    // The usual state as a constant, so that its copy of the block loops has no per-row
    // tests of depth test, depth write and blend (the raster never reads `cull`).
    const USUAL: RasterState = RasterState {
        cull: super::CullMode::Back,
        depth_test: true,
        depth_write: true,
        blend: Blend::Replace,
        keep_depth: true,
    };
    // Not a closure: it would not inherit the instruction-set clone's target features.
    if state.depth_test && state.depth_write && state.blend == Blend::Replace {
        block_of::<S, A, FULL>(
            shader,
            tri,
            (tile, &USUAL, scratch),
            rs,
            rect,
            deferred,
            planes,
        )
    } else {
        block_of::<S, A, FULL>(
            shader,
            tri,
            (tile, state, scratch),
            rs,
            rect,
            deferred,
            planes,
        )
    }
}

/// [`any_block`]'s dispatch on `deferred` and `planes`.
#[inline(always)]
fn block_of<S: Shader, A: Isa, const FULL: bool>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    t: Target<'_, '_, S>,
    rs: &RowSteps<A>,
    rect: Rect,
    deferred: bool,
    planes: Option<&Planes<A>>,
) -> u64 {
    match (deferred, planes) {
        (true, Some(pl)) => plane_block::<S, A, FULL, true>(shader, tri, t, rs, pl, rect),
        (false, Some(pl)) => plane_block::<S, A, FULL, false>(shader, tri, t, rs, pl, rect),
        (true, None) => block::<S, A, FULL, true>(shader, tri, t, rs, rect),
        (false, None) => block::<S, A, FULL, false>(shader, tri, t, rs, rect),
    }
}

/// Where a block's fragments go: the tile, the fixed-function state, the tile's kept
/// fragments.
type Target<'a, 'b, S> = (
    &'a mut TileTarget<'b>,
    &'a RasterState,
    &'a mut TileScratch<<S as Shader>::Varyings, <S as Shader>::Face>,
);

/// A triangle's per-lane constants along a block row, the same for every block.
#[derive(Clone, Copy)]
struct RowSteps<A: Isa> {
    /// The instruction set the block rows run on.
    isa: A,
    /// ∂E_i/∂x per pixel.
    steps: [i64; 3],
    /// ∂E_i/∂y per pixel: from one block row to the next.
    row_steps: [i64; 3],
    bias: [i64; 3],
    /// Every |step| fits the i32 lanes (edges shorter than ~2000 px in y); else the exact
    /// edge test runs in i64 lane by lane.
    narrow: bool,
    /// lane·step_i.
    lane_steps: [A::I; 3],
    /// lane·∂l_i/∂x: the barycentric weights l_i = E_i / (2·area) along a row.
    dl: [A::F; 3],
    /// z at the vertices.
    tz: [A::F; 3],
}

impl<A: Isa> RowSteps<A> {
    #[inline(always)]
    fn new<V, F>(isa: A, tri: &Triangle<V, F>) -> Self {
        let lane_i = isa.load_i([0, 1, 2, 3, 4, 5, 6, 7]);
        let lane_f = isa.load([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let steps = tri.edges.map(|e| e.a as i64 * ONE);
        RowSteps {
            isa,
            steps,
            row_steps: tri.edges.map(|e| e.b as i64 * ONE),
            bias: tri.edges.map(|e| e.bias()),
            narrow: steps.iter().all(|s| s.abs() < MAX_I32_STEP),
            lane_steps: steps.map(|s| isa.splat_i(s as i32) * lane_i),
            dl: steps.map(|s| isa.splat(s as f32 * tri.inv_area) * lane_f),
            tz: tri.z.map(|z| isa.splat(z)),
        }
    }
}

/// The part of one 8×8 block inside a triangle's bounding box.
#[derive(Clone, Copy)]
struct Rect {
    /// Left pixel column of the block.
    bx: i32,
    /// First and last row.
    rows: [i32; 2],
    /// Lanes (columns `bx + i`) inside the bounding box.
    lanes: u8,
    /// E_k at the sample (bx, rows[0]), for a block of a large triangle (else unused).
    e0: [i64; 3],
}

impl Rect {
    /// The block column from `bx` over the rows `rows`, limited to the columns `x0..=x1`,
    /// whose first sample has edge values `e0`.
    #[inline(always)]
    fn new(bx: i32, [x0, x1]: [i32; 2], rows: [i32; 2], e0: [i64; 3]) -> Rect {
        let (px0, px1) = (bx.max(x0), (bx + BLOCK - 1).min(x1));
        // Lanes px0 − bx ..= px1 − bx of each block row lie inside the bounding box.
        let lanes = (0xFFu32 << (px0 - bx)) & (0xFFu32 >> (BLOCK - 1 - (px1 - bx)));
        Rect {
            bx,
            rows,
            lanes: lanes as u8,
            e0,
        }
    }
}

/// Largest |∂E/∂x| per pixel for which a block row's edge values fit the i32 fast path:
/// 7·step < 2³⁰, so (clamped base) + lane·step stays inside i32.
const MAX_I32_STEP: i64 = (1 << 30) / 8;

/// Largest |∂E/∂x| and |∂E/∂y| per pixel for which [`plane_block`] steps the edge values of
/// a whole block in i32 lanes: 7 columns and 7 rows move E by less than 14·2²⁶ < 2³⁰.
const MAX_STEPPED: i64 = 1 << 26;

/// A large triangle's interpolants as planes over the screen, stepped from row to row
/// instead of computed from the barycentric weights at every row: z, Q = Σ l_k/w_k and,
/// per varying component c, N_c = Σ_{k=1,2} l_k·(v_kc − v_0c)/w_k, all linear in screen
/// space, so that the perspective-correct value is v_0c + N_c / Q (Heckbert & Moreton
/// 1991, relative to vertex 0 so that a constant varying stays exact). A block row then
/// costs one addition per plane, one division, and a product and a sum per component.
struct Planes<A: Isa> {
    /// (v_kc − v_0c) / w_k for k = 1, 2: the coefficients of the N_c planes.
    coef: [[f32; 2]; MAX_COMPONENTS],
    /// v_0c in every lane.
    v0: [A::F; MAX_COMPONENTS],
    /// ∂N_c/∂y per pixel row, in every lane.
    dn: [A::F; MAX_COMPONENTS],
    /// ∂z/∂y and ∂Q/∂y per pixel row.
    dz: A::F,
    dq: A::F,
    /// ∂E_i/∂y per pixel row in i32 lanes, when `stepped`.
    edge_dy: [A::I; 3],
    /// Every edge's ∂E/∂x and ∂E/∂y is below [`MAX_STEPPED`]: the coverage of a block row
    /// comes from edge values stepped in i32 lanes; otherwise as in [`block`].
    stepped: bool,
}

impl<A: Isa> Planes<A> {
    #[inline(always)]
    fn new<V: Varyings, F>(isa: A, tri: &Triangle<V, F>) -> Self {
        // ∂l_k/∂y = (∂E_k/∂y)/(2·area) per pixel row.
        let dly: [f32; 3] = tri.edges.map(|e| (e.b as i64 * ONE) as f32 * tri.inv_area);
        let plane = |c: [f32; 3]| dly[0] * c[0] + dly[1] * c[1] + dly[2] * c[2];
        let mut coef = [[0.0; 2]; MAX_COMPONENTS];
        let mut v0 = [isa.splat(0.0); MAX_COMPONENTS];
        let mut dn = [isa.splat(0.0); MAX_COMPONENTS];
        for c in 0..V::COMPONENTS {
            let v = tri.var.each_ref().map(|v| v.component(c));
            let rel = |k: usize| (v[k] - v[0]) * tri.inv_w[k];
            coef[c] = [rel(1), rel(2)];
            v0[c] = isa.splat(v[0]);
            dn[c] = isa.splat(dly[1] * coef[c][0] + dly[2] * coef[c][1]);
        }
        let stepped = tri.edges.iter().all(|e| {
            (e.a as i64 * ONE).abs() < MAX_STEPPED && (e.b as i64 * ONE).abs() < MAX_STEPPED
        });
        Planes {
            coef,
            v0,
            dn,
            dz: isa.splat(plane(tri.z)),
            dq: isa.splat(plane(tri.inv_w)),
            edge_dy: tri.edges.map(|e| isa.splat_i((e.b as i64 * ONE) as i32)),
            stepped,
        }
    }
}

/// [`block`] for a large triangle: the same coverage and depth test, with z and the
/// varyings stepped as [`Planes`] from the block's first row.
#[inline(always)]
fn plane_block<S: Shader, A: Isa, const FULL: bool, const DEFER: bool>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    (tile, state, scratch): Target<'_, '_, S>,
    rs: &RowSteps<A>,
    pl: &Planes<A>,
    rect: Rect,
) -> u64 {
    let [ox, oy] = tile.origin;
    let isa = rs.isa;
    let n = S::Varyings::COMPONENTS;
    let sx = rect.bx as i64 * ONE + HALF;
    let first = rect.e0;
    // The planes at the block's first row, from its exact edge values as in `block`.
    let l: [A::F; 3] =
        std::array::from_fn(|k| isa.splat(first[k] as f32 * tri.inv_area) + rs.dl[k]);
    let mut z = l[0] * rs.tz[0] + l[1] * rs.tz[1] + l[2] * rs.tz[2];
    let q: [A::F; 3] = std::array::from_fn(|k| l[k] * isa.splat(tri.inv_w[k]));
    let mut qs = q[0] + q[1] + q[2];
    let mut nc = [isa.splat(0.0); MAX_COMPONENTS];
    for (nc, v) in nc.iter_mut().zip(&pl.coef).take(n) {
        *nc = l[1] * isa.splat(v[0]) + l[2] * isa.splat(v[1]);
    }
    // E_k − bias_k + lane·step_k in i32 lanes; clamping the first row's value to ±2³⁰
    // keeps every sign over the block, which moves E by less than 2³⁰ (`MAX_STEPPED`).
    let mut e: [A::I; 3] = std::array::from_fn(|k| {
        let e0 = (first[k] - rs.bias[k]).clamp(-(1 << 30), 1 << 30) as i32;
        isa.splat_i(e0) + rs.lane_steps[k]
    });
    let mut kept = 0;
    for py in rect.rows[0]..=rect.rows[1] {
        // The row's work, then the step to the next row: a row's values are dead once it
        // is done, so the planes need no second set of registers.
        'row: {
            let mut cover = rect.lanes;
            if !FULL {
                let m = if pl.stepped {
                    let neg = isa.splat_i(-1);
                    (e[0].simd_gt(neg) & e[1].simd_gt(neg) & e[2].simd_gt(neg)).to_bitmask()
                } else {
                    let base = tri.edges.map(|e| e.eval(sx, py as i64 * ONE + HALF));
                    row_coverage(isa, rs, base)
                };
                cover &= m;
                if cover == 0 {
                    break 'row;
                }
            }
            let y = (py - oy) as usize & (TILE as usize - 1);
            let col = (rect.bx - ox) as usize & (TILE as usize - LANES);
            // A cut-out shader's test needs the varyings before the depth test; any other
            // shader's `cuts()` is a constant `false`, so its rows compute them after the
            // test, only for rows that pass, as before cut-outs existed.
            let cut = if shader.cuts() {
                let mut c = [[0.0; LANES]; MAX_COMPONENTS];
                plane_varyings(isa, pl, &nc, qs, &mut c[..n]);
                cover = shader.keep(isa, Lanes::new(&c[..n]), &tri.face, cover);
                if cover == 0 {
                    break 'row;
                }
                Some(c)
            } else {
                None
            };
            let pass = depth_row(isa, tile, state, y, col, z, cover);
            if pass == 0 {
                break 'row;
            }
            // A `match`, not `unwrap_or_else`: a closure would not be compiled with the
            // instruction-set clone's target features.
            let comps = match cut {
                Some(c) => c,
                None => {
                    let mut c = [[0.0; LANES]; MAX_COMPONENTS];
                    plane_varyings(isa, pl, &nc, qs, &mut c[..n]);
                    c
                }
            };
            let at = [y, col];
            emit::<S, A, DEFER>(
                isa,
                shader,
                tri,
                tile,
                state,
                scratch,
                at,
                pass,
                &comps[..n],
            );
            kept += pass.count_ones() as u64;
        }
        e = [
            e[0] + pl.edge_dy[0],
            e[1] + pl.edge_dy[1],
            e[2] + pl.edge_dy[2],
        ];
        z += pl.dz;
        qs += pl.dq;
        for (nc, dn) in nc.iter_mut().zip(&pl.dn).take(n) {
            *nc += *dn;
        }
    }
    kept
}

/// The varyings of a block row from its stepped planes: `(v0 + n·s)` with `s = 1/Σ q`.
#[inline(always)]
fn plane_varyings<A: Isa>(
    isa: A,
    pl: &Planes<A>,
    nc: &[A::F; MAX_COMPONENTS],
    qs: A::F,
    out: &mut [[f32; LANES]],
) {
    let s = isa.splat(1.0) / qs;
    for (c, dst) in out.iter_mut().enumerate() {
        *dst = (pl.v0[c] + nc[c] * s).to_array();
    }
}

/// The lanes of the block row whose first sample has edge values `base` that lie inside
/// all three edges, exact: in i32 lanes after clamping when the steps allow, else in i64.
#[inline(always)]
fn row_coverage<A: Isa>(isa: A, rs: &RowSteps<A>, base: [i64; 3]) -> u8 {
    if rs.narrow {
        let mut inside = isa.mask(0xFF);
        for (k, b) in base.into_iter().enumerate() {
            // Covered when E_k − bias_k ≥ 0. Clamping to ±2³⁰ keeps every sign, since the
            // row varies by less than 2³⁰.
            let e0 = (b - rs.bias[k]).clamp(-(1 << 30), 1 << 30) as i32;
            inside &= (isa.splat_i(e0) + rs.lane_steps[k]).simd_gt(isa.splat_i(-1));
        }
        inside.to_bitmask()
    } else {
        wide_row_coverage(base, rs.steps, rs.bias)
    }
}

/// One block, a row of [`LANES`] pixels at a time. `FULL`: the block is inside all three
/// edges, so the edge test is skipped. `DEFER`: store fragments for [`resolve`] instead of
/// shading and adding them here.
#[inline(always)]
fn block<S: Shader, A: Isa, const FULL: bool, const DEFER: bool>(
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    (tile, state, scratch): Target<'_, '_, S>,
    rs: &RowSteps<A>,
    rect: Rect,
) -> u64 {
    let [ox, oy] = tile.origin;
    let RowSteps {
        isa,
        steps: _,
        row_steps: dy,
        bias: _,
        narrow: _,
        lane_steps: _,
        dl,
        tz,
    } = *rs;
    let mut kept = 0;
    // E_i at the row's first sample, stepped exactly (integers) from row to row.
    let sx = rect.bx as i64 * ONE + HALF;
    let mut next = tri
        .edges
        .map(|e| e.eval(sx, rect.rows[0] as i64 * ONE + HALF));
    for py in rect.rows[0]..=rect.rows[1] {
        let base = next;
        next = [base[0] + dy[0], base[1] + dy[1], base[2] + dy[2]];
        let mut cover = rect.lanes;
        if !FULL {
            let m = row_coverage(isa, rs, base);
            cover &= m;
            if cover == 0 {
                continue;
            }
        }
        let l: [A::F; 3] =
            std::array::from_fn(|k| isa.splat(base[k] as f32 * tri.inv_area) + dl[k]);
        let z = l[0] * tz[0] + l[1] * tz[1] + l[2] * tz[2];
        // Masked so the compiler sees every index inside the tile (no bounds checks).
        let y = (py - oy) as usize & (TILE as usize - 1);
        let col = (rect.bx - ox) as usize & (TILE as usize - LANES);
        let n = S::Varyings::COMPONENTS;
        // As in `plane_block`: a cut-out shader's varyings before the depth test, any other's
        // after it.
        let cut = if shader.cuts() {
            let mut c = [[0.0; LANES]; MAX_COMPONENTS];
            interpolate(isa, tri, &l, &mut c[..n]);
            cover = shader.keep(isa, Lanes::new(&c[..n]), &tri.face, cover);
            if cover == 0 {
                continue;
            }
            Some(c)
        } else {
            None
        };
        let pass = depth_row(isa, tile, state, y, col, z, cover);
        if pass == 0 {
            continue;
        }
        let comps = match cut {
            Some(c) => c,
            None => {
                let mut c = [[0.0; LANES]; MAX_COMPONENTS];
                interpolate(isa, tri, &l, &mut c[..n]);
                c
            }
        };
        emit::<S, A, DEFER>(
            isa,
            shader,
            tri,
            tile,
            state,
            scratch,
            [y, col],
            pass,
            &comps[..n],
        );
        kept += pass.count_ones() as u64;
    }
    kept
}

/// The lanes of a block row inside all three edges, exactly in i64, for a triangle with an
/// edge too steep for the i32 lanes (rare). Out of line and cold: inlined, its per-lane
/// products were hoisted into every triangle's setup (~60 instructions and as many stack
/// slots per triangle, on triangles that almost never take this path).
#[cold]
#[inline(never)]
fn wide_row_coverage(base: [i64; 3], steps: [i64; 3], bias: [i64; 3]) -> u8 {
    let mut m = 0u8;
    for lane in 0..LANES {
        let k = lane as i64;
        let e = (base[0] + steps[0] * k - bias[0])
            | (base[1] + steps[1] * k - bias[1])
            | (base[2] + steps[2] * k - bias[2]);
        m |= ((e >= 0) as u8) << lane;
    }
    m
}

/// The lanes of `cover` in the block row at tile row `y`, column `col` whose depth `z`
/// passes the depth test (`z < stored`, so NaN fails); writes their depth.
#[inline(always)]
fn depth_row<A: Isa>(
    isa: A,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
    y: usize,
    col: usize,
    z: A::F,
    cover: u8,
) -> u8 {
    let idx = y * TILE as usize + col;
    let depth: &mut [f32; LANES] = (&mut tile.depth[idx..idx + LANES]).try_into().unwrap();
    let stored = isa.load(*depth);
    let pass = if state.depth_test {
        cover & z.simd_lt(stored).to_bitmask()
    } else {
        cover
    };
    if pass != 0 && state.depth_write {
        *depth = isa.mask(pass).select(z, stored).to_array();
    }
    pass
}

/// The fragments `pass` of the block row at tile row `y`, column `col`, with their
/// perspective-correct varyings `comps` (component arrays): kept for [`resolve`]
/// (`DEFER`), or shaded by one [`Shader::fragments`] call and blended at once.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn emit<S: Shader, A: Isa, const DEFER: bool>(
    isa: A,
    shader: &S,
    tri: &Triangle<S::Varyings, S::Face>,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
    scratch: &mut TileScratch<S::Varyings, S::Face>,
    [y, col]: [usize; 2],
    pass: u8,
    comps: &[[f32; LANES]],
) {
    let idx = y * TILE as usize + col;
    if DEFER {
        for (dst, c) in scratch.varyings(idx).iter_mut().zip(comps) {
            isa.store_lanes(pass, isa.load(*c), dst);
        }
        if std::mem::size_of::<S::Face>() != 0 {
            let mut bits = pass;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                scratch.faces[idx + lane] = tri.face;
            }
        }
        scratch.pending[y] |= (pass as u64) << col;
    } else {
        tile.written[y] |= (pass as u64) << col;
        if S::DEFERRED {
            // Nearer than any fragment still waiting there (a `CHEAP` shader's).
            scratch.pending[y] &= !((pass as u64) << col);
        }
        let (vars, faces) = (Lanes::new(comps), &[tri.face; LANES]);
        let mut out = [[0.0; LANES]; 3];
        shader.fragments(isa, vars, faces, pass, &mut out);
        state.blend.apply(isa, &out, pass, tile.color_run(idx));
    }
}

/// Depth-tests and keeps (or, for an immediate shader, shades) the one fragment of a
/// one-sample triangle; returns 1 if it passed the depth test. Same effect as rasterizing
/// the triangle ([`Point::of`] computes the fragment as [`rasterize`] would).
#[inline(always)]
pub fn point<S: Shader, A: Isa>(
    isa: A,
    shader: &S,
    p: &Point<S::Varyings, S::Face>,
    tile: &mut TileTarget<'_>,
    state: &RasterState,
    scratch: &mut TileScratch<S::Varyings, S::Face>,
) -> u64 {
    let [x, y] = [
        p.xy[0] as usize - tile.origin[0] as usize,
        p.xy[1] as usize - tile.origin[1] as usize,
    ];
    let idx = y * TILE as usize + x;
    // The pixel's lane in its run of LANES, as the block rows see it.
    let (run, lane) = (idx & !(LANES - 1), idx % LANES);
    let n = S::Varyings::COMPONENTS;
    let one = |comps: &mut [[f32; LANES]; MAX_COMPONENTS]| {
        for (c, dst) in comps[..n].iter_mut().enumerate() {
            dst[lane] = p.var.component(c);
        }
    };
    if shader.cuts() {
        let mut comps = [[0.0; LANES]; MAX_COMPONENTS];
        one(&mut comps);
        if shader.keep(isa, Lanes::new(&comps[..n]), &p.face, 1 << lane) == 0 {
            return 0;
        }
    }
    // Passes only when z < stored (so NaN fails), as the block test does.
    let nearer = p.z < tile.depth[idx];
    if state.depth_test && !nearer {
        return 0;
    }
    if state.depth_write {
        tile.depth[idx] = p.z;
    }
    if state.defers::<S>() {
        scratch.prepare(&p.face);
        for (c, dst) in scratch.varyings(run).iter_mut().enumerate() {
            dst[lane] = p.var.component(c);
        }
        if std::mem::size_of::<S::Face>() != 0 {
            scratch.faces[idx] = p.face;
        }
        scratch.pending[y] |= 1 << x;
    } else {
        // Through `fragments` and the blend, as the block path shades and writes.
        let mut comps = [[0.0; LANES]; MAX_COMPONENTS];
        one(&mut comps);
        let (mask, mut out) = (1 << lane, [[0.0; LANES]; 3]);
        shader.fragments(
            isa,
            Lanes::new(&comps[..n]),
            &[p.face; LANES],
            mask,
            &mut out,
        );
        tile.written[y] |= 1 << x;
        state.blend.apply(isa, &out, mask, tile.color_run(run));
    }
    1
}

/// The perspective-correct varyings of one block row, component by component, from its
/// screen-space barycentric weights `l`.
#[inline(always)]
fn interpolate<A: Isa, V: Varyings, F>(
    isa: A,
    tri: &Triangle<V, F>,
    l: &[A::F; 3],
    out: &mut [[f32; LANES]],
) {
    // Interpolate attribute/w and 1/w linearly in screen space, then divide (Heckbert &
    // Moreton 1991): w_k = (l_k/w_k) / Σ_j (l_j/w_j).
    let q: [A::F; 3] = std::array::from_fn(|k| l[k] * isa.splat(tri.inv_w[k]));
    let s = isa.splat(1.0) / (q[0] + q[1] + q[2]);
    let w = q.map(|q| q * s);
    for (c, dst) in out.iter_mut().enumerate() {
        let v = [
            tri.var[0].component(c),
            tri.var[1].component(c),
            tri.var[2].component(c),
        ];
        let x = isa.splat(v[0]) * w[0] + isa.splat(v[1]) * w[1] + isa.splat(v[2]) * w[2];
        *dst = x.to_array();
    }
}

/// Shades every pixel of the tile that holds a fragment from [`rasterize`] and clears the
/// pending set; returns the number of pixels shaded.
#[inline(always)]
pub fn resolve<S: Shader, A: Isa>(
    isa: A,
    shader: &S,
    tile: &mut TileTarget<'_>,
    scratch: &mut TileScratch<S::Varyings, S::Face>,
) -> u64 {
    let mut shaded = 0;
    // Runs are shaded two at a time (`fragments_pair`); `waiting` holds the first of a pair.
    let mut waiting: Option<(usize, u8)> = None;
    let mut outs = [[[0.0; LANES]; 3]; 2];
    for y in 0..TILE as usize {
        let bits = std::mem::take(&mut scratch.pending[y]);
        if bits == 0 {
            continue;
        }
        tile.written[y] |= bits;
        shaded += bits.count_ones() as u64;
        for g in 0..(TILE as usize / LANES) {
            let mask = (bits >> (g * LANES)) as u8;
            if mask == 0 {
                continue;
            }
            let idx = y * TILE as usize + g * LANES;
            let Some((first, first_mask)) = waiting.take() else {
                waiting = Some((idx, mask));
                continue;
            };
            let [oa, ob] = &mut outs;
            let runs = [
                scratch.run(first, first_mask, oa),
                scratch.run(idx, mask, ob),
            ];
            shader.fragments_pair(isa, runs);
            for (i, m, out) in [(first, first_mask, &outs[0]), (idx, mask, &outs[1])] {
                Blend::Replace.apply(isa, out, m, tile.color_run(i));
            }
        }
    }
    if let Some((idx, mask)) = waiting {
        let r = scratch.run(idx, mask, &mut outs[0]);
        shader.fragments(isa, r.varyings, r.faces, r.mask, r.out);
        Blend::Replace.apply(isa, &outs[0], mask, tile.color_run(idx));
    }
    shaded
}
