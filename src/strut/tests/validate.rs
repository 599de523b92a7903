//! Parameter validation: one refusal and one accepted edge value per rule.

use super::single_stage;
use crate::strut::dynamics::{mode_bit, STAGE2};
use crate::strut::params::Params;
use crate::strut::physics::Strut;

type Edit = fn(&mut Params);
/// The field of a Real parameter.
type Field = fn(&mut Params) -> &mut f64;

/// (parameter named in the error, refused edit, accepted edge edit)
const RULES: &[(&str, Edit, Edit)] = &[
    ("gravity", |p| p.gravity = -1e-9, |p| p.gravity = 0.0),
    (
        "ambient_pressure",
        |p| p.ambient_pressure = -1e-9,
        |p| p.ambient_pressure = 0.0,
    ),
    (
        "upper.mass",
        |p| p.upper_mass = 0.0,
        |p| p.upper_mass = 1e-6,
    ),
    (
        "upper.mass",
        |p| p.upper_mass = -3500.0,
        |p| p.upper_mass = 1e9,
    ),
    (
        "lower.mass",
        |p| p.lower_mass = 0.0,
        |p| p.lower_mass = 1e-6,
    ),
    (
        "tire.stiffness",
        |p| p.tire_stiffness = 0.0,
        |p| p.tire_stiffness = 1e-6,
    ),
    (
        "tire.damping",
        |p| p.tire_damping = -1e-9,
        |p| p.tire_damping = 0.0,
    ),
    (
        "strut.stroke_max",
        |p| p.stroke_max = 0.0,
        |p| p.stroke_max = 1e-9,
    ),
    (
        "strut.area_pneumatic",
        |p| p.area_pneumatic = 0.0,
        |p| p.area_pneumatic = 1e-9,
    ),
    (
        "strut.area_hydraulic",
        |p| p.area_hydraulic = 0.0,
        |p| p.area_hydraulic = 1e-9,
    ),
    (
        "gas.polytropic_exponent",
        |p| p.polytropic_exponent = 0.999_999,
        |p| p.polytropic_exponent = 1.0,
    ),
    (
        "gas.polytropic_exponent",
        |p| p.polytropic_exponent = 1.670_001,
        |p| p.polytropic_exponent = 1.67,
    ),
    (
        "gas.primary.volume",
        |p| p.primary_volume = 0.0,
        |p| {
            // Just enough volume for the stroke: V_10 + V_20 − A_a s_max = 1e-12 m³.
            p.primary_volume = p.area_pneumatic * p.stroke_max - p.secondary_volume + 1e-12
        },
    ),
    (
        "gas.primary.pressure",
        |p| p.primary_pressure = 0.0,
        |p| p.primary_pressure = 1e-6,
    ),
    (
        "gas.secondary.volume",
        |p| p.secondary_volume = -1e-12,
        |p| *p = single_stage(),
    ),
    (
        "gas.secondary.pressure",
        |p| p.secondary_pressure = 0.0,
        |p| {
            // Single stage: p_20 is not compared with p_10, only required positive.
            *p = Params {
                secondary_pressure: 1e-6,
                ..single_stage()
            }
        },
    ),
    (
        "gas.secondary.pressure",
        |p| p.secondary_pressure = p.primary_pressure,
        |p| p.secondary_pressure = p.primary_pressure * (1.0 + f64::EPSILON),
    ),
    // The gas volume over the stroke, refused through the stroke.
    (
        "gas.primary.volume",
        |p| p.stroke_max = (p.primary_volume + p.secondary_volume) / p.area_pneumatic,
        |p| {
            p.stroke_max = (p.primary_volume + p.secondary_volume) / p.area_pneumatic * (1.0 - 1e-9)
        },
    ),
    // ... and for a single stage.
    (
        "gas.primary.volume",
        |p| {
            p.secondary_volume = 0.0;
            p.stroke_max = p.primary_volume / p.area_pneumatic * (1.0 + 1e-12)
        },
        |p| {
            p.secondary_volume = 0.0;
            p.stroke_max = p.primary_volume / p.area_pneumatic * (1.0 - 1e-9)
        },
    ),
    (
        "oil.density",
        |p| p.oil_density = 0.0,
        |p| p.oil_density = 1e-6,
    ),
    (
        "oil.kinematic_viscosity",
        |p| p.oil_kinematic_viscosity = 0.0,
        |p| p.oil_kinematic_viscosity = 1e-12,
    ),
    (
        "orifice.diameter",
        |p| p.orifice_diameter = 0.0,
        |p| p.orifice_diameter = 1e-6,
    ),
    (
        "orifice.length",
        |p| p.orifice_length = -1e-12,
        |p| p.orifice_length = 0.0,
    ),
    (
        "orifice.count_compression",
        |p| p.orifice_count_compression = 0,
        |p| p.orifice_count_compression = 1,
    ),
    (
        "orifice.count_extension",
        |p| p.orifice_count_extension = 0,
        |p| p.orifice_count_extension = 1,
    ),
    (
        "orifice.count_extension",
        |p| p.orifice_count_extension = -4,
        |p| p.orifice_count_extension = 1000,
    ),
    (
        "friction.force",
        |p| p.friction_force = -1e-9,
        |p| p.friction_force = 0.0,
    ),
    (
        "friction.velocity_scale",
        |p| p.friction_velocity_scale = 0.0,
        |p| p.friction_velocity_scale = 1e-12,
    ),
    (
        "stop.stiffness",
        |p| p.stop_stiffness = 0.0,
        |p| p.stop_stiffness = 1e-6,
    ),
    (
        "stop.damping",
        |p| p.stop_damping = -1e-9,
        |p| p.stop_damping = 0.0,
    ),
    (
        "initial.sink_speed",
        |p| p.sink_speed = -1e-9,
        |p| p.sink_speed = 0.0,
    ),
    (
        "lift_fraction",
        |p| p.lift_fraction = -1e-9,
        |p| p.lift_fraction = 0.0,
    ),
];

