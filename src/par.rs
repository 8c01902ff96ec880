//! The only place that knows whether rayon is there: with the `parallel` feature these run on
//! the current rayon pool, without it (the WebAssembly build) they run in order on one thread.
//! Results never depend on the thread count: outputs are collected in index order.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use crate::clock::Instant;

/// The time of a parallel phase: wall time, and the time the workers spent in it, summed
/// over the workers (milliseconds). `busy / (threads × wall)` below 1 is time
/// a worker waited in a phase for the others (a tail, a late wake-up); a `busy` above the
/// one-thread run's time is the same work running slower on each thread (shared caches,
/// memory, a core shared with other work), which no scheduling can win back.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTime {
    /// Wall time.
    pub wall_ms: f64,
    /// Worker time: for each worker that took part, from its start in the phase to the end
    /// of its last item.
    pub busy_ms: f64,
}

impl PhaseTime {
    /// A phase run on one thread for `ms`.
    fn serial(ms: f64) -> Self {
        PhaseTime {
            wall_ms: ms,
            busy_ms: ms,
        }
    }
}

/// A duration in milliseconds.
fn ms(t: std::time::Duration) -> f64 {
    t.as_secs_f64() * 1e3
}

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

/// One chunk's share of [`for_each_active_chunk`]: its index, its chunks of `a` and `b`, its
/// item of `c`.
type ChunkItem<'a, A, B, C> = (usize, &'a mut [A], &'a mut [B], &'a mut C);

/// For each `i` with `home(i)` = `Some(h)`, calls `f(state, i, a_chunk, b_chunk, &mut c[i])`
/// on the i-th chunks of `a` and `b` (of `chunk_a` and `chunk_b` items) and the i-th item of
/// `c`, with per-worker state: `init()` runs at most once per worker. Only these active chunks
/// are shared out, so work that touches a few chunks still spreads over all threads. Worker
/// `h` modulo the thread count is chunk `i`'s home, the same in every call: a worker takes its
/// own chunks first, then helps with what is left of the others', so a chunk used call after
/// call (a framebuffer tile, segment after segment) mostly stays in one core's cache (on 2
/// threads the 4.19 M-triangle sphere's raster took ~10 % less time than with rayon's
/// splitting). Results in increasing `i`, and the phase's time.
pub fn for_each_active_chunk<A, B, C, R, T, H, I, F>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    [chunk_a, chunk_b]: [usize; 2],
    home: H,
    init: I,
    f: F,
) -> (Vec<(usize, R)>, PhaseTime)
where
    A: Send,
    B: Send,
    C: Send,
    R: Send,
    H: Fn(usize) -> Option<usize>,
    I: Fn() -> T + Sync + Send,
    F: Fn(&mut T, usize, &mut [A], &mut [B], &mut C) -> R + Sync + Send,
{
    let start = Instant::now();
    let mut homes = Vec::new();
    let work: Vec<ChunkItem<'_, A, B, C>> = a
        .chunks_mut(chunk_a)
        .zip(b.chunks_mut(chunk_b))
        .zip(c.iter_mut())
        .enumerate()
        .filter_map(|(i, ((a, b), c))| {
            homes.push(home(i)?);
            Some((i, a, b, c))
        })
        .collect();
    #[cfg(feature = "parallel")]
    if threads() > 1 {
        return shared_out(
            work,
            &homes,
            threads(),
            init,
            |t, (i, a, b, c)| (i, f(t, i, a, b, c)),
            start,
        );
    }
    let mut t = init();
    let r = work
        .into_iter()
        .map(|(i, a, b, c)| (i, f(&mut t, i, a, b, c)))
        .collect();
    (r, PhaseTime::serial(ms(start.elapsed())))
}

