//! What welding generated normals by position buys: the Utah teapot (no `vn`, its patches
//! repeat their border vertices) shaded per fragment with normals averaged per vertex index
//! (left: every patch border is a seam) and as `Scene::load` welds them by position with a
//! 60° crease angle (right). Writes `welding.png`.
//!
//! ```text
//! cargo run --release --example welding [models/teapot/teapot.obj]
//! ```

use std::sync::Arc;

use glam::Vec3;
use illume::{RenderOptions, Scene};

fn main() -> Result<(), illume::Error> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "models/teapot/teapot.obj".into());
    // Loaded as the CLI loads it: normals welded by position, crease 60°.
    let welded = Scene::load(path.as_ref())?;
    // The same scene with each vertex index's own average of its faces' normals.
    let mut per_index = welded.clone();
    for o in &mut per_index.objects {
        Arc::make_mut(&mut o.mesh).compute_smooth_normals();
    }
    let opts = RenderOptions {
        width: 480,
        height: 360,
        ..Default::default()
    };
    let (a, b) = (
        illume::render(&per_index, &opts)?,
        illume::render(&welded, &opts)?,
    );
    // Side by side, with a 4-pixel white gutter.
    let gutter = 4;
    let mut pixels = Vec::new();
    for y in 0..opts.height {
        pixels.extend((0..opts.width).map(|x| a.get(x, y)));
        pixels.extend(std::iter::repeat_n(Vec3::ONE, gutter));
        pixels.extend((0..opts.width).map(|x| b.get(x, y)));
    }
    let both = illume::Image {
        width: 2 * opts.width + gutter as u32,
        height: opts.height,
        pixels,
    };
    both.save_png("welding.png", false)?;
    println!("wrote welding.png (left: per-index normals, right: welded by position)");
    Ok(())
}
