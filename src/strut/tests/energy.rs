//! The energy bookkeeping of docs/oleostrut.md §7, instantaneously: along the derivative,
//! dE/dt = −(D_h' + D_f' + D_t' + D_e') + W_r' (+ W_A'), for random states in every mode.

use super::{single_stage, Rng};
use crate::solver::{modes_from_signs, HybridSystem};
use crate::strut::dynamics::*;
use crate::strut::params::{Coupling, Params};
use crate::strut::physics::Strut;

struct Sample {
    x: [f64; N_STATES],
    track: InputTrack,
    lift: f64,
}

fn sample(st: &Strut, rng: &mut Rng) -> Sample {
    let p = st.params();
    let s_max = p.stroke_max;
    let r = rng.uniform();
    let s = if r < 0.15 {
        rng.range(-3e-3, 0.0)
    } else if r < 0.3 {
        rng.range(s_max, s_max + 3e-3)
    } else {
        rng.range(0.0, s_max)
    };
    let sdot = rng.signed_log(1e-5, 4.0);
    let delta = rng.range(-0.02, 0.06);
    let v_l = rng.range(-4.0, 4.0);
    let road_rate = rng.range(-2.0, 2.0);
    let t0 = 0.3;
    let mut x = [0.0; N_STATES];
    for q in [D_H, D_F, D_T, D_E, W_R, W_A] {
        x[q] = rng.range(-100.0, 100.0);
    }
    x[V_L] = v_l;
    let (y_a, v_a);
    if st.params().coupling == Coupling::Attachment {
        y_a = rng.range(-0.3, 0.3);
        v_a = v_l - sdot;
        x[Y_L] = y_a + s;
        x[Y_U] = 0.0;
        x[V_U] = 0.0;
    } else {
        x[Y_L] = rng.range(-0.1, 0.1);
        x[Y_U] = x[Y_L] - s;
        x[V_U] = v_l - sdot;
        y_a = 0.0;
        v_a = 0.0;
    }
    // Inputs moving consistently: d(height)/dt = rate, d(position)/dt = velocity.
    let at_t0 = Inputs {
        road_height: x[Y_L] + delta,
        road_rate,
        attachment_position: y_a,
        attachment_velocity: v_a,
    };
    let slope = Inputs {
        road_height: road_rate,
        road_rate: 0.0,
        attachment_position: v_a,
        attachment_velocity: 0.0,
    };
    Sample {
        x,
        track: InputTrack {
            t0,
            at_t0,
            slope,
            curvature: Inputs::default(),
        },
        lift: rng.range(0.0, 1.0),
    }
}

fn modes_at(sys: &StrutSystem, t: f64, x: &[f64; N_STATES]) -> u32 {
    let mut g = [0.0; N_EVENTS];
    sys.switching(t, x, &mut g);
    modes_from_signs(&g)
}

