//! Dormand–Prince 5(4) (Hairer's DOPRI5 coefficients) with Shampine's 4th-order continuous
//! extension ("contd5") and switching-event location on it.
//!
//! # Why this method
//! * The strut has about ten states and a cheap right-hand side, so an explicit method costs
//!   six evaluations per step and no Jacobian, no linear algebra and no allocation; an implicit
//!   method would spend more on its Newton iteration than this spends on extra steps.
//! * The stiffness is moderate: the fastest time constants (stops, tanh friction against the
//!   lower mass) are about 0.2 ms, i.e. eigenvalues of about -5000 1/s. DOPRI5's stability
//!   boundary (|hλ| ≈ 3.3) still allows steps of about 0.6 ms against communication steps of
//!   1 ms, so the step-size control (not stability) decides most of the time.
//! * Fifth order with local extrapolation is efficient at the tight tolerances the energy
//!   balance needs, and the free 4th-order dense output lets the discontinuities (tyre
//!   touchdown, Merritt switch) and kinks be located as roots of `g_i` on the continuous
//!   extension, so no error-controlled step ever straddles one.
//!
//! # Determinism
//! The only state carried from one [`Integrator::advance`] call to the next that influences
//! the result is the proposed step size (statistics never do). The step-size controller is a
//! plain (memoryless) I-controller: the future of an integration depends only on
//! (system, tolerances, t, x, modes, proposed step), bit for bit.
//!
//! [`Integrator::advance_reusing`] may in addition reuse the FSAL derivative (and switching
//! functions) of the point where the previous call ended instead of evaluating them again. It
//! does so only when that point, its modes and the caller's identity of the right-hand side
//! ([`RhsKey`]) are bitwise equal to the new start, i.e. when the evaluation would give the very
//! same bits, so the results are identical with and without the cache (which is therefore not
//! part of any saved state: a restored integrator simply evaluates once more).

// The inner loops run in lock step over several fixed-size arrays; index loops are clearest.
#![allow(clippy::needless_range_loop)]

use super::{modes_from_signs, Event, HybridSystem, SolverError, Statistics, Tolerances};

/// More located events than this in one [`Integrator::advance`] call is reported as
/// [`SolverError::TooManyEvents`] (a chattering switching surface).
pub const MAX_EVENTS_PER_CALL: usize = 10_000;

/// Safety factor of the step-size controller.
const SAFETY: f64 = 0.9;
/// Smallest ratio new/old step.
const FAC_MIN: f64 = 0.2;
/// Largest ratio new/old step.
const FAC_MAX: f64 = 10.0;
/// Step reduction after the right-hand side left its domain or became non-finite.
const FAIL_SHRINK: f64 = 0.25;
/// The last step of an interval may be stretched by this factor to avoid a sliver step.
const LAST_STEP_STRETCH: f64 = 1.01;
/// Factor on Hairer's initial step estimate. HINIT assumes a solution that is smooth on the
/// scale of the step; a landing starts at touchdown with a transient of some ten microseconds
/// (the friction's tanh as the stroke rate leaves 0, the Merritt switch), which HINIT's 1 ms
/// first step jumps over with a fooled error estimate: the default landing was off by
/// 6.8e-5 of the peak force at t = 1 ms, and is off by 6e-7 starting 100 times smaller. The
/// controller grows the step tenfold per step, so this costs two or three steps once per run.
const INITIAL_STEP_SAFETY: f64 = 0.01;
/// Probe time used by [`Integrator::restart_modes`] to resolve `g_i == 0`:
/// `max(PROBE_ABS, PROBE_REL |t|)`, i.e. 1 ns up to t = 1000 s and then thousands of ulps of
/// `t` (so that `t + eps` is resolved), far below the model's 0.2 ms time constants.
const PROBE_ABS: f64 = 1e-9;
const PROBE_REL: f64 = 1e-12;
/// Root-finder time tolerance: `max(ROOT_ULPS * eps * |t|, ROOT_REL * h)`.
const ROOT_ULPS: f64 = 4.0;
const ROOT_REL: f64 = 1e-14;
/// Limit on root-finder iterations (bisection safeguard makes ~160 the worst case).
const MAX_ROOT_ITERATIONS: usize = 200;

// Butcher tableau of Dormand & Prince (1980), as in Hairer's DOPRI5.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output of Shampine (1986).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The caller's identity of the right-hand side at one instant, for
/// [`Integrator::advance_reusing`]: two keys may only be equal (bitwise) if `derivative` and
/// `switching` at that instant give bitwise identical results for every `(x, modes)`. Pad
/// unused words with 0.
pub type RhsKey = [u64; 8];

