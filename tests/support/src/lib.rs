//! Drives an FMI 2.0 Co-Simulation binary through its exported C symbols, as a master would,
//! and records what it logs, per component environment.

use std::ffi::{c_char, c_void, CStr, CString};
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
    let text = |p: *const c_char| {
        if p.is_null() {
            String::from("<NULL>")
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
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
