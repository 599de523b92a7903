//! The attachment coupling (docs/oleostrut.md §6.2) through the FMU's own input handling: the
//! master sets attachment.position and attachment.velocity at every communication point (and,
//! where said, fmi2SetRealInputDerivatives), and the FMU extrapolates them over the step.
//!
//! * the extrapolation itself, read back from the echoed upper.position/velocity (§12);
//! * a drive that is linear in time, which held inputs reproduce exactly at any step size;
//! * the attachment drive of §8.5 and its convergence in the macro step;
//! * the replay of §8.6: a standalone landing's upper-mass trajectory drives an attachment
//!   instance, whose strut force must follow the standalone one at every communication point,
//!   converging at the order the input extrapolation predicts.

mod independent;

use independent::*;
use Value::{I, R};

const TOL: f64 = 1e-9;

fn attachment_static<'a>(extra: &[(&'a str, Value)]) -> (Vec<(&'a str, Value)>, Spec, f64) {
    let mut all: Vec<(&'a str, Value)> = vec![
        ("coupling", I(ATTACHMENT)),
        ("initial.condition", I(STATIC)),
        // No effect in attachment mode (§6.2); zero so that Spec's static stroke is §8.1's.
        ("lift_fraction", R(0.0)),
    ];
    all.extend(extra.iter().copied());
    let spec = Spec::with(&all);
    // y_U,s of §8.1: y_L = −δ_s, y_U = y_L − s_s.
    let y_s = -(spec.m_u + spec.m_l) * spec.g / spec.k_t - spec.static_stroke();
    (all, spec, y_s)
}

/// §6.2: over a step the FMU uses y_A(t) = y_A,k + v_A,k (t − t_k), v_A = v_A,k; with the
/// velocity's derivative a it uses v_A,k + a (t − t_k) and the position's integral of that. The
/// upper.position/velocity outputs echo y_A, v_A (§12); read at the end of the step, before
/// the master sets new values, they show the extrapolation. The stroke is y_L − y_A.
#[test]
fn attachment_inputs_are_extrapolated_with_their_velocity() {
    let (mut all, _, y_s) = attachment_static(&[]);
    all.push(("attachment.position", R(y_s)));
    let mut f = Fmu::start("extrapolate", Some(TOL), &all);
    let h = 2e-3;
    for (k, (v, a)) in [
        (0.3, None),
        (-0.2, None),
        (0.1, Some(4.0)),
        (0.0, Some(-3.0)),
    ]
    .into_iter()
    .enumerate()
    {
        let y = y_s + 0.001 * k as f64;
        f.set_many(&["attachment.position", "attachment.velocity"], &[y, v]);
        if let Some(a) = a {
            f.set_derivative("attachment.velocity", a);
        }
        f.step(h);
        let a = a.unwrap_or(0.0);
        let got = f.get_many(&[
            "upper.position",
            "upper.velocity",
            "strut.stroke",
            "lower.position",
        ]);
        let case = format!("step {k}: y_A = {y}, v_A = {v}, dv_A/dt = {a}, h = {h}");
        assert_close(
            &format!("{case}: upper.position at the end of the step"),
            got[0],
            y + v * h + 0.5 * a * h * h,
            1e-15,
            1e-14,
        );
        assert_close(
            &format!("{case}: upper.velocity at the end of the step"),
            got[1],
            v + a * h,
            1e-15,
            1e-14,
        );
        assert_close(
            &format!("{case}: strut.stroke = lower.position − y_A(t_k + h)"),
            got[2],
            got[3] - (y + v * h + 0.5 * a * h * h),
            1e-15,
            1e-12,
        );
    }
}

/// strut.force at every communication point of an attachment run driven by `drive`.
fn driven(
    all: &[(&str, Value)],
    h: f64,
    t_end: f64,
    drive: Drive,
    mode: Inputs,
) -> Vec<(f64, f64)> {
    let (y0, v0, _) = drive(0.0);
    let mut settings = all.to_vec();
    settings.push(("attachment.position", R(y0)));
    settings.push(("attachment.velocity", R(v0)));
    let mut f = Fmu::start("driven", Some(TOL), &settings);
    record(&mut f, h, t_end, Some((drive, mode)))
        .iter()
        .map(|s| (s.end.t, s.end.f_s))
        .collect()
}

/// Largest |a − b| over the times of `coarse` (a sub-grid of `fine`).
fn max_difference(coarse: &[(f64, f64)], fine: &[(f64, f64)]) -> f64 {
    let ratio = fine.len() / coarse.len();
    assert_eq!(ratio * coarse.len(), fine.len(), "grids do not nest");
    coarse
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let f = fine[(k + 1) * ratio - 1];
            assert!((f.0 - c.0).abs() < 1e-9, "times {} {}", f.0, c.0);
            (c.1 - f.1).abs()
        })
        .fold(0.0, f64::max)
}

