//! Running a checked [`System`]: instantiate and initialise every FMU, step them with the chosen
//! algorithm on the grid start, start + h, …, stop (and to the times between where an input jumps:
//! [`Steps`]), and record the outputs (CSV with units, optional
//! SVG plot, progress). When an FMU fails or the coupling diverges, the rows up to the last good
//! communication point are still written and the error says where they are.

use super::algorithm::{Coupling, StepError};
use super::fmu::FmuError;
use super::source::same_time;
use super::system::{Algorithm, Probe, StartValue, System, SystemError};
use crate::model::Channel;
use crate::output::WriteError;
use crate::output::csv::{Header, Naming, ResultsWriter};
use crate::output::plot::{Panel, Series, plot};
use crate::output::progress::Progress;
use std::path::{Path, PathBuf};

/// At most this many recorded variables are plotted (one panel each), the first ones.
pub const MAX_PLOT_PANELS: usize = 8;

/// A run that could not start or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    #[error(transparent)]
    System(#[from] SystemError),
    #[error("setting up the FMUs: {0}")]
    Setup(FmuError),
    /// The outputs at the start cannot be read or are not finite: nothing was recorded.
    #[error("after the initialisation: {0}")]
    Initial(StepError),
    #[error(transparent)]
    Write(#[from] WriteError),
    /// An output that is an input or another output.
    #[error("{0}")]
    Outputs(String),
    /// A step failed, or SIGINT / SIGTERM came; `plot` holds the plot's own failure, if drawing what
    /// there was failed too.
    #[error(
        "stopped at t = {time} s: {cause}\nthe results up to t = {time} s are in {}{}",
        results.display(),
        plot.as_ref().map(|e| format!("\nthe plot could not be drawn either: {e}")).unwrap_or_default()
    )]
    Stopped { time: f64, cause: Cut, results: PathBuf, plot: Option<Box<crate::output::WriteError>> },
    /// The run was complete but an FMU could not terminate (it may not have written what it writes
    /// at the end).
    #[error("terminating the FMUs: {cause}\nthe results, complete, are in {}", results.display())]
    Terminate { cause: FmuError, results: PathBuf },
}

/// Why a co-simulation stopped before its stop time.
#[derive(Debug, thiserror::Error)]
pub enum Cut {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error("interrupted by {}", .0.name())]
    Interrupted(crate::interrupt::Signal),
}

impl CosimError {
    /// The process exit code: 130 / 143 for a run stopped by SIGINT / SIGTERM, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            CosimError::Stopped { cause: Cut::Interrupted(signal), .. } => signal.exit_code(),
            _ => 1,
        }
    }
}

/// Options of a run that do not belong in the system file.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Report the progress on stderr ([`crate::output::progress`]).
    pub progress: bool,
    /// Override the system file's results and plot paths, and its header.
    pub results: Option<PathBuf>,
    pub plot: Option<PathBuf>,
    pub header: Option<Header>,
}

/// What a finished run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    pub steps: usize,
    pub results: PathBuf,
    pub plot: Option<PathBuf>,
    /// Iterative algorithm: iterations in total and the most in one step.
    pub iterations: (usize, usize),
    /// An FMU that ended the simulation before the stop time.
    pub ended: Option<EarlyEnd>,
}

/// An FMU ended the simulation before the stop time: its step returned fmi2Discard and
/// fmi2GetBooleanStatus(fmi2Terminated) said true. The run ends there, normally. The results end at
/// the FMU's last successful time when it runs alone (a row there, as fmpy records it), at the last
/// communication point every FMU reached when there are several.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{instance} ended the simulation at t = {at} s (fmi2DoStep returned fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true): the results end at t = {results_end} s{}",
    messages.iter().map(|m| format!("\n  {m}")).collect::<String>()
)]
pub struct EarlyEnd {
    pub instance: String,
    pub at: f64,
    pub results_end: f64,
    pub messages: Vec<super::log::LogMessage>,
}

/// Loads `path` (a system TOML file) and runs it.
pub fn run_system(path: &Path, options: &RunOptions) -> Result<RunSummary, CosimError> {
    run(System::load(path)?, options)
}

/// The most steps a grid has: beyond 2^53 the step index is not exact in an f64.
pub const MAX_STEPS: f64 = 9_007_199_254_740_992.0;

