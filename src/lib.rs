//! # illume
//!
//! A CPU software rasterizer that renders triangle meshes under the classic illumination
//! models — ambient, point, directional, Warn spot and area lights; Phong, Blinn–Phong,
//! Lambert and Cook–Torrance reflection — evaluated per face, per vertex (Gouraud) or per
//! fragment (Phong), to show what each shading frequency costs and how accurate it is.
//!
//! Render a scene:
//!
//! ```no_run
//! use illume::{Frequency, RenderOptions, Scene};
//! let mut scene = Scene::showcase();
//! scene.shading = Frequency::Fragment;
//! let opts = RenderOptions { width: 640, height: 480, ..Default::default() };
//! let image = illume::render(&scene, &opts).expect("render");
//! image.save_png("showcase.png", false).expect("write");
//! ```
//!
//! What a user meets:
//! - the scene: [`Scene`], [`Object`], [`Mesh`] (and [`primitives`]), [`Camera`], loaded
//!   from OBJ/MTL or TOML scene files ([`Scene::load`]) or built in code;
//! - the illumination models: [`light`] ([`Light`], [`Lighting`]) and [`brdf`]
//!   ([`Material`], [`Reflection`]), and the shading equation [`shade`] (Foley eq. 16.14);
//! - rendering: [`render`], [`Renderer`] for repeated frames, [`RenderOptions`],
//!   [`FrameStats`]; the result is an [`Image`] of linear RGB;
//! - accuracy: the analytic [`reference`](mod@reference) renderer and [`compare`];
//! - your own shaders: the [`raster`] module (the [`Shader`] trait, [`raster::draw`]).
//!
//! The crate's layers, lowest first (each imports only those below it): base values and
//! checks → illumination models (`light`, `brdf`) → the shading equation → the rasterization
//! pipeline (knows only [`Shader`]s) → scene → shading frequencies → render → studies
//! (figures, sweep) → the command line and the browser bindings. ARCHITECTURE.md has the
//! stage-by-stage account.
#![warn(missing_docs)]
// `unsafe` only in `simd` (`simd/avx2.rs`): AVX2 and AVX-512VL intrinsics behind tokens that
// exist only once CPUID reports the features, prefetch hints, `prefetchw` and streaming
// stores; each block states why it is sound.
#![deny(unsafe_code)]

// Base: values, checks, time, parallel loops, SIMD, errors, images.
mod check;
mod clock;
mod colour;
mod error;
mod metrics;
mod output;
mod par;
mod simd;
// The illumination models and the shading equation.
pub mod brdf;
mod illumination;
pub mod light;
pub mod texture;
// The rasterizer, the scene, the shading frequencies, rendering.
mod pipeline;
pub mod reference;
mod render;
mod scene;
mod shading;
// Studies and faces.
#[cfg(feature = "tools")]
mod figures;
#[cfg(feature = "tools")]
mod sweep;
#[cfg(feature = "web")]
pub mod web;

pub use brdf::{Material, ModelKind, Reflection};
pub use error::{Error, Result};
pub use illumination::shade;
pub use light::{Light, Lighting};
pub use metrics::{compare, ErrorStats};
pub use output::{Exposure, Image, ToneMap};
pub use pipeline::{CullMode, DrawStats, Framebuffer, RasterState, Shader, Varyings};
pub use render::{render, render_frame, FrameStats, RenderOptions, Renderer, MAX_SSAA};
pub use scene::{primitives, Camera, Frequency, Mesh, Object, Projection, Scene};

/// The rasterizer on its own: draw indexed triangles with your own [`Shader`] into a
/// [`Framebuffer`], as euc's `Pipeline` does. The shader is monomorphised into the tile
/// loops, so nothing is dispatched dynamically per fragment.
///
/// ```
/// use glam::{Vec3, Vec4};
/// use illume::raster::{draw, DrawBuffers, DrawCall, Framebuffer, Shader};
///
/// /// One red triangle in clip space.
/// struct Red([Vec4; 3]);
/// impl Shader for Red {
///     type Varyings = ();
///     type Face = ();
///     fn vertex(&self, i: u32) -> (Vec4, ()) {
///         (self.0[i as usize], ())
///     }
///     fn face(&self, _: [u32; 3]) {}
///     fn fragment(&self, _: &(), _: &()) -> Vec3 {
///         Vec3::X
///     }
/// }
///
/// let mut fb = Framebuffer::new(64, 64).unwrap();
/// fb.clear(Vec3::ZERO);
/// let tri = Red([Vec4::new(-1., -1., 0.5, 1.), Vec4::new(1., -1., 0.5, 1.), Vec4::new(0., 1., 0.5, 1.)]);
/// let stats = draw(&mut DrawBuffers::new(), &mut fb, &tri, &DrawCall::new(3, &[[0, 1, 2]]));
/// assert!(stats.fragments_shaded > 0);
/// ```
pub mod raster {
    pub use crate::pipeline::{
        check_size, draw, Blend, ClusterCones, ColorLanes, CullMode, DrawBuffers, DrawCall,
        DrawStats, Framebuffer, IndexRanges, Lanes, RasterState, Run, Shader, Varyings, Viewer,
        LANES, MAX_COMPONENTS, MAX_DIMENSION, MAX_PIXELS, SUBPIXEL_BITS, TILE,
    };
    pub use crate::simd::{Float, Int, Isa, Mask};
}

/// Internals for the crate's own benches, fuzz targets, examples, tests and command line.
/// Not a stable API: anything here may change without notice.
#[doc(hidden)]
pub mod internals {
    pub use crate::clock::Instant;
    #[cfg(feature = "tools")]
    #[allow(missing_docs)]
    pub mod figures {
        pub use crate::figures::*;
    }
    #[allow(missing_docs)]
    pub mod illumination {
        pub use crate::illumination::*;
    }
    #[allow(missing_docs)]
    pub mod metrics {
        pub use crate::metrics::*;
    }
    #[allow(missing_docs)]
    pub mod output {
        pub use crate::output::*;
    }
    #[allow(missing_docs)]
    pub mod pipeline {
        pub use crate::pipeline::*;
    }
    #[allow(missing_docs)]
    pub mod scene {
        pub use crate::scene::*;
    }
    #[allow(missing_docs)]
    pub mod shading {
        pub use crate::shading::*;
    }
    #[allow(missing_docs)]
    pub mod simd {
        pub use crate::simd::*;
    }
    #[cfg(feature = "tools")]
    #[allow(missing_docs)]
    pub mod sweep {
        pub use crate::sweep::*;
    }
}
