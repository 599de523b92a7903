//! `fmu-series LIBRARY GUID`: drives an OleoStrut binary through the FMI 2.0 C API, as a master
//! would, and prints one line per communication point:
//! `<case> <time> <strut.force as f64 bits in hex> <strut.force> <fmi2DoStep status>`.
//! Cases (docs/oleostrut.md §8.2, §8.3): `landing`, the default experiment (touchdown, 0 to 1.5 s,
//! h = 1 ms, tolerance 1e-6), and `bump`, the semi-prepared MIL-A-8863C bump (H = 53.2 mm,
//! L = 0.6096 m at 3 m/s from t0 = 0.2 s) from static equilibrium with no lift, 0 to 3 s, h = 1 ms,
//! the road height and rate set before each step as the Python studies do.
//! Built natively and for x86_64-pc-windows-gnu (run under Wine) by scripts/windows.sh, which
//! compares the two outputs.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::process::ExitCode;

use fmi2_test_support::c_text;
use libloading::{Library, Symbol};
use oleostrut_table::vr;

type Component = *mut c_void;
/// (name, Integer start values, Real start values, stop time, road).
type Case<'a> = (
    &'static str,
    Vec<(u32, c_int)>,
    Vec<(u32, f64)>,
    f64,
    &'a dyn Fn(f64) -> (f64, f64),
);
type Status = c_int;
const OK: Status = 0;

/// fmi2CallbackFunctions.
#[repr(C)]
struct Callbacks {
    logger: extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char),
    allocate: Option<extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<extern "C" fn(*mut c_void)>,
    step_finished: Option<extern "C" fn(*mut c_void, Status)>,
    environment: *mut c_void,
}

/// The logger (declared variadic by the standard; only the fixed arguments are read: on x86-64
/// SysV and Win64 they are passed as for a plain function). Prints the unformatted message.
extern "C" fn logger(
    _env: *mut c_void,
    _instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes NULL or NUL-terminated strings.
    let text = |p| unsafe { c_text(p) }.unwrap_or_default();
    eprintln!("log status={status} [{}] {}", text(category), text(message));
}

struct Api<'a> {
    instantiate: Symbol<
        'a,
        unsafe extern "C" fn(
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const Callbacks,
            c_int,
            c_int,
        ) -> Component,
    >,
    setup: Symbol<'a, unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status>,
    enter: Symbol<'a, unsafe extern "C" fn(Component) -> Status>,
    exit: Symbol<'a, unsafe extern "C" fn(Component) -> Status>,
    set_real: Symbol<'a, unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status>,
    set_integer:
        Symbol<'a, unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status>,
    get_real: Symbol<'a, unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status>,
    do_step: Symbol<'a, unsafe extern "C" fn(Component, f64, f64, c_int) -> Status>,
    terminate: Symbol<'a, unsafe extern "C" fn(Component) -> Status>,
    free: Symbol<'a, unsafe extern "C" fn(Component)>,
}

fn check(what: &str, status: Status) -> Result<(), String> {
    if status == OK {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}"))
    }
}

