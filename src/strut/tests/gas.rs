//! Gas spring (docs/oleostrut.md §4).

use super::{rel, single_stage};
use crate::solver::OutOfDomain;
use crate::strut::dynamics::{mode_bit, STAGE2};
use crate::strut::params::Params;
use crate::strut::physics::{Strut, SINGLE_STAGE_BREAKOVER};

fn double() -> Strut {
    Strut::new(&Params::default())
}

fn isothermal(mut p: Params) -> Strut {
    p.polytropic_exponent = 1.0;
    Strut::new(&p)
}

/// Pressure and gas force with the stage held.
fn pressure(st: &Strut, s: f64, stage2: bool) -> f64 {
    st.gas().state(s, stage2).unwrap().0
}
fn force(st: &Strut, s: f64, stage2: bool) -> f64 {
    st.gas().force_from_pressure(pressure(st, s, stage2))
}

#[test]
fn breakover_closed_form() {
    let p = Params::default();
    let st = double();
    let n = p.polytropic_exponent;
    let s_b = p.primary_volume / p.area_pneumatic
        * (1.0 - (p.primary_pressure / p.secondary_pressure).powf(1.0 / n));
    assert!(rel(st.breakover_stroke(), s_b) < 1e-14);
    let v1b = p.primary_volume * (p.primary_pressure / p.secondary_pressure).powf(1.0 / n);
    assert!(rel(st.gas().breakover_volume(), v1b) < 1e-14);
    // The primary volume at s_b is V_1b.
    assert!(rel(p.primary_volume - p.area_pneumatic * s_b, v1b) < 1e-12);
}

#[test]
fn pressure_continuous_at_breakover() {
    for st in [double(), isothermal(Params::default())] {
        let s_b = st.breakover_stroke();
        let p1 = pressure(&st, s_b, false);
        let p2 = pressure(&st, s_b, true);
        let p20 = st.params().secondary_pressure;
        assert!(rel(p1, p2) < 1e-12, "{p1} vs {p2}");
        assert!(rel(p1, p20) < 1e-12 && rel(p2, p20) < 1e-12);
        // And the stage chosen by s gives the same value just on either side.
        let below = st.gas_force(s_b * (1.0 - 1e-15)).unwrap();
        let above = st.gas_force(s_b * (1.0 + 1e-15)).unwrap();
        assert!(rel(below, above) < 1e-12);
    }
}

#[test]
fn slope_drops_by_volume_ratio_at_breakover() {
    for st in [double(), isothermal(Params::default())] {
        let s_b = st.breakover_stroke();
        let v1b = st.gas().breakover_volume();
        let v20 = st.params().secondary_volume;
        let expected = v1b / (v1b + v20);
        // Analytic tangent stiffnesses of the two laws at s_b.
        let k1 = st.gas().stiffness(s_b, false).unwrap();
        let k2 = st.gas().stiffness(s_b, true).unwrap();
        assert!(rel(k2 / k1, expected) < 1e-12);
        // One-sided finite differences of the force law chosen by s.
        let h = 1e-6;
        let left = (st.gas_force(s_b).unwrap() - st.gas_force(s_b - h).unwrap()) / h;
        let right = (st.gas_force(s_b + h).unwrap() - st.gas_force(s_b).unwrap()) / h;
        assert!(
            rel(right / left, expected) < 1e-4,
            "{} vs {expected}",
            right / left
        );
        assert!(expected < 0.5, "a real drop: {expected}");
    }
}

