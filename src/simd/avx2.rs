//! [`Avx2`]: 256-bit vectors through `std::arch` intrinsics, for CPUs that have AVX2.
//!
//! Soundness. The intrinsics below are `#[target_feature(enable = "avx"/"avx2")]` functions:
//! calling one is sound exactly when the CPU supports AVX2 (which implies AVX). Every such call
//! is made from a method of [`Avx2`] or of a vector type of this module, and neither can exist
//! without an `Avx2` value: the token's field is private, and the only places that make one are
//! [`run`] and [`run_512`], after [`detected`] returned true (which [`detected_512`] implies);
//! vectors are made only by the token's methods or from other vectors. So no intrinsic runs on
//! a CPU without AVX2. The `unsafe` blocks (through [`avx!`]) rest on that argument and nothing
//! else; the others, in [`prefetch`], [`has_prefetchw`], [`prefetchw`], [`stream`] and
//! [`store_fence`], need no AVX2 token (SSE, CPUID; `prefetchw` rests on its own token,
//! [`super::WriteAhead`]). The
//! AVX-512 clone ([`run_512`]) adds no intrinsic: it only lets the compiler use AVX-512VL
//! encodings for the same operations, and it is entered only after [`detected_512`].
//!
//! Each operation mirrors `wide`'s SSE2 implementation instruction for instruction in IEEE
//! terms (same comparison predicates, the same NaN handling for min/max/clamp, sign-bit xor
//! for negation), so [`super::Base`] and `Avx2` give identical bits.
#![allow(unsafe_code)]

use std::arch::x86_64::*;
use std::ops::{Add, AddAssign, BitAnd, BitAndAssign, BitOr, Div, Mul, MulAssign, Neg, Not, Sub};

use super::{Float, Int, Isa, Kernel, Mask};

/// An intrinsic call; sound by the module's argument (an [`Avx2`] token exists).
macro_rules! avx {
    ($e:expr) => {
        // SAFETY: see the module documentation — this code is reachable only through an
        // `Avx2` token, which exists only after AVX2 was detected.
        unsafe { $e }
    };
}

/// Proof that the CPU supports AVX2.
#[derive(Clone, Copy, Debug)]
pub struct Avx2 {
    _detected: (),
}

/// Runs `k` with [`Avx2`] inside a function compiled for AVX2 when the CPU has it, else
/// with [`super::Base`].
#[inline(always)]
pub fn run<K: Kernel>(k: K) -> K::Output {
    if detected() {
        // SAFETY: `clone` requires the features `detected` just found.
        unsafe { clone(k) }
    } else {
        super::base(k)
    }
}

/// Whether the CPU has AVX2 and the bit-manipulation instructions that come with it on every
/// AVX2 CPU (POPCNT, BMI1/2, LZCNT: the raster counts and scans lane masks).
#[inline]
pub fn detected() -> bool {
    std::is_x86_feature_detected!("avx2")
        && std::is_x86_feature_detected!("popcnt")
        && std::is_x86_feature_detected!("bmi1")
        && std::is_x86_feature_detected!("bmi2")
        && std::is_x86_feature_detected!("lzcnt")
}

/// `k` compiled with AVX2 (and [`detected`]'s other features) enabled, so its inlined body
/// uses 256-bit instructions. No FMA: Rust never fuses a multiply and an add on its own, and
/// the same bits as the baseline are the point.
#[target_feature(enable = "avx2,popcnt,bmi1,bmi2,lzcnt")]
#[inline]
unsafe fn clone<K: Kernel>(k: K) -> K::Output {
    k.run(Avx2 { _detected: () })
}

/// Whether the CPU has, besides [`detected`]'s features, AVX-512 F, VL, BW and DQ.
#[inline]
pub fn detected_512() -> bool {
    detected()
        && std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512vl")
        && std::is_x86_feature_detected!("avx512bw")
        && std::is_x86_feature_detected!("avx512dq")
}

