//! End stops (Hunt–Crossley, docs/oleostrut.md §5.3), friction (§5.2) and tyre (§5.5).

use super::{rel, Rng};
use crate::strut::dynamics::{mode_bit, BOTTOMING, STAGE2, TOP_OUT};
use crate::strut::params::Params;
use crate::strut::physics::Strut;

fn strut() -> Strut {
    Strut::new(&Params::default())
}

#[test]
fn stops_are_continuous_at_contact() {
    let st = strut();
    let stops = st.stops();
    let s_max = st.params().stroke_max;
    for sdot in [-3.0, -0.1, 0.0, 0.1, 3.0] {
        assert_eq!(stops.top_out(0.0, sdot), 0.0);
        assert_eq!(stops.bottoming(s_max, sdot), 0.0);
        // Penetration ε gives a force O(ε) (no jump of d_e ṡ at contact).
        let eps = 1e-12;
        assert!(stops.top_out(-eps, sdot).abs() <= eps * (1e8 + 5e8 * sdot.abs()) * (1.0 + 1e-12));
        assert!(
            stops.bottoming(s_max + eps, sdot).abs()
                <= eps * (1e8 + 5e8 * sdot.abs()) * (1.0 + 1e-9)
        );
    }
    // Static values are k_e δ.
    assert!(rel(stops.top_out(-1e-3, 0.0), -1e5) < 1e-12);
    assert!(rel(stops.bottoming(s_max + 1e-3, 0.0), 1e5) < 1e-9);
}

#[test]
fn stops_never_pull() {
    let st = strut();
    let stops = st.stops();
    let s_max = st.params().stroke_max;
    let (k_e, d_e) = (st.params().stop_stiffness, st.params().stop_damping);
    let mut rng = Rng::new(7);
    for _ in 0..10_000 {
        let d = rng.range(0.0, 0.01);
        let sdot = rng.range(-5.0, 5.0);
        let top = stops.top_out(-d, sdot);
        let bottom = stops.bottoming(s_max + d, sdot);
        assert!(top <= 0.0 && bottom >= 0.0);
        assert_eq!(top, -(d * (k_e - d_e * sdot)).max(0.0));
        assert_eq!(bottom, ((s_max + d - s_max) * (k_e + d_e * sdot)).max(0.0));
    }
    // Separating faster than k_e/d_e: the damper would pull, the clip holds it at zero.
    assert_eq!(stops.top_out(-1e-3, 1.0), 0.0);
    assert_eq!(stops.bottoming(s_max + 1e-3, -1.0), 0.0);
    // Through `forces` with the mode bits.
    let f = st.forces(-1e-3, 1.0, mode_bit(TOP_OUT)).unwrap();
    assert_eq!(f.stop, 0.0);
    let f = st.forces(-1e-3, -0.1, mode_bit(TOP_OUT)).unwrap();
    assert!(rel(f.stop, -1e-3 * (k_e + d_e * 0.1)) < 1e-12);
    let f = st
        .forces(s_max + 1e-3, 0.1, mode_bit(BOTTOMING) | mode_bit(STAGE2))
        .unwrap();
    assert!(rel(f.stop, 1e-3 * (k_e + d_e * 0.1)) < 1e-9);
    // Held past the contact surface, the clamped penetration gives the true force, 0 (the
    // unclamped formula would pull at −s (k_e − d_e ṡ) < 0 when leaving the stop fast).
    assert_eq!(stops.top_out(1e-4, 3.0), 0.0);
    assert_eq!(stops.bottoming(s_max - 1e-4, -3.0), 0.0);
    assert_eq!(st.forces(1e-4, 3.0, mode_bit(TOP_OUT)).unwrap().stop, 0.0);
    // Without the mode bits no stop force.
    assert_eq!(st.forces(-1e-3, 0.0, 0).unwrap().stop, 0.0);
}

