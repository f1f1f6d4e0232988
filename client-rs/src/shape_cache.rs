//! The obstacles this client added, kept so that they can be sent again to a service that
//! restarted: a shape command is state, not an event.

use std::collections::BTreeMap;

use cik_schemas::{ObstaclePose, ShapeCommand};

use crate::connection::Connection;

/// The last shape command (with its points) of every obstacle this client added and did not
/// remove, by id; moves update their poses.
#[derive(Debug, Default)]
pub(crate) struct ShapeCache {
    shapes: BTreeMap<u32, (ShapeCommand, Vec<[f64; 3]>)>,
}

impl ShapeCache {
    /// Whether obstacle `id` was added and not removed.
    pub(crate) fn knows(&self, id: u32) -> bool {
        self.shapes.contains_key(&id)
    }

    /// Records an add (or replace) command the service took.
    pub(crate) fn added(&mut self, cmd: ShapeCommand, points: &[[f64; 3]]) {
        self.shapes.insert(cmd.id, (cmd, points.to_vec()));
    }

    /// Forgets a removed obstacle.
    pub(crate) fn removed(&mut self, id: u32) {
        self.shapes.remove(&id);
    }

    /// Records the poses of a transforms sample the service took.
    pub(crate) fn moved(&mut self, poses: &[ObstaclePose]) {
        for sent in poses {
            if let Some((cmd, _)) = self.shapes.get_mut(&sent.id) {
                cmd.pose = sent.pose;
            }
        }
    }

    /// Sends every obstacle again, at its last pose, over a fresh connection (best effort: a
    /// command the new service does not take is lost as it would have been by a restart).
    pub(crate) fn replay(&self, connection: &mut Connection) {
        for (cmd, points) in self.shapes.values() {
            let _ = connection.send_shape(*cmd, points);
        }
    }
}
