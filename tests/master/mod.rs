//! A minimal FMI 2.0 master over the built library's exported symbols, shared by the
//! robustness tests (`abuse.rs`, `parameters_api.rs`, `memory.rs`).
//!
//! Types come from `fmi2_test_support` and the variable table from its crate `oleostrut-table`.

#![allow(dead_code)]

use std::sync::OnceLock;

pub use fmi2_test_support::*;

pub use oleostrut_table::{vr, VARIABLES};

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;

pub fn lib() -> &'static Fmi2Binding {
    static LIB: OnceLock<Fmi2Binding> = OnceLock::new();
    LIB.get_or_init(|| load("oleostrut"))
}

/// An instance with its own log; freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    /// The master's time (accumulated `t += h`, as masters do).
    pub t: f64,
}

unsafe impl Send for Fmu {}

impl Fmu {
    pub fn new(name: &str) -> Fmu {
        let log = Box::new(Log::default());
        let functions = callbacks(&log);
        let c = instantiate(lib(), name, oleostrut::GUID, &functions);
        assert!(!c.is_null(), "instantiate: {:?}", log.texts());
        Fmu { c, log, t: 0.0 }
    }

    /// Instantiated, experiment set up and in Initialization Mode.
    pub fn initializing(name: &str, tolerance: Option<f64>) -> Fmu {
        let f = Fmu::new(name);
        let s = unsafe { setup_experiment(lib(), f.c, tolerance) };
        assert_eq!(s, OK);
        assert_eq!(unsafe { lib().fmi2EnterInitializationMode(f.c) }, OK);
        f
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { lib().fmi2ExitInitializationMode(self.c) }
    }

    /// In Initialization Mode with `reals` and `integers` set, then initialized.
    pub fn with(name: &str, reals: &[(u32, f64)], integers: &[(u32, i32)]) -> Fmu {
        let f = Fmu::initializing(name, None);
        for &(r, x) in reals {
            assert_eq!(f.set(r, x), OK, "set {r} = {x}: {:?}", f.log.texts());
        }
        for &(r, x) in integers {
            assert_eq!(f.set_int(r, x), OK, "set {r} = {x}: {:?}", f.log.texts());
        }
        assert_eq!(f.exit(), OK, "{:?}", f.log.texts());
        f
    }

    pub fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { lib().fmi2SetReal(self.c, &r, 1, &v) }
    }
    pub fn set_int(&self, r: u32, v: i32) -> fmi2Status {
        unsafe { lib().fmi2SetInteger(self.c, &r, 1, &v) }
    }
    pub fn try_get(&self, r: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { lib().fmi2GetReal(self.c, &r, 1, &mut v) };
        (s, v)
    }
    pub fn get(&self, r: u32) -> f64 {
        let (s, v) = self.try_get(r);
        assert_eq!(s, OK, "get {r}: {:?}", self.log.texts().last());
        assert!(v.is_finite(), "get {r} = {v}");
        v
    }
    pub fn get_bool(&self, r: u32) -> bool {
        let mut v = -1;
        assert_eq!(unsafe { lib().fmi2GetBoolean(self.c, &r, 1, &mut v) }, OK);
        v != 0
    }
    /// One communication step from the master's time; advances it on success.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let s = unsafe { lib().fmi2DoStep(self.c, self.t, h, 1) };
        if s == OK || s == WARNING {
            self.t += h;
        }
        s
    }
    /// A step that must complete (OK or Warning).
    pub fn advance(&mut self, h: f64) -> fmi2Status {
        let s = self.step(h);
        assert!(
            s == OK || s == WARNING,
            "step at t = {}: status {s}: {:?}",
            self.t,
            self.log.texts().last()
        );
        s
    }
    pub fn last_successful_time(&self) -> f64 {
        let mut t = f64::NAN;
        unsafe { lib().fmi2GetRealStatus(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) };
        t
    }
    pub fn terminated(&self) -> bool {
        let mut b = -1;
        unsafe { lib().fmi2GetBooleanStatus(self.c, fmi2StatusKind_fmi2Terminated, &mut b) };
        b == 1
    }
    /// Every Real output read in one call: all must be OK and finite.
    pub fn all_outputs_finite(&self) {
        let refs: Vec<u32> = VARIABLES
            .iter()
            .filter(|v| v.causality == model_description::Causality::Output)
            .filter(|v| v.base_type() == model_description::BaseType::Real)
            .map(|v| v.value_reference)
            .collect();
        let mut vals = vec![f64::NAN; refs.len()];
        let s = unsafe { lib().fmi2GetReal(self.c, refs.as_ptr(), refs.len(), vals.as_mut_ptr()) };
        assert_eq!(
            s,
            OK,
            "outputs at t = {}: {:?}",
            self.t,
            self.log.texts().last()
        );
        for (r, x) in refs.iter().zip(&vals) {
            assert!(x.is_finite(), "output {r} = {x} at t = {}", self.t);
        }
    }
    pub fn warnings(&self) -> Vec<String> {
        self.log
            .messages
            .lock()
            .unwrap()
            .iter()
            .filter(|m| m.status == WARNING)
            .map(|m| m.text.clone())
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { lib().fmi2FreeInstance(self.c) }
    }
}

/// Start value of a Real variable from the table.
pub fn start(r: u32) -> f64 {
    VARIABLES
        .iter()
        .find(|v| v.value_reference == r)
        .and_then(|v| v.start_real())
        .expect("a Real with a start value")
}
