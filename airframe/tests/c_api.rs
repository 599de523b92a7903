//! Airframe's C API through the exported symbols of the built library: instantiation checks,
//! the exact step, parameter refusal, discard with status, FMU-state round trip and refusal
//! of bad blobs. (The state machine and argument checks are the shared fmi2-export layer's,
//! tested in depth through OleoStrut in tests/c_api.rs of the workspace root.)

use std::ptr;

use airframe::variables::{vr, MODEL_INFO, VARIABLES};
use fmi2_test_support::*;

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

fn lib() -> &'static Fmi2Binding {
    loaded("airframe")
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
}

impl Fmu {
    fn try_new(guid: &str) -> Result<Fmu, Box<Log>> {
        let log = Box::new(Log::default());
        let functions = callbacks(&log);
        let comp = instantiate(lib(), "airframe", guid, &functions);
        if comp.is_null() {
            Err(log)
        } else {
            Ok(Fmu { c: comp, log })
        }
    }
    fn new() -> Fmu {
        Self::try_new(airframe::GUID).expect("instantiate")
    }
    fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { lib().fmi2SetReal(self.c, &r, 1, &v) }
    }
    fn get(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) }, OK);
        v
    }
    fn init(&self) -> fmi2Status {
        unsafe {
            assert_eq!(lib().fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(lib().fmi2EnterInitializationMode(self.c), OK);
            lib().fmi2ExitInitializationMode(self.c)
        }
    }
    /// A new instance with one parameter set, and the status of its initialization.
    fn initialized_with(r: u32, v: f64) -> (Fmu, fmi2Status) {
        let f = Fmu::new();
        assert_eq!(f.set(r, v), OK);
        let status = f.init();
        (f, status)
    }
    /// `fmi2DeSerializeFMUstate` of `bytes`: the status and the state it made.
    fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = ptr::null_mut();
        let p = bytes.as_ptr() as *const fmi2Byte;
        let status = unsafe { lib().fmi2DeSerializeFMUstate(self.c, p, bytes.len(), &mut state) };
        (status, state)
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { lib().fmi2DoStep(self.c, t, h, 1) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { lib().fmi2FreeInstance(self.c) }
    }
}

#[test]
fn the_embedded_description_names_every_variable() {
    let xml = airframe::MODEL_DESCRIPTION_XML;
    assert!(xml.contains(airframe::GUID));
    assert!(xml.contains(&format!(
        "modelIdentifier=\"{}\"",
        MODEL_INFO.model_identifier
    )));
    for v in VARIABLES {
        assert!(xml.contains(&format!("name=\"{}\"", v.name)), "{}", v.name);
    }
}

#[test]
fn wrong_guid_is_refused() {
    let log = Fmu::try_new("{00000000-0000-0000-0000-000000000000}")
        .err()
        .expect("NULL");
    assert!(log.contains("GUID"), "{:?}", log.texts());
}

#[test]
fn a_step_is_the_exact_solution() {
    let (f, status) = Fmu::initialized_with(vr::INITIAL_PITCH, 0.01);
    assert_eq!(status, OK);
    let forces = [1.0e4, 2.0e4, 3.0e4];
    for (i, &x) in forces.iter().enumerate() {
        assert_eq!(f.set(vr::gear(i + 1, vr::GEAR_FORCE), x), OK);
    }
    let z0 = f.get(vr::HEAVE_POSITION);
    let h = 0.05;
    assert_eq!(f.step(0.0, h), OK);
    let a = forces.iter().sum::<f64>() / 8700.0 - 9.80665 / 3.0;
    let z = z0 - 3.05 * h + 0.5 * a * h * h;
    assert!((f.get(vr::HEAVE_POSITION) - z).abs() < 1e-15);
    let theta = 0.01 + 0.5 * (3.5 * 1e4 - 0.85 * 5e4) / 45000.0 * h * h;
    assert!((f.get(vr::PITCH_ANGLE) - theta).abs() < 1e-16);
    assert!(f.get(vr::ENERGY_BALANCE_ERROR).abs() < 1e-9);
    // Fixed parameters cannot change any more; the inputs can.
    assert_eq!(f.set(vr::MASS, 1.0), ERROR);
    assert_eq!(f.set(vr::gear(1, vr::GEAR_FORCE), f64::NAN), ERROR);
    assert!(f.log.contains("not a finite number"), "{:?}", f.log.texts());
}

#[test]
fn impossible_parameters_name_the_parameter() {
    let (f, status) = Fmu::initialized_with(vr::INERTIA_PITCH, 0.0);
    assert_eq!(status, ERROR);
    assert!(f.log.contains("inertia.pitch"), "{:?}", f.log.texts());
}

#[test]
fn beyond_the_small_angle_limit_the_step_is_discarded() {
    let (f, status) = Fmu::initialized_with(vr::INITIAL_ROLL_RATE, 1.0);
    assert_eq!(status, OK);
    assert_eq!(f.step(0.0, 0.3), OK);
    assert_eq!(f.step(0.3, 0.1), DISCARD);
    assert!(f.log.contains("small-angle"), "{:?}", f.log.texts());
    let mut terminated = 0;
    let mut last = f64::NAN;
    unsafe {
        assert_eq!(
            lib().fmi2GetBooleanStatus(f.c, fmi2StatusKind_fmi2Terminated, &mut terminated),
            OK
        );
        assert_eq!(
            lib().fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut last),
            OK
        );
    }
    assert_eq!(terminated, 1);
    assert_eq!(last, 0.3);
    assert!((f.get(vr::ROLL_ANGLE) - 0.3).abs() < 1e-15);
}

#[test]
fn serialized_state_continues_bit_for_bit_and_bad_blobs_are_refused() {
    let a = Fmu::new();
    assert_eq!(a.init(), OK);
    assert_eq!(a.set(vr::gear(2, vr::GEAR_FORCE), 5e4), OK);
    assert_eq!(a.step(0.0, 0.01), OK);
    let mut state: fmi2FMUstate = ptr::null_mut();
    let bytes = unsafe {
        assert_eq!(lib().fmi2GetFMUstate(a.c, &mut state), OK);
        let bytes = serialize_state(lib(), a.c, state);
        assert_eq!(lib().fmi2FreeFMUstate(a.c, &mut state), OK);
        bytes
    };
    let size = bytes.len();
    assert_eq!(a.step(0.01, 0.02), OK);

    let b = Fmu::new();
    let (status, mut restored) = b.deserialize(&bytes[..size]);
    assert_eq!(status, OK);
    unsafe {
        assert_eq!(lib().fmi2SetFMUstate(b.c, restored), OK);
        assert_eq!(lib().fmi2FreeFMUstate(b.c, &mut restored), OK);
    }
    for cut in [0, 10, size / 2, size - 1] {
        let (status, _) = b.deserialize(&bytes[..cut]);
        assert_eq!(status, ERROR, "the first {cut} of {size} bytes");
    }
    assert_eq!(b.step(0.01, 0.02), OK);
    for r in [
        vr::HEAVE_POSITION,
        vr::PITCH_RATE,
        vr::ROLL_ANGLE,
        vr::ENERGY_GEAR_WORK,
    ] {
        assert_eq!(a.get(r).to_bits(), b.get(r).to_bits());
    }
}
