//! Physical validation of a parameter set (MODEL.md §12: an impossible set is refused in
//! fmi2ExitInitializationMode with a message naming the parameter and the bound).
//!
//! Rules (every one is tested with a refused and an accepted edge value):
//! * every Real parameter finite;
//! * `gravity` ≥ 0, `ambient_pressure` ≥ 0;
//! * `upper.mass`, `lower.mass` > 0;
//! * `tire.stiffness` > 0, `tire.damping` ≥ 0;
//! * `strut.stroke_max`, `strut.area_pneumatic`, `strut.area_hydraulic` > 0;
//! * `gas.polytropic_exponent` in [1, 1.67];
//! * `gas.primary.volume` > 0, `gas.primary.pressure` > 0 (it may be below ambient: the gas
//!   then pulls the strut in, which is odd but not impossible), `gas.secondary.volume` ≥ 0,
//!   `gas.secondary.pressure` > 0 (also checked for a single stage, where it is unused);
//! * `gas.secondary.pressure` > `gas.primary.pressure` when `gas.secondary.volume` > 0;
//! * gas volume positive over the whole stroke: V_10 + V_20 − A_a s_max > 0. (In stage 1 the
//!   primary volume V_10 − A_a min(s_b, s_max) ≥ V_1b = V_10 (p_10/p_20)^(1/n) > 0 then holds
//!   by construction, so it needs no rule of its own.)
//! * `oil.density`, `oil.kinematic_viscosity`, `orifice.diameter` > 0, `orifice.length` ≥ 0
//!   (0: no laminar regime);
//! * `orifice.count_compression`, `orifice.count_extension` ≥ 1;
//! * `friction.force` ≥ 0, `friction.velocity_scale` > 0;
//! * `stop.stiffness` > 0, `stop.damping` ≥ 0;
//! * `initial.sink_speed` ≥ 0, `lift_fraction` ≥ 0.
//!
//! Whether the lift leaves weight on the ground for a static start depends on the tunable
//! lift fraction and is checked by `initial_state`, not here.

use super::params::{ParamError, Params};

/// A number as it reads best in a message: plain in [1e-3, 1e6), exponent notation otherwise.
fn num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// "3e6 Pa", or just the number for a dimensionless parameter.
fn quantity(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        num(x)
    } else {
        format!("{} {unit}", num(x))
    }
}

fn err(parameter: &'static str, message: String) -> Result<(), ParamError> {
    Err(ParamError { parameter, message })
}

fn finite(name: &'static str, x: f64, unit: &str) -> Result<(), ParamError> {
    if x.is_finite() {
        Ok(())
    } else {
        err(
            name,
            format!("{name} = {} must be finite", quantity(x, unit)),
        )
    }
}

fn positive(name: &'static str, x: f64, unit: &str) -> Result<(), ParamError> {
    if x > 0.0 {
        Ok(())
    } else {
        err(name, format!("{name} = {} must be > 0", quantity(x, unit)))
    }
}

fn non_negative(name: &'static str, x: f64, unit: &str) -> Result<(), ParamError> {
    if x >= 0.0 {
        Ok(())
    } else {
        err(name, format!("{name} = {} must be >= 0", quantity(x, unit)))
    }
}

