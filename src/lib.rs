//! slosh: seismic sloshing of liquid in rectangular tanks — the paper's SPH scheme, a linear modal
//! model, and the FMI 2.0 co-simulation layer that ships them as FMUs.

pub mod accuracy;
pub mod analysis;
pub mod auto;
pub mod bench;
pub mod bounds;
pub mod clock;
pub mod cosim;
pub mod error;
pub mod excitation;
pub mod fmi;
pub mod interrupt;
pub mod linear;
pub mod loads;
pub mod model;
pub mod nonlinear;
pub mod output;
pub mod records;
pub mod scene;
pub mod sph;
pub mod stepping;
pub mod support;
pub mod sweep;

pub use error::{Breakdown, Error, FailureCause, SolverError};
pub use model::{Model, Outputs, TankModel};
pub use scene::Scene;

/// The most worker threads a run or a sweep may ask for, per core: more only add switching (1,000
/// threads turned a 0.3 s run into 13 s on two cores).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Ok if `threads` is at least 1 and at most [`MAX_THREADS_PER_CORE`] per core of this machine; else
/// what is allowed, for the message after the option and its value.
pub fn check_threads(threads: usize) -> Result<(), String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = MAX_THREADS_PER_CORE * cores;
    if (1..=max).contains(&threads) {
        Ok(())
    } else {
        Err(format!("must be between 1 and {max} ({MAX_THREADS_PER_CORE} per core, {cores} cores here)"))
    }
}

/// A rayon pool of `threads` workers (runs in it are reproducible whatever the count).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("cannot start a pool of {threads} threads: {e}")))
}
