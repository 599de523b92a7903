//! `fmu3-series LIBRARY TOKEN`: drives an OleoStrut FMI 3.0 binary through the FMI 3.0 C API as a
//! Co-Simulation master would and prints one line per communication point:
//! `<case> <time> <strut.force as f64 bits in hex> <strut.force> <fmi3DoStep status>`.
//! Cases: `landing` (docs/oleostrut.md §8.2: touchdown, 0 to 1.5 s, h = 1 ms, tolerance 1e-6);
//! `bump` (§8.3: the semi-prepared bump from static equilibrium without lift, 0 to 3 s, the
//! road set before each step; `initial.condition` through fmi3SetInt64, an FMI 3.0 enumeration);
//! `restore` (the landing's state at 0.3 s serialized, the landing run on to 0.6 s, the state
//! deserialized and set, and 0.3 to 0.6 s run again: its points must repeat the first run's).
//! `fmu3-series --compare A B` compares two outputs (emulated against native,
//! scripts/aarch64.sh): the same points and statuses, strut.force within 1e-9 of its peak; it
//! prints how many points are bit-identical and the largest difference.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::process::ExitCode;

use libloading::{Library, Symbol};
use oleostrut_table::vr;

type Instance = *mut c_void;
type Status = c_int;
const OK: Status = 0;
const STEP: f64 = 1e-3;

/// fmi3LogMessageCallback: prints what the FMU logs.
extern "C" fn log_message(
    _env: *mut c_void,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes NUL-terminated strings.
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    eprintln!("log status={status} [{}] {}", text(category), text(message));
}

type Get<T> = unsafe extern "C" fn(Instance, *const u32, usize, *mut T, usize) -> Status;
type LogMessage = Option<extern "C" fn(*mut c_void, Status, *const c_char, *const c_char)>;
/// fmi3InstantiateCoSimulation.
type Instantiate = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    LogMessage,
    *const c_void,
) -> Instance;
/// Start values: enumerations (fmi3SetInt64) and Float64s.
type Starts<'s> = (&'s [(u32, i64)], &'s [(u32, f64)]);
type Set<T> = unsafe extern "C" fn(Instance, *const u32, usize, *const T, usize) -> Status;

/// The FMI 3.0 functions the cases call (signatures of fmi3FunctionTypes.h).
struct Fmi3<'a> {
    instantiate: Symbol<'a, Instantiate>,
    enter: Symbol<'a, unsafe extern "C" fn(Instance, bool, f64, f64, bool, f64) -> Status>,
    exit: Symbol<'a, unsafe extern "C" fn(Instance) -> Status>,
    get_float64: Symbol<'a, Get<f64>>,
    set_float64: Symbol<'a, Set<f64>>,
    set_int64: Symbol<'a, Set<i64>>,
    do_step: Symbol<
        'a,
        unsafe extern "C" fn(
            Instance,
            f64,
            f64,
            bool,
            *mut bool,
            *mut bool,
            *mut bool,
            *mut f64,
        ) -> Status,
    >,
    get_state: Symbol<'a, unsafe extern "C" fn(Instance, *mut *mut c_void) -> Status>,
    set_state: Symbol<'a, unsafe extern "C" fn(Instance, *mut c_void) -> Status>,
    free_state: Symbol<'a, unsafe extern "C" fn(Instance, *mut *mut c_void) -> Status>,
    state_size: Symbol<'a, unsafe extern "C" fn(Instance, *mut c_void, *mut usize) -> Status>,
    serialize: Symbol<'a, unsafe extern "C" fn(Instance, *mut c_void, *mut u8, usize) -> Status>,
    deserialize:
        Symbol<'a, unsafe extern "C" fn(Instance, *const u8, usize, *mut *mut c_void) -> Status>,
    terminate: Symbol<'a, unsafe extern "C" fn(Instance) -> Status>,
    free: Symbol<'a, unsafe extern "C" fn(Instance)>,
}

fn ok(what: &str, status: Status) -> Result<(), String> {
    match status {
        OK => Ok(()),
        s => Err(format!("{what} returned status {s}")),
    }
}

/// One instance in Step Mode, and the calls the cases make on it.
struct Run<'a> {
    api: &'a Fmi3<'a>,
    c: Instance,
    case: &'static str,
}

