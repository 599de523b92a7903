//! The FMI interface of Airframe: the one table from which the build generates
//! modelDescription.xml and its GUID, and through which the binary resolves value references.
//!
//! An ordinary crate, so that the model (a dependency), its build script (a build-dependency)
//! and the tests read the same table. It depends only on `model_description`.
//!
//! The number of attachment points is N_GEAR = 3. To change it, add or remove one `gear!` row
//! per attachment point in VARIABLES and one entry in FORCES / GEAR_GEOMETRY below; the build
//! checks the table (unique names and value references, dependencies) and the model reads N_GEAR.

use model_description::build::{display_unit as du, parameter as param, real, unit};
use model_description::log_category;
use model_description::{
    Capabilities, Causality, DefaultExperiment, ModelInfo, Unit, Variability, Variable,
};

/// Number of gear attachment points.
pub const N_GEAR: usize = 3;

/// Value references. Each is unique across all base types.
pub mod vr {
    pub const GRAVITY: u32 = 0;
    pub const MASS: u32 = 1;
    pub const INERTIA_PITCH: u32 = 2;
    pub const INERTIA_ROLL: u32 = 3;
    pub const LIFT_FRACTION: u32 = 4;
    pub const SINK_SPEED: u32 = 5;
    pub const CLEARANCE: u32 = 6;
    pub const INITIAL_PITCH: u32 = 7;
    pub const INITIAL_PITCH_RATE: u32 = 8;
    pub const INITIAL_ROLL: u32 = 9;
    pub const INITIAL_ROLL_RATE: u32 = 10;
    pub const ANGLE_LIMIT: u32 = 11;

    /// Per attachment point i = 1..=N_GEAR: `GEAR_BASE + GEAR_STRIDE * (i - 1) + GEAR_*`.
    pub const GEAR_BASE: u32 = 100;
    pub const GEAR_STRIDE: u32 = 10;
    pub const GEAR_X: u32 = 0;
    pub const GEAR_Y: u32 = 1;
    pub const GEAR_FORCE: u32 = 2;
    pub const GEAR_POSITION: u32 = 3;
    pub const GEAR_VELOCITY: u32 = 4;

    /// The value reference of field `field` (GEAR_X ...) of attachment point `i` (1-based).
    pub const fn gear(i: usize, field: u32) -> u32 {
        GEAR_BASE + GEAR_STRIDE * (i as u32 - 1) + field
    }

    pub const HEAVE_POSITION: u32 = 50;
    pub const HEAVE_VELOCITY: u32 = 51;
    pub const HEAVE_ACCELERATION: u32 = 52;
    pub const PITCH_ANGLE: u32 = 53;
    pub const PITCH_RATE: u32 = 54;
    pub const PITCH_ACCELERATION: u32 = 55;
    pub const ROLL_ANGLE: u32 = 56;
    pub const ROLL_RATE: u32 = 57;
    pub const ROLL_ACCELERATION: u32 = 58;
    pub const LOAD_FACTOR: u32 = 59;
    pub const ENERGY_KINETIC: u32 = 60;
    pub const ENERGY_POTENTIAL: u32 = 61;
    pub const ENERGY_GEAR_WORK: u32 = 62;
    pub const ENERGY_BALANCE_ERROR: u32 = 63;

    pub const INITIAL_HEAVE: u32 = 80;
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

pub const UNITS: &[Unit] = &[
    unit("1", 0, 0, 0, &[]),
    unit("kg", 1, 0, 0, &[du("t", 1e-3)]),
    unit("kg.m2", 1, 2, 0, &[]),
    unit("m", 0, 1, 0, &[du("mm", 1e3)]),
    unit("m/s", 0, 1, -1, &[du("mm/s", 1e3)]),
    unit("m/s2", 0, 1, -2, &[]),
    unit("rad", 0, 0, 0, &[du("deg", DEG)]),
    unit("rad/s", 0, 0, -1, &[du("deg/s", DEG)]),
    unit("rad/s2", 0, 0, -2, &[du("deg/s2", DEG)]),
    unit("N", 1, 1, -2, &[du("kN", 1e-3)]),
    unit("J", 1, 2, -2, &[du("kJ", 1e-3)]),
];

/// The gear force inputs, for dependency lists.
pub const FORCES: &[&str] = &["gear[1].force", "gear[2].force", "gear[3].force"];
/// Every attachment coordinate, for dependency lists.
pub const GEAR_GEOMETRY: &[&str] = &[
    "gear[1].x",
    "gear[1].y",
    "gear[2].x",
    "gear[2].y",
    "gear[3].x",
    "gear[3].y",
];
const PITCH_PARAMETERS: &[&str] = &["inertia.pitch", "gear[1].x", "gear[2].x", "gear[3].x"];
const ROLL_PARAMETERS: &[&str] = &["inertia.roll", "gear[1].y", "gear[2].y", "gear[3].y"];
const HEAVE_PARAMETERS: &[&str] = &["mass", "gravity", "lift_fraction"];
const WEIGHT: &[&str] = &["mass", "gravity"];
const MASSES: &[&str] = &["mass", "inertia.pitch", "inertia.roll"];
const POTENTIAL: &[&str] = &["mass", "gravity", "lift_fraction"];
/// What the initial heave is computed from: the clearance, the initial attitude, the geometry.
const INITIAL_HEAVE: &[&[&str]] = &[
    &[
        "initial.clearance",
        "initial.pitch.angle",
        "initial.roll.angle",
    ],
    GEAR_GEOMETRY,
];

pub const MODEL_INFO: ModelInfo = ModelInfo {
    model_name: "Airframe",
    model_identifier: "Airframe",
    description: "Rigid airframe in heave, pitch and roll with gear attachment points \
                  (linearised small-angle kinematics), for landing-gear co-simulation with OleoStrut",
    author: "OleoStrut developers",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "OleoStrut developers",
    license: "MIT OR Apache-2.0",
    generation_tool: concat!("airframe ", env!("CARGO_PKG_VERSION"), " (Rust)"),
    log_categories: &log_category::categories(
        "initialization and step information",
        "warnings",
        "steps that could not be completed (attitude beyond the small-angle limit)",
    ),
    units: UNITS,
    type_definitions: &[],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.5,
        tolerance: 1e-6,
        step_size: 1e-3,
    },
    initial_state_knowns: &[
        &[
            "initial.sink_speed",
            "initial.clearance",
            "initial.pitch.angle",
            "initial.pitch.rate",
            "initial.roll.angle",
            "initial.roll.rate",
        ],
        GEAR_GEOMETRY,
    ],
    capabilities: Capabilities::FULL,
    model_exchange: None,
};

