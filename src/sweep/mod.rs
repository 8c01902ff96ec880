//! `illume sweep`: scenes × tessellation × shading frequency × resolution, each cell timed
//! (median frame time after a warm-up, rendering only) and compared with the analytic
//! reference ([`crate::reference`]) using [`crate::metrics`]. Writes CSV, JSON and one
//! speed-against-error chart per scene and resolution ([`chart`]).

pub mod chart;
pub mod scenes;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::metrics::{compare, ErrorStats};
use crate::render::{RenderOptions, Renderer};
use crate::scene::Frequency;
pub use scenes::BuiltIn;

/// What to sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Scenes.
    pub scenes: Vec<BuiltIn>,
    /// Square image sizes.
    pub resolutions: Vec<u32>,
    /// Frequencies (the three fixed ones and `auto`).
    pub frequencies: Vec<Frequency>,
    /// `--quick`: fewer levels and repeats, to finish in well under a minute on 2 cores.
    pub quick: bool,
    /// Error budget of `auto`.
    pub max_error: f32,
    /// Where to keep every cell's image and each reference as linear float OpenEXR
    /// (`{scene}-{res}-{level}-{freq}.exr`, `{scene}-{res}-reference.exr`); `None` keeps none.
    pub images: Option<PathBuf>,
}

impl Plan {
    /// Every built-in scene, every frequency; quick: 256², else 256², 512² and 1024².
    pub fn new(quick: bool) -> Plan {
        Plan {
            scenes: BuiltIn::ALL.to_vec(),
            resolutions: if quick {
                vec![256]
            } else {
                vec![256, 512, 1024]
            },
            frequencies: vec![
                Frequency::Face,
                Frequency::Vertex,
                Frequency::Fragment,
                Frequency::Auto,
            ],
            quick,
            max_error: crate::shading::DEFAULT_BUDGET,
            images: None,
        }
    }

    /// (warm-up, timed) frames per cell.
    pub fn repeats(&self) -> (usize, usize) {
        if self.quick {
            (2, 3)
        } else {
            (2, 7)
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.scenes
            .iter()
            .map(|s| s.levels(self.quick).len())
            .sum::<usize>()
            * self.resolutions.len()
            * self.frequencies.len()
    }
}

/// One measured cell.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// Scene name.
    pub scene: String,
    /// Tessellation level.
    pub level: u32,
    /// Its label, e.g. "64×128".
    pub tessellation: String,
    /// Triangles drawn.
    pub triangles: usize,
    /// Frequency name.
    pub frequency: String,
    /// Image edge (square).
    pub resolution: u32,
    /// Median frame time over the timed frames, milliseconds.
    pub median_ms: f64,
    /// Fragments shaded in one frame.
    pub fragments: u64,
    /// Errors against the analytic reference.
    pub error: ErrorStats,
    /// The file of the kept image in [`Plan::images`], if kept.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub image: Option<String>,
}

/// Runs the plan; `progress` is called after each cell with (done, total).
pub fn run(plan: &Plan, mut progress: impl FnMut(usize, usize, &Cell)) -> Result<Vec<Cell>> {
    let total = plan.cells();
    let (warm, timed) = plan.repeats();
    let mut cells = Vec::with_capacity(total);
    if let Some(dir) = &plan.images {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            path: dir.clone(),
            source,
        })?;
    }
    // Writes `img` as `name` into the image folder; its name, or `None` without one.
    let keep = |name: String, img: &crate::output::Image| -> Result<Option<String>> {
        let Some(dir) = &plan.images else {
            return Ok(None);
        };
        img.save_float(dir.join(&name))?;
        Ok(Some(name))
    };
    for &scene_id in &plan.scenes {
        for &res in &plan.resolutions {
            let mut reference = None;
            for level in scene_id.levels(plan.quick) {
                let (scene, surfaces) = scene_id.build(level);
                if reference.is_none() {
                    let r = crate::reference::render(&scene, &surfaces, res, res);
                    keep(format!("{}-{res}-reference.exr", scene_id.name()), &r.image)?;
                    reference = Some(r);
                }
                let r = reference.as_ref().expect("just set");
                for &f in &plan.frequencies {
                    let opts = RenderOptions {
                        width: res,
                        height: res,
                        shading: Some(f),
                        max_error: plan.max_error,
                        ..Default::default()
                    };
                    let mut renderer = Renderer::new(&scene, &opts)?;
                    let median = renderer.median_frame(warm, timed);
                    let img = renderer.image();
                    let cov = renderer.coverage();
                    let cell = Cell {
                        scene: scene_id.name().into(),
                        level,
                        tessellation: scene_id.level_label(level),
                        triangles: scene.objects.iter().map(|o| o.mesh.triangle_count()).sum(),
                        frequency: f.name().into(),
                        resolution: res,
                        median_ms: median.frame_ms,
                        fragments: median.draw.fragments_shaded,
                        error: compare(&img, &r.image, Some(&cov), Some(&r.coverage)),
                        image: keep(
                            format!("{}-{res}-{level}-{}.exr", scene_id.name(), f.name()),
                            &img,
                        )?,
                    };
                    cells.push(cell);
                    progress(cells.len(), total, cells.last().expect("just pushed"));
                }
            }
        }
    }
    Ok(cells)
}

/// Points that no other point beats in both time and error (lower is better in both).
pub fn pareto<'a>(cells: &[&'a Cell]) -> Vec<&'a Cell> {
    let mut front: Vec<&Cell> = cells
        .iter()
        .copied()
        .filter(|c| {
            !cells.iter().any(|o| {
                o.median_ms <= c.median_ms
                    && o.error.rmse <= c.error.rmse
                    && (o.median_ms < c.median_ms || o.error.rmse < c.error.rmse)
            })
        })
        .collect();
    front.sort_by(|a, b| a.median_ms.total_cmp(&b.median_ms));
    front
}

/// Writes `sweep.csv`, `sweep.json` and the charts into `out`; returns the chart paths.
pub fn write(cells: &[Cell], out: &Path) -> Result<Vec<PathBuf>> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let mut csv = String::from(
        "scene,tessellation,level,triangles,frequency,resolution,median_ms,fragments,rmse,max_abs,psnr_linear,psnr_srgb,frac_over_1_255,coverage_mismatch,pixels\n",
    );
    for c in cells {
        let e = &c.error;
        csv.push_str(&format!(
            "{},{},{},{},{},{},{:.4},{},{:.6e},{:.6e},{:.3},{:.3},{:.6},{},{}\n",
            c.scene,
            c.tessellation,
            c.level,
            c.triangles,
            c.frequency,
            c.resolution,
            c.median_ms,
            c.fragments,
            e.rmse,
            e.max_abs,
            e.psnr_linear,
            e.psnr_srgb,
            e.frac_over_1_255,
            e.coverage_mismatch,
            e.pixels
        ));
    }
    crate::output::write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    let json = serde_json::to_string_pretty(cells).map_err(|e| Error::Encode {
        path: out.join("sweep.json"),
        message: e.to_string(),
    })?;
    crate::output::write_atomic(&out.join("sweep.json"), json.as_bytes())?;
    let mut charts = Vec::new();
    let mut keys: Vec<(String, u32)> = cells
        .iter()
        .map(|c| (c.scene.clone(), c.resolution))
        .collect();
    keys.dedup();
    for (scene, res) in keys {
        let subset: Vec<&Cell> = cells
            .iter()
            .filter(|c| c.scene == scene && c.resolution == res)
            .collect();
        charts.extend(chart::draw(&subset, &scene, res, out)?);
    }
    Ok(charts)
}