/// Communication points start + k h, k = 0 … steps, the last one exactly `stop` (a shorter last step
/// if needed). Computed when asked for, not stored: a long run needs no memory for them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub start: f64,
    pub stop: f64,
    pub h: f64,
    pub steps: usize,
}

impl Grid {
    /// The grid of a checked system: stop > start, 0 < h and (stop − start)/h ≤ [`MAX_STEPS`]. What
    /// (stop − start)/h exceeds a whole number by, up to 10⁻¹² of it but at most 10⁻³ of a step, is
    /// rounding, not a shorter last step (uncapped, 10¹² steps lost one and the last was 2h).
    pub fn new(start: f64, stop: f64, h: f64) -> Grid {
        let x = (stop - start) / h;
        let steps = (x - (x * 1e-12).min(1e-3)).ceil().max(1.0) as usize;
        Grid { start, stop, h, steps }
    }

    /// Communication point k.
    pub fn time(&self, k: usize) -> f64 {
        if k == self.steps { self.stop } else { self.start + k as f64 * self.h }
    }
}

/// The steps of a run: the grid's, each split at the times in between where an input jumps (fmpy and
/// fmusim step to an input's jump too, when the FMUs can vary their step), as (t, t_end) in order.
#[derive(Clone, Debug)]
pub struct Steps {
    grid: Grid,
    /// Jump times, in order; those up to `t` are spent.
    jumps: std::collections::VecDeque<f64>,
    /// The next grid point's index, and the time reached.
    k: usize,
    t: f64,
}

impl Steps {
    pub fn new(grid: Grid, jumps: impl IntoIterator<Item = f64>) -> Steps {
        let mut jumps: Vec<f64> = jumps.into_iter().collect();
        jumps.sort_by(f64::total_cmp);
        Steps { grid, jumps: jumps.into(), k: 1, t: grid.start }
    }

    /// Whether every step has been taken.
    pub fn done(&self) -> bool {
        self.k > self.grid.steps
    }
}

impl Iterator for Steps {
    type Item = (f64, f64);

    fn next(&mut self) -> Option<(f64, f64)> {
        if self.done() {
            return None;
        }
        let point = self.grid.time(self.k);
        while self.jumps.front().is_some_and(|&j| j <= self.t || same_time(j, self.t)) {
            self.jumps.pop_front();
        }
        let t_end = match self.jumps.front() {
            Some(&j) if j < point && !same_time(j, point) => {
                self.jumps.pop_front();
                j
            }
            _ => {
                self.k += 1;
                point
            }
        };
        let t = std::mem::replace(&mut self.t, t_end);
        Some((t, t_end))
    }
}

fn set_start(inst: &mut super::fmu::Instance, vr: u32, v: &StartValue) -> Result<(), FmuError> {
    match v {
        StartValue::Real(x) => inst.set_real(&[vr], &[*x]),
        StartValue::Integer(x) => inst.set_integer(&[vr], &[*x]),
        StartValue::Boolean(x) => inst.set_boolean(&[vr], &[*x]),
        StartValue::String(x) => inst.set_string(&[vr], std::slice::from_ref(x)),
    }
}

/// The recorded values, in probe order.
fn row(coupling: &Coupling, probes: &[Probe]) -> Vec<f64> {
    probes.iter().map(|p| coupling.value(p.port.instance, (p.port.base, p.port.vr)).unwrap_or(f64::NAN)).collect()
}

