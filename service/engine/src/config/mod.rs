//! The robot package: `robots/<name>/cik.toml` parsed, validated against its URDF, and loaded.

mod bare_urdf;
mod capsules;
mod error;
mod load;
mod schema;
mod search_path;
mod validate;

pub use error::RobotLoadError;
pub use load::Robot;
pub use schema::{
    CONFIG_FILE, CapsuleOverride, ChainConfig, CollisionConfig, RobotConfig, SceneConfig,
    SphereConfig, WeightsConfig,
};
pub use search_path::RobotSearchPath;
