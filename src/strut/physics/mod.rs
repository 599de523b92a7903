//! The strut's force laws (docs/oleostrut.md §4, §5) with every constant precomputed once.
//!
//! [`Strut::forces`] is the hot path of the FMU: one `ln` and one `exp` (gas), one `tanh`
//! (friction), one `sqrt` in the turbulent orifice regime, no allocation. The discrete modes (gas stage,
//! stops, Merritt regime; [`modes`]) are passed in and held; the continuous switching functions
//! that move them belong to the equations of motion, which use this module (never the reverse).

pub mod friction;
pub mod gas;
pub mod modes;
pub mod orifice;
pub mod solve;
pub mod stops;
pub mod tire;

use super::params::{Coupling, Params};
use crate::solver::OutOfDomain;
use modes::{mode_bit, BOTTOMING, STAGE2, TOP_OUT, TURBULENT};

pub use friction::Friction;
pub use gas::{Gas, SINGLE_STAGE_BREAKOVER};
pub use orifice::Orifice;
pub use stops::Stops;
pub use tire::Tire;

/// The strut force and its parts (compression positive), and the gas pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutForces {
    /// F_g = (p − p_atm) A_a.
    pub gas: f64,
    /// F_h (orifices).
    pub hydraulic: f64,
    /// F_f (seal friction).
    pub friction: f64,
    /// F_T + F_B (end stops; negative on the top-out stop).
    pub stop: f64,
    /// F_s = F_g + F_h + F_f + F_T + F_B.
    pub total: f64,
    /// Absolute gas pressure p.
    pub pressure: f64,
}

impl StrutForces {
    /// Every field NaN: what the outputs show for a state outside the gas law's domain.
    pub const NAN: StrutForces = StrutForces {
        gas: f64::NAN,
        hydraulic: f64::NAN,
        friction: f64::NAN,
        stop: f64::NAN,
        total: f64::NAN,
        pressure: f64::NAN,
    };
}

/// The partial derivatives of [`StrutForces`] with respect to the stroke s and its rate ṡ,
/// with the modes held (for the Jacobian, docs/oleostrut.md §14.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcePartials {
    /// ∂F_s/∂s = K_g + ∂(F_T + F_B)/∂s.
    pub total_s: f64,
    /// ∂F_s/∂ṡ = ∂F_h/∂ṡ + ∂F_f/∂ṡ + ∂(F_T + F_B)/∂ṡ.
    pub total_sdot: f64,
    /// ∂F_h/∂ṡ.
    pub hydraulic_sdot: f64,
    /// ∂F_f/∂ṡ.
    pub friction_sdot: f64,
    /// ∂(F_T + F_B)/∂s and ∂(F_T + F_B)/∂ṡ.
    pub stop_s: f64,
    pub stop_sdot: f64,
}

/// A validated parameter set with the derived constants of the force laws.
#[derive(Debug, Clone, PartialEq)]
pub struct Strut {
    params: Params,
    gas: Gas,
    orifice: Orifice,
    friction: Friction,
    stops: Stops,
    tire: Tire,
    /// Attachment coupling (§6.2).
    pub(crate) attachment: bool,
    pub(crate) gravity: f64,
    pub(crate) upper_mass: f64,
    pub(crate) lower_mass: f64,
    pub(crate) inv_upper_mass: f64,
    pub(crate) inv_lower_mass: f64,
    static_stroke: f64,
    static_stiffness: f64,
}

