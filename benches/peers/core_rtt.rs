//! Core-to-core round trip of this machine, in nanoseconds, as one JSON line:
//! `{"core_rtt_ns": …}`. Two threads hand a counter back and forth through one cache line
//! 40 000 times; the median of five such batches is printed.
//!
//! Why the peer benchmark records it: on a VM the hypervisor may place the vCPUs close (one
//! L3, ~110 ns here) or far apart (~470 ns here), and moves them now and then. Every line one
//! thread writes and the other reads costs such a trip, so a renderer's 2-thread time (and its
//! 1 → 2 thread scaling) depends on the placement of the moment; single-threaded times do not.
//! Built by run.sh with `rustc -O`; std only. Without pinning, the two spinning threads of a
//! 2-CPU machine run on its two CPUs (were they on one, every trip would take a time slice,
//! milliseconds, which the figure would show).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

const TRIPS: u64 = 40_000;

/// The shared counter, alone on its cache line.
#[repr(align(128))]
struct Line(AtomicU64);

fn batch(line: &Line) -> f64 {
    line.0.store(0, Ordering::SeqCst);
    std::thread::scope(|s| {
        s.spawn(|| {
            // The other side: answers every odd value with the next even one.
            for i in 0..TRIPS {
                while line.0.load(Ordering::Acquire) != 2 * i + 1 {
                    std::hint::spin_loop();
                }
                line.0.store(2 * i + 2, Ordering::Release);
            }
        });
        // Wait until the other thread is running: its first answer.
        line.0.store(1, Ordering::Release);
        while line.0.load(Ordering::Acquire) != 2 {
            std::hint::spin_loop();
        }
        let t0 = Instant::now();
        for i in 1..TRIPS {
            line.0.store(2 * i + 1, Ordering::Release);
            while line.0.load(Ordering::Acquire) != 2 * i + 2 {
                std::hint::spin_loop();
            }
        }
        t0.elapsed().as_secs_f64() * 1e9 / (TRIPS - 1) as f64
    })
}

fn main() {
    let line = Line(AtomicU64::new(0));
    let mut ns: Vec<f64> = (0..5).map(|_| batch(&line)).collect();
    ns.sort_by(f64::total_cmp);
    println!("{{\"core_rtt_ns\":{:.1}}}", ns[2]);
}
