//! Gas spring, docs/oleostrut.md §4: primary stage, break-over, secondary stage behind a massless separator.

use crate::solver::OutOfDomain;

/// The two polytropic charges, with every constant of §4 precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Polytropic exponent n.
    n: f64,
    /// Pneumatic area A_a.
    area: f64,
    /// p_atm A_a (the ambient share of the gas force and, times s, of its energy).
    ambient_force: f64,
    v10: f64,
    p10: f64,
    v20: f64,
    p20: f64,
    /// V_20 > 0.
    double: bool,
    /// Break-over stroke s_b (1e10 for a single stage).
    s_b: f64,
    /// Primary volume at break-over V_1b (V_10 for a single stage, unused there).
    v1b: f64,
    /// V_10 + V_20.
    v_total: f64,
    /// C_2 = V_10 p_10^(1/n) + V_20 p_20^(1/n).
    c2: f64,
    /// Stored energy of the primary charge at break-over (without the ambient term).
    energy_at_breakover: f64,
    /// p_20 (V_1b + V_20): the stage-2 invariant p V_act at break-over.
    pv_breakover: f64,
    /// ln p_10 + n ln V_10 and n ln C_2: the pressure laws p_10 (V_10/V)^n and (C_2/V)^n as
    /// p = exp(k − n ln V). One `ln` and one `exp` instead of a division and a `powf` cost a
    /// quarter fewer instructions (10 % of the landing benchmark); accurate to a few ulps (the
    /// exponent is about 15, whose rounding is 2e-15 relative).
    log_k1: f64,
    log_k2: f64,
}

/// Break-over stroke reported for a single-stage strut (docs/oleostrut.md §12: "1e10 m for a single stage").
pub const SINGLE_STAGE_BREAKOVER: f64 = 1e10;

/// (e^(a x) − 1)/a, continuous at a = 0 (where it is x): the polytropic work integral
/// written so that n → 1 has no cancellation.
#[inline]
fn expm1_over(x: f64, a: f64) -> f64 {
    if a == 0.0 {
        x
    } else {
        (a * x).exp_m1() / a
    }
}

impl Gas {
    /// Precomputes §4.2/§4.3 from validated parameters (V_10 > 0, p_10 > 0, p_20 > p_10 if V_20 > 0).
    pub fn new(n: f64, area: f64, p_atm: f64, v10: f64, p10: f64, v20: f64, p20: f64) -> Gas {
        let double = v20 > 0.0;
        let inv_n = 1.0 / n;
        let (s_b, v1b) = if double {
            let r = (p10 / p20).powf(inv_n);
            (v10 / area * (1.0 - r), v10 * r)
        } else {
            (SINGLE_STAGE_BREAKOVER, v10)
        };
        let c2 = v10 * p10.powf(inv_n) + if double { v20 * p20.powf(inv_n) } else { 0.0 };
        let energy_at_breakover = if double {
            p10 * v10 * expm1_over((v10 / v1b).ln(), n - 1.0)
        } else {
            0.0
        };
        Gas {
            n,
            area,
            ambient_force: p_atm * area,
            v10,
            p10,
            v20,
            p20,
            double,
            s_b,
            v1b,
            v_total: v10 + if double { v20 } else { 0.0 },
            c2,
            energy_at_breakover,
            pv_breakover: if double { p20 * (v1b + v20) } else { 0.0 },
            log_k1: p10.ln() + n * v10.ln(),
            log_k2: if double { n * c2.ln() } else { 0.0 },
        }
    }

    /// s_b, or [`SINGLE_STAGE_BREAKOVER`] for a single stage.
    #[inline]
    pub fn breakover_stroke(&self) -> f64 {
        self.s_b
    }

    /// V_1b, the primary volume at break-over.
    pub fn breakover_volume(&self) -> f64 {
        self.v1b
    }

    /// True for a double-stage strut (V_20 > 0).
    #[inline]
    pub fn is_double(&self) -> bool {
        self.double
    }

    /// C_2 of §4.3.
    pub fn c2(&self) -> f64 {
        self.c2
    }