impl Strut {
    /// Precomputes every constant. `p` must have passed [`Params::validate`].
    pub fn new(p: &Params) -> Strut {
        let gas = Gas::new(
            p.polytropic_exponent,
            p.area_pneumatic,
            p.ambient_pressure,
            p.primary_volume,
            p.primary_pressure,
            p.secondary_volume,
            p.secondary_pressure,
        );
        let orifice = Orifice::new(
            p.area_hydraulic,
            p.oil_density,
            p.oil_kinematic_viscosity,
            p.orifice_diameter,
            p.orifice_length,
            p.orifice_count_compression,
            p.orifice_count_extension,
        );
        let mut strut = Strut {
            params: *p,
            gas,
            orifice,
            friction: Friction::new(p.friction_force, p.friction_velocity_scale),
            stops: Stops::new(p.stop_stiffness, p.stop_damping, p.stroke_max),
            tire: Tire::new(p.tire_stiffness, p.tire_damping),
            attachment: p.coupling == Coupling::Attachment,
            gravity: p.gravity,
            upper_mass: p.upper_mass,
            lower_mass: p.lower_mass,
            inv_upper_mass: 1.0 / p.upper_mass,
            inv_lower_mass: 1.0 / p.lower_mass,
            static_stroke: f64::NAN,
            static_stiffness: f64::NAN,
        };
        strut.static_stroke = strut.compute_static_stroke();
        strut.static_stiffness = strut.stiffness(strut.static_stroke).unwrap_or(f64::NAN);
        strut
    }

    /// The parameters this strut was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The gas spring.
    pub fn gas(&self) -> &Gas {
        &self.gas
    }

    /// The orifice bank.
    pub fn orifice(&self) -> &Orifice {
        &self.orifice
    }

    /// The end stops.
    pub fn stops(&self) -> &Stops {
        &self.stops
    }

    /// s_b (§4.2); 1e10 for a single stage (V_20 = 0).
    pub fn breakover_stroke(&self) -> f64 {
        self.gas.breakover_stroke()
    }

    /// Static stroke of §8.1 at λ = 0: the closed-form inversion of the gas law at
    /// p_s = p_atm + M_U g / A_a (stage 1 if p_s ≤ p_20, else stage 2). It is the pure gas-law
    /// value and is not clipped to the stops, except where the gas law has no solution at all
    /// (p_s = 0, i.e. g = 0 and p_atm = 0): then the top-out equilibrium F_g + F_T = 0.
    pub fn static_stroke(&self) -> f64 {
        self.static_stroke
    }

    /// K_s = K_g(s_s) = n p_s A_a² / V_s.
    pub fn static_stiffness(&self) -> f64 {
        self.static_stiffness
    }

    fn compute_static_stroke(&self) -> f64 {
        let p_s = self.params.ambient_pressure
            + self.upper_mass * self.gravity / self.params.area_pneumatic;
        if p_s > 0.0 {
            self.gas.stroke_at_pressure(p_s)
        } else {
            self.equilibrium_stroke(0.0).unwrap_or(f64::NAN)
        }
    }

    /// Tangent gas stiffness K_g(s) = dF_g/ds, stage by `s`.
    pub fn stiffness(&self, s: f64) -> Result<f64, OutOfDomain> {
        self.gas.stiffness(s, self.gas.stage2_at(s))
    }

    /// The stroke beyond which the gas volume would vanish.
    pub fn stroke_limit(&self) -> f64 {
        self.gas.stroke_limit()
    }

    /// Gas force F_g(s), stage by `s`.
    pub fn gas_force(&self, s: f64) -> Result<f64, OutOfDomain> {
        let (p, _) = self.gas.state(s, self.gas.stage2_at(s))?;
        Ok(self.gas.force_from_pressure(p))
    }

    /// The strut force at rest (ṡ = 0), every law chosen by `s`: F_g(s) + F_T(s, 0) + F_B(s, 0),
    /// and its derivative. Strictly increasing in `s` on (−∞, stroke_limit).
    pub fn static_force(&self, s: f64) -> Result<(f64, f64), OutOfDomain> {
        let stage2 = self.gas.stage2_at(s);
        let (p, v) = self.gas.state(s, stage2)?;
        let k = self.params.polytropic_exponent
            * p
            * self.params.area_pneumatic
            * self.params.area_pneumatic
            / v;
        let ke = self.stops.stiffness();
        let dstop = if s < 0.0 || s > self.stops.stroke_max() {
            ke
        } else {
            0.0
        };
        Ok((
            self.gas.force_from_pressure(p) + self.stops.static_force(s),
            k + dstop,
        ))
    }

