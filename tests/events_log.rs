//! Event times the FMU reports in its `logEvents` category (switched on with
//! fmi2SetDebugLogging), checked against the state at those times: a second instance with a
//! communication point placed exactly at each logged time, and at ±1 µs around it.
//!
//! At the logged time the switching quantity must vanish (docs/oleostrut.md §10): the stroke
//! equals the break-over stroke s_b of §4.2 (closed form, independently computed), the tyre
//! deflection is zero at touchdown and lift-off (§5.5), the stroke is zero where the strut
//! meets or leaves the top-out stop (§5.3), the orifice velocity equals Merritt's switch
//! u* = 50 L_o ν/d_o² (§5.1). The bound for a quantity g with rate ġ is
//! |ġ|·1e-9 s (the log prints the time with 9 decimals: ±5e-10 s, doubled) plus the difference
//! between the two runs' integrations at tolerance 1e-10 (1e-9 m for positions, 1e-7 m/s for
//! velocities: the tolerance test measures 6e-9 m and 6e-7 m/s at tolerance 1e-8, and the
//! error falls with the tolerance). Around each event the Boolean outputs flip the right way.

mod independent;

use independent::*;
use Value::R;

const TOL: f64 = 1e-10;
const H: f64 = 1e-3;
const T_END: f64 = 1.5;
/// Half-width of the bracket around each event.
const BRACKET: f64 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Touchdown,
    LiftOff,
    BreakOver,
    StageCloses,
    TopOutReached,
    TopOutLeft,
    Turbulent,
    Laminar,
}

/// `t = 0.054206657 s: break-over: secondary chamber opens` → (t, kind).
fn parse(text: &str) -> Option<(f64, Kind)> {
    let rest = text.strip_prefix("t = ")?;
    let (time, what) = rest.split_once(" s: ")?;
    let kind = match what {
        w if w.starts_with("tyre touchdown") => Kind::Touchdown,
        w if w.starts_with("tyre lift-off") => Kind::LiftOff,
        w if w.starts_with("break-over") => Kind::BreakOver,
        w if w.starts_with("secondary chamber closes") => Kind::StageCloses,
        w if w.starts_with("strut reaches the top-out stop") => Kind::TopOutReached,
        w if w.starts_with("strut leaves the top-out stop") => Kind::TopOutLeft,
        w if w.contains("becomes turbulent") => Kind::Turbulent,
        w if w.contains("becomes laminar") => Kind::Laminar,
        _ => return None,
    };
    Some((time.parse().ok()?, kind))
}

/// The landing with the event log on; returns the logged (time, kind) in order.
fn logged_events(settings: &[(&str, Value)]) -> Vec<(f64, Kind)> {
    let mut f = Fmu::start_logging("logged", Some(TOL), settings, true);
    while f.t < T_END - 1e-9 {
        f.step(H);
    }
    let texts = f.log.texts();
    let events: Vec<(f64, Kind)> = texts.iter().filter_map(|t| parse(t)).collect();
    assert!(
        events.len() >= 5,
        "too few events parsed from the log: {texts:#?}"
    );
    events
}

const READ: [&str; 5] = [
    "strut.stroke",
    "strut.stroke_rate",
    "tire.deflection",
    "lower.velocity",
    "strut.force",
];

#[derive(Debug, Clone, Copy)]
struct State {
    s: f64,
    sdot: f64,
    delta: f64,
    v_l: f64,
    secondary: bool,
    contact: bool,
}

fn read(f: &Fmu) -> State {
    let v = f.get_many(&READ);
    State {
        s: v[0],
        sdot: v[1],
        delta: v[2],
        v_l: v[3],
        secondary: f.get_bool("gas.secondary_active"),
        contact: f.get_bool("tire.in_contact"),
    }
}

/// The same landing with communication points at t_e − 1 µs, t_e, t_e + 1 µs for each event
/// (events closer than the bracket to the previous one are skipped), on the 1 ms grid otherwise.
fn states_at(settings: &[(&str, Value)], events: &[(f64, Kind)]) -> Vec<[State; 3]> {
    let mut f = Fmu::start("replay", Some(TOL), settings);
    let mut out = Vec::new();
    for &(t_e, _) in events {
        let targets = [t_e - BRACKET, t_e, t_e + BRACKET];
        assert!(
            targets[0] > f.t,
            "event at {t_e} s is within {BRACKET} s of the previous communication point {}",
            f.t
        );
        while f.t + H < targets[0] {
            f.step(H);
        }
        let mut three = [read(&f); 3];
        for (slot, target) in three.iter_mut().zip(targets) {
            f.step(target - f.t);
            *slot = read(&f);
        }
        out.push(three);
    }
    out
}

