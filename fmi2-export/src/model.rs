//! What a model provides to the FMI layer.

use model_description::{ModelInfo, Variable};

use super::Logger;

/// How a communication step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// Reached `t + h`.
    Complete,
    /// Reached `t + h`, but a limit was hit (already logged as a warning).
    CompleteWithWarning,
    /// The model cannot continue (for example a gas volume reaching zero). It stays at its
    /// last successful time, which [`FmuModel::time`] reports.
    Discard(String),
}

/// A model that the FMI layer can export as a Co-Simulation FMU.
///
/// The layer has already checked every argument against [`FmuModel::VARIABLES`] before calling
/// a getter or setter: the value reference exists, has the right base type, may be set in the
/// current phase, and a Real value is finite and inside `[min, max]`. Methods returning
/// `Err(message)` make the C function return fmi2Error with that message, and the model must be
/// left as it was before the call.
pub trait FmuModel: Sized + Send + 'static {
    const INFO: &'static ModelInfo;
    const VARIABLES: &'static [Variable];
    /// Generated from the model description, checked by fmi2Instantiate.
    const GUID: &'static str;

    /// A fresh instance with every start value applied.
    fn new() -> Self;

    /// fmi2SetupExperiment: `tolerance` is `None` unless the master defined it.
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64) -> Result<(), String>;

    /// fmi2ExitInitializationMode: validate the parameters and compute the initial state.
    fn exit_initialization(&mut self, log: &Logger) -> Result<(), String>;

    /// The model time (the last communication point reached).
    fn time(&self) -> f64;

    /// Integrates from `self.time()` to `self.time() + h`.
    fn do_step(&mut self, h: f64, log: &Logger) -> StepOutcome;

    fn get_real(&self, vr: u32) -> Result<f64, String>;
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    fn get_integer(&self, vr: u32) -> Result<i32, String>;
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    fn get_boolean(&self, vr: u32) -> Result<bool, String>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;

    /// fmi2SetRealInputDerivatives for a Real input, `order >= 1`.
    fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Result<(), String>;
    /// fmi2GetRealOutputDerivatives for a Real output, `order >= 1`.
    fn output_derivative(&self, vr: u32, order: i32) -> Result<f64, String>;

    /// The model's part of a serialized FMU state (portable: little-endian, no pointers).
    fn save(&self) -> Vec<u8>;
    /// Rebuilds a model from [`FmuModel::save`] output; must validate every field.
    fn restore(payload: &[u8]) -> Result<Self, String>;
}
