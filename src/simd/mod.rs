//! Eight-lane SIMD for the hot loops, with the instruction set chosen at run time.
//!
//! The portable x86-64 target guarantees only SSE2, so a default build would use half of an
//! AVX2 core's vector width. The hot code (tile rasterization, batch shading) is written once,
//! generic over an [`Isa`] token, and [`dispatch`] runs it either as [`Base`] — `wide`'s
//! vectors for the build's target (SSE2; SIMD128 in the web build) — or, on a CPU that has
//! AVX2, as `Avx2` (`simd::avx2`) inside a function compiled with AVX2 enabled; on a CPU that
//! also has AVX-512, that same eight-lane code is compiled once more with AVX-512VL enabled
//! ([`Level::Avx512`]: 32 vector registers instead of 16, and mask registers). All of them
//! implement every operation with the same IEEE instructions (no fused multiply–add, the same
//! NaN rules for min/max), so they compute the same bits; a test renders scenes every way.

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
mod base;

use std::ops::{Add, AddAssign, BitAnd, BitAndAssign, BitOr, Div, Mul, MulAssign, Neg, Not, Sub};
use std::sync::atomic::{AtomicU8, Ordering};

pub use base::Base;

/// A hint that `r` will be read soon: starts fetching its cache lines into the cache; with
/// `once`, into the nearest cache only, not to be kept in the others (non-temporal: for data
/// read once and then rewritten elsewhere). No effect on results; a no-op off x86-64.
#[inline(always)]
pub fn prefetch<T>(r: &T, once: bool) {
    #[cfg(target_arch = "x86_64")]
    avx2::prefetch(r, once);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (r, once);
}

/// Runs `f` with a [`Streamer`], whose copies write past the caches, then orders those stores
/// before anything that follows (also when `f` unwinds), so other threads that synchronise
/// with this one afterwards see them as ordinary stores.
#[inline(always)]
pub fn streaming<R>(f: impl FnOnce(&mut Streamer) -> R) -> R {
    f(&mut Streamer(()))
}

/// Copies with non-temporal stores (x86-64: `movntps`), for data written once and not read
/// again soon: the destination's lines go to memory without first being read into the cache
/// (a store to a line not in cache otherwise reads it first) and without evicting what the
/// cache holds. Only within [`streaming`], which fences them when the `Streamer` is dropped.
pub struct Streamer(());

impl Streamer {
    /// `dst.copy_from_slice(src)`, streamed when `dst` is 16-byte aligned and a multiple of
    /// four values long (whole lines when it is line-aligned); a plain copy otherwise and off
    /// x86-64. Panics when the lengths differ.
    #[inline(always)]
    pub fn copy(&mut self, src: &[f32], dst: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        avx2::stream(src, dst);
        #[cfg(not(target_arch = "x86_64"))]
        dst.copy_from_slice(src);
    }
}

impl Drop for Streamer {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        avx2::store_fence();
    }
}

/// The write prefetch (`prefetchw`), as a token that exists only where the CPU has it
/// ([`WriteAhead::detect`]). A store to a line that another core read last must first take
/// the line back from that core's cache, a round trip of a hundred nanoseconds or more
/// between cores. The front end rewrites,
/// every segment, the set-up triangles and bin lists the other worker's tiles read in the
/// one before, and its stores queued behind those requests; a hint some stores ahead issues
/// them early and side by side. Only a hint: no effect on results.
#[derive(Clone, Copy, Debug)]
pub struct WriteAhead(());

impl WriteAhead {
    /// The token when the CPU has the instruction (x86-64 CPUID 8000_0001h ECX bit 8, read
    /// once); `None` elsewhere.
    #[inline]
    pub fn detect() -> Option<WriteAhead> {
        #[cfg(target_arch = "x86_64")]
        {
            static HAS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
            (*HAS.get_or_init(avx2::has_prefetchw)).then_some(WriteAhead(()))
        }
        #[cfg(not(target_arch = "x86_64"))]
        None
    }