/// Runs one case; `road` gives (height, rate) at a time, `ints`/`reals` are start values.
#[allow(clippy::too_many_arguments)]
fn run(
    api: &Api,
    guid: &CStr,
    case: &str,
    ints: &[(u32, c_int)],
    reals: &[(u32, f64)],
    stop: f64,
    h: f64,
    road: &dyn Fn(f64) -> (f64, f64),
) -> Result<(), String> {
    let callbacks = Callbacks {
        logger,
        allocate: None,
        free: None,
        step_finished: None,
        environment: std::ptr::null_mut(),
    };
    // SAFETY: arguments as the standard prescribes; the strings outlive the calls.
    unsafe {
        let c = (api.instantiate)(
            c"strut".as_ptr(),
            1,
            guid.as_ptr(),
            c"file:///".as_ptr(),
            &callbacks,
            0,
            0,
        );
        if c.is_null() {
            return Err(format!("{case}: fmi2Instantiate returned NULL"));
        }
        check("fmi2SetupExperiment", (api.setup)(c, 1, 1e-6, 0.0, 1, stop))?;
        for &(r, v) in ints {
            check("fmi2SetInteger", (api.set_integer)(c, &r, 1, &v))?;
        }
        for &(r, v) in reals {
            check("fmi2SetReal", (api.set_real)(c, &r, 1, &v))?;
        }
        check("fmi2EnterInitializationMode", (api.enter)(c))?;
        check("fmi2ExitInitializationMode", (api.exit)(c))?;
        let n = (stop / h).round() as usize;
        let road_vr = [vr::ROAD_HEIGHT, vr::ROAD_RATE];
        for i in 0..n {
            let t = i as f64 * h;
            let (z, zd) = road(t);
            check(
                "fmi2SetReal(road)",
                (api.set_real)(c, road_vr.as_ptr(), 2, [z, zd].as_ptr()),
            )?;
            let status = (api.do_step)(c, t, h, 1);
            let mut f = 0.0;
            check(
                "fmi2GetReal",
                (api.get_real)(c, &vr::STRUT_FORCE, 1, &mut f),
            )?;
            println!(
                "{case} {:.6} {:016x} {f:e} {status}",
                (i + 1) as f64 * h,
                f.to_bits()
            );
            if status > 1 {
                return Err(format!(
                    "{case}: fmi2DoStep at t = {t} returned status {status}"
                ));
            }
        }
        check("fmi2Terminate", (api.terminate)(c))?;
        (api.free)(c);
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let [_, path, guid] = args.as_slice() else {
        eprintln!("usage: fmu-series LIBRARY GUID");
        return ExitCode::from(2);
    };
    let guid = std::ffi::CString::new(guid.as_str()).expect("GUID without NUL");
    // SAFETY: loading the FMU binary runs its initialisers (Rust's only).
    let lib = match unsafe { Library::new(path) } {
        Ok(lib) => lib,
        Err(e) => {
            eprintln!("cannot load {path}: {e}");
            return ExitCode::from(1);
        }
    };
    macro_rules! sym {
        ($name:literal) => {
            // SAFETY: the symbol has the standard's signature (the FMU checks it at compile time).
            match unsafe { lib.get($name) } {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("{path}: no {}: {e}", String::from_utf8_lossy($name));
                    return ExitCode::from(1);
                }
            }
        };
    }
    let api = Api {
        instantiate: sym!(b"fmi2Instantiate"),
        setup: sym!(b"fmi2SetupExperiment"),
        enter: sym!(b"fmi2EnterInitializationMode"),
        exit: sym!(b"fmi2ExitInitializationMode"),
        set_real: sym!(b"fmi2SetReal"),
        set_integer: sym!(b"fmi2SetInteger"),
        get_real: sym!(b"fmi2GetReal"),
        do_step: sym!(b"fmi2DoStep"),
        terminate: sym!(b"fmi2Terminate"),
        free: sym!(b"fmi2FreeInstance"),
    };
    let flat = |_t: f64| (0.0, 0.0);
    // docs/oleostrut.md §8.3: the semi-prepared bump, right-sided at its ends.
    let (height, length, speed, t0) = (0.0532, 0.6096, 3.0, 0.2);
    let bump = move |t: f64| {
        let w = 2.0 * std::f64::consts::PI * speed / length;
        if t >= t0 && t < t0 + length / speed {
            let a = 0.5 * height;
            (
                a * (1.0 - (w * (t - t0)).cos()),
                a * w * (w * (t - t0)).sin(),
            )
        } else {
            (0.0, 0.0)
        }
    };
    const STATIC: c_int = 2;
    let cases: [Case; 2] = [
        ("landing", vec![], vec![], 1.5, &flat),
        (
            "bump",
            vec![(vr::INITIAL_CONDITION, STATIC)],
            vec![(vr::LIFT_FRACTION, 0.0)],
            3.0,
            &bump,
        ),
    ];
    for (case, ints, reals, stop, road) in cases {
        if let Err(e) = run(&api, &guid, case, &ints, &reals, stop, 1e-3, road) {
            eprintln!("{e}");
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}
