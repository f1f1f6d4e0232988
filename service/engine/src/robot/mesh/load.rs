//! Reading a collision mesh file (mesh-loader: STL, COLLADA, OBJ) into vertices in the link
//! frame, the URDF's scale and collision origin applied.

use std::path::Path;
use std::sync::Arc;

use glam::DVec3;

use super::error::MeshLoadError;
use crate::robot::Pose;

/// The vertices of the mesh at `path`, scaled component-wise by `scale` and then placed by
/// `origin` (the collision element's pose in the link frame). Every vertex of every mesh in
/// the file counts.
///
/// # Errors
/// [`MeshLoadError`] naming `link` and `path`.
pub(crate) fn load_mesh_vertices(
    link: &str,
    path: &Path,
    scale: [f64; 3],
    origin: &Pose,
) -> Result<Arc<[DVec3]>, MeshLoadError> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if !matches!(extension.as_str(), "stl" | "dae" | "obj") {
        return Err(MeshLoadError::UnsupportedExtension {
            link: link.into(),
            path: path.to_path_buf(),
            extension,
        });
    }
    if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        return Err(MeshLoadError::BadScale {
            link: link.into(),
            path: path.to_path_buf(),
            scale,
        });
    }
    let bytes = std::fs::read(path).map_err(|e| MeshLoadError::FileMissing {
        link: link.into(),
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let scene = mesh_loader::Loader::default()
        .load_from_slice(&bytes, path)
        .map_err(|e| MeshLoadError::Broken {
            link: link.into(),
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let scale = DVec3::from_array(scale);
    let vertices: Vec<DVec3> = scene
        .meshes
        .iter()
        .flat_map(|m| m.vertices.iter())
        .map(|v| origin.transform_point(DVec3::new(v[0].into(), v[1].into(), v[2].into()) * scale))
        .collect();
    if vertices.is_empty() {
        return Err(MeshLoadError::Empty {
            link: link.into(),
            path: path.to_path_buf(),
        });
    }
    if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
        return Err(MeshLoadError::NonFinite {
            link: link.into(),
            path: path.to_path_buf(),
            index,
        });
    }
    Ok(vertices.into())
}
