//! What the service models, published for viewers: the robot's capsules once, the capsule
//! links' poses and clearances at [`VIEW_FRAME_RATE_HZ`], and the obstacles as modelled on a
//! change of the scene (at most at that rate) and once a second. Allocation-free after
//! [`ViewPublisher::new`]: the link table and kinematics are made once, samples are loaned.

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Kinematics, LinkId, ObstacleShape, Pose, Solver};
use cik_schemas::{
    CapsuleView, MAX_CHAINS, MAX_VIEW_CAPSULES, MAX_VIEW_LINKS, MAX_VIEW_PARTS, MAX_VIEW_VERTICES,
    NameMsg, PartView, PoseMsg, RobotModelView, SceneView, ShapeKind, VIEW_FRAME_RATE_HZ,
    ViewFrame,
};
use iceoryx2::port::update_connections::UpdateConnections;

use crate::ports::ViewPorts;

/// Longest time between two scene views of a still scene (ns).
const SCENE_HEARTBEAT_NS: u64 = 1_000_000_000;

/// The view publishers and what they need, made once.
pub struct ViewPublisher {
    ports: ViewPorts,
    /// The model's link of each view link (the links that carry capsules, in capsule order).
    links: Vec<LinkId>,
    /// The view link of each model link, `u32::MAX` for links without capsules.
    view_link: Vec<u32>,
    kin: Kinematics,
    frame_period_ns: u64,
    next_frame_ns: u64,
    /// Cycle of the last frame sent, so a still robot is not sent again.
    frame_cycle: Option<u64>,
    /// When the last scene view went out (ns), and of which scene version.
    scene_sent_ns: Option<u64>,
    scene_version: Option<u64>,
}

/// What a frame shows: the last solution's configuration, the held goals, the loop cycle.
#[derive(Debug, Clone, Copy)]
pub struct Shown<'a> {
    /// Configuration (one value per joint).
    pub q: &'a [f64],
    /// The held goal of each chain.
    pub goals: &'a [EeGoal],
    /// The loop cycle of the solution.
    pub cycle: u64,
}

impl std::fmt::Debug for ViewPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewPublisher")
            .field("links", &self.links.len())
            .finish_non_exhaustive()
    }
}

/// The wire pose of `pose`.
fn pose_msg(translation: DVec3, rotation: DQuat) -> PoseMsg {
    PoseMsg {
        position_m: translation.to_array(),
        quaternion_xyzw: rotation.normalize().to_array(),
    }
}

impl ViewPublisher {
    /// Publishes the robot model (history 1) and prepares the frames.
    pub fn new(ports: ViewPorts, solver: &Solver) -> Self {
        let model = solver.model();
        let mut links: Vec<LinkId> = Vec::new();
        let mut view_link = vec![u32::MAX; model.links().len()];
        for c in solver.scene().capsules() {
            if view_link[c.link] == u32::MAX && links.len() < MAX_VIEW_LINKS {
                view_link[c.link] = links.len() as u32;
                links.push(c.link);
            }
        }
        let mut msg = RobotModelView {
            link_count: links.len() as u32,
            ..RobotModelView::default()
        };
        for (slot, &link) in msg.link_names.iter_mut().zip(&links) {
            *slot = NameMsg::new(&model.links()[link].name);
        }
        for c in solver.scene().capsules() {
            let link = view_link[c.link];
            if link == u32::MAX || msg.capsule_count as usize >= MAX_VIEW_CAPSULES {
                msg.capsules_truncated += 1;
                continue;
            }
            msg.capsules[msg.capsule_count as usize] = CapsuleView {
                link,
                reserved: 0,
                a_m: c.a.to_array(),
                b_m: c.b.to_array(),
                radius_m: c.radius_m,
            };
            msg.capsule_count += 1;
        }
        let _ = ports.model.send_copy(msg);
        Self {
            ports,
            links,
            view_link,
            kin: Kinematics::new(model),
            frame_period_ns: 1_000_000_000 / u64::from(VIEW_FRAME_RATE_HZ),
            next_frame_ns: 0,
            frame_cycle: None,
            scene_sent_ns: None,
            scene_version: None,
        }
    }

    /// Hands the histories (model, last frame, last scene) to viewers that appeared.
    pub fn refresh_connections(&self) {
        let _ = self.ports.model.update_connections();
        let _ = self.ports.frame.update_connections();
        let _ = self.ports.scene.update_connections();
    }

    /// Sends a frame of what is `shown`, and the scene, when each is due at `now_ns`: a frame
    /// at most at the frame rate and only for a new cycle; the scene on a change (at most at
    /// the frame rate) and at least once a second.
    pub fn maybe_publish(&mut self, solver: &Solver, shown: Shown<'_>, now_ns: u64) {
        if now_ns >= self.next_frame_ns && self.frame_cycle != Some(shown.cycle) {
            self.next_frame_ns = now_ns + self.frame_period_ns;
            self.frame_cycle = Some(shown.cycle);
            self.publish_frame(solver, shown, now_ns);
        }
        let version = solver.scene().version();
        let since = self
            .scene_sent_ns
            .map_or(u64::MAX, |t| now_ns.saturating_sub(t));
        let changed = self.scene_version != Some(version);
        if since >= SCENE_HEARTBEAT_NS || (changed && since >= self.frame_period_ns) {
            self.scene_sent_ns = Some(now_ns);
            self.scene_version = Some(version);
            self.publish_scene(solver, now_ns);
        }
    }

