//! The sweep end to end on a small plan: every cell measured, outputs written, and the
//! reference agreeing with per-fragment shading where geometry is exact.

use illume::internals::sweep::{self, BuiltIn, Plan};
use illume::Frequency;

use crate::common::Scratch;

#[test]
fn small_sweep_writes_every_cell_and_chart() {
    let mut plan = Plan::new(true);
    plan.scenes = vec![BuiltIn::Spot, BuiltIn::Highlight];
    plan.resolutions = vec![64];
    let mut seen = 0;
    let cells = sweep::run(&plan, |done, total, _| {
        seen = done;
        assert!(done <= total);
    })
    .unwrap();
    assert_eq!(cells.len(), plan.cells());
    assert_eq!(seen, cells.len());
    let t = Scratch::new("sweep");
    let out = t.path();
    let charts = sweep::write(&cells, out).unwrap();
    assert_eq!(charts.len(), 4, "an SVG and a PNG per scene");
    for f in ["sweep.csv", "sweep.json"] {
        assert!(out.join(f).metadata().unwrap().len() > 100);
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), cells.len() + 1);
    // The plane is exact at any tessellation, so per-fragment shading matches the reference
    // up to the cone's hard edge: RMSE under 1e-2 at every level.
    for c in cells
        .iter()
        .filter(|c| c.scene == "spot" && c.frequency == "phong")
    {
        assert!(c.error.rmse < 1e-2, "{c:?}");
    }
    // On the sphere every frequency converges with tessellation.
    for f in [Frequency::Vertex, Frequency::Fragment] {
        let e: Vec<f64> = cells
            .iter()
            .filter(|c| c.scene == "highlight" && c.frequency == f.name())
            .map(|c| c.error.rmse)
            .collect();
        assert!(e.last().unwrap() < &(e[0] / 4.0), "{f:?}: {e:?}");
    }
    // The Pareto front is non-empty and sorted by time.
    let all: Vec<&sweep::Cell> = cells.iter().filter(|c| c.scene == "highlight").collect();
    let front = sweep::pareto(&all);
    assert!(!front.is_empty());
    assert!(front
        .windows(2)
        .all(|w| w[0].median_ms <= w[1].median_ms && w[0].error.rmse >= w[1].error.rmse));
}

/// `Plan::images` keeps every cell's image and the reference as float EXR: each file holds
/// exactly the linear values of that cell's render (bit for bit, from a fresh render of the
/// same scene and options) and of the analytic reference.
#[test]
fn kept_images_hold_the_float_values() {
    let t = Scratch::new("sweep-images");
    let mut plan = Plan::new(true);
    plan.scenes = vec![BuiltIn::Highlight];
    plan.resolutions = vec![32];
    plan.frequencies = vec![Frequency::Vertex, Frequency::Fragment];
    plan.images = Some(t.path().join("images"));
    let cells = sweep::run(&plan, |_, _, _| {}).unwrap();
    let dir = t.path().join("images");
    let load = |name: &str| {
        let (img, float) = illume::Image::load(dir.join(name)).unwrap();
        assert!(float, "{name}");
        img
    };
    let level0 = BuiltIn::Highlight.levels(true)[0];
    let (scene, surfaces) = BuiltIn::Highlight.build(level0);
    let reference = illume::reference::render(&scene, &surfaces, 32, 32);
    assert_eq!(
        load("highlight-32-reference.exr").pixels,
        reference.image.pixels
    );
    for c in &cells {
        let name = c.image.as_deref().expect("kept");
        assert_eq!(
            name,
            format!("highlight-32-{}-{}.exr", c.level, c.frequency)
        );
        let (scene, _) = BuiltIn::Highlight.build(c.level);
        let opts = illume::RenderOptions {
            width: 32,
            height: 32,
            shading: Some(c.frequency.parse().unwrap()),
            max_error: plan.max_error,
            ..Default::default()
        };
        let mut r = illume::Renderer::new(&scene, &opts).unwrap();
        r.frame();
        assert_eq!(load(name).pixels, r.image().pixels, "{name}");
    }
    // Without the option nothing is kept.
    plan.images = None;
    assert!(sweep::run(&plan, |_, _, _| {})
        .unwrap()
        .iter()
        .all(|c| c.image.is_none()));
}
