// The export list of an FMI 3.0 library: every function of `fmi3Functions.h` (FMI 3.0.x), which
// [`export_fmi3!`](crate::export_fmi3) defines (a master may look up any of them, whatever the
// interface it uses), and nothing else.
//
// Self-contained like fmi2-export/src/symbols.rs, so that a model's `build.rs` can `include!`
// both: the FMI 2.0 file writes the export list in the form the target's linker reads, and
// [`fmi3_retarget_export_list`] puts the FMI 3.0 names in the place of the FMI 2.0 ones, so
// the linker specifics live in one place:
// ```ignore
// include!("../fmi2-export/src/symbols.rs");
// include!("../fmi3-export/src/symbols.rs");
// fn main() {
//     if let Some(list) = fmi2_export_link_args() {
//         fmi3_retarget_export_list(&list, &FMI2_FUNCTIONS);
//     }
// }
// ```

/// The FMI 3.0 functions an FMI 3.0 library exports.
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// Rewrites an export list written for the FMI 2.0 functions `fmi2_names` (any linker's form:
/// one name a line, with that form's prefix and suffix) into the same list of the FMI 3.0
/// functions: the first line naming an FMI 2.0 function becomes one line per FMI 3.0 function,
/// the other such lines are dropped, every other line is kept.
#[allow(dead_code)]
pub fn fmi3_retarget_export_list(file: &std::path::Path, fmi2_names: &[&str]) {
    let text = std::fs::read_to_string(file)
        .unwrap_or_else(|e| panic!("cannot read the export list {}: {e}", file.display()));
    let mut out = String::new();
    let mut written = false;
    for line in text.lines() {
        let named = fmi2_names.iter().find_map(|n| {
            let at = line.find(n)?;
            let rest = &line[at + n.len()..];
            // An exact name: `fmi2GetReal` must not match `fmi2GetRealStatus`.
            (!rest.starts_with(|c: char| c.is_ascii_alphanumeric())).then(|| (&line[..at], rest))
        });
        match named {
            Some((prefix, suffix)) if !written => {
                for f in FMI3_FUNCTIONS {
                    out.push_str(&format!("{prefix}{f}{suffix}\n"));
                }
                written = true;
            }
            Some(_) => {}
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    std::fs::write(file, out)
        .unwrap_or_else(|e| panic!("cannot write the export list {}: {e}", file.display()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_fmi2_export_list_becomes_the_fmi3_one() {
        let file = std::env::temp_dir().join(format!("fmi3-exports-{}.map", std::process::id()));
        let fmi2 = ["fmi2GetReal", "fmi2GetRealStatus", "fmi2DoStep"];
        let text = "{\n  global:\n    fmi2GetReal;\n    fmi2GetRealStatus;\n    fmi2DoStep;\n  \
                    local:\n    callback_log;\n    *;\n};\n";
        std::fs::write(&file, text).unwrap();
        fmi3_retarget_export_list(&file, &fmi2);
        let out = std::fs::read_to_string(&file).unwrap();
        std::fs::remove_file(&file).unwrap();
        assert!(!out.contains("fmi2"), "{out}");
        for f in FMI3_FUNCTIONS {
            assert_eq!(
                out.matches(&format!("    {f};\n")).count(),
                1,
                "{f} in {out}"
            );
        }
        assert!(
            out.starts_with("{\n  global:\n    fmi3GetVersion;\n"),
            "{out}"
        );
        assert!(
            out.ends_with("  local:\n    callback_log;\n    *;\n};\n"),
            "{out}"
        );
    }
}
