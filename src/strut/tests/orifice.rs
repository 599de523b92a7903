//! Orifice damping with Merritt's discharge coefficient (docs/oleostrut.md §5.1).

use super::rel;
use crate::strut::dynamics::{mode_bit, TURBULENT};
use crate::strut::params::Params;
use crate::strut::physics::orifice::{discharge_coefficient, XI_SWITCH};
use crate::strut::physics::Strut;

fn strut() -> Strut {
    Strut::new(&Params::default())
}

/// Δp = ρ u² / (2 C_d²) with C_d from Merritt's ξ correlation (the textbook form).
fn delta_p_by_the_book(p: &Params, u: f64) -> f64 {
    let xi = p.orifice_length * p.oil_kinematic_viscosity
        / (p.orifice_diameter * p.orifice_diameter * u);
    let cd = discharge_coefficient(xi);
    p.oil_density * u * u / (2.0 * cd * cd)
}

#[test]
fn switch_velocity_is_xi_002() {
    let st = strut();
    let p = st.params();
    let o = st.orifice();
    let u_star = o.switch_velocity();
    assert!(
        rel(
            u_star,
            50.0 * p.orifice_length * p.oil_kinematic_viscosity / p.orifice_diameter.powi(2)
        ) < 1e-15
    );
    assert!(rel(o.xi(u_star), XI_SWITCH) < 1e-14);
}

#[test]
fn discharge_coefficient_on_both_sides_of_the_switch() {
    let below = discharge_coefficient(XI_SWITCH * (1.0 - 1e-12)); // turbulent side
    let at = discharge_coefficient(XI_SWITCH); // laminar side (ξ ≥ 0.02)
    let turbulent = 1.0 / (1.5 + 13.74 * 0.02f64.sqrt()).sqrt();
    let laminar = 1.0 / (2.28 + 64.0 * 0.02f64).sqrt();
    assert!(rel(below, turbulent) < 1e-10);
    assert!(rel(at, laminar) < 1e-15);
    // C_d jumps by about 1.7 %, Δp by 3.4 %.
    assert!(
        (below / at - 1.0 - 0.0168).abs() < 1e-3,
        "C_d jump {}",
        below / at
    );
    // The turbulent limit ξ → 0 of a short tube: C_d = 1/√1.5.
    assert!(rel(discharge_coefficient(0.0), 1.0 / 1.5f64.sqrt()) < 1e-15);
}

#[test]
fn pressure_jump_at_the_switch_is_merritts() {
    let st = strut();
    let o = st.orifice();
    let u = o.switch_velocity();
    let ratio = o.pressure_drop(u, false) / o.pressure_drop(u, true);
    assert!((ratio - 3.56 / 3.443).abs() < 1e-3, "ratio {ratio}");
    let exact = (2.28 + 64.0 * 0.02) / (1.5 + 13.74 * 0.02f64.sqrt());
    assert!(rel(ratio, exact) < 1e-12);
    // The force jumps by the same ratio at the switching stroke rate, in both directions.
    let p = st.params();
    let a_o = o.area();
    for sdot in [
        u * p.orifice_count_compression as f64 * a_o / p.area_hydraulic,
        -u * p.orifice_count_extension as f64 * a_o / p.area_hydraulic,
    ] {
        let lam = st.forces(0.05, sdot, 0).unwrap().hydraulic;
        let tur = st
            .forces(0.05, sdot, mode_bit(TURBULENT))
            .unwrap()
            .hydraulic;
        assert!(rel(lam / tur, exact) < 1e-10, "sdot = {sdot}");
        assert!(st.orifice().switching(sdot).abs() < 1e-12 * u);
    }
}

#[test]
fn pressure_drop_formulas_equal_the_cd_form() {
    let st = strut();
    let o = st.orifice();
    let u_star = o.switch_velocity();
    // (regime, turbulent, velocities as fractions of u*)
    let regimes = [
        ("laminar", false, [1e-3, 0.01, 0.1, 0.5, 0.9, 0.999]),
        ("turbulent", true, [1.001, 1.5, 2.0, 10.0, 100.0, 1e4]),
    ];
    for (regime, turbulent, fractions) in regimes {
        for f in fractions {
            let u = f * u_star;
            let (dp, book) = (
                o.pressure_drop(u, turbulent),
                delta_p_by_the_book(st.params(), u),
            );
            assert!(
                rel(dp, book) < 1e-12,
                "{regime} u = {u}: {dp} vs {book}, bound 1e-12 relative"
            );
        }
    }
}

