//! Texture maps: images decoded by `image` into mip-mapped linear RGBA ([`Texture`]), the
//! MTL map statement with its options ([`TextureMap`]), the maps of one object
//! ([`Textures`]), and the screen-space footprint that picks the mip level ([`Footprint`]).
//!
//! Sampling is bilinear within a level and trilinear between levels (Williams 1983, "Pyramidal
//! parametrics"); the level of detail is `λ = log2 ρ` with ρ the larger of the two screen-axis
//! derivatives of the texel coordinates (OpenGL 4.6 §8.14.1, eqs. 8.6–8.9), computed
//! analytically per pixel from the triangle's homogeneous plane equations (Olano & Greer 1997).

mod footprint;
mod map;
mod mip;

pub use footprint::Footprint;
pub use map::{parse_map_statement, MapOptions, TextureMap, Textures, Wrap};
pub use mip::{Encoding, Texture, MAX_TEXTURE_DIMENSION, MAX_TEXTURE_TEXELS};
