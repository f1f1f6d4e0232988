//! Collision-free inverse kinematics of a pose goal: damped least squares from the current
//! configuration, from perturbations of it and from random configurations, the first solution
//! within tolerance that the planning world finds free.

use glam::{DMat3, DQuat, DVec3};
use nalgebra::{DMatrix, DVector};
use rand::Rng;

use super::{EscapeSettings, PlanningWorld};
use crate::robot::Kinematics;

/// Iterations of one damped-least-squares descent.
const DLS_ITERATIONS: usize = 150;

/// Tip error of every chain at `q`: `[dp; dw]` per chain (m, rad), and the largest position and
/// rotation errors.
fn pose_error(
    world: &PlanningWorld,
    kin: &mut Kinematics,
    q: &[f64],
    goals: &[(DVec3, DMat3)],
    e: &mut [f64],
) -> (f64, f64) {
    let model = world.model();
    let _ = kin.update(model, q);
    let (mut ep, mut er) = (0.0f64, 0.0f64);
    for (c, (chain, (p, r))) in model.chains().iter().zip(goals).enumerate() {
        let pose = kin.link_pose(chain.tip);
        let dp = *p - pose.translation;
        let mut dr = DQuat::from_mat3(r).normalize()
            * DQuat::from_mat3(&pose.rotation).normalize().conjugate();
        if dr.w < 0.0 {
            dr = -dr;
        }
        let (axis, angle) = dr.to_axis_angle();
        let w = axis * angle;
        e[6 * c..6 * c + 6].copy_from_slice(&[dp.x, dp.y, dp.z, w.x, w.y, w.z]);
        ep = ep.max(dp.length());
        er = er.max(angle.abs());
    }
    (ep, er)
}

/// A configuration that puts every chain's tip at its goal (base frame, within
/// `settings.ik_tolerance_m` / `_rad`) and that `world` finds free, or `None` after
/// `settings.ik_attempts` descents. The first descent starts at `seed` (the current state),
/// the next third at `seed` perturbed by up to 0.5 rad per joint, the rest at random
/// configurations inside the limits (within `pi` of zero). Of the solutions found in the first
/// free attempts, the nearest to `seed` in joint space wins (up to three are compared).
pub fn collision_free_ik(
    world: &mut PlanningWorld,
    seed: &[f64],
    goals: &[(DVec3, DMat3)],
    settings: &EscapeSettings,
    rng: &mut impl Rng,
) -> Option<Vec<f64>> {
    let model = world.model().clone();
    let n = model.dof();
    let rows = 6 * model.chains().len();
    let mut kin = Kinematics::new(&model);
    let mut jac = vec![[0.0; 6]; n];
    let mut e = vec![0.0; rows];
    let mut e_trial = vec![0.0; rows];
    let mut found: Vec<Vec<f64>> = Vec::new();
    let limit = |i: usize| {
        let j = &model.joints()[i];
        (
            j.lower.max(-std::f64::consts::PI),
            j.upper.min(std::f64::consts::PI),
        )
    };
    for attempt in 0..settings.ik_attempts {
        let mut q: Vec<f64> = if attempt == 0 {
            seed.to_vec()
        } else if attempt <= settings.ik_attempts / 3 {
            (0..n)
                .map(|i| {
                    let j = &model.joints()[i];
                    (seed[i] + rng.random_range(-0.5..=0.5)).clamp(j.lower, j.upper)
                })
                .collect()
        } else {
            (0..n)
                .map(|i| {
                    let (lo, hi) = limit(i);
                    if lo < hi {
                        rng.random_range(lo..=hi)
                    } else {
                        lo
                    }
                })
                .collect()
        };
        let mut lambda = 0.05;
        let (mut ep, mut er) = pose_error(world, &mut kin, &q, goals, &mut e);
        for _ in 0..DLS_ITERATIONS {
            if ep < settings.ik_tolerance_m && er < settings.ik_tolerance_rad {
                break;
            }
            let mut j = DMatrix::zeros(rows, n);
            for (c, chain) in model.chains().iter().enumerate() {
                let tip = kin.link_pose(chain.tip).translation;
                kin.jacobian(&model, chain.tip, tip, &mut jac);
                for (col, v) in jac.iter().enumerate() {
                    for r in 0..6 {
                        j[(6 * c + r, col)] = v[r];
                    }
                }
            }
            let ev = DVector::from_column_slice(&e);
            let a = &j * j.transpose() + DMatrix::identity(rows, rows) * (lambda * lambda);
            let Some(y) = a.lu().solve(&ev) else { break };
            let dq = j.transpose() * y;
            let trial: Vec<f64> = q
                .iter()
                .zip(model.joints())
                .zip(dq.iter())
                .map(|((v, jt), d)| (v + d).clamp(jt.lower, jt.upper))
                .collect();
            let (ep2, er2) = pose_error(world, &mut kin, &trial, goals, &mut e_trial);
            if ep2 + 0.2 * er2 < ep + 0.2 * er {
                q = trial;
                e.copy_from_slice(&e_trial);
                (ep, er) = (ep2, er2);
                lambda = (lambda * 0.5).max(1e-4);
            } else {
                lambda *= 4.0;
                if lambda > 10.0 {
                    break;
                }
            }
        }
        if ep < settings.ik_tolerance_m && er < settings.ik_tolerance_rad && world.is_free(&q) {
            found.push(q);
            if found.len() >= 3 {
                break;
            }
        }
    }
    let d = |q: &Vec<f64>| -> f64 { q.iter().zip(seed).map(|(a, b)| (a - b).powi(2)).sum() };
    found.into_iter().min_by(|a, b| d(a).total_cmp(&d(b)))
}
