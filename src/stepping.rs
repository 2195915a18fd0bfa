//! The output loop shared by `slosh run` and sweeps: advance a model to each output time under a
//! base acceleration, and record the state there — finite outputs only, and not past a stop request
//! ([`crate::interrupt`]).

use crate::error::SolverError;
use crate::interrupt::Signal;
use crate::model::{Acceleration, Outputs, TankModel};

/// Why a run ended before its last output time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Stop {
    /// The model failed, or its outputs were not finite numbers; the rows up to its last good
    /// state are recorded.
    #[error("solver failed {0}")]
    Solver(#[from] SolverError),
    /// SIGINT or SIGTERM came; the rows up to `time` [s] are recorded.
    #[error("interrupted by {} at t = {time} s", signal.name())]
    Interrupted { signal: Signal, time: f64 },
}

/// How the base acceleration varies within one output interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InputMode {
    /// The excitation evaluated at every internal sub-step
    Linear,
    /// Zero-order hold of the value at the start of the interval, as an FMI master holding its input over a communication step
    /// (the model's clock snapped to whole nanoseconds, as the FMU's is)
    Hold,
}

/// The most output rows a run may have: its output times are held in memory.
pub const MAX_ROWS: f64 = 1e8;

/// t_k = k·interval [s] while below `duration` [s], then `duration` itself (an interval within
/// 10⁻⁹ of a whole multiple does not leave a sliver step at the end). Err, for the message after the
/// interval's name, when that is more than [`MAX_ROWS`] rows.
pub fn output_times(duration: f64, interval: f64) -> Result<Vec<f64>, String> {
    let rows = duration / interval;
    if rows.is_nan() || rows > MAX_ROWS {
        return Err(format!(
            "gives {rows:.3e} rows over {} s; at most {MAX_ROWS:e} are allowed",
            crate::bounds::number(duration)
        ));
    }
    let n = ((duration / interval - 1e-9).ceil() as usize).max(1);
    Ok((0..n).map(|k| k as f64 * interval).chain([duration]).collect())
}

