//! The OleoStrut model: parameters, physics, equations of motion and its FMI binding.

pub mod params;
pub mod variables;
pub mod fmu;
pub mod physics;
pub mod dynamics;
pub mod initial;
pub mod validate;
#[cfg(test)]
mod tests;
