//! The energy balance of docs/oleostrut.md §7, recomputed by the master from the FMU's outputs
//! through fmi2DoStep, without reading any `energy.*` output.
//!
//! Stored energy: kinetic and gravitational from the positions and velocities, the gas energy
//! from the stroke by the closed form of §4.5 (each polytropic charge on its own), the stops'
//! and the tyre's elastic energy. Dissipation: the specification's force laws at the reported
//! stroke rate (orifice §5.1, friction §5.2, stop dampers §5.3, tyre damper §5.5) times the
//! rates, by trapezoidal quadrature over the communication points. Input work: the attachment's
//! −∫F_s v_A dt with the v_A the master handed over (§6.2), and −F_el·e for each position jump e
//! the master applies at a communication point. A second residual uses the FMU's reported force
//! components instead of the laws: it checks that the reported forces are the ones that move
//! the masses; the first checks that those forces are the specification's.
//!
//! The bound: the quadrature has its own error, which converges with the step. Each balance is
//! computed at h, 2h and 4h, and the residual at h must be explained by that convergence:
//! max |R_h| ≤ c · max |R_2h − R_h| + floor. For a quadrature error of order p,
//! |R_h| = |R_2h − R_h|/(2^p − 1): c = 1 accepts p ≥ 1 (a continuous integrand, the trapezoid
//! rule's p = 2), c = 2 accepts p ≥ 0.58 (an integrand that jumps at an event, whose place in
//! the step differs between the grids). The floor is the integration error at the run's
//! tolerance (§7: below 1e-8 of the reference energy at tolerance 1e-10; these runs use 1e-9,
//! floor 1e-7 of it). The observed order log2(max |R_4h − R_2h| / max |R_2h − R_h|) is printed.
//! A physics error does not converge with the step: the residual it leaves stays while the
//! difference between the grids vanishes (each planted bug gave max |R_h| between 1e2 and
//! 2e4 J against bounds below 3 J).

mod independent;

use independent::*;
use Value::{I, R};

/// Elastic strut force (gas and stops) at stroke s: the part that stores energy.
fn elastic(spec: &Spec, s: f64) -> f64 {
    spec.gas_force(s) + spec.stop_force(s, 0.0)
}

/// Stored mechanical energy (§7): E (standalone) or E_w (attachment).
fn energy(spec: &Spec, x: &Sample, attachment: bool) -> f64 {
    let mut e = 0.5 * spec.m_l * x.v_l * x.v_l
        + spec.m_l * spec.g * x.y_l
        + spec.gas_energy(x.s)
        + spec.stop_energy(x.s)
        + spec.tire_energy(x.delta);
    if !attachment {
        e += 0.5 * spec.m_u * x.v_u * x.v_u + (1.0 - spec.lambda) * spec.m_u * spec.g * x.y_u;
    }
    e
}

/// Dissipated power minus input power at one sample: from the specification's laws, or from
/// the reported force components (`reported`).
fn net_power(spec: &Spec, x: &Sample, reported: bool) -> f64 {
    let delta_dot = x.road_rate - x.v_l;
    let (f_h, f_f, f_stop, f_t) = if reported {
        (x.f_h, x.f_f, x.f_stop, x.f_t)
    } else {
        (
            spec.hydraulic_force(x.sdot),
            spec.friction_force(x.sdot),
            spec.stop_force(x.s, x.sdot),
            spec.tire_force(x.delta, delta_dot),
        )
    };
    let strut_damping = (f_h + f_f + f_stop - spec.stop_force(x.s, 0.0)) * x.sdot;
    // In contact while δ > 0, and at δ = 0 while closing (the touchdown instant of §8.2, where
    // the FMU's contact is on): the force's value just after the sample.
    let contact = x.delta > 0.0 || (x.delta == 0.0 && delta_dot > 0.0);
    let f_t = if reported || !contact || x.delta > 0.0 {
        f_t
    } else {
        (spec.c_t * delta_dot).max(0.0)
    };
    let tire_damping = if contact {
        (f_t - spec.k_t * x.delta) * delta_dot
    } else {
        0.0
    };
    let road = f_t * x.road_rate;
    // The attachment's power on the strut is −F_s v_A (§7), F_s as reported: the master
    // measures it.
    let attachment = -x.f_s * x.v_a;
    strut_damping + tire_damping - road - attachment
}