/// [`run`] with the clone compiled for AVX-512 as well when the CPU has it ([`detected_512`]),
/// else [`run`] (which falls back to the baseline without AVX2).
#[inline(always)]
pub fn run_512<K: Kernel>(k: K) -> K::Output {
    if detected_512() {
        // SAFETY: `clone_512` requires the features `detected_512` just found.
        unsafe { clone_512(k) }
    } else {
        run(k)
    }
}

/// [`clone`] with AVX-512VL (and F, BW, DQ) enabled as well: the same eight-lane operations,
/// which the compiler may now encode with 32 vector registers and mask registers. Still no
/// FMA, so the bits stay the baseline's.
#[target_feature(enable = "avx2,popcnt,bmi1,bmi2,lzcnt,avx512f,avx512vl,avx512bw,avx512dq")]
#[inline]
unsafe fn clone_512<K: Kernel>(k: K) -> K::Output {
    k.run(Avx2 { _detected: () })
}

/// `v`, through an empty `asm!` that LLVM must assume changes it: no instruction, but no
/// optimisation may rely on what `v` was computed from.
///
/// # Safety
/// The CPU must support AVX (the module's argument).
#[target_feature(enable = "avx")]
#[inline]
unsafe fn opaque(mut v: __m256) -> __m256 {
    // SAFETY: the template is empty: no instruction runs, no memory or flag is touched.
    unsafe {
        std::arch::asm!("/* {0} */", inout(ymm_reg) v, options(pure, nomem, nostack, preserves_flags));
    }
    v
}

/// [`super::prefetch`]: one prefetch every 64 bytes of `*r`; `prefetchnta` when `once`,
/// else `prefetcht0`.
#[inline(always)]
pub(super) fn prefetch<T>(r: &T, once: bool) {
    let p = (r as *const T).cast::<i8>();
    for offset in (0..std::mem::size_of::<T>()).step_by(64) {
        let line = p.wrapping_add(offset);
        // SAFETY: both prefetches are SSE, which every x86-64 CPU has (not the AVX2 argument
        // of the module); they never fault and change no memory, and the address stays
        // inside `*r` anyway.
        unsafe {
            if once {
                _mm_prefetch::<_MM_HINT_NTA>(line)
            } else {
                _mm_prefetch::<_MM_HINT_T0>(line)
            }
        };
    }
}

/// Whether the CPU reports `prefetchw` (PRFCHW: CPUID 8000_0001h ECX bit 8, set by Intel
/// CPUs since Broadwell and by AMD's; a CPU that has the instruction without the bit is only
/// not hinted).
pub(super) fn has_prefetchw() -> bool {
    // SAFETY: CPUID exists on every x86-64 CPU, and leaf 8000_0001h on all of them (the
    // extended leaves are how long mode itself is detected); it changes no memory.
    #[allow(unused_unsafe)]
    let ecx = unsafe { __cpuid(0x8000_0001) }.ecx;
    ecx & (1 << 8) != 0
}

/// [`super::WriteAhead::hint`]: `prefetchw` of every 64 bytes of the `T` at `p`.
#[inline(always)]
pub(super) fn prefetchw<T>(_: super::WriteAhead, p: *const T) {
    let p = p.cast::<u8>();
    for offset in (0..std::mem::size_of::<T>()).step_by(64) {
        // SAFETY: a `WriteAhead` exists only after `has_prefetchw` found the instruction
        // (`WriteAhead::detect`), so it does not trap; a prefetch changes no memory and
        // never faults, whatever the address (hence `wrapping_add`, no dereference).
        unsafe {
            std::arch::asm!(
                "prefetchw byte ptr [{p}]",
                p = in(reg) p.wrapping_add(offset),
                options(nostack, preserves_flags, readonly),
            );
        }
    }
}

