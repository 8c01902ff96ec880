//! Core-to-core round trip of this machine, in nanoseconds, as one JSON line:
//! `{"core_rtt_ns": …}`. Two threads hand a counter back and forth through one cache line,
//! three batches of 100 000 trips; the median batch is printed.
//!
//! Why the peer benchmark records it: on a VM the hypervisor may place the vCPUs close (one
//! L3, ~110 ns here) or far apart (~470 ns here), and moves them now and then. Every line one
//! thread writes and the other reads costs such a trip, so a renderer's 2-thread time (and its
//! 1 → 2 thread scaling) depends on the placement of the moment; single-threaded times do not.
//! Built by run.sh with `rustc -O`; std only. Without pinning, the two spinning threads of a
//! 2-CPU machine run on its two CPUs (were they on one, every trip would take a time slice,
//! milliseconds, which the figure would show). The loops spin without a pause hint, which
//! would add its own latency to every trip.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

const TRIPS: u64 = 100_000;
const BATCHES: u64 = 3;

/// The shared counter, alone on its cache line.
#[repr(align(128))]
struct Line(AtomicU64);

fn main() {
    let line = Line(AtomicU64::new(0));
    let mut ns = Vec::new();
    std::thread::scope(|s| {
        // The other side: answers every odd value with the next even one.
        s.spawn(|| {
            for i in 0..BATCHES * TRIPS {
                while line.0.load(Ordering::Acquire) != 2 * i + 1 {}
                line.0.store(2 * i + 2, Ordering::Release);
            }
        });
        for b in 0..BATCHES {
            let t0 = Instant::now();
            for i in b * TRIPS..(b + 1) * TRIPS {
                line.0.store(2 * i + 1, Ordering::Release);
                while line.0.load(Ordering::Acquire) != 2 * i + 2 {}
            }
            ns.push(t0.elapsed().as_secs_f64() * 1e9 / TRIPS as f64);
        }
    });
    ns.sort_by(f64::total_cmp);
    println!("{{\"core_rtt_ns\":{:.1}}}", ns[ns.len() / 2]);
}
