//! `Pacer` and its `Tick`: the client's controller loop on a grid of CLOCK_MONOTONIC, for
//! Python (sleeping and spinning without the GIL).

use cik_client::Pacer as RustPacer;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::duration;

/// A controller's periodic loop on a grid of CLOCK_MONOTONIC: slot ``k`` is at
/// ``k / rate_hz + offset_s``. A slot that has passed when ``sleep`` or ``spin`` is called is
/// skipped and counted, never served late. ``cik-bench jitter --period-us P --window-us W``
/// tells which offset keeps the loop clear of the machine's periodic gaps (the kernel tick).
#[pyclass(module = "collisionik._native")]
pub(crate) struct Pacer {
    inner: RustPacer,
}

/// One turn of a ``Pacer``.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tick {
    /// The slot this turn is for (CLOCK_MONOTONIC, ns).
    #[pyo3(get)]
    slot_ns: u64,
    /// How long after the slot control came back (ns).
    #[pyo3(get)]
    late_ns: u64,
    /// Slots skipped just before this one because the loop was behind them.
    #[pyo3(get)]
    skipped: u64,
}

impl From<cik_client::Tick> for Tick {
    fn from(t: cik_client::Tick) -> Self {
        Self {
            slot_ns: t.slot_ns,
            late_ns: t.late_ns,
            skipped: t.skipped,
        }
    }
}

#[pymethods]
impl Tick {
    fn __repr__(&self) -> String {
        format!(
            "Tick(slot_ns={}, late_ns={}, skipped={})",
            self.slot_ns, self.late_ns, self.skipped
        )
    }
}

#[pymethods]
impl Pacer {
    /// A loop at ``rate_hz``, ``offset_s`` past every multiple of its period.
    ///
    /// Raises ValueError for a rate outside 0.001-100000 Hz or an offset outside the period.
    #[new]
    #[pyo3(signature = (rate_hz, offset_s = 0.0))]
    fn new(rate_hz: f64, offset_s: f64) -> PyResult<Self> {
        let offset = duration("offset_s", offset_s)?;
        let inner =
            RustPacer::new(rate_hz, offset).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// Sleeps (without the GIL) until the next slot; ends late by the timer slack and a
    /// wake-up.
    fn sleep(&mut self, py: Python<'_>) -> Tick {
        let p = &mut self.inner;
        py.detach(|| p.sleep()).into()
    }

    /// Spins (without the GIL) until the next slot: on time, one core busy.
    fn spin(&mut self, py: Python<'_>) -> Tick {
        let p = &mut self.inner;
        py.detach(|| p.spin()).into()
    }

    /// The period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.inner.period().as_secs_f64()
    }

    /// The offset into every period (s).
    #[getter]
    fn offset_s(&self) -> f64 {
        self.inner.offset().as_secs_f64()
    }

    /// Slots skipped so far.
    #[getter]
    fn skipped_total(&self) -> u64 {
        self.inner.skipped_total()
    }

    fn __repr__(&self) -> String {
        format!(
            "Pacer(period_s={}, offset_s={})",
            self.period_s(),
            self.offset_s()
        )
    }
}