    /// The stroke at which the gas volume of the outermost law reaches zero
    /// ((V_10 + V_20)/A_a, or V_10/A_a for a single stage).
    pub fn stroke_limit(&self) -> f64 {
        self.v_total / self.area
    }

    /// The stage the gas is in at stroke `s` when nothing is held: 2 iff `s > s_b`.
    #[inline]
    pub fn stage2_at(&self, s: f64) -> bool {
        self.double && s > self.s_b
    }

    /// Pressure and active gas volume V_act with the stage held: the stage-1 law
    /// (V_1 = V_10 − A_a s) is used beyond s_b and the stage-2 law below it while the mode
    /// says so. `stage2` is ignored for a single stage. Fails if V_act <= 0.
    #[inline]
    pub fn state(&self, s: f64, stage2: bool) -> Result<(f64, f64), OutOfDomain> {
        if stage2 && self.double {
            let v = self.v_total - self.area * s;
            if v > 0.0 {
                Ok(((self.log_k2 - self.n * v.ln()).exp(), v))
            } else {
                Err(OutOfDomain)
            }
        } else {
            let v = self.v10 - self.area * s;
            if v > 0.0 {
                Ok(((self.log_k1 - self.n * v.ln()).exp(), v))
            } else {
                Err(OutOfDomain)
            }
        }
    }

    /// Gas force (p − p_atm) A_a for a pressure p.
    #[inline]
    pub fn force_from_pressure(&self, p: f64) -> f64 {
        p * self.area - self.ambient_force
    }

    /// The two gas volumes (V_1, V_2) of §4.3 from the polytropic invariants at pressure `p`
    /// in stage 2 (V_i = V_i0 (p_i0/p)^(1/n)); in stage 1, (V_10 − A_a s, V_20).
    pub fn volumes(&self, s: f64, stage2: bool) -> Result<(f64, f64), OutOfDomain> {
        let (p, v) = self.state(s, stage2)?;
        if stage2 && self.double {
            let inv_n = 1.0 / self.n;
            Ok((
                self.v10 * (self.p10 / p).powf(inv_n),
                self.v20 * (self.p20 / p).powf(inv_n),
            ))
        } else {
            Ok((v, self.v20))
        }
    }

    /// Tangent stiffness K_g = n p A_a² / V_act (= dF_g/ds) with the stage held.
    pub fn stiffness(&self, s: f64, stage2: bool) -> Result<f64, OutOfDomain> {
        let (p, v) = self.state(s, stage2)?;
        Ok(self.n * p * self.area * self.area / v)
    }

    /// Stored energy U_g of §4.5 with the stage held (its derivative is exactly F_g of the
    /// same law). Written as p_0 V_0 ((V_0/V)^(n−1) − 1)/(n − 1) with `exp_m1`, which is the
    /// §4.5 formula for n ≠ 1, its logarithmic limit for n = 1, and free of cancellation
    /// between the two. NaN outside the domain.
    pub fn energy(&self, s: f64, stage2: bool) -> f64 {
        let a = self.n - 1.0;
        let work = if stage2 && self.double {
            let v = self.v_total - self.area * s;
            self.energy_at_breakover
                + self.pv_breakover * expm1_over(((self.v1b + self.v20) / v).ln(), a)
        } else {
            let v = self.v10 - self.area * s;
            self.p10 * self.v10 * expm1_over((self.v10 / v).ln(), a)
        };
        work - self.ambient_force * s
    }

    /// Closed-form inversion of the gas law for a pressure `p` > 0: the stroke at which the
    /// gas (stage chosen by p against p_20) is at pressure p. Not clipped to [0, s_max].
    pub fn stroke_at_pressure(&self, p: f64) -> f64 {
        let inv_n = 1.0 / self.n;
        if self.double && p > self.p20 {
            (self.v_total - self.c2 / p.powf(inv_n)) / self.area
        } else {
            (self.v10 - self.v10 * (self.p10 / p).powf(inv_n)) / self.area
        }
    }
}
