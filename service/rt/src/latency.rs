//! The CPU wake-up latency request (PM QoS) a real-time process holds while it runs.

use std::io::Write as _;

/// The kernel's interface for a process-lifetime CPU wake-up latency request (PM QoS).
pub const CPU_LATENCY_DEVICE: &str = "/dev/cpu_dma_latency";

/// Asks the kernel to keep every CPU's wake-up latency within `us` for as long as the returned
/// file stays open; the kernel drops the request when the file is closed, however the process
/// ends (SIGKILL included), so nothing is left behind.
///
/// At 0 an idle CPU polls instead of entering a sleep state. On a VM a sleeping vCPU halts
/// into the hypervisor, and waking it (a goal's event to the service, a solution's to a
/// client) then costs a round trip through the host; a polling vCPU notices the event itself.
/// The price: idle cores use their time polling, as under any real-time tuning that disables
/// C-states.
///
/// # Errors
/// The OS error when the device cannot be opened or written (not root, no such device), or
/// `EINVAL` for a bound beyond `i32::MAX`; its message starts with the device's path.
pub fn hold_cpu_latency(us: u32) -> std::io::Result<std::fs::File> {
    let request = || {
        let value = i32::try_from(us).map_err(|_| rustix::io::Errno::INVAL)?;
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open(CPU_LATENCY_DEVICE)?;
        f.write_all(&value.to_ne_bytes())?;
        Ok(f)
    };
    request().map_err(|e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("{CPU_LATENCY_DEVICE}: {e}"))
    })
}
