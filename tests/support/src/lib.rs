//! Drives an FMI 2.0 Co-Simulation binary through its exported C symbols, as a master would,
//! and records what it logs, per component environment (feature `fmi`, the default). Without
//! it (the Windows runner tests/windows, built for a target where fmi-sys's bindgen step does
//! not run) only the plain C helpers below remain.

use std::ffi::{c_char, CStr};

#[cfg(feature = "fmi")]
mod harness;
#[cfg(feature = "fmi")]
pub use harness::*;

/// The text of a NUL-terminated C string the FMU passed (lossy UTF-8), `None` for NULL.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that outlives the call.
pub unsafe fn c_text(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}
