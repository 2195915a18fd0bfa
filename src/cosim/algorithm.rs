//! Advancing a system of FMUs over one communication step [t, t + h].
//!
//! Every algorithm passes sources to an FMU as the secant over the step (value at t, slope to the
//! value at t + h) if the FMU can interpolate inputs, else held at t. Connections:
//!
//! - **Jacobi**: every FMU steps at once (in parallel, with rayon) from its inputs at t: each connected
//!   input is held at the producer's output at t. Results do not depend on the thread count. It is a
//!   one-step-lag explicit coupling, first-order accurate, and stable only when the coupling is weak:
//!   a disturbance that goes round a loop must come back smaller. For a support of mass m carrying
//!   liquid whose impulsive mass is m_imp, the round trip support → tank → support (two steps in
//!   Jacobi) multiplies it by −m_imp/m, whatever the step (the added-mass effect of fluid–structure
//!   coupling): Jacobi diverges once m_imp > m. Measured with the 3 m × 2 m tank (m_imp ≈ 3.64 t with
//!   three modes), h = 0.02 s: m = 3.4 t diverges (caught at t ≈ 2.2 s), m = 4.1 t runs stably.
//! - **Gauss-Seidel**: FMUs step one after the other in the order of the connections (a topological
//!   order; a loop is torn at its first instance in file order). An FMU downstream of another receives
//!   that one's outputs at t + h (as a ramp from the value at t when it interpolates inputs, else held);
//!   only the torn connections lag a step. The same limit m_imp < m (the round trip now takes one
//!   step), with a smaller error than Jacobi's.
//! - **Iterative**: Gauss-Seidel repeated on the same step: all FMU states are saved at t
//!   (`fmi2GetFMUstate`), the step is taken with a guess of every torn connection's value at t + h
//!   (ramped from its value at t), the guess is updated with Aitken-relaxed fixed-point iteration
//!   from the new outputs, and the FMUs are rolled back (`fmi2SetFMUstate`) until the guesses agree with
//!   the outputs to `tolerance`. The converged step is an implicit coupling: stable for any mass ratio
//!   and step for linear elastic supports (a few iterations per step; Aitken makes a linear loop
//!   converge in two or three). It needs `canGetAndSetFMUstate` from every FMU.

use super::fmu::{FmuError, Instance, Stepped};
use super::log::LogMessage;
use super::model_description::BaseType;
use super::system::{Algorithm, Connection, Iteration, Source};
use rayon::prelude::*;

/// Why a step could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error(transparent)]
    Fmu(#[from] FmuError),
    #[error(
        "the explicit coupling diverges on the connection {connection}: over the last {steps} steps its value oscillated from step to step while its peak grew ×{growth:.3e}; the coupling is unstable (e.g. heavy liquid on a light support: impulsive mass > support mass). Use algorithm = \"iterative\", or a heavier / stiffer coupling partner"
    )]
    Diverged { connection: String, steps: usize, growth: f64 },
    #[error(
        "the iterative coupling did not converge in {iterations} iterations: connection {connection} still changes by {residual:e} (allowed: {absolute:e} + {tolerance:e} × {scale:e}; a value that is a small difference of large ones carries their rounding noise: set iteration.absolute_tolerance above it)"
    )]
    NotConverged { connection: String, iterations: usize, residual: f64, absolute: f64, tolerance: f64, scale: f64 },
    #[error("{instance}.{variable} is not finite ({value})")]
    NonFinite { instance: String, variable: String, value: f64 },
}

/// An FMU that ended the simulation in a step (fmi2Discard, then fmi2Terminated = true): the run ends
/// there.
#[derive(Clone, Debug, PartialEq)]
pub struct Ended {
    /// Its position among the instances.
    pub instance: usize,
    /// Where it stopped [s] (its fmi2LastSuccessfulTime).
    pub at: f64,
    /// What it logged in the step.
    pub messages: Vec<LogMessage>,
}

/// The first instance of `results` (in instance order) that ended the simulation.
fn first_ended(results: impl IntoIterator<Item = Stepped>) -> Option<Ended> {
    results.into_iter().enumerate().find_map(|(instance, s)| match s {
        Stepped::Ended { at, messages } => Some(Ended { instance, at, messages }),
        Stepped::Complete => None,
    })
}

