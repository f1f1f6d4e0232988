//! Collision avoidance: term gradients, recovery from penetration, a fast sphere swept through
//! the arm, and the allowed-collision matrix.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    CollisionScene, ConvexHull, EeGoal, HullSettings, Kinematics, Objective, Obstacle,
    ObstacleShape, Pose, SceneSettings, Solver, SolverSettings, Term, Weights, fit_link_capsules,
};
use common::{ROBOTS, error_and_scale, fourth_order_gradient, random_q, robot, solver_10ms};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn sphere(id: u32, centre: DVec3, radius_m: f64) -> Obstacle {
    Obstacle {
        padding_m: 0.0,
        touch_links: cik_engine::TouchLinks::NONE,
        id,
        shape: ObstacleShape::Sphere { radius_m },
        pose: Pose::new(DMat3::IDENTITY, centre),
    }
}

/// A few obstacles of every kind around `centre`.
fn mixed_obstacles(centre: DVec3, rng: &mut ChaCha8Rng) -> Vec<Obstacle> {
    let mut jitter = || {
        DVec3::new(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
        )
    };
    let cloud: Vec<DVec3> = (0..400).map(|_| jitter() * 0.3).collect();
    let hull = ConvexHull::build(&cloud, &HullSettings::default()).unwrap();
    vec![
        Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: 5,
            shape: ObstacleShape::Convex(channel_parts().to_vec().into()),
            pose: Pose::from_quat(DQuat::from_rotation_y(0.3), centre + jitter()),
        },
        sphere(0, centre + jitter(), 0.05),
        Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: 1,
            shape: ObstacleShape::Box {
                half_extents_m: DVec3::new(0.05, 0.08, 0.04),
            },
            pose: Pose::from_quat(DQuat::from_rotation_z(0.4), centre + jitter()),
        },
        Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: 2,
            shape: ObstacleShape::Capsule {
                half_length_m: 0.1,
                radius_m: 0.03,
            },
            pose: Pose::from_quat(DQuat::from_rotation_x(0.7), centre + jitter()),
        },
        Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: 3,
            shape: ObstacleShape::hull(hull),
            pose: Pose::new(DMat3::IDENTITY, centre + jitter()),
        },
        Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: 4,
            shape: ObstacleShape::Cylinder {
                half_height_m: 0.08,
                radius_m: 0.04,
            },
            pose: Pose::from_quat(DQuat::from_rotation_y(1.1), centre + jitter()),
        },
    ]
}

/// The convex parts of a U-shaped channel mesh (decomposed once: it takes a while).
fn channel_parts() -> &'static [ConvexHull] {
    static PARTS: std::sync::OnceLock<Vec<ConvexHull>> = std::sync::OnceLock::new();
    PARTS.get_or_init(|| {
        let (v, t) = common::channel_mesh();
        cik_engine::TriangleMesh::new(v, t)
            .unwrap()
            .convex_parts(&cik_engine::DecomposeSettings::default())
            .unwrap()
    })
}

/// `groove(chi)` from exact distances at `q`: the paper's term evaluated without the witness model.
fn exact_env_term(model: &cik_engine::RobotModel, scene: &mut CollisionScene, q: &[f64]) -> f64 {
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    scene.update(&kin);
    let chi: f64 = scene
        .pairs()
        .iter()
        .map(|p| cik_engine::pair_cost(p.distance_m).0)
        .sum();
    cik_engine::Groove::ENV_COLLISION.value(chi)
}

/// One scene per robot and random configuration (`per_robot` of each): the robot's model, its
/// link capsules, the configuration and its kinematics, and an empty scene of `settings`
/// around those capsules; `fill` gets them with the tip's position.
fn random_scenes(
    rng: &mut ChaCha8Rng,
    settings: SceneSettings,
    per_robot: usize,
    mut fill: impl FnMut(&mut ChaCha8Rng, RandomScene<'_>),
) {
    for name in ROBOTS {
        let r = robot(name);
        let model = &r.model;
        let capsules = fit_link_capsules(model, |l| r.config.link_radius_m(l), |_| None);
        for _ in 0..per_robot {
            let q = random_q(model, rng);
            let mut kin = Kinematics::new(model);
            kin.update(model, &q).unwrap();
            let tip = kin.link_pose(model.chains()[0].tip).translation;
            let scene = CollisionScene::new(capsules.clone(), settings);
            fill(
                rng,
                RandomScene {
                    name,
                    model,
                    capsules: &capsules,
                    q,
                    kin,
                    tip,
                    scene,
                },
            );
        }
    }
}

struct RandomScene<'a> {
    name: &'a str,
    model: &'a cik_engine::RobotModel,
    capsules: &'a [cik_engine::LinkCapsule],
    q: Vec<f64>,
    kin: Kinematics,
    tip: DVec3,
    scene: CollisionScene,
}