#[test]
fn stage2_volumes_from_the_invariants_add_up() {
    let st = double();
    let p = *st.params();
    let s_b = st.breakover_stroke();
    let n = p.polytropic_exponent;
    for s in [s_b, s_b + 1e-6, 0.1, 0.15, 0.2, 0.25, 0.3] {
        let pr = pressure(&st, s, true);
        // V_i = V_i0 (p_i0/p)^(1/n) computed here independently of the model.
        let v1 = p.primary_volume * (p.primary_pressure / pr).powf(1.0 / n);
        let v2 = p.secondary_volume * (p.secondary_pressure / pr).powf(1.0 / n);
        let total = p.primary_volume + p.secondary_volume - p.area_pneumatic * s;
        assert!(
            rel(v1 + v2, total) < 1e-13,
            "s = {s}: {} vs {total}",
            v1 + v2
        );
        let (m1, m2) = st.gas().volumes(s, true).unwrap();
        assert!(rel(m1, v1) < 1e-14 && rel(m2, v2) < 1e-14);
        // The separator has lifted: V_2 <= V_20 with equality at s_b.
        assert!(v2 <= p.secondary_volume * (1.0 + 1e-14));
    }
    let (v1, v2) = st.gas().volumes(s_b, true).unwrap();
    assert!(rel(v1, st.gas().breakover_volume()) < 1e-12);
    assert!(rel(v2, p.secondary_volume) < 1e-12);
}

#[test]
fn stiffness_is_the_force_slope_in_both_stages() {
    for st in [
        double(),
        isothermal(Params::default()),
        Strut::new(&single_stage()),
    ] {
        for (s, stage2) in [
            (-0.001, false),
            (0.0, false),
            (0.04, false),
            (0.08, false),
            (0.09, true),
            (0.2, true),
            (0.299, true),
        ] {
            let h = 1e-6;
            let fd = (force(&st, s + h, stage2) - force(&st, s - h, stage2)) / (2.0 * h);
            let k = st.gas().stiffness(s, stage2).unwrap();
            assert!(k > 0.0);
            assert!(
                rel(k, fd) < 1e-7,
                "s = {s}, stage2 = {stage2}: K {k} vs dF/ds {fd}"
            );
        }
    }
}

/// U_g of §4.5 exactly as written there (n ≠ 1 and n = 1 branches).
fn energy_by_the_book(st: &Strut, s: f64) -> f64 {
    let p = st.params();
    let n = p.polytropic_exponent;
    let (v10, p10, v20, p20) = (
        p.primary_volume,
        p.primary_pressure,
        p.secondary_volume,
        p.secondary_pressure,
    );
    let stage2 = st.gas().is_double() && s > st.breakover_stroke();
    let (pr, v_act) = st.gas().state(s, stage2).unwrap();
    let ambient = p.ambient_pressure * p.area_pneumatic * s;
    if n != 1.0 {
        (pr * v_act - p10 * v10 - if stage2 { p20 * v20 } else { 0.0 }) / (n - 1.0) - ambient
    } else if !stage2 {
        p10 * v10 * (v10 / v_act).ln() - ambient
    } else {
        let v1b = st.gas().breakover_volume();
        p10 * v10 * (v10 / v1b).ln() + pr * v_act * ((v1b + v20) / v_act).ln() - ambient
    }
}

/// Double and single stage, each polytropic (the default exponent) and isothermal.
fn both_stages_both_laws() -> [Strut; 4] {
    [
        double(),
        isothermal(Params::default()),
        Strut::new(&single_stage()),
        isothermal(single_stage()),
    ]
}

#[test]
fn energy_matches_the_closed_forms_and_is_zero_at_full_extension() {
    for st in both_stages_both_laws() {
        assert_eq!(st.gas_energy(0.0), 0.0);
        for s in [-0.002, 0.01, 0.05, 0.085, 0.0852, 0.12, 0.2, 0.3] {
            let u = st.gas_energy(s);
            let book = energy_by_the_book(&st, s);
            assert!(
                (u - book).abs() < 1e-9 * book.abs().max(1.0),
                "s = {s}: {u} vs {book}"
            );
        }
    }
}

