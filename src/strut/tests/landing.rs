//! End-to-end sanity with the integrator: the default landing (docs/oleostrut.md §8.2), a bump (§8.3),
//! the energy balance of §7, and the attachment consistency of §8.6.

use super::single_stage;
use crate::solver::{Integrator, Tolerances};
use crate::strut::dynamics::*;
use crate::strut::initial::initial_state;
use crate::strut::params::{Coupling, InitialCondition, Params};
use crate::strut::physics::Strut;

type Road = fn(f64) -> (f64, f64);

fn flat(_t: f64) -> (f64, f64) {
    (0.0, 0.0)
}

/// MIL-A-8863C 1-cosine bump, semi-prepared (H = 53.2 mm), V = 3 m/s, t_0 = 0.2 s.
fn bump(t: f64) -> (f64, f64) {
    let (h, l, v, t0) = (0.0532, 0.6096, 3.0, 0.2);
    if t < t0 || t > t0 + l / v {
        (0.0, 0.0)
    } else {
        let w = 2.0 * std::f64::consts::PI * v / l;
        (
            0.5 * h * (1.0 - (w * (t - t0)).cos()),
            0.5 * h * w * (w * (t - t0)).sin(),
        )
    }
}

/// (t, y_U, v_U, F_s, a_U).
type Sample = (f64, f64, f64, f64, f64);

struct Run {
    peak_stroke: f64,
    peak_force: f64,
    /// max |E(t) − E(0) + D − W| / (½ M_U v_0²) over the communication points.
    balance: f64,
    /// At every communication point.
    trace: Vec<Sample>,
}

/// Integrates in communication steps of `h`. The road is interpolated linearly between the
/// communication points, its rate the constant slope of each piece (continuous and
/// consistent, so the energy balance is exact up to integration error). The attachment is
/// driven as an FMI master holding its inputs does (§6.2): y_A = y_A,k + v_A,k (t − t_k).
fn run(
    p: Params,
    lift: f64,
    rtol: f64,
    t_end: f64,
    h: f64,
    road: Road,
    drive: Option<&[Sample]>,
) -> Run {
    p.validate().unwrap();
    let st = Strut::new(&p);
    let track_at = |t: f64, k: usize| -> InputTrack {
        let z = road(t).0;
        let zd = (road(t + h).0 - z) / h;
        let (y_a, v_a, a_a) = match drive {
            Some(d) => (d[k].1, d[k].2, d[k].4),
            None => (0.0, 0.0, 0.0),
        };
        InputTrack {
            t0: t,
            at_t0: Inputs {
                road_height: z,
                road_rate: zd,
                attachment_position: y_a,
                attachment_velocity: v_a,
            },
            slope: Inputs {
                road_height: zd,
                road_rate: 0.0,
                attachment_position: v_a,
                attachment_velocity: a_a,
            },
            curvature: Inputs {
                attachment_position: a_a,
                ..Inputs::default()
            },
        }
    };
    let mut sys = StrutSystem::new(&st, lift, track_at(0.0, 0));
    let mut x = initial_state(&st, lift, &sys.inputs.at(0.0)).unwrap();
    let tol = Tolerances {
        relative: rtol,
        absolute: sys.absolute_tolerances(rtol),
        max_step: 0.0,
        max_evaluations: u64::MAX,
    };
    let mut integ = Integrator::<N_STATES, N_EVENTS>::new();
    let mut t = 0.0;
    let mut modes = Integrator::<N_STATES, N_EVENTS>::restart_modes(&sys, t, &x);
    let e0 = sys.mechanical_energy(0.0, &x);
    let e_in = 0.5 * p.upper_mass * p.sink_speed * p.sink_speed;
    let steps = (t_end / h).round() as usize;
    let mut out = Run {
        peak_stroke: f64::NEG_INFINITY,
        peak_force: f64::NEG_INFINITY,
        balance: 0.0,
        trace: Vec::new(),
    };
    for k in 0..=steps {
        let o = sys.outputs(t, &x, modes);
        out.peak_stroke = out.peak_stroke.max(o.stroke);
        out.peak_force = out.peak_force.max(o.strut_force);
        let residual = sys.mechanical_energy(t, &x) - e0 + StrutSystem::dissipated_minus_work(&x);
        out.balance = out.balance.max(residual.abs() / e_in);
        out.trace.push((
            t,
            o.upper_position,
            o.upper_velocity,
            o.strut_force,
            o.upper_acceleration,
        ));
        if k == steps {
            break;
        }
        let t_next = (k + 1) as f64 * h;
        integ
            .advance(&sys, &tol, &mut t, &mut x, &mut modes, t_next, &mut |_| {})
            .unwrap();
        assert_eq!(t, t_next);
        // New communication step: new input track, restart modes (the inputs may jump in rate).
        sys.inputs = track_at(t, k + 1);
        integ.invalidate();
        modes = Integrator::<N_STATES, N_EVENTS>::restart_modes(&sys, t, &x);
    }
    out
}

