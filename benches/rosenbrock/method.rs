//! Rodas3 (Sandu et al. 1997, the coefficients of KPP's `Rodas3`): a 4-stage Rosenbrock method
//! of order 3 with an embedded solution of order 2, stiffly accurate (the last stage's argument
//! is the embedded solution, the step's result that argument plus the last stage), L-stable.
//! Stage 2 reuses the right-hand side of stage 1 and stages 3 and 4 share t + h, so a step
//! costs 3 right-hand sides (one of them the FSAL derivative at the start), one Jacobian and one
//! factorisation of I/(γh) − J, γ = 1/2, and four solves with it.
//!
//! Why this one (docs/oleostrut.md §14.9): of the order-3 candidates named in issue 11, ROS3P is
//! not stiffly accurate and not L-stable (|R(∞)| ≈ 0.73: the stiff top-out mode would ring);
//! ROS34PW2 and Rodas3 are both, with an embedded order-2 estimate, but Rodas3's coefficients
//! are small rationals (nothing to mistype) and it needs one right-hand side fewer per step.
//!
//! Form (Hairer–Wanner's, as KPP writes it, autonomous: the landing's inputs are constant, so
//! f_t = 0):  (I/(γh) − J) K_i = f(x + Σ_j a_ij K_j) + Σ_j (c_ij / h) K_j.

// The loops run in lock step over several fixed-size arrays; index loops are clearest.
#![allow(clippy::needless_range_loop)]

/// γ of Rodas3.
pub const GAMMA: f64 = 0.5;
const A31: f64 = 2.0;
const A41: f64 = 2.0;
const A43: f64 = 1.0;
const C21: f64 = 4.0;
const C31: f64 = 1.0;
const C32: f64 = -1.0;
const C41: f64 = 1.0;
const C42: f64 = -1.0;
const C43: f64 = -8.0 / 3.0;

/// One Rodas3 step of size `h` from `x` with `f0 = f(t, x)`: `f(t_stage, y, out)` evaluates the
/// right-hand side (stages 3 and 4 at t + h), `solve(r)` overwrites `r` with
/// (I/(γh) − J)⁻¹ r. Writes the order-3 result to `x_new` and the error estimate
/// (result minus the embedded order-2 solution, i.e. K_4) to `err`.
#[allow(clippy::too_many_arguments)]
pub fn step<const N: usize, E>(
    t: f64,
    x: &[f64; N],
    f0: &[f64; N],
    h: f64,
    f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
    solve: &mut impl FnMut(&mut [f64; N]),
    x_new: &mut [f64; N],
    err: &mut [f64; N],
) -> Result<(), E> {
    let inv_h = 1.0 / h;
    let mut k1 = *f0;
    solve(&mut k1);
    let mut k2: [f64; N] = std::array::from_fn(|i| f0[i] + C21 * inv_h * k1[i]);
    solve(&mut k2);
    let y: [f64; N] = std::array::from_fn(|i| x[i] + A31 * k1[i]);
    let mut k3 = [0.0; N];
    f(t + h, &y, &mut k3)?;
    for i in 0..N {
        k3[i] += inv_h * (C31 * k1[i] + C32 * k2[i]);
    }
    solve(&mut k3);
    let y: [f64; N] = std::array::from_fn(|i| x[i] + A41 * k1[i] + A43 * k3[i]);
    let mut k4 = [0.0; N];
    f(t + h, &y, &mut k4)?;
    for i in 0..N {
        k4[i] += inv_h * (C41 * k1[i] + C42 * k2[i] + C43 * k3[i]);
    }
    solve(&mut k4);
    for i in 0..N {
        x_new[i] = y[i] + k4[i];
        err[i] = k4[i];
    }
    Ok(())
}

/// Cubic Hermite interpolation on a step from (x0, f0) to (x1, f1) over h, at fraction θ:
/// third order, the order of the method (Rodas3 has no continuous extension of its own).
pub fn hermite<const N: usize>(
    x0: &[f64; N],
    f0: &[f64; N],
    x1: &[f64; N],
    f1: &[f64; N],
    h: f64,
    theta: f64,
    out: &mut [f64; N],
) {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = 1.0 - h00;
    let h11 = t3 - t2;
    for i in 0..N {
        out[i] = h00 * x0[i] + h01 * x1[i] + h * (h10 * f0[i] + h11 * f1[i]);
    }
}

