//! A loaded robot's link capsules: fitted from its collision geometry, with the radii and the
//! `[collision.link.NAME]` overrides of its `cik.toml` applied.

use glam::DVec3;

use super::load::Robot;
use crate::scene::{CapsuleSource, LinkCapsule, fit_link_capsules};

impl Robot {
    /// The link capsules the solver uses for this robot: [`fit_link_capsules`] with the
    /// `collision.radius-m` radii, then each `[collision.link.NAME]` table: `a-m` and `b-m`
    /// replace the link's capsules by that one segment (radius `radius-m`, else the fitted
    /// radius, else the default radius); `radius-m` alone sets the radius of the fitted ones.
    /// Overridden capsules have source [`CapsuleSource::Override`].
    #[must_use]
    pub fn link_capsules(&self) -> Vec<LinkCapsule> {
        let collision = &self.config.collision;
        let mut capsules = fit_link_capsules(
            &self.model,
            |link| self.config.link_radius_m(link),
            |link| collision.radius_m.get(link).copied(),
        );
        for (name, o) in &collision.link {
            // Validation has checked the link exists; a missing one is skipped.
            let Some(link) = self.model.link_id(name) else {
                continue;
            };
            let fitted_radius = capsules.iter().find(|c| c.link == link).map(|c| c.radius_m);
            if let (Some(a), Some(b)) = (o.a_m, o.b_m) {
                capsules.retain(|c| c.link != link);
                capsules.push(LinkCapsule {
                    link,
                    a: DVec3::from_array(a),
                    b: DVec3::from_array(b),
                    radius_m: o
                        .radius_m
                        .or(fitted_radius)
                        .unwrap_or_else(|| self.config.link_radius_m(name)),
                    source: CapsuleSource::Override,
                    element: None,
                });
            } else if let Some(r) = o.radius_m {
                for c in capsules.iter_mut().filter(|c| c.link == link) {
                    c.radius_m = r;
                    c.source = CapsuleSource::Override;
                }
            }
        }
        // Keep the per-link order of the fit: capsules of one link next to each other.
        capsules.sort_by_key(|c| c.link);
        capsules
    }
}
