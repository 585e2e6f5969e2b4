//! `parallel::parallel_map` on its kept helper threads: results in order and equal to a plain
//! map, an error stops the work, a panic on any thread reaches the caller and leaves the pool
//! usable, and calls from inside a call or from several threads at once (the scoped-thread
//! fallback) give the same answers without a deadlock.

use inerterlab::parallel::{parallel_each, parallel_map};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};

fn work(i: &u64) -> u64 {
    // Enough per item that both threads take some.
    (0..200).fold(*i, |h, k| h.wrapping_mul(6364136223846793005).wrapping_add(k))
}

#[test]
fn results_are_in_order_and_equal_a_plain_map() {
    for n in [0usize, 1, 2, 3, 17, 1000] {
        let items: Vec<u64> = (0..n as u64).collect();
        let expected: Vec<u64> = items.iter().map(work).collect();
        assert_eq!(parallel_each(&items, work), expected, "{n} items");
    }
}

#[test]
fn an_error_is_returned_and_stops_the_rest() {
    let items: Vec<u64> = (0..100_000).collect();
    let ran = AtomicUsize::new(0);
    let out = parallel_map(&items, |&i| {
        ran.fetch_add(1, Ordering::SeqCst);
        if i == 10 {
            Err(format!("item {i}"))
        } else {
            Ok(work(&i))
        }
    });
    assert_eq!(out, Err("item 10".to_string()));
    assert!(ran.load(Ordering::SeqCst) < items.len(), "every item ran after the error");
}

#[test]
fn a_panic_on_a_helper_thread_reaches_the_caller_and_the_pool_still_works() {
    let items: Vec<u64> = (0..100).collect();
    for round in 0..5 {
        // Only items run off the calling thread panic; the caller dawdles on its own, so the
        // helper takes some.
        let caller = std::thread::current().id();
        let caught = catch_unwind(AssertUnwindSafe(|| {
            parallel_each(&items, |&i| -> u64 {
                if std::thread::current().id() == caller {
                    std::thread::sleep(std::time::Duration::from_millis(1));
                    return i;
                }
                panic!("item {i} on a helper")
            })
        }));
        let payload = caught.expect_err("the helper's panic was lost");
        let text = payload.downcast_ref::<String>().expect("a formatted panic message");
        assert!(text.ends_with(" on a helper"), "round {round}: {text}");
        let expected: Vec<u64> = items.iter().map(work).collect();
        assert_eq!(parallel_each(&items, work), expected, "round {round}, after the panic");
    }
}

#[test]
fn nested_and_concurrent_calls_give_the_same_answers() {
    let outer: Vec<u64> = (0..50).collect();
    let inner: Vec<u64> = (0..40).collect();
    let expected: Vec<Vec<u64>> =
        outer.iter().map(|&o| inner.iter().map(|&i| work(&(o * 1000 + i))).collect()).collect();
    let nested = || parallel_each(&outer, |&o| parallel_each(&inner, |&i| work(&(o * 1000 + i))));
    assert_eq!(nested(), expected);
    let answers: Vec<Vec<Vec<u64>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|_| s.spawn(nested)).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for a in answers {
        assert_eq!(a, expected);
    }
}