    /// With `ahead`, hints the element `n` places past the end of `v` (where a push will
    /// write `n` pushes from now) for writing; without, nothing.
    #[inline(always)]
    pub fn past_end<T>(ahead: Option<WriteAhead>, v: &[T], n: usize) {
        if let Some(w) = ahead {
            w.hint(v.as_ptr().wrapping_add(v.len() + n));
        }
    }

    /// Hints that the lines of the `T` at `p` are about to be written. Any address: a
    /// prefetch never faults, so `p` may point past the end of a buffer's capacity.
    #[inline(always)]
    pub fn hint<T>(self, p: *const T) {
        #[cfg(target_arch = "x86_64")]
        avx2::prefetchw(self, p);
        #[cfg(not(target_arch = "x86_64"))]
        let _ = p;
    }
}

/// A token for an instruction set: the only way to make its vectors.
pub trait Isa: Copy + Send + Sync + 'static {
    /// Eight `f32` lanes.
    type F: Float<M = Self::M>;
    /// Eight `i32` lanes.
    type I: Int<M = Self::M>;
    /// Eight lane conditions.
    type M: Mask<F = Self::F>;
    /// Every lane `x`.
    fn splat(self, x: f32) -> Self::F;
    /// The lanes of `a`.
    fn load(self, a: [f32; 8]) -> Self::F;
    /// Every lane `x`.
    fn splat_i(self, x: i32) -> Self::I;
    /// The lanes of `a`.
    fn load_i(self, a: [i32; 8]) -> Self::I;
    /// Lane `i` true where bit `i` of `bits` is set.
    fn mask(self, bits: u8) -> Self::M;
    /// `v`, hidden from the optimiser where an instruction set needs it (AVX2: see its
    /// version in `simd/avx2.rs`); the identity elsewhere.
    #[inline(always)]
    fn opaque(self, v: Self::F) -> Self::F {
        v
    }
    /// Lanes `bits` of `dst` set to `new`'s, the others kept: a load, a blend and a full
    /// store, never a masked store (the loaded value goes through [`Isa::opaque`]); with every
    /// lane set, only the store, so no core waits for `dst` to arrive (a tile's colour is often
    /// not in cache).
    #[inline(always)]
    fn store_lanes(self, bits: u8, new: Self::F, dst: &mut [f32; 8]) {
        *dst = if bits == 0xFF {
            new.to_array()
        } else {
            let old = self.opaque(self.load(*dst));
            self.mask(bits).select(new, old).to_array()
        };
    }
}

/// Operations on eight `f32` lanes; comparisons give a [`Mask`].
pub trait Float:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + MulAssign
{
    /// The mask type of the same instruction set.
    type M: Mask<F = Self>;
    /// The lanes.
    fn to_array(self) -> [f32; 8];
    /// `self < o` (false with NaN).
    fn simd_lt(self, o: Self) -> Self::M;
    /// `self <= o`.
    fn simd_le(self, o: Self) -> Self::M;
    /// `self > o`.
    fn simd_gt(self, o: Self) -> Self::M;
    /// `self >= o`.
    fn simd_ge(self, o: Self) -> Self::M;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> Self::M;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// The larger; a NaN in either operand yields the other (as `wide`'s `max`, `f32::max`).
    fn max(self, o: Self) -> Self;
    /// The smaller; a NaN in either operand yields the other.
    fn min(self, o: Self) -> Self;
    /// `max(lo, min(hi, self))` with x86 min/max rules; NaN bounds give NaN (as `wide`).
    fn clamp(self, lo: Self, hi: Self) -> Self;
    /// The lanes converted to `i32`, rounding toward zero; lanes outside the `i32` range
    /// (and NaN) give an unspecified value.
    fn to_i32(self) -> [i32; 8];
    /// Rounded toward zero, for |x| < 2³¹ (other lanes unspecified): through `i32` and back,
    /// exact in that range.
    fn trunc_small(self) -> Self;
}