/// FSAL derivative and switching functions at the point where the last call ended.
/// Updated in place (no `Option` moves of the whole record on the hot path).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fsal<const N: usize, const M: usize> {
    /// False until an `advance_reusing` call completes with a current derivative.
    valid: bool,
    key: RhsKey,
    t: f64,
    x: [f64; N],
    modes: u32,
    k1: [f64; N],
    g: [f64; M],
}

/// Why a trial step failed before its error test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fail {
    Domain,
    NonFinite,
}

/// Explicit Dormand–Prince 5(4) integrator for a [`HybridSystem`] with `N` states and `M`
/// switching functions. Fixed-size arrays only: no heap allocation anywhere.
///
/// The only integration state is the proposed step size; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator<const N: usize, const M: usize> {
    /// Proposed size of the next step; 0 = choose automatically.
    h: f64,
    stats: Statistics,
    /// End point of the last [`Integrator::advance_reusing`] call, if it completed.
    fsal: Fsal<N, M>,
}

impl<const N: usize, const M: usize> Default for Integrator<N, M> {
    fn default() -> Self {
        Self::new()
    }
}

/// Scratch of one step, on the stack. `t`, `x`, `k1` are the last accepted point and the
/// derivative there under the current modes.
struct Work<const N: usize> {
    t: f64,
    x: [f64; N],
    k1: [f64; N],
    k2: [f64; N],
    k3: [f64; N],
    k4: [f64; N],
    k5: [f64; N],
    k6: [f64; N],
    k7: [f64; N],
    y: [f64; N],
    x_new: [f64; N],
}

/// The continuous extension of an accepted step.
struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    r1: [f64; N],
    r2: [f64; N],
    r3: [f64; N],
    r4: [f64; N],
    r5: [f64; N],
}

impl<const N: usize> Dense<N> {
    fn new(w: &Work<N>, h: f64) -> Self {
        let mut d = Dense {
            t0: w.t,
            h,
            r1: w.x,
            r2: [0.0; N],
            r3: [0.0; N],
            r4: [0.0; N],
            r5: [0.0; N],
        };
        for i in 0..N {
            let ydiff = w.x_new[i] - w.x[i];
            let bspl = h * w.k1[i] - ydiff;
            d.r2[i] = ydiff;
            d.r3[i] = bspl;
            d.r4[i] = ydiff - h * w.k7[i] - bspl;
            d.r5[i] = h
                * (D1 * w.k1[i]
                    + D3 * w.k3[i]
                    + D4 * w.k4[i]
                    + D5 * w.k5[i]
                    + D6 * w.k6[i]
                    + D7 * w.k7[i]);
        }
        d
    }

    fn eval(&self, t: f64, out: &mut [f64; N]) {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        for i in 0..N {
            out[i] = self.r1[i]
                + s * (self.r2[i] + s1 * (self.r3[i] + s * (self.r4[i] + s1 * self.r5[i])));
        }
    }
}

/// A point on the step with its switching functions.
#[derive(Clone, Copy)]
struct Point<const N: usize, const M: usize> {
    t: f64,
    x: [f64; N],
    g: [f64; M],
}

#[inline(always)]
fn all_finite<const K: usize>(v: &[f64; K]) -> bool {
    // Non-short-circuiting, so that it vectorizes (no serial dependency chain).
    v.iter().fold(true, |acc, &vi| acc & vi.is_finite())
}

#[inline(always)]
fn eval<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    stats: &mut Statistics,
    t: f64,
    x: &[f64; N],
    modes: u32,
    dx: &mut [f64; N],
) -> Result<(), Fail> {
    stats.evaluations += 1;
    sys.derivative(t, x, modes, dx).map_err(|_| Fail::Domain)?;
    if all_finite(dx) {
        Ok(())
    } else {
        Err(Fail::NonFinite)
    }
}

/// Bits `0..M`.
const fn mode_mask(m: usize) -> u32 {
    if m >= 32 {
        u32::MAX
    } else {
        (1u32 << m) - 1
    }
}

