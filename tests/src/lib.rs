//! Shared helpers of the end-to-end tests: where the robots and the built binaries are.

use std::path::{Path, PathBuf};

/// The repository's `robots/` folder.
#[must_use]
pub fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// Names of every robot folder in `robots/`, sorted.
#[must_use]
pub fn robot_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(robots_dir())
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| e.path().join(cik_engine::CONFIG_FILE).is_file())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}
