//! The rasterization pipeline, one stage a module, data flowing one way:
//! [`vertex`] → [`clip`] → [`setup`](mod@setup) → [`bin`] → [`raster`] (with the depth test)
//! into a tiled [`Framebuffer`]. It knows nothing of scenes or lights: a [`Shader`] supplies
//! clip-space positions, varyings and colours.
//!
//! [`draw`] runs one [`DrawCall`] a segment of 2¹⁶ triangles at a time (bounded memory): the
//! vertex stage for the segment's vertex range, 8 vertices per shader call, in parallel; the
//! front end ([`front`]: clip, setup, bin) in parallel over contiguous chunks of the segment,
//! each with its own bins; then every tile the segment touches in parallel ([`tiles`]),
//! walking the chunks' bins in order and shading the pixels it kept afterwards (deferred,
//! [`raster::resolve`]). Each tile therefore sees its triangles in submission order whatever
//! the thread count, so pixels are bit-identical for 1, 2 or N threads.

pub mod bin;
pub mod clip;
pub mod cluster;
mod draw;
mod fan;
pub mod framebuffer;
mod front;
mod ranges;
pub mod raster;
pub mod setup;
pub mod shader;
mod stats;
mod tiles;
mod varyings;
pub mod vertex;

pub use cluster::{ClusterCones, Viewer};
pub use draw::{draw, DrawBuffers, DrawCall};
pub use framebuffer::{check_size, Framebuffer, MAX_DIMENSION, MAX_PIXELS, TILE};
pub use ranges::IndexRanges;
pub use raster::{Blend, RasterState, TileTarget};
pub use setup::{CullMode, SUBPIXEL_BITS};
pub use shader::{ColorLanes, Lanes, Run, Shader, Varyings, LANES, MAX_COMPONENTS};
pub use stats::DrawStats;