/// Modes at `(t, x)` given the switching functions `g` there; see [`Integrator::restart_modes`].
fn resolve_modes<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    stats: &mut Statistics,
    t: f64,
    x: &[f64; N],
    g: &[f64; M],
) -> u32 {
    let mut modes = modes_from_signs(g);
    let zero = g.iter().enumerate().fold(
        0u32,
        |bits, (i, &gi)| if gi == 0.0 { bits | (1 << i) } else { bits },
    );
    if zero == 0 {
        return modes;
    }
    // Probe the direction of motion with a Heun step of length eps (second order, so that
    // g = 0 with zero first derivative but non-zero curvature is resolved too).
    let eps = PROBE_ABS.max(PROBE_REL * t.abs());
    let mut d0 = [0.0; N];
    if eval(sys, stats, t, x, modes, &mut d0).is_err() {
        return modes;
    }
    let mut x1 = [0.0; N];
    for i in 0..N {
        x1[i] = x[i] + eps * d0[i];
    }
    let mut d1 = [0.0; N];
    if eval(sys, stats, t + eps, &x1, modes, &mut d1).is_ok() {
        for i in 0..N {
            x1[i] = x[i] + 0.5 * eps * (d0[i] + d1[i]);
        }
    }
    let mut g1 = [0.0; M];
    sys.switching(t + eps, &x1, &mut g1);
    let mut bits = zero;
    while bits != 0 {
        let i = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        if g1[i] > 0.0 {
            modes |= 1 << i;
        }
    }
    modes
}

impl<const N: usize, const M: usize> Integrator<N, M> {
    pub fn new() -> Self {
        const { assert!(N >= 1 && M <= 32, "need N >= 1 states and M <= 32 switches") };
        Self {
            h: 0.0,
            stats: Statistics::default(),
            fsal: Fsal {
                valid: false,
                key: [0; 8],
                t: 0.0,
                x: [0.0; N],
                modes: 0,
                k1: [0.0; N],
                g: [0.0; M],
            },
        }
    }

    /// Size of the next step the integrator will try (0 = not chosen yet).
    pub fn proposed_step(&self) -> f64 {
        self.h
    }

    /// Restores the proposed step size (e.g. from a serialized FMU state). 0, negative or
    /// non-finite values mean "choose automatically" (Hairer's initial-step heuristic).
    pub fn set_proposed_step(&mut self, h: f64) {
        self.h = if h > 0.0 && h.is_finite() { h } else { 0.0 };
    }

    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    pub fn reset_statistics(&mut self) {
        self.stats = Statistics::default();
    }

    /// Modes at a (re)start point: bit `i` is set where `g_i(t, x) > 0`. Where `g_i == 0`
    /// exactly, the direction of motion decides: the derivative under the provisional modes
    /// (bits from `g > 0`) drives a short Heun probe to `t + eps` (`eps = max(1e-9, 1e-12 |t|)`),
    /// and the bit is set if `g_i > 0` there. Costs two derivative evaluations, and only
    /// when some `g_i` is exactly zero.
    pub fn restart_modes<S: HybridSystem<N, M>>(sys: &S, t: f64, x: &[f64; N]) -> u32 {
        let mut g = [0.0; M];
        sys.switching(t, x, &mut g);
        resolve_modes(sys, &mut Statistics::default(), t, x, &g)
    }

