//! The solve path allocates nothing: a counting global allocator over 1,000 solves per robot.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{EeGoal, Mode, Solver, SolverSettings};
use common::{ROBOTS, robot};

/// Counts allocations made by threads that opted in, and passes everything to `System`.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a side
// effect that does not touch the memory handed out.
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

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_thousand_solves_allocate_nothing_after_warm_up() {
    for name in ROBOTS {
        for mode in [Mode::Cik, Mode::Cik3, Mode::CikA, Mode::Rik] {
            let r = robot(name);
            let settings = SolverSettings {
                mode,
                ..SolverSettings::default()
            };
            let mut solver = Solver::for_robot(&r, settings).unwrap();
            let n = solver.model().dof();
            let mut out = vec![0.0; n];
            let mut goals = vec![EeGoal::HOLD_START; solver.model().chains().len()];
            let start = r.config.start.clone();
            // Warm-up.
            for _ in 0..10 {
                solver.solve(&goals, &mut out).unwrap();
            }
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            COUNTING.with(|c| c.set(true));
            for k in 0..1000 {
                let t = k as f64 * 0.01;
                goals[0] = EeGoal::relative(
                    DVec3::new(0.1 * t.sin(), 0.2 * (1.0 - t.cos()), 0.05 * t.sin()),
                    DQuat::from_rotation_z(0.3 * t.sin()),
                );
                solver.solve(&goals, &mut out).unwrap();
                if k == 500 {
                    solver.reset(&start).unwrap();
                    solver.set_mode(mode);
                }
            }
            COUNTING.with(|c| c.set(false));
            let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
            assert_eq!(
                allocations, 0,
                "{name} {mode:?}: {allocations} allocations in 1,000 solves"
            );
        }
    }
    // The counter itself works: an allocation on a counting thread is seen.
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    COUNTING.with(|c| c.set(false));
    drop(v);
    assert!(ALLOCATIONS.load(Ordering::Relaxed) > before);
}