#[test]
fn default_landing_peak_stroke_and_energy_balance() {
    for base in [Params::default(), single_stage()] {
        let r = run(base, 2.0 / 3.0, 1e-6, 1.5, 1e-3, flat, None);
        eprintln!(
            "landing: peak stroke {:.4} m, peak force {:.1} kN, balance {:.2e}",
            r.peak_stroke,
            r.peak_force / 1e3,
            r.balance
        );
        assert!(
            r.peak_stroke > 0.1 && r.peak_stroke < 0.3,
            "peak stroke {}",
            r.peak_stroke
        );
        assert!(r.peak_force > base.upper_mass * base.gravity);
        assert!(
            r.balance < 1e-5,
            "energy balance {:e} of the touchdown kinetic energy",
            r.balance
        );
    }
}

#[test]
fn energy_balance_tightens_with_the_tolerance() {
    let loose = run(Params::default(), 2.0 / 3.0, 1e-6, 1.5, 1e-3, flat, None);
    let tight = run(Params::default(), 2.0 / 3.0, 1e-10, 1.5, 1e-3, flat, None);
    eprintln!(
        "landing balance: {:.2e} at 1e-6, {:.2e} at 1e-10",
        loose.balance, tight.balance
    );
    assert!(
        tight.balance < 1e-8,
        "landing at 1e-10: {:e}",
        tight.balance
    );
    assert!(tight.balance < loose.balance);
    let p = Params {
        initial_condition: InitialCondition::Static,
        ..Params::default()
    };
    let loose = run(p, 0.0, 1e-6, 3.0, 1e-3, bump, None);
    let tight = run(p, 0.0, 1e-10, 3.0, 1e-3, bump, None);
    eprintln!(
        "bump balance: {:.2e} at 1e-6, {:.2e} at 1e-10",
        loose.balance, tight.balance
    );
    assert!(loose.balance < 1e-5, "bump at 1e-6: {:e}", loose.balance);
    assert!(tight.balance < 1e-8, "bump at 1e-10: {:e}", tight.balance);
    assert!(loose.peak_force > p.upper_mass * p.gravity * 1.1);
}

#[test]
fn attachment_reproduces_the_standalone_force() {
    // §8.6 with a dense drive: the standalone y_U, v_U and its acceleration (what
    // fmi2SetRealInputDerivatives gives) at 0.1 ms, extrapolated linearly per step.
    let h = 1e-4;
    let stand = run(Params::default(), 2.0 / 3.0, 1e-10, 0.3, h, flat, None);
    let p = Params {
        coupling: Coupling::Attachment,
        ..Params::default()
    };
    let att = run(p, 2.0 / 3.0, 1e-10, 0.3, h, flat, Some(&stand.trace));
    let worst = stand
        .trace
        .iter()
        .zip(&att.trace)
        .map(|(a, b)| (a.3 - b.3).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "attachment vs standalone: max |dF| / F_pk = {:.2e}",
        worst / stand.peak_force
    );
    assert!(
        worst < 1e-4 * stand.peak_force,
        "max |dF| / F_pk = {:e}",
        worst / stand.peak_force
    );
}
