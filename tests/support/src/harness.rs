//! The harness proper (feature `fmi`): loading a binary through its symbols, the callbacks and
//! the recorded log.

use std::ffi::{c_char, c_void, CString};

use crate::c_text;
use std::path::PathBuf;
use std::sync::Mutex;

pub use fmi_sys::fmi2::*;

/// One logged message.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub text: String,
}

/// What a [`Log`] collects; it is the component environment passed to the FMU.
#[derive(Debug, Default)]
pub struct Log {
    pub messages: Mutex<Vec<Message>>,
}

impl Log {
    pub fn texts(&self) -> Vec<String> {
        self.messages
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.text.clone())
            .collect()
    }
    pub fn contains(&self, needle: &str) -> bool {
        self.texts().iter().any(|t| t.contains(needle))
    }
    pub fn clear(&self) {
        self.messages.lock().unwrap().clear();
    }
}

extern "C" {
    fn fmi2_test_logger(
        env: *mut c_void,
        instance: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        format: fmi2String,
        ...
    );
}

/// Called from the C logger with the formatted message.
///
/// # Safety
/// `env` is the `Log` given to `fmi2Instantiate`; strings are NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi2_test_log_sink(
    env: *mut c_void,
    instance: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p| c_text(p).unwrap_or_else(|| String::from("<NULL>"));
    let log = &*(env as *const Log);
    log.messages.lock().unwrap().push(Message {
        instance: text(instance),
        status,
        category: text(category),
        text: text(message),
    });
}

/// The library next to the test executable (`target/<profile>/lib<name>.so`).
pub fn library_path(name: &str) -> PathBuf {
    // `cargo test` builds the cdylib into target/<profile>/deps, next to the test executable;
    // only `cargo build` also copies it up to target/<profile>. The deps copy is the fresh one.
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("target/<profile>/deps");
    // lib<name>.so; <name>.dll when the tests are built for Windows (scripts/windows.sh, Wine).
    let file = format!(
        "{}{name}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let candidates = [
        deps.join(&file),
        deps.parent().expect("target/<profile>").join(&file),
    ];
    candidates
        .iter()
        .find(|p| p.exists())
        .cloned()
        .unwrap_or_else(|| {
            panic!(
                "{} not found: build the cdylib first",
                candidates[1].display()
            )
        })
}

/// Loads the FMI 2.0 functions of a binary.
pub fn load(name: &str) -> Fmi2Binding {
    // SAFETY: loading a library runs its initialisers; ours has none beyond Rust's.
    unsafe { Fmi2Binding::new(library_path(name)).expect("load FMU binary") }
}

/// Callbacks whose logger records into `log` (which must outlive the instance).
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi2_test_logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

pub fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// `fmi2Instantiate` of a Co-Simulation instance as the tests' masters make it: no resource
/// location, not visible, logging off. NULL when refused (the reason is in the log behind
/// `functions`).
pub fn instantiate(
    lib: &Fmi2Binding,
    name: &str,
    guid: &str,
    functions: &fmi2CallbackFunctions,
) -> fmi2Component {
    instantiate_as(lib, name, guid, fmi2Type_fmi2CoSimulation, functions, false)
}

/// `fmi2Instantiate` as [`instantiate`], for the interface `kind` and with `logging_on`.
pub fn instantiate_as(
    lib: &Fmi2Binding,
    name: &str,
    guid: &str,
    kind: fmi2Type,
    functions: &fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    let (name, guid) = (c(name), c(guid));
    // SAFETY: the strings and callbacks are valid for the call; FMI 2.0 copies what it keeps.
    unsafe {
        lib.fmi2Instantiate(
            name.as_ptr(),
            kind,
            guid.as_ptr(),
            std::ptr::null(),
            functions,
            0,
            logging_on as fmi2Boolean,
        )
    }
}

/// `fmi2SetupExperiment` from time 0 with no stop time, declaring `tolerance` when it is given.
///
/// # Safety
/// `c` must be a live instance of `lib`.
pub unsafe fn setup_experiment(
    lib: &Fmi2Binding,
    c: fmi2Component,
    tolerance: Option<f64>,
) -> fmi2Status {
    lib.fmi2SetupExperiment(
        c,
        tolerance.is_some() as i32,
        tolerance.unwrap_or(0.0),
        0.0,
        0,
        0.0,
    )
}

/// The bytes of `fmi2SerializeFMUstate` for `state`, asserting that the size query and the
/// serialization both return fmi2OK.
///
/// # Safety
/// `c` must be a live instance of `lib` and `state` one of its FMU states.
pub unsafe fn serialize_state(lib: &Fmi2Binding, c: fmi2Component, state: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    let ok = fmi2Status_fmi2OK;
    assert_eq!(lib.fmi2SerializedFMUstateSize(c, state, &mut size), ok);
    let mut bytes = vec![0u8; size];
    let status = lib.fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size);
    assert_eq!(status, ok, "fmi2SerializeFMUstate of {size} bytes");
    bytes
}

/// The binary `name`, loaded once per process and kept (instances may outlive any scope).
pub fn loaded(name: &str) -> &'static Fmi2Binding {
    static LOADED: Mutex<Vec<(String, &'static Fmi2Binding)>> = Mutex::new(Vec::new());
    let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, binding)) = loaded.iter().find(|(n, _)| n == name) {
        return binding;
    }
    let binding: &'static Fmi2Binding = Box::leak(Box::new(load(name)));
    loaded.push((name.to_owned(), binding));
    binding
}

/// The serialized FMU state of instance `c` (taken, serialized and freed, each checked to be
/// fmi2OK), for byte comparisons and restores.
///
/// # Safety
/// `c` is a live instance of `lib`.
pub unsafe fn serialized_state(lib: &Fmi2Binding, c: fmi2Component) -> Vec<u8> {
    let ok = fmi2Status_fmi2OK;
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(lib.fmi2GetFMUstate(c, &mut st), ok);
    let mut n = 0usize;
    assert_eq!(lib.fmi2SerializedFMUstateSize(c, st, &mut n), ok);
    let mut bytes = vec![0u8; n];
    assert_eq!(
        lib.fmi2SerializeFMUstate(c, st, bytes.as_mut_ptr() as *mut fmi2Byte, n),
        ok
    );
    assert_eq!(lib.fmi2FreeFMUstate(c, &mut st), ok);
    assert!(
        st.is_null(),
        "fmi2FreeFMUstate leaves the state pointer set"
    );
    bytes
}