/// LU factorisation with partial pivoting of a K×K matrix, in place; `None` if singular.
pub struct Lu<const K: usize> {
    a: [[f64; K]; K],
    pivot: [usize; K],
}

impl<const K: usize> Lu<K> {
    pub fn new(mut a: [[f64; K]; K]) -> Option<Self> {
        let mut pivot = [0; K];
        for c in 0..K {
            let p = (c..K).fold(c, |p, r| if a[r][c].abs() > a[p][c].abs() { r } else { p });
            if a[p][c] == 0.0 {
                return None;
            }
            a.swap(c, p);
            pivot[c] = p;
            for r in c + 1..K {
                let l = a[r][c] / a[c][c];
                a[r][c] = l;
                for j in c + 1..K {
                    a[r][j] -= l * a[c][j];
                }
            }
        }
        Some(Lu { a, pivot })
    }

    pub fn solve(&self, b: &mut [f64; K]) {
        // The factorisation swapped whole rows (its multipliers too): all interchanges first.
        for c in 0..K {
            b.swap(c, self.pivot[c]);
        }
        for c in 0..K {
            for r in c + 1..K {
                b[r] -= self.a[r][c] * b[c];
            }
        }
        for c in (0..K).rev() {
            for j in c + 1..K {
                b[c] -= self.a[c][j] * b[j];
            }
            b[c] /= self.a[c][c];
        }
    }
}

/// Largest residual |A x − b| of the LU's solve on a 4×4 matrix that pivots at every column.
pub fn lu_residual() -> f64 {
    let a = [
        [1e-3, 2.0, 3.0, 4.0],
        [2.0, 1e-3, 5.0, 1.0],
        [7.0, 1.0, 1e-3, 2.0],
        [1.0, 9.0, 2.0, 1e-3],
    ];
    let b = [1.0, -2.0, 3.0, 0.5];
    let mut x = b;
    Lu::<4>::new(a).expect("regular").solve(&mut x);
    (0..4)
        .map(|r| ((0..4).map(|c| a[r][c] * x[c]).sum::<f64>() - b[r]).abs())
        .fold(0.0, f64::max)
}

/// Observed convergence orders of Rodas3 (result, embedded solution) on van der Pol (μ = 1,
/// from (2, 0) to t = 1, exact Jacobian) with fixed steps 0.1/2^k against a 1/12 800 s run:
/// log2 of the error ratio of the last halving. A check of the coefficients, run by the bench.
pub fn observed_orders() -> (f64, f64) {
    let rhs = |x: &[f64; 2], d: &mut [f64; 2]| {
        d[0] = x[1];
        d[1] = (1.0 - x[0] * x[0]) * x[1] - x[0];
    };
    let run = |n: usize, embedded: bool| -> [f64; 2] {
        let h = 1.0 / n as f64;
        let mut x = [2.0, 0.0];
        for k in 0..n {
            let j = [[0.0, 1.0], [-2.0 * x[0] * x[1] - 1.0, 1.0 - x[0] * x[0]]];
            let m = std::array::from_fn(|r| {
                std::array::from_fn(|c| f64::from(u8::from(r == c)) / (GAMMA * h) - j[r][c])
            });
            let lu = Lu::<2>::new(m).expect("regular");
            let mut f0 = [0.0; 2];
            rhs(&x, &mut f0);
            let (mut x1, mut e) = ([0.0; 2], [0.0; 2]);
            step::<2, ()>(
                k as f64 * h,
                &x,
                &f0,
                h,
                &mut |_, y, d| {
                    rhs(y, d);
                    Ok(())
                },
                &mut |r| lu.solve(r),
                &mut x1,
                &mut e,
            )
            .expect("no domain");
            x = if embedded {
                [x1[0] - e[0], x1[1] - e[1]]
            } else {
                x1
            };
        }
        x
    };
    let exact = run(12_800, false);
    let error = |n, emb| {
        let x = run(n, emb);
        (x[0] - exact[0]).hypot(x[1] - exact[1])
    };
    (
        (error(40, false) / error(80, false)).log2(),
        (error(40, true) / error(80, true)).log2(),
    )
}
