//! How frame time grows with triangle count and with pixel count: renders the common scene
//! (UV spheres, 45° camera fitted to the bounding sphere, one directional light, back faces
//! culled) per vertex and per fragment at 1 and 2 threads, prints a table, writes
//! `scaling.csv` and two charts (`scaling-triangles.svg|png`, `scaling-pixels.svg|png`) with the
//! least-squares line of each series: fixed cost, marginal cost per triangle or pixel, R²
//! (1 = frame time exactly linear in the work).
//!
//! ```text
//! cargo run --release --example scaling -- [--out DIR] [--frames N] [--quick]
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;

use illume::primitives::uv_sphere;
use illume::{Frequency, Material, Object, RenderOptions, Renderer, Scene};
use plotters::prelude::*;

struct Row {
    sweep: &'static str,
    stacks: u32,
    triangles: usize,
    width: u32,
    height: u32,
    mode: Frequency,
    threads: usize,
    ms: f64,
    fragments: u64,
}

fn median_ms(scene: &Scene, w: u32, h: u32, mode: Frequency, frames: usize) -> (f64, u64) {
    let opts = RenderOptions {
        width: w,
        height: h,
        shading: Some(mode),
        ..RenderOptions::default()
    };
    let mut r = Renderer::new(scene, &opts).expect("valid scene");
    let s = r.median_frame(2, frames);
    (s.frame_ms, s.draw.pixels_shaded)
}

/// Least-squares line ms = a + b·x and its coefficient of determination R².
fn linear_fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let ss_res: f64 = points.iter().map(|(x, y)| (y - a - b * x).powi(2)).sum();
    let ss_tot: f64 = points.iter().map(|(_, y)| (y - my).powi(2)).sum();
    (a, b, 1.0 - ss_res / ss_tot)
}

/// Draws the chart as `<stem>.svg` and `<stem>.png`; returns the series notes.
fn chart(
    rows: &[Row],
    sweep: &str,
    x_of: fn(&Row) -> f64,
    x_label: &str,
    stem: &std::path::Path,
) -> Result<Vec<String>, Box<dyn std::error::Error>> {
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    chart_on(
        SVGBackend::new(&svg, (760, 480)).into_drawing_area(),
        rows,
        sweep,
        x_of,
        x_label,
    )?;
    // plotters' bitmap backend without its image-crate feature: draw into RGB bytes.
    let mut buf = vec![0u8; 760 * 480 * 3];
    let notes = chart_on(
        BitMapBackend::with_buffer(&mut buf, (760, 480)).into_drawing_area(),
        rows,
        sweep,
        x_of,
        x_label,
    )?;
    let bytes = illume::internals::output::encode_png(760, 480, &buf, &png)?;
    illume::internals::output::write_atomic(&png, &bytes)?;
    Ok(notes)
}

