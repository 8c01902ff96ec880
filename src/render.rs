//! Rendering a [`Scene`]: prepare world-space geometry once, then draw frames.

use std::sync::Arc;

use glam::Mat4;
use serde::Serialize;

use crate::brdf::{Material, ModelKind};
use crate::clock::Instant;
use crate::error::Result;
use crate::output::Image;
use crate::pipeline::{
    draw, ClusterCones, DrawBuffers, DrawCall, DrawStats, Framebuffer, IndexRanges, RasterState,
};
use crate::scene::{Frequency, Mesh, Scene};
use crate::shading::{
    prefers_fragments, AutoShader, PerFaceShader, PerFragmentShader, PerVertexShader,
    SurfaceInputs, TexturedFaceShader, TexturedFragmentShader, TexturedInputs,
    TexturedVertexShader,
};

/// Size and overrides for a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width (default 800).
    pub width: u32,
    /// Image height (default 600).
    pub height: u32,
    /// Use this frequency for every object, overriding scene and objects.
    pub shading: Option<Frequency>,
    /// Use this reflection model for every lit material (see [`Material::with_model`]).
    pub reflection: Option<ModelKind>,
    /// Error budget of the `auto` frequency, per channel on clamped linear values.
    pub max_error: f32,
    /// Keep each frame's depth buffer (default). Off when only the colour is looked at (the
    /// CLI, the browser demo): the frame's last draw may then leave depth out of the
    /// framebuffer ([`RasterState::keep_depth`]), and [`Framebuffer::depth_at`] reads NaN
    /// where it drew; [`Renderer::coverage`] is unaffected.
    pub keep_depth: bool,
    /// Supersampling: `N × N` samples per pixel (1 to [`MAX_SSAA`], default 1), each shaded at
    /// its own position in a framebuffer `N` times the image's size, then averaged in linear
    /// light (a box filter) by [`Renderer::image`]. For shading that aliases by itself (a
    /// narrow highlight on a mesh finer than the pixels), and for edges.
    pub ssaa: u32,
}

/// Largest supersampling factor per axis (64 samples per pixel).
pub const MAX_SSAA: u32 = 8;

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 800,
            height: 600,
            shading: None,
            reflection: None,
            max_error: crate::shading::DEFAULT_BUDGET,
            keep_depth: true,
            ssaa: 1,
        }
    }
}

/// Counters and times of one frame (milliseconds).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct FrameStats {
    /// Clear of colour and depth.
    pub clear_ms: f64,
    /// Summed over the frame's draws.
    #[serde(flatten)]
    pub draw: DrawStats,
    /// Whole frame (clear + draws).
    pub frame_ms: f64,
}

impl FrameStats {
    /// A copy of `frames` sorted by frame time, fastest first (the median is at `len / 2`).
    pub fn sorted_by_time(frames: &[FrameStats]) -> Vec<FrameStats> {
        let mut sorted = frames.to_vec();
        sorted.sort_by(|x, y| x.frame_ms.total_cmp(&y.frame_ms));
        sorted
    }
}

/// What one object draws with, prepared once for every frame.
struct ObjectDraw {
    /// World-space mesh; an object already in world space shares its mesh, uncopied.
    mesh: Arc<Mesh>,
    frequency: Frequency,
    /// The object's material, with the reflection override applied.
    material: Material,
    /// The mesh's segment vertex ranges ([`IndexRanges`]).
    ranges: IndexRanges,
    /// The mesh's cluster cones ([`ClusterCones`]).
    cones: ClusterCones,
    /// Whether the object's texture maps apply (it has some, and the mesh has texture
    /// coordinates).
    textured: bool,
    /// World-space tangents for the object's normal map (empty without one).
    tangents: Vec<glam::Vec4>,
}

/// A scene prepared for repeated frames: world-space meshes and a framebuffer.
pub struct Renderer<'s> {
    scene: &'s Scene,
    objects: Vec<ObjectDraw>,
    fb: Framebuffer,
    buffers: DrawBuffers,
    view_proj: Mat4,
    max_error: f32,
    keep_depth: bool,
    /// Samples per pixel per axis.
    ssaa: u32,
}

