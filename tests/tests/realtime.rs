//! Real-time set-up of the real service: the CPU wake-up latency request it holds while it
//! runs, and the set-ups it refuses with a clear message.

use std::path::Path;
use std::time::Duration;

use cik_client::{ServiceProcess, ServiceStartError};
use cik_tests::{start_service, with_timeout};

const DEVICE: &str = "/dev/cpu_dma_latency";

/// Whether process `pid` has the PM QoS device open (its request lives as long as that file).
fn holds_latency_request(pid: u32) -> bool {
    let Ok(fds) = std::fs::read_dir(format!("/proc/{pid}/fd")) else {
        return false;
    };
    fds.flatten()
        .any(|fd| std::fs::read_link(fd.path()).is_ok_and(|t| t == Path::new(DEVICE)))
}

#[test]
fn the_service_holds_a_cpu_wakeup_latency_request_while_it_runs() {
    with_timeout(Duration::from_secs(60), || {
        // The request needs write access to the device (root); without it the service runs on
        // and says it was refused. (The bound in force, readable from the device, is the
        // minimum over every holder, other tests' services included: it cannot show ours.)
        let may_request = std::fs::OpenOptions::new().write(true).open(DEVICE).is_ok();
        let mut service = start_service("pmqos", &["--robot", "ur5"]);
        assert_eq!(
            holds_latency_request(service.pid()),
            may_request,
            "the service should hold {DEVICE} open exactly when it may write it"
        );
        // The default request is 0 us: idle cores poll.
        let said = if may_request {
            "CPU latency 0 us"
        } else {
            "CPU latency refused"
        };
        let ready = service.ready_line().unwrap_or_default();
        assert!(
            ready.contains(said),
            "ready line should say `{said}`: {ready}"
        );
        service.terminate(Duration::from_secs(10)).unwrap();

        let service = start_service("pmqos-off", &["--robot", "ur5", "--cpu-latency-us", "off"]);
        assert!(
            !holds_latency_request(service.pid()),
            "--cpu-latency-us off must not request anything"
        );
        let ready = service.ready_line().unwrap_or_default();
        assert!(ready.contains("CPU latency off"), "{ready}");
    });
}

/// Starts the service with `args`, which it must refuse; returns its exit status and its
/// last output, as the launcher reports them.
fn run_refused(args: &[&str]) -> (std::process::ExitStatus, String) {
    match ServiceProcess::builder().args(args).start() {
        Err(ServiceStartError::Exited { status, output, .. }) => (status, output),
        Err(e) => panic!("the service should have exited at once: {e}"),
        Ok(service) => panic!("the service started with {args:?} (pid {})", service.pid()),
    }
}

#[test]
fn set_ups_that_cannot_work_are_refused_with_a_clear_message() {
    with_timeout(Duration::from_secs(60), || {
        // A spinning SCHED_FIFO thread is throttled by the RT scheduler and loses samples.
        let (status, err) = run_refused(&[
            "--robot",
            "ur5",
            "--wait",
            "busy-poll",
            "--rt-priority",
            "20",
        ]);
        assert!(!status.success(), "busy-poll at SCHED_FIFO must not start");
        assert!(
            err.contains("--wait busy-poll with --rt-priority is refused"),
            "unclear refusal: {err}"
        );
        for bad in ["-1", "1000001", "fast"] {
            let arg = format!("--cpu-latency-us={bad}");
            let (status, err) = run_refused(&["--robot", "ur5", &arg]);
            assert!(!status.success(), "--cpu-latency-us {bad} must be refused");
            assert!(
                err.contains("expected microseconds from 0 to 1000000, or `off`"),
                "unclear refusal of --cpu-latency-us {bad}: {err}"
            );
        }
        // The live demo's old place names its new one.
        let (status, err) = run_refused(&["demo", "--seconds", "1"]);
        assert!(
            !status.success(),
            "`cik-service demo` must not start a service"
        );
        assert!(
            err.contains("--example live_demo"),
            "the old demo command does not name the new one: {err}"
        );
    });
}
