//! Generates `modelDescription.xml` and its GUID from the variable table (crate `airframe-table`,
//! a build-dependency), the one source of truth for the FMI interface. The table is checked
//! (unique names and value references, units, bounds, dependencies), so an inconsistent table
//! fails the build.

// The export list (only the fmi2 functions): fmi2-export/src/symbols.rs.
include!("../fmi2-export/src/symbols.rs");

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../fmi2-export/src/symbols.rs");
    fmi2_export_link_args();
    model_description::xml::write_build_outputs(
        &airframe_table::MODEL_INFO,
        airframe_table::VARIABLES,
        "tables/airframe/src/lib.rs",
    );
}