impl<'s> Renderer<'s> {
    /// Validates the scene, refuses bad sizes before allocating, transforms meshes to world space.
    pub fn new(scene: &'s Scene, opts: &RenderOptions) -> Result<Self> {
        crate::pipeline::check_size(opts.width, opts.height)?;
        let n = opts.ssaa;
        if !(1..=MAX_SSAA).contains(&n) {
            return Err(crate::Error::InvalidSize {
                width: opts.width,
                height: opts.height,
                reason: format!("supersampling must be 1 to {MAX_SSAA} per axis, got {n}"),
            });
        }
        // The supersampled framebuffer's size, refused before anything is allocated (no
        // overflow: both sides are at most MAX_DIMENSION × MAX_SSAA).
        crate::pipeline::check_size(opts.width * n, opts.height * n)?;
        scene.validate()?;
        let fb = Framebuffer::new(opts.width * n, opts.height * n)?;
        let aspect = opts.width as f32 / opts.height as f32;
        let view_proj = scene.camera.projection(aspect) * scene.camera.view();
        let objects = scene
            .objects
            .iter()
            .map(|o| {
                let mut mesh = if o.transform == Mat4::IDENTITY {
                    o.mesh.clone()
                } else {
                    Arc::new(o.mesh.transformed(o.transform))
                };
                // A normal map needs tangents, and MikkTSpace may split vertices on seams.
                let mut tangents = Vec::new();
                if o.textures.normal.is_some() {
                    if let Some((split, t)) = crate::scene::tangents::tangents(&mesh) {
                        (mesh, tangents) = (Arc::new(split), t);
                    }
                }
                ObjectDraw {
                    ranges: IndexRanges::new(mesh.positions.len(), &mesh.indices),
                    cones: ClusterCones::new(&mesh.positions, &mesh.indices),
                    frequency: opts.shading.or(o.shading).unwrap_or(scene.shading),
                    textured: !o.textures.is_empty() && mesh.uvs.is_some(),
                    tangents,
                    material: match opts.reflection {
                        Some(k) => o.material.with_model(k),
                        None => o.material.clone(),
                    },
                    mesh,
                }
            })
            .collect();
        Ok(Renderer {
            scene,
            objects,
            fb,
            buffers: DrawBuffers::new(),
            view_proj,
            max_error: opts.max_error,
            keep_depth: opts.keep_depth,
            ssaa: n,
        })
    }

    /// Renders `warmup` untimed frames, then `timed` (at least 1) frames, and returns the
    /// stats of the median one by frame time: the way every benchmark here times a scene.
    pub fn median_frame(&mut self, warmup: usize, timed: usize) -> FrameStats {
        let frames = self.timed_frames(warmup, timed);
        frames[frames.len() / 2]
    }

    /// Renders `warmup` untimed frames, then `timed` (at least 1) frames, and returns their
    /// stats sorted by frame time, fastest first.
    pub fn timed_frames(&mut self, warmup: usize, timed: usize) -> Vec<FrameStats> {
        FrameStats::sorted_by_time(&self.frames(warmup, timed))
    }

    /// [`Renderer::timed_frames`] in the order the frames were rendered: shows whether a run
    /// sped up or slowed down as it went, which a sorted list hides.
    pub fn frames(&mut self, warmup: usize, timed: usize) -> Vec<FrameStats> {
        for _ in 0..warmup {
            self.frame();
        }
        (0..timed.max(1)).map(|_| self.frame()).collect()
    }

