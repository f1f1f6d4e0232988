//! Real-time set-up of the solver thread: core pinning, SCHED_FIFO, locked memory, the CPU
//! wake-up latency request, and an absolute-deadline sleep. The only unsafe code of the project
//! lives here.

/// What the OS granted.
#[derive(Debug, Clone, Copy, Default)]
pub struct RtGrant {
    /// The thread is pinned to the requested core.
    pub pinned: bool,
    /// The thread runs SCHED_FIFO.
    pub fifo: bool,
    /// The process's memory is locked.
    pub locked: bool,
}

fn errno() -> std::io::Error {
    std::io::Error::last_os_error()
}

/// Pins the calling thread to `cpu`.
///
/// # Errors
/// The OS error when the affinity cannot be set (no such core, not permitted).
pub fn pin_to_cpu(cpu: usize) -> std::io::Result<()> {
    // SAFETY: `cpu_set_t` is plain data for which all-zero is the empty set; CPU_SET only
    // writes inside it (cpu is bounds-checked against CPU_SETSIZE first); the call reads the
    // set we own and affects only the calling thread (pid 0).
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if cpu >= libc::CPU_SETSIZE as usize {
            return Err(std::io::Error::from_raw_os_error(libc::EINVAL));
        }
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(errno());
        }
    }
    Ok(())
}

/// Keeps the calling thread off `cpu` (on every other online core), so that its long kernel
/// calls (mapping and locking large segments) cannot delay the solver thread pinned there: the
/// kernel here is not preemptible.
///
/// # Errors
/// The OS error when the affinity cannot be set, or when `cpu` is the only core.
pub fn avoid_cpu(cpu: usize) -> std::io::Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    if cores < 2 {
        return Err(std::io::Error::from_raw_os_error(libc::EINVAL));
    }
    // SAFETY: as in `pin_to_cpu`: a zeroed cpu_set_t is the empty set, CPU_SET writes inside
    // it for indices below CPU_SETSIZE, and the call affects only the calling thread.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for c in (0..cores.min(libc::CPU_SETSIZE as usize)).filter(|c| *c != cpu) {
            libc::CPU_SET(c, &mut set);
        }
        if libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(errno());
        }
    }
    Ok(())
}

/// Switches the calling thread to SCHED_FIFO at `priority` (1-99).
///
/// # Errors
/// The OS error when refused (not root, RLIMIT_RTPRIO, container policy).
pub fn set_fifo(priority: i32) -> std::io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid, initialised sched_param that outlives the call; pid 0 is
    // the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc != 0 { Err(errno()) } else { Ok(()) }
}

/// Locks every page the process has mapped now into RAM, after touching `STACK_PREFAULT` bytes
/// of the calling thread's stack so that its deeper frames are mapped (and locked) too.
///
/// Not `MCL_FUTURE`: the service later maps clients' shared-memory segments, hundreds of
/// megabytes for a publisher of million-point clouds, and with `MCL_FUTURE` the kernel would
/// populate and lock every page of each such mapping: RAM pinned for data the solver never
/// reads, mappings refused beyond RLIMIT_MEMLOCK, and long page population under the
/// process's memory-map lock. Everything the solver loop touches is allocated before this call
/// (the loop allocates nothing afterwards).
///
/// # Errors
/// The OS error when refused (RLIMIT_MEMLOCK).
pub fn lock_memory() -> std::io::Result<()> {
    prefault_stack();
    // SAFETY: mlockall takes flags only and touches no memory of ours.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT) };
    if rc != 0 { Err(errno()) } else { Ok(()) }
}

/// Stack the solver thread may use below the frame that locks memory.
const STACK_PREFAULT: usize = 512 * 1024;

#[inline(never)]
fn prefault_stack() {
    let buf = [0u8; STACK_PREFAULT];
    std::hint::black_box(&buf);
}

/// Locks the memory mapped now if `requested`, logging a refusal; whether it is locked.
pub fn lock_current(requested: bool) -> bool {
    if !requested {
        return false;
    }
    match lock_memory() {
        Ok(()) => true,
        Err(e) => {
            eprintln!("cik-service: mlockall refused ({e}); memory may be paged");
            false
        }
    }
}

