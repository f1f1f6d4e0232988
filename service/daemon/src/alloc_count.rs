//! The process allocator: counts the solver loop's calls into the system allocator and
//! publishes the count, an always-on proof that the hot loop never reaches the heap.
//!
//! iceoryx2 0.10 creates a reference-counted state (`ChunkMutSharedState`, one `Rc`) for every
//! sample a publisher loans, and frees it when the sample is sent: one heap allocation and one
//! free per published solution, inside `send_copy`. Everything else in a cycle is allocated
//! once at start-up. So that the loop still never calls `malloc`/`free` (which may lock or
//! fault pages in), blocks freed on the solver thread while it is in its loop are kept in a
//! small thread-local cache of exact layouts and handed back to the next allocation of the
//! same layout. A block keeps the layout it was allocated with, so one freed later by any
//! thread goes back to the system allocator with that layout, as its contract requires.
//!
//! What is counted: every allocation, reallocation or free of the solver thread, inside its
//! loop, that the cache could not serve. After the first cycles have filled the cache that
//! count stays constant; `tests/tests/allocations.rs` runs the service 10 s at 1 kHz with
//! goals and obstacles streaming in and checks that it does.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicU64, Ordering};

/// Forwards to the system allocator; on the solver thread inside its loop, reuses freed blocks
/// of the same layout and counts the calls it could not serve that way.
#[derive(Debug)]
pub struct Counting;

static LOOP_ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

/// Distinct layouts the cache keeps.
const LAYOUTS: usize = 8;
/// Blocks kept per layout.
const DEPTH: usize = 16;

/// Freed blocks by exact layout; a slot with size 0 is unused.
struct Cache {
    size: [usize; LAYOUTS],
    align: [usize; LAYOUTS],
    len: [usize; LAYOUTS],
    blocks: [[usize; DEPTH]; LAYOUTS],
}

impl Cache {
    const fn new() -> Self {
        Self {
            size: [0; LAYOUTS],
            align: [0; LAYOUTS],
            len: [0; LAYOUTS],
            blocks: [[0; DEPTH]; LAYOUTS],
        }
    }

    fn slot(&self, layout: Layout) -> Option<usize> {
        (0..LAYOUTS).find(|&i| self.size[i] == layout.size() && self.align[i] == layout.align())
    }

    fn take(&mut self, layout: Layout) -> Option<*mut u8> {
        let i = self.slot(layout)?;
        if self.len[i] == 0 {
            return None;
        }
        self.len[i] -= 1;
        Some(self.blocks[i][self.len[i]] as *mut u8)
    }

    fn keep(&mut self, ptr: *mut u8, layout: Layout) -> bool {
        if layout.size() == 0 {
            return false;
        }
        let i = match self.slot(layout) {
            Some(i) => i,
            None => match (0..LAYOUTS).find(|&i| self.size[i] == 0) {
                Some(i) => {
                    self.size[i] = layout.size();
                    self.align[i] = layout.align();
                    i
                }
                None => return false,
            },
        };
        if self.len[i] == DEPTH {
            return false;
        }
        self.blocks[i][self.len[i]] = ptr as usize;
        self.len[i] += 1;
        true
    }
}

thread_local! {
    static IN_LOOP: Cell<bool> = const { Cell::new(false) };
    static CACHE: RefCell<Cache> = const { RefCell::new(Cache::new()) };
}

/// Whether the calling thread is the solver thread inside its loop. `try_with` so that
/// allocations during thread teardown never touch a destroyed key.
#[inline]
fn in_loop() -> bool {
    IN_LOOP.try_with(Cell::get).unwrap_or(false)
}

#[inline]
fn count() {
    LOOP_ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
}

fn cached(layout: Layout) -> Option<*mut u8> {
    CACHE
        .try_with(|c| c.try_borrow_mut().ok().and_then(|mut c| c.take(layout)))
        .ok()
        .flatten()
}

fn keep(ptr: *mut u8, layout: Layout) -> bool {
    CACHE
        .try_with(|c| c.try_borrow_mut().is_ok_and(|mut c| c.keep(ptr, layout)))
        .unwrap_or(false)
}

// SAFETY: every block handed out was allocated by the system allocator with exactly the
// requested layout (cached blocks are keyed by exact size and alignment), and every block
// is either kept for such reuse or freed by the system allocator with its own layout. The
// cache lives in a const-initialised thread-local and never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if in_loop() {
            if let Some(ptr) = cached(layout) {
                return ptr;
            }
            count();
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if in_loop() {
            count();
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if in_loop() {
            count();
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if in_loop() {
            if keep(ptr, layout) {
                return;
            }
            count();
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Starts (or, with `false`, pauses) counting and block reuse on the calling thread.
pub fn set_counting(on: bool) {
    IN_LOOP.with(|c| c.set(on));
}

/// Calls into the system allocator counted so far.
#[must_use]
pub fn loop_allocations() -> u64 {
    LOOP_ALLOCATIONS.load(Ordering::Relaxed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cache_returns_blocks_of_the_same_layout_only() {
        let a = Layout::from_size_align(48, 8).unwrap();
        let b = Layout::from_size_align(48, 16).unwrap();
        let mut c = Cache::new();
        let p = 0x1000 as *mut u8;
        assert!(c.keep(p, a));
        assert_eq!(c.take(b), None);
        assert_eq!(c.take(a), Some(p));
        assert_eq!(c.take(a), None);
    }

    #[test]
    fn cache_is_bounded() {
        let mut c = Cache::new();
        for k in 0..LAYOUTS {
            let l = Layout::from_size_align(8 * (k + 1), 8).unwrap();
            for j in 0..DEPTH {
                assert!(c.keep((0x1000 + 64 * j) as *mut u8, l));
            }
            assert!(!c.keep(0x9000 as *mut u8, l), "layout {k} full");
        }
        let other = Layout::from_size_align(1024, 8).unwrap();
        assert!(!c.keep(0x9000 as *mut u8, other), "no free layout slot");
        assert!(!c.keep(0x9000 as *mut u8, Layout::from_size_align(0, 1).unwrap()));
    }

    #[test]
    fn loop_thread_reuses_a_freed_block_without_counting() {
        set_counting(true);
        let before = loop_allocations();
        let first = Box::new([7u64; 5]);
        let first_addr = &raw const *first as usize;
        drop(first);
        let second = Box::new([9u64; 5]);
        let second_addr = &raw const *second as usize;
        drop(second);
        set_counting(false);
        assert_eq!(first_addr, second_addr, "the freed block was reused");
        // The first allocation reached the system allocator; the free and the second
        // allocation did not. (Other test threads never count: the flag is per thread.)
        assert_eq!(loop_allocations() - before, 1);
    }
}
