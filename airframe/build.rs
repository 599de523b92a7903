//! Generates `modelDescription.xml` and its GUID from the variable table in `src/variables.rs`, the
//! one source of truth for the FMI interface. The table is checked (unique names and value
//! references, units, bounds, dependencies), so an inconsistent table fails the build.

#[path = "src/variables.rs"]
#[allow(dead_code, clippy::too_many_arguments)]
mod variables;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/variables.rs");
    println!("cargo:rerun-if-changed=../modelDescription/src");
    model_description::xml::write_build_outputs(
        &variables::MODEL_INFO,
        variables::VARIABLES,
        "src/variables.rs",
    );
}
