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
    clearances: BTreeMap<u32, Clearance>,
}

/// What a client set for an obstacle id beyond its shape, held across adds until removed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Clearance {
    /// Padding (m).
    pub padding_m: f64,
    /// Links allowed to touch (mask over the status's link names).
    pub touch_links: u64,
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

    /// Forgets a removed obstacle, its padding and touch links.
    pub(crate) fn removed(&mut self, id: u32) {
        self.shapes.remove(&id);
        self.clearances.remove(&id);
    }

    /// The padding and touch links set for obstacle `id` (none: 0 and no link).
    pub(crate) fn clearance(&self, id: u32) -> Clearance {
        self.clearances.get(&id).copied().unwrap_or_default()
    }

    /// Changes the clearance of obstacle `id`; returns its last command, with the new
    /// clearance, and points, if it was added.
    pub(crate) fn set_clearance(
        &mut self,
        id: u32,
        change: impl FnOnce(&mut Clearance),
    ) -> Option<(ShapeCommand, Vec<[f64; 3]>)> {
        let c = self.clearances.entry(id).or_default();
        change(c);
        let c = *c;
        self.shapes.get(&id).map(|(cmd, points)| {
            let cmd = ShapeCommand {
                padding_m: c.padding_m,
                touch_links: c.touch_links,
                ..*cmd
            };
            (cmd, points.clone())
        })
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
