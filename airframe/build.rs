//! Generates `modelDescription.xml` and its GUID from the variable table in
//! `src/variables.rs`, the one source of truth for the FMI interface.
//!
//! The table is checked here (unique names and value references, units, bounds, dependencies),
//! so an inconsistent table fails the build. Outputs, both in `$OUT_DIR`:
//! * `model_description.rs`: `pub const GUID: &str` and `pub const MODEL_DESCRIPTION_XML: &str`,
//!   included by `src/lib.rs`;
//! * `modelDescription.xml`: the same text, for inspection and packaging.

#[path = "src/variables.rs"]
#[allow(dead_code, clippy::too_many_arguments)]
mod variables;

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/variables.rs");
    println!("cargo:rerun-if-changed=../modelDescription/src");

    let generated = model_description::xml::generate(&variables::MODEL_INFO, variables::VARIABLES)
        .unwrap_or_else(|e| {
            panic!("\n\nsrc/variables.rs: the FMI variable table is inconsistent: {e}\n\n")
        });

    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let hashes = "#".repeat(raw_string_hashes(&generated.xml));
    let rust = format!(
        "/// GUID of the generated model description (hash of its canonical text).\n\
         pub const GUID: &str = {guid:?};\n\n\
         /// The FMU's modelDescription.xml, generated from `variables`.\n\
         pub const MODEL_DESCRIPTION_XML: &str = r{hashes}\"{xml}\"{hashes};\n",
        guid = generated.guid,
        xml = generated.xml,
    );
    write(&out_dir.join("model_description.rs"), &rust);
    write(&out_dir.join("modelDescription.xml"), &generated.xml);
}

/// Number of `#` a raw string literal needs so that no `"#...` inside the text closes it.
fn raw_string_hashes(text: &str) -> usize {
    let bytes = text.as_bytes();
    let mut longest = 0;
    for (i, _) in bytes.iter().enumerate().filter(|(_, b)| **b == b'"') {
        let run = bytes[i + 1..].iter().take_while(|b| **b == b'#').count();
        longest = longest.max(run);
    }
    longest + 1
}

fn write(path: &std::path::Path, text: &str) {
    // Leave an unchanged file alone, so that its timestamp does not trigger rebuilds.
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    std::fs::write(path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
