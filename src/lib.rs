//! # illume
//!
//! A CPU software rasterizer that renders triangle meshes under the classic illumination
//! models (Phong, Blinn–Phong, Cook–Torrance; point, directional, Warn spot and area lights)
//! and shades them per face (`flat`), per vertex (`gouraud`) or per fragment (`phong`).
//!
//! The pipeline runs one way, one stage a module:
//! [`scene`] (camera, meshes, OBJ/MTL, scene files) → [`pipeline`] (vertex stage, clipping,
//! fixed-point triangle setup, tile binning, tile rasterization with an f32 z-buffer) →
//! [`shading`] (the [`Shader`] trait and the three frequencies) using [`light`] + [`brdf`]
//! through [`illumination::shade`] → [`output`] (sRGB encoding, PNG).
//!
//! ```no_run
//! use illume::{Scene, Frequency, RenderOptions};
//! let scene = Scene::showcase();
//! let image = illume::render(&scene, &RenderOptions { width: 640, height: 480, ..Default::default() })
//!     .expect("render");
//! image.save_png("showcase.png", false).expect("write");
//! # let _ = Frequency::Phong;
//! ```
#![warn(missing_docs)]
// `unsafe` only in `simd::avx2`: AVX2 intrinsics behind a token that proves the CPU has AVX2,
// and an SSE prefetch hint.
#![deny(unsafe_code)]

pub mod brdf;
pub mod error;
#[cfg(feature = "tools")]
pub mod figures;
pub mod illumination;
pub mod light;
pub mod metrics;
pub mod output;
pub mod pipeline;
pub mod reference;
pub mod render;
pub mod scene;
pub mod shading;
pub mod simd;
#[cfg(feature = "tools")]
pub mod sweep;
#[cfg(feature = "web")]
pub mod web;

pub use brdf::{Material, Reflection};
pub use error::Error;
pub use light::{Light, Lighting};
pub use output::Image;
pub use pipeline::{Framebuffer, RasterState};
pub use render::{render, render_frame, FrameStats, RenderOptions, Renderer};
pub use scene::{Camera, Mesh, Object, Scene};
pub use shading::{Frequency, Shader, Varyings};