#[test]
fn env_term_gradient_matches_differences_of_the_exact_distances() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut checked = 0;
    // A wide margin and room for every obstacle keep the active set fixed under the
    // differences, so the exact term is smooth.
    let settings = SceneSettings {
        margin_m: 20.0,
        max_active: 8,
        capacity: 16,
    };
    random_scenes(&mut rng, settings, 25, |rng, s| {
        let RandomScene {
            name,
            model,
            capsules,
            q,
            kin,
            tip,
            mut scene,
        } = s;
        for o in mixed_obstacles(tip * 0.7, rng) {
            scene.add(o).unwrap();
        }
        scene.update(&kin);
        // Away from contact: every pair at least 1 cm clear.
        if scene.pairs().iter().any(|p| p.distance_m < 0.01) {
            return;
        }
        let mut weights = Weights([0.0; Term::COUNT]);
        weights.set(Term::EnvCollision, 1.0);
        let mut obj = Objective::new(model, &q, weights, vec![f64::NEG_INFINITY]);
        obj.set_collision_model(capsules.to_vec(), Vec::new(), 64);
        obj.set_env_pairs(scene.pairs());
        let mut grad = vec![0.0; model.dof()];
        let value = obj.evaluate_terms(model, &q, &mut grad, &[Term::EnvCollision]);
        assert!(
            (value - exact_env_term(model, &mut scene, &q)).abs() < 1e-9 * (1.0 + value.abs()),
            "{name}: model differs from exact at its own point"
        );
        let h = 1e-6;
        let mut fd = vec![0.0; model.dof()];
        for i in 0..model.dof() {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            fd[i] = (exact_env_term(model, &mut scene, &qp)
                - exact_env_term(model, &mut scene, &qm))
                / (2.0 * h);
        }
        let (diff, scale) = error_and_scale(&grad, &fd);
        assert!(
            diff <= 1e-5 * scale.max(1e-6),
            "{name}: relative error {:e}\n{grad:?}\n{fd:?}",
            diff / scale
        );
        checked += 1;
    });
    assert!(
        checked >= 20,
        "only {checked} configurations were away from contact"
    );
}

#[test]
fn self_collision_gradient_matches_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut active = 0;
    for name in ROBOTS {
        let r = robot(name);
        let model = &r.model;
        let solver = Solver::for_robot(&r, SolverSettings::default()).unwrap();
        let capsules = solver.scene().capsules().to_vec();
        let pairs = cik_engine::self_collision_pairs(model, &capsules, 500, 0.15);
        let mut weights = Weights([0.0; Term::COUNT]);
        weights.set(Term::SelfCollision, 1.0);
        let mut obj = Objective::new(model, &r.config.start, weights, vec![f64::NEG_INFINITY]);
        obj.set_collision_model(capsules, pairs, 0);
        let mut grad = vec![0.0; model.dof()];
        let mut scratch = vec![0.0; model.dof()];
        for _ in 0..400 {
            let q = random_q(model, &mut rng);
            let v = obj.evaluate_terms(model, &q, &mut grad, &[Term::SelfCollision]);
            if v == 0.0 {
                continue;
            }
            active += 1;
            // Fourth-order central differences (the closest points of two segments switch
            // between their interiors and ends, where the distance is only once
            // differentiable; the wider stencil keeps its error well below the tolerance).
            let fd = fourth_order_gradient(&q, 1e-5, |qd| {
                obj.evaluate_terms(model, qd, &mut scratch, &[Term::SelfCollision])
            });
            let (diff, scale) = error_and_scale(&grad, &fd);
            assert!(
                diff <= 1e-5 * scale.max(1e-3),
                "{name}: relative error {:e} at value {v}\n{grad:?}\n{fd:?}",
                diff / scale
            );
        }
    }
    assert!(
        active >= 20,
        "the self-collision term was active in only {active} samples"
    );
}

