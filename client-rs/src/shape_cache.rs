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
    paddings: BTreeMap<u32, f64>,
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

    /// Forgets a removed obstacle, and its padding.
    pub(crate) fn removed(&mut self, id: u32) {
        self.shapes.remove(&id);
        self.paddings.remove(&id);
    }

    /// The padding set for obstacle `id` (m), 0 if none.
    pub(crate) fn padding_m(&self, id: u32) -> f64 {
        self.paddings.get(&id).copied().unwrap_or(0.0)
    }

    /// Sets the padding of obstacle `id`; returns its last command, with that padding, and
    /// points, if it was added.
    pub(crate) fn set_padding(
        &mut self,
        id: u32,
        padding_m: f64,
    ) -> Option<(ShapeCommand, Vec<[f64; 3]>)> {
        self.paddings.insert(id, padding_m);
        self.shapes
            .get(&id)
            .map(|(cmd, points)| (ShapeCommand { padding_m, ..*cmd }, points.clone()))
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
