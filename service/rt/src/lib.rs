//! The real-time OS interface of CollisionIK, one crate for the service, the clients and the
//! benchmarks: the clock ([`monotonic_ns`]), absolute-deadline sleeps, pinning, SCHED_FIFO,
//! memory locking, the CPU wake-up latency request, pacing ([`Pacer`]), and the signals a
//! real-time loop needs.
//!
//! It uses rustix's safe wrappers wherever they exist. Its only `unsafe` code is two libc
//! calls that rustix does not offer, each with its `// SAFETY:` comment: `sched_setscheduler`
//! in [`set_fifo`] and `signal` in [`on_interrupt`]. It depends on no other crate of the
//! project.
//!
//! The project's other unsafe code, none of it a real-time OS call:
//! - `service/daemon/src/alloc_count.rs`: the service's global allocator, which counts (and
//!   caches) the solver thread's allocations inside its loop (`unsafe impl GlobalAlloc`).
//! - `service/daemon/src/daemon.rs` (`wait_for_wake_until_ns`): borrows the wake listener's
//!   file descriptor (iceoryx2 hands it out only as a raw number) for the duration of one
//!   [`wait_readable_until_ns`].
//! - `service/engine/tests/no_alloc.rs`: a counting global allocator of that test.
//! - `schemas/`: `#[derive(ZeroCopySend)]` (iceoryx2) generates an `unsafe impl ZeroCopySend`
//!   for every message; the crate denies hand-written unsafe code, but for one test that calls
//!   the unsafe `ZeroCopySend::type_name`.
//! - `client-py/`: pyo3's `#[pyclass]`, `#[pymethods]` and `#[pymodule]` generate the unsafe
//!   glue of the Python extension; there is no hand-written unsafe code in it.
//! - `tests/`: `kill` to signal the service under test (`src/lib.rs`), `umask`
//!   (`tests/security.rs`), and filling messages with arbitrary bytes
//!   (`tests/fuzz_messages.rs`).
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod clock;
mod latency;
mod memory;
mod pacer;
mod process;
mod sched;

pub use clock::{
    monotonic_ns, sleep_until_ns, sleep_until_ns_or_signal, spin_until_ns, thread_cpu_ns,
    wait_readable_until_ns,
};
pub use latency::{CPU_LATENCY_DEVICE, hold_cpu_latency};
pub use memory::lock_memory;
pub use pacer::{Pacer, PacerError, Tick};
pub use process::{interrupted, on_interrupt, process_alive, terminate};
pub use sched::{avoid_cpu, pin_to_cpu, set_fifo};