fn ur5_solver() -> (Solver, Vec<f64>) {
    let r = robot("ur5");
    (solver_10ms(&r), r.config.start.clone())
}

/// Midpoint of the forearm capsule at the starting configuration.
fn forearm_point(solver: &Solver, start: &[f64]) -> DVec3 {
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, start).unwrap();
    let forearm = model.link_id("forearm_link").unwrap();
    let cap = solver
        .scene()
        .capsules()
        .iter()
        .find(|c| c.link == forearm)
        .unwrap();
    let (a, b) = cap.world_segment(kin.link_pose(forearm));
    (a + b) * 0.5
}

#[test]
fn a_link_started_inside_an_obstacle_gets_out() {
    for shape in ["sphere", "box", "hull"] {
        let (mut solver, start) = ur5_solver();
        let centre = forearm_point(&solver, &start);
        let obstacle = match shape {
            "sphere" => sphere(7, centre + DVec3::new(0.0, 0.0, 0.03), 0.06),
            "box" => Obstacle {
                padding_m: 0.0,
                touch_links: cik_engine::TouchLinks::NONE,
                id: 7,
                shape: ObstacleShape::Box {
                    half_extents_m: DVec3::splat(0.05),
                },
                pose: Pose::new(DMat3::IDENTITY, centre),
            },
            _ => {
                let cube: Vec<DVec3> = (0..8)
                    .map(|i| {
                        DVec3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2))
                            * 0.1
                            - 0.05
                    })
                    .collect();
                Obstacle {
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                    id: 7,
                    shape: ObstacleShape::hull(
                        ConvexHull::build(&cube, &HullSettings::default()).unwrap(),
                    ),
                    pose: Pose::new(DMat3::IDENTITY, centre),
                }
            }
        };
        solver.scene_mut().add(obstacle).unwrap();
        let mut q = vec![0.0; 6];
        let first = solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
        assert!(
            first.min_distance_m < 0.0,
            "{shape}: the test must start in contact"
        );
        let mut out_after = None;
        for k in 0..200 {
            let s = solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
            if s.min_distance_m >= 0.0 {
                out_after = Some(k);
                break;
            }
        }
        let k = out_after.unwrap_or_else(|| panic!("{shape}: still in contact after 200 solves"));
        assert!(k < 200, "{shape}");
    }
}

#[test]
fn a_fast_sphere_swept_through_the_arm_is_avoided_while_the_goal_is_held() {
    let (mut solver, start) = ur5_solver();
    let target = forearm_point(&solver, &start);
    // 1 m/s at dt = 10 ms: 1 cm per solve, straight through the forearm, from 60 cm away.
    let dir = DVec3::new(0.0, 1.0, 0.2).normalize();
    let from = target - dir * 0.6;
    solver.scene_mut().add(sphere(1, from, 0.05)).unwrap();
    let mut q = vec![0.0; 6];
    let mut closest = f64::INFINITY;
    for k in 0..120 {
        let centre = from + dir * (0.01 * k as f64);
        solver
            .scene_mut()
            .set_pose(1, Pose::new(DMat3::IDENTITY, centre))
            .unwrap();
        let s = solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
        closest = closest.min(s.min_distance_m);
        assert!(
            s.min_distance_m >= 0.0,
            "solve {k}: penetration {} m",
            s.min_distance_m
        );
    }
    assert!(
        closest < 0.1,
        "the sphere must come close for the test to mean anything ({closest})"
    );
}

