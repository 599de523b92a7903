//! The continuous extension of an accepted step: Shampine's 4th-order interpolant of DOPRI5
//! ("contd5"), on which switching events are located.

// The loops run in lock step over several fixed-size arrays; index loops are clearest.
#![allow(clippy::needless_range_loop)]

use crate::tableau::{D1, D3, D4, D5, D6, D7};

/// The dense output of one step from `t0` to `t0 + h`.
pub(crate) struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    r1: [f64; N],
    r2: [f64; N],
    r3: [f64; N],
    r4: [f64; N],
    r5: [f64; N],
}

impl<const N: usize> Dense<N> {
    /// From the step of size `h` from `(t0, x)` to `x_new` and its stages
    /// `k = [k1, k3, k4, k5, k6, k7]` (k2 has no weight; k7 is the derivative at `x_new`).
    pub fn new(t0: f64, h: f64, x: &[f64; N], x_new: &[f64; N], k: [&[f64; N]; 6]) -> Self {
        let [k1, k3, k4, k5, k6, k7] = k;
        let mut d = Dense {
            t0,
            h,
            r1: *x,
            r2: [0.0; N],
            r3: [0.0; N],
            r4: [0.0; N],
            r5: [0.0; N],
        };
        for i in 0..N {
            let ydiff = x_new[i] - x[i];
            let bspl = h * k1[i] - ydiff;
            d.r2[i] = ydiff;
            d.r3[i] = bspl;
            d.r4[i] = ydiff - h * k7[i] - bspl;
            d.r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        d
    }

    /// Start of the step.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// Size of the step.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The interpolated state at `t`.
    pub fn eval(&self, t: f64, out: &mut [f64; N]) {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        for i in 0..N {
            out[i] = self.r1[i]
                + s * (self.r2[i] + s1 * (self.r3[i] + s * (self.r4[i] + s1 * self.r5[i])));
        }
    }
}
