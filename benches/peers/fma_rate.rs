//! Floating-point throughput of the CPU this runs on, as one JSON line:
//! `{"fma_per_ns": …}` — f32 fused multiply-adds per nanosecond, the median of five batches
//! of 10 M steps of 64 independent `f32::mul_add` chains. The compiler packs the chains into
//! vectors (eight 8-lane FMAs a step with AVX2): more independent vector chains than the FMA
//! pipes × their latency (2 × 4 on a Zen 3), so the loop runs at the pipes' throughput, 16
//! lanes a cycle there.
//!
//! Why the peer benchmark records it: a vCPU of a VM is a hardware thread whose core may run
//! another guest's thread beside it (SMT); the core's FMA pipes are then shared, and a
//! throughput-bound renderer on that vCPU slows down by as much as this figure does, with no
//! load visible inside the VM. run.sh pins it to each CPU in turn (`taskset`) before every
//! renderer run, so the tables can show what each CPU offered at the time: a 1 → 2 thread
//! scaling of a throughput-bound renderer cannot exceed (rate₀ + rate₁) / the rate of the CPU
//! its 1-thread run had. Built by run.sh with `rustc -O -C target-cpu=native` (hardware
//! `mul_add`; without it `f32::mul_add` is a library call); std only.

use std::hint::black_box;
use std::time::Instant;

const CHAINS: usize = 64;
const STEPS: u64 = 10_000_000;
const BATCHES: usize = 5;

fn main() {
    // Opaque to the compiler, so the loop cannot be folded.
    let (m, c) = (black_box(0.999_999_9f32), black_box(1e-7f32));
    let mut a: [f32; CHAINS] = std::array::from_fn(|k| 1.0 + k as f32);
    let mut rates = Vec::new();
    for _ in 0..BATCHES {
        let t0 = Instant::now();
        for _ in 0..STEPS {
            for x in a.iter_mut() {
                *x = x.mul_add(m, c);
            }
        }
        let ns = t0.elapsed().as_secs_f64() * 1e9;
        rates.push((STEPS * CHAINS as u64) as f64 / ns);
    }
    rates.sort_by(f64::total_cmp);
    black_box(a);
    println!("{{\"fma_per_ns\":{:.3}}}", rates[BATCHES / 2]);
}
