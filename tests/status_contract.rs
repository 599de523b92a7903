//! The status contract of docs/oleostrut.md §16.3, row by row, through the C API of the built
//! library: the physical events of the model (touchdown, lift-off, the stops, break-over, the
//! orifice regime) complete with fmi2OK and are logged under `logEvents`; fmi2Warning only for a
//! stop penetration beyond what the stop law represents or a gas volume close to zero; the
//! stop time of fmi2SetupExperiment is enforced with fmi2Error (§16.2) and kept in the FMU state.

mod master;

use std::ptr;

use master::*;

const S_MAX: f64 = 0.3;
/// docs/oleostrut.md §16.3: stop penetrations beyond this fraction of s_max are warned about.
const PENETRATION_LIMIT: f64 = 0.01;
const STATIC: i32 = 2;

fn status_name(s: fmi2Status) -> &'static str {
    match s {
        OK => "OK",
        WARNING => "Warning",
        DISCARD => "Discard",
        ERROR => "Error",
        _ => "other",
    }
}

/// Messages logged with a status above fmi2OK.
fn above_ok(f: &Fmu) -> Vec<String> {
    f.log
        .messages
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.status != OK)
        .map(|m| format!("[{} {}] {}", status_name(m.status), m.category, m.text))
        .collect()
}

fn events(f: &Fmu) -> Vec<String> {
    f.log
        .messages
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.category == "logEvents" && m.status == OK)
        .map(|m| m.text.clone())
        .collect()
}

/// `f` with every log category switched on.
fn logged(f: Fmu) -> Fmu {
    log_all(&f);
    f
}

/// Instantiated, set up with `stop_time` defined, `reals` and `integers` set, initialized.
fn with_stop(
    name: &str,
    stop_time: Option<f64>,
    reals: &[(u32, f64)],
    integers: &[(u32, i32)],
) -> Fmu {
    let f = Fmu::new(name);
    let s = unsafe {
        lib().fmi2SetupExperiment(
            f.c,
            0,
            0.0,
            0.0,
            stop_time.is_some() as i32,
            stop_time.unwrap_or(0.0),
        )
    };
    assert_eq!(s, OK, "{:?}", f.log.texts());
    assert_eq!(unsafe { lib().fmi2EnterInitializationMode(f.c) }, OK);
    for &(r, x) in reals {
        assert_eq!(f.set(r, x), OK, "set {r} = {x}: {:?}", f.log.texts());
    }
    for &(r, x) in integers {
        assert_eq!(f.set_int(r, x), OK, "set {r} = {x}: {:?}", f.log.texts());
    }
    assert_eq!(f.exit(), OK, "{:?}", f.log.texts());
    f
}

fn log_all(f: &Fmu) {
    assert_eq!(
        unsafe { lib().fmi2SetDebugLogging(f.c, 1, 0, ptr::null()) },
        OK
    );
}

/// A road under the tyre: (height, rate, acceleration) at t, right-sided.
trait Road {
    fn at(&self, t: f64) -> [f64; 3];
    fn breakpoints(&self) -> Vec<f64>;
}

/// python/oleostrut/roads.py BumpRoad: MIL-A-8863C 1 − cos bump, L = 0.6096 m at 3 m/s from 0.2 s.
struct Bump(f64);

impl Road for Bump {
    fn at(&self, t: f64) -> [f64; 3] {
        let (l, v, t0) = (0.6096, 3.0, 0.2);
        if t < t0 || t >= t0 + l / v {
            return [0.0; 3];
        }
        let w = 2.0 * std::f64::consts::PI * v / l;
        let (a, ph) = (0.5 * self.0, w * (t - t0));
        [a * (1.0 - ph.cos()), a * w * ph.sin(), a * w * w * ph.cos()]
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![0.2, 0.2 + 0.6096 / 3.0]
    }
}

/// python/oleostrut/roads.py SteppedSine: z = Z r(t) sin 2πft, ramp over 5 periods.
struct Sine {
    amplitude: f64,
    frequency: f64,
}

