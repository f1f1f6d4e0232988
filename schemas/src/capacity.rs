//! Fixed capacities of every message and the schema version that clients check on connect.

/// Version of this set of message layouts. Bumped on any change of a message's layout or
/// meaning; a client refuses a service whose version differs.
pub const SCHEMA_VERSION: u32 = 1;

/// Most degrees of freedom a robot may have.
pub const MAX_DOF: usize = 16;

/// Most end-effector chains a robot may have.
pub const MAX_CHAINS: usize = 4;