/// The residual E(t) − E(0) + D − W at the end of every step, for both variants
/// (specification's laws, reported forces).
fn residuals(spec: &Spec, steps: &[Step], attachment: bool) -> Vec<(f64, f64, f64)> {
    let e0 = energy(spec, &steps[0].start, attachment);
    let mut acc = [0.0; 2];
    let mut out = Vec::with_capacity(steps.len());
    for (k, st) in steps.iter().enumerate() {
        let h = st.end.t - st.start.t;
        for (i, reported) in [false, true].into_iter().enumerate() {
            acc[i] += 0.5
                * h
                * (net_power(spec, &st.start, reported) + net_power(spec, &st.end, reported));
        }
        if let Some(next) = steps.get(k + 1) {
            // The position jump the master applies at t_k+1: the FMU's stroke moves by −e.
            // Work done on the strut: −F_el e, F_el at the middle of the jump (the velocity
            // part does no work over no time).
            let e = -(next.start.s - st.end.s);
            let f_el = 0.5 * (elastic(spec, st.end.s) + elastic(spec, next.start.s));
            for a in &mut acc {
                *a += f_el * e;
            }
        }
        let e = energy(spec, &st.end, attachment) - e0;
        out.push((st.end.t, e + acc[0], e + acc[1]));
    }
    out
}

/// Checks the residuals of runs at h, 2h and 4h (each sampled at the 4h points): the largest
/// residual at h must be explained by its convergence, max |R_h| ≤ c · max |R_2h − R_h| + floor.
/// The observed order log2(max |R_4h − R_2h| / max |R_2h − R_h|) is printed as the evidence for c.
fn check_convergence(what: &str, runs: [&[(f64, f64, f64)]; 3], c: f64, floor: f64) {
    let [fine, mid, coarse] = runs;
    assert_eq!(fine.len(), 4 * coarse.len(), "{what}: runs of h and 4h");
    assert_eq!(mid.len(), 2 * coarse.len(), "{what}: runs of 2h and 4h");
    for variant in 0..2 {
        let name = ["specification's force laws", "reported forces"][variant];
        let pick = |r: &(f64, f64, f64)| if variant == 0 { r.1 } else { r.2 };
        let (mut r_h, mut d_fine, mut d_coarse) = (0.0_f64, 0.0_f64, 0.0_f64);
        let mut t_worst = 0.0;
        for (k, rc) in coarse.iter().enumerate() {
            let (rf, rm) = (&fine[4 * k + 3], &mid[2 * k + 1]);
            assert!(
                (rf.0 - rc.0).abs() < 1e-9 && (rm.0 - rc.0).abs() < 1e-9,
                "{what}: sample times {} {} {}",
                rf.0,
                rm.0,
                rc.0
            );
            if pick(rf).abs() > r_h {
                r_h = pick(rf).abs();
                t_worst = rc.0;
            }
            d_fine = d_fine.max((pick(rm) - pick(rf)).abs());
            d_coarse = d_coarse.max((pick(rc) - pick(rm)).abs());
        }
        let bound = c * d_fine + floor;
        eprintln!(
            "{what} ({name}): max |R_h| = {r_h:.3e} J (t = {t_worst:.4} s), max |R_2h − R_h| = {d_fine:.3e} J, \
             max |R_4h − R_2h| = {d_coarse:.3e} J: observed order {:.2}; bound {bound:.3e} J",
            (d_coarse / d_fine).log2()
        );
        assert!(
            r_h <= bound,
            "{what} ({name}): the residual max |R_h| = {r_h:.6e} J (at t = {t_worst:.4} s) is not \
             quadrature error: it exceeds {c}·max |R_2h − R_h| + floor = {c}·{d_fine:.6e} + {floor:.3e} = {bound:.6e} J"
        );
    }
}

