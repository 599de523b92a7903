//! Event location: the modes at a (re)start point, and the earliest sign change of a switching
//! function on the dense output of a step.

// The loops run in lock step over several fixed-size arrays; index loops are clearest.
#![allow(clippy::needless_range_loop)]

use crate::dense::Dense;
use crate::evaluation::{eval, Counter};
use crate::{modes_from_signs, HybridSystem};

/// More located events than this in one [`crate::Integrator::advance`] call is reported as
/// [`crate::SolverError::TooManyEvents`] (a chattering switching surface).
pub const MAX_EVENTS_PER_CALL: usize = 10_000;

/// Probe time used by [`resolve_modes`] to resolve `g_i == 0`:
/// `max(PROBE_ABS, PROBE_REL |t|)`, i.e. 1 ns up to t = 1000 s and then thousands of ulps of
/// `t` (so that `t + eps` is resolved): meant to lie far below the system's time constants.
const PROBE_ABS: f64 = 1e-9;
const PROBE_REL: f64 = 1e-12;
/// Root-finder time tolerance: `max(ROOT_ULPS * eps * |t|, ROOT_REL * h)`.
const ROOT_ULPS: f64 = 4.0;
const ROOT_REL: f64 = 1e-14;
/// Limit on root-finder iterations (bisection safeguard makes ~160 the worst case).
const MAX_ROOT_ITERATIONS: usize = 200;

/// Bits `0..M`.
#[inline]
pub(crate) const fn mode_mask(m: usize) -> u32 {
    if m >= 32 {
        u32::MAX
    } else {
        (1u32 << m) - 1
    }
}

/// A point on the step with its switching functions.
#[derive(Clone, Copy)]
pub(crate) struct Point<const N: usize, const M: usize> {
    pub t: f64,
    pub x: [f64; N],
    pub g: [f64; M],
}

/// Modes at `(t, x)` given the switching functions `g` there; see
/// [`crate::Integrator::restart_modes`].
pub(crate) fn resolve_modes<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    count: &mut Counter,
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
    if eval(sys, count, t, x, modes, &mut d0).is_err() {
        return modes;
    }
    let mut x1 = [0.0; N];
    for i in 0..N {
        x1[i] = x[i] + eps * d0[i];
    }
    let mut d1 = [0.0; N];
    if eval(sys, count, t + eps, &x1, modes, &mut d1).is_ok() {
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

/// Earliest root over the `crossed` switching functions of the step just accepted, given
/// its dense output, the switching functions `g0` at its start and the point `end` at its end.
/// Returns the right end of the final bracket: the first point found where `g` has the new
/// sign, with the dense-output state there.
pub(crate) fn locate<S: HybridSystem<N, M>, const N: usize, const M: usize>(
    sys: &S,
    dense: &Dense<N>,
    modes: u32,
    crossed: u32,
    g0: &[f64; M],
    end: Point<N, M>,
) -> Point<N, M> {
    let t0 = dense.t0();
    let tol_t = (ROOT_ULPS * f64::EPSILON * t0.abs().max(end.t.abs())).max(ROOT_REL * dense.h());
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
        best = find_root(sys, dense, i, old, (t0, g0[i]), best, tol_t);
    }
    best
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
