//! The co-simulation master: imports FMI 2.0 co-simulation FMUs and runs a system of them.
//!
//! - [`archive`]: unpacking a `.fmu` safely; [`model_description`]: `modelDescription.xml` read with
//!   quick-xml + serde; [`fmu`]: loading the binary and the safe, `Result`-returning call API;
//!   [`log`]: the C logger shim that formats the FMUs' variadic messages; [`python`]: the Python
//!   runtime a pythonfmu FMU needs from its host;
//! - [`system`]: the system description file; [`source`]: input signals; [`ssp`]: SSP 1.0 import
//!   (`.ssp` / `.ssd`, read by [`ssd`] over the namespace-resolved tree of [`xml`]) into the same
//!   checked system;
//! - [`algorithm`]: Jacobi, Gauss-Seidel and iterative coupling (and when each is stable);
//! - [`run`]: running a system and recording it; [`single`]: the one-FMU shortcut; [`cli`]: the
//!   `slosh cosim` command.

pub mod algorithm;
pub mod archive;
pub mod cli;
pub mod fmu;
pub mod log;
pub mod model_description;
pub mod python;
pub mod run;
pub mod single;
pub mod source;
pub mod ssd;
pub mod ssp;
pub mod system;
pub mod xml;

pub use run::{CosimError, Cut, EarlyEnd, RunOptions, RunSummary, run_system};
pub use single::{SingleRun, run_fmu};
