//! The shading equation (Foley eq. 16.14, [`crate::illumination::shade`]) for [`LANES`]
//! fragments at once, for the cases that cover most scenes: Lambert, Phong or Blinn–Phong
//! materials (one- or two-sided) under directional and point lights. Every step is written
//! lane-parallel and branch-free so the compiler turns it into SIMD; the arithmetic is the
//! scalar path's, in the same order, so the two agree to rounding (tested below). Anything
//! else — Cook–Torrance, spot and area lights, unlit materials — has no plan and is shaded
//! lane by lane with the scalar function; so is any lane whose view vector is degenerate.

use std::f32::consts::PI;

use glam::Vec3;

use crate::brdf::{Material, Reflection};
use crate::check::unit_or_zero;
use crate::illumination::shade;
use crate::light::{Attenuation, Light, Lighting, MIN_DISTANCE};
use crate::pipeline::shader::{ColorLanes, LANES};
use crate::scene::{Camera, Projection};
use crate::simd::{self, Float, Isa, Mask};
use std::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The range of |eye − p|² (2⁻¹⁰⁰ ..= 2¹⁰⁰) in which one normalisation of the view vector is
/// what the scalar path returns (see the view vector in `ShadeKernel::run`).
const USUAL_DD: [f32; 2] = [f32::from_bits(0x0D80_0000), f32::from_bits(0x7180_0000)];

type L = [f32; LANES];

/// Specular lobe of the plan.
#[derive(Clone, Copy, Debug)]
enum Lobe {
    /// No specular term (Lambert, or ks = 0).
    None,
    /// `(R·V)^n` (eq. 16.14).
    Phong,
    /// `(N·H)^n`.
    Blinn,
}

/// The exponent `n`, applied by squaring when it is a small whole number (the usual case)
/// or by `powf` otherwise.
#[derive(Clone, Copy, Debug)]
enum Exponent {
    /// `n` and the base below which `x^n` < 1e-30 (taken as 0).
    Whole(u32, f32),
    Real(f32),
}

#[derive(Clone, Copy, Debug)]
enum BatchLight {
    /// Unit `L` and intensity.
    Directional { l: Vec3, intensity: Vec3 },
    /// Position, intensity, attenuation.
    Point {
        position: Vec3,
        intensity: Vec3,
        attenuation: Attenuation,
    },
}

/// A material × lighting × camera combination compiled for batch shading.
#[derive(Clone, Debug)]
pub struct BatchPlan {
    ambient: Vec3,
    kd: Vec3,
    ks: Vec3,
    lobe: Lobe,
    exponent: Exponent,
    /// Energy normalisation factor of the lobe (1 when off).
    norm: f32,
    two_sided: bool,
    lights: Vec<BatchLight>,
    /// `Some(v)`: orthographic camera, one view vector for every fragment.
    ortho_v: Option<Vec3>,
    eye: Vec3,
}

impl BatchPlan {
    /// The plan for this material, lighting and camera, or `None` when the combination is
    /// one the batch path does not cover.
    pub fn new(material: &Material, lighting: &Lighting, camera: &Camera) -> Option<Self> {
        let (lobe, e, normalized) = match material.model {
            Reflection::Lambert => (Lobe::None, 0.0, false),
            Reflection::Phong { n, normalized } => (Lobe::Phong, n, normalized),
            Reflection::BlinnPhong { n, normalized } => (Lobe::Blinn, n, normalized),
            Reflection::Unlit | Reflection::CookTorrance(_) | Reflection::MetallicRoughness(_) => {
                return None
            }
        };
        let lobe = if material.ks == Vec3::ZERO {
            Lobe::None
        } else {
            lobe
        };
        let norm = match (lobe, normalized) {
            (Lobe::Phong, true) => (e + 2.0) / (2.0 * PI),
            (Lobe::Blinn, true) => (e + 8.0) / (8.0 * PI),
            _ => 1.0,
        };
        let exponent = if e == e.round() && (0.0..=4096.0).contains(&e) {
            Exponent::Whole(e as u32, 1e-30f32.powf(1.0 / e.max(1.0)))
        } else {
            Exponent::Real(e.max(0.0))
        };
        let mut lights = Vec::with_capacity(lighting.lights.len());
        for light in &lighting.lights {
            match light {
                Light::Directional(d) => {
                    let l = unit_or_zero(-d.direction);
                    if l != Vec3::ZERO {
                        lights.push(BatchLight::Directional {
                            l,
                            intensity: d.intensity,
                        });
                    }
                }
                Light::Point(p) => lights.push(BatchLight::Point {
                    position: p.position,
                    intensity: p.intensity,
                    attenuation: p.attenuation,
                }),
                Light::Spot(_) | Light::Area(_) => return None,
            }
        }
        let ortho_v = match camera.projection {
            Projection::Orthographic { .. } => Some(unit_or_zero(camera.view_dir(Vec3::ZERO))),
            Projection::Perspective { .. } => None,
        };
        Some(BatchPlan {
            ambient: lighting.ambient * material.ka,
            kd: material.kd,
            ks: material.ks,
            lobe,
            exponent,
            norm,
            two_sided: material.two_sided,
            lights,
            ortho_v,
            eye: camera.eye,
        })
    }