impl Params {
    /// Refuses every physically impossible parameter set; the error names the FMI parameter
    /// and the violated bound.
    pub fn validate(&self) -> Result<(), ParamError> {
        let reals: [(&'static str, f64, &str); 24] = [
            ("gravity", self.gravity, "m/s2"),
            ("ambient_pressure", self.ambient_pressure, "Pa"),
            ("upper.mass", self.upper_mass, "kg"),
            ("lower.mass", self.lower_mass, "kg"),
            ("tire.stiffness", self.tire_stiffness, "N/m"),
            ("tire.damping", self.tire_damping, "N.s/m"),
            ("strut.stroke_max", self.stroke_max, "m"),
            ("strut.area_pneumatic", self.area_pneumatic, "m2"),
            ("strut.area_hydraulic", self.area_hydraulic, "m2"),
            ("gas.polytropic_exponent", self.polytropic_exponent, ""),
            ("gas.primary.volume", self.primary_volume, "m3"),
            ("gas.primary.pressure", self.primary_pressure, "Pa"),
            ("gas.secondary.volume", self.secondary_volume, "m3"),
            ("gas.secondary.pressure", self.secondary_pressure, "Pa"),
            ("oil.density", self.oil_density, "kg/m3"),
            (
                "oil.kinematic_viscosity",
                self.oil_kinematic_viscosity,
                "m2/s",
            ),
            ("orifice.diameter", self.orifice_diameter, "m"),
            ("orifice.length", self.orifice_length, "m"),
            ("friction.force", self.friction_force, "N"),
            (
                "friction.velocity_scale",
                self.friction_velocity_scale,
                "m/s",
            ),
            ("stop.stiffness", self.stop_stiffness, "N/m"),
            ("stop.damping", self.stop_damping, "N.s/m2"),
            ("initial.sink_speed", self.sink_speed, "m/s"),
            ("lift_fraction", self.lift_fraction, ""),
        ];
        for (name, x, unit) in reals {
            finite(name, x, unit)?;
        }

        non_negative("gravity", self.gravity, "m/s2")?;
        non_negative("ambient_pressure", self.ambient_pressure, "Pa")?;
        positive("upper.mass", self.upper_mass, "kg")?;
        positive("lower.mass", self.lower_mass, "kg")?;
        positive("tire.stiffness", self.tire_stiffness, "N/m")?;
        non_negative("tire.damping", self.tire_damping, "N.s/m")?;
        positive("strut.stroke_max", self.stroke_max, "m")?;
        positive("strut.area_pneumatic", self.area_pneumatic, "m2")?;
        positive("strut.area_hydraulic", self.area_hydraulic, "m2")?;

        let n = self.polytropic_exponent;
        if !(1.0..=1.67).contains(&n) {
            return err(
                "gas.polytropic_exponent",
                format!("gas.polytropic_exponent = {n} must lie in [1, 1.67] (1 isothermal, 1.67 monatomic adiabatic)"),
            );
        }
        positive("gas.primary.volume", self.primary_volume, "m3")?;
        positive("gas.primary.pressure", self.primary_pressure, "Pa")?;
        non_negative("gas.secondary.volume", self.secondary_volume, "m3")?;
        positive("gas.secondary.pressure", self.secondary_pressure, "Pa")?;
        if self.secondary_volume > 0.0 && self.secondary_pressure <= self.primary_pressure {
            return err(
                "gas.secondary.pressure",
                format!(
                    "gas.secondary.pressure = {} Pa must exceed gas.primary.pressure = {} Pa when gas.secondary.volume > 0 \
                     (set gas.secondary.volume = 0 for a single-stage strut)",
                    num(self.secondary_pressure),
                    num(self.primary_pressure)
                ),
            );
        }
        let v_end =
            self.primary_volume + self.secondary_volume - self.area_pneumatic * self.stroke_max;
        if v_end.is_nan() || v_end <= 0.0 {
            return err(
                "gas.primary.volume",
                format!(
                    "the gas volume at full stroke, gas.primary.volume + gas.secondary.volume - strut.area_pneumatic * \
                     strut.stroke_max = {} + {} - {} * {} = {} m3, must be > 0: gas.primary.volume is too small for \
                     strut.stroke_max",
                    num(self.primary_volume),
                    num(self.secondary_volume),
                    num(self.area_pneumatic),
                    num(self.stroke_max),
                    num(v_end)
                ),
            );
        }

        positive("oil.density", self.oil_density, "kg/m3")?;
        positive(
            "oil.kinematic_viscosity",
            self.oil_kinematic_viscosity,
            "m2/s",
        )?;
        positive("orifice.diameter", self.orifice_diameter, "m")?;
        non_negative("orifice.length", self.orifice_length, "m")?;
        for (name, count) in [
            ("orifice.count_compression", self.orifice_count_compression),
            ("orifice.count_extension", self.orifice_count_extension),
        ] {
            if count < 1 {
                return err(name, format!("{name} = {count} must be >= 1"));
            }
        }
        non_negative("friction.force", self.friction_force, "N")?;
        positive(
            "friction.velocity_scale",
            self.friction_velocity_scale,
            "m/s",
        )?;
        positive("stop.stiffness", self.stop_stiffness, "N/m")?;
        non_negative("stop.damping", self.stop_damping, "N.s/m2")?;
        non_negative("initial.sink_speed", self.sink_speed, "m/s")?;
        non_negative("lift_fraction", self.lift_fraction, "")?;
        Ok(())
    }
}
