//! Physical validation of a parameter set (docs/oleostrut.md §12: an impossible set is refused in
//! fmi2ExitInitializationMode with a message naming the parameter and the bound).
//!
//! Every Real parameter must be finite, and every parameter must lie within the bounds of its
//! row in the variable table (crate `oleostrut-table`; `> 0` where the row says `above`): these
//! checks and their messages come from the table. The rules across parameters are here (every
//! one is tested with a refused and an accepted edge value):
//! * `gas.secondary.pressure` > `gas.primary.pressure` when `gas.secondary.volume` > 0;
//! * gas volume positive over the whole stroke: V_10 + V_20 − A_a s_max > 0. (In stage 1 the
//!   primary volume V_10 − A_a min(s_b, s_max) ≥ V_1b = V_10 (p_10/p_20)^(1/n) > 0 then holds
//!   by construction, so it needs no rule of its own.)
//!
//! (`gas.primary.pressure` may be below ambient: the gas then pulls the strut in, which is odd
//! but not impossible. `gas.secondary.pressure` must be > 0 also for a single stage, where it
//! is unused.) Whether the lift leaves weight on the ground for a static start depends on the
//! tunable lift fraction and is checked by `initial_state`, not here.

use model_description::{number, Parameter};

use super::params::{ParamError, Params};
use super::variables::{self, vr, PARAMETERS};

/// The table row of a parameter of this model.
fn row(reference: u32) -> &'static Parameter {
    variables::parameter(reference).expect("a parameter of the table")
}

fn refuse(parameter: &'static Parameter, message: String) -> Result<(), ParamError> {
    Err(ParamError {
        parameter: parameter.name(),
        message,
    })
}

impl Params {
    /// Refuses every physically impossible parameter set; the error names the FMI parameter
    /// and the violated bound.
    pub fn validate(&self) -> Result<(), ParamError> {
        for p in PARAMETERS {
            let r = p.variable.value_reference;
            // An enumeration's field holds only its items, so it has nothing to check.
            if let Some(x) = self.real(r).or_else(|| self.integer(r).map(f64::from)) {
                p.check(x).or_else(|message| refuse(p, message))?;
            }
        }

        let (v20, p10, p20) = (
            row(vr::SECONDARY_VOLUME),
            row(vr::PRIMARY_PRESSURE),
            row(vr::SECONDARY_PRESSURE),
        );
        if self.secondary_volume > 0.0 && self.secondary_pressure <= self.primary_pressure {
            return refuse(
                p20,
                format!(
                    "{} must exceed {} when {} > 0 (set {} = 0 for a single-stage strut)",
                    p20.show(self.secondary_pressure),
                    p10.show(self.primary_pressure),
                    v20.name(),
                    v20.name()
                ),
            );
        }

        let (v10, a_a, s_max) = (
            row(vr::PRIMARY_VOLUME),
            row(vr::AREA_PNEUMATIC),
            row(vr::STROKE_MAX),
        );
        let v_end =
            self.primary_volume + self.secondary_volume - self.area_pneumatic * self.stroke_max;
        if v_end.is_nan() || v_end <= 0.0 {
            return refuse(
                v10,
                format!(
                    "the gas volume at full stroke, {v10} + {v20} - {a_a} * {s_max} = {} + {} - {} \
                     * {} = {}, must be > 0: {v10} is too small for {s_max}",
                    number(self.primary_volume),
                    number(self.secondary_volume),
                    number(self.area_pneumatic),
                    number(self.stroke_max),
                    v10.quantity(v_end),
                    v10 = v10.name(),
                    v20 = v20.name(),
                    a_a = a_a.name(),
                    s_max = s_max.name(),
                ),
            );
        }
        Ok(())
    }
}
