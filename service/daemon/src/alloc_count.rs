//! A counting global allocator: counts the allocations the solver thread makes inside its
//! loop and publishes the count, an always-on proof that the hot loop allocates nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Forwards to the system allocator, counting calls made on a thread while [`set_counting`] is on.
#[derive(Debug)]
pub struct Counting;

static LOOP_ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static IN_LOOP: Cell<bool> = const { Cell::new(false) };
}

#[inline]
fn count() {
    // `try_with` so that allocations during thread teardown never touch a destroyed key.
    if IN_LOOP.try_with(Cell::get).unwrap_or(false) {
        LOOP_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting is a side effect
// on a static atomic and a const-initialised thread-local, neither of which allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Starts (or, with `false`, pauses) counting on the calling thread.
pub fn set_counting(on: bool) {
    IN_LOOP.with(|c| c.set(on));
}

/// Allocations counted so far.
#[must_use]
pub fn loop_allocations() -> u64 {
    LOOP_ALLOCATIONS.load(Ordering::Relaxed)
}