impl Road for Sine {
    fn at(&self, t: f64) -> [f64; 3] {
        let tr = 5.0 / self.frequency;
        let c = std::f64::consts::PI / tr;
        let (r, rd, rdd) = if t < tr {
            (
                0.5 * (1.0 - (c * t).cos()),
                0.5 * c * (c * t).sin(),
                0.5 * c * c * (c * t).cos(),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let (s, co) = ((w * t).sin(), (w * t).cos());
        let z = self.amplitude;
        [
            z * r * s,
            z * (rd * s + r * w * co),
            z * (rdd * s + 2.0 * rd * w * co - r * w * w * s),
        ]
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![5.0 / self.frequency]
    }
}

/// The communication grid of the studies' driver (python/oleostrut/fmu.py): multiples of `h` to
/// `stop`, with the road's breakpoints added.
fn grid(stop: f64, h: f64, extra: &[f64]) -> Vec<f64> {
    let n = (stop / h).round() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
    t.extend(extra.iter().filter(|&&x| x > 0.0 && x < stop));
    t.sort_by(f64::total_cmp);
    t.dedup_by(|b, a| *b - *a <= 1e-12);
    t
}

/// Drives `road` from static equilibrium at λ = 0 to `stop` (defined as the stop time) and
/// returns the status of every step.
fn drive(
    name: &str,
    road: &dyn Road,
    stop: f64,
    h: f64,
    extra: &[(u32, f64)],
) -> (Fmu, Vec<(f64, fmi2Status)>) {
    let r0 = road.at(0.0);
    let mut reals = vec![
        (vr::LIFT_FRACTION, 0.0),
        (vr::ROAD_HEIGHT, r0[0]),
        (vr::ROAD_RATE, r0[1]),
    ];
    reals.extend_from_slice(extra);
    let f = logged(with_stop(
        name,
        Some(stop),
        &reals,
        &[(vr::INITIAL_CONDITION, STATIC)],
    ));
    let refs = [vr::ROAD_HEIGHT, vr::ROAD_RATE];
    let order = [1, 1];
    let mut statuses = Vec::new();
    let t = grid(stop, h, &road.breakpoints());
    for w in t.windows(2) {
        let z = road.at(w[0]);
        let (values, slopes) = ([z[0], z[1]], [z[1], z[2]]);
        unsafe {
            assert_eq!(
                lib().fmi2SetReal(f.c, refs.as_ptr(), 2, values.as_ptr()),
                OK
            );
            assert_eq!(
                lib().fmi2SetRealInputDerivatives(
                    f.c,
                    refs.as_ptr(),
                    2,
                    order.as_ptr(),
                    slopes.as_ptr()
                ),
                OK
            );
        }
        let s = unsafe { lib().fmi2DoStep(f.c, w[0], w[1] - w[0], 1) };
        statuses.push((w[0], s));
        if s != OK && s != WARNING {
            break;
        }
    }
    (f, statuses)
}

/// Steps of `h` from 0 to `stop`; the statuses.
fn steps(f: &mut Fmu, stop: f64, h: f64) -> Vec<(f64, fmi2Status)> {
    let mut out = Vec::new();
    let n = (stop / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        let s = unsafe { lib().fmi2DoStep(f.c, t, h, 1) };
        out.push((t, s));
        if s != OK && s != WARNING {
            break;
        }
    }
    f.t = n as f64 * h;
    out
}

fn not_ok(statuses: &[(f64, fmi2Status)]) -> Vec<(f64, &'static str)> {
    statuses
        .iter()
        .filter(|(_, s)| *s != OK)
        .map(|&(t, s)| (t, status_name(s)))
        .collect()
}

fn sink(v0: f64) -> Vec<(u32, f64)> {
    vec![(vr::SINK_SPEED, v0)]
}

/// Deserializes `blob` into `f`, sets it as `f`'s state and frees it, each checked to be fmi2OK.
fn restore(f: &Fmu, blob: &[u8]) {
    unsafe {
        let mut st: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(
                f.c,
                blob.as_ptr() as *const fmi2Byte,
                blob.len(),
                &mut st
            ),
            OK
        );
        assert_eq!(lib().fmi2SetFMUstate(f.c, st), OK);
        assert_eq!(lib().fmi2FreeFMUstate(f.c, &mut st), OK);
    }
}

/// The serialized FMU state, for byte comparisons.
fn state_bytes(f: &Fmu) -> Vec<u8> {
    unsafe { serialized_state(lib(), f.c) }
}

// --- fmi2OK for the physical events ------------------------------------------------------------

#[test]
fn default_landing_is_ok_on_every_step_and_logs_its_events() {
    // The default experiment (docs/oleostrut.md §12): 1.5 s at 1 ms with the stop time defined.
    let mut f = logged(with_stop("landing", Some(1.5), &[], &[]));
    let st = steps(&mut f, 1.5, 1e-3);
    assert_eq!(st.len(), 1500);
    assert_eq!(not_ok(&st), vec![], "{:?}", above_ok(&f));
    assert_eq!(above_ok(&f), Vec::<String>::new());
    // The events of the landing are logged under logEvents, with fmi2OK.
    let ev = events(&f);
    for what in [
        "tyre touchdown",
        "break-over",
        "strut reaches the top-out stop",
        "strut leaves the top-out stop",
        "Merritt switch",
    ] {
        assert!(
            ev.iter().any(|e| e.contains(what)),
            "no '{what}' event logged: {ev:?}"
        );
    }
    // The rebound reaches the top-out stop at about 0.624 s (the old fmi2Warning).
    assert!(
        ev.iter().any(|e| e.contains("reaches the top-out")
            && e.split_whitespace()
                .nth(2)
                .and_then(|t| t.parse::<f64>().ok())
                .is_some_and(|t| t > 0.5)),
        "{ev:?}"
    );
}

#[test]
fn lift_off_and_bottoming_are_ok_events() {
    // λ = 1: the strut rebounds and the tyre leaves the ground; the single stage at 7 m/s
    // bottoms on the compression stop within what the stop law represents (0.9 mm).
    let mut f = logged(with_stop(
        "lift-off",
        Some(1.5),
        &[(vr::LIFT_FRACTION, 1.0)],
        &[],
    ));
    let st = steps(&mut f, 1.5, 1e-3);
    assert_eq!(not_ok(&st), vec![], "{:?}", above_ok(&f));
    assert!(
        events(&f).iter().any(|e| e.contains("tyre lift-off")),
        "{:?}",
        events(&f)
    );

    let single = [
        (vr::PRIMARY_VOLUME, 1.6084954386379742e-3),
        (vr::PRIMARY_PRESSURE, 1927750.997056718),
        (vr::SECONDARY_VOLUME, 0.0),
        (vr::SINK_SPEED, 7.0),
    ];
    let mut f = logged(with_stop("bottoming", Some(1.5), &single, &[]));
    let mut max_stop = 0.0f64;
    let mut st = Vec::new();
    for k in 0..1500 {
        let s = unsafe { lib().fmi2DoStep(f.c, k as f64 * 1e-3, 1e-3, 1) };
        st.push((k as f64 * 1e-3, s));
        max_stop = max_stop.max(f.get(vr::STOP_FORCE));
    }
    f.t = 1.5;
    assert_eq!(not_ok(&st), vec![], "{:?}", above_ok(&f));
    assert!(
        events(&f)
            .iter()
            .any(|e| e.contains("bottoms on the compression stop")),
        "{:?}",
        events(&f)
    );
    assert!(
        max_stop > 1e4,
        "largest stop force {max_stop} N, expected > 1e4 N"
    );
}

/// The single-stage configuration of docs/oleostrut.md §9.
const SINGLE_STAGE: [(u32, f64); 3] = [
    (vr::PRIMARY_VOLUME, 1.6084954386379742e-3),
    (vr::PRIMARY_PRESSURE, 1927750.997056718),
    (vr::SECONDARY_VOLUME, 0.0),
];

#[test]
fn the_three_bumps_are_ok_on_every_step() {
    // MIL-A-8863C at 3 m/s from static equilibrium, λ = 0 (python/oleostrut/roads.py), for both
    // configurations of the studies.
    let mut top_out = Vec::new();
    for (config, extra) in [("double", &[][..]), ("single", &SINGLE_STAGE[..])] {
        for (surface, height) in [
            ("paved", 0.0005),
            ("semi-prepared", 0.0532),
            ("unprepared", 0.1128),
        ] {
            let (f, st) = drive(surface, &Bump(height), 3.0, 1e-3, extra);
            assert_eq!(
                st.len(),
                3001,
                "{config} {surface}: 3000 steps and the bump end"
            );
            assert_eq!(
                not_ok(&st),
                vec![],
                "{config} {surface}: {:?}",
                above_ok(&f)
            );
            assert_eq!(above_ok(&f), Vec::<String>::new(), "{config} {surface}");
            let ev = events(&f);
            if let Some(e) = ev
                .iter()
                .find(|e| e.contains("strut reaches the top-out stop"))
            {
                top_out.push(format!("{config} {surface}: {e}"));
            }
        }
    }
    // Should a bump throw the strut onto its top-out stop, that is an event with fmi2OK (above).
    eprintln!("top-out contacts in the bumps: {top_out:?}");
}

#[test]
fn transmissibility_runs_are_ok_on_every_step() {
    // docs/oleostrut.md §8.4: Z = 0.02 and 0.05 m near the heave resonance and at 20 Hz, the
    // whole settling and evaluation window, period/400.
    for (z, fr) in [(0.02, 1.5), (0.05, 1.5), (0.05, 20.0f64)] {
        let periods = 25.0f64.max((15.0 * fr - 1e-9).ceil()) + 5.0;
        let sine = Sine {
            amplitude: z,
            frequency: fr,
        };
        let (f, st) = drive("sine", &sine, periods / fr, 1.0 / (400.0 * fr), &[]);
        assert!(st.len() >= 400 * periods as usize, "{} steps", st.len());
        assert_eq!(not_ok(&st), vec![], "Z {z} f {fr}: {:?}", above_ok(&f));
        assert_eq!(above_ok(&f), Vec::<String>::new(), "Z {z} f {fr}");
    }
}

// --- fmi2Warning: outside the validity of the model --------------------------------------------

fn warnings_of(f: &Fmu) -> Vec<String> {
    f.log
        .messages
        .lock()
        .unwrap()
        .iter()
        .filter(|m| m.status == WARNING && m.category == "logStatusWarning")
        .map(|m| m.text.clone())
        .collect()
}

#[test]
fn bottoming_beyond_the_stop_law_is_a_warning() {
    // The double stage at 20 m/s (6.6 × the design sink speed) drives 3.5 mm into the
    // compression stop, beyond 1 % of s_max: fmi2Warning, logged under logStatusWarning.
    let mut f = with_stop("20 m/s", None, &sink(20.0), &[]);
    let st = steps(&mut f, 0.3, 1e-3);
    let warned = not_ok(&st);
    assert!(!warned.is_empty(), "no warning");
    assert!(warned.iter().all(|(_, s)| *s == "Warning"), "{warned:?}");
    let w = warnings_of(&f);
    assert_eq!(w.len(), warned.len(), "one message a warned step: {w:?}");
    assert!(
        w.iter()
            .all(|m| m.contains("bottoming stop penetration") && m.contains("0.003000 m")),
        "{w:?}"
    );
    assert!(!w.iter().any(|m| m.contains("gas volume")), "{w:?}");
    // The warned steps are those on the stop: the step is complete, the strut still usable.
    let (s, v) = f.try_get(vr::STROKE);
    assert_eq!(s, OK);
    assert!(v.is_finite() && v < S_MAX, "stroke {v} after the rebound");
    // 15 m/s stays inside (1.4 mm): no warning at all.
    let mut f = with_stop("15 m/s", None, &sink(15.0), &[]);
    let st = steps(&mut f, 0.3, 1e-3);
    assert_eq!(not_ok(&st), vec![], "{:?}", above_ok(&f));
}

#[test]
fn a_soft_top_out_stop_penetrated_beyond_the_limit_is_a_warning() {
    // k_e = 1e6 N/m: the preloaded strut hangs 17 mm into its top-out stop before touchdown.
    let mut f = with_stop("soft", None, &[(vr::STOP_STIFFNESS, 1e6)], &[]);
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.0, 1e-3, 1) }, WARNING);
    let w = warnings_of(&f);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("top-out stop penetration"), "{w:?}");
    let pen = -f.get(vr::STROKE);
    assert!(
        pen > PENETRATION_LIMIT * S_MAX,
        "penetration {pen} m, limit {} m",
        PENETRATION_LIMIT * S_MAX
    );
    f.t = 1e-3;
}

