//! Parameter validation through the C API of the built library (docs/oleostrut.md §12, issue 5).
//!
//! * Every value outside a variable's declared `min`/`max`, and every NaN or infinity, is
//!   refused at fmi2SetReal/fmi2SetInteger time with a message naming the variable and the bound.
//! * Every physically impossible parameter set that the declared bounds let through is refused
//!   in fmi2ExitInitializationMode with fmi2Error and a message naming the parameter and the
//!   bound; the instance stays in Initialization Mode, and with the value corrected it
//!   initializes.
//! * For every parameter, a valid edge value (the bound itself where it is inclusive, a tiny
//!   positive value where it is strict) is accepted.
//!
//! The table below has a row for every parameter of the model description: a parameter added
//! without a row fails `every_parameter_has_a_row`.

mod master;

use master::*;
use model_description::{Causality, Kind, Variable};

#[derive(Clone, Copy, Debug)]
enum Value {
    R(f64),
    I(i32),
}
use Value::{I, R};

#[derive(Clone, Copy, Debug)]
enum Expect {
    /// fmi2Set* refuses, the message contains these fragments.
    RefusedAtSet(&'static [&'static str]),
    /// fmi2Set* accepts, fmi2ExitInitializationMode refuses with these fragments.
    RefusedAtExit(&'static [&'static str]),
    /// Accepted: the instance initializes.
    Accepted,
}
use Expect::*;

/// One case of a parameter: its value, other parameters it needs, what must happen.
struct Case {
    value: Value,
    with: &'static [(&'static str, Value)],
    expect: Expect,
}

const fn case(value: Value, expect: Expect) -> Case {
    Case {
        value,
        with: &[],
        expect,
    }
}

const GT0: &[&str] = &["must be > 0"];
const BELOW_MIN_0: &[&str] = &["is below its minimum 0"];
const SINGLE_STAGE: &[(&str, Value)] = &[
    ("gas.primary.volume", R(1.6084954386379742e-3)),
    ("gas.primary.pressure", R(1927750.997056718)),
];

/// Default × 1e-6: a tiny value above a strict bound of 0.
fn tiny(name: &str) -> Value {
    R(variable(name).start_real().unwrap() * 1e-6)
}