    /// Integrates from `*t` to `t_end`, holding `modes` fixed within each step and locating
    /// every sign change of a switching function (reported through `on_event`, after which
    /// the modes are re-evaluated with [`Self::restart_modes`] and the integration restarts).
    ///
    /// On success `*t == t_end` exactly. On error `*t`, `*x` and `*modes` hold the last
    /// accepted point (a step end or a located event). `t_end <= *t` does nothing.
    /// `modes` should be consistent with the signs of `g` at the start, normally from
    /// [`Self::restart_modes`] (an inconsistent bit is corrected by an event right after the
    /// start); bits at or above `M` are passed through untouched. `tol.max_step <= 0` means
    /// unlimited; `tol.absolute` should be positive.
    ///
    /// A trial step whose right-hand side returns `OutOfDomain` or a non-finite value is
    /// rejected and retried with a quarter of the step; only when the step would fall below
    /// `16 eps max(|t|, |t_end|)` is that reported (`OutOfDomain` / `NonFinite` after such
    /// a failure, `StepSizeTooSmall` after failed error tests). A failure at an accepted point
    /// (the start, or just after an event) is reported at once.
    ///
    /// After an event the step size restarts as at a start (the cautious initial-step
    /// estimate) unless the proposal is smaller: the new mode is a new smooth right-hand side.
    ///
    /// Cost: one derivative evaluation (FSAL restart) and one `switching` call per call (none
    /// with [`Self::advance_reusing`] when nothing changed), six evaluations and one
    /// `switching` call per step, plus the root finding and two evaluations at events.
    #[allow(clippy::too_many_arguments)]
    pub fn advance<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        t: &mut f64,
        x: &mut [f64; N],
        modes: &mut u32,
        t_end: f64,
        on_event: &mut dyn FnMut(Event),
    ) -> Result<(), SolverError> {
        self.advance_impl(sys, tol, t, x, modes, t_end, on_event, None)
    }

    /// [`Self::advance`], reusing the FSAL derivative and switching functions of the point
    /// where the previous `advance_reusing` call ended when the new start is that very point:
    /// same `t`, `x` and `modes` (bitwise) and `rhs_at_start` equal to that call's
    /// `rhs_at_end`. `rhs_at_start` / `rhs_at_end` identify the right-hand side at `*t` and at
    /// `t_end` (see [`RhsKey`]; they must also tell apart every system this integrator is used
    /// with). The results are bitwise the same as with [`Self::advance`]; the saving is one
    /// derivative evaluation per call, typically one in seven or eight.
    #[allow(clippy::too_many_arguments)]
    pub fn advance_reusing<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        t: &mut f64,
        x: &mut [f64; N],
        modes: &mut u32,
        t_end: f64,
        on_event: &mut dyn FnMut(Event),
        rhs_at_start: &RhsKey,
        rhs_at_end: &RhsKey,
    ) -> Result<(), SolverError> {
        self.advance_impl(
            sys,
            tol,
            t,
            x,
            modes,
            t_end,
            on_event,
            Some((rhs_at_start, rhs_at_end)),
        )
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn advance_impl<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        t: &mut f64,
        x: &mut [f64; N],
        modes: &mut u32,
        t_end: f64,
        on_event: &mut dyn FnMut(Event),
        keys: Option<(&RhsKey, &RhsKey)>,
    ) -> Result<(), SolverError> {
        if t_end.is_nan() || t.is_nan() {
            return Err(SolverError::NonFinite { time: *t });
        }
        if t_end <= *t {
            return Ok(());
        }
        let mut w = Work {
            t: *t,
            x: *x,
            k1: [0.0; N],
            k2: [0.0; N],
            k3: [0.0; N],
            k4: [0.0; N],
            k5: [0.0; N],
            k6: [0.0; N],
            k7: [0.0; N],
            y: [0.0; N],
            x_new: [0.0; N],
        };
        let mut m = *modes;
        let result = self.run(sys, tol, &mut w, &mut m, t_end, on_event, keys);
        *t = w.t;
        *x = w.x;
        *modes = m;
        result
    }

    #[allow(clippy::too_many_arguments)]
    fn run<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        w: &mut Work<N>,
        modes: &mut u32,
        t_end: f64,
        on_event: &mut dyn FnMut(Event),
        keys: Option<(&RhsKey, &RhsKey)>,
    ) -> Result<(), SolverError> {
        if !w.t.is_finite() || !t_end.is_finite() || !all_finite(&w.x) {
            return Err(SolverError::NonFinite { time: w.t });
        }
        let hmax = if tol.max_step > 0.0 {
            tol.max_step
        } else {
            f64::INFINITY
        };
        let hmin = 16.0 * f64::EPSILON * w.t.abs().max(t_end.abs());
        let mask = mode_mask(M);

        // FSAL derivative and switching functions at the start: reused only if they would be
        // recomputed to the same bits (see `advance_reusing`), else evaluated.
        let c = &mut self.fsal;
        let reuse = c.valid
            && keys.is_some_and(|(start, _)| c.key == *start)
            && c.t.to_bits() == w.t.to_bits()
            && c.modes == *modes
            && c.x
                .iter()
                .zip(&w.x)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        c.valid = false;
        let mut g0 = [0.0; M];
        if reuse {
            w.k1 = c.k1;
            g0 = c.g;
        } else {
            eval(sys, &mut self.stats, w.t, &w.x, *modes, &mut w.k1)
                .map_err(|f| fail_error(f, w.t))?;
            sys.switching(w.t, &w.x, &mut g0);
        }
        // `w.k1` is the derivative at (w.t, w.x) under `modes` (false only after an event
        // located exactly at t_end, where it is not recomputed).
        let mut k1_current = true;

        let mut h = if self.h > 0.0 && self.h.is_finite() {
            self.h
        } else {
            self.initial_step(sys, tol, w, *modes, hmax)
        };
        // A proposal below the resolution of t would make no progress.
        h = h.max(hmin).min(hmax);
        self.h = h;

        let mut rejected = false;
        let mut n_events = 0usize;
        let mut g1 = [0.0; M];
        while w.t < t_end {
            let remaining = t_end - w.t;
            let last = remaining <= LAST_STEP_STRETCH * h;
            let hs = if last { remaining } else { h };
            let t_new = if last { t_end } else { w.t + hs };
            let clipped = hs < h;

            let err = match self.attempt(sys, tol, *modes, w, hs, t_new) {
                Ok(err) if err <= 1.0 => err,
                Ok(err) => {
                    // Error test failed.
                    self.stats.rejected += 1;
                    rejected = true;
                    h = hs / shrink_factor(err);
                    if h < hmin {
                        return Err(SolverError::StepSizeTooSmall { time: w.t });
                    }
                    continue;
                }
                Err(f) => {
                    self.stats.rejected += 1;
                    rejected = true;
                    h = FAIL_SHRINK * hs;
                    if h < hmin {
                        return Err(fail_error(f, w.t));
                    }
                    continue;
                }
            };

            // Accepted: propose the next step.
            self.stats.steps += 1;
            let h_opt = optimal_step(hs, err);
            let mut h_next = if clipped {
                // The step was cut to hit t_end: keep the unclipped proposal unless the
                // estimate of this (not much shorter) step says it is too large.
                if h_opt < h && hs >= 0.5 * h {
                    h_opt.max(FAC_MIN * hs)
                } else {
                    h_opt.min(FAC_MAX * hs).max(h)
                }
            } else {
                h_opt.clamp(FAC_MIN * hs, FAC_MAX * hs)
            };
            if rejected {
                h_next = h_next.min(hs.max(h));
            }
            rejected = false;
            h = h_next.max(hmin).min(hmax);
            self.h = h;

            sys.switching(t_new, &w.x_new, &mut g1);
            let crossed = (modes_from_signs(&g1) ^ *modes) & mask;
            if crossed == 0 {
                w.t = t_new;
                w.x = w.x_new;
                w.k1 = w.k7;
                g0 = g1;
                k1_current = true;
                continue;
            }

            // Event: locate the earliest crossing on the continuous extension.
            let end = Point {
                t: t_new,
                x: w.x_new,
                g: g1,
            };
            let ev = locate(sys, w, hs, *modes, crossed, &g0, end);
            let new_modes =
                (resolve_modes(sys, &mut self.stats, ev.t, &ev.x, &ev.g) & mask) | (*modes & !mask);
            let mut changed = (new_modes ^ *modes) & mask;
            while changed != 0 {
                let i = changed.trailing_zeros() as usize;
                changed &= changed - 1;
                self.stats.events += 1;
                on_event(Event {
                    time: ev.t,
                    index: i,
                    rising: new_modes & (1 << i) != 0,
                });
            }
            w.t = ev.t;
            w.x = ev.x;
            *modes = new_modes;
            g0 = ev.g;
            n_events += 1;
            if n_events > MAX_EVENTS_PER_CALL {
                return Err(SolverError::TooManyEvents { time: w.t });
            }
            k1_current = w.t < t_end;
            if k1_current {
                // New modes: the FSAL derivative is stale.
                eval(sys, &mut self.stats, w.t, &w.x, *modes, &mut w.k1)
                    .map_err(|f| fail_error(f, w.t))?;
                // ... and the right-hand side is a new smooth function, typically with a
                // transient (touchdown, an end stop, the Merritt switch as the stroke rate
                // reverses): restart the step size as at a start unless the proposal is
                // smaller. One evaluation per event; measured on 10 s over five semi-prepared
                // bumps, the error of the 1 ms force outputs at tolerance 1e-6 drops from 4.2e-5
                // to 9.9e-6 of the peak force for 1 % more evaluations (benches/fmu.rs).
                let h0 = self.initial_step(sys, tol, w, *modes, hmax);
                if h0 < h {
                    h = h0.max(hmin);
                    self.h = h;
                }
            }
        }
        if let (Some((_, end)), true) = (keys, k1_current) {
            let c = &mut self.fsal;
            c.valid = true;
            c.key = *end;
            c.t = w.t;
            c.x = w.x;
            c.modes = *modes;
            c.k1 = w.k1;
            c.g = g0;
        }
        Ok(())
    }

    /// One trial step of size `h` from `(w.t, w.x)` with derivative `w.k1`, ending at
    /// `t_new`. Fills `k2..k7` and `x_new`; returns the scaled RMS error estimate.
    #[inline(always)]
    fn attempt<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        modes: u32,
        w: &mut Work<N>,
        h: f64,
        t_new: f64,
    ) -> Result<f64, Fail> {
        let t = w.t;
        let st = &mut self.stats;
        for i in 0..N {
            w.y[i] = w.x[i] + h * (A21 * w.k1[i]);
        }
        eval(sys, st, t + C2 * h, &w.y, modes, &mut w.k2)?;
        for i in 0..N {
            w.y[i] = w.x[i] + h * (A31 * w.k1[i] + A32 * w.k2[i]);
        }
        eval(sys, st, t + C3 * h, &w.y, modes, &mut w.k3)?;
        for i in 0..N {
            w.y[i] = w.x[i] + h * (A41 * w.k1[i] + A42 * w.k2[i] + A43 * w.k3[i]);
        }
        eval(sys, st, t + C4 * h, &w.y, modes, &mut w.k4)?;
        for i in 0..N {
            w.y[i] = w.x[i] + h * (A51 * w.k1[i] + A52 * w.k2[i] + A53 * w.k3[i] + A54 * w.k4[i]);
        }
        eval(sys, st, t + C5 * h, &w.y, modes, &mut w.k5)?;
        for i in 0..N {
            w.y[i] = w.x[i]
                + h * (A61 * w.k1[i]
                    + A62 * w.k2[i]
                    + A63 * w.k3[i]
                    + A64 * w.k4[i]
                    + A65 * w.k5[i]);
        }
        eval(sys, st, t_new, &w.y, modes, &mut w.k6)?;
        for i in 0..N {
            w.x_new[i] = w.x[i]
                + h * (A71 * w.k1[i]
                    + A73 * w.k3[i]
                    + A74 * w.k4[i]
                    + A75 * w.k5[i]
                    + A76 * w.k6[i]);
        }
        if !all_finite(&w.x_new) {
            return Err(Fail::NonFinite);
        }
        eval(sys, st, t_new, &w.x_new, modes, &mut w.k7)?;
        let mut r = [0.0; N];
        for i in 0..N {
            let e = h
                * (E1 * w.k1[i]
                    + E3 * w.k3[i]
                    + E4 * w.k4[i]
                    + E5 * w.k5[i]
                    + E6 * w.k6[i]
                    + E7 * w.k7[i]);
            let sk = (tol.absolute[i] + tol.relative * w.x[i].abs().max(w.x_new[i].abs()))
                .max(f64::MIN_POSITIVE);
            let q = e / sk;
            r[i] = q * q;
        }
        // Four interleaved partial sums: vectorizes and shortens the dependency chain.
        let mut acc = [0.0; 4];
        for (j, &ri) in r.iter().enumerate() {
            acc[j % 4] += ri;
        }
        let sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        let err = (sum / N as f64).sqrt();
        if err.is_finite() {
            Ok(err)
        } else {
            Err(Fail::NonFinite)
        }
    }

    /// Hairer's initial step heuristic (HINIT of DOPRI5, order 5), made
    /// [`INITIAL_STEP_SAFETY`] times more cautious.
    fn initial_step<S: HybridSystem<N, M>>(
        &mut self,
        sys: &S,
        tol: &Tolerances<N>,
        w: &mut Work<N>,
        modes: u32,
        hmax: f64,
    ) -> f64 {
        let mut dnf = 0.0;
        let mut dny = 0.0;
        let mut sk = [0.0; N];
        for i in 0..N {
            sk[i] = (tol.absolute[i] + tol.relative * w.x[i].abs()).max(f64::MIN_POSITIVE);
            dnf += (w.k1[i] / sk[i]).powi(2);
            dny += (w.x[i] / sk[i]).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            0.01 * (dny / dnf).sqrt()
        };
        h = h.min(hmax);
        // Explicit Euler probe; shrink it if it leaves the domain.
        let mut der2 = None;
        for _ in 0..40 {
            for i in 0..N {
                w.y[i] = w.x[i] + h * w.k1[i];
            }
            if eval(sys, &mut self.stats, w.t + h, &w.y, modes, &mut w.k2).is_ok() {
                let mut s = 0.0;
                for i in 0..N {
                    s += ((w.k2[i] - w.k1[i]) / sk[i]).powi(2);
                }
                der2 = Some(s.sqrt() / h);
                break;
            }
            h *= FAIL_SHRINK;
        }
        let Some(der2) = der2 else { return h };
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        let h = (INITIAL_STEP_SAFETY * (100.0 * h).min(h1)).min(hmax);
        // Overflowing scaled norms can give 0 or NaN: fall back to a small step.
        if h > 0.0 && h.is_finite() {
            h
        } else {
            1e-6f64.min(hmax)
        }
    }
}

