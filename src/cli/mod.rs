//! The `illume` command line.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use illume::brdf::ModelKind;
use illume::Renderer;
use illume::{Frequency, RenderOptions, Scene};

/// illume — a CPU software rasterizer for the classic illumination models.
#[derive(Parser, Debug)]
#[command(
    name = "illume",
    version,
    about,
    long_about = None,
    after_help = "Environment: ILLUME_SIMD=baseline runs the portable SIMD code (SSE2 on x86-64) instead of the \
                  AVX2 code chosen at run time on CPUs that have it (compiled with AVX-512VL on CPUs that have \
                  AVX-512); ILLUME_SIMD=avx2 stops at AVX2. The pixels are the same, only the speed differs."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render an OBJ mesh (in the peers' common scene), a TOML scene file, or the built-in
    /// showcase to a PNG.
    Render(RenderArgs),
    /// Reproduce the lecture's figures (Foley et al. 16.3, 16.4, 16.10, 16.14, 16.15, 16.44)
    /// as labelled PNG sheets plus an index.html.
    Figures(FiguresArgs),
    /// Time every shading frequency against the analytic reference: scenes × tessellation ×
    /// frequency × resolution → sweep.csv, sweep.json and speed-vs-error charts (SVG, PNG).
    Sweep(SweepArgs),
    /// Print the error metrics of A against B, two images of the same size. PNG/JPEG (8-bit
    /// values read as sRGB): RMSE, max, PSNR linear/sRGB, fraction off by > 1/255 on clamped
    /// values. When either is EXR or HDR: RMSE, max, relative RMSE and peak PSNR of the float
    /// values, unclamped.
    Compare(CompareArgs),
}

/// Arguments of `illume sweep`.
#[derive(Args, Debug)]
struct SweepArgs {
    /// Built-in scene to sweep (repeatable): highlight, spot, copper, area. Default: all.
    #[arg(long = "scene")]
    scenes: Vec<String>,
    /// Fewer tessellation levels and repeats, one resolution (256²): well under a minute.
    #[arg(long)]
    quick: bool,
    /// Square resolutions to sweep (repeatable), e.g. --resolution 512. Default: 256, 512,
    /// 1024 (quick: 256).
    #[arg(long = "resolution")]
    resolutions: Vec<u32>,
    /// Error budget of the auto frequency, in 1/255 units.
    #[arg(long, default_value_t = 2.0)]
    max_error: f32,
    /// Output folder.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
    /// Also keep every cell's image and each scene's reference as linear float OpenEXR in
    /// OUT/images (unclamped; `illume compare` reads them).
    #[arg(long)]
    images: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
}

/// Arguments of `illume compare`.
#[derive(Args, Debug)]
struct CompareArgs {
    /// First image.
    a: PathBuf,
    /// Second image (the reference).
    b: PathBuf,
}

/// Arguments of `illume figures`.
#[derive(Args, Debug)]
struct FiguresArgs {
    /// Output folder (created if missing).
    #[arg(long, default_value = "figures")]
    out: PathBuf,
    /// Only this figure, e.g. 16.15.
    #[arg(long)]
    only: Option<String>,
    /// Panel edge in pixels (16..=1024).
    #[arg(long, default_value_t = 160)]
    panel: u32,
    /// sRGB-encode the sheets (default: linear values, unencoded, as the book's photographs of
    /// frame buffers show them).
    #[arg(long)]
    srgb: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
}

