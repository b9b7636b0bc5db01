//! Compute slots shared by run sets that run side by side: a run computes only while it holds
//! a slot, so several `evolve`s in one process keep every core busy (the next set's runs fill
//! the cores the last runs of a set leave idle) without running more runs than cores.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Instant;

/// A number of slots, one per core to fill.
#[derive(Debug)]
pub struct Slots {
    free: Mutex<usize>,
    freed: Condvar,
}

impl Slots {
    /// `n` slots (at least 1).
    pub fn new(n: usize) -> Self {
        Slots {
            free: Mutex::new(n.max(1)),
            freed: Condvar::new(),
        }
    }

    /// One run set's use of the slots.
    pub fn user(&self) -> SlotUser<'_> {
        SlotUser {
            slots: self,
            nanos: AtomicU64::new(0),
        }
    }

    fn take(&self) {
        let mut free = self.free.lock().unwrap_or_else(|e| e.into_inner());
        while *free == 0 {
            free = self.freed.wait(free).unwrap_or_else(|e| e.into_inner());
        }
        *free -= 1;
    }

    fn give_back(&self) {
        *self.free.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.freed.notify_one();
    }
}

/// A run set's use of shared slots, and the time its runs held them.
#[derive(Debug)]
pub struct SlotUser<'s> {
    slots: &'s Slots,
    nanos: AtomicU64,
}

impl SlotUser<'_> {
    /// Waits for a free slot; it is given back when the guard drops.
    pub fn hold(&self) -> Held<'_> {
        self.slots.take();
        Held {
            user: self,
            since: Instant::now(),
        }
    }

    /// Seconds this set's runs held a slot.
    pub fn seconds(&self) -> f64 {
        self.nanos.load(Ordering::Relaxed) as f64 * 1e-9
    }
}

/// A held slot.
#[derive(Debug)]
pub struct Held<'u> {
    user: &'u SlotUser<'u>,
    since: Instant,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        let ns = self.since.elapsed().as_nanos() as u64;
        self.user.nanos.fetch_add(ns, Ordering::Relaxed);
        self.user.slots.give_back();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn no_more_runs_hold_slots_than_there_are() {
        let slots = Slots::new(2);
        let (a, b) = (slots.user(), slots.user());
        let (now, most) = (AtomicUsize::new(0), AtomicUsize::new(0));
        std::thread::scope(|s| {
            for k in 0..6 {
                let user = if k % 2 == 0 { &a } else { &b };
                let (now, most) = (&now, &most);
                s.spawn(move || {
                    for _ in 0..20 {
                        let _held = user.hold();
                        let n = now.fetch_add(1, Ordering::SeqCst) + 1;
                        most.fetch_max(n, Ordering::SeqCst);
                        std::thread::sleep(std::time::Duration::from_micros(200));
                        now.fetch_sub(1, Ordering::SeqCst);
                    }
                });
            }
        });
        let most = most.load(Ordering::SeqCst);
        assert!((1..=2).contains(&most), "{most} runs at once");
        // 60 holds of 200 µs or more each
        assert!(a.seconds() >= 60.0 * 200e-6 && b.seconds() >= 60.0 * 200e-6);
    }
}