/// Earliest root over the `crossed` switching functions of the step `(w.t, h)` just
/// accepted (with `x_new`, `k7` filled in). Returns the right end of the final bracket:
/// the first point found where `g` has the new sign, with the dense-output state there.
fn locate<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    w: &Work<N>,
    h: f64,
    modes: u32,
    crossed: u32,
    g0: &[f64; M],
    end: Point<N, M>,
) -> Point<N, M> {
    let dense = Dense::new(w, h);
    let tol_t = (ROOT_ULPS * f64::EPSILON * w.t.abs().max(end.t.abs())).max(ROOT_REL * h);
    let mut best = end;
    let mut bits = crossed;
    while bits != 0 {
        let i = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let old = modes & (1 << i) != 0;
        if (best.g[i] > 0.0) == old {
            // Not yet crossed at the current earliest point: its root lies later and is
            // picked up by the step that restarts there.
            continue;
        }
        best = find_root(sys, &dense, i, old, (w.t, g0[i]), best, tol_t);
    }
    best
}

/// `x^(-1/5)` for `x` in about `[1e-6, 2e3]` to a relative accuracy of about 1e-10 (plenty for
/// a step-size factor), much cheaper than `powf`: an exponent-bit estimate and four
/// division-free Newton steps. Pure IEEE arithmetic, so deterministic.
#[inline(always)]
fn inv_fifth_root(x: f64) -> f64 {
    const ONE: u64 = 0x3ff0_0000_0000_0000;
    let bits = x.to_bits();
    let mut z = f64::from_bits(ONE.wrapping_sub((bits.wrapping_sub(ONE) as i64 / 5) as u64));
    // The estimate is within 8 %; the error e goes to 3 e^2 per step.
    for _ in 0..4 {
        let z2 = z * z;
        z *= 1.2 - 0.2 * x * (z2 * z2 * z);
    }
    z
}

