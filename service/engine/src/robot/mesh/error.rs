//! Errors of loading a link's collision mesh: each names the link and the file or URI.

use std::path::PathBuf;

/// Why a URDF collision mesh could not be loaded. Never a silent fallback: a mesh that cannot
/// be read fails the whole model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshLoadError {
    /// The resolved file does not exist or cannot be read.
    #[error("link `{link}`: cannot read collision mesh {path}: {reason}")]
    FileMissing {
        /// The link whose collision element names the mesh.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// What the OS said.
        reason: String,
    },
    /// `package://NAME/...` names a package found in none of the places searched.
    #[error(
        "link `{link}`: package `{package}` of collision mesh `{uri}` not found; searched {searched:?} \
         (set ROS_PACKAGE_PATH or AMENT_PREFIX_PATH)"
    )]
    UnknownPackage {
        /// The link.
        link: String,
        /// The package name.
        package: String,
        /// The mesh URI as written.
        uri: String,
        /// Every place looked at, in order.
        searched: Vec<PathBuf>,
    },
    /// The URI's scheme is neither `package://`, `file://` nor a plain path.
    #[error("link `{link}`: collision mesh `{uri}` has an unsupported URI scheme")]
    UnsupportedUri {
        /// The link.
        link: String,
        /// The mesh URI as written.
        uri: String,
    },
    /// The file is not STL, COLLADA (.dae) or OBJ.
    #[error(
        "link `{link}`: collision mesh {path} has unsupported extension `{extension}` (stl, dae, obj are)"
    )]
    UnsupportedExtension {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// Its extension (empty if none).
        extension: String,
    },
    /// The file could not be parsed as the format its extension says.
    #[error("link `{link}`: collision mesh {path} is broken: {message}")]
    Broken {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The file parsed but holds no vertex.
    #[error("link `{link}`: collision mesh {path} has no vertices")]
    Empty {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
    },
    /// A vertex (after scale and origin) is not finite.
    #[error("link `{link}`: collision mesh {path} has a non-finite vertex (index {index})")]
    NonFinite {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// Index of the first bad vertex.
        index: usize,
    },
    /// The URDF's `scale` is not three finite non-zero numbers.
    #[error("link `{link}`: collision mesh {path} has scale {scale:?}, not finite and non-zero")]
    BadScale {
        /// The link.
        link: String,
        /// The resolved path.
        path: PathBuf,
        /// The scale as written.
        scale: [f64; 3],
    },
}
