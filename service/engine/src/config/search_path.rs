//! Where robots are found by name: an ordered list of folders that the caller gives.
//!
//! The library knows no folder of its own: a binary built from this source tree passes the
//! tree's `robots/` folder, an installed one its data folder, a test the folder it needs.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::error::RobotLoadError;
use super::schema::CONFIG_FILE;

/// Folders searched, in order, for a robot given by name (`robots/<name>/cik.toml`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RobotSearchPath {
    dirs: Vec<PathBuf>,
}

impl RobotSearchPath {
    /// Environment variable whose folders (separated as in `PATH`) are searched first.
    pub const ENV_VAR: &'static str = "CIK_ROBOTS_DIR";

    /// Exactly these folders, in order.
    #[must_use]
    pub fn new(dirs: impl IntoIterator<Item = PathBuf>) -> Self {
        Self {
            dirs: dirs.into_iter().collect(),
        }
    }

    /// The folders of [`RobotSearchPath::ENV_VAR`] (when set), then `./robots`, then `fallback`
    /// (a binary of this source tree passes the tree's `robots/` folder).
    #[must_use]
    pub fn from_env(fallback: impl IntoIterator<Item = PathBuf>) -> Self {
        Self::with_env_value(std::env::var_os(Self::ENV_VAR), fallback)
    }

    /// As [`RobotSearchPath::from_env`], with `env` standing for the variable's value.
    #[must_use]
    pub fn with_env_value(
        env: Option<OsString>,
        fallback: impl IntoIterator<Item = PathBuf>,
    ) -> Self {
        let from_env = env.iter().flat_map(std::env::split_paths);
        Self::new(from_env.chain([PathBuf::from("robots")]).chain(fallback))
    }

    /// The folders, in search order.
    #[must_use]
    pub fn dirs(&self) -> &[PathBuf] {
        &self.dirs
    }

    /// Resolves a robot name or path to the folder holding its `cik.toml`: a path to a
    /// `cik.toml` or to a folder holding one is taken as is; a bare name (no `/`) is looked
    /// for in each folder in turn.
    ///
    /// # Errors
    /// [`RobotLoadError::NotFound`] listing the folders searched.
    pub fn resolve(&self, name_or_path: &str) -> Result<PathBuf, RobotLoadError> {
        let direct = Path::new(name_or_path);
        if direct.is_file() && direct.file_name().is_some_and(|f| f == CONFIG_FILE) {
            return Ok(direct.parent().unwrap_or(Path::new(".")).to_path_buf());
        }
        if direct.join(CONFIG_FILE).is_file() {
            return Ok(direct.to_path_buf());
        }
        if !name_or_path.contains('/') {
            for d in &self.dirs {
                let candidate = d.join(name_or_path);
                if candidate.join(CONFIG_FILE).is_file() {
                    return Ok(candidate);
                }
            }
        }
        Err(RobotLoadError::NotFound {
            name: name_or_path.into(),
            searched: self
                .dirs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
    }
}