/// The work items on more than one thread: item `j` goes first to worker `homes[j]` modulo
/// `threads`, which takes its own items in order, then helps with what is left of the
/// others'. Returns `f(state, work[j])` in increasing `j`, and the phase's time from `start`
/// (its busy time counts each worker from its first item, or from `start` for the caller).
#[cfg(feature = "parallel")]
fn shared_out<W, R, T>(
    work: Vec<W>,
    homes: &[usize],
    threads: usize,
    init: impl Fn() -> T + Sync,
    f: impl Fn(&mut T, W) -> R + Sync,
    start: Instant,
) -> (Vec<R>, PhaseTime)
where
    W: Send,
    R: Send,
{
    use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
    use std::sync::Mutex;
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); threads];
    for (j, h) in homes.iter().enumerate() {
        lists[h % threads].push(j);
    }
    // One copy of `share` per worker: its own list first, then the others'. Each item is
    // taken exactly once (the cursors), its borrow behind a lock never contended. The copies
    // for the other workers are spawned jobs, not a `broadcast`: a broadcast waits until every
    // worker has run its copy, so a short phase would wait for a sleeping worker to wake.
    // A spawned copy no one has stolen when the caller's is done is run by the caller itself
    // and finds nothing left: a worker takes part from when it is awake, and no phase waits
    // for it otherwise.
    let items: Vec<Mutex<Option<W>>> = work.into_iter().map(|w| Mutex::new(Some(w))).collect();
    let cursors: Vec<AtomicUsize> = (0..threads).map(|_| AtomicUsize::new(0)).collect();
    let results = Mutex::new(Vec::with_capacity(items.len()));
    let busy_ns = AtomicU64::new(0);
    // `caller`: the caller's own copy, which counts from `start` (it made the lists).
    let share = |caller: bool| {
        let me = rayon::current_thread_index().unwrap_or(0);
        let mut began = caller.then_some(start);
        let mut state = None;
        let mut done = Vec::new();
        for k in 0..threads {
            let l = (me + k) % threads;
            while let Some(&item) = lists[l].get(cursors[l].fetch_add(1, Ordering::Relaxed)) {
                let taken = items[item].lock().map(|mut x| x.take());
                let Ok(Some(w)) = taken else {
                    unreachable!("each item is taken once, by the worker whose cursor hit it")
                };
                began.get_or_insert_with(Instant::now);
                let t = state.get_or_insert_with(&init);
                done.push((item, f(t, w)));
            }
        }
        if let Some(b) = began {
            busy_ns.fetch_add(b.elapsed().as_nanos() as u64, Ordering::Relaxed);
        }
        results
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .extend(done);
    };
    rayon::scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| share(false));
        }
        share(true);
    });
    let mut r = results
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    r.sort_unstable_by_key(|x| x.0);
    let time = PhaseTime {
        wall_ms: ms(start.elapsed()),
        busy_ms: busy_ns.into_inner() as f64 / 1e6,
    };
    (r.into_iter().map(|(_, r)| r).collect(), time)
}

