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