/// Operations on eight `i32` lanes (wrapping).
pub trait Int: Copy + Add<Output = Self> + Mul<Output = Self> + BitAnd<Output = Self> {
    /// The mask type of the same instruction set.
    type M;
    /// `self > o`.
    fn simd_gt(self, o: Self) -> Self::M;
    /// `self == o`.
    fn simd_eq(self, o: Self) -> Self::M;
}

/// Eight lane conditions.
pub trait Mask:
    Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> + BitAndAssign
{
    /// The float type of the same instruction set.
    type F;
    /// `t` in the true lanes, `f` in the others.
    fn select(self, t: Self::F, f: Self::F) -> Self::F;
    /// Bit `i` set where lane `i` is true.
    fn to_bitmask(self) -> u8;
}

/// Work compiled once per instruction set: [`dispatch`] calls `run` with the token of the one
/// it chose. `run` and what it calls in its hot loops should be `#[inline(always)]`, so that
/// they are compiled inside the chosen clone.
pub trait Kernel {
    /// What the work returns.
    type Output;
    /// Does the work with the vectors of `isa`.
    fn run<A: Isa>(self, isa: A) -> Self::Output;
}

/// Instruction sets [`dispatch`] can choose.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// The build's target ([`Base`]).
    Baseline,
    /// x86-64 with AVX2.
    Avx2,
    /// x86-64 with AVX2 and AVX-512 (F, VL, BW, DQ): the [`Level::Avx2`] code, still eight
    /// lanes, compiled with AVX-512VL enabled, so that the shading loops have 32 vector
    /// registers (fewer spills) and mask registers. Still eight lanes on purpose: two runs in
    /// one 512-bit register measured slower than two 256-bit runs (docs/performance.md).
    Avx512,
}

/// 0: not decided yet; otherwise 1 + the `Level` in use.
static LEVEL: AtomicU8 = AtomicU8::new(0);

/// The best level this CPU supports.
fn detect() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        if avx2::detected_512() {
            return Level::Avx512;
        }
        if avx2::detected() {
            return Level::Avx2;
        }
    }
    Level::Baseline
}

/// The level [`dispatch`] uses: the best the CPU supports, unless lowered by [`set_level`]
/// or by the environment variable `ILLUME_SIMD` = `baseline` or `avx2` (read once).
#[inline]
pub fn level() -> Level {
    match LEVEL.load(Ordering::Relaxed) {
        1 => Level::Baseline,
        2 => Level::Avx2,
        3 => Level::Avx512,
        _ => {
            let l = match std::env::var("ILLUME_SIMD").as_deref() {
                Ok("baseline") => Level::Baseline,
                Ok("avx2") => detect().min(Level::Avx2),
                _ => detect(),
            };
            LEVEL.store(1 + l as u8, Ordering::Relaxed);
            l
        }
    }
}

/// Uses at most `want` from now on — never more than the CPU supports — and returns the
/// level in effect. For comparing the clones; the results are the same.
pub fn set_level(want: Level) -> Level {
    let l = want.min(detect());
    LEVEL.store(1 + l as u8, Ordering::Relaxed);
    l
}

/// Runs `k` with the instruction set of [`level`].
#[inline(always)]
pub fn dispatch<K: Kernel>(k: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    match level() {
        Level::Avx512 => return avx2::run_512(k),
        Level::Avx2 => return avx2::run(k),
        Level::Baseline => {}
    }
    base(k)
}

