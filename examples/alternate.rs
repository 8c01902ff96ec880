//! Two threads against one, in one process: renders a mesh with a 1-thread pool and a 2-thread
//! pool in turn, a few frames each, round after round, and prints each round's medians and
//! their ratio. Runs a minute apart (separate processes) see a shared host in different
//! states; rounds a few tens of milliseconds apart mostly see it in the same one, so the
//! median of the rounds' ratios is the scaling with the host's drift filtered out.
//!
//! Columns: each pool's median frame and its vertex, set-up and raster stages (ms), then the
//! round's 1-thread / 2-thread ratio; last, the median of those ratios. The mesh is drawn in
//! the common scene of `benches/peers` at 1920×1080 (defaults: per-vertex, 9 rounds of 5
//! frames). `--only 1|2` runs one pool only (for a profiler); `--discard-depth` renders as the
//! CLI does (`RenderOptions::keep_depth` off); `--json` adds a last line with the same figures
//! as JSON (`median_ratio`, the rounds' `ratios` and their 1- and 2-thread `frame_ms`), which
//! `benches/peers/run.sh` records beside the CLI's separate 1- and 2-thread runs.
//!
//! ```text
//! cargo run --release --example alternate -- MESH.obj [flat|gouraud|phong|auto]
//!     [--rounds R] [--frames F] [--only 1|2] [--discard-depth] [--json]
//! ```

use illume::{FrameStats, Frequency, RenderOptions, Renderer, Scene};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mesh = args
        .next()
        .ok_or("usage: alternate MESH.obj [mode] [--rounds R] [--frames F]")?;
    let (mut mode, mut rounds, mut frames) = (Frequency::Gouraud, 9usize, 5usize);
    let (mut only, mut keep_depth, mut json) = (None, true, false);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--rounds" => rounds = args.next().ok_or("--rounds N")?.parse()?,
            "--frames" => frames = args.next().ok_or("--frames N")?.parse()?,
            "--discard-depth" => keep_depth = false,
            "--json" => json = true,
            "--only" => only = Some(args.next().ok_or("--only 1|2")?.parse::<usize>()?),
            m => mode = m.parse().map_err(|e| format!("{m}: {e}"))?,
        }
    }
    let scene = Scene::load(std::path::Path::new(&mesh))?;
    let opts = RenderOptions {
        width: 1920,
        height: 1080,
        shading: Some(mode),
        keep_depth,
        ..RenderOptions::default()
    };
    let pools = [1, 2].map(|t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .expect("a thread pool")
    });
    let mut renderers = pools
        .iter()
        .map(|p| p.install(|| Renderer::new(&scene, &opts)))
        .collect::<Result<Vec<_>, _>>()?;
    for (p, r) in pools.iter().zip(&mut renderers) {
        p.install(|| r.frames(2, 1));
    }
    let stage = |f: &[FrameStats], g: fn(&FrameStats) -> f64| median(f.iter().map(g).collect());
    let (mut ratios, mut rows) = (Vec::new(), Vec::new());
    println!("round  1t ms (vertex setup raster)   2t ms (vertex setup raster)   1t/2t");
    for k in 0..rounds {
        let mut med = [0.0; 2];
        let mut line = format!("{k:5}");
        for (i, (p, r)) in pools.iter().zip(&mut renderers).enumerate() {
            if only.is_some_and(|t| t != i + 1) {
                med[i] = f64::NAN;
                continue;
            }
            let f = p.install(|| r.timed_frames(0, frames));
            med[i] = stage(&f, |s| s.frame_ms);
            line += &format!(
                "  {:7.2} ({:6.2} {:6.2} {:6.2})",
                med[i],
                stage(&f, |s| s.draw.vertex_ms),
                stage(&f, |s| s.draw.setup_ms),
                stage(&f, |s| s.draw.raster_ms)
            );
        }
        ratios.push(med[0] / med[1]);
        rows.push(med);
        println!("{line}  {:5.2}", med[0] / med[1]);
    }
    let m = median(ratios.clone());
    println!("median ratio {m:.3}");
    if json {
        // NaN (a pool left out with --only) is not JSON: null.
        let num = |x: f64| {
            if x.is_finite() {
                format!("{x:.4}")
            } else {
                "null".into()
            }
        };
        let list = |v: &mut dyn Iterator<Item = f64>| v.map(num).collect::<Vec<_>>().join(",");
        println!(
            "{{\"mesh\":{mesh:?},\"mode\":\"{mode:?}\",\"rounds\":{rounds},\"frames\":{frames},\
             \"keep_depth\":{keep_depth},\"median_ratio\":{},\"ratios\":[{}],\
             \"frame_ms_1t\":[{}],\"frame_ms_2t\":[{}]}}",
            num(m),
            list(&mut ratios.iter().copied()),
            list(&mut rows.iter().map(|r| r[0])),
            list(&mut rows.iter().map(|r| r[1])),
        );
    }
    Ok(())
}