#[test]
fn a_gas_volume_close_to_zero_is_a_warning() {
    // k_e = 3e7 N/m at 40 m/s: the compression stop is driven more than 10 mm deep, through
    // more than half of the 20 mm gas column the design has left at full stroke.
    let mut f = with_stop(
        "gas",
        None,
        &[(vr::SINK_SPEED, 40.0), (vr::STOP_STIFFNESS, 3e7)],
        &[],
    );
    let st = steps(&mut f, 0.2, 1e-3);
    let warned = not_ok(&st);
    assert!(
        !warned.is_empty() && warned.iter().all(|(_, s)| *s == "Warning"),
        "{warned:?} {:?}",
        above_ok(&f)
    );
    let w = warnings_of(&f);
    assert!(w.iter().any(|m| m.contains("gas volume fell to")), "{w:?}");
}

// --- the stop time ------------------------------------------------------------------------------

#[test]
fn a_step_past_the_stop_time_is_an_error_and_changes_nothing() {
    let f = with_stop("stop", Some(0.01), &[], &[]);
    let before = state_bytes(&f);
    f.log.clear();
    // doStep(0, 1.0) with stopTime 0.01.
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.0, 1.0, 1) }, ERROR);
    let texts = f.log.texts();
    assert!(
        texts
            .iter()
            .any(|m| m.contains("1 s") && m.contains("0.01 s") && m.contains("stopTime")),
        "{texts:?}"
    );
    assert_eq!(
        state_bytes(&f),
        before,
        "the refused step changed the state"
    );
    // 0.011 is past 0.01 by far more than the 1e-9 tolerance.
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.0, 0.011, 1) }, ERROR);
    assert_eq!(state_bytes(&f), before);
    // The instance goes on: steps to exactly the stop time, and within its tolerance, are OK.
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.0, 0.005, 1) }, OK);
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.005, 0.005, 1) }, OK);
    let at_stop = state_bytes(&f);
    assert_eq!(unsafe { lib().fmi2DoStep(f.c, 0.01, 1e-6, 1) }, ERROR);
    assert_eq!(state_bytes(&f), at_stop);
}

