//! The FMU's C API, exercised through the exported symbols of the built library, the way a
//! master uses it: state machine, error paths, instances, reset, FMU state, threads.

use std::ptr;
use std::sync::OnceLock;

use fmi2_test_support::*;
use oleostrut::strut::variables::vr;

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

fn lib() -> &'static Fmi2Binding {
    static LIB: OnceLock<Fmi2Binding> = OnceLock::new();
    LIB.get_or_init(|| load("oleostrut"))
}

/// An instance with its own log; freed on drop.
struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
}

// The instance is used from one thread at a time (the test moves it), as the standard allows.
unsafe impl Send for Fmu {}

impl Fmu {
    fn new(name: &str) -> Fmu {
        Self::try_new(name, oleostrut::GUID, fmi2Type_fmi2CoSimulation).expect("instantiate")
    }

    fn try_new(name: &str, guid: &str, kind: fmi2Type) -> Result<Fmu, Box<Log>> {
        let log = Box::new(Log::default());
        let functions = callbacks(&log);
        let (name, guid) = (c(name), c(guid));
        let c = unsafe {
            lib().fmi2Instantiate(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                ptr::null(),
                &functions,
                0,
                0,
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            Ok(Fmu { c, log })
        }
    }

    fn setup(&self, tolerance: Option<f64>) -> fmi2Status {
        unsafe {
            lib().fmi2SetupExperiment(
                self.c,
                tolerance.is_some() as i32,
                tolerance.unwrap_or(0.0),
                0.0,
                0,
                0.0,
            )
        }
    }
    fn enter(&self) -> fmi2Status {
        unsafe { lib().fmi2EnterInitializationMode(self.c) }
    }
    fn exit(&self) -> fmi2Status {
        unsafe { lib().fmi2ExitInitializationMode(self.c) }
    }
    /// Setup, initialization, ready to step.
    fn initialized(name: &str) -> Fmu {
        let f = Fmu::new(name);
        assert_eq!(f.setup(None), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.exit(), OK);
        f
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { lib().fmi2DoStep(self.c, t, h, 1) }
    }
    fn get(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) },
            OK,
            "get {r}: {:?}",
            self.log.texts()
        );
        v
    }
    fn try_get(&self, r: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) };
        (s, v)
    }
    fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { lib().fmi2SetReal(self.c, &r, 1, &v) }
    }
    fn set_int(&self, r: u32, v: i32) -> fmi2Status {
        unsafe { lib().fmi2SetInteger(self.c, &r, 1, &v) }
    }
    /// Steps from t0 by h for n steps, returning strut force after each step.
    fn run(&self, t0: f64, h: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let s = self.step(t0 + k as f64 * h, h);
                // The status contract (docs/oleostrut.md §16.3): the physical events of these
                // runs complete with fmi2OK.
                assert!(s == OK, "step {k}: {s} {:?}", self.log.texts());
                self.get(vr::STRUT_FORCE)
            })
            .collect()
    }
    fn state_bytes(&self) -> Vec<u8> {
        unsafe { serialized_state(lib(), self.c) }
    }
    fn restore_bytes(&self, bytes: &[u8]) -> fmi2Status {
        unsafe {
            let mut s: fmi2FMUstate = ptr::null_mut();
            let status = lib().fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            );
            if status != OK {
                assert!(s.is_null());
                return status;
            }
            let status = lib().fmi2SetFMUstate(self.c, s);
            assert_eq!(lib().fmi2FreeFMUstate(self.c, &mut s), OK);
            status
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { lib().fmi2FreeInstance(self.c) }
    }
}

