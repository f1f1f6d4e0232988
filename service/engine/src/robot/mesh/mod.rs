//! Collision meshes named by a URDF: where a mesh file is (`resolve.rs`) and its vertices in
//! the link frame (`load.rs`), every failure a [`MeshLoadError`] naming the link and the path.

mod error;
mod load;
mod resolve;

pub use error::MeshLoadError;
pub(crate) use load::load_mesh_vertices;
pub use resolve::MeshResolver;
