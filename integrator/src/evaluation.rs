//! Counted, checked evaluations of the right-hand side, and the work limit of a call.

use crate::{HybridSystem, Statistics};

/// Why an evaluation, and with it a trial step, failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fail {
    /// The right-hand side reported [`crate::OutOfDomain`].
    Domain,
    /// A derivative or the new state is NaN or infinite.
    NonFinite,
    /// The call's evaluation budget (`Tolerances::max_evaluations`) is spent.
    WorkLimit,
}

/// The statistics, and the evaluation count at which the current call's budget ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Counter {
    pub stats: Statistics,
    pub limit: u64,
}

impl Counter {
    /// Fresh statistics and no limit.
    #[inline]
    pub fn unlimited() -> Counter {
        Counter {
            stats: Statistics::default(),
            limit: u64::MAX,
        }
    }

    /// Allows `budget` more evaluations from now on.
    #[inline]
    pub fn allow(&mut self, budget: u64) {
        self.limit = self.stats.evaluations.saturating_add(budget);
    }
}

#[inline(always)]
pub(crate) fn all_finite<const K: usize>(v: &[f64; K]) -> bool {
    // Non-short-circuiting, so that it vectorizes (no serial dependency chain).
    v.iter().fold(true, |acc, &vi| acc & vi.is_finite())
}

/// `dx = f(t, x, modes)`, counted, refused once the budget is spent, and checked for
/// non-finite values.
#[inline(always)]
pub(crate) fn eval<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    count: &mut Counter,
    t: f64,
    x: &[f64; N],
    modes: u32,
    dx: &mut [f64; N],
) -> Result<(), Fail> {
    if count.stats.evaluations >= count.limit {
        return Err(Fail::WorkLimit);
    }
    count.stats.evaluations += 1;
    sys.derivative(t, x, modes, dx).map_err(|_| Fail::Domain)?;
    if all_finite(dx) {
        Ok(())
    } else {
        Err(Fail::NonFinite)
    }
}
