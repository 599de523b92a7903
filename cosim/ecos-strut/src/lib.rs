//! OleoStrut with Integer-typed `coupling` and `initial.condition` (modelIdentifier
//! `OleoStrutI`), for co-simulation engines that cannot set FMI Enumeration variables (Ecos
//! 0.7.2 drops them from the model description). The model is the `oleostrut` crate's
//! `StrutFmu`, unchanged; only its interface declaration differs, derived at compile time from
//! the standard table (`table.rs`), so the two cannot drift.

/// The standard table, under the name `table.rs` derives from (build.rs includes it by path).
mod strut_variables {
    pub use oleostrut::strut::variables::*;
}
pub mod table;

mod generated {
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}
pub use generated::{GUID, MODEL_DESCRIPTION_XML};

use model_description::{ModelInfo, Variable};
use oleostrut::strut::fmu::{Interface, StrutFmu};

/// The OleoStrut interface with Integer enumerations.
#[derive(Debug, Clone, Copy)]
pub struct IntegerInterface;

impl Interface for IntegerInterface {
    const INFO: &'static ModelInfo = &table::MODEL_INFO;
    const VARIABLES: &'static [Variable] = &table::VARIABLES;
    const GUID: &'static str = GUID;
}

fmi2_export::export_fmi2!(StrutFmu<IntegerInterface>);