#[test]
fn defaults_are_valid() {
    Params::default().validate().unwrap();
    single_stage().validate().unwrap();
}

#[test]
fn every_rule_refuses_and_accepts_its_edge() {
    for (i, (name, bad, good)) in RULES.iter().enumerate() {
        let mut p = Params::default();
        bad(&mut p);
        let e = p
            .validate()
            .expect_err(&format!("rule {i} ({name}) should refuse"));
        assert_eq!(e.parameter, *name, "rule {i}: {e}");
        assert!(
            e.message.contains(name),
            "rule {i}: the message names the parameter: {e}"
        );
        assert!(e.to_string().contains(name));

        let mut p = Params::default();
        good(&mut p);
        p.validate()
            .unwrap_or_else(|e| panic!("rule {i} ({name}) edge value refused: {e}"));
        // An accepted set builds a strut whose forces are defined at mid-stroke.
        let st = Strut::new(&p);
        let s = 0.5 * p.stroke_max;
        let modes = if st.gas().stage2_at(s) {
            mode_bit(STAGE2)
        } else {
            0
        };
        let f = st.forces(s, 0.1, modes).unwrap();
        assert!(f.total.is_finite(), "rule {i} ({name}): {f:?}");
        assert!(st.breakover_stroke() > 0.0);
    }
}

