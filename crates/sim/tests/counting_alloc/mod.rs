//! A global allocator wrapper that counts allocations, shared by the allocation tests. Each test
//! binary installs it with `#[global_allocator] static GLOBAL: Counting = Counting;`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts `alloc` and `realloc` calls per thread, then defers to the system allocator.
pub struct Counting;

thread_local! {
    /// Allocations (and reallocations) so far on this thread: the other tests of the binary,
    /// which run on their own threads at the same time, do not count.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: no count (rather than a panic) while the thread's locals are torn down.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

/// The allocation count of this thread now.
pub fn allocations() -> u64 {
    ALLOCS.try_with(Cell::get).unwrap_or(0)
}

/// The fewest allocations that `measure` reports over three calls: the test harness's own
/// threads may allocate while a run is measured, which only ever adds to a count.
pub fn fewest_allocations(measure: impl Fn() -> u64) -> u64 {
    (0..3).map(|_| measure()).min().unwrap()
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
