//! Collision-free inverse kinematics of a pose goal: damped least squares from the current
//! configuration, from perturbations of it and from random configurations, the first solution
//! within tolerance that the planning world finds free.

use std::f64::consts::PI;

use glam::{DMat3, DQuat, DVec3};
use nalgebra::{DMatrix, DVector};
use rand::Rng;

use super::rrt_connect::dist;
use super::{EscapeSettings, PlanningWorld};
use crate::robot::Kinematics;

/// Iterations of one damped-least-squares descent.
const DLS_ITERATIONS: usize = 150;

/// Of the position-first solutions, the one of least `rotation error + this * joint-space
/// distance from the seed` wins (rad per rad): a slightly worse orientation near the arm
/// rather than a slightly better one across the workspace.
const NEAR_RAD_PER_RAD: f64 = 0.02;

/// Weight of the orientation rows (m per rad) in the position-first descents, used when no
/// configuration meets both tolerances.
const POSITION_PRIORITY: f64 = 0.1;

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
/// configurations inside the limits within `pi` of `seed` (every angle of a joint once, the
/// nearest to where the arm is; a bound of `pi` about zero would miss half of a joint whose
/// range lies about `pi`, as three of jaco7's do). Of the
/// solutions found in the first free attempts, the nearest to `seed` in joint space wins (up
/// to three are compared).
///
/// A goal pose at the edge of the arm's reach may have no configuration within both
/// tolerances although its position is reachable with the orientation a little off. When no
/// attempt meets both, the descents are weighted toward position (orientation rows scaled by
/// `POSITION_PRIORITY`, then position alone from there) and the free configuration whose tip
/// is within `ik_tolerance_m` of the goal's position with the least rotation error (and near
/// the seed, see `NEAR_RAD_PER_RAD`) is returned: the pose nearest the goal that the arm can take, which is also where the
/// per-instant solver's position term pulls it.
pub fn collision_free_ik(
    world: &mut PlanningWorld,
    seed: &[f64],
    goals: &[(DVec3, DMat3)],
    settings: &EscapeSettings,
    rng: &mut impl Rng,
) -> Option<Vec<f64>> {
    let model = world.model().clone();
    let mut ik = Descent::new(&model, goals.len());
    let n = model.dof();
    let mut found: Vec<Vec<f64>> = Vec::new();
    // Position-first solutions (any rotation error), with their rotation error.
    let mut near: Option<(f64, Vec<f64>)> = None;
    let tau = std::f64::consts::TAU;
    for attempt in 0..settings.ik_attempts {
        let start: Vec<f64> = if attempt == 0 {
            seed.to_vec()
        } else if attempt <= settings.ik_attempts / 3 {
            (0..n)
                .map(|i| {
                    let j = &model.joints()[i];
                    (seed[i] + rng.random_range(-0.5..=0.5)).clamp(j.lower, j.upper)
                })
                .collect()
        } else {
            model
                .joints()
                .iter()
                .zip(seed)
                .map(|(j, s)| {
                    let (lo, hi) = (j.lower.max(s - PI).max(-tau), j.upper.min(s + PI).min(tau));
                    if lo < hi {
                        rng.random_range(lo..=hi)
                    } else {
                        lo
                    }
                })
                .collect()
        };
        let mut q = start.clone();
        let (ep, er) = ik.descend(world, &mut q, goals, settings, 1.0);
        if ep < settings.ik_tolerance_m && er < settings.ik_tolerance_rad {
            if world.is_free(&q) {
                found.push(q);
                if found.len() >= 3 {
                    break;
                }
            }
            continue;
        }
        if !found.is_empty() {
            continue;
        }
        // Position first, from the same start.
        let mut q = start;
        ik.descend(world, &mut q, goals, settings, POSITION_PRIORITY);
        let (ep, er) = ik.descend(world, &mut q, goals, settings, 0.0);
        let score = er + NEAR_RAD_PER_RAD * dist(&q, seed);
        if ep < settings.ik_tolerance_m
            && near.as_ref().is_none_or(|(best, _)| score < *best)
            && world.is_free(&q)
        {
            near = Some((score, q));
        }
    }
    found
        .into_iter()
        .min_by(|a, b| dist(a, seed).total_cmp(&dist(b, seed)))
        .or(near.map(|(_, q)| q))
}