    /// Renders one frame into the framebuffer.
    pub fn frame(&mut self) -> FrameStats {
        let t0 = Instant::now();
        self.fb.clear(self.scene.background);
        let t1 = Instant::now();
        let last = self.objects.len().saturating_sub(1);
        let mut stats = FrameStats {
            clear_ms: (t1 - t0).as_secs_f64() * 1e3,
            ..Default::default()
        };
        let viewer = self.scene.camera.viewer();
        let (w, h) = (self.fb.width(), self.fb.height());
        for (i, obj) in self.objects.iter().enumerate() {
            let mesh = &obj.mesh;
            // Only the frame's last draw may drop its depth: the others' is tested against.
            let state = RasterState {
                cull: self.scene.cull,
                keep_depth: self.keep_depth || i < last,
                ..Default::default()
            };
            let call = DrawCall::new(mesh.positions.len(), &mesh.indices)
                .with_state(state)
                .with_ranges(&obj.ranges)
                .with_clusters(&obj.cones, viewer);
            let inputs = SurfaceInputs::new(mesh, &obj.material, self.scene, self.view_proj);
            let (buffers, fb) = (&mut self.buffers, &mut self.fb);
            if obj.textured {
                let t = TexturedInputs {
                    surface: inputs,
                    uvs: mesh.uvs.as_deref().unwrap_or_default(),
                    tangents: &obj.tangents,
                    textures: &self.scene.objects[i].textures,
                    width: w,
                    height: h,
                };
                let s = match obj.frequency {
                    Frequency::Face => draw(buffers, fb, &TexturedFaceShader(t), &call),
                    Frequency::Vertex => draw(buffers, fb, &TexturedVertexShader(t), &call),
                    Frequency::Fragment | Frequency::Auto => {
                        draw(buffers, fb, &TexturedFragmentShader(t), &call)
                    }
                };
                stats.draw.add(&s);
                continue;
            }
            let s = match obj.frequency {
                Frequency::Face => draw(buffers, fb, &PerFaceShader(inputs), &call),
                Frequency::Vertex => draw(buffers, fb, &PerVertexShader::new(inputs), &call),
                Frequency::Fragment => draw(buffers, fb, &PerFragmentShader::new(inputs), &call),
                Frequency::Auto => {
                    let fragment = PerFragmentShader::new(inputs);
                    // With the batch path (Lambert/Phong/Blinn–Phong under directional and
                    // point lights) shading every pixel costs about what rasterizing it does,
                    // less than auto's per-triangle estimate: the most accurate frequency is
                    // then also the cheapest (the sweep's auto and phong columns).
                    if fragment.is_batched()
                        || prefers_fragments(
                            &mesh.positions,
                            mesh.indices.len(),
                            self.view_proj,
                            w,
                            h,
                        )
                    {
                        draw(buffers, fb, &fragment, &call)
                    } else {
                        let shader = AutoShader::new(inputs, self.max_error, w, h);
                        draw(buffers, fb, &shader, &call)
                    }
                }
            };
            stats.draw.add(&s);
        }
        stats.frame_ms = t0.elapsed().as_secs_f64() * 1e3;
        stats
    }

    /// The framebuffer as a linear image.
    pub fn image(&self) -> Image {
        let rows = self.fb.to_rows();
        let n = self.ssaa as usize;
        if n == 1 {
            return Image {
                width: self.fb.width(),
                height: self.fb.height(),
                pixels: rows,
            };
        }
        // The box filter: each pixel the mean of its N × N samples, summed row by row in a
        // fixed order (the same bits for any thread count).
        let (fw, w, h) = (
            self.fb.width() as usize,
            self.fb.width() / n as u32,
            self.fb.height() / n as u32,
        );
        let inv = 1.0 / (n * n) as f32;
        let pixels = (0..h as usize)
            .flat_map(|y| (0..w as usize).map(move |x| (x, y)))
            .map(|(x, y)| {
                let mut sum = glam::Vec3::ZERO;
                for sy in 0..n {
                    let row = &rows[(y * n + sy) * fw + x * n..][..n];
                    for p in row {
                        sum += *p;
                    }
                }
                sum * inv
            })
            .collect();
        Image {
            width: w,
            height: h,
            pixels,
        }
    }

    /// Which pixels some triangle covered in the last frame (a fragment was written at one of
    /// their samples), row-major.
    pub fn coverage(&self) -> Vec<bool> {
        let (fb, n) = (&self.fb, self.ssaa);
        let (w, h) = (fb.width() / n, fb.height() / n);
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| (0..n * n).any(|k| fb.written(x * n + k % n, y * n + k / n)))
            .collect()
    }

    /// The framebuffer (`N` times the image's size under [`RenderOptions::ssaa`]).
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.fb
    }
}

/// Renders one frame of `scene`.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<Image> {
    let mut r = Renderer::new(scene, opts)?;
    r.frame();
    Ok(r.image())
}

/// Renders one frame and returns it with its statistics.
pub fn render_frame(scene: &Scene, opts: &RenderOptions) -> Result<(Image, FrameStats)> {
    let mut r = Renderer::new(scene, opts)?;
    let s = r.frame();
    Ok((r.image(), s))
}