    /// Shades lanes `mask` of positions `p` and normals `n` (component arrays, normals not
    /// necessarily unit) into `out`; equal to [`shade`] per lane up to rounding.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn shade(
        &self,
        material: &Material,
        lighting: &Lighting,
        camera: &Camera,
        p: [&L; 3],
        n: [&L; 3],
        mask: u8,
        out: &mut ColorLanes,
    ) {
        let run = BatchRun { p, n, mask, out };
        simd::dispatch(self.kernel(material, lighting, camera, [run]))
    }

    /// [`BatchPlan::shade`] for two runs of [`LANES`] fragments at once, each with its own
    /// inputs, mask and output. Same results as two calls; faster, because the two runs'
    /// instructions are interleaved, so one run's long dependency chains (square roots,
    /// divisions, the power's squarings) overlap the other's work.
    #[inline(always)]
    pub fn shade_pair(
        &self,
        material: &Material,
        lighting: &Lighting,
        camera: &Camera,
        runs: [BatchRun<'_>; 2],
    ) {
        simd::dispatch(self.kernel(material, lighting, camera, runs))
    }

    /// [`BatchPlan::shade`] for `G` runs with the vectors of `isa`, for code already
    /// running inside [`simd::dispatch`] (the tile raster): no second dispatch.
    #[inline(always)]
    pub fn shade_runs<A: Isa, const G: usize>(
        &self,
        isa: A,
        material: &Material,
        lighting: &Lighting,
        camera: &Camera,
        runs: [BatchRun<'_>; G],
    ) {
        simd::Kernel::run(self.kernel(material, lighting, camera, runs), isa)
    }

    #[inline(always)]
    fn kernel<'a, const G: usize>(
        &'a self,
        material: &'a Material,
        lighting: &'a Lighting,
        camera: &'a Camera,
        groups: [BatchRun<'a>; G],
    ) -> ShadeKernel<'a, G> {
        ShadeKernel {
            plan: self,
            material,
            lighting,
            camera,
            groups,
        }
    }
}

/// One run of [`LANES`] fragments for [`BatchPlan::shade_pair`]: positions and normals
/// (component arrays), the lanes to shade, where their colours go.
pub struct BatchRun<'a> {
    /// Positions, component by component.
    pub p: [&'a L; 3],
    /// Normals (not necessarily unit), component by component.
    pub n: [&'a L; 3],
    /// Lanes to shade.
    pub mask: u8,
    /// Colours of the shaded lanes.
    pub out: &'a mut ColorLanes,
}

impl<'a> BatchRun<'a> {
    /// The run of positions `p` and normals `n` (component arrays).
    #[inline(always)]
    pub fn new(p: &'a [L; 3], n: &'a [L; 3], mask: u8, out: &'a mut ColorLanes) -> Self {
        BatchRun {
            p: [&p[0], &p[1], &p[2]],
            n: [&n[0], &n[1], &n[2]],
            mask,
            out,
        }
    }
}

/// `G` vectors side by side, one per run: each operation applies to all of them, so the
/// compiler emits the runs' independent instructions next to each other.
#[derive(Clone, Copy)]
struct V<T, const G: usize>([T; G]);

/// `[f(a[0], 0), f(a[1], 1), …]`. Not `array::map` or `from_fn`: those are not always inlined,
/// and an operation left outside the instruction set's clone cannot inline its intrinsics.
#[inline(always)]
fn each<T: Copy, U: Copy, const G: usize>(a: [T; G], f: impl Fn(T, usize) -> U) -> [U; G] {
    let mut r = [f(a[0], 0); G];
    for g in 1..G {
        r[g] = f(a[g], g);
    }
    r
}

macro_rules! v_op {
    ($tr:ident, $f:ident, $bound:ident) => {
        impl<T: $bound<Output = T> + Copy, const G: usize> $tr for V<T, G> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                V(each(self.0, |x, g| x.$f(o.0[g])))
            }
        }
    };
}
v_op!(Add, add, Add);
v_op!(Sub, sub, Sub);
v_op!(Mul, mul, Mul);
v_op!(Div, div, Div);
v_op!(BitAnd, bitand, BitAnd);
v_op!(BitOr, bitor, BitOr);