impl<'a> Run<'a> {
    /// Instantiated, start values set, initialized; `enumerations` through fmi3SetInt64.
    fn start(
        api: &'a Fmi3<'a>,
        token: &CStr,
        case: &'static str,
        (enumerations, floats): Starts,
        stop: f64,
    ) -> Result<Run<'a>, String> {
        // SAFETY: arguments as the standard prescribes; the strings outlive the calls.
        unsafe {
            let c = (api.instantiate)(
                c"strut".as_ptr(),
                token.as_ptr(),
                c"file:///".as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(log_message),
                std::ptr::null(),
            );
            if c.is_null() {
                return Err(format!("{case}: fmi3InstantiateCoSimulation returned NULL"));
            }
            for (r, v) in enumerations {
                ok("fmi3SetInt64", (api.set_int64)(c, r, 1, v, 1))?;
            }
            for (r, v) in floats {
                ok("fmi3SetFloat64", (api.set_float64)(c, r, 1, v, 1))?;
            }
            ok(
                "fmi3EnterInitializationMode",
                (api.enter)(c, true, 1e-6, 0.0, true, stop),
            )?;
            ok("fmi3ExitInitializationMode", (api.exit)(c))?;
            Ok(Run { api, c, case })
        }
    }

    /// Steps `from`..`to` (indices of communication points) with the road of `road`; returns the
    /// printed lines.
    fn steps(
        &self,
        from: usize,
        to: usize,
        road: &dyn Fn(f64) -> (f64, f64),
    ) -> Result<Vec<String>, String> {
        let mut lines = Vec::new();
        let road_vr = [vr::ROAD_HEIGHT, vr::ROAD_RATE];
        for i in from..to {
            let t = i as f64 * STEP;
            let (z, zd) = road(t);
            let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
            let mut f = 0.0;
            // SAFETY: as in `start`; every out pointer is valid.
            let status = unsafe {
                ok(
                    "fmi3SetFloat64(road)",
                    (self.api.set_float64)(self.c, road_vr.as_ptr(), 2, [z, zd].as_ptr(), 2),
                )?;
                let status = (self.api.do_step)(
                    self.c,
                    t,
                    STEP,
                    false,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                );
                ok(
                    "fmi3GetFloat64",
                    (self.api.get_float64)(self.c, &vr::STRUT_FORCE, 1, &mut f, 1),
                )?;
                status
            };
            let t_end = (i + 1) as f64 * STEP;
            if status > 1 || event || terminate || early || (last - t_end).abs() > 1e-12 {
                return Err(format!(
                    "{}: fmi3DoStep at t = {t}: status {status}, eventHandlingNeeded {event}, \
                     terminateSimulation {terminate}, earlyReturn {early}, lastSuccessfulTime \
                     {last}",
                    self.case
                ));
            }
            lines.push(format!(
                "{} {t_end:.6} {:016x} {f:e} {status}",
                self.case,
                f.to_bits()
            ));
        }
        Ok(lines)
    }

    /// The state, serialized (fmi3GetFMUState, fmi3SerializeFMUState, fmi3FreeFMUState).
    fn serialized_state(&self) -> Result<Vec<u8>, String> {
        // SAFETY: as in `start`.
        unsafe {
            let mut state = std::ptr::null_mut();
            ok("fmi3GetFMUState", (self.api.get_state)(self.c, &mut state))?;
            let mut size = 0;
            ok(
                "fmi3SerializedFMUStateSize",
                (self.api.state_size)(self.c, state, &mut size),
            )?;
            let mut bytes = vec![0u8; size];
            ok(
                "fmi3SerializeFMUState",
                (self.api.serialize)(self.c, state, bytes.as_mut_ptr(), size),
            )?;
            ok(
                "fmi3FreeFMUState",
                (self.api.free_state)(self.c, &mut state),
            )?;
            Ok(bytes)
        }
    }

    /// fmi3DeserializeFMUState and fmi3SetFMUState.
    fn restore(&self, bytes: &[u8]) -> Result<(), String> {
        // SAFETY: as in `start`.
        unsafe {
            let mut state = std::ptr::null_mut();
            ok(
                "fmi3DeserializeFMUState",
                (self.api.deserialize)(self.c, bytes.as_ptr(), bytes.len(), &mut state),
            )?;
            ok("fmi3SetFMUState", (self.api.set_state)(self.c, state))?;
            ok(
                "fmi3FreeFMUState",
                (self.api.free_state)(self.c, &mut state),
            )
        }
    }

    fn finish(self) -> Result<(), String> {
        // SAFETY: as in `start`.
        unsafe {
            ok("fmi3Terminate", (self.api.terminate)(self.c))?;
            (self.api.free)(self.c);
        }
        Ok(())
    }
}

/// docs/oleostrut.md §8.3: the semi-prepared bump (H = 53.2 mm, L = 0.6096 m at 3 m/s from
/// t0 = 0.2 s), right-sided at its ends.
fn semi_prepared_bump(t: f64) -> (f64, f64) {
    let (height, length, speed, t0) = (0.0532, 0.6096, 3.0, 0.2);
    let w = 2.0 * std::f64::consts::PI * speed / length;
    let on = t >= t0 && t < t0 + length / speed;
    let phase = w * (t - t0);
    match on {
        true => (
            0.5 * height * (1.0 - phase.cos()),
            0.5 * height * w * phase.sin(),
        ),
        false => (0.0, 0.0),
    }
}