fn variable(name: &str) -> &'static Variable {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// The rows: every parameter with its refusals and accepted edge values.
fn rows() -> Vec<(&'static str, Vec<Case>)> {
    // A strictly positive Real: 0 passes the declared min 0 and is refused in
    // fmi2ExitInitializationMode; -1 is refused at once; a tiny positive value is accepted.
    let positive = |name: &'static str| {
        (
            name,
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), RefusedAtExit(GT0)),
                case(tiny(name), Accepted),
            ],
        )
    };
    // A non-negative Real: -1 refused at once, 0 accepted.
    let non_negative = |name: &'static str| {
        (
            name,
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(-5e-324), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), Accepted),
            ],
        )
    };
    let count = |name: &'static str| {
        (
            name,
            vec![
                case(I(0), RefusedAtSet(&["is below its minimum 1"])),
                case(I(-7), RefusedAtSet(&["is below its minimum 1"])),
                case(I(1), Accepted),
            ],
        )
    };
    // Strictly positive, and refused at `empties`, where the gas volume would vanish inside the
    // stroke.
    let positive_within_gas_column = |name: &'static str, empties: f64| {
        let (name, mut cases) = positive(name);
        cases.push(case(
            R(empties),
            RefusedAtExit(&[
                "gas.primary.volume",
                "gas volume at full stroke",
                "must be > 0",
            ]),
        ));
        (name, cases)
    };
    // An enumeration of the items 1 and 2: 0 and 3 are refused at once with `refusal`.
    let enumeration = |name: &'static str, refusal: &'static [&'static str]| {
        (
            name,
            vec![
                case(I(0), RefusedAtSet(refusal)),
                case(I(3), RefusedAtSet(refusal)),
                case(I(1), Accepted),
                case(I(2), Accepted),
            ],
        )
    };
    let v_end = start_of("gas.primary.volume") + start_of("gas.secondary.volume")
        - start_of("strut.area_pneumatic") * start_of("strut.stroke_max");
    let p10 = start_of("gas.primary.pressure");
    vec![
        non_negative("gravity"),
        non_negative("ambient_pressure"),
        positive("upper.mass"),
        positive("lower.mass"),
        positive("tire.stiffness"),
        non_negative("tire.damping"),
        // Longer than the gas column, or so wide that the stroke empties it.
        positive_within_gas_column("strut.stroke_max", 0.33),
        positive_within_gas_column("strut.area_pneumatic", 5.4e-3),
        positive("strut.area_hydraulic"),
        (
            "gas.polytropic_exponent",
            vec![
                case(
                    R(0.99),
                    RefusedAtSet(&["gas.polytropic_exponent = 0.99 is below its minimum 1"]),
                ),
                case(
                    R(1.68),
                    RefusedAtSet(&["gas.polytropic_exponent = 1.68 is above its maximum 1.67"]),
                ),
                case(R(1.0), Accepted),
                case(R(1.67), Accepted),
            ],
        ),
        (
            "gas.primary.volume",
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), RefusedAtExit(GT0)),
                // Just too small for the stroke, and just large enough.
                case(
                    R(start_of("gas.primary.volume") - v_end),
                    RefusedAtExit(&["gas volume at full stroke", "must be > 0"]),
                ),
                case(
                    R(start_of("gas.primary.volume") - v_end * (1.0 - 1e-6)),
                    Accepted,
                ),
            ],
        ),
        (
            "gas.primary.pressure",
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), RefusedAtExit(GT0)),
                // Not below the secondary pre-charge while there is a secondary chamber.
                case(
                    R(start_of("gas.secondary.pressure")),
                    RefusedAtExit(&["gas.secondary.pressure", "must exceed gas.primary.pressure"]),
                ),
                case(
                    R(start_of("gas.secondary.pressure") * (1.0 - 1e-9)),
                    Accepted,
                ),
                // Below ambient is odd, not impossible: the gas then pulls the strut in.
                case(tiny("gas.primary.pressure"), Accepted),
            ],
        ),
        (
            "gas.secondary.volume",
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                // A single stage with the double stage's primary volume: too small a column.
                case(
                    R(0.0),
                    RefusedAtExit(&[
                        "gas.primary.volume",
                        "gas volume at full stroke",
                        "must be > 0",
                    ]),
                ),
                Case {
                    value: R(0.0),
                    with: SINGLE_STAGE,
                    expect: Accepted,
                },
            ],
        ),
        (
            "gas.secondary.pressure",
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), RefusedAtExit(GT0)),
                case(
                    R(p10),
                    RefusedAtExit(&["gas.secondary.pressure", "must exceed gas.primary.pressure"]),
                ),
                case(R(p10 * (1.0 + 1e-9)), Accepted),
            ],
        ),
        positive("oil.density"),
        positive("oil.kinematic_viscosity"),
        positive("orifice.diameter"),
        non_negative("orifice.length"),
        count("orifice.count_compression"),
        count("orifice.count_extension"),
        non_negative("friction.force"),
        positive("friction.velocity_scale"),
        positive("stop.stiffness"),
        non_negative("stop.damping"),
        enumeration("coupling", &["is not a value of enumeration CouplingMode"]),
        enumeration(
            "initial.condition",
            &["is not a value of enumeration InitialCondition"],
        ),
        non_negative("initial.sink_speed"),
        (
            "lift_fraction",
            vec![
                case(R(-1.0), RefusedAtSet(BELOW_MIN_0)),
                case(R(0.0), Accepted),
                // More lift than weight: flies off (touchdown start) ...
                case(R(1.5), Accepted),
                // ... but has no static equilibrium on the ground.
                Case {
                    value: R(1.5),
                    with: &[("initial.condition", I(2))],
                    expect: RefusedAtExit(&["lift_fraction", "must be > 0"]),
                },
            ],
        ),
    ]
}

fn start_of(name: &str) -> f64 {
    variable(name).start_real().unwrap()
}

fn set(f: &Fmu, name: &str, value: Value) -> fmi2Status {
    let r = variable(name).value_reference;
    match value {
        R(x) => f.set(r, x),
        I(x) => f.set_int(r, x),
    }
}

fn start_value(name: &str) -> Value {
    let v = variable(name);
    match v.kind {
        Kind::Real { start, .. } => R(start.unwrap()),
        Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => I(start.unwrap()),
        Kind::Boolean { .. } => unreachable!("no Boolean parameters"),
    }
}

/// The last error message, which must name the parameter and contain the fragments.
fn check_message(f: &Fmu, name: &str, fragments: &[&str], what: &str) {
    let last = f.log.texts().last().cloned().unwrap_or_default();
    assert!(
        last.contains(name),
        "{what}: the message does not name {name}: {last}"
    );
    for fragment in fragments {
        assert!(
            last.contains(fragment),
            "{what}: no \"{fragment}\" in: {last}"
        );
    }
}

#[test]
fn every_parameter_has_a_row() {
    let rows = rows();
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let row = rows.iter().find(|(name, _)| *name == v.name);
        let Some((_, cases)) = row else {
            panic!("no validation row for parameter {}", v.name)
        };
        assert!(
            cases.iter().any(|c| matches!(c.expect, Accepted)),
            "{}: no edge value",
            v.name
        );
        assert!(
            cases.iter().any(|c| !matches!(c.expect, Accepted)),
            "{}: no refusal",
            v.name
        );
    }
}

