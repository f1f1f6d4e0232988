//! Property-based fuzzing of every wire message as the service and clients see it in shared
//! memory: any bytes at all, read through the accessors, never index out of bounds, never
//! panic, and never yield more entries than the capacity. (The service's validation of what
//! it reads is fuzzed in cik-service's `fuzz` module.)

use cik_schemas::{
    ChainGoal, Goal, GoalFrame, LoopStats, MAX_CHAINS, MAX_DOF, MAX_OBSTACLE_POSES, ModeMsg,
    NAME_LEN, NameMsg, ObstaclePose, ObstacleTransforms, PoseMsg, RobotInfo, SchemaVersionMsg,
    ServiceKind, ServiceName, ShapeCommand, ShapeKind, ShapeOp, Solution, SolutionFlags, Status,
};
use proptest::prelude::*;

/// The message whose bytes are `bytes` (cycled to fill it), as a peer may have written it.
fn from_bytes<T: Copy + Default>(bytes: &[u8]) -> T {
    let mut value = T::default();
    let size = size_of::<T>();
    let fill: Vec<u8> = bytes.iter().copied().cycle().take(size).collect();
    if fill.len() == size {
        // SAFETY: every cik-schemas message is `#[repr(C)]` and made only of integers, floats
        // and arrays of them (no bool, enum, reference or niche), so every bit pattern is a
        // valid value; `fill` holds exactly `size_of::<T>()` bytes and `value` is a distinct,
        // properly aligned `T`.
        #[allow(unsafe_code)]
        unsafe {
            std::ptr::copy_nonoverlapping(fill.as_ptr(), (&raw mut value).cast::<u8>(), size);
        }
    }
    value
}

fn name_ok(n: &NameMsg) {
    let s = n.as_str();
    assert!(s.len() <= NAME_LEN);
    assert!(!s.contains('\0'));
}

fn pose_read(p: &PoseMsg) -> f64 {
    p.position_m.iter().chain(&p.quaternion_xyzw).sum()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn goal_from_any_bytes(bytes in prop::collection::vec(any::<u8>(), 1..256)) {
        let g: Goal = from_bytes(&bytes);
        prop_assert!(g.chains().len() <= MAX_CHAINS);
        prop_assert_eq!(g.chains().len(), (g.chain_count as usize).min(MAX_CHAINS));
        for c in g.chains() {
            let _ = pose_read(&c.pose);
            let _ = GoalFrame::from_wire(c.frame);
        }
        let _ = ModeMsg::from_wire(g.mode);
        let c: ChainGoal = from_bytes(&bytes);
        let _ = pose_read(&c.pose);
    }

    #[test]
    fn obstacle_messages_from_any_bytes(bytes in prop::collection::vec(any::<u8>(), 1..256)) {
        let t: ObstacleTransforms = from_bytes(&bytes);
        prop_assert!(t.poses().len() <= MAX_OBSTACLE_POSES);
        prop_assert_eq!(t.poses().len(), (t.count as usize).min(MAX_OBSTACLE_POSES));
        for p in t.poses() {
            let _ = pose_read(&p.pose);
        }
        let p: ObstaclePose = from_bytes(&bytes);
        let _ = pose_read(&p.pose);
        let s: ShapeCommand = from_bytes(&bytes);
        let _ = (ShapeOp::from_wire(s.op), ShapeKind::from_wire(s.kind), pose_read(&s.pose));
    }

    #[test]
    fn solution_and_status_from_any_bytes(bytes in prop::collection::vec(any::<u8>(), 1..512)) {
        let s: Solution = from_bytes(&bytes);
        prop_assert!(s.q().len() <= MAX_DOF);
        prop_assert_eq!(s.q().len(), (s.dof as usize).min(MAX_DOF));
        let _ = s.flags.contains(SolutionFlags::CONVERGED);
        let st: Status = from_bytes(&bytes);
        name_ok(&st.robot.name);
        for n in &st.robot.joint_names {
            name_ok(n);
        }
        for c in &st.robot.chains {
            name_ok(&c.base);
            name_ok(&c.tip);
        }
        let r: RobotInfo = from_bytes(&bytes);
        name_ok(&r.name);
        let l: LoopStats = from_bytes(&bytes);
        let _ = l.histogram.iter().fold(0u64, |a, b| a.wrapping_add(*b));
        let v: SchemaVersionMsg = from_bytes(&bytes);
        let _ = v.version;
    }

    #[test]
    fn names_from_any_bytes(bytes in prop::collection::vec(any::<u8>(), NAME_LEN..=NAME_LEN)) {
        let n: NameMsg = from_bytes(&bytes);
        name_ok(&n);
    }

    #[test]
    fn names_round_trip_any_string(s in "\\PC{0,80}") {
        let n = NameMsg::new(&s);
        name_ok(&n);
        prop_assert!(s.starts_with(n.as_str()), "{:?} is not a prefix of {:?}", n.as_str(), s);
        if s.len() <= NAME_LEN && !s.contains('\0') {
            prop_assert_eq!(n.as_str(), s.as_str());
        }
    }

    #[test]
    fn enums_decode_only_known_values(v in any::<u32>()) {
        prop_assert_eq!(GoalFrame::from_wire(v).is_some(), v <= 1);
        prop_assert_eq!(ModeMsg::from_wire(v).is_some(), v <= 4);
        prop_assert_eq!(ShapeOp::from_wire(v).is_some(), (1..=3).contains(&v));
        prop_assert_eq!(ShapeKind::from_wire(v).is_some(), (1..=7).contains(&v));
    }

    #[test]
    fn service_names_from_any_instance(
        s in prop_oneof!["\\PC{0,300}", "[a-zA-Z0-9_-]{0,70}", "[a-z./ -]{1,10}"]
    ) {
        let accepted = ServiceName::new(&s);
        prop_assert_eq!(
            accepted.is_ok(),
            !s.is_empty() && s.len() <= 64 && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
        );
        if let Ok(name) = accepted {
            // Every topic of an accepted instance is a valid iceoryx2 service name.
            for kind in [ServiceKind::Goal, ServiceKind::Solution, ServiceKind::Status] {
                let topic = name.topic(kind);
                let parsed: Result<iceoryx2::prelude::ServiceName, _> = topic.as_str().try_into();
                prop_assert!(parsed.is_ok(), "{topic:?}");
            }
        }
    }
}