#[test]
fn every_real_must_be_finite() {
    // (parameter, its field)
    let reals: [(&str, Field); 24] = [
        ("gravity", |p| &mut p.gravity),
        ("ambient_pressure", |p| &mut p.ambient_pressure),
        ("upper.mass", |p| &mut p.upper_mass),
        ("lower.mass", |p| &mut p.lower_mass),
        ("tire.stiffness", |p| &mut p.tire_stiffness),
        ("tire.damping", |p| &mut p.tire_damping),
        ("strut.stroke_max", |p| &mut p.stroke_max),
        ("strut.area_pneumatic", |p| &mut p.area_pneumatic),
        ("strut.area_hydraulic", |p| &mut p.area_hydraulic),
        ("gas.polytropic_exponent", |p| &mut p.polytropic_exponent),
        ("gas.primary.volume", |p| &mut p.primary_volume),
        ("gas.primary.pressure", |p| &mut p.primary_pressure),
        ("gas.secondary.volume", |p| &mut p.secondary_volume),
        ("gas.secondary.pressure", |p| &mut p.secondary_pressure),
        ("oil.density", |p| &mut p.oil_density),
        ("oil.kinematic_viscosity", |p| {
            &mut p.oil_kinematic_viscosity
        }),
        ("orifice.diameter", |p| &mut p.orifice_diameter),
        ("orifice.length", |p| &mut p.orifice_length),
        ("friction.force", |p| &mut p.friction_force),
        ("friction.velocity_scale", |p| {
            &mut p.friction_velocity_scale
        }),
        ("stop.stiffness", |p| &mut p.stop_stiffness),
        ("stop.damping", |p| &mut p.stop_damping),
        ("initial.sink_speed", |p| &mut p.sink_speed),
        ("lift_fraction", |p| &mut p.lift_fraction),
    ];
    for (name, field) in reals {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = Params::default();
            *field(&mut p) = bad;
            let e = p.validate().expect_err(name);
            assert_eq!(e.parameter, name, "{bad}: {e}");
            assert!(e.message.contains("finite"), "{e}");
        }
    }
    // Every Real parameter of the variable table is covered.
    use crate::strut::variables::VARIABLES;
    for v in VARIABLES {
        if v.start_real().is_some()
            && matches!(v.causality, model_description::Causality::Parameter)
        {
            assert!(
                reals.iter().any(|(name, _)| *name == v.name),
                "{} has no finiteness test",
                v.name
            );
        }
    }
}

#[test]
fn messages_name_the_bound() {
    let p = Params {
        secondary_pressure: 3e6,
        ..Params::default()
    };
    let e = p.validate().unwrap_err();
    assert_eq!(e.parameter, "gas.secondary.pressure");
    assert!(e.message.contains("gas.secondary.pressure = 3e6 Pa"), "{e}");
    assert!(
        e.message
            .contains("must exceed gas.primary.pressure = 3.8656461642102827e6 Pa"),
        "{e}"
    );
    assert!(e.message.contains("gas.secondary.volume > 0"), "{e}");

    let p = Params {
        stroke_max: 0.5,
        ..Params::default()
    };
    let e = p.validate().unwrap_err();
    assert!(
        e.message.contains("gas.primary.volume") && e.message.contains("strut.stroke_max"),
        "{e}"
    );

    let p = Params {
        upper_mass: 0.0,
        ..Params::default()
    };
    assert_eq!(
        p.validate().unwrap_err().message,
        "upper.mass = 0 kg must be > 0"
    );
    let p = Params {
        polytropic_exponent: 2.0,
        ..Params::default()
    };
    assert!(p.validate().unwrap_err().message.contains("[1, 1.67]"));
}

#[test]
fn stage1_volume_stays_positive_whenever_the_total_does() {
    // V_10 − A_a min(s_b, s_max) > 0 follows from p_20 > p_10 (it is ≥ V_1b > 0), so there is no
    // separate rule; check it over a range of valid designs.
    for v10 in [8e-4, 1e-3, 2e-3] {
        for p20 in [3.9e6, 5e6, 1e7, 1e8] {
            let p = Params {
                primary_volume: v10,
                secondary_pressure: p20,
                ..Params::default()
            };
            if p.validate().is_err() {
                continue;
            }
            let st = Strut::new(&p);
            let v = p.primary_volume - p.area_pneumatic * st.breakover_stroke().min(p.stroke_max);
            assert!(v > 0.0 && v >= st.gas().breakover_volume() * (1.0 - 1e-12));
        }
    }
}