/// [`super::Streamer::copy`]: `dst` ← `src` with non-temporal stores (`movntps`, SSE), four
/// lanes at a time; a plain copy when `dst` is not 16-byte aligned or its length not a
/// multiple of four. The stores are weakly ordered: [`store_fence`] must follow before
/// anything else may see `dst` (the [`super::Streamer`] guarantees it).
#[inline(always)]
pub(super) fn stream(src: &[f32], dst: &mut [f32]) {
    assert_eq!(src.len(), dst.len(), "stream: lengths differ");
    if !(dst.as_ptr() as usize).is_multiple_of(16) || !dst.len().is_multiple_of(4) {
        dst.copy_from_slice(src);
        return;
    }
    for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
        // SAFETY: SSE, which every x86-64 CPU has (not the AVX2 argument). `d` is four
        // `f32`s of `dst` (16 bytes, writable, exclusively borrowed) starting at a multiple of
        // 16 bytes from `dst`'s 16-byte aligned start, as `movntps` requires; `s` is four
        // readable `f32`s (unaligned load).
        unsafe { _mm_stream_ps(d.as_mut_ptr(), _mm_loadu_ps(s.as_ptr())) };
    }
}

/// `sfence`: orders the non-temporal stores before it with every later store, so that a
/// thread that synchronises with a later one (rayon's job completion) sees them.
#[inline(always)]
pub(super) fn store_fence() {
    // SAFETY: SSE, which every x86-64 CPU has; it changes no memory.
    unsafe { _mm_sfence() };
}

/// Eight `f32` lanes of [`Avx2`].
#[derive(Clone, Copy, Debug)]
pub struct F(__m256);
/// Eight `i32` lanes of [`Avx2`].
#[derive(Clone, Copy, Debug)]
pub struct I(__m256i);
/// Eight lane conditions of [`Avx2`].
#[derive(Clone, Copy, Debug)]
pub struct M(__m256);

impl Isa for Avx2 {
    type F = F;
    type I = I;
    type M = M;
    #[inline(always)]
    fn splat(self, x: f32) -> F {
        F(avx!(_mm256_set1_ps(x)))
    }
    #[inline(always)]
    fn load(self, a: [f32; 8]) -> F {
        F(bytemuck::cast(a))
    }
    #[inline(always)]
    fn splat_i(self, x: i32) -> I {
        I(avx!(_mm256_set1_epi32(x)))
    }
    #[inline(always)]
    fn load_i(self, a: [i32; 8]) -> I {
        I(bytemuck::cast(a))
    }
    #[inline(always)]
    fn mask(self, bits: u8) -> M {
        let bit = self.load_i([1, 2, 4, 8, 16, 32, 64, 128]);
        (self.splat_i(bits as i32) & bit).simd_eq(bit)
    }
    /// LLVM turns `store(blend(m, new, load p), p)` into `vmaskmovps`, which AMD's Zen cores
    /// run many times slower than a blend and a store (on a Zen 3 the masked stores took about
    /// a quarter of the 32×64 sphere's per-vertex raster). [`Isa::store_lanes`] passes the
    /// loaded value through this empty `asm!`, so LLVM no longer knows the blend keeps what
    /// `p` held, and the store stays a plain store of the blend.
    #[inline(always)]
    fn opaque(self, v: F) -> F {
        F(avx!(opaque(v.0)))
    }
}

macro_rules! binop {
    ($t:ident, $tr:ident, $f:ident, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                $t(avx!($intr(self.0, o.0)))
            }
        }
    };
}
binop!(F, Add, add, _mm256_add_ps);
binop!(F, Sub, sub, _mm256_sub_ps);
binop!(F, Mul, mul, _mm256_mul_ps);
binop!(F, Div, div, _mm256_div_ps);
binop!(I, Add, add, _mm256_add_epi32);
binop!(I, Mul, mul, _mm256_mullo_epi32);
binop!(I, BitAnd, bitand, _mm256_and_si256);
binop!(M, BitAnd, bitand, _mm256_and_ps);
binop!(M, BitOr, bitor, _mm256_or_ps);

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        F(avx!(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0))))
    }
}
impl AddAssign for F {
    #[inline(always)]
    fn add_assign(&mut self, o: F) {
        *self = *self + o;
    }
}
impl MulAssign for F {
    #[inline(always)]
    fn mul_assign(&mut self, o: F) {
        *self = *self * o;
    }
}
impl Not for M {
    type Output = M;
    #[inline(always)]
    fn not(self) -> M {
        M(avx!(_mm256_xor_ps(
            self.0,
            _mm256_castsi256_ps(_mm256_set1_epi32(-1))
        )))
    }
}
impl BitAndAssign for M {
    #[inline(always)]
    fn bitand_assign(&mut self, o: M) {
        *self = *self & o;
    }
}