#[test]
fn obstacles_far_beyond_the_margin_are_dropped_and_only_the_costliest_are_kept() {
    let (mut solver, start) = ur5_solver();
    let near = forearm_point(&solver, &start);
    for i in 0..5 {
        solver
            .scene_mut()
            .add(sphere(
                i,
                near + DVec3::new(0.0, 0.0, 0.15 + 0.05 * f64::from(i)),
                0.03,
            ))
            .unwrap();
    }
    solver
        .scene_mut()
        .add(sphere(99, DVec3::new(5.0, 5.0, 5.0), 0.1))
        .unwrap();
    let mut q = vec![0.0; 6];
    solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
    let scene = solver.scene();
    let caps = scene.capsules().len();
    // The paper's N = 3 costliest, the cut between the third and the fourth faded: at most
    // twice N obstacles, N of them at most wholly (share 1), and whole only above the cut.
    assert!(scene.pairs().len() <= 6 * caps && !scene.pairs().is_empty());
    let whole = scene.pairs().iter().filter(|p| p.share >= 1.0).count();
    assert!(whole <= 3 * caps, "{whole} pairs wholly kept");
    assert!(scene.pairs().iter().any(|p| p.share < 1.0), "no fade");
    let far_pairs = scene
        .pairs()
        .iter()
        .filter(|p| p.obstacle_point.length() > 4.0)
        .count();
    assert_eq!(far_pairs, 0, "an obstacle 8 m away reached the active set");
}

#[test]
fn allowed_collision_matrix_drops_adjacent_and_rigid_pairs() {
    for name in ROBOTS {
        let r = robot(name);
        let solver = Solver::for_robot(&r, SolverSettings::default()).unwrap();
        let caps = solver.scene().capsules();
        let pairs = cik_engine::self_collision_pairs(&r.model, caps, 2000, 0.15);
        for &(i, j) in &pairs {
            let (li, lj) = (caps[i].link, caps[j].link);
            let links = r.model.links();
            assert!(
                li != lj && links[li].parent != Some(lj) && links[lj].parent != Some(li),
                "{name}: adjacent pair checked"
            );
        }
        // No pair the matrix keeps overlaps at the starting configuration (else the start
        // would already be a self-collision).
        let mut obj = Objective::new(
            &r.model,
            &r.config.start,
            Weights::default(),
            vec![f64::NEG_INFINITY],
        );
        obj.set_collision_model(caps.to_vec(), pairs, 0);
        let mut g = vec![0.0; r.model.dof()];
        obj.evaluate(&r.model, &r.config.start, &mut g);
        assert!(
            obj.self_distance_m() > 0.0,
            "{name}: start in self-collision ({})",
            obj.self_distance_m()
        );
    }
}

/// The active set and minimum distance by brute force: every capsule against every obstacle
/// with the exact narrow phase, the `max_active` costliest obstacles kept and those whose
/// cost is above half the cut (the mean cost of the `max_active`-th and the next), at most
/// twice `max_active`.
fn brute_force_active_set(
    scene: &CollisionScene,
    kin: &Kinematics,
) -> (f64, Vec<(u32, usize, f64)>) {
    let margin = scene.settings().margin_m;
    let mut min = f64::INFINITY;
    let mut scored = Vec::new();
    for o in scene.obstacles() {
        let ppose = parry3d_f64::math::Pose::from_parts(
            o.pose.translation,
            DQuat::from_mat3(&o.pose.rotation).normalize(),
        );
        let mut cost = 0.0;
        let mut pairs = Vec::new();
        for c in scene.capsules() {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            let p =
                cik_engine::capsule_obstacle(a, b, c.radius_m, &o.shape, &o.pose, &ppose, margin);
            if let Some(p) = p {
                cost += cik_engine::pair_cost(p.distance_m).0;
                min = f64::min(min, p.distance_m);
                pairs.push((o.id, c.link, p.distance_m));
            }
        }
        if !pairs.is_empty() {
            scored.push((cost, pairs));
        }
    }
    scored.sort_by(|x, y| y.0.total_cmp(&x.0));
    let n = scene.settings().max_active;
    if scored.len() > n {
        let cut = 0.5 * (scored[n - 1].0 + scored[n].0);
        scored.retain(|(cost, _)| *cost > 0.5 * cut);
    }
    scored.truncate(2 * n);
    let mut pairs: Vec<_> = scored.into_iter().flat_map(|(_, p)| p).collect();
    pairs.sort_by(|x, y| x.2.total_cmp(&y.2));
    (min, pairs)
}

