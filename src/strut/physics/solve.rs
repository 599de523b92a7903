//! A safeguarded Newton iteration for the monotone equilibrium equations of the initial states.

/// The root of a strictly increasing function `f` (returning the value and its derivative) on
/// `(-∞, limit)`, where `f` tends to +∞ or at least becomes positive before `limit`, and to −∞
/// (or below zero) as the argument decreases. `guess` is any point below `limit`.
///
/// Brackets by doubling steps downwards and geometric steps towards `limit` upwards, then
/// Newton steps kept inside the bracket (bisection where Newton would leave it). Converges to
/// the last few ulps. `None` if no sign change is found (the load is out of range).
pub fn increasing_root(f: impl Fn(f64) -> (f64, f64), guess: f64, limit: f64) -> Option<f64> {
    if !(guess.is_finite() && guess < limit) {
        return None;
    }
    let (f0, _) = f(guess);
    if f0 == 0.0 {
        return Some(guess);
    }
    let (mut lo, mut hi);
    if f0 < 0.0 {
        lo = guess;
        hi = f64::NAN;
        for k in 1..=64 {
            let x = limit - (limit - guess) * 0.5f64.powi(k);
            if x >= limit {
                break;
            }
            if f(x).0 > 0.0 {
                hi = x;
                break;
            }
            lo = x;
        }
    } else {
        hi = guess;
        lo = f64::NAN;
        let mut step = 1e-3 * (1.0 + guess.abs());
        for _ in 0..200 {
            let x = hi - step;
            if f(x).0 < 0.0 {
                lo = x;
                break;
            }
            hi = x;
            step *= 2.0;
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let mut x = 0.5 * (lo + hi);
    for iteration in 0..300 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return Some(x);
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / dfx;
        // Newton inside the bracket; plain bisection after 40 iterations (a jump in `f`, such as
        // the tyre damper's at touch-down, has no Newton root).
        let next = if iteration < 40 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if next == x || (next - x).abs() <= 2.0 * f64::EPSILON * x.abs() {
            return Some(next);
        }
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            // The bracket is two adjacent floats.
            return Some(if f(lo).0.abs() <= f(hi).0.abs() {
                lo
            } else {
                hi
            });
        }
        x = next;
    }
    Some(x)
}