const fn input(vr: u32, name: &'static str, description: &'static str) -> Variable {
    real(
        vr,
        name,
        Causality::Input,
        Variability::Continuous,
        "N",
        "kN",
        Some(0.0),
        description,
    )
}

/// An output; `state` says whether it is computed from the airframe's state.
#[allow(clippy::too_many_arguments)]
const fn output(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
    inputs: &'static [&'static str],
    parameters: &'static [&'static [&'static str]],
    state: bool,
) -> Variable {
    real(
        vr,
        name,
        Causality::Output,
        Variability::Continuous,
        unit,
        display,
        None,
        description,
    )
    .depends(inputs, parameters, state)
}

/// The five variables of attachment point `$i` with its default position (`$x`, `$y`).
macro_rules! gear {
    ($i:literal, $x:expr, $y:expr, $what:literal) => {
        [
            gear!(@coordinate $i, GEAR_X, "x", $x, $what,
                  "longitudinal position x_", "forward positive"),
            gear!(@coordinate $i, GEAR_Y, "y", $y, $what,
                  "lateral position y_", "starboard (right) positive"),
            input(
                vr::gear($i, vr::GEAR_FORCE),
                concat!("gear[", $i, "].force"),
                concat!(
                    "Vertical force F_",
                    $i,
                    " of gear ",
                    $i,
                    " on the airframe, upward positive (connect OleoStrut strut.force)"
                ),
            ),
            gear!(@motion $i, GEAR_POSITION, "position", "m", "mm", concat!(
                "Vertical position z_", $i, " = z + x_", $i, " theta - y_", $i,
                " phi of attachment point ", $i, " (connect to OleoStrut attachment.position)"
            )),
            gear!(@motion $i, GEAR_VELOCITY, "velocity", "m/s", "", concat!(
                "Vertical velocity of attachment point ", $i,
                " (connect to OleoStrut attachment.velocity)"
            )),
        ]
    };
    // A coordinate parameter: `$position` and `$sense` frame the point's number in its description.
    (@coordinate $i:literal, $field:ident, $axis:literal, $value:expr, $what:literal,
     $position:literal, $sense:literal) => {
        param(
            vr::gear($i, vr::$field),
            concat!("gear[", $i, "].", $axis),
            "m",
            "",
            $value,
            concat!("Attachment point ", $i, " (", $what, "): ", $position, $i,
                    " from the centre of gravity, ", $sense),
        )
    };
    // A vertical motion output of the point, computed from the state and the point's position.
    (@motion $i:literal, $field:ident, $quantity:literal, $unit:literal, $display:literal,
     $description:expr) => {
        output(
            vr::gear($i, vr::$field),
            concat!("gear[", $i, "].", $quantity),
            $unit,
            $display,
            $description,
            &[],
            &[&[concat!("gear[", $i, "].x"), concat!("gear[", $i, "].y")]],
            true,
        )
    };
}

const GEAR_1: [Variable; 5] = gear!(1, 3.5, 0.0, "nose gear");
const GEAR_2: [Variable; 5] = gear!(2, -0.85, -1.35, "left main gear");
const GEAR_3: [Variable; 5] = gear!(3, -0.85, 1.35, "right main gear");