impl<T: Neg<Output = T> + Copy, const G: usize> Neg for V<T, G> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V(each(self.0, |x, _| -x))
    }
}
impl<T: Not<Output = T> + Copy, const G: usize> Not for V<T, G> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        V(each(self.0, |x, _| !x))
    }
}
impl<T: Add<Output = T> + Copy, const G: usize> AddAssign for V<T, G> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

/// The lane-wise operations of [`Float`], run by run.
impl<F: Float, const G: usize> V<F, G> {
    #[inline(always)]
    fn map2<T: Copy>(self, o: Self, f: impl Fn(F, F) -> T) -> V<T, G> {
        V(each(self.0, |x, g| f(x, o.0[g])))
    }
    #[inline(always)]
    fn simd_lt(self, o: Self) -> V<F::M, G> {
        self.map2(o, F::simd_lt)
    }
    #[inline(always)]
    fn simd_le(self, o: Self) -> V<F::M, G> {
        self.map2(o, F::simd_le)
    }
    #[inline(always)]
    fn simd_gt(self, o: Self) -> V<F::M, G> {
        self.map2(o, F::simd_gt)
    }
    #[inline(always)]
    fn simd_ge(self, o: Self) -> V<F::M, G> {
        self.map2(o, F::simd_ge)
    }
    #[inline(always)]
    fn is_finite(self) -> V<F::M, G> {
        V(each(self.0, |x, _| x.is_finite()))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        V(each(self.0, |x, _| x.sqrt()))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.map2(o, F::min)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.map2(o, F::max)
    }
    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        V(each(self.0, |x, g| x.clamp(lo.0[g], hi.0[g])))
    }
}

/// [`Mask`] run by run.
impl<M: Mask, const G: usize> V<M, G>
where
    M::F: Copy,
{
    #[inline(always)]
    fn select(self, t: V<M::F, G>, f: V<M::F, G>) -> V<M::F, G> {
        V(each(self.0, |m, g| m.select(t.0[g], f.0[g])))
    }
    #[inline(always)]
    fn to_bitmask(self) -> [u8; G] {
        each(self.0, |m, _| m.to_bitmask())
    }
}

/// `a·b` lane by lane, summed in glam's order.
#[inline(always)]
fn dot<F: Copy + Add<Output = F> + Mul<Output = F>>(a: [F; 3], b: [F; 3]) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// [`Attenuation::factor`], lane by lane.
#[inline(always)]
fn attenuation_factor<A: Isa, const G: usize>(isa: A, a: Attenuation, d: V<A::F, G>) -> V<A::F, G> {
    let splat = |x: f32| V([isa.splat(x); G]);
    let (zero, one) = (splat(0.0), splat(1.0));
    match a {
        Attenuation::None => one,
        Attenuation::Polynomial { c1, c2, c3 } => {
            let denom = splat(c1) + splat(c2) * d + splat(c3) * d * d;
            let near = denom.simd_ge(zero).select(one, zero);
            denom.simd_gt(one).select(one / denom, near)
        }
        Attenuation::InverseSquare => {
            let d = d.max(splat(MIN_DISTANCE));
            one / (d * d)
        }
        Attenuation::Windowed { range } => {
            let d = d.max(splat(MIN_DISTANCE));
            let r = d / splat(range);
            let w = one - (r * r) * (r * r);
            let w = zero.simd_gt(w).select(zero, w);
            let w = w.simd_gt(one).select(one, w);
            w * w / (d * d)
        }
    }
}

