//! Work on many items on all cores, results handed on in the items' order as soon as each is
//! next, with at most `window` items started and not yet handed on, so memory stays bounded
//! however many items there are.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, mpsc};

/// How many workers to run: the cores this process may use.
pub fn workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs `work` on every item on `threads` threads and calls `sink` with the results in the
/// items' order; `sink` returning false stops the work (items not yet started are skipped).
/// A panic in `work` is raised again here once the workers have stopped.
pub fn ordered_map<T, R, W, S>(items: &[T], threads: usize, window: usize, work: W, mut sink: S)
where
    T: Sync,
    R: Send,
    W: Fn(&T) -> R + Sync,
    S: FnMut(R) -> bool,
{
    let threads = threads.clamp(1, items.len().max(1));
    let window = window.max(threads);
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    // How many results have been handed on; workers wait while they would run too far ahead.
    let handed = (Mutex::new(0usize), Condvar::new());
    let (tx, rx) = mpsc::channel::<(usize, std::thread::Result<R>)>();
    let mut panic = None;
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, stop, handed, work) = (&next, &stop, &handed, &work);
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= items.len() || stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let mut done = handed.0.lock().unwrap_or_else(|e| e.into_inner());
                    while i >= *done + window && !stop.load(Ordering::SeqCst) {
                        done = handed.1.wait(done).unwrap_or_else(|e| e.into_inner());
                    }
                    drop(done);
                    if stop.load(Ordering::SeqCst) {
                        return;
                    }
                    let r = catch_unwind(AssertUnwindSafe(|| work(&items[i])));
                    if tx.send((i, r)).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        let mut pending = BTreeMap::new();
        let mut expect = 0;
        let halt = |stop: &AtomicBool| {
            stop.store(true, Ordering::SeqCst);
            let _guard = handed.0.lock().unwrap_or_else(|e| e.into_inner());
            handed.1.notify_all();
        };
        for (i, r) in rx.iter() {
            if stop.load(Ordering::SeqCst) {
                // Stopped: the results still arriving are dropped.
                continue;
            }
            pending.insert(i, r);
            while let Some(r) = pending.remove(&expect) {
                expect += 1;
                let go_on = match r {
                    Ok(r) => sink(r),
                    Err(p) => {
                        panic = Some(p);
                        false
                    }
                };
                *handed.0.lock().unwrap_or_else(|e| e.into_inner()) = expect;
                handed.1.notify_all();
                if !go_on {
                    halt(&stop);
                    pending.clear();
                    break;
                }
            }
        }
    });
    if let Some(p) = panic {
        resume_unwind(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn results_come_in_order_with_a_bounded_window() {
        let items: Vec<u64> = (0..60).collect();
        let running = AtomicUsize::new(0);
        let most = AtomicUsize::new(0);
        let mut out = Vec::new();
        ordered_map(
            &items,
            4,
            6,
            |&i| {
                let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                most.fetch_max(now, Ordering::SeqCst);
                // Uneven work, the early items slowest.
                std::thread::sleep(Duration::from_millis((60 - i) % 7));
                running.fetch_sub(1, Ordering::SeqCst);
                i * 2
            },
            |r| {
                out.push(r);
                true
            },
        );
        assert_eq!(out, (0..60).map(|i| i * 2).collect::<Vec<_>>());
        assert!(most.load(Ordering::SeqCst) <= 4);
    }

    #[test]
    fn a_refusing_sink_stops_the_work() {
        let items: Vec<u32> = (0..1000).collect();
        let started = AtomicUsize::new(0);
        let mut seen = Vec::new();
        ordered_map(
            &items,
            2,
            4,
            |&i| {
                started.fetch_add(1, Ordering::SeqCst);
                i
            },
            |r| {
                seen.push(r);
                r < 10
            },
        );
        assert_eq!(seen, (0..=10).collect::<Vec<_>>());
        // At most a window's worth past the item that stopped it.
        assert!(started.load(Ordering::SeqCst) <= 11 + 4 + 2);
    }

    #[test]
    fn a_panic_in_the_work_is_raised_again() {
        let items: Vec<u32> = (0..50).collect();
        let r = catch_unwind(|| {
            ordered_map(
                &items,
                2,
                4,
                |&i| {
                    assert!(i != 17, "item 17");
                    i
                },
                |_| true,
            );
        });
        assert!(r.is_err());
    }
}
