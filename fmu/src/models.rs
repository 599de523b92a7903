//! The models this packager knows, each with its variable table (the table crates, as each
//! model's `build.rs` uses them), its documentation prose and its library name.
//!
//! The packager links no model crate: each FMU crate invokes `export_fmi2!`, so a binary that
//! linked two of them would carry two sets of `#[no_mangle] fmi2*` symbols. The XML and GUID
//! are generated here with `model_description::xml` from the same table as the model's
//! `build.rs`, which is deterministic; [`crate::package`] checks that the library contains
//! that GUID, so a library built from another table is refused.

use model_description::{ModelInfo, Variable};

use crate::documentation::Prose;

use oleostrut_table as strut_table;
// The Integer-typed OleoStrut table for Ecos (feature `integer-enums`): derived from strut_table.
use oleostrut_table::integer as integer_strut_table;

/// One FMU the packager can build.
pub struct Model {
    /// The `--model` name.
    pub key: &'static str,
    pub info: &'static ModelInfo,
    pub variables: &'static [Variable],
    /// The cargo package (and library) that builds the FMU binary.
    pub crate_name: &'static str,
    /// The command that builds the library (for messages).
    pub build: &'static str,
    /// The variable table, relative to the workspace root (for messages).
    pub table: &'static str,
    pub prose: &'static Prose,
}

pub const OLEOSTRUT: Model = Model {
    key: "oleostrut",
    info: &strut_table::MODEL_INFO,
    variables: strut_table::VARIABLES,
    crate_name: "oleostrut",
    build: "cargo build --release -p oleostrut",
    table: "tables/oleostrut/src/lib.rs",
    prose: &Prose {
        overview: include_str!("../doc/overview.html"),
        model: include_str!("../doc/model.html"),
        defaults_note: "Defaults are the double-stage design. ",
        departures_title: "Departures from the paper, numerical choices",
        departures: include_str!("../doc/departures.html"),
        usage: include_str!("../doc/usage.html"),
        fmi: include_str!("../doc/fmi.html"),
    },
};

pub const AIRFRAME: Model = Model {
    key: "airframe",
    info: &airframe_table::MODEL_INFO,
    variables: airframe_table::VARIABLES,
    crate_name: "airframe",
    build: "cargo build --release -p airframe",
    table: "tables/airframe/src/lib.rs",
    prose: &Prose {
        overview: include_str!("../../airframe/doc/overview.html"),
        model: include_str!("../../airframe/doc/model.html"),
        defaults_note:
            "Defaults are a medium utility helicopter of 8.7 t with a nose gear and two \
                        main gears. ",
        departures_title: "Kinematics, integration and limits",
        departures: include_str!("../../airframe/doc/departures.html"),
        usage: include_str!("../../airframe/doc/usage.html"),
        fmi: include_str!("../../airframe/doc/fmi.html"),
    },
};

/// OleoStrut with `coupling` and `initial.condition` declared as Integer (Ecos 0.7.2 cannot set
/// Enumeration variables); same physics, same documentation.
pub const OLEOSTRUT_INTEGER: Model = Model {
    key: "oleostrut-integer",
    info: &integer_strut_table::MODEL_INFO,
    variables: integer_strut_table::VARIABLES,
    crate_name: "oleostrut",
    build: "cargo build --release -p oleostrut --features integer-enums --target-dir target/ecos",
    table: "tables/oleostrut/src/integer.rs (from tables/oleostrut/src/lib.rs)",
    prose: OLEOSTRUT.prose,
};

/// Every model, the default first.
pub const MODELS: [&Model; 3] = [&OLEOSTRUT, &AIRFRAME, &OLEOSTRUT_INTEGER];

pub fn by_key(key: &str) -> Option<&'static Model> {
    MODELS.into_iter().find(|m| m.key == key)
}