fn check_identity(params: Params, seed: u64) {
    let st = Strut::new(&params);
    let attachment = params.coupling == Coupling::Attachment;
    let mut rng = Rng::new(seed);
    let mut seen_on = [0usize; N_EVENTS];
    let mut seen_off = [0usize; N_EVENTS];
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    while checked < 20_000 {
        let smp = sample(&st, &mut rng);
        let sys = StrutSystem::new(&st, smp.lift, smp.track);
        let t = smp.track.t0;
        let x = smp.x;
        let modes = modes_at(&sys, t, &x);
        let mut dx = [0.0; N_STATES];
        sys.derivative(t, &x, modes, &mut dx).unwrap();
        // Finite difference of E along (t, x) + ε (1, ẋ); skip samples whose line crosses a
        // switching surface (E has kinks there).
        let eps = 1e-6;
        let plus: [f64; N_STATES] = std::array::from_fn(|i| x[i] + eps * dx[i]);
        let minus: [f64; N_STATES] = std::array::from_fn(|i| x[i] - eps * dx[i]);
        if modes_at(&sys, t + eps, &plus) != modes || modes_at(&sys, t - eps, &minus) != modes {
            continue;
        }
        let de_dt = (sys.mechanical_energy(t + eps, &plus)
            - sys.mechanical_energy(t - eps, &minus))
            / (2.0 * eps);
        let d_balance: f64 = StrutSystem::dissipated_minus_work(&dx);
        // Scale: the sum of the magnitudes of all power flows.
        let out = sys.outputs(t, &x, modes);
        let p = st.params();
        let g = p.gravity;
        let mut scale = (p.lower_mass * x[V_L] * dx[V_L]).abs()
            + (p.lower_mass * g * x[V_L]).abs()
            + (out.gas_force * out.stroke_rate).abs()
            + (p.stop_stiffness * out.stroke.min(0.0) * out.stroke_rate).abs()
            + (p.stop_stiffness * (out.stroke - p.stroke_max).max(0.0) * out.stroke_rate).abs()
            + (p.tire_stiffness
                * out.tire_deflection.max(0.0)
                * (smp.track.at_t0.road_rate - x[V_L]))
                .abs();
        if !attachment {
            scale += (p.upper_mass * x[V_U] * dx[V_U]).abs()
                + ((1.0 - smp.lift) * p.upper_mass * g * x[V_U]).abs();
        }
        for q in [D_H, D_F, D_T, D_E, W_R, W_A] {
            scale += dx[q].abs();
        }
        let residual = (de_dt + d_balance).abs() / scale;
        assert!(
            residual < 1e-6,
            "modes {modes:05b}: dE/dt {de_dt} vs {} (scale {scale})",
            -d_balance
        );
        worst = worst.max(residual);
        // The dissipations are non-negative.
        for q in [D_H, D_F, D_T, D_E] {
            assert!(dx[q] >= -1e-12 * scale, "D' {q} = {}", dx[q]);
        }
        if attachment {
            assert_eq!((dx[Y_U], dx[V_U]), (0.0, 0.0));
            assert!(
                (dx[W_A] + out.strut_force * smp.track.at_t0.attachment_velocity).abs()
                    <= 1e-12 * scale
            );
        } else {
            assert_eq!(dx[W_A], 0.0);
        }
        for i in 0..N_EVENTS {
            if modes & mode_bit(i) != 0 {
                seen_on[i] += 1;
            } else {
                seen_off[i] += 1;
            }
        }
        checked += 1;
    }
    // Every mode bit was exercised both ways (the single stage never is in stage 2).
    for i in 0..N_EVENTS {
        if i == STAGE2 && !st.gas().is_double() {
            assert_eq!(seen_on[i], 0);
            continue;
        }
        assert!(
            seen_on[i] > 100 && seen_off[i] > 100,
            "bit {i}: on {} off {}",
            seen_on[i],
            seen_off[i]
        );
    }
    assert!(worst < 1e-6, "worst {worst}");
}

#[test]
fn energy_rate_identity_standalone() {
    check_identity(Params::default(), 1);
    check_identity(single_stage(), 2);
    check_identity(
        Params {
            polytropic_exponent: 1.0,
            ..Params::default()
        },
        3,
    );
}

#[test]
fn energy_rate_identity_attachment() {
    check_identity(
        Params {
            coupling: Coupling::Attachment,
            ..Params::default()
        },
        4,
    );
    check_identity(
        Params {
            coupling: Coupling::Attachment,
            ..single_stage()
        },
        5,
    );
}

#[test]
fn balance_helper_sums_the_quadratures() {
    let mut x = [0.0; N_STATES];
    x[D_H] = 1.0;
    x[D_F] = 2.0;
    x[D_T] = 4.0;
    x[D_E] = 8.0;
    x[W_R] = 16.0;
    x[W_A] = 32.0;
    x[Y_U] = 1e3;
    x[V_L] = 1e3;
    assert_eq!(
        StrutSystem::dissipated_minus_work(&x),
        1.0 + 2.0 + 4.0 + 8.0 - 16.0 - 32.0
    );
}
