//! Messages to the importer through its `fmi2CallbackLogger`, filtered by log category.
//!
//! Another standard's layer over this one (fmi3-export wraps this layer's instances) routes the
//! messages to its own master's callback through a [`Sink`], given with [`with_sink`] around
//! the instantiation: the same filtering, the same messages, another C signature.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::rc::Rc;

use super::sys;

/// Standard FMI 2.0 category names used by this layer; a model must declare them all.
pub use model_description::log_category::{ALL, DISCARD, ERROR, EVENTS, FATAL, WARNING};
pub const REQUIRED_CATEGORIES: [&str; 6] = [EVENTS, WARNING, DISCARD, ERROR, FATAL, ALL];

/// Where the messages of a [`Logger`] go other than to an `fmi2CallbackLogger`: called with the
/// status, the category and the message (statuses numbered as fmi2Status; fmi3Status numbers
/// its five the same).
pub type Sink = Rc<dyn Fn(sys::fmi2Status, &CStr, &CStr)>;

thread_local! {
    /// The sink the next [`Logger::new`] on this thread takes instead of its callback.
    static NEXT_SINK: RefCell<Option<Sink>> = const { RefCell::new(None) };
}

/// Runs `body` (an instantiation) so that the [`Logger`] it creates sends to `sink`.
pub fn with_sink<R>(sink: Sink, body: impl FnOnce() -> R) -> R {
    NEXT_SINK.with(|next| *next.borrow_mut() = Some(sink));
    let result = body();
    NEXT_SINK.with(|next| next.borrow_mut().take());
    result
}

/// The importer's logger, the instance name and the enabled categories.
pub struct Logger {
    callback: sys::fmi2CallbackLogger,
    environment: sys::fmi2ComponentEnvironment,
    sink: Option<Sink>,
    instance_name: CString,
    categories: Vec<(CString, bool)>,
}

/// The message of a caught panic, for the log.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    match (
        payload.downcast_ref::<&str>(),
        payload.downcast_ref::<String>(),
    ) {
        (Some(s), _) => (*s).to_owned(),
        (_, Some(s)) => s.clone(),
        _ => "unknown panic".to_owned(),
    }
}

/// Turns arbitrary text into a C string, replacing interior NUL bytes.
pub fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\u{FFFD}")).expect("NUL bytes were replaced")
}

impl Logger {
    /// With `logging_on` every category is enabled; otherwise only warnings, discards, errors
    /// and fatal errors are reported, so that a master never misses why a call failed.
    pub fn new(
        callback: sys::fmi2CallbackLogger,
        environment: sys::fmi2ComponentEnvironment,
        instance_name: &str,
        category_names: &[&str],
        logging_on: bool,
    ) -> Logger {
        let categories = category_names
            .iter()
            .map(|&name| {
                let on = logging_on || matches!(name, WARNING | DISCARD | ERROR | FATAL);
                (c_string(name), on)
            })
            .collect();
        Logger {
            callback,
            environment,
            sink: NEXT_SINK.with(|next| next.borrow_mut().take()),
            instance_name: c_string(instance_name),
            categories,
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// fmi2SetDebugLogging: `names` empty means every category.
    pub fn set_categories(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        if let Some(unknown) = names.iter().find(|n| {
            !self
                .categories
                .iter()
                .any(|(c, _)| c.to_bytes() == n.as_bytes())
        }) {
            return Err(format!("unknown log category \"{unknown}\""));
        }
        let all = names.is_empty() || names.contains(&ALL);
        for (name, enabled) in &mut self.categories {
            if all || names.iter().any(|n| n.as_bytes() == name.to_bytes()) {
                *enabled = on;
            }
        }
        Ok(())
    }

    fn enabled(&self, category: &str) -> Option<&CString> {
        self.categories
            .iter()
            .find(|(name, on)| *on && name.to_bytes() == category.as_bytes())
            .map(|(name, _)| name)
    }

    /// Sends `message` as `("%s", message)`, so that `%` in it is never interpreted.
    pub fn log(&self, status: sys::fmi2Status, category: &str, message: &str) {
        let Some(category) = self.enabled(category) else {
            return;
        };
        if let Some(sink) = &self.sink {
            return sink(status, category, &c_string(message));
        }
        let Some(callback) = self.callback else {
            return;
        };
        let message = c_string(message);
        // SAFETY: the importer promised a valid callback for the lifetime of the instance;
        // every pointer passed is a NUL-terminated string that outlives the call.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr() as *const c_char,
                message.as_ptr(),
            );
        }
    }

    pub fn event(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2OK, EVENTS, message);
    }
    pub fn warning(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Warning, WARNING, message);
    }
    pub fn discard(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Discard, DISCARD, message);
    }
    pub fn error(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Error, ERROR, message);
    }
    pub fn fatal(&self, message: &str) {
        self.log(sys::fmi2Status_fmi2Fatal, FATAL, message);
    }
}
