//! Work spread over threads: the sweep's cells and the campaign's drives.
//! The results come back in the order of the items, so what a command
//! writes does not depend on how many workers ran it (deterministic).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// How many worker threads to use: `jobs`, or every core for `None`/`0`.
pub fn workers(jobs: Option<usize>) -> usize {
    match jobs {
        Some(n) if n > 0 => n,
        _ => cores(),
    }
}

/// The machine's cores (at least 1).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `f` of every item on `jobs` threads (each takes the next item when it is
/// done), in the items' order. Stops handing out items at the first error
/// and returns it (the error of the lowest item that failed).
pub fn try_map<T, R, E>(
    items: &[T],
    jobs: usize,
    f: impl Fn(&T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E>
where
    T: Sync,
    R: Send,
    E: Send,
{
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<R, E>>>> = items.iter().map(|_| Mutex::new(None)).collect();
    let work = || loop {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(item) = items.get(i) else {
            return;
        };
        let r = f(item);
        if r.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        if let Ok(mut slot) = slots[i].lock() {
            *slot = Some(r);
        }
    };
    let threads = jobs.clamp(1, items.len().max(1));
    if threads == 1 {
        work();
    } else {
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(work);
            }
        });
    }
    let mut out = Vec::with_capacity(items.len());
    for slot in slots {
        match slot.into_inner().ok().flatten() {
            Some(Ok(r)) => out.push(r),
            Some(Err(e)) => return Err(e),
            // Not run: an earlier error stopped the work; that error is
            // in a lower slot unless it came from a later item.
            None => continue,
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_items_order_whatever_the_workers() {
        let items: Vec<u64> = (0..500).collect();
        let one = try_map(&items, 1, |&i| Ok::<_, ()>(i * i)).unwrap();
        let four = try_map(&items, 4, |&i| Ok::<_, ()>(i * i)).unwrap();
        assert_eq!(one, four);
        assert_eq!(four[499], 499 * 499);
    }

    #[test]
    fn an_error_is_returned() {
        let items: Vec<u64> = (0..100).collect();
        let r = try_map(&items, 3, |&i| if i == 37 { Err(i) } else { Ok(i) });
        assert_eq!(r, Err(37));
    }
}
