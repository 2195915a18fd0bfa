//! `slosh cosim`: run a system file, or one FMU with the shortcut options.
//!
//! ```text
//! slosh cosim system.toml [--out results.csv] [--plot results.svg] [--quiet]
//! slosh cosim system.ssp [--stop T] [--step H] [--start T0] [--algorithm A] [--input in.csv] [--record NAME=FILE …] [--param element.name=value …] [--out …]
//! slosh cosim model.fmu --stop T --step H [--start T0] [--input in.csv] [--param name=value …] --out out.csv [--plot p.svg]
//! … [--header names|units]
//! ```

use super::ssp::{SspOptions, is_ssp, run_ssp};
use super::system::Algorithm;
use super::{CosimError, RunOptions, RunSummary, SingleRun, run_fmu, run_system};
use crate::output::csv::Header;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `slosh cosim`.
#[derive(Clone, Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct CosimArgs {
    /// A system description (.toml), an SSP 1.0 system (.ssp package, or a bare .ssd with its FMUs
    /// beside it), or an FMU (.fmu or an unpacked FMU folder) to run alone.
    pub target: PathBuf,
    /// One FMU: stop time [s]. SSP: instead of the DefaultExperiment's stopTime.
    #[arg(long)]
    pub stop: Option<f64>,
    /// One FMU: communication step [s]. SSP: default the smallest DefaultExperiment stepSize of its FMUs.
    #[arg(long)]
    pub step: Option<f64>,
    /// One FMU: start time [s] (default 0). SSP: instead of the DefaultExperiment's startTime (default 0).
    #[arg(long)]
    pub start: Option<f64>,
    /// SSP: the co-simulation algorithm (default jacobi); a TOML file names its own.
    #[arg(long, value_enum)]
    pub algorithm: Option<Algorithm>,
    /// SSP: a ground-motion record (PEER .AT2, or CSV with its units in the header) driving the
    /// system's input connector NAME (repeatable).
    #[arg(long = "record", value_name = "NAME=FILE")]
    pub records: Vec<String>,
    /// One FMU: CSV of inputs in the FMI cross-check format (a `time` column and one column per input
    /// variable; continuous Real inputs interpolated linearly, a time written twice a jump, other
    /// inputs held from row to row; a unit in brackets in a header, `a_x [m/s2]`, must be the
    /// variable's).
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// One FMU: a parameter value `name=value` (repeatable). SSP: `element.name=value`, over the
    /// file's parameter bindings. SSP: `--input`'s columns are named after the system's input
    /// connectors.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub params: Vec<String>,
    /// Results CSV (a system file's own `output.file` otherwise; required for one FMU).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also plot the recorded variables as SVG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The results' header: `names`, the variable names alone in quotes ("time","x"), as the FMI
    /// cross-check rules and fmpy write them; `units`, each with its unit (time [s],x [m]). Default:
    /// the system file's `output.header`, else names.
    #[arg(long, value_enum)]
    pub header: Option<Header>,
    /// No progress (a bar on a terminal, a line every 10 % or 30 s elsewhere).
    #[arg(long)]
    pub quiet: bool,
}

/// The one-FMU options given, as `--stop, --param` (None if none): a system file would ignore them.
fn single_fmu_options(args: &CosimArgs) -> Option<String> {
    let given = [
        ("--stop", args.stop.is_some()),
        ("--step", args.step.is_some()),
        ("--start", args.start.is_some()),
        ("--input", args.input.is_some()),
        ("--param", !args.params.is_empty()),
    ];
    let names: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    (!names.is_empty()).then(|| names.join(", "))
}

fn is_system_file(target: &std::path::Path) -> bool {
    target.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// The SSP-only options given, as `--algorithm, --record` (None if none).
fn ssp_options(args: &CosimArgs) -> Option<String> {
    let given = [("--algorithm", args.algorithm.is_some()), ("--record", !args.records.is_empty())];
    let names: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    (!names.is_empty()).then(|| names.join(", "))
}

/// The SSP run `args` describe, or what is wrong with them.
fn ssp_run(args: &CosimArgs) -> Result<SspOptions, String> {
    let mut records = Vec::new();
    for r in &args.records {
        let (name, file) = r.split_once('=').ok_or_else(|| {
            format!("--record {r}: is not of the form NAME=FILE (a system input connector and a record)")
        })?;
        records.push((name.trim().to_string(), PathBuf::from(file.trim())));
    }
    Ok(SspOptions {
        start: args.start,
        stop: args.stop,
        step: args.step,
        algorithm: args.algorithm.unwrap_or_default(),
        input: args.input.clone(),
        records,
        parameters: args.params.clone(),
    })
}

/// Runs `slosh cosim`; prints what was written, or the error (exit code 1; 130 / 143 when stopped by
/// SIGINT / SIGTERM, the rows so far kept as a partial file).
pub fn main_cosim(args: CosimArgs) -> ExitCode {
    let fail = |message: String| {
        eprintln!("error: {message}");
        ExitCode::FAILURE
    };
    if let Err(e) = crate::interrupt::install() {
        return fail(format!("cannot handle Ctrl-C: {e}"));
    }
    let run_options =
        RunOptions { progress: !args.quiet, results: args.out.clone(), plot: args.plot.clone(), header: args.header };
    if !is_ssp(&args.target)
        && let Some(given) = ssp_options(&args)
    {
        return fail(format!(
            "{}: {given} apply to an SSP system (.ssp, .ssd); a system file names its own algorithm and sources",
            args.target.display()
        ));
    }
    let result = if is_ssp(&args.target) {
        match ssp_run(&args) {
            Ok(options) => run_ssp(&args.target, &options, &run_options),
            Err(message) => return fail(message),
        }
    } else if is_system_file(&args.target) {
        if let Some(given) = single_fmu_options(&args) {
            return fail(format!(
                "{}: {given} apply to running one FMU; a system file sets its own (start, stop, step, \
                 [[fmu]] parameters, [[source]] inputs)",
                args.target.display()
            ));
        }
        run_system(&args.target, &run_options)
    } else {
        let (Some(stop), Some(step), Some(out)) = (args.stop, args.step, &args.out) else {
            return fail(format!("{}: running one FMU needs --stop, --step and --out", args.target.display()));
        };
        run_fmu(
            &SingleRun {
                fmu: args.target.clone(),
                start: args.start.unwrap_or(0.0),
                stop,
                step,
                input: args.input.clone(),
                parameters: args.params.clone(),
                out: out.clone(),
                plot: args.plot.clone(),
                header: args.header,
            },
            !args.quiet,
        )
    };
    match result {
        Ok(RunSummary { steps, results, plot, iterations, ended }) => {
            if let Some(end) = ended {
                eprintln!("note: {end}");
            }
            let say = |line: String| crate::output::csv::print_summary(&results, &line);
            say(format!("{steps} steps; results in {}", results.display()));
            if let Some(p) = plot {
                say(format!("plot in {}", p.display()));
            }
            if iterations.0 > 0 {
                say(format!(
                    "iterative coupling: {} iterations in all, at most {} in one step",
                    iterations.0, iterations.1
                ));
            }
            ExitCode::SUCCESS
        }
        // The reader of a results pipe closed it (`--out /dev/stdout | head`): it has what it asked for.
        Err(CosimError::Write(e)) if e.is_closed_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