/// A linear drive, y_A = y_s − 0.05 t (compressing at 5 cm/s), is exactly what held inputs
/// extrapolate: the result must not depend on the communication step beyond the integration
/// tolerance. Bound: 1e-6 of the force (the tolerance test measures ~1e-7 of F_pk at 1e-8, so
/// ~1e-8 here at 1e-9, plus the stage-2 event the drive crosses); a position held over the step
/// instead of extrapolated would lag by 5 cm/s · h, ~190 N at h = 10 ms.
#[test]
fn linear_drive_is_exact_for_any_step() {
    let (all, spec, y_s) = attachment_static(&[]);
    let drive = move |t: f64| (y_s - 0.05 * t, -0.05, 0.0);
    let fine = driven(&all, 1e-4, 0.6, &drive, Inputs::Held);
    let coarse = driven(&all, 1e-2, 0.6, &drive, Inputs::Held);
    let scale = spec.m_u * spec.g;
    assert_le(
        "linear drive: max |F_s(h = 10 ms) − F_s(h = 0.1 ms)| / (M_U g)",
        max_difference(&coarse, &fine) / scale,
        1e-6,
    );
}

/// The attachment drive of §8.5: from the static equilibrium, y_A = y_U,s + 0.02 sin 4πt, 3 s.
/// The start is the static state (stroke s_s, strut force M_U g); then the force at every
/// communication point converges in the macro step h to a reference (h = 1/64 ms with
/// derivatives): at order 1 with held inputs (the velocity is off by a_A (t − t_k) inside a
/// step, the position by ½ a_A (t − t_k)²) and order 2 with the velocity's derivative (off by
/// ½ j_A (t − t_k)²). The order is reached once the velocity error is small against the
/// friction's velocity scale v_f = 1 mm/s (F_f = F_c tanh(ṡ/v_f) has the gain F_c/v_f =
/// 3e5 N s/m at a reversal): a_A h ≪ v_f, h ≪ 3e-4 s. Measured (held): orders 0.66, 0.77, 0.92
/// from h = 0.5 ms down; (derivatives) 1.48, 1.75, 1.93. Accepted: within ±0.5 of the
/// expected order at h ≤ 0.25 ms, and with derivatives the error at the finest step below
/// 1e-5 of M_U g (measured 5.7e-7; §8.6 asks for "well under 1e-4").
#[test]
fn attachment_drive_of_the_specification() {
    let (all, spec, y_s) = attachment_static(&[]);
    let w = 4.0 * std::f64::consts::PI;
    let drive = move |t: f64| {
        (
            y_s + 0.02 * (w * t).sin(),
            0.02 * w * (w * t).cos(),
            -0.02 * w * w * (w * t).sin(),
        )
    };
    {
        let mut settings = all.clone();
        settings.push(("attachment.position", R(y_s)));
        let f = Fmu::start("static", Some(TOL), &settings);
        let s_s = spec.static_stroke();
        assert_close(
            "§8.5 start: strut.stroke = s_s",
            f.get("strut.stroke"),
            s_s,
            1e-12,
            1e-9,
        );
        assert_close(
            "§8.5 start: strut.force = M_U g",
            f.get("strut.force"),
            spec.m_u * spec.g,
            1e-6,
            1e-9,
        );
    }
    let t_end = 3.0;
    let reference = driven(&all, 1.5625e-5, t_end, &drive, Inputs::Derivatives);
    let scale = spec.m_u * spec.g;
    for (mode, order) in [(Inputs::Held, 1.0), (Inputs::Derivatives, 2.0)] {
        let steps = [2.5e-4, 1.25e-4, 6.25e-5];
        let errors: Vec<f64> = steps
            .iter()
            .map(|&h| max_difference(&driven(&all, h, t_end, &drive, mode), &reference) / scale)
            .collect();
        for (h, e) in steps.iter().zip(&errors) {
            eprintln!("§8.5 drive, {mode:?} inputs, h = {h:e}: max |ΔF_s| / (M_U g) = {e:.3e}");
        }
        for k in 0..steps.len() - 1 {
            assert_between(
                &format!(
                    "§8.5 drive, {mode:?} inputs: observed order between h = {:e} and {:e} (expected {order})",
                    steps[k],
                    steps[k + 1]
                ),
                (errors[k] / errors[k + 1]).log2(),
                order - 0.5,
                order + 0.5,
            );
        }
        if mode == Inputs::Derivatives {
            assert_le(
                "§8.5 drive, derivatives, h = 6.25e-5 s: max |ΔF_s| / (M_U g)",
                errors[2],
                1e-5,
            );
        }
    }
}

/// One standalone landing sample: time, y_U, v_U, ÿ_U, F_s.
type Track = Vec<(f64, f64, f64, f64, f64)>;

