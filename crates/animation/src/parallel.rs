//! How sampling is split across rayon's pool: contiguous ranges of channels (or of dense
//! rows), each writing its own contiguous part of the output buffer.
//!
//! Sampling one channel reads only its own keys and cursor and writes only its own
//! values, so any split gives bit for bit the serial result; what the split decides is
//! only the cost. The rules, as in propagation (`armature_scenegraph::propagate`):
//!
//! * below [`PARALLEL_MIN_ITEMS`] items, or on a pool of one thread, everything runs on
//!   the calling thread;
//! * otherwise the items are halved recursively with `rayon::join` (over split slices:
//!   safe code, no allocation) until a range holds at most
//!   `max(MIN_TASK_ITEMS, ⌈n / (4 · threads)⌉)` items, so each thread gets about four
//!   tasks to balance uneven channels, and no task is too small to pay for its
//!   scheduling ([`work_split`] gives the numbers for a thread count).
//!
//! The library never creates threads: it runs on the pool of the caller (rayon's global
//! pool, or one the host installs with `ThreadPool::install`).

/// Fewer items than this are always sampled on the calling thread.
pub const PARALLEL_MIN_ITEMS: usize = 8 * 1024;

/// The smallest range worth a rayon task.
pub const MIN_TASK_ITEMS: usize = 2 * 1024;

/// How [`for_each_range`] splits `items` items on a pool of `threads` threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkSplit {
    /// How many ranges (tasks) the items are cut into (1: serial).
    pub tasks: usize,
    /// The largest number of items in one task.
    pub task_items: usize,
}

/// The split [`for_each_range`] makes of `items` items on `threads` threads (see the
/// [module docs](self)), for benches and capacity planning.
pub fn work_split(items: usize, threads: usize) -> WorkSplit {
    if items < PARALLEL_MIN_ITEMS || threads <= 1 {
        return WorkSplit {
            tasks: 1,
            task_items: items,
        };
    }
    let limit = task_limit(items, threads);
    let (mut tasks, mut largest) = (1usize, items);
    while largest > limit {
        tasks *= 2;
        largest = largest.div_ceil(2);
    }
    WorkSplit {
        tasks,
        task_items: largest,
    }
}

/// The largest range [`for_each_range`] leaves whole on `threads` threads.
pub(crate) fn task_limit(items: usize, threads: usize) -> usize {
    items.div_ceil(4 * threads).max(MIN_TASK_ITEMS)
}

/// Runs `f(first, items, out, out_base)` over contiguous ranges of `items` (item `first`
/// is the range's first), in parallel when it pays (see the [module docs](self)).
/// `start(i)` is where item `i`'s output starts in `out` (non-decreasing in `i`, the
/// first item's at `0` or later); each range gets the part of `out` from its first
/// item's start to the next range's first item's start (the last: to the end), and
/// `out_base` is that part's position in `out`. Returns whether every call of `f`
/// returned `true` (a check the ranges make of what they wrote, such as finiteness,
/// folded into the same pass).
pub(crate) fn for_each_range<I, O, S, F>(items: &mut [I], out: &mut [O], start: &S, f: &F) -> bool
where
    I: Send,
    O: Send,
    S: Fn(usize) -> usize + Sync,
    F: Fn(usize, &mut [I], &mut [O], usize) -> bool + Sync,
{
    let n = items.len();
    let threads = rayon::current_num_threads();
    if n < PARALLEL_MIN_ITEMS || threads <= 1 {
        return f(0, items, out, 0);
    }
    split(0, items, 0, out, task_limit(n, threads), start, f)
}

fn split<I, O, S, F>(
    first: usize,
    items: &mut [I],
    base: usize,
    out: &mut [O],
    limit: usize,
    start: &S,
    f: &F,
) -> bool
where
    I: Send,
    O: Send,
    S: Fn(usize) -> usize + Sync,
    F: Fn(usize, &mut [I], &mut [O], usize) -> bool + Sync,
{
    let n = items.len();
    if n <= limit {
        return f(first, items, out, base);
    }
    let mid = n.div_ceil(2);
    let at = start(first + mid).clamp(base, base + out.len());
    let (il, ir) = items.split_at_mut(mid);
    let (ol, or) = out.split_at_mut(at - base);
    let (l, r) = rayon::join(
        || split(first, il, base, ol, limit, start, f),
        || split(first + mid, ir, at, or, limit, start, f),
    );
    l & r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_split_follows_the_rules() {
        assert_eq!(work_split(100, 16).tasks, 1);
        assert_eq!(work_split(100_000, 1).tasks, 1);
        // 100 000 on 2 threads: at most ⌈100 000 / 8⌉ = 12 500 per task: 8 tasks.
        assert_eq!(
            work_split(100_000, 2),
            WorkSplit {
                tasks: 8,
                task_items: 12_500
            }
        );
        // On 16 threads the task floor decides: 2 048 → 64 tasks of ≤ 1 563.
        assert_eq!(work_split(100_000, 16).tasks, 64);
    }

    #[test]
    fn every_item_is_visited_once_with_its_own_output() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let n = 20_000;
        // Item i writes i + 1 into its two output slots.
        let mut items: Vec<u32> = (0..n as u32).collect();
        let mut out = vec![0u32; 2 * n];
        // Every range reports whether it holds item 12 345: exactly one does.
        let all = pool.install(|| {
            for_each_range(
                &mut items,
                &mut out,
                &|i| 2 * i,
                &|first, items, out, base| {
                    for (k, item) in items.iter_mut().enumerate() {
                        let o = 2 * (first + k) - base;
                        out[o] = *item + 1;
                        out[o + 1] = *item + 1;
                        *item = u32::MAX;
                    }
                    !(first..first + items.len()).contains(&12_345)
                },
            )
        });
        assert!(!all, "one range's false is the result");
        assert!(pool.install(|| for_each_range(
            &mut items,
            &mut out,
            &|i| 2 * i,
            &|_, _, _, _| true
        )));
        assert!(items.iter().all(|&i| i == u32::MAX));
        assert!(
            out.iter()
                .enumerate()
                .all(|(o, &v)| v == (o / 2) as u32 + 1)
        );
    }
}
