//! FMI 2.0 co-simulation export: one generic, physics-free shim over the small [`FmuModel`] trait.
//!
//! - [`variables`]: the variable table, declared once per model in Rust;
//! - [`description`]: `modelDescription.xml`, the GUID (a hash of the description) and the
//!   documentation, generated from the table;
//! - [`instance`]: the co-simulation state machine and the checks on every call;
//! - [`abi`] and [`export_fmu!`](crate::export_fmu): the C entry points;
//! - [`package`]: building the binary and zipping the `.fmu`;
//! - [`tank`]: the tank models as an FMU.
//!
//! A new FMU is a small crate with `crate-type = ["cdylib"]` whose `lib.rs` is one
//! `slosh::export_fmu!(TheModel);`.

pub mod abi;
pub mod description;
mod export;
pub mod instance;
pub mod logger;
pub mod model;
pub mod package;
pub mod tank;
pub mod variables;

pub use model::{FmuModel, Inputs, ModelError, ModelInfo, SetupNote, StepFailure};
