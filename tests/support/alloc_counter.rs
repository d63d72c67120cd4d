//! The counting global allocator of the no-allocation tests (`mod alloc_counter;` in a test
//! file installs it for that test binary). It counts the allocations of the current thread
//! only, so other test threads running meanwhile do not disturb a count; reallocations count
//! too (the default `realloc` goes through `alloc`).
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // `try_with`: the thread-local may already be gone while a thread shuts down.
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations the current thread has made so far.
pub fn allocations() -> usize {
    COUNT.with(|c| c.get())
}

/// The counter sees this thread's allocations (so a zero count in the tests means something).
#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    assert!(allocations() > before);
    drop(v);
}