/// Where a connection's value at the step's end comes from.
#[derive(Clone, Copy)]
enum End<'a> {
    /// Held at its value at the step's start (Jacobi).
    Held,
    /// A Gauss-Seidel sweep: torn connections end at the given guesses, the others at the producer's
    /// value just computed.
    Sweep(&'a [f64]),
}

/// What drives one input.
#[derive(Clone, Copy, Debug)]
enum Driver {
    Source(usize),
    Connection(usize),
}

/// Steps per window of the divergence check, windows in a row, and the growth over them that count as
/// divergence.
pub const DIVERGENCE_WINDOW: usize = 4;
pub const DIVERGENCE_WINDOWS: usize = 3;
pub const DIVERGENCE_GROWTH: f64 = 10.0;

/// Watches the exchanged values of an explicit coupling for the signature of its instability: over
/// windows of [`DIVERGENCE_WINDOW`] steps, the values change from step to step by more than half their
/// size (Σ|y_new − y_used| > ½ Σ|y_new|: the signal is dominated by step-to-step oscillation, which a
/// resolved signal, with ratio ≈ ωh, is not) while their peak grows, for [`DIVERGENCE_WINDOWS`] windows
/// in a row and by at least [`DIVERGENCE_GROWTH`] from the first of them.
#[derive(Clone, Debug)]
struct DivergenceMonitor {
    steps: usize,
    defect: Vec<f64>,
    size: Vec<f64>,
    peak: Vec<f64>,
    previous_peak: Vec<f64>,
    streak: Vec<usize>,
    base: Vec<f64>,
}

impl DivergenceMonitor {
    fn new(n: usize) -> Self {
        let z = vec![0.0; n];
        DivergenceMonitor {
            steps: 0,
            defect: z.clone(),
            size: z.clone(),
            peak: z.clone(),
            previous_peak: z.clone(),
            streak: vec![0; n],
            base: z,
        }
    }

    /// Adds one step: `used[c]` is the value connection c's consumer was given for the step's end,
    /// `new[c]` the producer's new value. Returns (connection, steps, growth) once one diverges.
    fn update(&mut self, used: &[f64], new: &[f64]) -> Option<(usize, usize, f64)> {
        for c in 0..new.len() {
            self.defect[c] += (new[c] - used[c]).abs();
            self.size[c] += new[c].abs();
            self.peak[c] = self.peak[c].max(new[c].abs());
        }
        self.steps += 1;
        if self.steps < DIVERGENCE_WINDOW {
            return None;
        }
        self.steps = 0;
        let mut diverged = None;
        for c in 0..new.len() {
            let peak = self.peak[c];
            if self.defect[c] > 0.5 * self.size[c] && peak > self.previous_peak[c] {
                if self.streak[c] == 0 {
                    self.base[c] = peak;
                }
                self.streak[c] += 1;
            } else {
                self.streak[c] = 0;
            }
            let growth = peak / self.base[c].max(f64::MIN_POSITIVE);
            if diverged.is_none() && self.streak[c] >= DIVERGENCE_WINDOWS && growth >= DIVERGENCE_GROWTH {
                diverged = Some((c, self.streak[c] * DIVERGENCE_WINDOW, growth));
            }
            self.previous_peak[c] = peak;
            (self.defect[c], self.size[c], self.peak[c]) = (0.0, 0.0, 0.0);
        }
        diverged
    }
}

/// The running FMUs and the values they exchange.
pub struct Coupling {
    pub instances: Vec<Instance>,
    /// Per instance: the numeric variables (base type, value reference) read after every step, and
    /// their current values (an Integer or a Boolean as the f64 of its value, exactly).
    reads: Vec<Vec<Var>>,
    pub values: Vec<Vec<f64>>,
    /// Per instance: its driven numeric inputs.
    inputs: Vec<Vec<(Var, Driver)>>,
    /// The String connections: the input takes the output's value at each step's start.
    strings: Vec<Connection>,
    /// Per connection: where its producer's value sits in `values`.
    producer: Vec<(usize, usize)>,
    connections: Vec<Connection>,
    sources: Vec<Source>,
    /// Gauss-Seidel order, and which connections lag (their producer steps at or after their consumer).
    order: Vec<usize>,
    torn: Vec<bool>,
    interpolate: Vec<bool>,
    monitor: DivergenceMonitor,
    /// Per torn connection: the largest |value| seen (the scale of the convergence test).
    scale: Vec<f64>,
    /// Iterations taken by the iterative algorithm: total and most in one step.
    pub iterations: (usize, usize),
}