#[test]
fn exports_every_co_simulation_function() {
    let l = lib();
    let present = [
        l.fmi2GetTypesPlatform.is_ok(),
        l.fmi2GetVersion.is_ok(),
        l.fmi2SetDebugLogging.is_ok(),
        l.fmi2Instantiate.is_ok(),
        l.fmi2FreeInstance.is_ok(),
        l.fmi2SetupExperiment.is_ok(),
        l.fmi2EnterInitializationMode.is_ok(),
        l.fmi2ExitInitializationMode.is_ok(),
        l.fmi2Terminate.is_ok(),
        l.fmi2Reset.is_ok(),
        l.fmi2GetReal.is_ok(),
        l.fmi2GetInteger.is_ok(),
        l.fmi2GetBoolean.is_ok(),
        l.fmi2GetString.is_ok(),
        l.fmi2SetReal.is_ok(),
        l.fmi2SetInteger.is_ok(),
        l.fmi2SetBoolean.is_ok(),
        l.fmi2SetString.is_ok(),
        l.fmi2GetFMUstate.is_ok(),
        l.fmi2SetFMUstate.is_ok(),
        l.fmi2FreeFMUstate.is_ok(),
        l.fmi2SerializedFMUstateSize.is_ok(),
        l.fmi2SerializeFMUstate.is_ok(),
        l.fmi2DeSerializeFMUstate.is_ok(),
        l.fmi2GetDirectionalDerivative.is_ok(),
        l.fmi2SetRealInputDerivatives.is_ok(),
        l.fmi2GetRealOutputDerivatives.is_ok(),
        l.fmi2DoStep.is_ok(),
        l.fmi2CancelStep.is_ok(),
        l.fmi2GetStatus.is_ok(),
        l.fmi2GetRealStatus.is_ok(),
        l.fmi2GetIntegerStatus.is_ok(),
        l.fmi2GetBooleanStatus.is_ok(),
        l.fmi2GetStringStatus.is_ok(),
    ];
    assert!(present.iter().all(|&p| p), "{present:?}");
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr(l.fmi2GetVersion())
                .to_str()
                .unwrap(),
            "2.0"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr(l.fmi2GetTypesPlatform())
                .to_str()
                .unwrap(),
            "default"
        );
    }
}

#[test]
fn instantiate_checks_guid_and_type_and_passes_environment_back() {
    let log = Fmu::try_new(
        "wrong",
        "{00000000-0000-0000-0000-000000000000}",
        fmi2Type_fmi2CoSimulation,
    )
    .err()
    .expect("refused");
    assert!(log.contains("GUID mismatch"), "{:?}", log.texts());
    let msgs = log.messages.lock().unwrap().clone();
    assert_eq!(msgs[0].instance, "wrong");
    assert_eq!(msgs[0].status, ERROR);
    assert_eq!(msgs[0].category, "logStatusError");
    // Model Exchange is accepted (tests/model_exchange.rs); an fmuType that is neither is not.
    let log = Fmu::try_new("neither", oleostrut::GUID, 7)
        .err()
        .expect("refused");
    assert!(
        log.contains("fmuType 7 is not an FMI 2.0 fmi2Type"),
        "{:?}",
        log.texts()
    );
    // A NULL logger is allowed; errors then go nowhere, but nothing crashes.
    let functions = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    let (name, guid) = (c("quiet"), c(oleostrut::GUID));
    unsafe {
        let inst = lib().fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &functions,
            0,
            0,
        );
        assert!(!inst.is_null());
        assert_eq!(lib().fmi2DoStep(inst, 0.0, 0.1, 1), ERROR); // illegal: not initialized
        lib().fmi2FreeInstance(inst);
        // A null instance name, GUID or callback table: no instance.
        let missing = [
            (
                "instanceName",
                ptr::null(),
                guid.as_ptr(),
                &functions as *const _,
            ),
            (
                "fmuGUID",
                name.as_ptr(),
                ptr::null(),
                &functions as *const _,
            ),
            ("functions", name.as_ptr(), guid.as_ptr(), ptr::null()),
        ];
        for (what, instance_name, fmu_guid, callbacks) in missing {
            let inst = lib().fmi2Instantiate(
                instance_name,
                fmi2Type_fmi2CoSimulation,
                fmu_guid,
                ptr::null(),
                callbacks,
                0,
                0,
            );
            assert!(
                inst.is_null(),
                "null {what}: fmi2Instantiate returned an instance"
            );
        }
    }
}

