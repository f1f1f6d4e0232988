//! Criterion benches: one solve along the lissajous path, and one objective + gradient
//! evaluation, per robot.

use std::hint::black_box;
use std::path::Path;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Objective, Robot, Solver, SolverSettings, Weights};
use criterion::{Criterion, criterion_group, criterion_main};

const ROBOTS: [&str; 5] = ["ur5", "sawyer", "jaco7", "iiwa7", "hubo8"];

fn robot(name: &str) -> Robot {
    Robot::from_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots")
            .join(name),
    )
    .unwrap()
}

fn solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    for name in ROBOTS {
        let r = robot(name);
        let settings = SolverSettings {
            dt_s: 0.01,
            ..SolverSettings::default()
        };
        let mut solver = Solver::for_robot(&r, settings).unwrap();
        let mut q = vec![0.0; solver.model().dof()];
        let mut k = 0usize;
        group.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                let t = k as f64 * 2.0 * std::f64::consts::PI / 400.0;
                let goal = EeGoal::relative(
                    DVec3::new(
                        0.10 * t.sin(),
                        0.20 * (1.0 - t.cos()),
                        0.10 * (2.0 * t).sin(),
                    ),
                    DQuat::from_rotation_z(0.3 * t.sin()),
                );
                black_box(solver.solve(&[goal], &mut q).unwrap());
            });
        });
    }
    group.finish();
}

fn objective(c: &mut Criterion) {
    let mut group = c.benchmark_group("objective_and_gradient");
    for name in ROBOTS {
        let r = robot(name);
        let model = r.model.clone();
        let mut obj = Objective::new(
            &model,
            &r.config.start,
            Weights::default(),
            vec![f64::NEG_INFINITY],
        );
        obj.set_goal(0, DVec3::new(0.4, 0.1, 0.4), DMat3::IDENTITY);
        let q: Vec<f64> = r.config.start.iter().map(|v| v + 0.05).collect();
        let mut grad = vec![0.0; model.dof()];
        group.bench_function(name, |b| {
            b.iter(|| black_box(obj.evaluate(&model, black_box(&q), &mut grad)))
        });
    }
    group.finish();
}

criterion_group!(benches, solve, objective);
criterion_main!(benches);
