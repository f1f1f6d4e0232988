//! `ViewStream`: what the service models, read as a viewer does (robot capsules, link poses
//! and clearances, obstacles as modelled), as plain Python values for drawing.

use cik_client::{PoseMsg, ViewSubscriber};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::timeout;
use crate::error::{WaitTimeoutError, py_err};

/// Subscriptions to a service instance's view topics. Read-only: it sends nothing, and the
/// service does the same work whether or not one is attached.
#[pyclass(module = "collisionik._native")]
pub(crate) struct ViewStream {
    inner: ViewSubscriber,
}

type PosePair = ([f64; 3], [f64; 4]);

fn pair(p: &PoseMsg) -> PosePair {
    (p.position_m, p.quaternion_xyzw)
}

#[pymethods]
impl ViewStream {
    /// Subscribes to the view topics of ``instance``. Raises ServiceAbsentError if no such
    /// service runs, ConnectError otherwise (e.g. more viewers than the service serves).
    #[new]
    fn new(py: Python<'_>, instance: &str) -> PyResult<Self> {
        let inner = py
            .detach(|| ViewSubscriber::connect(instance))
            .map_err(py_err)?;
        Ok(Self { inner })
    }

    /// The robot's collision model: ``{"link_names": [str], "capsules": [(link index,
    /// a [x, y, z], b [x, y, z], radius)]}``, capsule ends in their link's frame (m). Raises
    /// WaitTimeoutError if the service did not hand it over within ``timeout`` seconds.
    #[pyo3(signature = (timeout = 1.0))]
    fn robot_model<'py>(&mut self, py: Python<'py>, timeout: f64) -> PyResult<Bound<'py, PyDict>> {
        let t = self::timeout(timeout)?;
        let inner = &mut self.inner;
        let model = py
            .detach(|| inner.robot_model(t).copied())
            .ok_or_else(|| WaitTimeoutError::new_err("no robot model within the timeout"))?;
        let d = PyDict::new(py);
        let names: Vec<String> = model
            .link_names()
            .iter()
            .map(|n| n.as_str().to_string())
            .collect();
        d.set_item("link_names", names)?;
        let capsules: Vec<(u32, [f64; 3], [f64; 3], f64)> = model
            .capsules()
            .iter()
            .map(|c| (c.link, c.a_m, c.b_m, c.radius_m))
            .collect();
        d.set_item("capsules", capsules)?;
        d.set_item("capsules_truncated", model.capsules_truncated)?;
        Ok(d)
    }

    /// The newest frame since the last call, or None: ``{"cycle", "stamp_ns",
    /// "min_distance_m", "link_poses": [(position, quaternion xyzw)], "link_clearance_m":
    /// [m], "tips": [(position, quaternion)], "goals": [(position, quaternion)]}``, base frame.
    fn frame<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(f) = self.inner.latest_frame() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("cycle", f.cycle)?;
        d.set_item("stamp_ns", f.stamp_ns)?;
        d.set_item("min_distance_m", f.min_distance_m)?;
        let poses: Vec<PosePair> = f.link_poses().iter().map(pair).collect();
        d.set_item("link_poses", poses)?;
        d.set_item("link_clearance_m", f.link_clearance_m().to_vec())?;
        let tips: Vec<PosePair> = f.tips().iter().map(pair).collect();
        d.set_item("tips", tips)?;
        let goals: Vec<PosePair> = f.goals().iter().map(pair).collect();
        d.set_item("goals", goals)?;
        Ok(Some(d))
    }

    /// The newest scene since the last call, or None: ``{"version", "obstacle_count",
    /// "parts_truncated", "parts": [{"id", "part", "kind" ("sphere", "box", "capsule",
    /// "cylinder" or "convex"), "size" [4 floats, m], "padding_m", "pose" (position,
    /// quaternion), "vertices" [[x, y, z]] (convex parts, obstacle frame)}]}``.
    fn scene<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(s) = self.inner.latest_scene() else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("version", s.header.version)?;
        d.set_item("obstacle_count", s.header.obstacle_count)?;
        d.set_item("parts_truncated", s.header.parts_truncated)?;
        let parts = PyList::empty(py);
        for p in s.header.parts() {
            let part = PyDict::new(py);
            part.set_item("id", p.id)?;
            part.set_item("part", p.part)?;
            let kind = match cik_client::ShapeKind::from_wire(p.kind) {
                Some(cik_client::ShapeKind::Sphere) => "sphere",
                Some(cik_client::ShapeKind::Box) => "box",
                Some(cik_client::ShapeKind::Capsule) => "capsule",
                Some(cik_client::ShapeKind::Cylinder) => "cylinder",
                _ => "convex",
            };
            part.set_item("kind", kind)?;
            part.set_item("size", p.size)?;
            part.set_item("padding_m", p.padding_m)?;
            part.set_item("pose", pair(&p.pose))?;
            let first = p.first_vertex as usize;
            let vertices: Vec<[f64; 3]> = s
                .vertices
                .get(first..first + p.vertex_count as usize)
                .unwrap_or(&[])
                .to_vec();
            part.set_item("vertices", vertices)?;
            parts.append(part)?;
        }
        d.set_item("parts", parts)?;
        Ok(Some(d))
    }
}