#[test]
fn call_sequence_is_enforced() {
    let f = Fmu::new("seq");
    assert_eq!(f.step(0.0, 1e-3), ERROR);
    assert!(
        f.log
            .contains("fmi2DoStep: illegal call sequence in state Instantiated"),
        "{:?}",
        f.log.texts()
    );
    assert_eq!(f.exit(), ERROR);
    assert!(f
        .log
        .contains("fmi2ExitInitializationMode: illegal call sequence in state Instantiated"));
    assert_eq!(f.try_get(vr::STRUT_FORCE).0, ERROR);
    assert_eq!(f.setup(Some(1e-6)), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.setup(None), ERROR);
    assert_eq!(f.enter(), ERROR);
    // Initial unknowns are available in Initialization Mode.
    let s0 = f.get(vr::STROKE);
    assert!(
        s0 < 0.0 && s0 > -1e-3,
        "touchdown stroke on the top-out stop: {s0}"
    );
    assert_eq!(f.exit(), OK);
    assert_eq!(f.exit(), ERROR);
    assert_eq!(unsafe { lib().fmi2CancelStep(f.c) }, ERROR);
    assert_eq!(f.step(0.0, 1e-3), OK);
    assert_eq!(unsafe { lib().fmi2Terminate(f.c) }, OK);
    assert_eq!(f.step(1e-3, 1e-3), ERROR);
    assert!(f.log.contains("illegal call sequence in state Terminated"));
    assert_eq!(f.set(vr::ROAD_HEIGHT, 0.0), ERROR);
    assert!(f.get(vr::STRUT_FORCE).is_finite()); // outputs stay readable
}

#[test]
fn bad_arguments_are_refused_and_change_nothing() {
    let f = Fmu::initialized("bad");
    f.run(0.0, 1e-3, 10);
    let before = f.state_bytes();
    let force = f.get(vr::STRUT_FORCE);
    // NaN and infinite inputs.
    assert_eq!(f.set(vr::ROAD_HEIGHT, f64::NAN), ERROR);
    assert!(
        f.log.contains("road.height = NaN is not a finite number"),
        "{:?}",
        f.log.texts()
    );
    assert_eq!(f.set(vr::ATTACHMENT_VELOCITY, f64::INFINITY), ERROR);
    // An array with one bad value is refused whole.
    let refs = [vr::ROAD_HEIGHT, vr::ROAD_RATE];
    let vals = [0.01, f64::NAN];
    assert_eq!(
        unsafe { lib().fmi2SetReal(f.c, refs.as_ptr(), 2, vals.as_ptr()) },
        ERROR
    );
    assert_eq!(f.get(vr::ROAD_HEIGHT), 0.0);
    // Unknown value references, wrong types.
    assert_eq!(f.set(9999, 1.0), ERROR);
    assert!(f.log.contains("unknown value reference 9999"));
    assert_eq!(f.try_get(vr::COUPLING).0, ERROR); // an Integer through fmi2GetReal
                                                  // Outputs, calculated and fixed parameters cannot be set now.
    assert_eq!(f.set(vr::STRUT_FORCE, 1.0), ERROR);
    assert!(f.log.contains("cannot set strut.force"));
    assert_eq!(f.set(vr::STATIC_STROKE, 1.0), ERROR);
    assert_eq!(f.set(vr::UPPER_MASS, 4000.0), ERROR);
    assert!(f
        .log
        .contains("cannot set fixed parameter upper.mass after initialization"));
    // Step arguments.
    assert_eq!(f.step(0.01, 0.0), ERROR);
    assert_eq!(f.step(0.01, -1e-3), ERROR);
    assert_eq!(f.step(0.01, f64::NAN), ERROR);
    assert_eq!(f.step(0.5, 1e-3), ERROR);
    assert!(f.log.contains("does not match the FMU time"));
    // NULL pointers.
    unsafe {
        assert_eq!(
            lib().fmi2GetReal(f.c, ptr::null(), 1, ptr::null_mut()),
            ERROR
        );
        assert_eq!(lib().fmi2SetReal(f.c, ptr::null(), 1, ptr::null()), ERROR);
        assert_eq!(
            lib().fmi2GetReal(ptr::null_mut(), ptr::null(), 0, ptr::null_mut()),
            ERROR
        );
        assert_eq!(lib().fmi2GetFMUstate(f.c, ptr::null_mut()), ERROR);
        assert_eq!(lib().fmi2SetFMUstate(f.c, ptr::null_mut()), ERROR);
        let mut t = 0.0;
        assert_eq!(
            lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            OK
        );
        assert!((t - 0.01).abs() < 1e-12);
    }
    assert_eq!(f.state_bytes(), before, "a refused call changed the state");
    assert_eq!(f.get(vr::STRUT_FORCE), force);
    // The instance continues normally.
    assert_eq!(f.step(0.01, 1e-3), OK);
}