impl F {
    /// Lanes that are NaN.
    #[inline(always)]
    fn is_nan(self) -> __m256 {
        avx!(_mm256_cmp_ps::<_CMP_UNORD_Q>(self.0, self.0))
    }
}

impl Float for F {
    type M = M;
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        bytemuck::cast(self.0)
    }
    #[inline(always)]
    fn simd_lt(self, o: F) -> M {
        M(avx!(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0)))
    }
    #[inline(always)]
    fn simd_le(self, o: F) -> M {
        M(avx!(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0)))
    }
    #[inline(always)]
    fn simd_gt(self, o: F) -> M {
        M(avx!(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0)))
    }
    #[inline(always)]
    fn simd_ge(self, o: F) -> M {
        M(avx!(_mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0)))
    }
    #[inline(always)]
    fn is_finite(self) -> M {
        // Exponent bits not all ones (as `wide`: shift out the sign, compare the exponent).
        avx!({
            let e = _mm256_set1_epi32(0xFF00_0000u32 as i32);
            let u = _mm256_slli_epi32::<1>(_mm256_castps_si256(self.0));
            let inf_or_nan = _mm256_cmpeq_epi32(_mm256_and_si256(u, e), e);
            M(_mm256_castsi256_ps(_mm256_xor_si256(
                inf_or_nan,
                _mm256_set1_epi32(-1),
            )))
        })
    }
    #[inline(always)]
    fn sqrt(self) -> F {
        F(avx!(_mm256_sqrt_ps(self.0)))
    }
    #[inline(always)]
    fn abs(self) -> F {
        F(avx!(_mm256_and_ps(
            self.0,
            _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX))
        )))
    }
    #[inline(always)]
    fn max(self, o: F) -> F {
        // maxps returns its second operand when either is NaN: keep `self` where `o` is NaN.
        F(avx!(_mm256_blendv_ps(
            _mm256_max_ps(self.0, o.0),
            self.0,
            o.is_nan()
        )))
    }
    #[inline(always)]
    fn min(self, o: F) -> F {
        F(avx!(_mm256_blendv_ps(
            _mm256_min_ps(self.0, o.0),
            self.0,
            o.is_nan()
        )))
    }
    #[inline(always)]
    fn clamp(self, lo: F, hi: F) -> F {
        F(avx!(_mm256_or_ps(
            _mm256_or_ps(
                _mm256_max_ps(lo.0, _mm256_min_ps(hi.0, self.0)),
                lo.is_nan()
            ),
            hi.is_nan()
        )))
    }
    #[inline(always)]
    fn to_i32(self) -> [i32; 8] {
        bytemuck::cast(avx!(_mm256_cvttps_epi32(self.0)))
    }
    #[inline(always)]
    fn trunc_small(self) -> F {
        F(avx!(_mm256_cvtepi32_ps(_mm256_cvttps_epi32(self.0))))
    }
}

impl Int for I {
    type M = M;
    #[inline(always)]
    fn simd_gt(self, o: I) -> M {
        M(avx!(_mm256_castsi256_ps(_mm256_cmpgt_epi32(self.0, o.0))))
    }
    #[inline(always)]
    fn simd_eq(self, o: I) -> M {
        M(avx!(_mm256_castsi256_ps(_mm256_cmpeq_epi32(self.0, o.0))))
    }
}

impl Mask for M {
    type F = F;
    #[inline(always)]
    fn select(self, t: F, f: F) -> F {
        F(avx!(_mm256_blendv_ps(f.0, t.0, self.0)))
    }
    #[inline(always)]
    fn to_bitmask(self) -> u8 {
        avx!(_mm256_movemask_ps(self.0)) as u8
    }
}