/// A switching quantity of the state.
type Quantity = fn(&State) -> f64;
/// The Boolean state an event flips, its value after the event, its name.
type Flip = Option<(fn(&State) -> bool, bool, &'static str)>;

fn check_landing(settings: &[(&str, Value)]) {
    let spec = Spec::with(settings);
    let what = format!("{settings:?}");
    let events = logged_events(settings);
    let mut kinds_seen = Vec::new();
    let states = states_at(settings, &events);
    for (&(t_e, kind), [before, at, after]) in events.iter().zip(&states) {
        kinds_seen.push(kind);
        // Rate of the switching quantity from the bracket (central difference over 2 µs).
        let rate = |g: fn(&State) -> f64| (g(after) - g(before)) / (2.0 * BRACKET);
        let label = format!("{what}: {kind:?} logged at t = {t_e:.9} s");
        // The switching quantity, the value it must have at the event, the floor of its bound,
        // and the Boolean state that flips there (with its value after the event).
        let (quantity, target, floor, what_vanishes, flip): (Quantity, f64, f64, &str, Flip) =
            match kind {
                Kind::BreakOver | Kind::StageCloses => (
                    |x| x.s,
                    spec.breakover(),
                    1e-9,
                    "stroke = s_b (§4.2)",
                    Some((
                        |x| x.secondary,
                        kind == Kind::BreakOver,
                        "gas.secondary_active",
                    )),
                ),
                Kind::Touchdown | Kind::LiftOff => (
                    |x| x.delta,
                    0.0,
                    1e-9,
                    "tire.deflection = 0 (§5.5)",
                    Some((|x| x.contact, kind == Kind::Touchdown, "tire.in_contact")),
                ),
                Kind::TopOutReached | Kind::TopOutLeft => (
                    |x| x.s,
                    0.0,
                    1e-9,
                    "stroke = 0 (§5.3)",
                    Some((|x| x.s < 0.0, kind == Kind::TopOutReached, "stroke < 0")),
                ),
                Kind::Turbulent | Kind::Laminar => (
                    |x| x.sdot.abs(),
                    spec.regime_switch_rate(at.sdot > 0.0),
                    1e-7,
                    "|stroke rate| = Merritt switch rate (§5.1)",
                    None,
                ),
            };
        assert_close(
            &format!("{label}: {what_vanishes}"),
            quantity(at),
            target,
            rate(quantity).abs() * 1e-9 + floor,
            0.0,
        );
        if let Some((state, after_value, name)) = flip {
            assert!(
                state(before) != after_value && state(after) == after_value,
                "{label}: {name} {} → {} (expected → {after_value})",
                state(before),
                state(after)
            );
        }
        // The wheel's velocity is continuous through every event (no impulse in the model).
        assert_close(
            &format!("{label}: lower.velocity continuous over ±{BRACKET} s"),
            after.v_l,
            before.v_l,
            1e-3,
            0.0,
        );
    }
    for needed in [
        Kind::BreakOver,
        Kind::StageCloses,
        Kind::LiftOff,
        Kind::Touchdown,
    ] {
        assert!(
            kinds_seen.contains(&needed),
            "{what}: no {needed:?} event logged: {events:?}"
        );
    }
}

/// The default landing (§8.2): it breaks over, the wheel hops and lands again.
#[test]
fn logged_events_match_the_state_default_landing() {
    check_landing(&[]);
}

/// With another polytropic exponent and secondary pre-charge, s_b moves (§4.2): the logged
/// break-over must follow the parameters, not the defaults.
#[test]
fn logged_events_match_the_state_other_gas() {
    let d = Spec::defaults();
    check_landing(&[
        ("gas.polytropic_exponent", R(1.25)),
        ("gas.secondary.pressure", R(d.p20 * 0.9)),
    ]);
}

/// At touchdown (t = 0, §8.2) the tyre just touches: δ = 0 and it is in contact, closing at v_0.
#[test]
fn touchdown_starts_with_zero_tyre_deflection() {
    let f = Fmu::start("touchdown", Some(TOL), &[]);
    let x = read(&f);
    assert_close("tire.deflection at t = 0", x.delta, 0.0, 0.0, 0.0);
    assert!(x.contact, "tire.in_contact at touchdown");
    let spec = Spec::defaults();
    assert_close(
        "tire.force at t = 0: c_t v_0 (contact on, δ̇ = v_0)",
        f.get("tire.force"),
        spec.c_t * spec.v_0,
        1e-9,
        1e-12,
    );
}