#[test]
fn communication_point_tolerates_floating_point_noise() {
    let f = Fmu::initialized("noise");
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(f.step(t, 1e-3), OK);
        t += 1e-3; // accumulates 0.009999999999999998 after 10 steps
    }
    assert_ne!(t, 0.01);
    assert_eq!(f.step(t, 1e-3), OK);
}

#[test]
fn impossible_parameters_are_refused_at_exit_initialization() {
    let f = Fmu::new("params");
    assert_eq!(f.setup(None), OK);
    assert_eq!(f.enter(), OK);
    // Out of the declared range: refused at once.
    assert_eq!(f.set(vr::UPPER_MASS, -1.0), ERROR);
    assert!(
        f.log.contains("upper.mass = -1 kg is below its minimum 0"),
        "{:?}",
        f.log.texts()
    );
    assert_eq!(f.set_int(vr::COUPLING, 7), ERROR);
    // p_20 <= p_10 with a secondary chamber: refused when leaving Initialization Mode.
    assert_eq!(f.set(vr::SECONDARY_PRESSURE, 3.0e6), OK);
    assert_eq!(f.exit(), ERROR);
    assert!(
        f.log.contains("gas.secondary.pressure"),
        "{:?}",
        f.log.texts()
    );
    // Fix it and carry on from the same state.
    assert_eq!(f.set(vr::SECONDARY_PRESSURE, 8.295403319028711e6), OK);
    assert_eq!(f.exit(), OK);
    assert_eq!(f.step(0.0, 1e-3), OK);
}

#[test]
fn two_instances_with_different_parameters_are_independent() {
    let double = Fmu::initialized("double");
    let single = Fmu::new("single");
    assert_eq!(single.setup(None), OK);
    assert_eq!(single.enter(), OK);
    assert_eq!(single.set(vr::PRIMARY_VOLUME, 1.6084954386379742e-3), OK);
    assert_eq!(single.set(vr::PRIMARY_PRESSURE, 1927750.997056718), OK);
    assert_eq!(single.set(vr::SECONDARY_VOLUME, 0.0), OK);
    assert_eq!(single.exit(), OK);
    let reference = Fmu::initialized("reference");
    let mut fd = Vec::new();
    let mut fs = Vec::new();
    for k in 0..300 {
        let t = k as f64 * 1e-3;
        assert_eq!(double.step(t, 1e-3), OK);
        assert_eq!(single.step(t, 1e-3), OK);
        fd.push(double.get(vr::STRUT_FORCE));
        fs.push(single.get(vr::STRUT_FORCE));
    }
    let fr = reference.run(0.0, 1e-3, 300);
    assert_eq!(fd, fr, "interleaving another instance changed the result");
    assert!(
        fd.iter().zip(&fs).any(|(a, b)| (a - b).abs() > 1e3),
        "single and double stage should differ"
    );
    assert!((single.get(vr::STATIC_STROKE) - 0.220).abs() < 2e-3);
    assert!((double.get(vr::STATIC_STROKE) - 0.070).abs() < 2e-3);
}

