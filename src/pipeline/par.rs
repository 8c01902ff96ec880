//! The only place that knows whether rayon is there: with the `parallel` feature these run on
//! the current rayon pool, without it (the WebAssembly build) they run in order on one thread.
//! Results never depend on the thread count: outputs are collected in index order.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// `(0..n).map(f).collect()`, in parallel when enabled.
pub fn map<T: Send, F: Fn(usize) -> T + Sync + Send>(n: usize, f: F) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

/// For each `i` with `active(i)`, calls `f(state, i, a_chunk, b_chunk, &mut c[i])` on the
/// i-th chunks of `a` and `b` (of `chunk_a` and `chunk_b` items) and the i-th item of `c`, with per-worker
/// state: `init()` runs once per worker
/// (rayon's `map_init`). Only the active chunks are split among the workers, so work that
/// touches a few chunks still spreads over all threads. Results in increasing `i`.
pub fn for_each_active_chunk<A, B, C, R, T, P, I, F>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    [chunk_a, chunk_b]: [usize; 2],
    active: P,
    init: I,
    f: F,
) -> Vec<(usize, R)>
where
    A: Send,
    B: Send,
    C: Send,
    R: Send,
    P: Fn(usize) -> bool,
    I: Fn() -> T + Sync + Send,
    F: Fn(&mut T, usize, &mut [A], &mut [B], &mut C) -> R + Sync + Send,
{
    let work: Vec<(usize, &mut [A], &mut [B], &mut C)> = a
        .chunks_mut(chunk_a)
        .zip(b.chunks_mut(chunk_b))
        .zip(c.iter_mut())
        .enumerate()
        .filter(|(i, _)| active(*i))
        .map(|(i, ((a, b), c))| (i, a, b, c))
        .collect();
    #[cfg(feature = "parallel")]
    {
        work.into_par_iter()
            .map_init(init, |t, (i, a, b, c)| (i, f(t, i, a, b, c)))
            .collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut t = init();
        work.into_iter()
            .map(|(i, a, b, c)| (i, f(&mut t, i, a, b, c)))
            .collect()
    }
}

/// Calls `f(i, a_chunk_i, b_chunk_i)` for the chunks of `size` items of two slices of the
/// same length (the last may be shorter), in parallel when enabled.
pub fn for_each_chunk_mut2<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) + Sync + Send>(
    a: &mut [A],
    b: &mut [B],
    size: usize,
    f: F,
) {
    debug_assert_eq!(a.len(), b.len());
    #[cfg(feature = "parallel")]
    {
        a.par_chunks_mut(size)
            .zip(b.par_chunks_mut(size))
            .enumerate()
            .for_each(|(i, (x, y))| f(i, x, y));
    }
    #[cfg(not(feature = "parallel"))]
    {
        a.chunks_mut(size)
            .zip(b.chunks_mut(size))
            .enumerate()
            .for_each(|(i, (x, y))| f(i, x, y));
    }
}

/// Calls `f(i, &mut items[i])` for every item, in parallel when enabled.
pub fn for_each_mut<T: Send, F: Fn(usize, &mut T) + Sync + Send>(items: &mut [T], f: F) {
    #[cfg(feature = "parallel")]
    {
        items.par_iter_mut().enumerate().for_each(|(i, t)| f(i, t));
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter_mut().enumerate().for_each(|(i, t)| f(i, t));
    }
}