fn chart_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    rows: &[Row],
    sweep: &str,
    x_of: fn(&Row) -> f64,
    x_label: &str,
) -> Result<Vec<String>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let sel: Vec<&Row> = rows.iter().filter(|r| r.sweep == sweep).collect();
    let (xmin, xmax) = sel.iter().fold((f64::MAX, 0f64), |(a, b), r| {
        (a.min(x_of(r)), b.max(x_of(r)))
    });
    let (ymin, ymax) = sel
        .iter()
        .fold((f64::MAX, 0f64), |(a, b), r| (a.min(r.ms), b.max(r.ms)));
    root.fill(&WHITE)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("illume frame time vs {x_label}"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..xmax * 1.05, 0.0..ymax * 1.1)?;
    let _ = (xmin, ymin);
    c.configure_mesh()
        .x_label_formatter(&|x| {
            if *x >= 1e6 {
                format!("{:.1}M", x / 1e6)
            } else {
                format!("{:.0}k", x / 1e3)
            }
        })
        .y_label_formatter(&|y| format!("{y:.0}"))
        .x_desc(x_label)
        .y_desc("median frame ms")
        .draw()?;
    let mut notes = Vec::new();
    let series = [
        (Frequency::Vertex, 1, RGBColor(31, 119, 180)),
        (Frequency::Vertex, 2, RGBColor(120, 180, 230)),
        (Frequency::Fragment, 1, RGBColor(214, 39, 40)),
        (Frequency::Fragment, 2, RGBColor(240, 140, 140)),
    ];
    for (mode, threads, col) in series {
        let pts: Vec<(f64, f64)> = sel
            .iter()
            .filter(|r| r.mode == mode && r.threads == threads)
            .map(|r| (x_of(r), r.ms))
            .collect();
        if pts.len() < 2 {
            continue;
        }
        let (a, b, r2) = linear_fit(&pts);
        let per = if sweep == "pixels" { "px" } else { "tri" };
        let name = format!(
            "{} {} thr: {a:.2} ms + {:.2} ns/{per}, R² {r2:.4}",
            mode.name(),
            threads,
            b * 1e6
        );
        notes.push(name.clone());
        let x_end = xmax * 1.05;
        c.draw_series(DashedLineSeries::new(
            vec![(0.0, a), (x_end, a + b * x_end)],
            6,
            4,
            col.stroke_width(1),
        ))?;
        c.draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, col.filled()));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(notes)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = PathBuf::from(".");
    let mut frames = 7;
    let mut quick = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a folder")?),
            "--frames" => frames = args.next().ok_or("--frames needs a number")?.parse()?,
            "--quick" => quick = true,
            "-h" | "--help" => {
                println!("scaling [--out DIR] [--frames N] [--quick]");
                return Ok(());
            }
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    illume::internals::sweep::chart::register_font();
    let tess: &[u32] = if quick {
        &[16, 64, 256]
    } else {
        &[16, 32, 64, 128, 256, 512, 1024]
    };
    let sizes: &[(u32, u32)] = if quick {
        &[(480, 270), (1920, 1080)]
    } else {
        &[
            (480, 270),
            (960, 540),
            (1280, 720),
            (1920, 1080),
            (2560, 1440),
            (3840, 2160),
        ]
    };
    let scene_of = |stacks: u32| {
        let mesh = uv_sphere(stacks, 2 * stacks);
        let tris = mesh.indices.len();
        let obj = Object::new("sphere", mesh, Material::default());
        (
            Scene::around(vec![obj]).expect("a sphere has vertices"),
            tris,
        )
    };
    let mut rows = Vec::new();
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        for &stacks in tess {
            let (scene, tris) = scene_of(stacks);
            for mode in [Frequency::Vertex, Frequency::Fragment] {
                let (ms, fragments) = pool.install(|| median_ms(&scene, 1920, 1080, mode, frames));
                eprintln!(
                    "triangles {tris:>9} {:<7} {threads} thr {ms:8.2} ms",
                    mode.name()
                );
                rows.push(Row {
                    sweep: "triangles",
                    stacks,
                    triangles: tris,
                    width: 1920,
                    height: 1080,
                    mode,
                    threads,
                    ms,
                    fragments,
                });
            }
        }
        let stacks = 256;
        let (scene, tris) = scene_of(stacks);
        for &(w, h) in sizes {
            for mode in [Frequency::Vertex, Frequency::Fragment] {
                let (ms, fragments) = pool.install(|| median_ms(&scene, w, h, mode, frames));
                eprintln!(
                    "pixels {:>10} {:<7} {threads} thr {ms:8.2} ms",
                    w * h,
                    mode.name()
                );
                rows.push(Row {
                    sweep: "pixels",
                    stacks,
                    triangles: tris,
                    width: w,
                    height: h,
                    mode,
                    threads,
                    ms,
                    fragments,
                });
            }
        }
    }
    let mut csv = String::from(
        "sweep,stacks,triangles,width,height,pixels,mode,threads,median_ms,pixels_shaded\n",
    );
    for r in &rows {
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{:.3},{}",
            r.sweep,
            r.stacks,
            r.triangles,
            r.width,
            r.height,
            r.width * r.height,
            r.mode.name(),
            r.threads,
            r.ms,
            r.fragments
        )?;
    }
    std::fs::write(out.join("scaling.csv"), csv)?;
    let a = chart(
        &rows,
        "triangles",
        |r| r.triangles as f64,
        "triangles (UV sphere, 1920x1080)",
        &out.join("scaling-triangles"),
    )?;
    let pixel_tris = rows
        .iter()
        .find(|r| r.sweep == "pixels")
        .map_or(0, |r| r.triangles);
    let b = chart(
        &rows,
        "pixels",
        |r| (r.width * r.height) as f64,
        &format!("pixels ({pixel_tris}-triangle sphere)"),
        &out.join("scaling-pixels"),
    )?;
    println!("triangles: {}", a.join("; "));
    println!("pixels: {}", b.join("; "));
    println!("wrote {}", out.display());
    Ok(())
}
