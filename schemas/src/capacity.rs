//! Fixed capacities of every message and the schema version that clients check on connect.

/// Version of this set of message layouts and services. Bumped on any change of a message's
/// layout or meaning or of the services of an instance; a client refuses a service whose
/// version differs, naming both.
pub const SCHEMA_VERSION: u32 = 8;

/// Most degrees of freedom a robot may have.
pub const MAX_DOF: usize = 16;

/// Most robot links the status names ([`RobotInfo::link_names`](crate::RobotInfo::link_names)),
/// and the width of a shape command's touch mask ([`ShapeCommand::touch_links`](crate::ShapeCommand::touch_links)):
/// bit `i` is the `i`-th name.
pub const MAX_LINKS: usize = 64;

/// Most end-effector chains a robot may have.
pub const MAX_CHAINS: usize = 4;

/// Most obstacle poses in one transforms sample.
pub const MAX_OBSTACLE_POSES: usize = 64;

/// Bytes of a name (joint, link, robot) including its zero padding.
pub const NAME_LEN: usize = 64;

/// Objective terms a service may have: the capacity of [`Goal::weights`](crate::Goal::weights)
/// and [`RobotInfo::term_names`](crate::RobotInfo::term_names). A service tells its own count
/// in [`RobotInfo::term_count`](crate::RobotInfo::term_count), so adding a term to the
/// solver changes no layout.
pub const MAX_TERMS: usize = 16;

/// Largest position coordinate (m) a wire pose may have: anything farther is a unit or
/// frame mistake, refused before it reaches the solver.
pub const MAX_COORDINATE_M: f64 = 1.0e6;

/// Most points of one point-cloud obstacle sample.
pub const MAX_CLOUD_POINTS: usize = 1 << 21;

/// Buckets of the solve-time histogram in the status message.
pub const HISTOGRAM_BUCKETS: usize = 128;

/// Most links that carry capsules in a [`RobotModelView`](crate::RobotModelView) and a
/// [`ViewFrame`](crate::ViewFrame).
pub const MAX_VIEW_LINKS: usize = 64;

/// Most capsules in a [`RobotModelView`](crate::RobotModelView).
pub const MAX_VIEW_CAPSULES: usize = 128;

/// Most obstacle parts in a [`SceneView`](crate::SceneView).
pub const MAX_VIEW_PARTS: usize = 256;

/// Most hull vertices in the slice of a [`SceneView`](crate::SceneView).
pub const MAX_VIEW_VERTICES: usize = 1 << 14;

/// Highest rate of [`ViewFrame`](crate::ViewFrame)s and [`SceneView`](crate::SceneView)s of a
/// moving scene (Hz): what a viewer draws, a fraction of the solver's rate.
pub const VIEW_FRAME_RATE_HZ: u32 = 30;

/// Most viewers reading an instance's view topics at once (each view sample is kept once per
/// reader, and a scene view may hold [`MAX_VIEW_VERTICES`] vertices).
pub const MAX_VIEWERS: usize = 8;
