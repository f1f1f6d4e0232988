//! The solve path allocates nothing: a counting global allocator over 1,000 solves per robot
//! and mode, with obstacles of every kind, one moving through the arm (contact included).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    ConvexHull, EeGoal, HullSettings, Mode, Obstacle, ObstacleShape, Pose, Solver, SolverSettings,
};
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
            // Obstacles of every kind around the tip, one of them moving every solve.
            let tip = solver.start_pose(0).translation;
            let cloud: Vec<DVec3> = (0..200)
                .map(|i| {
                    let t = f64::from(i) * 0.7;
                    DVec3::new(t.sin(), (1.3 * t).cos(), (0.7 * t).sin()) * 0.08
                })
                .collect();
            let hull = ConvexHull::build(&cloud, &HullSettings::default()).unwrap();
            // Two convex parts, as a decomposed mesh has.
            let parts = vec![hull.clone(), hull.clone()];
            let at = |d: DVec3| Pose::new(DMat3::IDENTITY, tip + d);
            let scene = solver.scene_mut();
            scene
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 1,
                    shape: ObstacleShape::Sphere { radius_m: 0.05 },
                    pose: at(DVec3::new(0.0, 0.2, 0.0)),
                })
                .unwrap();
            scene
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 2,
                    shape: ObstacleShape::Box {
                        half_extents_m: DVec3::splat(0.04),
                    },
                    pose: at(DVec3::new(0.0, -0.2, 0.1)),
                })
                .unwrap();
            scene
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 3,
                    shape: ObstacleShape::hull(hull),
                    pose: at(DVec3::new(0.15, 0.0, 0.15)),
                })
                .unwrap();
            scene
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 4,
                    shape: ObstacleShape::Capsule {
                        half_length_m: 0.1,
                        radius_m: 0.02,
                    },
                    pose: at(DVec3::new(-0.2, 0.0, 0.0)),
                })
                .unwrap();
            scene
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 5,
                    shape: ObstacleShape::Cylinder {
                        half_height_m: 0.1,
                        radius_m: 0.03,
                    },
                    pose: at(DVec3::new(0.15, 0.1, -0.1)),
                })
                .unwrap();
            // Mesh parts the tip's link may touch (the other links keep their clearance).
            let tip_link = solver.model().chains()[0].tip;
            solver
                .scene_mut()
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::of(&[tip_link]).unwrap(),
                    id: 6,
                    shape: ObstacleShape::Convex(parts.into()),
                    pose: at(DVec3::new(0.05, 0.0, -0.05)),
                })
                .unwrap();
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
                // The sphere sweeps through the arm's space, through contact and out.
                let sweep = DVec3::new(0.0, 0.2 - 0.0004 * k as f64, 0.0);
                solver.scene_mut().set_pose(1, at(sweep)).unwrap();
                solver.solve(&goals, &mut out).unwrap();
                if k == 500 {
                    solver.set_configuration(&start).unwrap();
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
