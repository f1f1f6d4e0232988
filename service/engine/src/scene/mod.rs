//! Collision scene: link capsules, obstacles (primitives and simplified hulls), broad phase,
//! narrow phase and the active set; scene clouds segmented into convex parts.

mod acm;
mod capsule;
mod capsule_fit;
mod collision_scene;
mod decomposition;
mod hull;
mod id_hash;
mod kdop;
mod mesh;
mod narrow;
mod obstacle;
mod proximity_capsule_box;
mod proximity_capsule_cylinder;
mod scene_cloud;
mod segment;
mod support_plane;
mod voxel_grid;

pub use acm::self_collision_pairs;
pub use capsule::{CapsuleSource, LinkCapsule, SPLIT_VOLUME_RATIO, fit_link_capsules};
pub use capsule_fit::{Ball, FittedCapsule, capsule_volume_m3, fit_capsule};
pub use collision_scene::{
    CollisionScene, EnvPair, ObstacleAddError, ObstacleUpdateError, SceneSettings, pair_cost,
};
pub use decomposition::{DecomposeError, DecomposeSettings, decompose_mesh};
pub use hull::{ConvexHull, HullBuildError, HullSettings, MAX_COORDINATE_M};
pub use mesh::{MeshBuildError, TriangleMesh};
pub(crate) use narrow::capsule_obstacle_lower_bound_m;
pub use narrow::{Proximity, capsule_obstacle};
pub use obstacle::{MAX_OBSTACLE_EXTENT_M, Obstacle, ObstacleId, ObstacleShape, TouchLinks};
pub use scene_cloud::{
    SCENE_CLOUD_FLAT_M, SceneCloud, SceneCloudBuildError, SceneCloudBuilder, SceneCloudSettings,
    SceneCloudSettingsError,
};
pub use segment::{closest_between_segments, closest_on_segment};
