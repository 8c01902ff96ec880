//! Values carried from vertices to fragments and interpolated in between.

use glam::{Vec2, Vec3, Vec4};

/// Fragments per [`Shader::fragments`](super::Shader::fragments) call: one row of an 8×8 raster block.
pub const LANES: usize = 8;

/// Most f32 components a [`Varyings`] type may have.
pub const MAX_COMPONENTS: usize = 16;

/// Anything the rasterizer can interpolate across a triangle: a fixed number of f32
/// components.
///
/// The pipeline needs a linear blend along an edge (the clipper's new vertices) and a
/// weighted sum of three corners with perspective-correct weights; the rasterizer does the
/// latter component by component for [`LANES`] pixels at once, which is why the components
/// are exposed. Implemented for `()`, `f32`, glam vectors, `[f32; N]` and tuples of these.
pub trait Varyings: Copy + Send + Sync + 'static {
    /// Number of f32 components (at most [`MAX_COMPONENTS`]).
    const COMPONENTS: usize;
    /// Component `i`, `0 ≤ i < COMPONENTS`.
    fn component(&self, i: usize) -> f32;
    /// The value whose component `i` is `f(i)`, called for `i = 0, 1, …` in order.
    fn from_components(f: impl FnMut(usize) -> f32) -> Self;
    /// `a + (b − a)·t`.
    fn lerp(a: &Self, b: &Self, t: f32) -> Self;
    /// `w[0]·v[0] + w[1]·v[1] + w[2]·v[2]`.
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self;
}

impl Varyings for () {
    const COMPONENTS: usize = 0;
    #[inline(always)]
    fn component(&self, _: usize) -> f32 {
        0.0
    }
    #[inline(always)]
    fn from_components(_: impl FnMut(usize) -> f32) -> Self {}
    #[inline(always)]
    fn lerp(_: &Self, _: &Self, _: f32) -> Self {}
    #[inline(always)]
    fn weighted(_: [&Self; 3], _: [f32; 3]) -> Self {}
}

macro_rules! linear_varyings {
    ($($t:ty: $n:expr),*) => {$(
        impl Varyings for $t {
            const COMPONENTS: usize = $n;
            #[inline(always)]
            fn component(&self, i: usize) -> f32 {
                self.as_ref()[i]
            }
            #[inline(always)]
            fn from_components(mut f: impl FnMut(usize) -> f32) -> Self {
                let a: [f32; $n] = std::array::from_fn(|i| f(i));
                <$t>::from_slice(&a)
            }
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
linear_varyings!(Vec2: 2, Vec3: 3, Vec4: 4);

impl Varyings for f32 {
    const COMPONENTS: usize = 1;
    #[inline(always)]
    fn component(&self, _: usize) -> f32 {
        *self
    }
    #[inline(always)]
    fn from_components(mut f: impl FnMut(usize) -> f32) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        *a + (*b - *a) * t
    }
    #[inline(always)]
    fn weighted(v: [&Self; 3], w: [f32; 3]) -> Self {
        *v[0] * w[0] + *v[1] * w[1] + *v[2] * w[2]
    }
}

impl<const N: usize> Varyings for [f32; N] {
    const COMPONENTS: usize = N;
    #[inline(always)]
    fn component(&self, i: usize) -> f32 {
        self[i]
    }
    #[inline(always)]
    fn from_components(f: impl FnMut(usize) -> f32) -> Self {
        std::array::from_fn(f)
    }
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
    const COMPONENTS: usize = A::COMPONENTS + B::COMPONENTS;
    #[inline(always)]
    fn component(&self, i: usize) -> f32 {
        if i < A::COMPONENTS {
            self.0.component(i)
        } else {
            self.1.component(i - A::COMPONENTS)
        }
    }
    #[inline(always)]
    fn from_components(mut f: impl FnMut(usize) -> f32) -> Self {
        let a = A::from_components(&mut f);
        (a, B::from_components(|i| f(i + A::COMPONENTS)))
    }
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
    const COMPONENTS: usize = A::COMPONENTS + B::COMPONENTS + C::COMPONENTS;
    #[inline(always)]
    fn component(&self, i: usize) -> f32 {
        let (na, nb) = (A::COMPONENTS, B::COMPONENTS);
        if i < na {
            self.0.component(i)
        } else if i < na + nb {
            self.1.component(i - na)
        } else {
            self.2.component(i - na - nb)
        }
    }
    #[inline(always)]
    fn from_components(mut f: impl FnMut(usize) -> f32) -> Self {
        let a = A::from_components(&mut f);
        let b = B::from_components(|i| f(i + A::COMPONENTS));
        (
            a,
            b,
            C::from_components(|i| f(i + A::COMPONENTS + B::COMPONENTS)),
        )
    }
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

/// [`LANES`] interpolated values, component-major ("structure of arrays"): what
/// [`super::Shader::fragments`] receives, so a vectorised shader reads each component of all
/// lanes as one array.
#[derive(Clone, Copy)]
pub struct Lanes<'a, V> {
    comps: &'a [[f32; LANES]],
    _v: std::marker::PhantomData<V>,
}

impl<'a, V: Varyings> Lanes<'a, V> {
    /// Wraps `V::COMPONENTS` arrays of lanes.
    #[inline(always)]
    pub fn new(comps: &'a [[f32; LANES]]) -> Self {
        debug_assert_eq!(comps.len(), V::COMPONENTS);
        Lanes {
            comps,
            _v: std::marker::PhantomData,
        }
    }
    /// Component `c` of every lane.
    #[inline(always)]
    pub fn component(&self, c: usize) -> &'a [f32; LANES] {
        &self.comps[c]
    }
    /// The value in lane `lane`.
    #[inline(always)]
    pub fn get(&self, lane: usize) -> V {
        V::from_components(|c| self.comps[c][lane])
    }
}