/// Advances `model` through the output times, calling `record(model, k, outputs, a_x(t_k))` at each of
/// them (k = 0 before the first step, once the model has sampled a_x(t_0)). Within [t_k, t_k+1] the
/// model sees `a_x` itself (`linear`) or the constant a_x(t_k) (`hold`). Stops at the first solver
/// failure, or outputs or input that are not finite (never recorded), and returns why, the last row
/// recorded being the last good state; or after the row at which a stop was requested.
pub fn step_through<M: TankModel, E>(
    model: &mut M,
    times: &[f64],
    input: InputMode,
    a_x: Acceleration<'_>,
    mut record: impl FnMut(&M, usize, &Outputs, f64) -> Result<(), E>,
) -> Result<Option<Stop>, E> {
    let mut last_good = times[0];
    let mut row = |model: &M, k: usize| -> Result<Option<Stop>, E> {
        let (outputs, a) = (model.outputs(), a_x(times[k]));
        if let Err(e) = outputs.check_finite(a, last_good) {
            return Ok(Some(e.into()));
        }
        record(model, k, &outputs, a)?;
        last_good = times[k];
        match crate::interrupt::requested() {
            Some(signal) if k + 1 < times.len() => Ok(Some(Stop::Interrupted { signal, time: times[k] })),
            _ => Ok(None),
        }
    };
    // The first row's outputs hold the input at the start (the impulsive pressure of a_x(t0)).
    if let Err(e) = model.advance(times[0], a_x) {
        return Ok(Some(e.into()));
    }
    if let Some(stop) = row(model, 0)? {
        return Ok(Some(stop));
    }
    for (k, window) in times.windows(2).enumerate() {
        let (t0, t1) = (window[0], window[1]);
        let advanced = match input {
            InputMode::Linear => model.advance(t1, a_x),
            InputMode::Hold => {
                let held = a_x(t0);
                model.advance(crate::clock::snap(t1), &|_| held)
            }
        };
        if let Err(e) = advanced {
            return Ok(Some(e.into()));
        }
        if let Some(stop) = row(model, k + 1)? {
            return Ok(Some(stop));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Outputs;

    #[test]
    fn output_times_end_exactly_at_the_duration() {
        assert_eq!(output_times(0.05, 0.01).unwrap(), vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05]);
        assert_eq!(output_times(1.0, 0.01).unwrap().len(), 101);
        assert_eq!(output_times(0.025, 0.01).unwrap(), vec![0.0, 0.01, 0.02, 0.025]);
        assert_eq!(output_times(0.5, 2.0).unwrap(), vec![0.0, 0.5]);
        assert_eq!(output_times(1.0, 1e-13).unwrap_err(), "gives 1.000e13 rows over 1 s; at most 1e8 are allowed");
    }

    /// Remembers the input it was given in the middle of every step; fails beyond `fail_after`.
    struct Probe {
        time: f64,
        fail_after: f64,
        seen: Vec<f64>,
    }

    impl TankModel for Probe {
        fn time(&self) -> f64 {
            self.time
        }
        fn advance(&mut self, t_end: f64, a_x: Acceleration<'_>) -> Result<(), SolverError> {
            if t_end > self.fail_after {
                return Err(SolverError { time: self.time, cause: crate::FailureCause::NonFinite("pressure") });
            }
            self.seen.push(a_x(0.5 * (self.time + t_end)));
            self.time = t_end;
            Ok(())
        }
        fn outputs(&self) -> Outputs {
            Outputs { time: self.time, ..Outputs::default() }
        }
    }

    fn probe(input: InputMode, fail_after: f64) -> (Probe, Vec<(usize, f64, f64)>, Option<Stop>) {
        let mut model = Probe { time: 0.0, fail_after, seen: Vec::new() };
        let mut rows = Vec::new();
        let times = output_times(0.05, 0.01).unwrap();
        let failure = step_through(&mut model, &times, input, &|t| 100.0 * t, |m, k, _, a| {
            rows.push((k, m.time(), a));
            Ok::<(), ()>(())
        })
        .unwrap();
        (model, rows, failure)
    }

    #[test]
    fn linear_input_follows_the_excitation_and_hold_keeps_the_start_value() {
        let (model, rows, failure) = probe(InputMode::Linear, f64::INFINITY);
        assert_eq!(failure, None);
        assert_eq!(rows.len(), 6);
        for (k, (row, t)) in rows.iter().zip(output_times(0.05, 0.01).unwrap()).enumerate() {
            assert_eq!(*row, (k, t, 100.0 * t), "row k is at t_k with the input a_x(t_k)");
        }
        let times = output_times(0.05, 0.01).unwrap();
        // The model samples the input at t_0 first (an advance to its own time), then every step's.
        let midpoints: Vec<f64> = times.windows(2).map(|w| 100.0 * (0.5 * (w[0] + w[1]))).collect();
        assert_eq!(model.seen, [&[0.0][..], &midpoints].concat());
        let (model, _, _) = probe(InputMode::Hold, f64::INFINITY);
        let starts: Vec<f64> = times.windows(2).map(|w| 100.0 * w[0]).collect();
        assert_eq!(model.seen, [&[0.0][..], &starts].concat());
    }

    /// An input (or output) that is not finite is never written: the run stops at the last good row
    /// (`--harmonic 1e308:1` wrote 9,977 non-finite cells and exited 0).
    #[test]
    fn values_that_are_not_finite_stop_the_run_unrecorded() {
        let mut model = Probe { time: 0.0, fail_after: f64::INFINITY, seen: Vec::new() };
        let mut rows = Vec::new();
        let times = output_times(0.05, 0.01).unwrap();
        let a_x = |t: f64| if t > 0.025 { f64::INFINITY } else { t };
        let stop = step_through(&mut model, &times, InputMode::Hold, &a_x, |_, k, _, _| {
            rows.push(k);
            Ok::<(), ()>(())
        })
        .unwrap();
        assert_eq!(rows, [0, 1, 2]);
        let Some(Stop::Solver(e)) = stop else { panic!("{stop:?}") };
        assert_eq!(e.time, 0.02);
        assert_eq!(
            e.to_string(),
            "at t = 0.020000 s: a_x = inf is not a finite number: the state is beyond what the model can represent"
        );
    }

    #[test]
    fn a_solver_failure_stops_after_recording_the_last_good_state() {
        let (model, rows, failure) = probe(InputMode::Linear, 0.025);
        let Some(Stop::Solver(failure)) = failure else { panic!("the step to 0.03 fails") };
        assert_eq!(failure.time, 0.02);
        assert_eq!(model.time, 0.02);
        assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1, 2]);
    }
}