#[test]
fn energy_derivative_is_the_gas_force() {
    for st in both_stages_both_laws() {
        for s in [-0.002, 0.01, 0.05, 0.08, 0.1, 0.2, 0.29] {
            let h = 1e-6;
            let fd = (st.gas_energy(s + h) - st.gas_energy(s - h)) / (2.0 * h);
            let f = st.gas_force(s).unwrap();
            assert!(
                rel(fd, f) < 1e-7,
                "n = {}, s = {s}: U' {fd} vs F {f}",
                st.params().polytropic_exponent
            );
        }
        // The held laws: the energy of each law is the antiderivative of that law's force.
        for (s, stage2) in [(0.09, false), (0.07, true)] {
            let h = 1e-6;
            let fd = (st.gas().energy(s + h, stage2) - st.gas().energy(s - h, stage2)) / (2.0 * h);
            assert!(rel(fd, force(&st, s, stage2)) < 1e-7);
        }
    }
}

#[test]
fn energy_continuous_at_breakover() {
    for n in [1.0, 1.0 + 1e-9, 1.1, 1.4] {
        let st = Strut::new(&Params {
            polytropic_exponent: n,
            ..Params::default()
        });
        let s_b = st.breakover_stroke();
        let u1 = st.gas().energy(s_b, false);
        let u2 = st.gas().energy(s_b, true);
        assert!(rel(u1, u2) < 1e-12, "n = {n}: {u1} vs {u2}");
        assert!(u1 > 0.0);
    }
    // n → 1 is continuous (no cancellation in the exp_m1 form).
    let u_iso = isothermal(Params::default()).gas_energy(0.2);
    let u_near = Strut::new(&Params {
        polytropic_exponent: 1.0 + 1e-12,
        ..Params::default()
    })
    .gas_energy(0.2);
    assert!(rel(u_near, u_iso) < 1e-9);
}

#[test]
fn single_stage_is_the_v20_zero_law() {
    let p = single_stage();
    let st = Strut::new(&p);
    assert_eq!(st.breakover_stroke(), SINGLE_STAGE_BREAKOVER);
    assert!(!st.gas().is_double());
    for s in [-0.001, 0.0, 0.05, 0.1, 0.2, 0.25, 0.3] {
        let book = p.primary_pressure
            * (p.primary_volume / (p.primary_volume - p.area_pneumatic * s))
                .powf(p.polytropic_exponent);
        // The STAGE2 bit is ignored for a single stage.
        for modes in [0, mode_bit(STAGE2)] {
            let f = st.forces(s, 0.0, modes).unwrap();
            assert!(rel(f.pressure, book) < 1e-14, "s = {s}");
            assert!(rel(f.gas, (book - p.ambient_pressure) * p.area_pneumatic) < 1e-13);
        }
    }
}

#[test]
fn vanishing_gas_volume_is_out_of_domain() {
    let st = double();
    let p = st.params();
    let s1 = p.primary_volume / p.area_pneumatic;
    let s2 = (p.primary_volume + p.secondary_volume) / p.area_pneumatic;
    assert_eq!(st.forces(s1, 0.0, 0), Err(OutOfDomain));
    assert!(st.forces(s1 * (1.0 - 1e-9), 0.0, 0).is_ok());
    assert_eq!(st.forces(s2, 0.0, mode_bit(STAGE2)), Err(OutOfDomain));
    assert_eq!(st.forces(s2 + 1.0, 0.0, mode_bit(STAGE2)), Err(OutOfDomain));
    assert!(st.forces(s2 * (1.0 - 1e-9), 0.0, mode_bit(STAGE2)).is_ok());
}

#[test]
fn pressure_inversion_round_trips() {
    for st in [
        double(),
        Strut::new(&single_stage()),
        isothermal(Params::default()),
    ] {
        for s in [-0.01, 0.0, 0.03, 0.0851, 0.1, 0.2, 0.3] {
            let stage2 = st.gas().stage2_at(s);
            let pr = pressure(&st, s, stage2);
            let back = st.gas().stroke_at_pressure(pr);
            assert!((back - s).abs() < 1e-12, "s = {s}: {back}");
        }
    }
}