#[test]
fn hydraulic_force_is_sign_times_area_times_delta_p() {
    let st = strut();
    let p = *st.params();
    let o = st.orifice();
    let a_o = o.area();
    for sdot in [
        -3.0, -0.5, -0.01, -1e-3, -1e-5, 1e-5, 1e-3, 4e-3, 0.006, 0.05, 1.0, 3.0,
    ] {
        let n = if sdot > 0.0 {
            p.orifice_count_compression
        } else {
            p.orifice_count_extension
        } as f64;
        let u = p.area_hydraulic * f64::abs(sdot) / (n * a_o);
        assert!(rel(o.velocity(sdot), u) < 1e-14);
        let turbulent = u > o.switch_velocity();
        let modes = if turbulent { mode_bit(TURBULENT) } else { 0 };
        let fh = st.forces(0.05, sdot, modes).unwrap().hydraulic;
        let book = sdot.signum() * p.area_hydraulic * delta_p_by_the_book(&p, u);
        assert!(rel(fh, book) < 1e-12, "sdot = {sdot}: {fh} vs {book}");
    }
}

#[test]
fn laminar_limit_is_hagen_poiseuille() {
    let st = strut();
    let p = *st.params();
    let o = st.orifice();
    let mu = p.oil_density * p.oil_kinematic_viscosity;
    let slope = 32.0 * mu * p.orifice_length / p.orifice_diameter.powi(2);
    let mut previous = f64::INFINITY;
    for u in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let err = rel(o.pressure_drop(u, false) / u, slope);
        // O(u): the relative error is 1.14 ρ u d²/(32 μ L), proportional to u.
        let expected = 1.14 * p.oil_density * u / slope;
        assert!(rel(err, expected) < 1e-6, "u = {u}: {err} vs {expected}");
        assert!(err < previous / 9.0);
        previous = err;
    }
    assert!(previous < 1e-5);
}

#[test]
fn hydraulic_force_zero_at_rest_and_asymmetric() {
    let st = strut();
    let p = *st.params();
    for modes in [0, mode_bit(TURBULENT)] {
        assert_eq!(st.forces(0.05, 0.0, modes).unwrap().hydraulic, 0.0);
    }
    // Same orifice velocity in both directions ⇒ same Δp ⇒ opposite, equal forces.
    let ratio = p.orifice_count_compression as f64 / p.orifice_count_extension as f64;
    for sdot_c in [1e-4, 3e-3, 0.1, 2.0] {
        let sdot_e = -sdot_c / ratio;
        let o = st.orifice();
        assert!(rel(o.velocity(sdot_e), o.velocity(sdot_c)) < 1e-15);
        let modes = if o.switching(sdot_c) > 0.0 {
            mode_bit(TURBULENT)
        } else {
            0
        };
        let fc = st.forces(0.05, sdot_c, modes).unwrap().hydraulic;
        let fe = st.forces(0.05, sdot_e, modes).unwrap().hydraulic;
        assert!(fc > 0.0 && fe < 0.0);
        assert!(rel(-fe, fc) < 1e-14);
    }
    // At equal stroke rate, extension damps harder: 16× at high speed (u² term), 4× in the
    // laminar limit (linear term).
    let big = 50.0;
    let r_hi = -st
        .forces(0.05, -big, mode_bit(TURBULENT))
        .unwrap()
        .hydraulic
        / st.forces(0.05, big, mode_bit(TURBULENT)).unwrap().hydraulic;
    assert!(r_hi > 15.0 && r_hi < 16.0, "{r_hi}");
    let small = 1e-9;
    let r_lo = -st.forces(0.05, -small, 0).unwrap().hydraulic
        / st.forces(0.05, small, 0).unwrap().hydraulic;
    assert!(rel(r_lo, 4.0) < 1e-5, "{r_lo}");
    // With equal counts the force is odd.
    let sym = Strut::new(&Params {
        orifice_count_extension: 4,
        ..p
    });
    for sdot in [1e-4, 0.01, 1.0] {
        for modes in [0, mode_bit(TURBULENT)] {
            let a = sym.forces(0.05, sdot, modes).unwrap().hydraulic;
            let b = sym.forces(0.05, -sdot, modes).unwrap().hydraulic;
            assert_eq!(a, -b);
        }
    }
}

#[test]
fn switching_function_is_continuous_through_rest() {
    let st = strut();
    let o = st.orifice();
    let u_star = o.switch_velocity();
    assert_eq!(o.switching(0.0), -u_star);
    assert!((o.switching(1e-12) + u_star).abs() < 1e-9);
    assert!((o.switching(-1e-12) + u_star).abs() < 1e-9);
}

#[test]
fn zero_length_orifice_is_always_turbulent() {
    let st = Strut::new(&Params {
        orifice_length: 0.0,
        ..Params::default()
    });
    let o = st.orifice();
    assert!(o.always_turbulent());
    assert_eq!(o.switching(0.0), 1.0);
    let p = st.params();
    for sdot in [-1.0, 0.01, 1.0] {
        let u = o.velocity(sdot);
        let expected = sdot.signum() * p.area_hydraulic * 0.75 * p.oil_density * u * u;
        for modes in [0, mode_bit(TURBULENT)] {
            assert!(rel(st.forces(0.05, sdot, modes).unwrap().hydraulic, expected) < 1e-14);
        }
    }
}
