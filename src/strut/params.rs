//! The parameters of docs/oleostrut.md §9/§12, with their physical validation.

/// How the upper mass is represented (docs/oleostrut.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// 2-DOF gear, 4 mechanical states (§6.1).
    Standalone,
    /// The airframe is external and drives `attachment.position/velocity` (§6.2).
    Attachment,
}

/// Initial state (docs/oleostrut.md §8.1, §8.2, §12).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialCondition {
    Touchdown,
    Static,
}

/// Every parameter of the FMU in SI units, one field per parameter row of the variable table
/// (crate `oleostrut-table`), which holds its name, value reference, unit, default and bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub gravity: f64,
    pub ambient_pressure: f64,
    pub upper_mass: f64,
    pub lower_mass: f64,
    pub tire_stiffness: f64,
    pub tire_damping: f64,
    pub stroke_max: f64,
    pub area_pneumatic: f64,
    pub area_hydraulic: f64,
    pub polytropic_exponent: f64,
    pub primary_volume: f64,
    pub primary_pressure: f64,
    /// 0 = single-stage strut.
    pub secondary_volume: f64,
    pub secondary_pressure: f64,
    pub oil_density: f64,
    pub oil_kinematic_viscosity: f64,
    pub orifice_diameter: f64,
    pub orifice_length: f64,
    pub orifice_count_compression: i32,
    pub orifice_count_extension: i32,
    pub friction_force: f64,
    pub friction_velocity_scale: f64,
    pub stop_stiffness: f64,
    pub stop_damping: f64,
    pub coupling: Coupling,
    pub initial_condition: InitialCondition,
    pub sink_speed: f64,
    pub lift_fraction: f64,
}

/// A physically impossible parameter set: names the FMI variable and the violated bound.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// FMI variable name, e.g. `gas.secondary.pressure`.
    pub parameter: &'static str,
    pub message: String,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "parameter {}: {}", self.parameter, self.message)
    }
}

use super::variables::{
    COUPLING_ATTACHMENT, COUPLING_STANDALONE, INITIAL_STATIC, INITIAL_TOUCHDOWN,
};

// Get and set by value reference, and `Default` (the double-stage design of docs/oleostrut.md §9) from
// the table's start values: each field is mapped to its value reference in the table's rows.
oleostrut_table::parameter_access!(Params);

model_description::enumeration_value!(Coupling {
    Standalone = COUPLING_STANDALONE,
    Attachment = COUPLING_ATTACHMENT,
});
model_description::enumeration_value!(InitialCondition {
    Touchdown = INITIAL_TOUCHDOWN,
    Static = INITIAL_STATIC,
});