/// Runs `f` with the current pool's other workers kept awake: each polls for the pool's work
/// ([`rayon::yield_now`]) while `f` runs, instead of falling asleep whenever a phase of `f`
/// leaves it idle for a few microseconds. A draw is a chain of short parallel phases (vertex
/// stage, front end, raster, per segment of triangles) with a serial gap and an uneven tail
/// between them; waking a sleeping worker costs each phase ~35 µs here (measured: 16 jobs of
/// 10 µs on 2 threads take 84 µs a phase awake, 111–123 µs when the caller works 20–100 µs
/// between phases). Without the `parallel` feature, or on a pool of one thread, just `f()`.
///
/// A polling worker runs other jobs on top of its poll, and a job that waits may pick up the
/// next draw's poll: polling there could wait for the very job beneath it. So a poll started
/// on a thread that is already polling hands its flag to that poll and returns, and a poll
/// that finds no work for 100 µs returns anyway (a rare race could still nest one
/// under a job of its own draw; this bounds the cost to that delay instead of a deadlock).
pub fn keep_awake<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(feature = "parallel")]
    if rayon::current_num_threads() > 1 {
        use std::sync::atomic::Ordering;
        let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let caller = rayon::current_thread_index();
        let flag = done.clone();
        rayon::spawn_broadcast(move |ctx| {
            // The caller's own copy returns at once: it must not poll inside `f`'s waits.
            if Some(ctx.index()) != caller {
                poll(flag.clone());
            }
        });
        // Released even if `f` panics, so no worker polls on.
        struct Release(std::sync::Arc<std::sync::atomic::AtomicBool>);
        impl Drop for Release {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        let _release = Release(done);
        return f();
    }
    f()
}

/// How long a [`keep_awake`] poll goes on without finding work.
#[cfg(feature = "parallel")]
const IDLE_POLL: std::time::Duration = std::time::Duration::from_micros(100);

#[cfg(feature = "parallel")]
type Flag = std::sync::Arc<std::sync::atomic::AtomicBool>;

#[cfg(feature = "parallel")]
thread_local! {
    /// The flag this thread's poll waits for, while one runs.
    static POLLING: std::cell::RefCell<Option<Flag>> = const { std::cell::RefCell::new(None) };
}

/// One worker's [`keep_awake`] poll: runs the pool's work until `flag` is set, or until the
/// flag of a later poll handed to it is (see [`keep_awake`]).
#[cfg(feature = "parallel")]
fn poll(flag: Flag) {
    use std::sync::atomic::Ordering;
    if POLLING.with(|p| p.borrow_mut().replace(flag.clone()).is_some()) {
        return;
    }
    let mut idle_since = None;
    // The flag is re-read each time: a job run above this poll may have handed a later one
    // over.
    while let Some(flag) = POLLING.with(|p| p.borrow().clone()) {
        if flag.load(Ordering::Acquire) {
            break;
        }
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle_since = None;
        } else {
            let now = std::time::Instant::now();
            if now - *idle_since.get_or_insert(now) > IDLE_POLL {
                break;
            }
            std::hint::spin_loop();
        }
    }
    POLLING.with(|p| p.borrow_mut().take());
}

/// Number of worker threads available to [`map`].
pub fn threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

#[cfg(all(test, feature = "parallel"))]
mod tests {
    use super::*;

    /// Back-to-back `keep_awake` calls whose work nests joins (the shape of consecutive
    /// draws): every result arrives, and none deadlocks — a poll picked up inside a job that
    /// waits hands its flag down instead of polling on top of it. (The first version, which
    /// polled wherever it started, hung a 2-thread bunny render within two runs of 33 frames.)
    #[test]
    fn consecutive_kept_awake_phases_finish() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let total: u64 = pool.install(|| {
                (0..3000u64)
                    .map(|d| {
                        keep_awake(|| {
                            map(32, |i| {
                                let (a, b) = rayon::join(|| i as u64 * d, || i as u64 + d);
                                a + b
                            })
                            .iter()
                            .sum::<u64>()
                        })
                    })
                    .sum()
            });
            tx.send(total).unwrap();
        });
        let total = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("kept-awake phases deadlocked");
        // Σ_d Σ_i (i·d + i + d) = Σ_i i · Σ_d (d + 1) + 32 · Σ_d d, for i < 32, d < 3000.
        let (si, sd) = (31 * 32 / 2, 2999 * 3000 / 2);
        assert_eq!(total, si * (sd + 3000) + 32 * sd);
    }
}
