//! Generates `modelDescription.xml` and its GUID from the variable table (crate `airframe-table`,
//! a build-dependency), the one source of truth for the FMI interface. The table is checked
//! (unique names and value references, units, bounds, dependencies), so an inconsistent table
//! fails the build.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    model_description::xml::write_build_outputs(
        &airframe_table::MODEL_INFO,
        airframe_table::VARIABLES,
        "tables/airframe/src/lib.rs",
    );
}