/// `k` on [`Base`]. Out of line in debug builds only: there every inlined local keeps a stack
/// slot of its own, and the tile kernel inlined into each caller of [`dispatch`] took 2.3 MB
/// of stack, past rayon's 2 MiB worker stacks (`cargo run` aborted) even when the AVX2 clone
/// ran. Release builds inline it, as before.
#[cfg_attr(debug_assertions, inline(never))]
#[cfg_attr(not(debug_assertions), inline(always))]
pub(crate) fn base<K: Kernel>(k: K) -> K::Output {
    k.run(Base)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inputs that exercise the rules: signed zeros, NaN, infinities, subnormals, ties.
    const SPECIAL: [f32; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1e-40,
        -1e-40,
        f32::MAX,
        f32::MIN_POSITIVE,
        0.5,
        3.0,
        -2.5,
        1e30,
        7.0,
    ];

    /// Every operation of the lanes on all pairs of `SPECIAL` plus pseudo-random values, as
    /// bit patterns.
    struct Table;
    impl Kernel for Table {
        type Output = Vec<u32>;
        fn run<A: Isa>(self, isa: A) -> Vec<u32> {
            let mut vals: Vec<f32> = SPECIAL.to_vec();
            let mut x = 0x2545_F491u32;
            for _ in 0..48 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                vals.push(f32::from_bits(x) % 1e6);
            }
            let mut out = Vec::new();
            for chunk in vals.chunks_exact(8) {
                let a = isa.load(chunk.try_into().unwrap());
                for rot in 0..vals.len() / 8 {
                    let b = isa.load(std::array::from_fn(|i| {
                        vals[(rot * 8 + i * 3) % vals.len()]
                    }));
                    let (lo, hi) = (isa.splat(-1.5), isa.splat(2.0));
                    let m = a.simd_lt(b) | a.is_finite() & !b.simd_ge(a);
                    let f = [
                        a + b,
                        a - b,
                        a * b,
                        a / b,
                        -a,
                        a.sqrt(),
                        a.abs(),
                        a.max(b),
                        a.min(b),
                        a.clamp(lo, hi),
                        m.select(a, b),
                        isa.mask(0b1011_0010).select(a, b),
                        a.clamp(isa.splat(-2e9), isa.splat(2e9)).trunc_small(),
                    ];
                    for v in f {
                        out.extend(v.to_array().map(f32::to_bits));
                    }
                    out.extend(
                        a.clamp(isa.splat(-2e9), isa.splat(2e9))
                            .to_i32()
                            .map(|i| i as u32),
                    );
                    for m in [
                        a.simd_lt(b),
                        a.simd_le(b),
                        a.simd_gt(b),
                        a.simd_ge(b),
                        a.is_finite(),
                        m,
                    ] {
                        out.push(m.to_bitmask() as u32);
                    }
                    let (ia, ib) = (
                        isa.load_i(a.to_array().map(|f| f.to_bits() as i32)),
                        isa.load_i(b.to_array().map(|f| f.to_bits() as i32)),
                    );
                    let s = (ia + ib * isa.splat_i(3)) & isa.splat_i(0x7FFF_FFFF);
                    out.push(s.simd_gt(isa.splat_i(1 << 30)).to_bitmask() as u32);
                    out.push(ia.simd_eq(ib).to_bitmask() as u32);
                    out.push(ia.simd_gt(ib).to_bitmask() as u32);
                }
            }
            out
        }
    }

    /// Every operation gives the same bits on every instruction set.
    #[test]
    fn instruction_sets_agree_bit_for_bit() {
        let base = Table.run(Base);
        #[cfg(target_arch = "x86_64")]
        {
            if avx2::detected() {
                assert_eq!(avx2::run(Table), base);
            } else {
                eprintln!("no AVX2 on this CPU: only the baseline ran");
            }
            if avx2::detected_512() {
                assert_eq!(avx2::run_512(Table), base);
            } else {
                eprintln!("no AVX-512 on this CPU: its clone did not run");
            }
        }
        // Spot checks against scalar Rust on the baseline (NaN rules as documented).
        let a = [1.0f32, -0.0, f32::NAN, 2.0, 0.25, -3.0, 1e-40, 5.0];
        let b = [f32::NAN, 0.0, 1.0, 2.0, 4.0, -4.0, 0.0, f32::INFINITY];
        let (fa, fb) = (Base.load(a), Base.load(b));
        assert_eq!(fa.max(fb).to_array()[0], 1.0);
        assert_eq!(fa.max(fb).to_array()[2], 1.0);
        assert_eq!(fa.min(fb).to_array()[5], -4.0);
        assert_eq!((fa / fb).to_array()[4], 0.0625);
        assert_eq!(fa.simd_lt(fb).to_bitmask(), 0b1001_0000);
        assert_eq!(fa.is_finite().to_bitmask(), 0b1111_1011);
        assert_eq!(Base.mask(0xA5).to_bitmask(), 0xA5);
        let t = Base.load([2.5, -2.5, 0.99, -0.99, 1e9, -1e9, 8388609.0, -0.0]);
        let want = [2.0, -2.0, 0.0, -0.0, 1e9, -1e9, 8388609.0, -0.0];
        assert_eq!(t.trunc_small().to_array().map(f32::abs), want.map(f32::abs));
        assert_eq!(
            t.to_i32(),
            [2, -2, 0, 0, 1_000_000_000, -1_000_000_000, 8388609, 0]
        );
    }

    /// `store_lanes` for all 256 masks: the lanes of the mask take the new value, the others
    /// keep theirs bit for bit (NaN payloads and signed zeros included).
    struct StoreLanes;
    impl Kernel for StoreLanes {
        type Output = Vec<[u32; 8]>;
        fn run<A: Isa>(self, isa: A) -> Vec<[u32; 8]> {
            let old: [f32; 8] = std::array::from_fn(|i| SPECIAL[i]);
            let new: [f32; 8] = std::array::from_fn(|i| SPECIAL[8 + i]);
            (0..=255u8)
                .map(|bits| {
                    let mut dst = old;
                    isa.store_lanes(bits, isa.load(new), &mut dst);
                    dst.map(f32::to_bits)
                })
                .collect()
        }
    }

    #[test]
    fn store_lanes_writes_exactly_the_masked_lanes() {
        let want: Vec<[u32; 8]> = (0..=255u8)
            .map(|bits| {
                std::array::from_fn(|i| {
                    let k = if bits >> i & 1 == 1 { 8 + i } else { i };
                    SPECIAL[k].to_bits()
                })
            })
            .collect();
        assert_eq!(StoreLanes.run(Base), want);
        #[cfg(target_arch = "x86_64")]
        if avx2::detected() {
            assert_eq!(avx2::run(StoreLanes), want);
        }
        #[cfg(target_arch = "x86_64")]
        if avx2::detected_512() {
            assert_eq!(avx2::run_512(StoreLanes), want);
        }
    }

    #[test]
    fn streamed_copies_are_exact_at_any_alignment() {
        // NaN payloads and signed zeros too: a copy, not an arithmetic move.
        let src: Vec<f32> = (0..67u32)
            .map(|i| f32::from_bits(i.wrapping_mul(0x9E37_79B9)))
            .collect();
        // A line-aligned buffer, written from each of the first few offsets (16-byte aligned
        // or not) with lengths that are or are not a multiple of four.
        #[repr(C, align(64))]
        struct Buf([f32; 80]);
        for offset in 0..5 {
            for len in [0, 3, 4, 16, 63, 64] {
                let mut buf = Buf([-1.0; 80]);
                streaming(|s| s.copy(&src[..len], &mut buf.0[offset..offset + len]));
                let got: Vec<u32> = buf.0.iter().map(|v| v.to_bits()).collect();
                let mut want = vec![(-1.0f32).to_bits(); 80];
                for (w, v) in want[offset..offset + len].iter_mut().zip(&src) {
                    *w = v.to_bits();
                }
                assert_eq!(got, want, "offset {offset}, length {len}");
            }
        }
    }

    #[test]
    fn level_never_exceeds_the_cpu() {
        assert!(level() <= detect());
        assert!(set_level(Level::Avx2) <= detect());
        assert!(set_level(Level::Avx512) <= detect());
        set_level(detect());
    }
}
