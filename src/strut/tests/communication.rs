//! The strut as the FMI layer drives it (`StrutFmu` through `FmuModel`): results that do not
//! depend on the master's communication step, the energy balance with sample-and-hold inputs,
//! and the declared ModelStructure dependencies.

use std::ptr;

use model_description::{BaseType, Causality};

use crate::fmi2::{FmuModel, Logger, StepOutcome};
use crate::strut::fmu::StrutFmu;
use crate::strut::variables::{vr, INITIAL_STATIC, MODEL_INFO, VARIABLES};

fn quiet() -> Logger {
    Logger::new(None, ptr::null_mut(), "test", &[], false)
}

fn initialized(settings: &[(u32, f64)], ints: &[(u32, i32)], tolerance: Option<f64>) -> StrutFmu {
    let mut m = StrutFmu::new();
    m.setup_experiment(tolerance, 0.0).unwrap();
    for &(r, v) in settings {
        m.set_real(r, v).unwrap();
    }
    for &(r, v) in ints {
        m.set_integer(r, v).unwrap();
    }
    m.exit_initialization(&quiet()).unwrap();
    m
}

fn step(m: &mut StrutFmu, h: f64) {
    let outcome = m.do_step(h, &quiet());
    assert!(
        matches!(
            outcome,
            StepOutcome::Complete | StepOutcome::CompleteWithWarning
        ),
        "{outcome:?}"
    );
}

/// Strut force every 10 ms over the default landing, stepping with `h`.
fn landing_forces(h: f64) -> Vec<f64> {
    let mut m = initialized(&[], &[], None);
    let per_sample = (1e-2 / h).round() as usize;
    let mut out = vec![m.get_real(vr::STRUT_FORCE).unwrap()];
    for _ in 0..150 {
        for _ in 0..per_sample {
            step(&mut m, h);
        }
        out.push(m.get_real(vr::STRUT_FORCE).unwrap());
    }
    out
}

#[test]
fn landing_does_not_depend_on_the_communication_step() {
    let coarse = landing_forces(1e-2);
    let fine = landing_forces(1e-4);
    let peak = coarse.iter().cloned().fold(0.0, f64::max);
    let worst = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!("h = 1e-2 vs 1e-4: max |dF| / F_pk = {:.2e}", worst / peak);
    assert!(peak > 5e4, "peak strut force {peak}");
    assert!(worst < 1e-5 * peak, "max |dF| / F_pk = {:e}", worst / peak);
}

/// The §8.3 semi-prepared bump, sampled by a master at each communication point.
fn bump(t: f64) -> (f64, f64) {
    let (h, l, v, t0) = (0.0532, 0.6096, 3.0, 0.2);
    if !(t0..=t0 + l / v).contains(&t) {
        return (0.0, 0.0);
    }
    let w = 2.0 * std::f64::consts::PI * v / l;
    (
        0.5 * h * (1.0 - (w * (t - t0)).cos()),
        0.5 * h * w * (w * (t - t0)).sin(),
    )
}

#[test]
fn energy_balance_closes_with_sample_and_hold_road_input() {
    // A master samples height and rate independently; their linear extrapolation does not
    // meet the next sample, so the road jumps at every communication point. The FMU books
    // those jumps as road work and the balance stays an integration-error measure.
    let mut m = initialized(
        &[(vr::LIFT_FRACTION, 0.0)],
        &[(vr::INITIAL_CONDITION, INITIAL_STATIC)],
        None,
    );
    let weight_times_height = 3500.0 * 9.80665 * 0.0532;
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let (z, zd) = bump(k as f64 * h);
        m.set_real(vr::ROAD_HEIGHT, z).unwrap();
        m.set_real(vr::ROAD_RATE, zd).unwrap();
        step(&mut m, h);
        worst = worst.max(m.get_real(vr::ENERGY_BALANCE_ERROR).unwrap().abs());
    }
    let work = m.get_real(vr::ENERGY_ROAD_WORK).unwrap();
    eprintln!("bump: max |balance| = {worst:.2e} J, road work {work:.1} J");
    assert!(worst < 1e-6 * weight_times_height, "balance {worst} J");
    assert!(work.abs() > 1.0, "the bump does work on the gear: {work} J");
}

