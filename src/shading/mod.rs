//! The shader stage: the shading frequencies as implementations of the pipeline's
//! [`Shader`] trait, built on [`crate::illumination::shade`].

mod auto;
mod batch;
mod frequency;
mod textured;

pub use auto::{prefers_fragments, AutoShader, DEFAULT_BUDGET};
pub use batch::{BatchPlan, BatchRun};
pub use frequency::{PerFaceShader, PerFragmentShader, PerVertexShader, SurfaceInputs};
pub use textured::{
    TexturedFaceShader, TexturedFragmentShader, TexturedInputs, TexturedVertexShader,
};