/// Calls `f(i, &mut items[i])` for every item, in parallel when enabled, the items in
/// contiguous runs per worker: item `i` goes first to worker `i · threads / len`, which
/// helps with the others' once its own are done. Two calls over lists of proportional
/// length (a segment's vertex groups, then the chunks of triangles using them) thus put
/// related items on the same core, and what the first wrote is read from its own cache.
/// Returns the phase's time.
pub fn for_each_mut_local<T: Send, F: Fn(usize, &mut T) + Sync + Send>(
    items: &mut [T],
    f: F,
) -> PhaseTime {
    let start = Instant::now();
    #[cfg(feature = "parallel")]
    if threads() > 1 && items.len() > 1 {
        let n = items.len();
        let homes: Vec<usize> = (0..n).map(|i| i * threads() / n).collect();
        let work: Vec<(usize, &mut T)> = items.iter_mut().enumerate().collect();
        return shared_out(work, &homes, threads(), || (), |_, (i, t)| f(i, t), start).1;
    }
    items.iter_mut().enumerate().for_each(|(i, t)| f(i, t));
    PhaseTime::serial(ms(start.elapsed()))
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
    if threads() > 1 {
        use std::sync::atomic::Ordering;
        let done: Flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let caller = rayon::current_thread_index();
        let flag = done.clone();
        rayon::spawn_broadcast(move |ctx| {
            // The caller's own copy returns at once: it must not poll inside `f`'s waits.
            if Some(ctx.index()) != caller {
                poll(flag.clone());
            }
        });
        // Released even if `f` panics, so no worker polls on.
        struct Release(Flag);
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

#[cfg(all(test, feature = "parallel"))]
mod chunk_tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    /// A phase ends without the other worker taking part: with that worker held in a job of
    /// its own, `for_each_mut_local` on 2 threads still visits every item and returns (the
    /// caller runs the copy meant for the other worker). A `broadcast`, which waits for every
    /// worker's copy, hangs here until the worker is free, and it is freed only after.
    #[test]
    fn a_phase_does_not_wait_for_a_busy_worker() {
        let pool = pool(2);
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let visited = pool.install(|| {
                let (started_tx, started_rx) = std::sync::mpsc::channel::<()>();
                let (release_tx, release_rx) = std::sync::mpsc::channel::<()>();
                // Holds whichever worker takes it: the other one, as this one waits below.
                rayon::spawn(move || {
                    started_tx.send(()).unwrap();
                    let _ = release_rx.recv();
                });
                let held = started_rx.recv_timeout(std::time::Duration::from_secs(30));
                assert!(held.is_ok(), "the other worker never took the holding job");
                let mut items = vec![0u32; 64];
                for_each_mut_local(&mut items, |_, x| *x += 1);
                release_tx.send(()).unwrap();
                items
            });
            tx.send(visited).unwrap();
        });
        let visited = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("the phase waited for the held worker");
        assert!(visited.iter().all(|&x| x == 1), "{visited:?}");
    }

    /// Every item is visited exactly once, with its own index, on 1, 2 and 3 threads and for
    /// fewer items than threads.
    #[test]
    fn local_runs_visit_each_item_once() {
        for threads in [1, 2, 3] {
            let pool = pool(threads);
            for n in [0, 1, 2, 5, 64] {
                let mut items: Vec<(usize, u32)> = (0..n).map(|i| (i * 10, 0)).collect();
                pool.install(|| {
                    for_each_mut_local(&mut items, |i, it| {
                        assert_eq!(it.0, i * 10, "item {i} got another's");
                        it.1 += 1;
                    })
                });
                assert!(
                    items.iter().all(|it| it.1 == 1),
                    "{threads} threads, {n} items"
                );
            }
        }
    }

    /// A phase's busy time holds every item's own time and lies within the threads' time:
    /// two items that each sleep 10 ms make busy ≥ 20 ms (each sleeps inside one worker's
    /// counted span, on one worker or two), wall ≥ 10 ms and busy ≤ threads × wall.
    #[test]
    fn phase_time_holds_the_items_and_fits_the_threads() {
        for threads in [1, 2] {
            let pool = pool(threads);
            let mut items = [0u8; 2];
            let time = pool.install(|| {
                for_each_mut_local(&mut items, |_, _| {
                    std::thread::sleep(std::time::Duration::from_millis(10))
                })
            });
            assert!(time.busy_ms >= 20.0, "{threads} threads: {time:?}");
            assert!(time.wall_ms >= 10.0, "{threads} threads: {time:?}");
            assert!(
                time.busy_ms <= threads as f64 * time.wall_ms,
                "{threads} threads: {time:?}"
            );
        }
    }

    /// Every active chunk is handed out exactly once, with its own items, results come back
    /// in increasing index, and the per-worker state is never shared — on 1, 2 and 3 threads.
    #[test]
    fn active_chunks_are_each_done_once_in_order() {
        for threads in [1, 2, 3] {
            let pool = pool(threads);
            let n = 97;
            let mut a: Vec<u32> = (0..(n * 4) as u32).collect();
            let mut b = vec![0u8; n * 2];
            let mut c = vec![0u32; n];
            let (r, time) = pool.install(|| {
                for_each_active_chunk(
                    &mut a,
                    &mut b,
                    &mut c,
                    [4, 2],
                    |i| (i % 3 != 1).then_some(i * 7),
                    || 0usize,
                    |seen, i, a, b, c| {
                        *seen += 1;
                        *c += 1;
                        b.fill(i as u8);
                        (a[0] / 4, *seen)
                    },
                )
            });
            // Every worker's time lies within the phase.
            assert!(time.wall_ms >= 0.0 && time.busy_ms >= 0.0, "{time:?}");
            assert!(time.busy_ms <= threads as f64 * time.wall_ms, "{time:?}");
            let active: Vec<usize> = (0..n).filter(|i| i % 3 != 1).collect();
            let got: Vec<usize> = r.iter().map(|x| x.0).collect();
            assert_eq!(got, active, "{threads} threads");
            for &(i, (first, _)) in &r {
                assert_eq!(first as usize, i, "chunk {i} got another chunk's items");
            }
            // Each worker's state counts its own calls: as many first calls as workers used.
            let firsts = r.iter().filter(|x| x.1 .1 == 1).count();
            assert!((1..=threads).contains(&firsts), "{firsts} first calls");
            for i in 0..n {
                let want = (i % 3 != 1) as u32;
                assert_eq!(c[i], want, "chunk {i} done {} times", c[i]);
                if want == 1 {
                    assert!(b[2 * i..2 * i + 2].iter().all(|&x| x == i as u8));
                } else {
                    assert!(b[2 * i..2 * i + 2].iter().all(|&x| x == 0));
                }
            }
        }
    }
}
