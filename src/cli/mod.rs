//! The `slosh` command line: argument parsing and exit codes. Each subcommand lives in its own file.
//!
//! Exit codes: 0 success (also when the reader of a results pipe closed it early); 1 bad input
//! (arguments, scene, record, files); 2 the solver failed — the results up to the last good state
//! are kept as `<name>.partial.csv` before exiting; 3 a sweep ran but some of its
//! cases failed (their record, solver or files) — each is reported on stderr, and the summary and
//! the other cases' files are written; 130 / 143 stopped by SIGINT (Ctrl-C) / SIGTERM after the row
//! it was computing, the rows so far kept as a partial file.

mod bench;
mod fmu;
mod run;
mod sweep;

use clap::{Parser, Subcommand};
use slosh::stepping::Stop;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "slosh",
    version,
    about = "Seismic sloshing of liquid in rectangular tanks: linear, nonlinear potential-flow and SPH models"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one tank under one excitation and write its time histories
    Run(Box<run::RunArgs>),
    /// Benchmarks: speed of the SPH solver (default), accuracy against known answers, stability map
    Bench(bench::BenchArgs),
    /// Build and package the FMI 2.0 co-simulation FMUs into fmu/
    Fmu(fmu::FmuArgs),
    /// Co-simulate a system file (FMUs, connections, sources), or run one FMU alone
    Cosim(slosh::cosim::cli::CosimArgs),
    /// Run a case matrix (records × fills × methods × resolutions) on all cores, resumable, with a summary CSV
    Sweep(sweep::SweepArgs),
}

/// Why a command stopped.
#[derive(Debug, thiserror::Error)]
enum Failure {
    /// Bad arguments, scene, record or an unwritable file: nothing was simulated, or results are incomplete.
    #[error("{0}")]
    Input(#[from] slosh::Error),
    /// The solver stopped (a benchmark).
    #[error("solver failed {0}")]
    Solver(#[from] slosh::SolverError),
    /// A run stopped before its end (the solver, Ctrl-C); its rows are kept in `partial`.
    #[error("{stop}\nthe rows up to t = {until} s are in {}", partial.display())]
    Stopped { stop: slosh::stepping::Stop, until: f64, partial: std::path::PathBuf },
    /// A sweep ran to its end, but these of its cases failed; the summary lists them with their errors.
    #[error("{failed} of {total} cases failed; the summary {summary} lists them", summary = .summary.display())]
    Cases { failed: usize, total: usize, summary: std::path::PathBuf },
    /// A sweep stopped by SIGINT or SIGTERM: the cases that were running kept their rows as partial
    /// files, those not started are "not run" in the summary, and a rerun resumes.
    #[error("interrupted by {}: the summary {} lists the cases run, stopped and not run; run the sweep again to resume", signal.name(), summary.display())]
    Interrupted { signal: slosh::interrupt::Signal, summary: std::path::PathBuf },
    /// The reader of a pipe the results went to closed it (`--out /dev/stdout | head`): what it read
    /// is what it asked for, so the command ends quietly, as a shell pipeline expects.
    #[error("the reader closed the pipe of {0}")]
    ClosedPipe(std::path::PathBuf),
}

impl From<slosh::output::WriteError> for Failure {
    fn from(e: slosh::output::WriteError) -> Failure {
        if e.is_closed_pipe() {
            return Failure::ClosedPipe(e.path);
        }
        Failure::Input(slosh::Error::Io(e.to_string()))
    }
}

impl Failure {
    fn exit_code(&self) -> ExitCode {
        match self {
            Failure::Input(_) => ExitCode::from(1),
            Failure::Solver(_) => ExitCode::from(2),
            Failure::Stopped { stop: Stop::Solver(_), .. } => ExitCode::from(2),
            Failure::Stopped { stop: Stop::Interrupted { signal, .. }, .. } => ExitCode::from(signal.exit_code()),
            Failure::Cases { .. } => ExitCode::from(3),
            Failure::Interrupted { signal, .. } => ExitCode::from(signal.exit_code()),
            Failure::ClosedPipe(_) => ExitCode::SUCCESS,
        }
    }
}

/// Parses the command line, runs the command and maps its outcome to the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print to stdout and succeed; usage errors are bad input.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(1);
        }
    };
    let result = match cli.command {
        // The master reports its own errors and exit codes.
        Command::Cosim(args) => return slosh::cosim::cli::main_cosim(args),
        Command::Run(args) => run::run(&args),
        Command::Bench(args) => bench::bench(&args),
        Command::Fmu(args) => fmu::fmu(&args),
        Command::Sweep(args) => sweep::sweep(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            if !matches!(failure, Failure::ClosedPipe(_)) {
                eprintln!("error: {failure}");
            }
            failure.exit_code()
        }
    }
}