#[test]
fn reset_returns_to_the_fresh_instance() {
    let fresh = Fmu::new("fresh");
    let fresh_bytes = fresh.state_bytes();
    let f = Fmu::initialized("reset");
    assert_eq!(f.set(vr::LIFT_FRACTION, 1.0), OK);
    f.run(0.0, 1e-3, 50);
    assert_eq!(unsafe { lib().fmi2Reset(f.c) }, OK);
    assert_eq!(f.state_bytes(), fresh_bytes);
    assert_eq!(f.setup(None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.get(vr::LIFT_FRACTION), 2.0 / 3.0);
    assert_eq!(f.exit(), OK);
    let again = f.run(0.0, 1e-3, 50);
    let reference = Fmu::initialized("ref").run(0.0, 1e-3, 50);
    assert_eq!(again, reference);
}

#[test]
fn fmu_state_round_trip_continues_bit_for_bit() {
    let f = Fmu::initialized("orig");
    f.run(0.0, 1e-3, 120);
    let bytes = f.state_bytes();
    let continued = f.run(0.12, 1e-3, 200);
    // Same instance, restored.
    assert_eq!(f.restore_bytes(&bytes), OK);
    assert_eq!(f.run(0.12, 1e-3, 200), continued);
    // A fresh instance, never initialized, restored from the bytes.
    let g = Fmu::new("copy");
    assert_eq!(g.restore_bytes(&bytes), OK);
    assert_eq!(g.run(0.12, 1e-3, 200), continued);
    // Get/Set without serialization, reusing the state object.
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(lib().fmi2GetFMUstate(f.c, &mut s), OK);
        let first = f.run(0.32, 1e-3, 10);
        assert_eq!(lib().fmi2GetFMUstate(f.c, &mut s), OK); // overwrites s
        assert_eq!(lib().fmi2SetFMUstate(f.c, s), OK);
        let second = f.run(0.33, 1e-3, 10);
        assert_ne!(first, second);
        assert_eq!(lib().fmi2FreeFMUstate(f.c, &mut s), OK);
    }
}

#[test]
fn bad_state_blobs_are_refused() {
    let f = Fmu::initialized("blob");
    f.run(0.0, 1e-3, 20);
    let bytes = f.state_bytes();
    let after = f.state_bytes();
    for n in [0, 1, 8, 20, bytes.len() / 2, bytes.len() - 1] {
        assert_eq!(f.restore_bytes(&bytes[..n]), ERROR, "truncated to {n}");
    }
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    assert_eq!(f.restore_bytes(&flipped), ERROR);
    assert!(f.log.contains("corrupted"));
    let mut version = bytes.clone();
    version[8] = 99;
    assert_eq!(f.restore_bytes(&version), ERROR);
    assert!(f.log.contains("version"));
    let mut other = bytes.clone();
    other[12] ^= 1; // inside the GUID
    assert_eq!(f.restore_bytes(&other), ERROR);
    assert_eq!(f.restore_bytes(b"not a state at all"), ERROR);
    assert_eq!(f.state_bytes(), after, "refused blobs changed the instance");
}

#[test]
fn two_threads_step_two_instances() {
    let reference = Fmu::initialized("ref").run(0.0, 1e-3, 500);
    let handles: Vec<_> = (0..2)
        .map(|i| {
            let f = Fmu::initialized(&format!("thread{i}"));
            std::thread::spawn(move || f.run(0.0, 1e-3, 500))
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), reference);
    }
}