/// Residuals of the standalone landing with `settings`, 1.2 s at tolerance 1e-9, checked for
/// convergence over h = 0.1, 0.2, 0.4 ms; returns the finest run's and E_in = ½ M_U v_0².
///
/// The landing's integrand jumps (the tyre force at a re-touchdown, §5.5): c = 2.
fn landing_balance(what: &str, settings: &[(&str, Value)]) -> (Vec<(f64, f64, f64)>, f64) {
    let spec = Spec::with(settings);
    let e_in = 0.5 * spec.m_u * spec.v_0 * spec.v_0;
    let run = |h: f64| {
        let mut f = Fmu::start("landing", Some(1e-9), settings);
        let steps = record(&mut f, h, 1.2, None);
        residuals(&spec, &steps, false)
    };
    let (fine, mid, coarse) = (run(1e-4), run(2e-4), run(4e-4));
    check_convergence(what, [&fine, &mid, &coarse], 2.0, 1e-7 * e_in);
    (fine, e_in)
}

/// The landing of §8.2 (λ = 2/3, standalone): touchdown, first compression, rebound, the wheel
/// hopping off and back (measured order 1.98, max |R_h| = 3e-2 J against a bound of 0.17 J).
#[test]
fn standalone_landing_balance_from_outputs() {
    let (fine, e_in) = landing_balance("standalone landing", &[]);
    // And the balance closes to a small fraction of the touchdown energy (§7 asks 1e-5 of it at
    // tolerance 1e-6 for the model's own balance; measured here 2e-6).
    let worst = fine.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    assert_le(
        "standalone landing: max |E − E(0) + D − W| / E_in at h = 1e-4 s",
        worst / e_in,
        1e-5,
    );
}

/// The landing with non-default parameters (a stiffer polytropic exponent, more friction, two
/// extension orifices instead of one, a softer, more damped tyre, less lift), so that a
/// parameter the balance depends on cannot be ignored by the model (measured order 1.98,
/// max |R_h| = 0.32 J against a bound of 0.85 J).
#[test]
fn standalone_landing_balance_with_other_parameters() {
    landing_balance(
        "landing, other parameters",
        &[
            ("gas.polytropic_exponent", R(1.3)),
            ("friction.force", R(1500.0)),
            ("orifice.count_extension", I(2)),
            ("tire.stiffness", R(8e5)),
            ("tire.damping", R(4000.0)),
            ("lift_fraction", R(0.5)),
        ],
    );
}

/// The attachment drive of §8.5 (static start, y_A = y_U,s + 0.02 sin 4πt), 1.5 s, with held
/// inputs and with input derivatives. The wheel stays on the ground and no stop is touched, so
/// the integrand is continuous (the Merritt switch's jump of 3.4 % of an orifice force below
/// 1 N is far below the floor): c = 1. Reference energy: the drive's work scale M_U g · 0.02 m.
/// Measured: held, order 1.54, max |R_h| = 2.1e-2 J against a bound of 4.8e-2 J; derivatives,
/// order 1.74, 2.9e-4 J against 7.9e-4 J.
#[test]
fn attachment_drive_balance_from_outputs() {
    let tol = 1e-9;
    let settings = [
        ("coupling", I(ATTACHMENT)),
        ("initial.condition", I(STATIC)),
        ("lift_fraction", R(0.0)),
    ];
    let spec = Spec::with(&settings);
    let y_s = -(spec.m_u + spec.m_l) * spec.g / spec.k_t - spec.static_stroke();
    let w = 4.0 * std::f64::consts::PI;
    let drive = move |t: f64| {
        (
            y_s + 0.02 * (w * t).sin(),
            0.02 * w * (w * t).cos(),
            -0.02 * w * w * (w * t).sin(),
        )
    };
    let scale = spec.m_u * spec.g * 0.02;
    for mode in [Inputs::Held, Inputs::Derivatives] {
        let run = |h: f64| {
            let mut all = settings.to_vec();
            all.push(("attachment.position", R(y_s)));
            all.push(("attachment.velocity", R(drive(0.0).1)));
            let mut f = Fmu::start("drive", Some(tol), &all);
            let steps = record(&mut f, h, 1.5, Some((&drive, mode)));
            residuals(&spec, &steps, true)
        };
        let (fine, mid, coarse) = (run(2.5e-4), run(5e-4), run(1e-3));
        check_convergence(
            &format!("attachment drive, {mode:?} inputs"),
            [&fine, &mid, &coarse],
            1.0,
            1e-7 * scale,
        );
    }
}
