//! The launcher, `cik_client::ServiceProcess`, with the real service: ready once the status
//! that names the child is published, a refused start as a typed error carrying the service's
//! own message, and a drop that stops the process.

use std::time::{Duration, Instant};

use cik_client::{ServiceProcess, ServiceStartError, Status};
use cik_schemas::ServiceKind;
use cik_tests::{raw_node, start_service, topic, with_timeout};

#[test]
fn the_service_is_ready_once_its_status_names_the_child() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("ready", &["--robot", "ur5"]);
        // A reader that connects now finds that status (the service keeps it as history).
        let node = raw_node();
        let status = node
            .service_builder(&topic(service.instance(), ServiceKind::Status))
            .publish_subscribe::<Status>()
            .open()
            .expect("the status topic exists once the service is ready")
            .subscriber_builder()
            .create()
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(20);
        let pid = loop {
            if let Ok(Some(s)) = status.receive() {
                break s.pid;
            }
            assert!(Instant::now() < deadline, "no status from a ready service");
            std::thread::sleep(Duration::from_millis(5));
        };
        assert_eq!(pid, service.pid());
        let mut client = service.connect().unwrap();
        assert_eq!(client.stats().map(|s| s.pid), Some(service.pid()));
        assert_eq!(client.robot_info().name, "ur5");
        let ready = service
            .ready_line()
            .expect("the service prints a ready line");
        assert!(ready.contains(service.instance()), "{ready}");
    });
}

#[test]
fn a_bad_robot_is_a_typed_error_carrying_the_services_message() {
    with_timeout(Duration::from_secs(60), || {
        let err = ServiceProcess::builder()
            .args(["--robot", "no-such-robot"])
            .start()
            .expect_err("the service cannot load that robot");
        let ServiceStartError::Exited { status, output, .. } = &err else {
            panic!("expected an early exit, got {err}");
        };
        assert!(!status.success());
        assert!(output.contains("no-such-robot"), "{output}");
        assert!(err.to_string().contains("no-such-robot"), "{err}");
    });
}

#[test]
fn dropping_the_launcher_stops_the_service() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("drop", &["--robot", "ur5"]);
        let pid = service.pid();
        let proc_dir = std::path::PathBuf::from(format!("/proc/{pid}"));
        assert!(proc_dir.exists());
        drop(service);
        // Stopped and reaped: the process id is gone.
        assert!(!proc_dir.exists(), "process {pid} is still there");
    });
}