/// Every variable of the FMU, in the order of modelDescription.xml.
pub const VARIABLES: &[Variable] = &[
    param(vr::GRAVITY, "gravity", "m/s2", "", 9.80665, "Gravitational acceleration g").min(0.0),
    param(vr::MASS, "mass", "kg", "t", 8700.0, "Airframe mass M (> 0), the total weight carried by the gears").min(0.0),
    param(vr::INERTIA_PITCH, "inertia.pitch", "kg.m2", "", 45000.0, "Pitch moment of inertia I_yy about the centre of gravity (> 0)").min(0.0),
    param(vr::INERTIA_ROLL, "inertia.roll", "kg.m2", "", 8000.0, "Roll moment of inertia I_xx about the centre of gravity (> 0)").min(0.0),
    real(vr::LIFT_FRACTION, "lift_fraction", Causality::Parameter, Variability::Tunable, "1", "", Some(2.0 / 3.0),
         "Rotor lift as a fraction lambda of the weight, acting at the centre of gravity (constant between communication points)").min(0.0),
    param(vr::SINK_SPEED, "initial.sink_speed", "m/s", "", 3.05, "Initial sink speed v_0 of the centre of gravity (downward positive)"),
    param(vr::CLEARANCE, "initial.clearance", "m", "mm", 1e-3,
          "Initial height of the lowest attachment point above its reference height (strut extended, tyre touching level ground); fixes the initial heave"),
    param(vr::INITIAL_PITCH, "initial.pitch.angle", "rad", "deg", 0.0, "Initial pitch attitude theta_0 (nose up positive)"),
    param(vr::INITIAL_PITCH_RATE, "initial.pitch.rate", "rad/s", "deg/s", 0.0, "Initial pitch rate (nose up positive)"),
    param(vr::INITIAL_ROLL, "initial.roll.angle", "rad", "deg", 0.0, "Initial roll attitude phi_0 (right wing down positive)"),
    param(vr::INITIAL_ROLL_RATE, "initial.roll.rate", "rad/s", "deg/s", 0.0, "Initial roll rate (right wing down positive)"),
    param(vr::ANGLE_LIMIT, "kinematics.angle_limit", "rad", "deg", 0.35,
          "Validity limit of the small-angle kinematics: a step that takes |pitch| or |roll| beyond it is discarded").min(0.0).max(1.0),
    GEAR_1[0], GEAR_1[1], GEAR_1[2], GEAR_1[3], GEAR_1[4],
    GEAR_2[0], GEAR_2[1], GEAR_2[2], GEAR_2[3], GEAR_2[4],
    GEAR_3[0], GEAR_3[1], GEAR_3[2], GEAR_3[3], GEAR_3[4],
    output(vr::HEAVE_POSITION, "heave.position", "m", "mm", "Heave z of the centre of gravity (upward positive; 0 when every attachment point is at its reference height)", &[], &[], true),
    output(vr::HEAVE_VELOCITY, "heave.velocity", "m/s", "", "Heave velocity of the centre of gravity", &[], &[], true),
    output(vr::HEAVE_ACCELERATION, "heave.acceleration", "m/s2", "", "Heave acceleration (sum of gear forces minus the weight net of lift, over the mass)", FORCES, &[HEAVE_PARAMETERS], false),
    output(vr::PITCH_ANGLE, "pitch.angle", "rad", "deg", "Pitch attitude theta (nose up positive)", &[], &[], true),
    output(vr::PITCH_RATE, "pitch.rate", "rad/s", "deg/s", "Pitch rate", &[], &[], true),
    output(vr::PITCH_ACCELERATION, "pitch.acceleration", "rad/s2", "deg/s2", "Pitch acceleration (sum of x_i F_i over I_yy)", FORCES, &[PITCH_PARAMETERS], false),
    output(vr::ROLL_ANGLE, "roll.angle", "rad", "deg", "Roll attitude phi (right wing down positive)", &[], &[], true),
    output(vr::ROLL_RATE, "roll.rate", "rad/s", "deg/s", "Roll rate", &[], &[], true),
    output(vr::ROLL_ACCELERATION, "roll.acceleration", "rad/s2", "deg/s2", "Roll acceleration (minus the sum of y_i F_i over I_xx)", FORCES, &[ROLL_PARAMETERS], false),
    output(vr::LOAD_FACTOR, "load_factor", "1", "", "Load factor: sum of the gear forces over the weight M g", FORCES, &[WEIGHT], false),
    output(vr::ENERGY_KINETIC, "energy.kinetic", "J", "kJ", "Kinetic energy of heave, pitch and roll", &[], &[MASSES], true),
    output(vr::ENERGY_POTENTIAL, "energy.potential", "J", "kJ", "Potential energy (1 - lambda) M g z of the weight net of lift", &[], &[POTENTIAL], true),
    output(vr::ENERGY_GEAR_WORK, "energy.gear_work", "J", "kJ", "Work done by the gear forces on the airframe since the start", &[], &[], true),
    output(vr::ENERGY_BALANCE_ERROR, "energy.balance_error", "J", "", "Residual of the energy balance: change of kinetic and potential energy minus gear work (round-off level)", &[], &[MASSES], true),
    real(vr::INITIAL_HEAVE, "initial.heave", Causality::CalculatedParameter, Variability::Fixed, "m", "mm", None,
         "Initial heave z_0 = clearance - min_i (x_i theta_0 - y_i phi_0)").depends(&[], INITIAL_HEAVE, false),
];