#[test]
fn a_step_ending_within_the_tolerance_of_the_stop_time_is_ok() {
    // Accumulated t += h: ten steps of 0.001 end at 0.010000000000000002.
    let mut f = with_stop("accumulated", Some(0.01), &[], &[]);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(unsafe { lib().fmi2DoStep(f.c, t, 0.001, 1) }, OK, "at {t}");
        t += 0.001;
    }
    assert!(t > 0.01, "{t}");
    // Beyond by 5e-10 (relative tolerance 1e-9 of max(|t|, 1)): accepted.
    let g = with_stop("within", Some(0.01), &[], &[]);
    assert_eq!(unsafe { lib().fmi2DoStep(g.c, 0.0, 0.01 + 5e-10, 1) }, OK);
    // Beyond by 2e-9: refused.
    let e = with_stop("beyond", Some(0.01), &[], &[]);
    assert_eq!(unsafe { lib().fmi2DoStep(e.c, 0.0, 0.01 + 2e-9, 1) }, ERROR);
    // Without a stop time any step goes.
    let free = with_stop("free", None, &[], &[]);
    assert_eq!(unsafe { lib().fmi2DoStep(free.c, 0.0, 0.05, 1) }, OK);
    f.t = t;
}

#[test]
fn the_stop_time_is_kept_in_the_fmu_state_and_cleared_by_reset() {
    // A state taken from an instance with stopTime 0.01, serialized and restored into one
    // without a stop time, brings the stop time with it.
    let a = with_stop("with", Some(0.01), &[], &[]);
    let blob = state_bytes(&a);
    let b = with_stop("without", None, &[], &[]);
    unsafe {
        restore(&b, &blob);
        assert_eq!(lib().fmi2DoStep(b.c, 0.0, 0.02, 1), ERROR);
        assert_eq!(lib().fmi2DoStep(b.c, 0.0, 0.01, 1), OK);
    }
    // And the other way: a state without a stop time lifts it.
    let c = with_stop("free", None, &[], &[]);
    let free = state_bytes(&c);
    unsafe {
        restore(&a, &free);
        assert_eq!(lib().fmi2DoStep(a.c, 0.0, 0.02, 1), OK);
    }
    // fmi2Reset forgets the stop time: set up again without one, a long step is OK.
    let r = with_stop("reset", Some(0.01), &[], &[]);
    unsafe {
        assert_eq!(lib().fmi2Reset(r.c), OK);
        assert_eq!(lib().fmi2SetupExperiment(r.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(lib().fmi2EnterInitializationMode(r.c), OK);
        assert_eq!(lib().fmi2ExitInitializationMode(r.c), OK);
        assert_eq!(lib().fmi2DoStep(r.c, 0.0, 0.02, 1), OK);
    }
}
