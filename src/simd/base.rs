//! [`Base`]: the build target's vectors, through the `wide` crate (two SSE2 registers per
//! eight lanes on x86-64, SIMD128 in the web build, arrays elsewhere).

use std::ops::{Add, AddAssign, BitAnd, BitAndAssign, BitOr, Div, Mul, MulAssign, Neg, Not, Sub};

use wide::{f32x8, i32x8};

use super::{Float, Int, Isa, Mask};

/// The build target's instruction set.
#[derive(Clone, Copy, Debug, Default)]
pub struct Base;

/// Eight `f32` lanes of [`Base`].
#[derive(Clone, Copy, Debug)]
pub struct F(f32x8);
/// Eight `i32` lanes of [`Base`].
#[derive(Clone, Copy, Debug)]
pub struct I(i32x8);
/// Eight lane conditions of [`Base`] (all-ones or all-zeros `f32` bits).
#[derive(Clone, Copy, Debug)]
pub struct M(f32x8);

impl Isa for Base {
    type F = F;
    type I = I;
    type M = M;
    #[inline(always)]
    fn splat(self, x: f32) -> F {
        F(f32x8::splat(x))
    }
    #[inline(always)]
    fn load(self, a: [f32; 8]) -> F {
        F(f32x8::new(a))
    }
    #[inline(always)]
    fn splat_i(self, x: i32) -> I {
        I(i32x8::splat(x))
    }
    #[inline(always)]
    fn load_i(self, a: [i32; 8]) -> I {
        I(i32x8::new(a))
    }
    #[inline(always)]
    fn mask(self, bits: u8) -> M {
        const BIT: i32x8 = i32x8::new([1, 2, 4, 8, 16, 32, 64, 128]);
        M(bytemuck::cast(
            (i32x8::splat(bits as i32) & BIT).simd_eq(BIT),
        ))
    }
}

macro_rules! binop {
    ($t:ident, $tr:ident, $f:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                $t(self.0.$f(o.0))
            }
        }
    };
}
binop!(F, Add, add);
binop!(F, Sub, sub);
binop!(F, Mul, mul);
binop!(F, Div, div);
binop!(I, Add, add);
binop!(I, Mul, mul);
binop!(I, BitAnd, bitand);
binop!(M, BitAnd, bitand);
binop!(M, BitOr, bitor);

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        F(-self.0)
    }
}
impl AddAssign for F {
    #[inline(always)]
    fn add_assign(&mut self, o: F) {
        self.0 += o.0;
    }
}
impl MulAssign for F {
    #[inline(always)]
    fn mul_assign(&mut self, o: F) {
        self.0 *= o.0;
    }
}
impl Not for M {
    type Output = M;
    #[inline(always)]
    fn not(self) -> M {
        M(!self.0)
    }
}
impl BitAndAssign for M {
    #[inline(always)]
    fn bitand_assign(&mut self, o: M) {
        self.0 &= o.0;
    }
}

impl Float for F {
    type M = M;
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        self.0.to_array()
    }
    #[inline(always)]
    fn simd_lt(self, o: F) -> M {
        M(self.0.simd_lt(o.0))
    }
    #[inline(always)]
    fn simd_le(self, o: F) -> M {
        M(self.0.simd_le(o.0))
    }
    #[inline(always)]
    fn simd_gt(self, o: F) -> M {
        M(self.0.simd_gt(o.0))
    }
    #[inline(always)]
    fn simd_ge(self, o: F) -> M {
        M(self.0.simd_ge(o.0))
    }
    #[inline(always)]
    fn is_finite(self) -> M {
        M(self.0.is_finite())
    }
    #[inline(always)]
    fn sqrt(self) -> F {
        F(self.0.sqrt())
    }
    #[inline(always)]
    fn abs(self) -> F {
        F(self.0.abs())
    }
    #[inline(always)]
    fn max(self, o: F) -> F {
        F(self.0.max(o.0))
    }
    #[inline(always)]
    fn min(self, o: F) -> F {
        F(self.0.min(o.0))
    }
    #[inline(always)]
    fn clamp(self, lo: F, hi: F) -> F {
        F(self.0.clamp(lo.0, hi.0))
    }
    #[inline(always)]
    fn to_i32(self) -> [i32; 8] {
        bytemuck::cast(self.0.fast_trunc_int())
    }
    #[inline(always)]
    fn trunc_small(self) -> F {
        F(self.0.fast_trunc_int().round_float())
    }
}

impl Int for I {
    type M = M;
    #[inline(always)]
    fn simd_gt(self, o: I) -> M {
        M(bytemuck::cast(self.0.simd_gt(o.0)))
    }
    #[inline(always)]
    fn simd_eq(self, o: I) -> M {
        M(bytemuck::cast(self.0.simd_eq(o.0)))
    }
}

impl Mask for M {
    type F = F;
    #[inline(always)]
    fn select(self, t: F, f: F) -> F {
        F(self.0.select(t.0, f.0))
    }
    #[inline(always)]
    fn to_bitmask(self) -> u8 {
        self.0.to_bitmask() as u8
    }
}
