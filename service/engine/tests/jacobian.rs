//! The analytic geometric Jacobian against central finite differences of forward kinematics.

use cik_engine::glam::{DMat3, DQuat, DVec3};
mod common;

use cik_engine::Kinematics;
use common::{ROBOTS, random_q, robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Rotation vector `w` with `exp([w]) = r`.
fn log_so3(r: DMat3) -> DVec3 {
    let q = DQuat::from_mat3(&r);
    let (axis, angle) = q.to_axis_angle();
    axis * angle
}

#[test]
fn jacobian_matches_central_differences_on_every_robot() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for name in ROBOTS {
        let model = robot(name).model;
        let n = model.dof();
        let mut kin = Kinematics::new(&model);
        let mut jac = vec![[0.0; 6]; n];
        for _ in 0..50 {
            let q = random_q(&model, &mut rng);
            kin.update(&model, &q).unwrap();
            for link in 0..model.links().len() {
                // A point off the link origin, fixed in the link frame.
                let local = DVec3::new(0.03, -0.02, 0.05);
                let pose = *kin.link_pose(link);
                kin.jacobian(&model, link, pose.transform_point(local), &mut jac);
                for dof in 0..n {
                    let h = 1e-6;
                    let mut qp = q.clone();
                    qp[dof] += h;
                    let mut qm = q.clone();
                    qm[dof] -= h;
                    let mut kp = Kinematics::new(&model);
                    kp.update(&model, &qp).unwrap();
                    let mut km = Kinematics::new(&model);
                    km.update(&model, &qm).unwrap();
                    let (pp, pm) = (kp.link_pose(link), km.link_pose(link));
                    let v = (pp.transform_point(local) - pm.transform_point(local)) / (2.0 * h);
                    let w = log_so3(pp.rotation * pm.rotation.transpose()) / (2.0 * h);
                    let col = jac[dof];
                    let err = (DVec3::new(col[0], col[1], col[2]) - v)
                        .length()
                        .max((DVec3::new(col[3], col[4], col[5]) - w).length());
                    assert!(
                        err < 1e-6,
                        "{name}: link {} dof {dof}: Jacobian differs by {err:e}",
                        model.links()[link].name
                    );
                }
            }
        }
    }
}

#[test]
fn columns_of_joints_that_do_not_move_a_link_are_zero() {
    let model = robot("ur5").model;
    let mut kin = Kinematics::new(&model);
    kin.update(&model, &robot("ur5").config.start).unwrap();
    let mut jac = vec![[1.0; 6]; model.dof()];
    // The base does not move at all.
    kin.jacobian(&model, 0, DVec3::ONE, &mut jac);
    assert!(jac.iter().all(|c| c.iter().all(|v| *v == 0.0)));
}