    /// The stroke at which the strut at rest carries `load` (compression positive): the root
    /// of F_g(s) + F_T(s, 0) + F_B(s, 0) = load. `None` only if the load exceeds what the gas
    /// can carry before its volume vanishes.
    pub fn equilibrium_stroke(&self, load: f64) -> Option<f64> {
        let limit = self.stroke_limit();
        let guess = 0.5 * self.stops.stroke_max().min(0.5 * limit);
        solve::increasing_root(
            |s| match self.static_force(s) {
                Ok((f, df)) => (f - load, df),
                Err(OutOfDomain) => (f64::INFINITY, f64::INFINITY),
            },
            guess,
            limit,
        )
    }

    /// All strut forces at stroke `s` and rate `sdot` with the modes held: the gas stage from
    /// the STAGE2 bit (each law extended analytically beyond s_b while held), the top-out and
    /// bottoming stops from their bits, the Merritt regime from the TURBULENT bit; the orifice
    /// count N_c/N_e from the sign of `sdot`. `OutOfDomain` if the held law's gas volume is ≤ 0.
    #[inline]
    pub fn forces(&self, s: f64, sdot: f64, modes: u32) -> Result<StrutForces, OutOfDomain> {
        let (pressure, _) = self.gas.state(s, modes & mode_bit(STAGE2) != 0)?;
        let gas = self.gas.force_from_pressure(pressure);
        let hydraulic = self.orifice.force(sdot, modes & mode_bit(TURBULENT) != 0);
        let friction = self.friction.force(sdot);
        let mut stop = 0.0;
        if modes & mode_bit(TOP_OUT) != 0 {
            stop += self.stops.top_out(s, sdot);
        }
        if modes & mode_bit(BOTTOMING) != 0 {
            stop += self.stops.bottoming(s, sdot);
        }
        Ok(StrutForces {
            gas,
            hydraulic,
            friction,
            stop,
            total: gas + hydraulic + friction + stop,
            pressure,
        })
    }

    /// The partials of [`Self::forces`] with the same modes held: the gas stiffness of the held
    /// stage, the orifice slope of the held Merritt regime, the friction slope, and the stops
    /// whose bits are set. `OutOfDomain` where `forces` fails.
    pub fn force_partials(
        &self,
        s: f64,
        sdot: f64,
        modes: u32,
    ) -> Result<ForcePartials, OutOfDomain> {
        let gas_s = self.gas.stiffness(s, modes & mode_bit(STAGE2) != 0)?;
        let hydraulic_sdot = self
            .orifice
            .force_slope(sdot, modes & mode_bit(TURBULENT) != 0);
        let friction_sdot = self.friction.slope(sdot);
        let (mut stop_s, mut stop_sdot) = (0.0, 0.0);
        if modes & mode_bit(TOP_OUT) != 0 {
            let (ds, dv) = self.stops.top_out_partials(s, sdot);
            stop_s += ds;
            stop_sdot += dv;
        }
        if modes & mode_bit(BOTTOMING) != 0 {
            let (ds, dv) = self.stops.bottoming_partials(s, sdot);
            stop_s += ds;
            stop_sdot += dv;
        }
        Ok(ForcePartials {
            total_s: gas_s + stop_s,
            total_sdot: hydraulic_sdot + friction_sdot + stop_sdot,
            hydraulic_sdot,
            friction_sdot,
            stop_s,
            stop_sdot,
        })
    }

    /// Tyre force F_t = max(0, k_t δ + c_t δ̇) if `contact`, else 0.
    #[inline]
    pub fn tire_force(&self, delta: f64, delta_dot: f64, contact: bool) -> f64 {
        self.tire.force(delta, delta_dot, contact)
    }

    /// The tyre.
    pub fn tire(&self) -> &Tire {
        &self.tire
    }

    /// Stored gas energy U_g(s) of §4.5 (net of ambient pressure, zero at s = 0), stage by `s`,
    /// including n = 1. NaN where the gas volume is ≤ 0.
    pub fn gas_energy(&self, s: f64) -> f64 {
        self.gas.energy(s, self.gas.stage2_at(s))
    }

    /// The elastic energy stored in the stops, ½ k_e (δ_T² + δ_B²).
    pub fn stop_energy(&self, s: f64) -> f64 {
        self.stops.energy(s)
    }
}