/// `err` below this gives the largest growth anyway: `(SAFETY / FAC_MAX)^5`.
const ERR_TINY: f64 = 5.9049e-6;
/// `err` above this gives the largest reduction anyway: `(SAFETY / FAC_MIN)^5`.
const ERR_HUGE: f64 = 1845.28125;

/// Unlimited optimal next step after an accepted step of size `h` with error `err`
/// (infinite when the error is too small to say).
#[inline(always)]
fn optimal_step(h: f64, err: f64) -> f64 {
    if err <= ERR_TINY {
        f64::INFINITY
    } else {
        h * SAFETY * inv_fifth_root(err)
    }
}

/// Reduction factor (> 1) after a failed error test with `err > 1`.
#[inline(always)]
fn shrink_factor(err: f64) -> f64 {
    if err >= ERR_HUGE {
        1.0 / FAC_MIN
    } else {
        (1.0 / (SAFETY * inv_fifth_root(err))).min(1.0 / FAC_MIN)
    }
}

fn fail_error(f: Fail, time: f64) -> SolverError {
    match f {
        Fail::Domain => SolverError::OutOfDomain { time },
        Fail::NonFinite => SolverError::NonFinite { time },
    }
}

/// Illinois (modified regula falsi) with a bisection safeguard, on `g_i` along the dense
/// output, between `left` (old side) and `right` (new side). Points are classified by the
/// sign rule of the modes (`g > 0` ⇔ bit set), so the result is on the new side whatever
/// the rounding; the left value only steers the secant.
fn find_root<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    dense: &Dense<N>,
    i: usize,
    old: bool,
    left: (f64, f64),
    mut right: Point<N, M>,
    tol_t: f64,
) -> Point<N, M> {
    // phi <= 0 on the old side, >= 0 on the new side.
    let sign = if old { -1.0 } else { 1.0 };
    let (mut tl, mut fl) = (left.0, sign * left.1);
    let mut fr = sign * right.g[i];
    let mut last_side = 0i8;
    let mut slow = 0u8;
    let mut probe = right;
    for _ in 0..MAX_ROOT_ITERATIONS {
        let width = right.t - tl;
        if width <= tol_t {
            break;
        }
        let secant_ok = fl <= 0.0 && fr >= 0.0 && fr > fl;
        let mut tm = if slow >= 2 || !secant_ok {
            slow = 0;
            tl + 0.5 * width
        } else {
            tl + width * (-fl / (fr - fl))
        };
        // Stay strictly inside, at least a quarter tolerance (>= 1 ulp) from either end.
        tm = tm.max(tl + 0.25 * tol_t).min(right.t - 0.25 * tol_t);
        probe.t = tm;
        dense.eval(tm, &mut probe.x);
        sys.switching(tm, &probe.x, &mut probe.g);
        let fm = sign * probe.g[i];
        if (probe.g[i] > 0.0) != old {
            right = probe;
            fr = fm;
            if last_side == 1 {
                fl *= 0.5;
            }
            last_side = 1;
        } else {
            tl = tm;
            fl = fm;
            if last_side == -1 {
                fr *= 0.5;
            }
            last_side = -1;
        }
        if right.t - tl > 0.5 * width {
            slow += 1;
        } else {
            slow = 0;
        }
    }
    right
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::OutOfDomain;

    /// A damped oscillator pushed by a step input `u` held over each call, with a stop at
    /// x = -0.5 (mode bit 0 while x < -0.5) and a time switch at t = 2.5 exactly on a
    /// communication point (bit 1 while t < 2.5).
    struct Forced {
        u: f64,
    }
    impl HybridSystem<2, 2> for Forced {
        fn derivative(
            &self,
            t: f64,
            x: &[f64; 2],
            m: u32,
            dx: &mut [f64; 2],
        ) -> Result<(), OutOfDomain> {
            let stop = if m & 1 != 0 { -1e3 * (x[0] + 0.5) } else { 0.0 };
            let late = if m & 2 != 0 { 0.0 } else { 0.3 * t.sin() };
            dx[0] = x[1];
            dx[1] = self.u - 4.0 * x[0] - 0.2 * x[1] + stop + late;
            Ok(())
        }
        fn switching(&self, t: f64, x: &[f64; 2], g: &mut [f64; 2]) {
            g[0] = -0.5 - x[0];
            g[1] = 2.5 - t;
        }
    }

    /// Runs 0..6 in steps of 0.25 with `u` changing every 1.0; with `reuse`, through
    /// `advance_reusing` keyed by `u`.
    fn forced_run(reuse: bool) -> (Vec<[u64; 2]>, Statistics) {
        let tol = Tolerances {
            relative: 1e-9,
            absolute: [1e-9; 2],
            max_step: f64::INFINITY,
        };
        let mut integ = Integrator::<2, 2>::new();
        let (mut t, mut x) = (0.0, [0.0, 2.0]);
        let mut out = Vec::new();
        for k in 0..24 {
            let sys = Forced {
                u: (k / 4) as f64 * 0.7 - 1.0,
            };
            let key = [sys.u.to_bits(), 0, 0, 0, 0, 0, 0, 0];
            let mut m = Integrator::<2, 2>::restart_modes(&sys, t, &x);
            let t_end = 0.25 * (k + 1) as f64;
            let on_event = &mut |_| {};
            if reuse {
                integ.advance_reusing(
                    &sys, &tol, &mut t, &mut x, &mut m, t_end, on_event, &key, &key,
                )
            } else {
                integ.advance(&sys, &tol, &mut t, &mut x, &mut m, t_end, on_event)
            }
            .unwrap();
            out.push(x.map(f64::to_bits));
        }
        (out, integ.statistics())
    }

    #[test]
    fn reusing_the_fsal_derivative_changes_no_bit() {
        let (plain, s_plain) = forced_run(false);
        let (reused, s_reused) = forced_run(true);
        assert_eq!(plain, reused);
        assert_eq!(s_plain.steps, s_reused.steps);
        assert!(s_plain.events >= 3, "{s_plain:?}");
        // 24 calls, of which the first, the five after an input change and the one after the
        // event at t = 2.5 (a communication point) cannot reuse.
        assert_eq!(s_plain.evaluations - s_reused.evaluations, 24 - 7);
        // A copy of the integrator carries the cache with it; a fresh one with the proposed
        // step alone (a restored FMU state) recomputes and continues identically.
        let sys = Forced { u: 0.4 };
        let tol = Tolerances {
            relative: 1e-9,
            absolute: [1e-9; 2],
            max_step: f64::INFINITY,
        };
        let key = [sys.u.to_bits(), 0, 0, 0, 0, 0, 0, 0];
        let mut a = Integrator::<2, 2>::new();
        let (mut t, mut x, mut m) = (0.0, [0.2, 0.0], 0);
        a.advance_reusing(
            &sys,
            &tol,
            &mut t,
            &mut x,
            &mut m,
            0.5,
            &mut |_| {},
            &key,
            &key,
        )
        .unwrap();
        let mut b = Integrator::<2, 2>::new();
        b.set_proposed_step(a.proposed_step());
        let mut runs = Vec::new();
        for integ in [&mut a, &mut b] {
            let (mut t, mut x, mut m) = (t, x, m);
            for k in 1..=4 {
                let t_end = 0.5 + 0.5 * k as f64;
                integ
                    .advance_reusing(
                        &sys,
                        &tol,
                        &mut t,
                        &mut x,
                        &mut m,
                        t_end,
                        &mut |_| {},
                        &key,
                        &key,
                    )
                    .unwrap();
            }
            runs.push((t.to_bits(), x.map(f64::to_bits), m));
        }
        assert_eq!(runs[0], runs[1]);
    }

    #[test]
    fn fifth_root_is_accurate_where_used() {
        let mut x = ERR_TINY;
        while x < ERR_HUGE {
            let exact = x.powf(-0.2);
            let rel = (inv_fifth_root(x) - exact).abs() / exact;
            assert!(rel < 1e-10, "x = {x:e}: rel error {rel:e}");
            x *= 1.0137;
        }
        assert_eq!(optimal_step(1.0, 0.0), f64::INFINITY);
        assert!((optimal_step(1.0, 1.0) - SAFETY).abs() < 1e-12);
        assert_eq!(shrink_factor(1e6), 1.0 / FAC_MIN);
    }
}