    fn publish_frame(&mut self, solver: &Solver, shown: Shown<'_>, now_ns: u64) {
        let Shown { q, goals, cycle } = shown;
        let model = solver.model();
        if self.kin.update(model, q).is_err() {
            return;
        }
        let Ok(sample) = self.ports.frame.loan_uninit() else {
            return;
        };
        let scene = solver.scene();
        let margin_m = scene.settings().margin_m;
        let mut frame = sample.write_payload(ViewFrame::default());
        let f = frame.payload_mut();
        f.cycle = cycle;
        f.stamp_ns = now_ns;
        f.link_count = self.links.len() as u32;
        let min = scene.min_distance_m();
        f.min_distance_m = if min.is_finite() { min } else { margin_m };
        for (i, &link) in self.links.iter().enumerate() {
            let pose = self.kin.link_pose(link);
            f.link_poses[i] = pose_msg(pose.translation, pose.quaternion());
            f.link_clearance_m[i] = margin_m;
        }
        for pair in scene.pairs() {
            if let Some(&v) = self.view_link.get(pair.link)
                && v != u32::MAX
            {
                let slot = &mut f.link_clearance_m[v as usize];
                *slot = slot.min(pair.distance_m);
            }
        }
        let chains = model.chains();
        f.chain_count = chains.len().min(MAX_CHAINS) as u32;
        for (c, chain) in chains.iter().enumerate().take(MAX_CHAINS) {
            let tip: &Pose = self.kin.link_pose(chain.tip);
            f.tips[c] = pose_msg(tip.translation, tip.quaternion());
            if let Some(goal) = goals.get(c) {
                let (p, r): (DVec3, DMat3) = solver.resolve_goal(c, goal);
                f.goals[c] = pose_msg(p, DQuat::from_mat3(&r));
            }
        }
        let _ = frame.send();
    }

    fn publish_scene(&mut self, solver: &Solver, now_ns: u64) {
        let scene = solver.scene();
        // Count the vertices first: the slice is loaned at its final length.
        let mut vertices = 0usize;
        let mut parts = 0usize;
        for o in scene.obstacles() {
            match &o.shape {
                ObstacleShape::Convex(hulls) => {
                    for h in hulls.iter() {
                        if parts < MAX_VIEW_PARTS
                            && vertices + h.vertices().len() <= MAX_VIEW_VERTICES
                        {
                            parts += 1;
                            vertices += h.vertices().len();
                        }
                    }
                }
                _ => parts += usize::from(parts < MAX_VIEW_PARTS),
            }
        }
        let Ok(sample) = self.ports.scene.loan_slice_uninit(vertices) else {
            return;
        };
        let mut sample = sample.write_from_fn(|_| [0.0; 3]);
        let mut header = SceneView {
            version: scene.version(),
            stamp_ns: now_ns,
            ..SceneView::default()
        };
        let payload = sample.payload_mut();
        let mut vertex = 0usize;
        for o in scene.obstacles() {
            header.obstacle_count += 1;
            let base = PartView {
                id: o.id,
                padding_m: o.padding_m,
                pose: pose_msg(o.pose.translation, o.pose.quaternion()),
                ..PartView::default()
            };
            let push = |part: PartView, header: &mut SceneView| {
                if (header.part_count as usize) < MAX_VIEW_PARTS {
                    header.parts[header.part_count as usize] = part;
                    header.part_count += 1;
                } else {
                    header.parts_truncated += 1;
                }
            };
            let primitive = |kind: ShapeKind, size: [f64; 4]| PartView {
                kind: kind as u32,
                size,
                ..base
            };
            match &o.shape {
                ObstacleShape::Sphere { radius_m } => {
                    push(
                        primitive(ShapeKind::Sphere, [*radius_m, 0.0, 0.0, 0.0]),
                        &mut header,
                    );
                }
                ObstacleShape::Box { half_extents_m } => {
                    let h = half_extents_m;
                    push(primitive(ShapeKind::Box, [h.x, h.y, h.z, 0.0]), &mut header);
                }
                ObstacleShape::Capsule {
                    half_length_m,
                    radius_m,
                } => push(
                    primitive(ShapeKind::Capsule, [*half_length_m, *radius_m, 0.0, 0.0]),
                    &mut header,
                ),
                ObstacleShape::Cylinder {
                    half_height_m,
                    radius_m,
                } => push(
                    primitive(ShapeKind::Cylinder, [*half_height_m, *radius_m, 0.0, 0.0]),
                    &mut header,
                ),
                ObstacleShape::Convex(hulls) => {
                    for (k, h) in hulls.iter().enumerate() {
                        let n = h.vertices().len();
                        if (header.part_count as usize) >= MAX_VIEW_PARTS || vertex + n > vertices {
                            header.parts_truncated += 1;
                            continue;
                        }
                        for (slot, v) in payload[vertex..vertex + n].iter_mut().zip(h.vertices()) {
                            *slot = v.to_array();
                        }
                        let part = PartView {
                            part: k as u32,
                            kind: ShapeKind::PointCloud as u32,
                            vertex_count: n as u32,
                            first_vertex: vertex as u32,
                            ..base
                        };
                        vertex += n;
                        push(part, &mut header);
                    }
                }
            }
        }
        header.vertex_count = vertex as u32;
        *sample.user_header_mut() = header;
        let _ = sample.send();
    }
}
