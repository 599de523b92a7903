//! Error-controlled integration of a hybrid ODE with located switching events.
//!
//! The model is `x' = f(t, x, modes)`, where `modes` is a bit set: bit `i` is set while the
//! switching function `g_i(t, x)` is positive. Within a step the modes are held fixed, so the
//! integrator only ever sees a smooth right-hand side; when a `g_i` changes sign inside a step,
//! the step is cut at the root (located on the dense output), the modes are re-evaluated just
//! past it and the integration restarts there. Discontinuities (tyre touchdown, Merritt switch)
//! and kinks (stroke stops, break-over) therefore never sit inside an error-controlled step.

mod dopri5;
#[cfg(test)]
mod tests;

pub use dopri5::{Integrator, MAX_EVENTS_PER_CALL};

/// The right-hand side left its domain (for example a gas volume at or below zero).
/// The integrator answers by shrinking the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutOfDomain;

/// A hybrid ODE with `N` states and `M` switching functions (`M <= 32`).
pub trait HybridSystem<const N: usize, const M: usize> {
    /// Derivative at `(t, x)` with the discrete `modes` held fixed.
    fn derivative(
        &self,
        t: f64,
        x: &[f64; N],
        modes: u32,
        dx: &mut [f64; N],
    ) -> Result<(), OutOfDomain>;

    /// Switching functions; they must be continuous in `(t, x)` (independent of the modes).
    fn switching(&self, t: f64, x: &[f64; N], g: &mut [f64; M]);
}

/// What the integrator is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub relative: f64,
    /// Per-component absolute tolerance.
    pub absolute: [f64; N],
    /// Longest allowed step (events closer together than this may be missed).
    pub max_step: f64,
}

/// A located switching event, reported as it is crossed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub time: f64,
    pub index: usize,
    /// The new value of the mode bit (`g_index > 0` after the event).
    pub rising: bool,
}

/// Why an integration stopped early. The integrator leaves `t`, `x` and `modes` at the last
/// accepted point, so the caller keeps a consistent last good state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverError {
    /// The step size fell below the resolution of `t` (an unrecoverable singularity).
    StepSizeTooSmall { time: f64 },
    /// The right-hand side stayed out of its domain however small the step.
    OutOfDomain { time: f64 },
    /// More events than `MAX_EVENTS_PER_CALL` in one call: a chattering switching surface.
    TooManyEvents { time: f64 },
    /// A derivative or the state became NaN or infinite.
    NonFinite { time: f64 },
}

/// Counters, for benchmarks and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Statistics {
    pub steps: u64,
    pub rejected: u64,
    pub evaluations: u64,
    pub events: u64,
}

/// Modes implied by the signs of the switching functions: bit `i` set where `g[i] > 0`.
pub fn modes_from_signs<const M: usize>(g: &[f64; M]) -> u32 {
    g.iter().enumerate().fold(
        0,
        |bits, (i, &gi)| if gi > 0.0 { bits | (1 << i) } else { bits },
    )
}