#[test]
fn reusing_the_fsal_derivative_changes_no_bit() {
    // The integrator reuses the derivative it ended a step with; the FMU forgets it when the
    // inputs at the new start differ from those the last step ended with (sample-and-hold
    // bump: most steps) or the lift fraction changes (mid-run, below). Forgetting it before
    // every step must give the very same bits, with more evaluations.
    let run = |bump_road: bool, fresh: bool| {
        let mut m = if bump_road {
            initialized(
                &[(vr::LIFT_FRACTION, 0.0)],
                &[(vr::INITIAL_CONDITION, INITIAL_STATIC)],
                None,
            )
        } else {
            initialized(&[], &[], None)
        };
        let mut forces = Vec::new();
        for k in 0..1000 {
            if bump_road {
                let (z, zd) = bump(k as f64 * 1e-3);
                m.set_real(vr::ROAD_HEIGHT, z).unwrap();
                m.set_real(vr::ROAD_RATE, zd).unwrap();
            } else if k == 500 {
                m.set_real(vr::LIFT_FRACTION, 0.5).unwrap();
            }
            if fresh {
                m.invalidate_solver_cache();
            }
            step(&mut m, 1e-3);
            forces.push(m.get_real(vr::STRUT_FORCE).unwrap().to_bits());
        }
        (forces, m.solver_statistics())
    };
    for bump_road in [false, true] {
        let (reused, s_reused) = run(bump_road, false);
        let (fresh, s_fresh) = run(bump_road, true);
        assert!(reused == fresh, "bump road {bump_road}: the forces differ");
        assert_eq!(s_reused.steps, s_fresh.steps);
        assert!(
            s_reused.evaluations < s_fresh.evaluations,
            "{s_reused:?} vs {s_fresh:?}"
        );
    }
}

/// Every Real or Boolean output, read through the FMI getters.
fn outputs(m: &StrutFmu) -> Vec<(&'static str, f64)> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let x = match v.base_type() {
                BaseType::Boolean => m.get_boolean(v.value_reference).unwrap() as u8 as f64,
                _ => m.get_real(v.value_reference).unwrap(),
            };
            (v.name, x)
        })
        .collect()
}

#[test]
fn outputs_depend_on_no_input_they_do_not_declare() {
    // At a communication point, change one input at a time: an output that moves must list
    // that input in its ModelStructure dependencies. Both couplings, mid-landing.
    for coupling in [1, 2] {
        let mut m = initialized(
            &[(vr::ATTACHMENT_POSITION, 0.05)],
            &[(vr::COUPLING, coupling)],
            None,
        );
        for _ in 0..30 {
            step(&mut m, 1e-3);
        }
        let base = outputs(&m);
        for input in VARIABLES.iter().filter(|v| v.causality == Causality::Input) {
            let mut moved = m.clone();
            let x = moved.get_real(input.value_reference).unwrap();
            moved.set_real(input.value_reference, x + 1e-3).unwrap();
            for ((name, a), (_, b)) in base.iter().zip(outputs(&moved)) {
                let declared = VARIABLES
                    .iter()
                    .find(|v| v.name == *name)
                    .unwrap()
                    .dependencies
                    .unwrap()
                    .inputs;
                if a != &b {
                    assert!(
                        declared.contains(&input.name),
                        "{name} moves with {} (coupling {coupling}) but does not declare it",
                        input.name
                    );
                }
            }
        }
    }
    // Every output declares its dependencies.
    assert!(VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .all(|v| v.dependencies.is_some()));
    assert!(MODEL_INFO
        .initial_state_knowns
        .iter()
        .copied()
        .flatten()
        .all(|k| VARIABLES.iter().any(|v| v.name == *k)));
}

#[test]
fn every_variable_is_served_by_the_dispatch() {
    let m = initialized(&[], &[], None);
    for v in VARIABLES {
        let ok = match v.base_type() {
            BaseType::Real => m
                .get_real(v.value_reference)
                .map(|x| x.is_finite())
                .unwrap_or(false),
            BaseType::Integer => m.get_integer(v.value_reference).is_ok(),
            BaseType::Boolean => m.get_boolean(v.value_reference).is_ok(),
            BaseType::String => false,
        };
        assert!(ok, "{} is not served", v.name);
        if v.causality == Causality::Parameter {
            let mut copy = m.clone();
            let result = match v.base_type() {
                BaseType::Real => copy.set_real(v.value_reference, v.start_real().unwrap()),
                _ => copy.set_integer(v.value_reference, v.start_integer().unwrap()),
            };
            assert!(result.is_ok(), "{} cannot be set", v.name);
        }
    }
}

#[test]
fn the_model_declares_every_log_category_the_layer_uses() {
    for name in crate::fmi2::logger::REQUIRED_CATEGORIES {
        assert!(
            MODEL_INFO.log_categories.iter().any(|c| c.name == name),
            "{name} not declared"
        );
    }
}