/// `L` (three component vectors), the attenuation `f` and the light's intensity.
type Incidence<A, const G: usize> = ([V<<A as Isa>::F, G>; 3], V<<A as Isa>::F, G>, Vec3);

/// `L`, the attenuation `f` and the intensity of `light` at the lanes' points `p`
/// (`light::toward` for a point light: L = (P_light − p)/d, none when d is 0 or not finite).
#[inline(always)]
fn incidence<A: Isa, const G: usize>(
    isa: A,
    light: &BatchLight,
    p: &[V<A::F, G>; 3],
) -> Incidence<A, G> {
    let splat = |x: f32| V([isa.splat(x); G]);
    let (zero, one) = (splat(0.0), splat(1.0));
    match *light {
        BatchLight::Directional { l, intensity } => {
            ([splat(l.x), splat(l.y), splat(l.z)], one, intensity)
        }
        BatchLight::Point {
            position,
            intensity,
            attenuation,
        } => {
            let to = [
                splat(position.x) - p[0],
                splat(position.y) - p[1],
                splat(position.z) - p[2],
            ];
            let d = dot(to, to).sqrt();
            let l = each(to, |c, _| c / d);
            let ok = d.simd_gt(zero)
                & d.is_finite()
                & l[0].is_finite()
                & l[1].is_finite()
                & l[2].is_finite();
            let f = ok.select(attenuation_factor(isa, attenuation, d), zero);
            (each(l, |c, _| ok.select(c, zero)), f, intensity)
        }
    }
}

/// The specular lobe's power `x^n` of the clamped cosine `spec` (`pow_clamped`: 0^n = 0 for
/// n > 0 without a power, x^n otherwise), before the normalisation factor.
#[inline(always)]
fn lobe_power<A: Isa, const G: usize>(isa: A, exponent: Exponent, spec: V<A::F, G>) -> V<A::F, G> {
    let splat = |x: f32| V([isa.splat(x); G]);
    let (zero, one) = (splat(0.0), splat(1.0));
    let x = spec.clamp(zero, one);
    match exponent {
        Exponent::Whole(e, tiny) => {
            // Exponentiation by squaring, bit by bit of e, all lanes together.
            // Bases with x^e < 1e-30 are set to 0 first, which keeps every
            // intermediate power at or above 1e-30: a subnormal product would cost
            // a microcode assist (~100 cycles) per operation on x86, and most
            // fragments lie far down the lobe. One test up front instead of one
            // per squaring keeps the dependency chain short. The error is below
            // 1e-30, far below what 8 bits (or the tests) can see.
            let x = x.simd_lt(splat(tiny)).select(zero, x);
            let (mut y, mut b, mut k) = (one, x, e);
            while k > 0 {
                if k & 1 == 1 {
                    y = y * b;
                }
                k >>= 1;
                if k > 0 {
                    b = b * b;
                }
            }
            if e > 0 {
                x.simd_le(zero).select(zero, y)
            } else {
                y
            }
        }
        Exponent::Real(e) => V(each(x.0, |x, _| {
            let mut a = x.to_array();
            for s in a.iter_mut() {
                let y = if *s <= 0.0 && e > 0.0 { 0.0 } else { s.powf(e) };
                *s = if y.is_finite() { y } else { 0.0 };
            }
            isa.load(a)
        })),
    }
}

/// [`BatchPlan::shade`]'s arguments for `G` runs, for [`simd::dispatch`].
struct ShadeKernel<'a, const G: usize> {
    plan: &'a BatchPlan,
    material: &'a Material,
    lighting: &'a Lighting,
    camera: &'a Camera,
    groups: [BatchRun<'a>; G],
}

