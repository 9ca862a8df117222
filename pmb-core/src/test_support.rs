//! Test-only helpers shared by the crate's unit tests: the reference touch-down and the test
//! binary's one allocation counter (a counting `#[global_allocator]`, per thread).

use crate::model::{Model, TouchDown};
use crate::stance::StanceOptions;
use crate::stance::slip::periodic_attack_angle;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::OnceLock;

/// The reference touch-down of docs/model.md: `vx0 = 3`, `vy0 = -0.5` m/s at the SLIP periodic
/// attack angle (solved once per test binary), with the paper's model.
pub fn reference() -> (TouchDown, Model) {
    static THETA0: OnceLock<f64> = OnceLock::new();
    let model = Model::PAPER;
    let theta0 = *THETA0.get_or_init(|| {
        periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap()
    });
    (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
}

/// `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts allocations per thread (tests run on their own threads, so counts don't mix).
struct Counting;

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator unchanged; only counts.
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
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Allocations made by this thread so far.
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}