/// Arguments of `illume render`.
#[derive(Args, Debug)]
struct RenderArgs {
    /// An `.obj` mesh (rendered in the common scene: camera fitted to its bounding sphere,
    /// one white directional light), a `.gltf`/`.glb` scene (its first camera and its
    /// KHR_lights_punctual lights where it has them, else the common ones) or a `.toml` scene
    /// file. Without it, the built-in showcase.
    input: Option<PathBuf>,
    /// Output file: .png (8-bit sRGB, after --exposure and --tonemap), or .exr (OpenEXR,
    /// 32-bit float) or .hdr (Radiance RGBE) with the renderer's linear values, unclamped and
    /// untouched by --exposure and --tonemap.
    #[arg(short, long, default_value = "illume.png")]
    output: PathBuf,
    /// Exposure in stops for the PNG: +1 doubles every linear value before the tone map.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
    /// Tone map for the PNG after the exposure: none (clamp at 1, as the textbook figures),
    /// reinhard (c/(1+c)) or aces (Narkowicz's filmic fit).
    #[arg(long, default_value = "none")]
    tonemap: illume::ToneMap,
    /// Crease angle in degrees of the normals generated for OBJ meshes without `vn`:
    /// vertices at one position share a normal, averaged over the faces within this angle
    /// of each other (180: smooth everywhere; 0: faceted). Scene files may set their own.
    #[arg(long, default_value_t = 60.0)]
    crease: f32,
    /// Image size as WIDTHxHEIGHT (default: the scene's size, else 800x600).
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Supersampling: N×N samples per pixel (1 to 8), each shaded, averaged in linear light
    /// (box filter). Costs about N² times the shading and memory.
    #[arg(long, default_value_t = 1)]
    ssaa: u32,
    /// Shading frequency for every object: flat or face (per face), gouraud or vertex (per
    /// vertex), phong or fragment (per fragment), auto (per vertex or per fragment, triangle
    /// by triangle, within --max-error). Default: as the scene says (phong for OBJ files).
    #[arg(long)]
    shading: Option<Frequency>,
    /// Reflection model for every lit material: phong, blinn-phong or cook-torrance
    /// (exponent n and Beckmann roughness m converted by n = 2/m² − 2). Default: as the scene says.
    #[arg(long)]
    reflection: Option<ModelKind>,
    /// Error budget of --shading auto, per channel, in 1/255 units of clamped linear values.
    #[arg(long, default_value_t = 2.0)]
    max_error: f32,
    /// Worker threads (default: one per core). Pixels are identical for any count.
    #[arg(long)]
    threads: Option<usize>,
    /// Write linear RGB values unencoded instead of sRGB.
    #[arg(long)]
    linear: bool,
    /// Render this many timed frames after two warm-up frames (for --stats).
    #[arg(long, default_value_t = 1)]
    frames: usize,
    /// Print one JSON line: median and fastest frame time, the median frame's stage
    /// breakdown (and `phase_ms` / `busy_ms`: the wall time of its parallel phases and the
    /// workers' time in them, summed over the threads), the counters (triangles, fragments,
    /// pixels shaded), the peak RSS before the PNG encode, and every timed frame's time in
    /// render order (`frames_ms`).
    #[arg(long)]
    stats: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("bad number {v:?} in size {s:?}"))
    };
    Ok((p(w)?, p(h)?))
}

/// Runs the command line; the error is printed by `main`.
pub fn run() -> Result<(), String> {
    // Hardening: usage errors (bad --size syntax, a missing value, an unknown flag) end like
    // every other error — one line, exit code 1 — instead of clap's several lines of usage
    // and tips with exit code 2. --help, --version and a bare `illume` still print as clap does.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() || e.kind() == DisplayHelpOnMissing => e.exit(),
        Err(e) => {
            let text = e.render().to_string();
            let first = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments");
            return Err(first.trim_start_matches("error: ").to_string());
        }
    };
    match cli.command {
        Command::Render(a) => render(a),
        Command::Figures(a) => figures(a),
        Command::Sweep(a) => sweep(a),
        Command::Compare(a) => compare(a),
    }
}

/// Most worker threads `--threads` accepts.
const MAX_THREADS: usize = 1024;

use clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand as DisplayHelpOnMissing;

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let n = threads.unwrap_or(0);
    // Hardening: `--threads 100000` spent minutes spawning threads before failing or
    // rendering; refuse it at once.
    if n > MAX_THREADS {
        return Err(format!("--threads: at most {MAX_THREADS}, got {n}"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| format!("cannot start {n} threads: {e}"))
}

fn render(a: RenderArgs) -> Result<(), String> {
    pool(a.threads)?.install(|| render_in_pool(&a))
}

fn sweep(a: SweepArgs) -> Result<(), String> {
    use illume::internals::sweep::{BuiltIn, Plan};
    let mut plan = Plan::new(a.quick);
    if !a.scenes.is_empty() {
        plan.scenes = a
            .scenes
            .iter()
            .map(|s| {
                BuiltIn::from_name(s).ok_or_else(|| {
                    format!("unknown sweep scene {s:?} (highlight, spot, copper, area)")
                })
            })
            .collect::<Result<_, _>>()?;
    }
    if !a.resolutions.is_empty() {
        for &r in &a.resolutions {
            illume::internals::pipeline::check_size(r, r).map_err(|e| e.to_string())?;
        }
        plan.resolutions = a.resolutions.clone();
    }
    plan.max_error = a.max_error / 255.0;
    plan.images = a.images.then(|| a.out.join("images"));
    let bar = indicatif::ProgressBar::new(plan.cells() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cells, {elapsed} {msg}")
            .map_err(|e| e.to_string())?,
    );
    let t = illume::internals::Instant::now();
    let cells = pool(a.threads)?
        .install(|| {
            illume::internals::sweep::run(&plan, |_, _, c| {
                bar.set_message(format!("{} {} {}", c.scene, c.tessellation, c.frequency));
                bar.inc(1);
            })
        })
        .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let charts = illume::internals::sweep::write(&cells, &a.out).map_err(|e| e.to_string())?;
    println!(
        "{:<10} {:>10} {:>8} {:>5} {:>10} {:>11} {:>9} {:>8}",
        "scene", "tess", "freq", "res", "ms", "rmse", "psnr_srgb", ">1/255"
    );
    for c in &cells {
        println!(
            "{:<10} {:>10} {:>8} {:>5} {:>10.3} {:>11.3e} {:>9.2} {:>7.2}%",
            c.scene,
            c.tessellation,
            c.frequency,
            c.resolution,
            c.median_ms,
            c.error.rmse,
            c.error.psnr_srgb,
            100.0 * c.error.frac_over_1_255
        );
    }
    println!(
        "{} cells in {:.1} s → {}, {}, {} charts",
        cells.len(),
        t.elapsed().as_secs_f64(),
        a.out.join("sweep.csv").display(),
        a.out.join("sweep.json").display(),
        charts.len()
    );
    Ok(())
}

fn compare(a: CompareArgs) -> Result<(), String> {
    let load = |p: &PathBuf| illume::Image::load(p).map_err(|e| e.to_string());
    let ((x, fx), (y, fy)) = (load(&a.a)?, load(&a.b)?);
    if (x.width, x.height) != (y.width, y.height) {
        return Err(format!(
            "sizes differ: {}x{} against {}x{}",
            x.width, x.height, y.width, y.height
        ));
    }
    if fx || fy {
        let s = illume::internals::metrics::compare_float(&x, &y);
        println!(
            "pixels {}  rmse {:.6e}  max_abs {:.6e}  relative_rmse {:.6e}  psnr_peak {:.2} dB (float values, unclamped)",
            s.pixels, s.rmse, s.max_abs, s.relative_rmse, s.psnr_peak
        );
        return Ok(());
    }
    let s = illume::internals::metrics::compare(&x, &y, None, None);
    println!(
        "pixels {}  rmse {:.6}  max_abs {:.6}  psnr_linear {:.2} dB  psnr_srgb {:.2} dB  off_by_more_than_1/255 {:.4}%",
        s.pixels,
        s.rmse,
        s.max_abs,
        s.psnr_linear,
        s.psnr_srgb,
        100.0 * s.frac_over_1_255
    );
    Ok(())
}

fn figures(a: FiguresArgs) -> Result<(), String> {
    let t = illume::internals::Instant::now();
    let written = pool(a.threads)?
        .install(|| illume::internals::figures::write(&a.out, a.only.as_deref(), a.panel, !a.srgb))
        .map_err(|e| e.to_string())?;
    for w in &written {
        println!("{} ({}x{})", w.path.display(), w.size.0, w.size.1);
    }
    println!(
        "{} (index) — {} figure(s) in {:.2} s",
        a.out.join("index.html").display(),
        written.len(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}

fn render_in_pool(a: &RenderArgs) -> Result<(), String> {
    if a.frames == 0 {
        return Err("--frames must be at least 1".into());
    }
    if !(0.0..=180.0).contains(&a.crease) {
        return Err(format!(
            "--crease: must be in 0..=180 degrees, got {}",
            a.crease
        ));
    }
    if !a.exposure.is_finite() || a.exposure.abs() > 64.0 {
        return Err(format!(
            "--exposure: must be within ±64 stops, got {}",
            a.exposure
        ));
    }
    let float = illume::internals::output::FloatFormat::of(&a.output);
    let exposure = illume::Exposure {
        ev: a.exposure,
        tone: a.tonemap,
    };
    let obj = illume::internals::scene::obj::ObjOptions {
        crease_deg: a.crease,
        ..Default::default()
    };
    let scene = match &a.input {
        Some(p) => Scene::load_with(p, &obj).map_err(|e| e.to_string())?,
        None => Scene::showcase(),
    };
    let (width, height) = a.size.or(scene.size).unwrap_or((800, 600));
    let opts = RenderOptions {
        width,
        height,
        shading: a.shading,
        reflection: a.reflection,
        max_error: a.max_error / 255.0,
        // Only the colour is written out.
        keep_depth: false,
        ssaa: a.ssaa,
    };
    let mut r = Renderer::new(&scene, &opts).map_err(|e| e.to_string())?;
    let warmup = if a.frames > 1 || a.stats { 2 } else { 0 };
    let frames = r.frames(warmup, a.frames);
    let peak_rss_kb = peak_rss_kb();
    let t = illume::internals::Instant::now();
    let bytes = match float {
        Some(format) => r.image().encode_float(format, &a.output),
        None => {
            let rgb = if exposure.is_identity() && a.ssaa == 1 {
                r.framebuffer().to_rgb8(a.linear)
            } else {
                r.image().exposed(&exposure).to_rgb8(a.linear)
            };
            illume::internals::output::encode_png(width, height, &rgb, &a.output)
        }
    }
    .map_err(|e| e.to_string())?;
    let encode_ms = t.elapsed().as_secs_f64() * 1e3;
    illume::internals::output::write_atomic(&a.output, &bytes).map_err(|e| e.to_string())?;
    if a.stats {
        let threads = rayon::current_num_threads();
        let line = serde_json_line(&frames, encode_ms, peak_rss_kb, threads, a, width, height);
        println!("{line}");
    }
    Ok(())
}

/// The process's peak resident set so far (`VmHWM`, Linux), read before the image is
/// encoded: the memory the scene and its frames needed.
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn serde_json_line(
    frames: &[illume::FrameStats],
    encode_ms: f64,
    peak_rss_kb: Option<u64>,
    threads: usize,
    a: &RenderArgs,
    width: u32,
    height: u32,
) -> String {
    // Every frame's time in render order (`frames` is), then sorted by frame time for the
    // median frame's numbers and the fastest time.
    let times: Vec<String> = frames
        .iter()
        .map(|f| format!("{:.3}", f.frame_ms))
        .collect();
    let sorted = illume::FrameStats::sorted_by_time(frames);
    let (s, fastest_ms) = (&sorted[frames.len() / 2], sorted[0].frame_ms);
    let d = &s.draw;
    format!(
        concat!(
            "{{\"input\":{:?},\"size\":[{},{}],\"shading\":{:?},\"threads\":{},\"frames\":{},",
            "\"median_frame_ms\":{:.3},\"min_frame_ms\":{:.3},\"clear_ms\":{:.3},\"vertex_ms\":{:.3},\"clip_setup_ms\":{:.3},",
            "\"bin_ms\":{:.3},\"raster_shade_ms\":{:.3},\"phase_ms\":{:.3},\"busy_ms\":{:.3},\"encode_ms\":{:.3},",
            "\"triangles_in\":{},\"culled\":{},\"cluster_culled\":{},\"clipped\":{},\"fragments_shaded\":{},",
            "\"pixels_shaded\":{},\"peak_rss_kb\":{},\"frames_ms\":[{}]}}"
        ),
        a.input
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "showcase".into()),
        width,
        height,
        a.shading.map(|f| f.name()).unwrap_or("scene"),
        threads,
        a.frames,
        s.frame_ms,
        fastest_ms,
        s.clear_ms,
        d.vertex_ms,
        d.setup_ms,
        d.bin_ms,
        d.raster_ms,
        d.phase_ms,
        d.busy_ms,
        encode_ms,
        d.triangles_in,
        d.culled,
        d.cluster_culled,
        d.clipped,
        d.fragments_shaded,
        d.pixels_shaded,
        peak_rss_kb.map_or("null".into(), |k| k.to_string()),
        times.join(",")
    )
}