#[test]
fn stop_energy_is_consistent() {
    let st = strut();
    let stops = st.stops();
    let s_max = st.params().stroke_max;
    // ½ k_e δ² is the potential of the elastic part.
    for s in [-2e-3, -1e-4, 0.1, s_max + 1e-4, s_max + 2e-3] {
        let h = 1e-7;
        let fd = (stops.energy(s + h) - stops.energy(s - h)) / (2.0 * h);
        let el = stops.elastic(s);
        assert!(
            (fd - el).abs() <= 1e-6 * el.abs().max(1.0),
            "s = {s}: {fd} vs {el}"
        );
    }
    assert_eq!(stops.energy(0.1), 0.0);
    assert!(rel(stops.energy(-1e-3), 0.5 * 1e8 * 1e-6) < 1e-12);
    // What is not stored is dissipated: (F − k_e δ-part) ṡ ≥ 0 on both stops.
    let mut rng = Rng::new(11);
    for _ in 0..10_000 {
        let d = rng.range(0.0, 0.01);
        let sdot = rng.range(-5.0, 5.0);
        let s = -d;
        assert!((stops.top_out(s, sdot) - stops.elastic(s)) * sdot >= 0.0);
        let s = s_max + d;
        assert!((stops.bottoming(s, sdot) - stops.elastic(s)) * sdot >= -1e-9);
    }
}

#[test]
fn friction_is_a_smoothed_coulomb_force() {
    let st = strut();
    let p = st.params();
    assert_eq!(st.forces(0.05, 0.0, 0).unwrap().friction, 0.0);
    assert!(rel(st.forces(0.05, 1.0, 0).unwrap().friction, p.friction_force) < 1e-12);
    assert!(
        rel(
            st.forces(0.05, -1.0, 0).unwrap().friction,
            -p.friction_force
        ) < 1e-12
    );
    let f = st
        .forces(0.05, p.friction_velocity_scale, 0)
        .unwrap()
        .friction;
    assert!(rel(f, p.friction_force * 1f64.tanh()) < 1e-14);
}

#[test]
fn total_is_the_sum_of_the_parts() {
    let st = strut();
    let mut rng = Rng::new(3);
    for _ in 0..1000 {
        let s = rng.range(-0.01, 0.31);
        let sdot = rng.signed_log(1e-5, 5.0);
        // Random bits, except that the stage-1 law has no gas left beyond V_10/A_a.
        let mut modes = (rng.uniform() * 32.0) as u32;
        if st.gas().stage2_at(s) {
            modes |= mode_bit(STAGE2);
        }
        let f = st.forces(s, sdot, modes).unwrap();
        assert_eq!(f.total, f.gas + f.hydraulic + f.friction + f.stop);
    }
}

#[test]
fn tire_never_pulls_and_is_zero_out_of_contact() {
    let st = strut();
    let (k_t, c_t) = (st.params().tire_stiffness, st.params().tire_damping);
    let mut rng = Rng::new(5);
    for _ in 0..10_000 {
        let delta = rng.range(-0.05, 0.05);
        let rate = rng.range(-5.0, 5.0);
        assert_eq!(st.tire_force(delta, rate, false), 0.0);
        let f = st.tire_force(delta, rate, true);
        assert!(f >= 0.0);
        assert_eq!(f, (k_t * delta + c_t * rate).max(0.0));
        // The damper's work is dissipative (§7, D_t' ≥ 0) when the tyre is in contact.
        if delta > 0.0 {
            assert!((f - k_t * delta) * rate >= 0.0);
        }
    }
    // Unloading faster than k_t δ / c_t: clipped, the tyre does not pull the wheel down.
    assert_eq!(st.tire_force(0.001, -2.0, true), 0.0);
    // Touchdown: the force jumps from 0 to c_t δ̇.
    assert_eq!(st.tire_force(0.0, 3.05, true), c_t * 3.05);
    assert!(rel(st.tire().energy(0.01), 0.5 * k_t * 1e-4) < 1e-14);
    assert_eq!(st.tire().energy(-0.01), 0.0);
}
