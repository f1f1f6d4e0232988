//! The fixed-rate loop of the real service: across a stall of the whole process it skips and
//! counts the slots it missed, and stays on the grid it started on.

use std::time::Duration;

use cik_client::{Client, monotonic_ns};
use cik_tests::{signal, start_service, wait_status, with_timeout};

/// The loop's rate (Hz) and period (ns).
const RATE_HZ: &str = "100";
const PERIOD_NS: u64 = 10_000_000;

/// How long the service is stopped: 100 periods.
const STALL: Duration = Duration::from_millis(1000);

/// Longest wait for a status (one comes about once a second).
const STATUS_TIMEOUT: Duration = Duration::from_secs(20);

#[test]
fn a_stalled_loop_skips_and_counts_the_missed_slots_and_keeps_its_grid() {
    with_timeout(Duration::from_secs(60), || {
        let mut service = start_service("grid", &["--robot", "ur5", "--rate-hz", RATE_HZ]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // A status of the running loop (the one at start-up comes before its first cycle).
        let before = wait_status(&mut c, STATUS_TIMEOUT, |s| s.stats.cycles > 0);
        assert_eq!(before.stats.period_ns, PERIOD_NS);

        // Stop the whole process for 100 periods: every slot in that time passes unserved.
        signal(&service, libc::SIGSTOP);
        std::thread::sleep(STALL);
        signal(&service, libc::SIGCONT);
        let resumed_ns = monotonic_ns();

        // The first turn after the stall serves the slot it was sleeping for; the next one
        // skips what passed. A status published a second later counts both.
        let after = wait_status(&mut c, STATUS_TIMEOUT, |s| {
            s.published_ns >= resumed_ns + 1_000_000_000
        });
        let skipped = after.stats.cycles_skipped - before.stats.cycles_skipped;
        assert!(
            skipped >= 80,
            "a stall of {STALL:?} skipped only {skipped} slots of {PERIOD_NS} ns"
        );
        assert!(
            after.stats.overruns > before.stats.overruns,
            "the stall was not counted as an overrun"
        );

        // Each slot between the two statuses was either served by a cycle or skipped, so their
        // sum is the time between them in periods, up to the delay of each status after its
        // cycle's slot (a host stall): had the loop restarted its schedule after the stall, it
        // would fall short by the 100 periods of the stall.
        let slots = (after.stats.cycles + after.stats.cycles_skipped)
            - (before.stats.cycles + before.stats.cycles_skipped);
        let periods = (after.published_ns - before.published_ns) / PERIOD_NS;
        assert!(
            slots.abs_diff(periods) <= 25,
            "{slots} slots served or skipped in {periods} periods: the loop left its grid \
             ({} cycles, {skipped} skipped)",
            after.stats.cycles - before.stats.cycles
        );
        service
            .terminate(Duration::from_secs(5))
            .expect("the service stops on SIGTERM");
    });
}