/// Runs a checked system.
pub fn run(system: System, options: &RunOptions) -> Result<RunSummary, CosimError> {
    let System {
        start,
        stop,
        step,
        algorithm,
        iteration,
        nodes,
        connections,
        sources,
        probes,
        results,
        plot: plot_path,
        header,
        inputs,
        algebraic_loop,
    } = system;
    // The keys are the options' where they replace the file's (and in a run of one FMU).
    let results_key = if options.results.is_some() { "--out" } else { "output.file" };
    let plot_key = if options.plot.is_some() { "--plot" } else { "output.plot" };
    let results = options.results.clone().unwrap_or(results);
    let plot_path = options.plot.clone().or(plot_path);
    let outputs: Vec<(&str, &Path)> =
        std::iter::once((results_key, results.as_path())).chain(plot_path.as_deref().map(|p| (plot_key, p))).collect();
    let inputs: Vec<(&str, &Path)> = inputs.iter().map(|(k, p)| (k.as_str(), p.as_path())).collect();
    crate::output::distinct::check(&outputs, &inputs).map_err(CosimError::Outputs)?;
    if !algebraic_loop.is_empty() && algorithm != Algorithm::Iterative {
        eprintln!(
            "note: an algebraic loop ({}: each output depends directly on the input before it, as the FMUs \
             declare): \"{}\" lags it by a step, which is stable only while the loop's gain stays below 1 \
             (a tank's impulsive liquid mass below its support's mass); algorithm = \"iterative\" (--algorithm iterative for an SSP system) solves it",
            algebraic_loop.join(", "),
            algorithm.name()
        );
    }
    // Instantiate and initialise.
    let mut instances = Vec::with_capacity(nodes.len());
    for n in &nodes {
        let mut inst = n.fmu.instantiate(&n.name, n.logging).map_err(CosimError::Setup)?;
        inst.setup_experiment(start, Some(stop)).map_err(CosimError::Setup)?;
        inst.enter_initialization_mode().map_err(CosimError::Setup)?;
        for (vr, v) in &n.parameters {
            set_start(&mut inst, *vr, v).map_err(CosimError::Setup)?;
        }
        instances.push(inst);
    }
    let mut extra = vec![Vec::new(); nodes.len()];
    for p in &probes {
        extra[p.port.instance].push((p.port.base, p.port.vr));
    }
    // Inputs that jump between grid points get a communication point there if every FMU can vary its
    // step; otherwise the jump reaches the FMUs at the next grid point.
    let jumps: Vec<f64> = sources
        .iter()
        .flat_map(|s| s.signal.jumps())
        .filter(|&j| j > start && j < stop && !same_time(j, start) && !same_time(j, stop))
        .collect();
    let rigid = nodes.iter().find(|n| !n.fmu.description.co_simulation.can_handle_variable_communication_step_size);
    let jumps = match rigid {
        Some(n) if !jumps.is_empty() => {
            eprintln!(
                "warning: an input jumps at t = {} s, and FMU instance `{}` cannot vary its step \
                 (canHandleVariableCommunicationStepSize = false): jumps between communication points reach \
                 the FMUs at the next one",
                crate::bounds::number(jumps[0]),
                n.name
            );
            Vec::new()
        }
        _ => jumps,
    };
    let mut coupling = Coupling::new(instances, connections, sources, extra);
    coupling.set_sources(start).map_err(CosimError::Setup)?;
    for inst in &mut coupling.instances {
        inst.exit_initialization_mode().map_err(CosimError::Setup)?;
    }
    coupling.read_all().map_err(CosimError::Initial)?;
    let first = row(&coupling, &probes);
    // Record.
    let channels: Vec<Channel> = probes
        .iter()
        .map(|p| Channel {
            name: p.column.clone(),
            // The writer takes units as static text; a run leaks one short string per column.
            unit: Box::leak(p.unit.clone().into_boxed_str()),
            description: String::new(),
        })
        .collect();
    let header = options.header.unwrap_or(header);
    let mut writer = ResultsWriter::create_named(&results, &channels, Naming::Replace, header)?;
    let mut history: Vec<Vec<(f64, f64)>> =
        vec![Vec::new(); if plot_path.is_some() { probes.len().min(MAX_PLOT_PANELS) } else { 0 }];
    let mut record = |writer: &mut ResultsWriter, t: f64, values: &[f64]| -> Result<(), WriteError> {
        for (h, v) in history.iter_mut().zip(values) {
            h.push((t, *v));
        }
        writer.write(t, values)
    };
    record(&mut writer, start, &first)?;
    let grid = Grid::new(start, stop, step);
    let last = grid.stop - grid.time(grid.steps - 1);
    if (last - step).abs() > 1e-9 * step {
        eprintln!(
            "warning: step = {} s does not divide stop − start = {} s: the last step is {} s",
            crate::bounds::number(step),
            crate::bounds::number(stop - start),
            crate::bounds::number(last)
        );
    }
    let progress = Progress::new(stop - start, options.progress);
    let mut failure = None;
    let mut steps = Steps::new(grid, jumps);
    let mut ended = None;
    while let Some((t, t_end)) = steps.next() {
        // A step, or the reading of what it recorded, that fails stops the run at t: the rows up to
        // t are finished like those of a complete run, and the FMUs terminated.
        let stepped = coupling.step(algorithm, &iteration, t, t_end).map(|ended| (ended, row(&coupling, &probes)));
        match stepped {
            Ok((None, values)) => record(&mut writer, t_end, &values)?,
            Ok((Some(end), values)) => {
                let alone = coupling.instances.len() == 1;
                let results_end = if alone { end.at } else { t };
                if alone && !same_time(end.at, t) {
                    record(&mut writer, end.at, &values)?;
                }
                let instance = coupling.instances[end.instance].name.clone();
                ended = Some(EarlyEnd { instance, at: end.at, results_end, messages: end.messages });
                break;
            }
            Err(cause) => {
                failure = Some((t, Cut::Step(cause)));
                break;
            }
        }
        progress.set(t_end - start);
        if let Some(signal) = crate::interrupt::requested().filter(|_| !steps.done()) {
            failure = Some((t_end, Cut::Interrupted(signal)));
            break;
        }
    }
    progress.finish();
    // The results are written before any FMU is called again: a crash there cannot lose them.
    let steps = writer.rows().saturating_sub(1);
    let results = match &failure {
        None => writer.finish()?,
        Some((time, cause)) => writer.keep_partial(&format!("stopped at t = {time} s: {cause}"))?,
    };
    // Every FMU is terminated; after a complete run the first refusal fails it, after a failed step
    // terminating is best effort (the FMU may refuse it in that state).
    let mut terminated = Ok(());
    for inst in coupling.instances.iter_mut().filter(|i| i.usable()) {
        let r = inst.terminate();
        if terminated.is_ok() {
            terminated = r;
        }
    }
    let plotted = plot_path.as_ref().map(|path| {
        let panels: Vec<Panel> = probes
            .iter()
            .zip(history)
            .map(|(p, points)| Panel {
                title: p.column.clone(),
                y_label: format!("{} [{}]", p.column, p.unit),
                series: vec![Series::line(p.column.clone(), points)],
            })
            .collect();
        plot("time [s]", &panels, path)
    });
    // A failed step is the news; a plot that failed as well is said beside it, not instead.
    if let Some((time, cause)) = failure {
        return Err(CosimError::Stopped { time, cause, results, plot: plotted.and_then(Result::err).map(Box::new) });
    }
    plotted.transpose()?;
    terminated.map_err(|cause| CosimError::Terminate { cause, results: results.clone() })?;
    Ok(RunSummary { steps, results, plot: plot_path, iterations: coupling.iterations, ended })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(g: Grid) -> Vec<f64> {
        (0..=g.steps).map(|k| g.time(k)).collect()
    }

    /// Steps end at the grid's points and at the jumps between them; a jump at (or within rounding
    /// of) a grid point, the start or a jump already reached adds none.
    #[test]
    fn steps_stop_at_jumps_between_grid_points() {
        let steps: Vec<(f64, f64)> = Steps::new(Grid::new(0.0, 1.0, 0.25), [0.6, 0.5 + 1e-13, 0.1, 0.6, 0.0]).collect();
        assert_eq!(steps, [(0.0, 0.1), (0.1, 0.25), (0.25, 0.5), (0.5, 0.6), (0.6, 0.75), (0.75, 1.0)]);
        let mut s = Steps::new(Grid::new(0.0, 0.5, 0.25), []);
        assert_eq!((s.next(), s.done(), s.next(), s.done()), (Some((0.0, 0.25)), false, Some((0.25, 0.5)), true));
    }

    #[test]
    fn grid_lands_on_stop() {
        assert_eq!(points(Grid::new(0.0, 1.0, 0.25)), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(points(Grid::new(0.0, 1.0, 0.4)), vec![0.0, 0.4, 0.8, 1.0]);
        let g = Grid::new(1.0, 2.0, 0.1);
        assert_eq!(g.steps, 10);
        assert_eq!(g.time(10), 2.0);
        // 10^12 steps cost no memory (a stored grid was 8 TB).
        let g = Grid::new(0.0, 1e6, 1e-6);
        assert_eq!((g.steps, g.time(g.steps), g.time(1)), (1_000_000_000_000, 1e6, 1e-6));
    }
}
