//! libFuzzer target: the input bytes are decoded into a sequence of FMI 2.0 calls on up to
//! three instances, and every call is checked by the oracle of `tests/fuzz_driver` (the same
//! driver the seeded CI run uses). The C functions are linked in from the `oleostrut` rlib,
//! so that libFuzzer's coverage instrumentation sees the FMU's code.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

use oleostrut_fuzz_driver::{linked_functions, Config, Driver, Functions};

fn functions() -> &'static Functions {
    static F: OnceLock<Functions> = OnceLock::new();
    F.get_or_init(|| linked_functions!(oleostrut))
}

fuzz_target!(|data: &[u8]| {
    Driver::new(functions(), data, Config::LIBFUZZER).run();
});