#[test]
fn bounds_skip_pairs_without_changing_the_active_set_or_the_minimum() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let (mut skipped, mut total) = (0, 0);
    // The default margin and active-set size, room for the obstacles.
    let settings = SceneSettings {
        capacity: 64,
        ..SceneSettings::default()
    };
    random_scenes(&mut rng, settings, 20, |rng, s| {
        let RandomScene {
            name,
            kin,
            tip,
            mut scene,
            ..
        } = s;
        // Four clutters of every kind, near the arm and up to a metre and more away.
        for k in 0..4 {
            let centre = tip * (0.3 + 0.4 * f64::from(k));
            for mut o in mixed_obstacles(centre, rng) {
                o.id += 10 * k;
                scene.add(o).unwrap();
            }
        }
        scene.update(&kin);
        let (min, expected) = brute_force_active_set(&scene, &kin);
        assert_eq!(scene.min_distance_m(), min, "{name}: minimum distance");
        let mut got: Vec<_> = scene.pairs().iter().map(|p| p.distance_m).collect();
        got.sort_by(f64::total_cmp);
        let want: Vec<_> = expected.iter().map(|p| p.2).collect();
        assert_eq!(got, want, "{name}: active pairs");
        let all = scene.capsules().len() * scene.len();
        skipped += all - scene.exact_pairs();
        total += all;
    });
    assert!(
        skipped * 4 > total,
        "the bounds skipped only {skipped} of {total} pairs"
    );
}

#[test]
fn moved_removed_and_added_obstacles_keep_the_active_set_exact() {
    // The broad phase keeps its hits while the arm stays inside a slightly larger box and no
    // tree leaf moved, and refits only the moved leaves' paths: after every kind of change
    // its active set and minimum must still be those of the same obstacles in a scene built
    // afresh, and of every obstacle checked exactly, in penetration too (where the bounds
    // must hold the push-out depths of boxes, cylinders and hulls).
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let settings = SceneSettings {
        capacity: 256,
        ..SceneSettings::default()
    };
    let (mut penetrating, mut non_empty, mut steps) = (0, 0, 0);
    random_scenes(&mut rng, settings, 3, |rng, s| {
        let RandomScene {
            name,
            model,
            capsules,
            mut q,
            mut kin,
            tip,
            mut scene,
        } = s;
        let mut homes = Vec::new();
        for k in 0..4 {
            // Along the arm, from its links out to beyond the margin.
            let centre = tip * (0.3 + 0.5 * f64::from(k));
            for mut o in mixed_obstacles(centre, rng) {
                o.id += 10 * k;
                homes.push((o.id, o.pose.translation));
                scene.add(o).unwrap();
            }
        }
        // Far obstacles that the tree must keep out.
        for i in 0..150u32 {
            let t = f64::from(i);
            let at = DVec3::new(4.0 + t * 0.1, (t * 0.7).sin() * 5.0, (t * 0.3).cos());
            homes.push((1000 + i, at));
            scene.add(sphere(1000 + i, at, 0.1)).unwrap();
        }
        for step in 0..60u32 {
            // Every obstacle moves: mostly within the leaves' slack, a few far (some from
            // the far field into the arm's reach), and the arm moves a little.
            for &(id, home) in &homes {
                let jump = if rng.random_bool(0.05) {
                    DVec3::new(
                        rng.random_range(-4.0..0.5),
                        rng.random_range(-0.5..0.5),
                        rng.random_range(-0.5..0.5),
                    )
                } else {
                    DVec3::splat(0.01 * (f64::from(step) * 0.3).sin())
                };
                let pose = Pose::new(DMat3::from_rotation_z(0.01 * f64::from(step)), home + jump);
                scene.set_pose(id, pose).unwrap();
            }
            if step % 10 == 5 {
                // Remove an obstacle and add it back elsewhere.
                let (id, home) = homes[step as usize % homes.len()];
                let mut o = scene.remove(id).unwrap();
                o.pose = Pose::new(DMat3::IDENTITY, home + DVec3::new(0.0, 0.0, 0.1));
                scene.add(o).unwrap();
            }
            for (v, j) in q.iter_mut().zip(model.joints()) {
                *v = (*v + rng.random_range(-0.02..0.02)).clamp(j.lower, j.upper);
            }
            kin.update(model, &q).unwrap();
            let mut fresh = CollisionScene::new(capsules.to_vec(), settings);
            for o in scene.obstacles() {
                fresh.add(o).unwrap();
            }
            fresh.update(&kin);
            let sorted = |scene: &CollisionScene| {
                let mut d: Vec<_> = scene.pairs().iter().map(|p| p.distance_m).collect();
                d.sort_by(f64::total_cmp);
                d
            };
            // Twice, as a solve does: the second may reuse the first's hits.
            for _ in 0..2 {
                scene.update(&kin);
                let got = sorted(&scene);
                let at = format!("{name} step {step}");
                assert_eq!(
                    scene.min_distance_m(),
                    fresh.min_distance_m(),
                    "{at}: minimum"
                );
                assert_eq!(got, sorted(&fresh), "{at}: active pairs");
                let (min, expected) = brute_force_active_set(&scene, &kin);
                assert_eq!(scene.min_distance_m(), min, "{at}: exact minimum");
                let want: Vec<_> = expected.iter().map(|p| p.2).collect();
                assert_eq!(got, want, "{at}: exact active pairs");
                penetrating += usize::from(min < 0.0);
                non_empty += usize::from(!got.is_empty());
                steps += 1;
            }
        }
    });
    assert!(
        non_empty * 2 > steps && penetrating * 10 > steps,
        "of {steps} updates {non_empty} met obstacles, {penetrating} in penetration"
    );
}

