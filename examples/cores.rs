//! What a second thread can gain on this machine, independent of illume: the ceiling for
//! illume's 2-thread / 1-thread ratio.
//!
//! Two workloads, each run on one thread and then on two threads at once (the same work per
//! thread, `std::thread::scope`), alternating, `--reps` times:
//! - compute: four independent multiply–xorshift chains in registers (no memory traffic), so
//!   any slowdown at two threads is the cores' (shared turbo budget, a host that places the two
//!   virtual CPUs on one physical core, neighbours);
//! - memory read: summing a 256 MB array per thread (read bandwidth);
//! - memory copy: copying a 128 MB array into another per thread (read and write).
//!
//! The speedup of a rep is 2 · t(1 thread) / t(2 threads), wall time: 2.0 is perfect scaling.
//! Also printed: the fastest 1-thread time against the fastest 2-thread time, as illume's
//! ratios are quoted (fastest frames), since on a shared host either run of a rep may be the
//! one slowed down.
//!
//!     cargo run --release --example cores [-- --reps 12]

use std::time::Instant;

#[path = "common/compute.rs"]
mod common;
use common::compute;

/// Sum of `data` (wrapping), read once front to back.
fn read(data: &[u64]) -> u64 {
    data.iter().fold(0u64, |s, &x| s.wrapping_add(x))
}

/// Wall time of `work(i)` on `threads` threads at once, and the xor of the results.
fn timed(threads: usize, work: &(dyn Fn(usize) -> u64 + Sync)) -> (f64, u64) {
    let t = Instant::now();
    let r = std::thread::scope(|s| {
        let hs: Vec<_> = (0..threads).map(|i| s.spawn(move || work(i))).collect();
        hs.into_iter().fold(0, |x, h| x ^ h.join().expect("worker"))
    });
    (t.elapsed().as_secs_f64(), r)
}

fn main() {
    let mut reps = 12;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match (a.as_str(), args.next().and_then(|v| v.parse().ok())) {
            ("--reps", Some(n)) if n > 0 => reps = n,
            _ => {
                eprintln!("usage: cores [--reps N]   (N > 0; default 12)");
                std::process::exit(2);
            }
        }
    }
    const STEPS: u64 = 300_000_000;
    const WORDS: usize = 32 << 20; // 256 MB of u64 per thread
    let arrays: Vec<Vec<u64>> = (0..2)
        .map(|k| (0..WORDS as u64).map(|i| i ^ k).collect())
        .collect();
    // Destinations for the copy, one per thread, behind locks only to share them with `Fn`.
    let sinks: Vec<std::sync::Mutex<Vec<u64>>> = (0..2)
        .map(|_| std::sync::Mutex::new(vec![0u64; WORDS / 2]))
        .collect();
    let compute_work = |i: usize| compute(STEPS, i as u64 + 1);
    let read_work = |i: usize| read(&arrays[i]);
    let copy_work = |i: usize| {
        let mut dst = sinks[i].lock().expect("one user per sink");
        dst.copy_from_slice(&arrays[i][..WORDS / 2]);
        dst[i]
    };
    let tests: [(&str, &(dyn Fn(usize) -> u64 + Sync)); 3] = [
        ("compute", &compute_work),
        ("memory read", &read_work),
        ("memory copy", &copy_work),
    ];
    for (name, work) in tests {
        let mut speedups = Vec::new();
        let mut line = String::new();
        let mut best = [f64::MAX; 2];
        for _ in 0..reps {
            let (one, r1) = timed(1, work);
            let (two, r2) = timed(2, work);
            std::hint::black_box((r1, r2));
            best = [best[0].min(one), best[1].min(two)];
            let s = 2.0 * one / two;
            line += &format!(" {s:.2}");
            speedups.push(s);
        }
        // Sorted once: smallest, median and largest read off (`reps` > 0).
        speedups.sort_by(f64::total_cmp);
        let (lo, m, hi) = (speedups[0], speedups[reps / 2], speedups[reps - 1]);
        println!(
            "{name}: 2-thread speedup median {m:.2}, range {lo:.2}–{hi:.2}, fastest against \
             fastest {:.2} ({:.3} s / {:.3} s); per rep:{line}",
            2.0 * best[0] / best[1],
            best[0],
            best[1]
        );
    }
}