/// A topological order of the instances along the connections; when the rest is a loop, the first
/// remaining instance in file order goes next.
fn order(n: usize, connections: &[Connection]) -> Vec<usize> {
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let waiting =
            |i: usize| connections.iter().any(|c| c.to.instance == i && c.from.instance != i && !done[c.from.instance]);
        let next = (0..n).find(|&i| !done[i] && !waiting(i)).or_else(|| (0..n).find(|&i| !done[i]));
        let Some(i) = next else { break };
        done[i] = true;
        order.push(i);
    }
    order
}

impl Coupling {
    /// `extra_reads[i]`: numeric variables of instance i to read after each step besides the
    /// connection sources (the recorded ones).
    pub fn new(
        instances: Vec<Instance>,
        connections: Vec<Connection>,
        sources: Vec<Source>,
        extra_reads: Vec<Vec<Var>>,
    ) -> Coupling {
        let n = instances.len();
        let (strings, connections): (Vec<Connection>, Vec<Connection>) =
            connections.into_iter().partition(|c| c.from.base == BaseType::String);
        let mut reads: Vec<Vec<Var>> = vec![Vec::new(); n];
        let index = |reads: &mut Vec<Vec<Var>>, i: usize, var: Var| match reads[i].iter().position(|&v| v == var) {
            Some(k) => k,
            None => {
                reads[i].push(var);
                reads[i].len() - 1
            }
        };
        let producer = connections
            .iter()
            .map(|c| (c.from.instance, index(&mut reads, c.from.instance, (c.from.base, c.from.vr))))
            .collect();
        for (i, vars) in extra_reads.into_iter().enumerate() {
            for var in vars {
                index(&mut reads, i, var);
            }
        }
        let mut inputs = vec![Vec::new(); n];
        for (k, s) in sources.iter().enumerate() {
            inputs[s.to.instance].push(((s.to.base, s.to.vr), Driver::Source(k)));
        }
        for (k, c) in connections.iter().enumerate() {
            inputs[c.to.instance].push(((c.to.base, c.to.vr), Driver::Connection(k)));
        }
        let order = order(n, &connections);
        let position = |i: usize| order.iter().position(|&o| o == i).unwrap_or(0);
        let torn = connections.iter().map(|c| position(c.from.instance) >= position(c.to.instance)).collect();
        let interpolate = instances.iter().map(|i| i.can_interpolate_inputs()).collect();
        let values = reads.iter().map(|r| vec![0.0; r.len()]).collect();
        let m = connections.len();
        Coupling {
            instances,
            reads,
            values,
            inputs,
            strings,
            producer,
            connections,
            sources,
            order,
            torn,
            interpolate,
            monitor: DivergenceMonitor::new(m),
            scale: vec![0.0; m],
            iterations: (0, 0),
        }
    }

    /// The current value of the numeric variable `var` of instance `i` (one of those read after each
    /// step).
    pub fn value(&self, i: usize, var: Var) -> Option<f64> {
        self.reads[i].iter().position(|&v| v == var).map(|k| self.values[i][k])
    }

    /// Sets the source-driven inputs to their values at `t` (initialisation): before a jump at t,
    /// which the first step starts from, as fmpy and fmusim initialise.
    pub fn set_sources(&mut self, t: f64) -> Result<(), FmuError> {
        for s in &self.sources {
            set(&mut self.instances[s.to.instance], &[(s.to.base, s.to.vr)], &[s.signal.before(t)])?;
        }
        Ok(())
    }

    /// Passes every String connection's output to its input (at a step's start).
    fn pass_strings(&mut self) -> Result<(), FmuError> {
        for c in &self.strings {
            let text = self.instances[c.from.instance].get_string(&[c.from.vr])?;
            self.instances[c.to.instance].set_string(&[c.to.vr], &text)?;
        }
        Ok(())
    }

    /// Reads every instance's outputs (after initialisation).
    pub fn read_all(&mut self) -> Result<(), StepError> {
        for i in 0..self.instances.len() {
            read(&mut self.instances[i], &self.reads[i], &mut self.values[i])?;
        }
        Ok(())
    }

