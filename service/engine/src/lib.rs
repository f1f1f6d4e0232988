//! CollisionIK engine: robot kinematics, collision scene, objective terms and the per-instant
//! solver. Pure math: no IPC, no unsafe code, no allocation per solve.
//!
//! # Numeric types
//!
//! Everything here is `f64`. Kinematics and the optimizer need it: gradients are checked
//! against finite differences to 1e-5 and poses against independent references to 1e-9 m,
//! which `f32` cannot resolve. The vector types are glam's `DVec3`/`DMat3`/`DQuat` (glam
//! 0.33, the one parry's `glamx` builds on, so there is a single glam in the tree); the
//! collision scene uses `parry3d-f64`, parry3d's 64-bit build, so link frames pass to the
//! distance queries with no conversion. nalgebra is used for the dense linear algebra
//! (decompositions) that glam does not offer.
//!
//! # Layers
//!
//! `robot` (model, forward kinematics, Jacobians) is at the bottom; `objective` (one table
//! of terms, one file per term) reads the kinematics; the robot package (`cik.toml`,
//! [`Robot`]) sits on both (its `[weights]` keys are the terms' names); `optimizer` sees only
//! slices and callbacks; `solver` ties them together. Where robots are found by name is the
//! caller's choice ([`RobotSearchPath`]): the library knows no folder of its own.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod config;
mod escape;
mod groove;
mod objective;
mod optimizer;
mod robot;
mod scene;
mod solver;

pub use config::{
    CONFIG_FILE, CapsuleOverride, ChainConfig, CollisionConfig, DisabledPair, EndEffector,
    GroupState, Robot, RobotConfig, RobotLoadError, RobotSearchPath, SceneConfig,
    SelfCollisionConfig, SphereConfig, Srdf, SrdfLoadError, WeightsConfig,
};
pub use escape::{
    DeadEndDetector, Escape, EscapeCounts, EscapePhase, EscapePlanError, EscapeRequest,
    EscapeSettings, EscapeSettingsError, InlineEscape, JointPath, PathCheck, Planner,
    PlanningWorld, RrtSettings, collision_free_ik, rrt_connect, shortcut_and_smooth,
};
pub use glam;
pub use groove::Groove;
// The objective, its term list and every term's type (one per row of the term table).
pub use objective::*;
pub use optimizer::{BoxOptimizer, Budget, OptimizerReport, ProjectedLbfgs, Termination};
pub use robot::{
    Chain, ChainSpec, DofMismatchError, HeldJoint, Joint, JointKind, Kinematics, Link,
    LinkCollision, LinkGeometry, LinkId, MeshLoadError, MeshResolver, Pose, RobotModel,
    UrdfLoadError,
};
pub use scene::{
    Ball, CapsuleSource, CollisionScene, ConvexHull, DecomposeError, DecomposeSettings, EnvPair,
    FittedCapsule, HullBuildError, HullSettings, LinkCapsule, MAX_COORDINATE_M,
    MAX_OBSTACLE_EXTENT_M, MeshBuildError, Obstacle, ObstacleAddError, ObstacleId, ObstacleShape,
    ObstacleUpdateError, Proximity, SCENE_CLOUD_FLAT_M, SPLIT_VOLUME_RATIO, SceneCloud,
    SceneCloudBuildError, SceneCloudBuilder, SceneCloudSettings, SceneCloudSettingsError,
    SceneSettings, TouchLinks, TriangleMesh, capsule_obstacle, capsule_volume_m3,
    closest_between_segments, closest_on_segment, decompose_mesh, fit_capsule, fit_link_capsules,
    pair_cost, self_collision_pairs,
};
#[allow(deprecated)]
pub use solver::ResetError;
pub use solver::{
    EeGoal, FlooredSelfPair, GoalFrame, Mode, SetConfigurationError, SettingsError, SolveError,
    SolveStatus, Solver, SolverCreateError, SolverSettings,
};
