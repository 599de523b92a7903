//! Generates the model description and GUID of the Integer-typed OleoStrut table.

#[path = "../../src/strut/variables.rs"]
#[allow(dead_code, clippy::too_many_arguments)]
mod strut_variables;

#[path = "src/table.rs"]
#[allow(dead_code)]
mod table;

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/table.rs");
    println!("cargo:rerun-if-changed=../../src/strut/variables.rs");
    println!("cargo:rerun-if-changed=../../modelDescription/src");
    let generated = model_description::xml::generate(&table::MODEL_INFO, &table::VARIABLES)
        .unwrap_or_else(|e| panic!("the derived variable table is inconsistent: {e}"));
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let rust = format!(
        "pub const GUID: &str = {:?};\npub const MODEL_DESCRIPTION_XML: &str = {:?};\n",
        generated.guid, generated.xml
    );
    // Embedded in the library by export_fmi2! (link section .fmi_xml), read by the packager.
    let xml = out_dir.join("modelDescription.xml");
    if std::fs::read_to_string(&xml).ok().as_deref() != Some(generated.xml.as_str()) {
        std::fs::write(&xml, &generated.xml).expect("write modelDescription.xml");
    }
    let path = out_dir.join("model_description.rs");
    if std::fs::read_to_string(&path).ok().as_deref() != Some(rust.as_str()) {
        std::fs::write(&path, rust).expect("write model_description.rs");
    }
}