#[test]
fn the_environment_model_moves_continuously_as_obstacles_trade_places_in_the_active_set() {
    // Four spheres round a link, three 4 cm off and one swept from 6 to 2 cm: the swept one
    // passes the others in cost, across the active set's cut (the paper's N = 3). The pull
    // the term's model exerts (sum over pairs of share x dcost/ddistance x normal, base
    // frame) must change by little between sweep steps of 0.1 mm: with a hard cut it jumps
    // where the third place changes hands, from one sphere's normal to another's.
    let mut rng = ChaCha8Rng::seed_from_u64(43);
    let settings = SceneSettings {
        capacity: 8,
        ..SceneSettings::default()
    };
    let mut checked = 0;
    random_scenes(&mut rng, settings, 2, |_, s| {
        let RandomScene {
            name,
            capsules,
            kin,
            mut scene,
            ..
        } = s;
        let c = &capsules[capsules.len() / 2];
        let (a, b) = c.world_segment(kin.link_pose(c.link));
        if (b - a).length() < 0.05 {
            return;
        }
        let axis = (b - a).normalize();
        let u = axis.any_orthonormal_vector();
        let w = axis.cross(u);
        let mid = (a + b) * 0.5;
        let radius_m = 0.01;
        let at = |dir: DVec3, gap_m: f64| {
            Pose::new(DMat3::IDENTITY, mid + dir * (c.radius_m + radius_m + gap_m))
        };
        for (id, dir) in [(1, u), (2, w), (3, -u), (4, -w)] {
            scene
                .add(Obstacle {
                    id,
                    shape: ObstacleShape::Sphere { radius_m },
                    pose: at(dir, if id == 4 { 0.06 } else { 0.04 }),
                    padding_m: 0.0,
                    touch_links: cik_engine::TouchLinks::NONE,
                })
                .unwrap();
        }
        let pull = |scene: &CollisionScene| {
            scene.pairs().iter().fold(DVec3::ZERO, |v, p| {
                v + p.normal * (p.share * cik_engine::pair_cost(p.distance_m).1)
            })
        };
        let (mut largest, mut step) = (0.0f64, 0.0f64);
        let mut last: Option<DVec3> = None;
        for k in 0..=400 {
            let gap_m = 0.06 - 1e-4 * f64::from(k);
            scene.set_pose(4, at(-w, gap_m)).unwrap();
            scene.update(&kin);
            let v = pull(&scene);
            largest = largest.max(v.length());
            if let Some(l) = last {
                step = step.max((v - l).length());
            }
            last = Some(v);
        }
        assert!(
            step < 0.03 * largest,
            "{name}: the model's pull jumped by {step:.3} (largest {largest:.3})"
        );
        checked += 1;
    });
    assert!(checked >= 4, "only {checked} scenes checked");
}
