//! Who may open the service's shared memory: every segment and service file the real service
//! creates is accessible to its own user only, even when it starts with a permissive umask.

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;
use std::time::{Duration, SystemTime};

use cik_client::ChainTarget;
use cik_tests::{start_service, with_timeout};

/// Files (not directories) under `dir` whose names start with `prefix`, changed since `since`.
fn recent_files(dir: &Path, prefix: &str, since: SystemTime, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        if meta.is_dir() {
            recent_files(&path, prefix, since, out);
        } else if e.file_name().to_string_lossy().starts_with(prefix)
            && meta.modified().is_ok_and(|m| m >= since)
        {
            out.push(path);
        }
    }
}

#[test]
fn shared_memory_and_service_files_are_owner_only() {
    with_timeout(Duration::from_secs(60), || {
        // The most permissive umask: the restriction must come from the service itself.
        // SAFETY: umask only changes this process's file-creation mask; no memory effects.
        #[allow(unsafe_code)]
        let old = unsafe { libc::umask(0) };
        let since = SystemTime::now() - Duration::from_secs(1);
        let service = start_service("perm", &["--robot", "ur5"]);
        // SAFETY: as above.
        #[allow(unsafe_code)]
        unsafe {
            libc::umask(old);
        }
        let mut c = service.connect().unwrap();
        let seq = c
            .set_goal(ChainTarget::relative([0.0; 3], [0.0, 0.0, 0.0, 1.0]))
            .unwrap();
        let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        cik_tests::check(&c, &s);

        let mut files = Vec::new();
        recent_files(Path::new("/dev/shm"), "iox2_", since, &mut files);
        let shm = files.len();
        recent_files(Path::new("/tmp/iceoryx2"), "iox2_", since, &mut files);
        assert!(
            shm >= 5 && files.len() > shm,
            "found {shm} segments and {} service files: the check proves nothing",
            files.len() - shm
        );
        let uid = std::fs::metadata("/proc/self").unwrap().uid();
        for f in &files {
            let Ok(meta) = std::fs::metadata(f) else {
                continue; // removed meanwhile by another test's service
            };
            let mode = meta.permissions().mode() & 0o777;
            assert_eq!(
                mode & 0o077,
                0,
                "{} is mode {mode:o}: group or others may open it",
                f.display()
            );
            assert_eq!(
                meta.uid(),
                uid,
                "{} is not owned by the service's user",
                f.display()
            );
        }
        // Directories may be listed by the group, never written by anyone else.
        for d in [
            Path::new("/tmp/iceoryx2"),
            Path::new("/tmp/iceoryx2/services"),
        ] {
            let mode = std::fs::metadata(d).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode & 0o027, 0, "{} is mode {mode:o}", d.display());
        }
    });
}
