//! Property-based fuzzing of the service's validation of wire messages: goals, poses and
//! shape commands with arbitrary field values (any bit pattern of every float, any integer)
//! are either rejected with a typed reason or turned into values the solver can trust.

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{EeGoal, GoalFrame, ObstacleShape};
use cik_schemas::{ChainGoal, Goal, MAX_CHAINS, MAX_TERMS, PoseMsg, ShapeCommand};
use proptest::prelude::*;

use crate::convert::{ShapeBuilder, build_obstacle, read_goal, read_pose};

/// Any float: arbitrary bits half of the time, otherwise the values that break code.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]),
        -2.0..2.0f64,
    ]
}

/// Small integers most of the time (near the valid values), any value otherwise.
fn int() -> impl Strategy<Value = u32> {
    prop_oneof![0..8u32, any::<u32>()]
}

fn pose() -> impl Strategy<Value = PoseMsg> {
    (
        prop::array::uniform3(float()),
        prop::array::uniform4(float()),
    )
        .prop_map(|(p, q)| PoseMsg {
            position_m: p,
            quaternion_xyzw: q,
        })
}

fn goal() -> impl Strategy<Value = Goal> {
    (
        (any::<u64>(), int(), int(), int()),
        // One weight per slot of `Goal::weights` (MAX_TERMS); a vector, since a strategy per
        // array element overflows the test thread's stack in debug builds.
        prop::collection::vec(float(), MAX_TERMS),
        prop::array::uniform4((pose(), int())),
    )
        .prop_map(|((seq, chain_count, mode, has_weights), weights, chains)| {
            let mut g = Goal {
                seq,
                chain_count,
                mode,
                has_weights,
                ..Goal::default()
            };
            g.weights.copy_from_slice(&weights);
            for (slot, (pose, frame)) in g.chains.iter_mut().zip(chains) {
                *slot = ChainGoal {
                    pose,
                    frame,
                    reserved: 0,
                };
            }
            g
        })
}

fn finite_unit(q: DQuat) -> bool {
    q.is_finite() && (q.length() - 1.0).abs() < 1e-9
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    #[test]
    fn accepted_goals_are_finite_and_unit(g in goal(), chains in 1..=MAX_CHAINS) {
        let start = EeGoal { position_m: DVec3::ZERO, rotation: DQuat::IDENTITY, frame: GoalFrame::Base };
        let mut out = vec![start; chains];
        if let Ok(req) = read_goal(&g, &mut out) {
            prop_assert_eq!(g.chain_count as usize, chains);
            for e in &out {
                prop_assert!(e.position_m.is_finite());
                prop_assert!(finite_unit(e.rotation), "{:?}", e.rotation);
            }
            if let Some(w) = req.weights {
                prop_assert!(w.0.iter().all(|v| v.is_finite() && *v >= 0.0));
            }
        }
    }

    #[test]
    fn accepted_poses_are_finite_and_unit(p in pose()) {
        if let Some(pose) = read_pose(&p) {
            prop_assert!(pose.translation.is_finite());
            prop_assert!(finite_unit(pose.quaternion()));
        }
    }

    #[test]
    fn accepted_shapes_are_valid(
        (op, id, kind) in (int(), any::<u32>(), int()),
        size in prop::array::uniform4(float()),
        padding_m in float(),
        (vertex_count, touch_links) in (0..40u32, any::<u64>()),
        pose in pose(),
        points in prop::collection::vec(prop::array::uniform3(float()), 0..40),
    ) {
        let cmd = ShapeCommand {
            seq: 1, op, id, kind, flags: 0, vertex_count, reserved: 0, size, padding_m,
            touch_links, pose,
        };
        if let Ok(o) = build_obstacle(&cmd, &points, &mut ShapeBuilder::default(), 10) {
            prop_assert!(o.touch_links.0 >> 10 == 0);
            prop_assert_eq!(o.id, id);
            prop_assert!(o.is_valid());
            prop_assert!(o.padding_m >= 0.0);
            prop_assert!(o.pose.translation.is_finite());
            prop_assert!(o.shape.bounding_radius_m().is_finite());
            if let ObstacleShape::Convex(parts) = &o.shape {
                for part in parts.iter() {
                    prop_assert!(part.vertices().iter().all(|v| v.is_finite()));
                }
            }
        }
    }

    #[test]
    fn clouds_of_random_points_never_panic(
        points in prop::collection::vec(prop::array::uniform3(-1.0..1.0f64), 0..300),
        dup in 0..4usize,
    ) {
        // Duplicated and few points included: a refusal is fine, a panic is not.
        let mut pts = points.clone();
        for _ in 0..dup {
            pts.extend_from_slice(&points);
        }
        let mut builder = ShapeBuilder::default();
        for kind in [4, 7] {
            let cmd = ShapeCommand { seq: 1, op: 1, id: 7, kind, ..ShapeCommand::default() };
            let _ = build_obstacle(&cmd, &pts, &mut builder, 10);
        }
    }
}