impl<const G: usize> simd::Kernel for ShadeKernel<'_, G> {
    type Output = ();

    /// [`BatchPlan::shade`] with the vectors of `isa`, the `G` runs side by side.
    #[inline(always)]
    fn run<A: Isa>(self, isa: A) {
        let ShadeKernel {
            plan,
            material,
            lighting,
            camera,
            groups,
        } = self;
        let splat = |x: f32| V([isa.splat(x); G]);
        let zero = splat(0.0);
        let one = splat(1.0);
        let p: [V<A::F, G>; 3] = each([0, 1, 2], |c, _| {
            V(each(groups.each_ref(), |r, _| isa.load(*r.p[c])))
        });
        let n: [V<A::F, G>; 3] = each([0, 1, 2], |c, _| {
            V(each(groups.each_ref(), |r, _| isa.load(*r.n[c])))
        });
        // N normalised as glam's `try_normalize` does; invalid lanes get the ambient term only.
        let rcp = one / dot(n, n).sqrt();
        let n_ok = rcp.is_finite() & rcp.simd_gt(zero);
        let r = n_ok.select(rcp, zero);
        let nn = each(n, |c, _| c * r);
        // V toward the eye, normalised as `Camera::view_dir` + `unit_or_zero` do; a lane whose
        // |eye − p|² is outside `USUAL_DD` (where those could take a rare branch) goes to the
        // scalar path.
        let has_spec = !matches!(plan.lobe, Lobe::None);
        let (v, odd) = match plan.ortho_v {
            // Lambert never reads V.
            _ if !has_spec => ([zero; 3], [0; G]),
            Some(ov) => (
                [splat(ov.x), splat(ov.y), splat(ov.z)],
                [if ov == Vec3::ZERO { 0xFF } else { 0 }; G],
            ),
            None => {
                let d = [
                    splat(plan.eye.x) - p[0],
                    splat(plan.eye.y) - p[1],
                    splat(plan.eye.z) - p[2],
                ];
                // With 2⁻¹⁰⁰ ≤ |d|² ≤ 2¹⁰⁰ (false for NaN) the reciprocal is finite and
                // positive, and one normalisation leaves |v|² within 12 half-ulps (7e-7) of 1
                // (|d|² 3, √ 1 + 1.5, 1/x 1, each product 1, |v|² doubles that, the check's
                // own dot 3), below `unit_or_zero`'s 1e-6: the scalar path would keep v, so
                // |v|² need not be computed. Otherwise, the scalar path.
                let dd = dot(d, d);
                let usual = dd.simd_ge(splat(USUAL_DD[0])) & dd.simd_le(splat(USUAL_DD[1]));
                let rcp = one / dd.sqrt();
                let v = each(d, |c, _| c * rcp);
                (v, (!usual).to_bitmask())
            }
        };
        // Σ starts from the ambient term Ia·ka, as in the scalar path.
        let mut acc = [
            splat(plan.ambient.x),
            splat(plan.ambient.y),
            splat(plan.ambient.z),
        ];
        let phong = matches!(plan.lobe, Lobe::Phong);
        for light in &plan.lights {
            let (l, f, intensity) = incidence(isa, light, &p);
            let cos0 = dot(nn, l);
            // Two-sided: abs(N·L), with N flipped for the lobe too.
            // All-zero bits: the "no lane" mask.
            let flip = if plan.two_sided {
                cos0.simd_lt(zero)
            } else {
                V([isa.mask(0); G])
            };
            let cos = flip.select(-cos0, cos0);
            let lit = cos.simd_gt(zero); // false for NaN too
            let nx = each(nn, |c, _| flip.select(-c, c));
            let mut spec = if !has_spec {
                zero
            } else if phong {
                // R = 2(N·L)N − L (eq. 16.12), then R·V.
                let k = splat(2.0) * cos;
                let r = [k * nx[0] - l[0], k * nx[1] - l[1], k * nx[2] - l[2]];
                dot(r, v)
            } else {
                // H = (L + V)/|L + V|, then N·H.
                let h = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
                let rcp = one / dot(h, h).sqrt();
                let ok = rcp.is_finite() & rcp.simd_gt(zero);
                ok.select(dot(nx, each(h, |c, _| c * rcp)), zero)
            };
            let diffuse = cos.min(one);
            if has_spec {
                spec = lobe_power(isa, plan.exponent, spec) * splat(plan.norm);
            }
            for c in 0..3 {
                // Ip·f_att·(kd·(N·L) + ks·lobe), eq. 16.14.
                let t = (splat(intensity[c]) * f)
                    * (splat(plan.kd[c]) * diffuse + splat(plan.ks[c]) * spec);
                acc[c] += lit.select(t, zero);
            }
        }
        // A lane whose normal is unusable gets the ambient term; then `sanitize`, all lanes
        // at once: NaN → 0, else clamped to [0, f32::MAX] (x86 min/max order gives exactly
        // `f32::clamp` for non-NaN lanes, signed zeros included).
        let ambient = [plan.ambient.x, plan.ambient.y, plan.ambient.z];
        let top = splat(f32::MAX);
        for (g, run) in groups.into_iter().enumerate() {
            let write = run.mask & !odd[g];
            for (k, o) in run.out.iter_mut().enumerate() {
                let c = n_ok.0[g].select(acc[k].0[g], isa.splat(ambient[k]));
                let c = c.simd_le(c).select(c.clamp(zero.0[g], top.0[g]), zero.0[g]);
                isa.store_lanes(write, c, o);
            }
            let mut rest = run.mask & odd[g];
            while rest != 0 {
                let i = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let lane = |v: &[V<A::F, G>; 3]| v.map(|c| c.0[g].to_array()[i]);
                let pi = Vec3::from_array(lane(&p));
                let ni = Vec3::from_array(lane(&n));
                let c = shade(material, lighting, pi, ni, camera.view_dir(pi));
                [run.out[0][i], run.out[1][i], run.out[2][i]] = c.to_array();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::Material;
    use crate::light::{DirectionalLight, PointLight};

    /// A small deterministic generator (xorshift), so the test needs no extra crate.
    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn v(&mut self, s: f32) -> Vec3 {
            Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * s
        }
    }

    /// The view vector's shortcut: wherever 2⁻¹⁰⁰ ≤ |d|² ≤ 2¹⁰⁰, one normalisation is what
    /// the scalar path (`normalize_or_zero`, then `unit_or_zero`) returns, so the batch
    /// path may skip the |v|² check there. Random directions (and ones with a component far
    /// below the others) at every scale from 2⁻⁵⁰ to 2⁵⁰.
    #[test]
    fn one_normalisation_is_unit_in_the_usual_range() {
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        let [lo, hi] = USUAL_DD;
        assert_eq!([lo, hi], [2f32.powi(-100), 2f32.powi(100)]);
        let mut checked = 0;
        for e in -50..=50 {
            for k in 0..2000 {
                let mut d = rng.v(2f32.powi(e));
                if k % 4 == 0 {
                    d.x *= 1e-20;
                }
                let dd = d.dot(d);
                if !(lo..=hi).contains(&dd) {
                    continue;
                }
                let v = d * (1.0 / dd.sqrt());
                let n = d.normalize_or_zero();
                assert_eq!(n, v, "{d:?}");
                assert_eq!(crate::check::unit_or_zero(n), n, "{d:?}");
                checked += 1;
            }
        }
        assert!(checked > 190_000, "{checked}");
    }

    /// The batch path equals the scalar `shade` at every lane, for every model it covers,
    /// one- and two-sided, directional and point lights with each attenuation, both
    /// projections, whole and fractional exponents, and degenerate normals.
    #[test]
    fn batch_matches_scalar_shade() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let models = [
            Reflection::Lambert,
            Reflection::Phong {
                n: 32.0,
                normalized: false,
            },
            Reflection::Phong {
                n: 7.5,
                normalized: true,
            },
            Reflection::Phong {
                n: 0.0,
                normalized: false,
            },
            Reflection::BlinnPhong {
                n: 64.0,
                normalized: false,
            },
            Reflection::BlinnPhong {
                n: 3.3,
                normalized: true,
            },
        ];
        let attenuations = [
            Attenuation::None,
            Attenuation::InverseSquare,
            Attenuation::Polynomial {
                c1: 1.0,
                c2: 0.1,
                c3: 0.02,
            },
            Attenuation::Windowed { range: 3.0 },
        ];
        let mut checked = 0;
        for (mi, model) in models.iter().enumerate() {
            for two_sided in [false, true] {
                for (ai, att) in attenuations.iter().enumerate() {
                    for ortho in [false, true] {
                        let material = Material {
                            ka: Vec3::new(0.1, 0.2, 0.3),
                            kd: Vec3::new(0.7, 0.5, 0.2),
                            ks: Vec3::new(0.5, 0.4, 0.6),
                            model: *model,
                            two_sided,
                        };
                        let lighting = Lighting {
                            ambient: Vec3::new(1.0, 0.9, 0.8),
                            lights: vec![
                                Light::Directional(DirectionalLight {
                                    direction: Vec3::new(1.0, -1.0, -1.0),
                                    intensity: Vec3::new(1.0, 0.8, 0.6),
                                }),
                                Light::Point(PointLight {
                                    position: Vec3::new(2.0, 3.0, 4.0),
                                    intensity: Vec3::new(3.0, 2.0, 1.0),
                                    attenuation: *att,
                                }),
                            ],
                        };
                        let mut camera = Camera::perspective(
                            Vec3::new(0.5, 1.0, 6.0),
                            Vec3::ZERO,
                            45.0,
                            0.1,
                            100.0,
                        );
                        if ortho {
                            camera.projection = Projection::Orthographic {
                                left: -2.0,
                                right: 2.0,
                                bottom: -2.0,
                                top: 2.0,
                                near: 0.1,
                                far: 100.0,
                            };
                        }
                        let plan = BatchPlan::new(&material, &lighting, &camera).unwrap();
                        for round in 0..64 {
                            let p: [Vec3; LANES] = std::array::from_fn(|_| rng.v(4.0));
                            let mut n: [Vec3; LANES] = std::array::from_fn(|_| rng.v(2.0));
                            if round % 8 == (mi + ai) % 8 {
                                n[3] = Vec3::ZERO; // ambient only
                                n[5] = Vec3::splat(f32::NAN);
                            }
                            let pc: [L; 3] =
                                std::array::from_fn(|c| std::array::from_fn(|i| p[i][c]));
                            let nc: [L; 3] =
                                std::array::from_fn(|c| std::array::from_fn(|i| n[i][c]));
                            let mut soa = [[-1.0; LANES]; 3];
                            plan.shade(
                                &material,
                                &lighting,
                                &camera,
                                [&pc[0], &pc[1], &pc[2]],
                                [&nc[0], &nc[1], &nc[2]],
                                0b1011_1111,
                                &mut soa,
                            );
                            // Two runs at once = the two runs alone, bit for bit: this
                            // run, and its lanes reversed under another mask.
                            let rev = |a: &L| std::array::from_fn(|i| a[LANES - 1 - i]);
                            let (pr, nr): ([L; 3], [L; 3]) =
                                (pc.map(|c| rev(&c)), nc.map(|c| rev(&c)));
                            let mut alone = [[-2.0; LANES]; 3];
                            plan.shade(
                                &material,
                                &lighting,
                                &camera,
                                [&pr[0], &pr[1], &pr[2]],
                                [&nr[0], &nr[1], &nr[2]],
                                0b0101_1010,
                                &mut alone,
                            );
                            let mut pair = [[[-1.0; LANES]; 3], [[-2.0; LANES]; 3]];
                            let [pa, pb] = &mut pair;
                            plan.shade_pair(
                                &material,
                                &lighting,
                                &camera,
                                [
                                    BatchRun::new(&pc, &nc, 0b1011_1111, pa),
                                    BatchRun::new(&pr, &nr, 0b0101_1010, pb),
                                ],
                            );
                            let bits = |c: &ColorLanes| c.map(|l| l.map(f32::to_bits));
                            assert_eq!(bits(&pair[0]), bits(&soa), "pair, first run");
                            assert_eq!(bits(&pair[1]), bits(&alone), "pair, second run");
                            let out: [Vec3; LANES] =
                                std::array::from_fn(|i| Vec3::new(soa[0][i], soa[1][i], soa[2][i]));
                            for i in 0..LANES {
                                if i == 6 {
                                    assert_eq!(out[i], Vec3::splat(-1.0), "masked lane written");
                                    continue;
                                }
                                let want =
                                    shade(&material, &lighting, p[i], n[i], camera.view_dir(p[i]));
                                let err = (out[i] - want).abs().max_element();
                                assert!(
                                    err <= 2e-6 * want.max_element().max(1.0),
                                    "{model:?} two_sided={two_sided} {att:?} ortho={ortho}: \
                                     lane {i} batch {:?} scalar {want:?}",
                                    out[i]
                                );
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 6 * 2 * 4 * 2 * 64 * 7);
    }

    #[test]
    fn unsupported_models_and_lights_have_no_plan() {
        let camera = Camera::perspective(Vec3::Z * 5.0, Vec3::ZERO, 45.0, 0.1, 100.0);
        let mut material = Material::default();
        let lighting = Lighting::default();
        material.model = Reflection::Unlit;
        assert!(BatchPlan::new(&material, &lighting, &camera).is_none());
    }
}
