//! Orifice (hydraulic) damping, docs/oleostrut.md §5.1: asymmetric orifice count, Merritt's short-tube
//! discharge coefficient with its published laminar/turbulent switch at ξ = 0.02.

/// Merritt's switch: ξ = L_o/(d_o Re) below this is turbulent.
pub const XI_SWITCH: f64 = 0.02;

/// Merritt (1967) discharge coefficient of a short tube as a function of ξ = L_o ν/(d_o² u):
/// `[1.5 + 13.74 √ξ]^(−1/2)` for ξ < 0.02 (turbulent), `[2.28 + 64 ξ]^(−1/2)` for ξ ≥ 0.02.
pub fn discharge_coefficient(xi: f64) -> f64 {
    if xi < XI_SWITCH {
        1.0 / (1.5 + 13.74 * xi.sqrt()).sqrt()
    } else {
        1.0 / (2.28 + 64.0 * xi).sqrt()
    }
}

/// The orifice bank with the coefficient products of §5.1 precomputed per flow direction.
///
/// Index 0 is compression (ṡ > 0, N_c orifices), index 1 extension (ṡ < 0, N_e orifices).
/// The direction is chosen by the instantaneous sign of ṡ, not by a mode: F_h is continuous
/// at ṡ = 0 (it vanishes there from both sides) and only its slope jumps, a kink that the
/// integrator's error control absorbs (docs/oleostrut.md §10, first option).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orifice {
    rho: f64,
    mu: f64,
    nu: f64,
    length: f64,
    diameter: f64,
    /// Orifice velocity per unit |ṡ|: A_h / (N A_o).
    gain: [f64; 2],
    /// Switch velocity u* = 50 L_o ν / d_o².
    u_star: f64,
    /// L_o = 0: ξ = 0 at every u > 0, the turbulent law throughout (no switch).
    always_turbulent: bool,
    /// Laminar F_h = ṡ (lam2 |ṡ| + lam1).
    lam2: [f64; 2],
    lam1: [f64; 2],
    /// Turbulent F_h = ṡ (tur2 |ṡ| + tur15 √|ṡ|).
    tur2: [f64; 2],
    tur15: [f64; 2],
}

impl Orifice {
    /// Precomputes §5.1 from validated parameters.
    pub fn new(
        area_hydraulic: f64,
        rho: f64,
        nu: f64,
        diameter: f64,
        length: f64,
        count_compression: i32,
        count_extension: i32,
    ) -> Orifice {
        let a_o = std::f64::consts::PI * diameter * diameter / 4.0;
        let mu = rho * nu;
        let gain = [
            area_hydraulic / (f64::from(count_compression) * a_o),
            area_hydraulic / (f64::from(count_extension) * a_o),
        ];
        let d2 = diameter * diameter;
        let lam2 = gain.map(|k| area_hydraulic * 1.14 * rho * k * k);
        let lam1 = gain.map(|k| area_hydraulic * 32.0 * mu * length * k / d2);
        let tur2 = gain.map(|k| area_hydraulic * 0.75 * rho * k * k);
        let tur15 = gain
            .map(|k| area_hydraulic * 6.87 * rho * (length * nu).sqrt() * k * k.sqrt() / diameter);
        Orifice {
            rho,
            mu,
            nu,
            length,
            diameter,
            gain,
            u_star: 50.0 * length * nu / d2,
            always_turbulent: length == 0.0,
            lam2,
            lam1,
            tur2,
            tur15,
        }
    }

    /// Area of one orifice, A_o = π d_o²/4.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.diameter * self.diameter / 4.0
    }

    /// The switch velocity u* = 50 L_o ν/d_o² (0 if L_o = 0).
    pub fn switch_velocity(&self) -> f64 {
        self.u_star
    }

    /// True if there is no laminar regime (L_o = 0).
    pub fn always_turbulent(&self) -> bool {
        self.always_turbulent
    }

    /// Orifice velocity u = A_h |ṡ| / (N A_o), N by the sign of ṡ.
    #[inline]
    pub fn velocity(&self, sdot: f64) -> f64 {
        self.gain[usize::from(sdot < 0.0)] * sdot.abs()
    }

    /// ξ = L_o ν / (d_o² u) at orifice velocity u.
    pub fn xi(&self, u: f64) -> f64 {
        self.length * self.nu / (self.diameter * self.diameter * u)
    }

    /// Switching function of the Merritt switch, u − u* (continuous in ṡ). A constant +1 if
    /// there is no laminar regime.
    #[inline]
    pub fn switching(&self, sdot: f64) -> f64 {
        if self.always_turbulent {
            1.0
        } else {
            self.velocity(sdot) - self.u_star
        }
    }

    /// Pressure drop Δp(u) of §5.1 written without the singular division: laminar
    /// 1.14 ρ u² + 32 μ L_o u/d_o², turbulent 0.75 ρ u² + 6.87 ρ √(L_o ν) u^(3/2)/d_o.
    /// `turbulent` is the held mode (ignored if L_o = 0).
    pub fn pressure_drop(&self, u: f64, turbulent: bool) -> f64 {
        let d = self.diameter;
        if turbulent || self.always_turbulent {
            0.75 * self.rho * u * u
                + 6.87 * self.rho * (self.length * self.nu).sqrt() * u * u.sqrt() / d
        } else {
            1.14 * self.rho * u * u + 32.0 * self.mu * self.length * u / (d * d)
        }
    }

    /// Hydraulic force F_h = sgn(ṡ) A_h Δp with the Merritt regime held (`turbulent`);
    /// F_h(0) = 0. One square root in the turbulent regime, none in the laminar one.
    #[inline]
    pub fn force(&self, sdot: f64, turbulent: bool) -> f64 {
        let i = usize::from(sdot < 0.0);
        let a = sdot.abs();
        if turbulent || self.always_turbulent {
            sdot * (self.tur2[i] * a + self.tur15[i] * a.sqrt())
        } else {
            sdot * (self.lam2[i] * a + self.lam1[i])
        }
    }

    /// dF_h/dṡ with the Merritt regime held and the orifice count by the sign of ṡ (as in
    /// [`Self::force`]): laminar 2 lam2 |ṡ| + lam1, turbulent 2 tur2 |ṡ| + 1.5 tur15 √|ṡ|.
    /// At ṡ = 0 it is the slope of the compression side (the one `force` uses there).
    pub fn force_slope(&self, sdot: f64, turbulent: bool) -> f64 {
        let i = usize::from(sdot < 0.0);
        let a = sdot.abs();
        if turbulent || self.always_turbulent {
            2.0 * self.tur2[i] * a + 1.5 * self.tur15[i] * a.sqrt()
        } else {
            2.0 * self.lam2[i] * a + self.lam1[i]
        }
    }
}
