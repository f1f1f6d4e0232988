//! Where a URDF mesh URI points: `package://NAME/rest`, `file:///abs` or a path relative to
//! the URDF's folder.

use std::path::{Path, PathBuf};

use super::error::MeshLoadError;

/// Resolves the mesh URIs of one URDF.
///
/// `package://NAME/rest` is looked for, in this order, in every entry of `ROS_PACKAGE_PATH`
/// (the folder `NAME` inside it, or the entry itself when its basename is `NAME` or its
/// `package.xml` says `<name>NAME</name>`), in every prefix of `AMENT_PREFIX_PATH`
/// (`PREFIX/share/NAME`), then in the URDF folder's ancestors (one named `NAME`, or one holding
/// a folder `NAME`), nearest first. A relative path is taken from the URDF's folder; a URDF
/// read from a string has none and takes the current directory (documented choice: the same
/// as a relative path on the command line). `file://` takes the absolute path after it.
#[derive(Debug, Clone, Default)]
pub struct MeshResolver {
    urdf_dir: Option<PathBuf>,
    ros_package_path: Vec<PathBuf>,
    ament_prefix_path: Vec<PathBuf>,
}

impl MeshResolver {
    /// A resolver for a URDF in `urdf_dir` (`None`: read from a string), with the package
    /// paths of the environment.
    #[must_use]
    pub fn from_env(urdf_dir: Option<&Path>) -> Self {
        let split = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        };
        Self::new(
            urdf_dir,
            split("ROS_PACKAGE_PATH"),
            split("AMENT_PREFIX_PATH"),
        )
    }

    /// A resolver with explicit package paths (the environment is not read).
    #[must_use]
    pub fn new(
        urdf_dir: Option<&Path>,
        ros_package_path: Vec<PathBuf>,
        ament_prefix_path: Vec<PathBuf>,
    ) -> Self {
        Self {
            urdf_dir: urdf_dir.map(Path::to_path_buf),
            ros_package_path,
            ament_prefix_path,
        }
    }

    /// The file `uri` names, for the collision mesh of `link`.
    ///
    /// # Errors
    /// [`MeshLoadError::UnknownPackage`] listing where it looked, or
    /// [`MeshLoadError::UnsupportedUri`] for another scheme.
    pub fn resolve(&self, link: &str, uri: &str) -> Result<PathBuf, MeshLoadError> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, rel) = rest.split_once('/').unwrap_or((rest, ""));
            let mut searched = Vec::new();
            return self
                .find_package(package, &mut searched)
                .map(|root| root.join(rel))
                .ok_or_else(|| MeshLoadError::UnknownPackage {
                    link: link.into(),
                    package: package.into(),
                    uri: uri.into(),
                    searched,
                });
        }
        if let Some(abs) = uri.strip_prefix("file://") {
            return Ok(PathBuf::from(abs));
        }
        if uri.contains("://") {
            return Err(MeshLoadError::UnsupportedUri {
                link: link.into(),
                uri: uri.into(),
            });
        }
        let path = Path::new(uri);
        Ok(match &self.urdf_dir {
            Some(dir) if path.is_relative() => dir.join(path),
            _ => path.to_path_buf(),
        })
    }

    /// The root folder of package `name`, recording every place looked at.
    fn find_package(&self, name: &str, searched: &mut Vec<PathBuf>) -> Option<PathBuf> {
        for entry in &self.ros_package_path {
            let inside = entry.join(name);
            searched.push(inside.clone());
            if inside.is_dir() {
                return Some(inside);
            }
            searched.push(entry.clone());
            if entry.file_name().is_some_and(|b| b == name) && entry.is_dir() {
                return Some(entry.clone());
            }
            if package_xml_names(&entry.join("package.xml"), name) {
                return Some(entry.clone());
            }
        }
        for prefix in &self.ament_prefix_path {
            let share = prefix.join("share").join(name);
            searched.push(share.clone());
            if share.is_dir() {
                return Some(share);
            }
        }
        let start = match &self.urdf_dir {
            Some(dir) => dir.clone(),
            None => std::env::current_dir().ok()?,
        };
        for ancestor in start.ancestors() {
            searched.push(ancestor.to_path_buf());
            if ancestor.file_name().is_some_and(|b| b == name) && ancestor.is_dir() {
                return Some(ancestor.to_path_buf());
            }
            let inside = ancestor.join(name);
            if inside.is_dir() {
                return Some(inside);
            }
        }
        None
    }
}

/// Whether `path` is a `package.xml` whose `<name>` is `name`.
fn package_xml_names(path: &Path, name: &str) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    text.split("<name>")
        .nth(1)
        .and_then(|rest| rest.split("</name>").next())
        .is_some_and(|n| n.trim() == name)
}