fn standalone_landing(settings: &[(&str, Value)], h: f64, t_end: f64) -> Track {
    let mut f = Fmu::start("standalone", Some(TOL), settings);
    let names = [
        "upper.position",
        "upper.velocity",
        "upper.acceleration",
        "strut.force",
    ];
    let mut out = Vec::new();
    let v = f.get_many(&names);
    out.push((0.0, v[0], v[1], v[2], v[3]));
    while f.t < t_end - 1e-12 {
        f.step(h);
        let v = f.get_many(&names);
        out.push((f.t, v[0], v[1], v[2], v[3]));
    }
    out
}

/// The attachment instance driven with the track sampled every `every` points: returns
/// F_s and the standalone F_s at each of its communication points.
fn replay(
    extra: &[(&str, Value)],
    track: &Track,
    every: usize,
    mode: Inputs,
) -> Vec<(f64, f64, f64)> {
    let (t0, y0, v0, _, _) = track[0];
    assert_eq!(t0, 0.0);
    let mut settings = vec![
        ("coupling", I(ATTACHMENT)),
        ("initial.condition", I(TOUCHDOWN)),
        ("attachment.position", R(y0)),
        ("attachment.velocity", R(v0)),
    ];
    settings.extend(extra.iter().copied());
    let mut f = Fmu::start("replay", Some(TOL), &settings);
    let mut out = Vec::new();
    let mut k = 0;
    while k + every < track.len() {
        let (_, y, v, a, _) = track[k];
        f.set_many(&["attachment.position", "attachment.velocity"], &[y, v]);
        if mode == Inputs::Derivatives {
            f.set_derivative("attachment.velocity", a);
        }
        let h = track[k + every].0 - track[k].0;
        f.step(h);
        k += every;
        out.push((f.t, f.get("strut.force"), track[k].4));
    }
    out
}

/// §8.6: the attachment mode driven with the standalone landing's y_U, v_U (and ÿ_U as the
/// velocity's derivative) reproduces the standalone strut force at every communication point
/// of the first 0.6 s (touchdown, compression, break-over, peak, rebound, lift-off), with an
/// error that converges in the macro step h.
///
/// With derivatives (defaults): the velocity is off by ½ j (t − t_k)² inside a step, order 2
/// where ÿ_U is smooth, but ÿ_U jumps at the events of the landing (touchdown, the top-out stop,
/// Merritt's switch), where one step is off by Δÿ_U·h, order 1. Measured orders 1.36, 1.60,
/// 1.66, 1.60 from h = 2 ms to 0.125 ms; accepted [1.2, 2.5] at each halving, and the error at
/// h = 0.125 ms below 1e-4 of F_pk (§8.6; measured 2.0e-5).
///
/// With held inputs the velocity is off by ÿ_U (t − t_k), up to 27 m/s² · h: against the
/// default friction scale v_f = 1 mm/s that is in the asymptotic regime only for h ≪ 40 µs
/// (the error sits at the friction's swing 2F_c for larger steps). So the held replay runs with
/// v_f = 50 mm/s in both instances: order 1 expected, [0.5, 1.5] accepted (measured 0.91,
/// 0.96 from h = 0.5 ms to 0.125 ms).
#[test]
fn attachment_replays_the_standalone_landing() {
    let base = 1.25e-4;
    for (mode, order, settings, everies) in [
        (Inputs::Derivatives, (1.2, 2.5), vec![], vec![8, 4, 2, 1]),
        (
            Inputs::Held,
            (0.5, 1.5),
            vec![("friction.velocity_scale", R(0.05))],
            vec![4, 2, 1],
        ),
    ] {
        let track = standalone_landing(&settings, base, 0.6);
        let f_pk = track.iter().map(|x| x.4).fold(0.0, f64::max);
        let errors: Vec<f64> = everies
            .iter()
            .map(|&e| {
                let run = replay(&settings, &track, e, mode);
                run.iter().map(|x| (x.1 - x.2).abs()).fold(0.0, f64::max) / f_pk
            })
            .collect();
        for (e, err) in everies.iter().zip(&errors) {
            eprintln!(
                "§8.6 replay, {mode:?} inputs, {settings:?}, h = {:e} s: max |ΔF_s| / F_pk = {err:.3e}",
                *e as f64 * base
            );
        }
        for k in 0..everies.len() - 1 {
            assert_between(
                &format!(
                    "§8.6 replay, {mode:?} inputs: observed order between h = {:e} and {:e} s",
                    everies[k] as f64 * base,
                    everies[k + 1] as f64 * base
                ),
                (errors[k] / errors[k + 1]).log2(),
                order.0,
                order.1,
            );
        }
        if mode == Inputs::Derivatives {
            assert_le(
                "§8.6 replay, derivatives, h = 0.125 ms: max |ΔF_s| / F_pk",
                errors[everies.len() - 1],
                1e-4,
            );
        }
    }
}
