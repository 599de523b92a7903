//! The design numbers of docs/oleostrut.md §9 for both default configurations.

use super::{rel, single_stage};
use crate::strut::params::Params;
use crate::strut::physics::Strut;

/// Static stroke `s_s` within 1 mm and the §9 static stiffness 383 kN/m within 1 %.
fn assert_static_design(st: &Strut, static_stroke: f64) {
    assert!(
        (st.static_stroke() - static_stroke).abs() < 1e-3,
        "s_s = {}, expected {static_stroke} ± 1e-3",
        st.static_stroke()
    );
    assert!(
        rel(st.static_stiffness(), 383e3) < 0.01,
        "K_s = {}, expected 383e3 within 1 %",
        st.static_stiffness()
    );
}

#[test]
fn double_stage_design_numbers() {
    let st = Strut::new(&Params::default());
    assert_static_design(&st, 0.070);
    assert!(
        (st.breakover_stroke() - 0.0851).abs() < 1e-4,
        "s_b = {}",
        st.breakover_stroke()
    );
    // Break-over is set by load: p_20 − p_atm = 1.2 (p_s − p_atm), and s_b ≈ 1.22 s_s.
    let p = st.params();
    let p_s = p.ambient_pressure + p.upper_mass * p.gravity / p.area_pneumatic;
    assert!(
        rel(
            p.secondary_pressure - p.ambient_pressure,
            1.2 * (p_s - p.ambient_pressure)
        ) < 1e-9
    );
    assert!((st.breakover_stroke() / st.static_stroke() - 1.22).abs() < 0.01);
    // The static stroke is in stage 1 and balances the weight.
    assert!(st.static_stroke() < st.breakover_stroke());
    assert!(
        rel(
            st.gas_force(st.static_stroke()).unwrap(),
            p.upper_mass * p.gravity
        ) < 1e-12
    );
    // Static gas volume 5.03e-4 m³ (100 mm column).
    let (v1, _) = st.gas().volumes(st.static_stroke(), false).unwrap();
    assert!(rel(v1, 5.03e-4) < 2e-3, "V_s = {v1}");
}

#[test]
fn single_stage_design_numbers() {
    let st = Strut::new(&single_stage());
    assert_static_design(&st, 0.220);
    assert_eq!(st.breakover_stroke(), 1e10);
    let p = st.params();
    assert!(
        rel(
            st.gas_force(st.static_stroke()).unwrap(),
            p.upper_mass * p.gravity
        ) < 1e-12
    );
}

#[test]
fn same_static_stiffness_and_total_volume() {
    let d = Strut::new(&Params::default());
    let s = Strut::new(&single_stage());
    assert!(rel(d.static_stiffness(), s.static_stiffness()) < 1e-3);
    let pd = d.params();
    assert!(
        rel(
            pd.primary_volume + pd.secondary_volume,
            s.params().primary_volume
        ) < 1e-12
    );
}

#[test]
fn static_stroke_in_stage2_uses_the_stage2_inversion() {
    // A heavier airframe: p_s above p_20, so the static stroke is beyond break-over.
    let p = Params {
        upper_mass: 5000.0,
        ..Params::default()
    };
    let st = Strut::new(&p);
    assert!(st.static_stroke() > st.breakover_stroke());
    assert!(
        rel(
            st.gas_force(st.static_stroke()).unwrap(),
            p.upper_mass * p.gravity
        ) < 1e-12
    );
    let k = st.stiffness(st.static_stroke()).unwrap();
    assert_eq!(st.static_stiffness(), k);
}