/// The configuration one pose descent from `seed` reaches, if it puts every tip at its goal
/// within both tolerances and `world` finds it free: the goal's configuration on the arm's
/// own branch, or `None` (no restart, no position-first fallback).
pub(super) fn local_ik(
    world: &mut PlanningWorld,
    seed: &[f64],
    goals: &[(DVec3, DMat3)],
    settings: &EscapeSettings,
) -> Option<Vec<f64>> {
    let model = world.model().clone();
    let mut q = seed.to_vec();
    let (ep, er) = Descent::new(&model, goals.len()).descend(world, &mut q, goals, settings, 1.0);
    (ep < settings.ik_tolerance_m && er < settings.ik_tolerance_rad && world.is_free(&q))
        .then_some(q)
}

/// Buffers of the damped-least-squares descents.
struct Descent {
    kin: Kinematics,
    jac: Vec<[f64; 6]>,
    e: Vec<f64>,
    e_trial: Vec<f64>,
    rows: usize,
}

impl Descent {
    fn new(model: &crate::robot::RobotModel, chains: usize) -> Self {
        let rows = 6 * chains;
        Self {
            kin: Kinematics::new(model),
            jac: vec![[0.0; 6]; model.dof()],
            e: vec![0.0; rows],
            e_trial: vec![0.0; rows],
            rows,
        }
    }

    /// Damped least squares on the tip errors, orientation rows weighted by `w_rot` (m per
    /// rad; 1 for the pose, 0 for position alone), from `q` (changed in place, kept inside the
    /// limits). Stops once within tolerance (both for the pose, the position's for position
    /// alone; a weighted descent runs to its minimum); returns the largest position and rotation
    /// errors at the end.
    fn descend(
        &mut self,
        world: &PlanningWorld,
        q: &mut Vec<f64>,
        goals: &[(DVec3, DMat3)],
        settings: &EscapeSettings,
        w_rot: f64,
    ) -> (f64, f64) {
        let model = world.model();
        let (n, rows) = (model.dof(), self.rows);
        let merit = |ep: f64, er: f64| ep + 0.2 * w_rot * er;
        let mut lambda = 0.05;
        let (mut ep, mut er) = pose_error(world, &mut self.kin, q, goals, &mut self.e);
        for _ in 0..DLS_ITERATIONS {
            // A weighted descent runs to its trade-off's minimum; the others stop in tolerance.
            let done = if w_rot >= 1.0 {
                ep < settings.ik_tolerance_m && er < settings.ik_tolerance_rad
            } else {
                w_rot <= 0.0 && ep < settings.ik_tolerance_m
            };
            if done {
                break;
            }
            let mut j = DMatrix::zeros(rows, n);
            for (c, chain) in model.chains().iter().enumerate() {
                let tip = self.kin.link_pose(chain.tip).translation;
                self.kin.jacobian(model, chain.tip, tip, &mut self.jac);
                for (col, v) in self.jac.iter().enumerate() {
                    for r in 0..6 {
                        let w = if r < 3 { 1.0 } else { w_rot };
                        j[(6 * c + r, col)] = w * v[r];
                    }
                }
            }
            let ev = DVector::from_iterator(
                rows,
                self.e
                    .iter()
                    .enumerate()
                    .map(|(r, v)| if r % 6 < 3 { *v } else { w_rot * v }),
            );
            let a = &j * j.transpose() + DMatrix::identity(rows, rows) * (lambda * lambda);
            let Some(y) = a.lu().solve(&ev) else { break };
            let dq = j.transpose() * y;
            let trial: Vec<f64> = q
                .iter()
                .zip(model.joints())
                .zip(dq.iter())
                .map(|((v, jt), d)| (v + d).clamp(jt.lower, jt.upper))
                .collect();
            let (ep2, er2) = pose_error(world, &mut self.kin, &trial, goals, &mut self.e_trial);
            if merit(ep2, er2) < merit(ep, er) {
                *q = trial;
                self.e.copy_from_slice(&self.e_trial);
                (ep, er) = (ep2, er2);
                lambda = (lambda * 0.5).max(1e-4);
            } else {
                lambda *= 4.0;
                if lambda > 10.0 {
                    break;
                }
            }
        }
        (ep, er)
    }
}
