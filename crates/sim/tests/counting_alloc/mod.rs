//! A global allocator wrapper that counts allocations, shared by the allocation tests. Each test
//! binary installs it with `#[global_allocator] static GLOBAL: Counting = Counting;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

/// Counts `alloc` and `realloc` calls, then defers to the system allocator.
pub struct Counting;

/// Allocations (and reallocations) so far in this test binary.
static ALLOCS: AtomicU64 = AtomicU64::new(0);

/// The allocation count now.
pub fn allocations() -> u64 {
    ALLOCS.load(Ordering::Relaxed)
}

/// The fewest allocations that `measure` reports over three calls: the test harness's own
/// threads may allocate while a run is measured, which only ever adds to a count.
pub fn fewest_allocations(measure: impl Fn() -> u64) -> u64 {
    (0..3).map(|_| measure()).min().unwrap()
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