#[test]
fn impossible_parameters_are_refused_and_edge_values_accepted() {
    for (name, cases) in rows() {
        for case in cases {
            let what = format!(
                "{name} = {:?} with {:?}",
                case.value,
                case.with.iter().map(|w| w.0).collect::<Vec<_>>()
            );
            let f = Fmu::initializing(name, None);
            for &(other, value) in case.with {
                assert_eq!(set(&f, other, value), OK, "{what}: {:?}", f.log.texts());
            }
            let s = set(&f, name, case.value);
            match case.expect {
                RefusedAtSet(fragments) => {
                    assert_eq!(s, ERROR, "{what}: fmi2Set* must refuse it");
                    check_message(&f, name, fragments, &what);
                    // Nothing was applied: the start value is still there and initializes.
                    assert_eq!(f.exit(), OK, "{what}: {:?}", f.log.texts());
                }
                RefusedAtExit(fragments) => {
                    assert_eq!(s, OK, "{what}: fmi2Set* refused: {:?}", f.log.texts());
                    assert_eq!(
                        f.exit(),
                        ERROR,
                        "{what}: must be refused in fmi2ExitInitializationMode"
                    );
                    assert!(f
                        .log
                        .texts()
                        .last()
                        .unwrap()
                        .starts_with("fmi2ExitInitializationMode: "));
                    check_message(&f, name, fragments, &what);
                    // Still in Initialization Mode: corrected, it initializes.
                    for &(other, _) in case.with {
                        assert_eq!(set(&f, other, start_value(other)), OK);
                    }
                    assert_eq!(set(&f, name, start_value(name)), OK);
                    assert_eq!(
                        f.exit(),
                        OK,
                        "{what}: after correcting: {:?}",
                        f.log.texts()
                    );
                }
                Accepted => {
                    assert_eq!(s, OK, "{what}: {:?}", f.log.texts());
                    assert_eq!(f.exit(), OK, "{what}: {:?}", f.log.texts());
                    f.all_outputs_finite();
                    let got = match case.value {
                        R(_) => R(f.get(variable(name).value_reference)),
                        I(_) => {
                            let mut x = 0;
                            let r = variable(name).value_reference;
                            assert_eq!(unsafe { lib().fmi2GetInteger(f.c, &r, 1, &mut x) }, OK);
                            I(x)
                        }
                    };
                    assert_eq!(format!("{got:?}"), format!("{:?}", case.value), "{what}");
                }
            }
        }
    }
}

#[test]
fn values_outside_the_declared_bounds_are_refused_at_set_time() {
    let f = Fmu::initializing("bounds", None);
    let mut checked = 0;
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let r = v.value_reference;
        match v.kind {
            Kind::Real { min, max, .. } => {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    assert_eq!(f.set(r, bad), ERROR, "{} = {bad}", v.name);
                    check_message(&f, v.name, &["is not a finite number"], v.name);
                }
                if let Some(m) = min {
                    assert_eq!(f.set(r, m.next_down()), ERROR, "{} below {m}", v.name);
                    check_message(&f, v.name, &[&format!("is below its minimum {m}")], v.name);
                    checked += 1;
                }
                if let Some(m) = max {
                    assert_eq!(f.set(r, m.next_up()), ERROR, "{} above {m}", v.name);
                    check_message(&f, v.name, &[&format!("is above its maximum {m}")], v.name);
                    checked += 1;
                }
            }
            Kind::Integer { min, max, .. } => {
                if let Some(m) = min {
                    assert_eq!(f.set_int(r, m - 1), ERROR, "{} below {m}", v.name);
                    check_message(&f, v.name, &[&format!("is below its minimum {m}")], v.name);
                    checked += 1;
                }
                if let Some(m) = max {
                    assert_eq!(f.set_int(r, m + 1), ERROR, "{} above {m}", v.name);
                    checked += 1;
                }
            }
            Kind::Enumeration { .. } => {
                assert_eq!(f.set_int(r, i32::MAX), ERROR, "{}", v.name);
                check_message(&f, v.name, &["is not a value of enumeration"], v.name);
                checked += 1;
            }
            Kind::Boolean { .. } => {}
        }
    }
    assert!(checked >= 28, "only {checked} bounds checked");
    // Every refusal left the start values: the instance initializes as the default landing.
    assert_eq!(f.exit(), OK, "{:?}", f.log.texts());
    assert_eq!(f.get(vr::UPPER_MASS), 3500.0);
    // A fixed parameter cannot be set after initialization; the tunable lift fraction can.
    assert_eq!(f.set(vr::UPPER_MASS, 4000.0), ERROR);
    check_message(
        &f,
        "upper.mass",
        &["cannot set fixed parameter"],
        "after init",
    );
    assert_eq!(f.set(vr::LIFT_FRACTION, 0.5), OK);
    assert_eq!(f.set(vr::LIFT_FRACTION, -0.5), ERROR);
    check_message(&f, "lift_fraction", &["is below its minimum 0"], "tunable");
}
