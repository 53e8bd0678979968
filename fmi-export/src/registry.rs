//! The addresses of the live instances of one front end, so that an entry point refuses a
//! pointer it did not hand out (or freed) instead of following it.
//!
//! Every FMI call looks its instance up: the list is sorted (a binary search, cheaper than
//! hashing for a handful of instances) behind a lock, and each thread remembers the last
//! few addresses it found with the registry's generation at the time, so that a call on an
//! instance found before, with no instance made or freed since, takes neither the lock nor
//! the search.

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The live addresses and the number of changes made to them.
pub(crate) struct Registry {
    live: Mutex<Vec<usize>>,
    /// Incremented, under the lock, by every insertion and removal.
    generation: AtomicU64,
}

/// Addresses a thread found live: (registry, address, generation when found).
const REMEMBERED: usize = 4;

thread_local! {
    // No destructor (plain values): safe in a library that is unloaded while threads live.
    static FOUND: Cell<[(usize, usize, u64); REMEMBERED]> =
        const { Cell::new([(0, 0, u64::MAX); REMEMBERED]) };
}

impl Registry {
    pub(crate) const fn new() -> Self {
        Registry {
            live: Mutex::new(Vec::new()),
            generation: AtomicU64::new(0),
        }
    }

    /// Adds `p`.
    pub(crate) fn insert(&self, p: usize) {
        if let Ok(mut live) = self.live.lock() {
            if let Err(at) = live.binary_search(&p) {
                live.insert(at, p);
            }
            self.generation.fetch_add(1, Ordering::Release);
        }
    }

    /// Removes `p`; `false` if it was not live. The list's memory is freed with its last
    /// instance, so a library unloaded without live instances leaves nothing allocated.
    pub(crate) fn remove(&self, p: usize) -> bool {
        let Ok(mut live) = self.live.lock() else {
            return false;
        };
        let removed = match live.binary_search(&p) {
            Ok(at) => {
                live.remove(at);
                true
            }
            Err(_) => false,
        };
        if live.is_empty() {
            *live = Vec::new();
        }
        self.generation.fetch_add(1, Ordering::Release);
        removed
    }

    /// Is `p` live?
    pub(crate) fn contains(&self, p: usize) -> bool {
        let me = self as *const Registry as usize;
        let now = self.generation.load(Ordering::Acquire);
        let found = FOUND.with(Cell::get);
        if found.contains(&(me, p, now)) {
            return true;
        }
        let Ok(live) = self.live.lock() else {
            return false;
        };
        if live.binary_search(&p).is_err() {
            return false;
        }
        // The generation under the lock: no change can come between it and the search.
        let generation = self.generation.load(Ordering::Relaxed);
        let mut remembered = found;
        remembered.rotate_right(1);
        remembered[0] = (me, p, generation);
        FOUND.with(|f| f.set(remembered));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_address_is_live_from_insertion_to_removal_and_not_after() {
        static R: Registry = Registry::new();
        assert!(!R.contains(8));
        R.insert(8);
        R.insert(16);
        assert!(R.contains(8));
        assert!(R.contains(8), "remembered");
        assert!(R.contains(16));
        assert!(R.remove(8));
        assert!(!R.contains(8), "a remembered address that was freed");
        assert!(R.contains(16));
        assert!(!R.remove(8), "a second free");
        R.insert(8);
        assert!(R.contains(8), "the same address made again");
    }

    #[test]
    fn a_registry_does_not_answer_for_another() {
        static A: Registry = Registry::new();
        static B: Registry = Registry::new();
        A.insert(24);
        assert!(A.contains(24));
        assert!(!B.contains(24));
    }

    #[test]
    fn an_address_freed_on_another_thread_is_not_live_here() {
        static R: Registry = Registry::new();
        R.insert(32);
        assert!(R.contains(32));
        let removed = std::thread::spawn(|| R.remove(32)).join();
        assert!(matches!(removed, Ok(true)));
        assert!(!R.contains(32));
    }
}
