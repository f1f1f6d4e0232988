//! The solve flags mean what they say: out of reach only beyond the chain's reach, blocked
//! only when a collision term holds the tip back, lagging only when the velocity bound cut
//! the step. Each with a case that must set it and one that must not.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Kinematics, Obstacle, ObstacleShape, Pose, Solver, SolverSettings};
use common::{ROBOTS, random_q, robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn solver(name: &str, dt_s: f64) -> Solver {
    Solver::for_robot(
        &robot(name),
        SolverSettings {
            dt_s,
            ..SolverSettings::default()
        },
    )
    .unwrap()
}

/// Tip pose of chain 0 at `q` (forward kinematics, not the solver's).
fn tip_at(solver: &Solver, q: &[f64]) -> Pose {
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    *kin.link_pose(model.chains()[0].tip)
}

#[test]
fn out_of_reach_is_set_beyond_the_reach_and_never_for_a_pose_the_arm_can_take() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for name in ROBOTS {
        let mut s = solver(name, 0.001);
        let start = s.current().to_vec();
        let mut q = vec![0.0; start.len()];
        // Tips of random configurations are reachable by construction: a goal there is
        // never out of reach, however far from the start (so the step lags behind it).
        let mut farthest = 0.0f64;
        let base = tip_at(&s, &start).translation;
        for _ in 0..200 {
            let tip = tip_at(&s, &random_q(s.model(), &mut rng));
            farthest = farthest.max((tip.translation - base).length());
            let goal = EeGoal::absolute(tip.translation, tip.quaternion());
            let st = s.solve(&[goal], &mut q).unwrap();
            assert!(!st.out_of_reach, "{name}: a reachable goal flagged");
            s.set_configuration(&start).unwrap();
        }
        assert!(
            farthest > 0.3,
            "{name}: the samples must spread ({farthest} m)"
        );
        // Ten metres away: no arm here spans that.
        let goal = EeGoal::absolute(base + DVec3::new(10.0, 0.0, 0.0), DQuat::IDENTITY);
        let st = s.solve(&[goal], &mut q).unwrap();
        assert!(st.out_of_reach, "{name}: a goal 10 m away is out of reach");
    }
}

#[test]
fn lagging_is_set_while_the_velocity_bound_cuts_the_step_and_cleared_once_reached() {
    for name in ROBOTS {
        let mut s = solver(name, 0.001);
        let mut q = vec![0.0; s.current().len()];
        let goal = EeGoal::relative(DVec3::new(0.05, -0.04, 0.03), DQuat::from_rotation_z(0.2));
        let first = s.solve(&[goal], &mut q).unwrap();
        assert!(first.lagging, "{name}: 7 cm in 1 ms cannot be one step");
        assert!(!first.out_of_reach && !first.blocked, "{name}: {first:?}");
        s.set_dt(0.01);
        let mut last = first;
        for _ in 0..400 {
            last = s.solve(&[goal], &mut q).unwrap();
        }
        assert!(last.position_error_m < 1e-3, "{name}: {last:?}");
        assert!(!last.lagging, "{name}: reached, yet lagging");
    }
}

#[test]
fn blocked_is_set_when_an_obstacle_holds_the_tip_back_and_not_without_it() {
    for with_obstacle in [false, true] {
        let mut s = solver("ur5", 0.01);
        let start = s.current().to_vec();
        let tip = tip_at(&s, &start);
        let offset = DVec3::new(0.0, 0.0, -0.15);
        let goal = EeGoal::relative(offset, DQuat::IDENTITY);
        if with_obstacle {
            // A sphere around the goal position: the tip cannot come within its radius.
            s.scene_mut()
                .add(Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 1,
                    shape: ObstacleShape::Sphere { radius_m: 0.06 },
                    pose: Pose::new(DMat3::IDENTITY, tip.translation + offset),
                })
                .unwrap();
        }
        let mut q = vec![0.0; start.len()];
        let mut last = None;
        for _ in 0..400 {
            let st = s.solve(&[goal], &mut q).unwrap();
            assert!(!st.out_of_reach, "{st:?}");
            last = Some(st);
        }
        let last = last.unwrap();
        if with_obstacle {
            assert!(last.position_error_m > 0.03, "{last:?}");
            assert!(
                last.blocked && !last.lagging,
                "held back, not flagged: {last:?}"
            );
        } else {
            assert!(last.position_error_m < 1e-3, "{last:?}");
            assert!(!last.blocked, "reached, yet blocked: {last:?}");
        }
    }
}
