// The export list of an FMU library: the 44 functions of the FMI 2.0 standard (`fmi2Functions.h`)
// that [`export_fmi2!`](crate::export_fmi2) defines, and nothing else.
//
// This file is self-contained (no `use`, no dependency) so that a model's `build.rs` can
// `include!` it and pass the list to the linker of its `cdylib` without building this crate for
// the host (which would run bindgen once more):
// ```ignore
// include!("../fmi2-export/src/symbols.rs");
// fn main() { fmi2_export_link_args(); }
// ```
// Without the list, a Rust `cdylib` built by zig's linker (windows-gnu, macOS) exports every
// Rust symbol, and on every platform the foreign `callback_log` of `fmi-sys` is exported beside
// the FMI functions (a master that loads with global binding can clash with it).

/// The FMI 2.0 functions an FMU exports: the common and Co-Simulation ones, and the ten of
/// Model Exchange (answering fmi2Error for a model that has no Model Exchange interface).
pub const FMI2_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// `#[no_mangle]` functions of dependencies that rustc would export from a `cdylib` too (its own
/// version script lists every `#[no_mangle]` item of every crate): named `local` explicitly in
/// the ELF version script, since an exact name in rustc's `global` list beats a `local: *`.
/// `callback_log`: fmi-sys's logger trampoline (src/fmi2/logger.rs), which the FMU never uses.
pub const FOREIGN_NO_MANGLE: [&str; 1] = ["callback_log"];

/// For a model's `build.rs`: writes the export list in the form the target's linker reads into
/// `$OUT_DIR` and passes it to the `cdylib` link (`cargo:rustc-cdylib-link-arg`):
/// - ELF: a version script `{ global: fmi2...; local: *; };`,
/// - Mach-O: `-exported_symbols_list` (names with the leading underscore; see just below),
/// - PE (windows-gnu): a module-definition file `EXPORTS fmi2...`, which replaces the export-all
///   default of the MinGW linker (rustc's own .def file is dropped by cargo-zigbuild).
///
/// Returns the file written, or `None` for a target with none of these linkers (MSVC exports
/// only what rustc lists).
#[allow(dead_code)]
pub fn fmi2_export_link_args() -> Option<std::path::PathBuf> {
    let env = |name: &str| std::env::var(name).unwrap_or_default();
    let out = std::path::PathBuf::from(env("OUT_DIR"));
    let (os, target_env) = (env("CARGO_CFG_TARGET_OS"), env("CARGO_CFG_TARGET_ENV"));
    let (file, text, arg) = if os == "macos" || os == "ios" {
        // In the C-driver form (rustc's default for Apple); zig's Mach-O linker ignores it, so
        // scripts/cross.sh links darwin64 with ld64.lld (scripts/darwin-ld.sh, docs §19).
        let path = out.join("fmi2-exports.txt");
        let text: String = FMI2_FUNCTIONS.iter().map(|f| format!("_{f}\n")).collect();
        let arg = format!("-Wl,-exported_symbols_list,{}", path.display());
        (path, text, arg)
    } else if os == "windows" {
        if target_env == "msvc" {
            return None;
        }
        let path = out.join("fmi2-exports.def");
        let text: String = std::iter::once("EXPORTS\n".to_owned())
            .chain(FMI2_FUNCTIONS.iter().map(|f| format!("    {f}\n")))
            .collect();
        let arg = path.display().to_string();
        (path, text, arg)
    } else {
        let path = out.join("fmi2-exports.map");
        let names: String = FMI2_FUNCTIONS
            .iter()
            .map(|f| format!("    {f};\n"))
            .collect();
        let hidden: String = FOREIGN_NO_MANGLE
            .iter()
            .map(|f| format!("    {f};\n"))
            .collect();
        let text = format!("{{\n  global:\n{names}  local:\n{hidden}    *;\n}};\n");
        let arg = format!("-Wl,--version-script={}", path.display());
        (path, text, arg)
    };
    std::fs::write(&file, text)
        .unwrap_or_else(|e| panic!("cannot write the export list {}: {e}", file.display()));
    println!("cargo:rustc-cdylib-link-arg={arg}");
    Some(file)
}
