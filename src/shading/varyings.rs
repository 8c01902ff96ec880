//! Values carried from vertices to fragments and interpolated in between.

use glam::{Vec2, Vec3, Vec4};

/// Anything the rasterizer can interpolate across a triangle.
///
/// The pipeline needs two operations: a linear blend along an edge (the clipper's new
/// vertices) and a weighted sum of three corners with perspective-correct weights (every
/// fragment). Implemented for `()`, `f32`, glam vectors, `[f32; N]` and tuples of these.
pub trait Varyings: Copy + Send + Sync + 'static {
    /// `a + (b − a)·t`.
    fn lerp(a: &Self, b: &Self, t: f32) -> Self;
    /// `w[0]·v[0] + w[1]·v[1] + w[2]·v[2]`.
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self;
}

impl Varyings for () {
    #[inline(always)]
    fn lerp(_: &Self, _: &Self, _: f32) -> Self {}
    #[inline(always)]
    fn weighted(_: [&Self; 3], _: [f32; 3]) -> Self {}
}

macro_rules! linear_varyings {
    ($($t:ty),*) => {$(
        impl Varyings for $t {
            #[inline(always)]
            fn lerp(a: &Self, b: &Self, t: f32) -> Self {
                *a + (*b - *a) * t
            }
            #[inline(always)]
            fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self {
                *v[0] * w[0] + *v[1] * w[1] + *v[2] * w[2]
            }
        }
    )*};
}
linear_varyings!(f32, Vec2, Vec3, Vec4);

impl<const N: usize> Varyings for [f32; N] {
    #[inline(always)]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
    }
    #[inline(always)]
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self {
        std::array::from_fn(|i| v[0][i] * w[0] + v[1][i] * w[1] + v[2][i] * w[2])
    }
}

impl<A: Varyings, B: Varyings> Varyings for (A, B) {
    #[inline(always)]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        (A::lerp(&a.0, &b.0, t), B::lerp(&a.1, &b.1, t))
    }
    #[inline(always)]
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self {
        (
            A::weighted([&v[0].0, &v[1].0, &v[2].0], w),
            B::weighted([&v[0].1, &v[1].1, &v[2].1], w),
        )
    }
}

impl<A: Varyings, B: Varyings, C: Varyings> Varyings for (A, B, C) {
    #[inline(always)]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        (
            A::lerp(&a.0, &b.0, t),
            B::lerp(&a.1, &b.1, t),
            C::lerp(&a.2, &b.2, t),
        )
    }
    #[inline(always)]
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self {
        (
            A::weighted([&v[0].0, &v[1].0, &v[2].0], w),
            B::weighted([&v[0].1, &v[1].1, &v[2].1], w),
            C::weighted([&v[0].2, &v[1].2, &v[2].2], w),
        )
    }
}