    fn connection_value(&self, c: usize) -> f64 {
        let (i, k) = self.producer[c];
        self.values[i][k]
    }

    /// Advances every FMU from `t` to `t_end`; `Some` when an FMU ended the simulation in the step
    /// (the others may have reached `t_end`, or, stepped after it, not have been stepped).
    pub fn step(
        &mut self,
        algorithm: Algorithm,
        settings: &Iteration,
        t: f64,
        t_end: f64,
    ) -> Result<Option<Ended>, StepError> {
        self.pass_strings()?;
        match algorithm {
            Algorithm::Jacobi => self.jacobi(t, t_end),
            Algorithm::GaussSeidel => {
                let before: Vec<f64> = (0..self.connections.len()).map(|c| self.connection_value(c)).collect();
                if let Some(ended) = self.sweep(t, t_end, &before, &before)? {
                    return Ok(Some(ended));
                }
                // Downstream inputs ended at their producer's new value; only torn ones lag.
                let used: Vec<f64> = (0..self.connections.len())
                    .map(|c| if self.torn[c] { before[c] } else { self.connection_value(c) })
                    .collect();
                self.watch(&used).map(|()| None)
            }
            Algorithm::Iterative => self.iterate(settings, t, t_end),
        }
    }

    fn jacobi(&mut self, t: f64, t_end: f64) -> Result<Option<Ended>, StepError> {
        let held: Vec<f64> = (0..self.connections.len()).map(|c| self.connection_value(c)).collect();
        let jobs: Vec<(Vec<Var>, Vec<f64>, Vec<f64>)> =
            (0..self.instances.len()).map(|i| self.input_values(i, t, t_end, &held, End::Held)).collect();
        let h = t_end - t;
        let results: Vec<Result<Stepped, StepError>> = self
            .instances
            .par_iter_mut()
            .zip(self.values.par_iter_mut())
            .zip(self.reads.par_iter())
            .zip(self.interpolate.par_iter())
            .zip(jobs.into_par_iter())
            .map(|((((inst, values), reads), &interp), (vrs, vals, slopes))| {
                apply(inst, interp, &vrs, &vals, &slopes)?;
                let stepped = inst.do_step(t, h)?;
                read(inst, reads, values).map(|()| stepped)
            })
            .collect();
        let ended = first_ended(results.into_iter().collect::<Result<Vec<_>, _>>()?);
        if ended.is_some() {
            return Ok(ended);
        }
        self.watch(&held).map(|()| None)
    }

    /// Checks every connection against the value its consumer used at the step's end.
    fn watch(&mut self, used: &[f64]) -> Result<(), StepError> {
        let new: Vec<f64> = (0..self.connections.len()).map(|c| self.connection_value(c)).collect();
        match self.monitor.update(used, &new) {
            Some((c, steps, growth)) => {
                Err(StepError::Diverged { connection: self.connections[c].label.clone(), steps, growth })
            }
            None => Ok(()),
        }
    }

    /// The inputs of instance `i` over [t, t_end]: (variables, values at t, slopes). A connection's
    /// value at t is `start[c]`, at t_end as `end` says; an FMU that cannot interpolate gets the end
    /// value held, and so does every input that is not a Real.
    fn input_values(
        &self,
        i: usize,
        t: f64,
        t_end: f64,
        start: &[f64],
        end: End<'_>,
    ) -> (Vec<Var>, Vec<f64>, Vec<f64>) {
        let h = t_end - t;
        let (mut vrs, mut vals, mut slopes) = (Vec::new(), Vec::new(), Vec::new());
        for &(var, driver) in &self.inputs[i] {
            let (v, s) = match driver {
                Driver::Source(k) => self.sources[k].signal.over_step(t, t_end),
                Driver::Connection(c) => {
                    let end = match end {
                        End::Held => start[c],
                        End::Sweep(guess) if self.torn[c] => guess[c],
                        End::Sweep(_) => self.connection_value(c),
                    };
                    if self.interpolate[i] && var.0 == BaseType::Real {
                        (start[c], (end - start[c]) / h)
                    } else {
                        (end, 0.0)
                    }
                }
            };
            vrs.push(var);
            vals.push(v);
            slopes.push(s);
        }
        (vrs, vals, slopes)
    }