/// The kernel's interface for a process-lifetime CPU wake-up latency request (PM QoS).
pub const CPU_LATENCY_DEVICE: &str = "/dev/cpu_dma_latency";

/// Asks the kernel to keep every CPU's wake-up latency within `us` for as long as the returned
/// file stays open; the kernel drops the request when the file is closed, however the process
/// ends (SIGKILL included), so nothing is left behind.
///
/// At 0 an idle CPU polls instead of entering a sleep state. On a VM a sleeping vCPU halts
/// into the hypervisor, and waking it (a goal's event to the service, a solution's to a client)
/// then takes the host 60-100 us; polling, about 10 us. The price: idle cores use their time
/// polling, as under any real-time tuning that disables C-states.
///
/// # Errors
/// The OS error when the device cannot be opened or written (not root, no such device).
pub fn hold_cpu_latency(us: u32) -> std::io::Result<std::fs::File> {
    use std::io::Write as _;
    let value = i32::try_from(us).map_err(|_| std::io::Error::from_raw_os_error(libc::EINVAL))?;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(CPU_LATENCY_DEVICE)?;
    f.write_all(&value.to_ne_bytes())?;
    Ok(f)
}

/// [`hold_cpu_latency`] if `us` is given, logging a refusal; the request to keep open.
pub fn hold_cpu_latency_logged(us: Option<u32>) -> Option<std::fs::File> {
    let us = us?;
    match hold_cpu_latency(us) {
        Ok(f) => Some(f),
        Err(e) => {
            eprintln!(
                "cik-service: CPU wake-up latency request of {us} us refused ({CPU_LATENCY_DEVICE}: {e}); \
                 idle cores may sleep, adding their wake-up to every event"
            );
            None
        }
    }
}

/// Nanoseconds of `CLOCK_MONOTONIC`.
#[must_use]
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec we own; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until the absolute `CLOCK_MONOTONIC` time `deadline_ns` (no drift across cycles).
/// Returns early on a signal; the caller checks for shutdown and sleeps again if needed.
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
    unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        );
    }
}

/// Pins and prioritises the calling thread as requested, logging what the OS refused; never
/// fails. (Memory is locked later, by [`lock_current`], once the loop's memory exists.)
pub fn setup(cpu: Option<usize>, priority: Option<i32>) -> RtGrant {
    let mut grant = RtGrant::default();
    if let Some(cpu) = cpu {
        match pin_to_cpu(cpu) {
            Ok(()) => grant.pinned = true,
            Err(e) => eprintln!(
                "cik-service: cannot pin the solver thread to CPU {cpu} ({e}); running unpinned"
            ),
        }
    }
    if let Some(p) = priority {
        match set_fifo(p) {
            Ok(()) => grant.fifo = true,
            Err(e) => {
                eprintln!("cik-service: SCHED_FIFO priority {p} refused ({e}); running SCHED_OTHER")
            }
        }
    }
    grant
}

/// Set by [`on_interrupt`]'s handler when SIGINT or SIGTERM arrives.
pub static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

extern "C" fn mark_interrupted(_: libc::c_int) {
    INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Installs a SIGINT/SIGTERM handler that only sets [`INTERRUPTED`] (for the demo, which
/// runs no iceoryx2 wait of its own).
pub fn on_interrupt() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler is async-signal-safe (one atomic store) and lives for the whole
        // program; `signal` only registers it.
        unsafe {
            libc::signal(sig, mark_interrupted as *const () as libc::sighandler_t);
        }
    }
}

/// Whether process `pid` exists (`kill(pid, 0)`; a process we may not signal exists too).
pub fn process_alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks that the process exists and may be signalled; nothing is
    // sent and no memory is touched.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || errno().raw_os_error() != Some(libc::ESRCH)
}

/// Sends SIGTERM to process `pid` (the demo's service child).
pub fn terminate(pid: u32) {
    if let Ok(pid) = libc::pid_t::try_from(pid) {
        // SAFETY: kill() takes plain integers and touches no memory of ours.
        unsafe {
            libc::kill(pid, libc::SIGTERM);
        }
    }
}
