//! The OleoStrut model: parameters, physics, equations of motion and its FMI binding.

pub mod dynamics;
pub mod fmu;
pub mod initial;
pub mod jacobian;
pub mod params;
pub mod physics;
#[cfg(test)]
mod tests;
pub mod validate;
/// The variable table (crate `oleostrut-table`).
pub use oleostrut_table as variables;