    /// One Gauss-Seidel sweep: each instance in order, torn connections ending at `end_torn`; it
    /// stops at an instance that ends the simulation.
    fn sweep(&mut self, t: f64, t_end: f64, start: &[f64], end_torn: &[f64]) -> Result<Option<Ended>, StepError> {
        for k in 0..self.order.len() {
            let i = self.order[k];
            let (vrs, vals, slopes) = self.input_values(i, t, t_end, start, End::Sweep(end_torn));
            let inst = &mut self.instances[i];
            apply(inst, self.interpolate[i], &vrs, &vals, &slopes)?;
            let stepped = inst.do_step(t, t_end - t)?;
            read(inst, &self.reads[i], &mut self.values[i])?;
            if let Stepped::Ended { at, messages } = stepped {
                return Ok(Some(Ended { instance: i, at, messages }));
            }
        }
        Ok(None)
    }

    fn iterate(&mut self, settings: &Iteration, t: f64, t_end: f64) -> Result<Option<Ended>, StepError> {
        for inst in &mut self.instances {
            inst.save_state()?;
        }
        let start: Vec<f64> = (0..self.connections.len()).map(|c| self.connection_value(c)).collect();
        let saved_values = self.values.clone();
        let torn: Vec<usize> = (0..self.connections.len()).filter(|&c| self.torn[c]).collect();
        let mut guess = start.clone();
        let mut omega = settings.relaxation;
        let mut previous: Option<Vec<f64>> = None;
        for iteration in 1..=settings.max_iterations {
            if let Some(ended) = self.sweep(t, t_end, &start, &guess)? {
                return Ok(Some(ended));
            }
            let residual: Vec<f64> = torn.iter().map(|&c| self.connection_value(c) - guess[c]).collect();
            let mut worst: Option<(usize, f64)> = None;
            for (j, &c) in torn.iter().enumerate() {
                self.scale[c] = self.scale[c].max(self.connection_value(c).abs()).max(guess[c].abs());
                let excess = residual[j].abs() - (settings.absolute_tolerance + settings.tolerance * self.scale[c]);
                if excess > 0.0 && worst.is_none_or(|(_, e)| excess > e) {
                    worst = Some((j, excess));
                }
            }
            let Some((j, _)) = worst else {
                self.iterations = (self.iterations.0 + iteration, self.iterations.1.max(iteration));
                return Ok(None);
            };
            if iteration == settings.max_iterations {
                let c = torn[j];
                return Err(StepError::NotConverged {
                    connection: self.connections[c].label.clone(),
                    iterations: iteration,
                    residual: residual[j].abs(),
                    absolute: settings.absolute_tolerance,
                    tolerance: settings.tolerance,
                    scale: self.scale[c],
                });
            }
            // Aitken's Δ² over the Real connections: ω ← −ω (r_prev · Δr) / |Δr|²; the others take the
            // value just computed (a relaxed Integer or Boolean is no value of its type).
            let real = |j: &usize| self.connections[torn[*j]].from.base == BaseType::Real;
            if let Some(prev) = &previous {
                let dr: Vec<(usize, f64)> = (0..torn.len()).filter(real).map(|j| (j, residual[j] - prev[j])).collect();
                let denominator: f64 = dr.iter().map(|(_, d)| d * d).sum();
                if denominator > 0.0 {
                    omega = -omega * dr.iter().map(|&(j, d)| prev[j] * d).sum::<f64>() / denominator;
                }
            }
            for (j, &c) in torn.iter().enumerate() {
                guess[c] += if real(&j) { omega * residual[j] } else { residual[j] };
            }
            previous = Some(residual);
            for inst in &mut self.instances {
                inst.restore_state()?;
            }
            self.values.clone_from(&saved_values);
        }
        unreachable!("the loop returns on its last iteration")
    }
}

/// A numeric variable of one instance: its base type and value reference.
pub type Var = (BaseType, u32);

