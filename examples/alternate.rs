//! Two threads against one, in one process: renders a mesh with a 1-thread pool and a 2-thread
//! pool in turn, a few frames each, round after round, and prints each round's medians and
//! their ratio. Runs a minute apart (separate processes) see a shared host in different
//! states; rounds a few tens of milliseconds apart mostly see it in the same one, so the
//! median of the rounds' ratios is the scaling with the host's drift filtered out.
//!
//! Columns: each pool's median frame and its vertex, set-up and raster stages (ms), then the
//! round's 1-thread / 2-thread ratio; last, the median of those ratios. Then where a ratio
//! below 2 went (`illume::DrawStats::busy_ms`, summed over the round's frames):
//! **idle**, the share of the 2-thread pool's time in the parallel phases that a worker spent
//! waiting for the other (tails, wake-ups), and **work**, the workers' time in those phases at
//! 2 threads over the same at 1: above 1.00 the same work ran slower on each thread (caches,
//! memory or a core shared with the other thread or with other guests). The mesh is drawn in
//! the common scene of `benches/peers` at 1920×1080 (defaults: per-vertex, 9 rounds of 5
//! frames).
//!
//! Around every round, a core probe: four register-only multiply–xorshift chains (no memory
//! traffic, as `examples/cores`) on the 1-thread pool, then on both threads of the 2-thread
//! pool at once; 2 · t(1) / t(2) is what a second core offered at that moment, 2.00 when the
//! two virtual CPUs ran on two free physical cores, ~1.0–1.3 when the host put them on one
//! core's two hardware threads or a neighbour took half of one. The last lines add the median
//! ratio over the rounds whose two probes (before and after) both read ≥ 1.90.
//!
//! `--only 1|2` runs one pool only (for a profiler); `--discard-depth` renders as the
//! CLI does (`RenderOptions::keep_depth` off); `--json` adds a last line with the same figures
//! as JSON (`median_ratio`; the rounds' `ratios`, 1- and 2-thread `frame_ms`, core probes,
//! `idle_2t` and `work_2t_over_1t`; `median_ratio_with_two_cores`), which
//! `benches/peers/run.sh` records beside the CLI's separate 1- and 2-thread runs.
//!
//! ```text
//! cargo run --release --example alternate -- MESH.obj [flat|gouraud|phong|auto]
//!     [--rounds R] [--frames F] [--only 1|2] [--discard-depth] [--json]
//! ```

use illume::{FrameStats, Frequency, RenderOptions, Renderer, Scene};
use rayon::ThreadPool;
use std::time::Instant;

#[path = "common/compute.rs"]
mod common;
use common::compute;

/// A round counts as having had two full cores when both its probes read at least this.
const TWO_CORES: f64 = 1.9;

/// What a second core offers now: 2 · the time of [`compute`] on the 1-thread pool over the
/// wall time of the same work on each thread of the 2-thread pool at once (a few ms each).
fn core_probe(pools: &[ThreadPool; 2]) -> f64 {
    const STEPS: u64 = 3_000_000;
    let t = Instant::now();
    let a = pools[0].install(|| compute(STEPS, 1));
    let t1 = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let b = pools[1].broadcast(|c| compute(STEPS, c.index() as u64 + 2));
    let t2 = t.elapsed().as_secs_f64();
    std::hint::black_box((a, b));
    2.0 * t1 / t2
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mesh = args
        .next()
        .ok_or("usage: alternate MESH.obj [mode] [--rounds R] [--frames F]")?;
    let (mut mode, mut rounds, mut frames) = (Frequency::Vertex, 9usize, 5usize);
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
    // Normals averaged over every face around a vertex, as the peers make them.
    let smooth = illume::internals::scene::obj::ObjOptions {
        crease_deg: 180.0,
        ..Default::default()
    };
    let scene = Scene::load_with(std::path::Path::new(&mesh), &smooth)?;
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
    let (mut ratios, mut rows, mut probes) = (Vec::new(), Vec::new(), Vec::new());
    let (mut idles, mut works) = (Vec::new(), Vec::new());
    println!(
        "round  1t ms (vertex setup raster)   2t ms (vertex setup raster)   1t/2t  cores before/after  idle  work"
    );
    for k in 0..rounds {
        let before = core_probe(&pools);
        let mut med = [0.0; 2];
        // Per pool, summed over the round's frames: the workers' time and the wall time in
        // the parallel phases.
        let mut busy = [f64::NAN; 2];
        let mut wall = [f64::NAN; 2];
        let mut line = format!("{k:5}");
        for (i, (p, r)) in pools.iter().zip(&mut renderers).enumerate() {
            if only.is_some_and(|t| t != i + 1) {
                med[i] = f64::NAN;
                continue;
            }
            let f = p.install(|| r.timed_frames(0, frames));
            med[i] = stage(&f, |s| s.frame_ms);
            busy[i] = f.iter().map(|s| s.draw.busy_ms).sum();
            wall[i] = f.iter().map(|s| s.draw.phase_ms).sum();
            line += &format!(
                "  {:7.2} ({:6.2} {:6.2} {:6.2})",
                med[i],
                stage(&f, |s| s.draw.vertex_ms),
                stage(&f, |s| s.draw.setup_ms),
                stage(&f, |s| s.draw.raster_ms)
            );
        }
        let after = core_probe(&pools);
        let idle = 1.0 - busy[1] / (2.0 * wall[1]);
        let work = busy[1] / busy[0];
        ratios.push(med[0] / med[1]);
        rows.push(med);
        probes.push([before, after]);
        idles.push(idle);
        works.push(work);
        println!(
            "{line}  {:5.2}  {before:4.2}/{after:4.2}          {:4.1}% {work:5.2}",
            med[0] / med[1],
            100.0 * idle
        );
    }
    let m = median(ratios.clone());
    println!("median ratio {m:.3}");
    let full: Vec<f64> = ratios
        .iter()
        .zip(&probes)
        .filter(|(_, p)| p.iter().all(|&x| x >= TWO_CORES))
        .map(|(&r, _)| r)
        .collect();
    let n_full = full.len();
    let m_full = if full.is_empty() {
        f64::NAN
    } else {
        median(full)
    };
    println!(
        "median ratio over the {n_full} of {rounds} rounds with both core probes >= {TWO_CORES:.2}: \
         {m_full:.3}"
    );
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
             \"frame_ms_1t\":[{}],\"frame_ms_2t\":[{}],\"core_probe_before\":[{}],\
             \"core_probe_after\":[{}],\"two_cores\":{TWO_CORES},\
             \"rounds_with_two_cores\":{n_full},\"median_ratio_with_two_cores\":{},\
             \"idle_2t\":[{}],\"work_2t_over_1t\":[{}]}}",
            num(m),
            list(&mut ratios.iter().copied()),
            list(&mut rows.iter().map(|r| r[0])),
            list(&mut rows.iter().map(|r| r[1])),
            list(&mut probes.iter().map(|p| p[0])),
            list(&mut probes.iter().map(|p| p[1])),
            num(m_full),
            list(&mut idles.iter().copied()),
            list(&mut works.iter().copied()),
        );
    }
    Ok(())
}