fn series(api: &Fmi3, token: &CStr) -> Result<Vec<String>, String> {
    let flat = |_: f64| (0.0, 0.0);
    let mut out = Vec::new();
    let landing = Run::start(api, token, "landing", (&[], &[]), 1.5)?;
    out.extend(landing.steps(0, 1500, &flat)?);
    landing.finish()?;

    const STATIC: i64 = 2; // initial.condition: static equilibrium
    let start = (
        [(vr::INITIAL_CONDITION, STATIC)],
        [(vr::LIFT_FRACTION, 0.0)],
    );
    let bump = Run::start(api, token, "bump", (&start.0, &start.1), 3.0)?;
    out.extend(bump.steps(0, 3000, &semi_prepared_bump)?);
    bump.finish()?;

    let restore = Run::start(api, token, "restore", (&[], &[]), 1.5)?;
    restore.steps(0, 300, &flat)?;
    let saved = restore.serialized_state()?;
    let first = restore.steps(300, 600, &flat)?;
    restore.restore(&saved)?;
    let again = restore.steps(300, 600, &flat)?;
    restore.finish()?;
    if first != again {
        return Err("restore: the run from the restored state differs from the first".into());
    }
    out.extend(again);
    Ok(out)
}

/// (case, time, force bits, status) of each line of an output.
fn points(path: &str) -> Result<Vec<(String, String, u64, String)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| match l.split_whitespace().collect::<Vec<_>>()[..] {
            [case, t, bits, _, status] => Ok((
                case.to_owned(),
                t.to_owned(),
                u64::from_str_radix(bits, 16).map_err(|e| format!("{path}: {l}: {e}"))?,
                status.to_owned(),
            )),
            _ => Err(format!("{path}: malformed line {l:?}")),
        })
        .collect()
}

fn compare(a: &str, b: &str) -> Result<(), String> {
    const BOUND: f64 = 1e-9; // of the peak |strut.force|, as the Windows comparison
    let (pa, pb) = (points(a)?, points(b)?);
    if pa.len() != pb.len() {
        return Err(format!("{a} has {} points, {b} {}", pa.len(), pb.len()));
    }
    for case in ["landing", "bump", "restore"] {
        let pairs: Vec<_> = pa.iter().zip(&pb).filter(|(x, _)| x.0 == case).collect();
        let force = |bits: u64| f64::from_bits(bits);
        let peak = pairs
            .iter()
            .map(|(x, _)| force(x.2).abs())
            .fold(0.0, f64::max);
        let mut identical = 0;
        let mut largest: f64 = 0.0;
        for (x, y) in &pairs {
            if (&x.0, &x.1, &x.3) != (&y.0, &y.1, &y.3) {
                return Err(format!(
                    "{case}: {x:?} against {y:?}: another time or status"
                ));
            }
            identical += usize::from(x.2 == y.2);
            largest = largest.max((force(x.2) - force(y.2)).abs());
        }
        println!(
            "{case}: {identical} of {} points bit-identical; largest |difference| {largest:.3e} N \
             = {:.3e} of the peak {peak:.6e} N (bound {BOUND:e})",
            pairs.len(),
            largest / peak
        );
        if pairs.is_empty() || largest > BOUND * peak {
            return Err(format!("{case}: the two outputs disagree"));
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        [_, "--compare", a, b] => compare(a, b),
        [_, path, token] => load_and_run(path, token),
        _ => Err("usage: fmu3-series LIBRARY TOKEN | fmu3-series --compare A B".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

fn load_and_run(path: &str, token: &str) -> Result<(), String> {
    let token = CString::new(token).map_err(|e| e.to_string())?;
    // SAFETY: loading the FMU binary runs its initialisers (Rust's only).
    let lib = unsafe { Library::new(path) }.map_err(|e| format!("cannot load {path}: {e}"))?;
    // SAFETY: each symbol has the standard's signature (the FMU checks it at compile time).
    macro_rules! get {
        ($name:literal) => {
            unsafe { lib.get($name.as_bytes()) }.map_err(|e| format!("{path}: no {}: {e}", $name))
        };
    }
    let api = Fmi3 {
        instantiate: get!("fmi3InstantiateCoSimulation")?,
        enter: get!("fmi3EnterInitializationMode")?,
        exit: get!("fmi3ExitInitializationMode")?,
        get_float64: get!("fmi3GetFloat64")?,
        set_float64: get!("fmi3SetFloat64")?,
        set_int64: get!("fmi3SetInt64")?,
        do_step: get!("fmi3DoStep")?,
        get_state: get!("fmi3GetFMUState")?,
        set_state: get!("fmi3SetFMUState")?,
        free_state: get!("fmi3FreeFMUState")?,
        state_size: get!("fmi3SerializedFMUStateSize")?,
        serialize: get!("fmi3SerializeFMUState")?,
        deserialize: get!("fmi3DeserializeFMUState")?,
        terminate: get!("fmi3Terminate")?,
        free: get!("fmi3FreeInstance")?,
    };
    for line in series(&api, &token)? {
        println!("{line}");
    }
    Ok(())
}