/// Sets the numeric inputs `vars` to `values` (an Integer or a Boolean from the f64 of its value),
/// one call per base type.
fn set(inst: &mut Instance, vars: &[Var], values: &[f64]) -> Result<(), FmuError> {
    let of = |base: BaseType| -> (Vec<u32>, Vec<f64>) {
        vars.iter().zip(values).filter(|(v, _)| v.0 == base).map(|(v, x)| (v.1, *x)).unzip()
    };
    let (vrs, reals) = of(BaseType::Real);
    if !vrs.is_empty() {
        inst.set_real(&vrs, &reals)?;
    }
    let (vrs, integers) = of(BaseType::Integer);
    if !vrs.is_empty() {
        inst.set_integer(&vrs, &integers.iter().map(|&x| x as i32).collect::<Vec<_>>())?;
    }
    let (vrs, booleans) = of(BaseType::Boolean);
    if !vrs.is_empty() {
        inst.set_boolean(&vrs, &booleans.iter().map(|&x| x != 0.0).collect::<Vec<_>>())?;
    }
    Ok(())
}

fn apply(inst: &mut Instance, interpolate: bool, vars: &[Var], vals: &[f64], slopes: &[f64]) -> Result<(), FmuError> {
    set(inst, vars, vals)?;
    let (vrs, slopes): (Vec<u32>, Vec<f64>) =
        vars.iter().zip(slopes).filter(|(v, _)| v.0 == BaseType::Real).map(|(v, s)| (v.1, *s)).unzip();
    if interpolate && !vrs.is_empty() { inst.set_real_input_slopes(&vrs, &slopes) } else { Ok(()) }
}

/// Reads the numeric variables `reads` into `values`, one call per base type; a Real that is not
/// finite is an error.
fn read(inst: &mut Instance, reads: &[Var], values: &mut [f64]) -> Result<(), StepError> {
    for base in [BaseType::Real, BaseType::Integer, BaseType::Boolean] {
        let (slots, vrs): (Vec<usize>, Vec<u32>) =
            reads.iter().enumerate().filter(|(_, v)| v.0 == base).map(|(k, v)| (k, v.1)).unzip();
        if vrs.is_empty() {
            continue;
        }
        let new: Vec<f64> = match base {
            BaseType::Integer => inst.get_integer(&vrs)?.into_iter().map(f64::from).collect(),
            BaseType::Boolean => inst.get_boolean(&vrs)?.into_iter().map(|b| f64::from(u8::from(b))).collect(),
            _ => inst.get_real(&vrs)?,
        };
        if let Some((k, v)) = new.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StepError::NonFinite {
                instance: inst.name.clone(),
                variable: inst.variable_name(BaseType::Real, vrs[k]),
                value: *v,
            });
        }
        for (slot, v) in slots.into_iter().zip(new) {
            values[slot] = v;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cosim::system::Port;

    fn conn(from: usize, to: usize) -> Connection {
        let port = |instance, vr| Port { instance, base: BaseType::Real, vr };
        Connection { from: port(from, 0), to: port(to, 1), label: String::new() }
    }

    #[test]
    fn order_follows_connections_and_tears_loops_at_the_first_instance() {
        assert_eq!(order(3, &[conn(2, 1), conn(1, 0)]), vec![2, 1, 0]);
        assert_eq!(order(2, &[conn(0, 1), conn(1, 0)]), vec![0, 1]);
        assert_eq!(order(3, &[conn(1, 2), conn(2, 1)]), vec![0, 1, 2]);
    }

    fn trips(series: impl Fn(usize) -> f64, steps: usize) -> Option<(usize, usize, f64)> {
        let mut m = DivergenceMonitor::new(1);
        (0..steps).find_map(|k| m.update(&[series(k)], &[series(k + 1)]).map(|(_, n, g)| (k + 1, n, g)))
    }

    #[test]
    fn divergence_needs_growing_step_to_step_oscillation() {
        // A resolved sine, even a growing one, never trips it.
        assert_eq!(trips(|k| (0.05 * k as f64).sin() * 1.01f64.powi(k as i32), 4000), None);
        // y_{k+1} = −1.5 y_k trips it after three windows.
        let (k, steps, growth) = trips(|k| 1e-3 * (-1.5f64).powi(k as i32), 40).unwrap();
        assert_eq!((k, steps), (12, 12));
        assert!((growth - 1.5f64.powi(8)).abs() < 1e-9 * growth, "{growth}");
        // The period-4 pattern of Jacobi on an added-mass loop: y_{k+2} = −3 y_k.
        assert!(trips(|k| 3f64.powi((k / 2) as i32) * if (k / 2) % 2 == 0 { 1.0 } else { -1.0 }, 40).is_some());
    }
}
