//! The interface of an FMI 2.0 Co-Simulation FMU as plain, `const`-constructible data.
//!
//! A model declares its variables once, as a `&'static [Variable]` table. The same table drives
//! the FMU binary (value-reference lookup, causality checks, start values) and, with the `xml`
//! feature, the generated `modelDescription.xml` and its GUID, so the two cannot drift apart.

pub mod fmi3;
mod parameter;
mod table;
pub use parameter::*;
pub use table::*;

#[cfg(feature = "xml")]
pub mod xml;
#[cfg(feature = "xml")]
pub mod xml3;