#[test]
fn gas_collapse_gives_discard_with_status_queries() {
    // In attachment mode the airframe prescribes the strut's upper end. Driving it 1 m below
    // the wheel would need a negative gas volume: the step is discarded, the state kept.
    let f = Fmu::new("collapse");
    assert_eq!(f.setup(None), OK);
    assert_eq!(f.enter(), OK);
    assert_eq!(f.set_int(vr::COUPLING, 2), OK);
    assert_eq!(f.set_int(vr::INITIAL_CONDITION, 2), OK);
    assert_eq!(f.set(vr::ATTACHMENT_POSITION, -0.1), OK);
    assert_eq!(f.exit(), OK);
    assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.log.texts());
    assert_eq!(f.set(vr::ATTACHMENT_POSITION, -1.0), OK);
    assert_eq!(f.step(1e-3, 1e-3), DISCARD, "{:?}", f.log.texts());
    assert!(f.log.contains("gas volume"), "{:?}", f.log.texts());
    unsafe {
        let mut terminated = 0;
        assert_eq!(
            lib().fmi2GetBooleanStatus(f.c, fmi2StatusKind_fmi2Terminated, &mut terminated),
            OK
        );
        assert_eq!(terminated, 1);
    }
    assert_eq!(last_time(&f), 1e-3);
    assert_eq!(f.step(1e-3, 1e-3), ERROR); // no stepping after a discard
    assert_eq!(f.set(vr::ATTACHMENT_POSITION, -0.1), ERROR);
    assert!(f.get(vr::LOWER_POSITION).is_finite());
    assert_eq!(unsafe { lib().fmi2Terminate(f.c) }, OK);
}

fn last_time(f: &Fmu) -> f64 {
    let mut t = 0.0;
    unsafe { lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
    t
}

#[test]
fn debug_logging_categories_are_honoured() {
    let f = Fmu::initialized("logging");
    f.run(0.0, 1e-3, 30);
    assert!(
        !f.log
            .messages
            .lock()
            .unwrap()
            .iter()
            .any(|m| m.category == "logEvents"),
        "events are off by default"
    );
    let events = [c("logEvents")];
    let ptrs = [events[0].as_ptr()];
    assert_eq!(
        unsafe { lib().fmi2SetDebugLogging(f.c, 1, 1, ptrs.as_ptr()) },
        OK
    );
    f.run(0.03, 1e-3, 300);
    assert!(
        f.log
            .messages
            .lock()
            .unwrap()
            .iter()
            .any(|m| m.category == "logEvents" && m.text.contains("break-over")),
        "{:?}",
        f.log.texts()
    );
    let bogus = [c("logNonsense")];
    let ptrs = [bogus[0].as_ptr()];
    assert_eq!(
        unsafe { lib().fmi2SetDebugLogging(f.c, 1, 1, ptrs.as_ptr()) },
        ERROR
    );
    // Switching errors off silences them.
    assert_eq!(
        unsafe { lib().fmi2SetDebugLogging(f.c, 0, 0, ptr::null()) },
        OK
    );
    f.log.clear();
    assert_eq!(f.set(9999, 0.0), ERROR);
    assert!(f.log.texts().is_empty());
}

#[test]
fn input_and_output_derivatives() {
    let f = Fmu::initialized("derivatives");
    f.run(0.0, 1e-3, 40);
    unsafe {
        let refs = [vr::STROKE, vr::LOWER_POSITION];
        let orders = [1, 1];
        let mut d = [0.0; 2];
        assert_eq!(
            lib().fmi2GetRealOutputDerivatives(
                f.c,
                refs.as_ptr(),
                2,
                orders.as_ptr(),
                d.as_mut_ptr()
            ),
            OK
        );
        let rate = f.get(vr::STROKE_RATE);
        assert!(
            (d[0] - rate).abs() < 1e-6 * rate.abs().max(1.0),
            "d stroke/dt {} vs stroke rate {rate}",
            d[0]
        );
        assert!((d[1] - f.get(vr::LOWER_VELOCITY)).abs() < 1e-6);
        let two = [2];
        assert_eq!(
            lib().fmi2GetRealOutputDerivatives(f.c, refs.as_ptr(), 1, two.as_ptr(), d.as_mut_ptr()),
            ERROR
        );
        let inputs = [vr::ROAD_HEIGHT];
        let one = [1];
        assert_eq!(
            lib().fmi2SetRealInputDerivatives(
                f.c,
                inputs.as_ptr(),
                1,
                one.as_ptr(),
                [0.1].as_ptr()
            ),
            OK
        );
        assert_eq!(
            lib().fmi2SetRealInputDerivatives(
                f.c,
                [vr::STRUT_FORCE].as_ptr(),
                1,
                one.as_ptr(),
                [0.1].as_ptr()
            ),
            ERROR
        );
    }
}
