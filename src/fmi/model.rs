//! What a model implements to become a co-simulation FMU: a static description and three calls
//! (build from parameters, step, report outputs). Everything else — the C interface, the state machine,
//! checks, logging, FMU state — is the shim's.

use super::variables::{ValueRef, Values, Variable};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;

/// The static description from which `modelDescription.xml`, the GUID and the documentation are made.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    /// `modelName` and `modelIdentifier` (the binary's file name, `binaries/linux64/<id>.so`).
    pub identifier: &'static str,
    /// One sentence for the XML's `description`.
    pub description: String,
    /// The version written to `generationTool` (part of the GUID).
    pub version: &'static str,
    pub variables: Vec<Variable>,
    /// `DefaultExperiment` (start, stop, step) [s].
    pub default_experiment: (f64, f64, f64),
    /// The model's part of `documentation/index.html`, as HTML (the shim appends the variable table).
    pub documentation: String,
}

/// A model's refusal to build or step, with a message that names the variable, the value and what is
/// allowed. The shim logs it and returns `fmi2Error`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

impl From<super::variables::MissingVariable> for ModelError {
    fn from(e: super::variables::MissingVariable) -> Self {
        ModelError(e.to_string())
    }
}

/// A step that could not reach its end: the model stays at its last good state, reached at
/// `last_good_time` [s], and the shim returns `fmi2Discard`.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFailure {
    pub last_good_time: f64,
    pub message: String,
}

/// The inputs over one communication step [t, t + h]: the value set at t and, if the master gave
/// one with `fmi2SetRealInputDerivatives`, the first derivative, so that u(τ) = u(t) + u'(t)·(τ − t).
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    pub(crate) values: Values<'a>,
    pub(crate) derivatives: &'a BTreeMap<ValueRef, f64>,
}

impl Inputs<'_> {
    /// (u(t), u'(t)) of the Real input `vr`; the slope is 0 unless the master set one for this step.
    pub fn ramp(&self, vr: ValueRef) -> Result<(f64, f64), ModelError> {
        Ok((self.values.real(vr)?, self.derivatives.get(&vr).copied().unwrap_or(0.0)))
    }
}

/// What `fmi2SetupExperiment` said about the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Experiment {
    /// FMU start time [s].
    pub start_time: f64,
    /// The master's relative tolerance, if it defined one.
    pub tolerance: Option<f64>,
    /// The stop time [s], if the master defined one: no step may end after it (FMI 2.0 §2.1.6).
    /// Absent in states serialised before it was kept.
    #[serde(default)]
    pub stop_time: Option<f64>,
}

/// A model packaged as an FMI 2.0 co-simulation FMU with [`crate::export_fmu!`].
///
/// The shim checks every call against the table of [`ModelInfo::variables`] before the model sees it:
/// value references, types, finiteness and ranges, the state the call is allowed in. The model holds
/// no global state; its serde form (with the shim's time, values and state) is the FMU state.
pub trait FmuModel: Clone + Serialize + DeserializeOwned + Send + 'static {
    fn info() -> ModelInfo;
    /// Builds the model for the experiment from the current parameter and input values. Called when
    /// initialisation mode is left (and earlier, if outputs are read in initialisation mode).
    fn initialize(values: Values<'_>, experiment: Experiment) -> Result<Self, ModelError>;
    /// Advances from `t` to exactly `t_end` [s], both on the model clock ([`crate::clock`]: whole
    /// nanoseconds, whatever the master's rounding).
    fn do_step(&mut self, inputs: Inputs<'_>, t: f64, t_end: f64) -> Result<(), StepFailure>;
    /// The values of the outputs, in the order they appear in the table.
    fn outputs(&self) -> Vec<f64>;
    /// The inputs were set anew at the current communication point: take their values (`ramp(vr).0`)
    /// for the outputs that depend on them directly (the variables' `depends_on`), without stepping,
    /// so that the next step starts from the same state as without the call.
    fn feed_through(&mut self, inputs: Inputs<'_>) -> Result<(), ModelError>;
    /// What the shim reports after a successful step as fmi2Warning, if anything: a condition the
    /// model reports once, such as having left its range of validity.
    fn step_note(&mut self) -> Option<String> {
        None
    }
    /// Whether a state read back by fmi2DeSerializeFMUstate is one the model can step from; the bytes
    /// may come from anywhere (a file, another build), and a step must not be the first to find out.
    fn check_restored(&self) -> Result<(), String> {
        Ok(())
    }
    /// What the shim logs when initialisation mode is left: how the model set itself up from the
    /// parameters (such as a choice it made for them), if there is anything to say.
    fn setup_note(&self) -> Option<SetupNote> {
        None
    }
}

/// A line for the log about how a model set itself up; a warning when the parameters asked for
/// something the model could not give (it still runs, with the nearest it can).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct SetupNote {
    pub warning: bool,
    pub message: String,
}
