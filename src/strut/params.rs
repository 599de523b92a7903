//! The parameters of MODEL.md §9/§12, with their physical validation.

/// How the upper mass is represented (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// 2-DOF gear, 4 mechanical states (§6.1).
    Standalone,
    /// The airframe is external and drives `attachment.position/velocity` (§6.2).
    Attachment,
}

/// Initial state (MODEL.md §8.1, §8.2, §12).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialCondition {
    Touchdown,
    Static,
}

/// Every parameter of the FMU in SI units. Defaults are applied from the variable table's start
/// values, so they are written down only once (in `variables.rs`).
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

use super::variables::{self, vr};

impl Default for Params {
    /// The double-stage design of MODEL.md §9, read from the variable table's start values.
    fn default() -> Self {
        let mut p = Params {
            gravity: 0.0,
            ambient_pressure: 0.0,
            upper_mass: 0.0,
            lower_mass: 0.0,
            tire_stiffness: 0.0,
            tire_damping: 0.0,
            stroke_max: 0.0,
            area_pneumatic: 0.0,
            area_hydraulic: 0.0,
            polytropic_exponent: 0.0,
            primary_volume: 0.0,
            primary_pressure: 0.0,
            secondary_volume: 0.0,
            secondary_pressure: 0.0,
            oil_density: 0.0,
            oil_kinematic_viscosity: 0.0,
            orifice_diameter: 0.0,
            orifice_length: 0.0,
            orifice_count_compression: 0,
            orifice_count_extension: 0,
            friction_force: 0.0,
            friction_velocity_scale: 0.0,
            stop_stiffness: 0.0,
            stop_damping: 0.0,
            coupling: Coupling::Standalone,
            initial_condition: InitialCondition::Touchdown,
            sink_speed: 0.0,
            lift_fraction: 0.0,
        };
        for v in variables::VARIABLES {
            if let Some(x) = v.start_real() {
                p.set_real(v.value_reference, x);
            }
            if let Some(x) = v.start_integer() {
                p.set_integer(v.value_reference, x);
            }
        }
        p
    }
}

impl Params {
    /// The field behind a Real parameter's value reference.
    fn real_mut(&mut self, reference: u32) -> Option<&mut f64> {
        Some(match reference {
            vr::GRAVITY => &mut self.gravity,
            vr::AMBIENT_PRESSURE => &mut self.ambient_pressure,
            vr::UPPER_MASS => &mut self.upper_mass,
            vr::LOWER_MASS => &mut self.lower_mass,
            vr::TIRE_STIFFNESS => &mut self.tire_stiffness,
            vr::TIRE_DAMPING => &mut self.tire_damping,
            vr::STROKE_MAX => &mut self.stroke_max,
            vr::AREA_PNEUMATIC => &mut self.area_pneumatic,
            vr::AREA_HYDRAULIC => &mut self.area_hydraulic,
            vr::POLYTROPIC_EXPONENT => &mut self.polytropic_exponent,
            vr::PRIMARY_VOLUME => &mut self.primary_volume,
            vr::PRIMARY_PRESSURE => &mut self.primary_pressure,
            vr::SECONDARY_VOLUME => &mut self.secondary_volume,
            vr::SECONDARY_PRESSURE => &mut self.secondary_pressure,
            vr::OIL_DENSITY => &mut self.oil_density,
            vr::OIL_VISCOSITY => &mut self.oil_kinematic_viscosity,
            vr::ORIFICE_DIAMETER => &mut self.orifice_diameter,
            vr::ORIFICE_LENGTH => &mut self.orifice_length,
            vr::FRICTION_FORCE => &mut self.friction_force,
            vr::FRICTION_VELOCITY => &mut self.friction_velocity_scale,
            vr::STOP_STIFFNESS => &mut self.stop_stiffness,
            vr::STOP_DAMPING => &mut self.stop_damping,
            vr::SINK_SPEED => &mut self.sink_speed,
            vr::LIFT_FRACTION => &mut self.lift_fraction,
            _ => return None,
        })
    }

    /// Value of a Real parameter, `None` if `reference` is not one.
    pub fn real(&self, reference: u32) -> Option<f64> {
        let mut copy = *self;
        copy.real_mut(reference).map(|x| *x)
    }

    /// Sets a Real parameter; false if `reference` is not one.
    pub fn set_real(&mut self, reference: u32, value: f64) -> bool {
        self.real_mut(reference).map(|x| *x = value).is_some()
    }

    /// Value of an Integer or Enumeration parameter.
    pub fn integer(&self, reference: u32) -> Option<i32> {
        Some(match reference {
            vr::ORIFICE_COUNT_COMPRESSION => self.orifice_count_compression,
            vr::ORIFICE_COUNT_EXTENSION => self.orifice_count_extension,
            vr::COUPLING => match self.coupling {
                Coupling::Standalone => variables::COUPLING_STANDALONE,
                Coupling::Attachment => variables::COUPLING_ATTACHMENT,
            },
            vr::INITIAL_CONDITION => match self.initial_condition {
                InitialCondition::Touchdown => variables::INITIAL_TOUCHDOWN,
                InitialCondition::Static => variables::INITIAL_STATIC,
            },
            _ => return None,
        })
    }

    /// Sets an Integer or Enumeration parameter; false for an unknown reference or an
    /// enumeration value that does not exist.
    pub fn set_integer(&mut self, reference: u32, value: i32) -> bool {
        match (reference, value) {
            (vr::ORIFICE_COUNT_COMPRESSION, n) => self.orifice_count_compression = n,
            (vr::ORIFICE_COUNT_EXTENSION, n) => self.orifice_count_extension = n,
            (vr::COUPLING, variables::COUPLING_STANDALONE) => self.coupling = Coupling::Standalone,
            (vr::COUPLING, variables::COUPLING_ATTACHMENT) => self.coupling = Coupling::Attachment,
            (vr::INITIAL_CONDITION, variables::INITIAL_TOUCHDOWN) => {
                self.initial_condition = InitialCondition::Touchdown
            }
            (vr::INITIAL_CONDITION, variables::INITIAL_STATIC) => {
                self.initial_condition = InitialCondition::Static
            }
            _ => return false,
        }
        true
    }
}
