//! One FMU instance: the co-simulation state machine of FMI 2.0 (section 4.2.4), the checks on every
//! call, and the FMU state. Plain safe Rust; [`super::abi`] turns C pointers into the slices used here.

use super::description::guid;
use super::logger::{DISCARD, ERROR, Logger, Status, WARNING};
use super::model::{Experiment, FmuModel, Inputs, StepFailure};
use super::variables::{BaseType, Causality, Table, Value, ValueRef, Values, check_value};
use crate::clock::snap;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ffi::CString;

/// The states of the co-simulation state machine. Steps run synchronously, so `stepInProgress` and
/// `stepCanceled` never occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// Entered when a call returns fmi2Error; left by fmi2Reset or fmi2SetFMUstate.
    Error,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepFailed => "stepFailed",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
        }
    }
}

use Phase::*;

/// The states where values may be read, and FMU states got and set (the standard's tables).
const READABLE: &[Phase] = &[InitializationMode, StepComplete, StepFailed, Terminated, Error];
const ANY_STATE: &[Phase] = &[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error];
const STATUS_QUERY: &[Phase] = &[StepComplete, StepFailed, Terminated];

/// Why a call did not simply succeed (fmi2Warning, fmi2Discard, fmi2Error): the status to return and the
/// message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub status: Status,
    pub message: String,
}

impl Failure {
    pub fn error(message: impl Into<String>) -> Failure {
        Failure { status: ERROR, message: message.into() }
    }
    fn discard(message: impl Into<String>) -> Failure {
        Failure { status: DISCARD, message: message.into() }
    }
    /// A call that did what it was asked, but not all of it as asked: fmi2Warning, logged.
    fn warning(message: impl Into<String>) -> Failure {
        Failure { status: WARNING, message: message.into() }
    }
}

/// Everything that `fmi2GetFMUstate` saves: the state machine, time, every variable's value, the
/// input derivatives and the model. Restoring it and continuing is bitwise the uninterrupted run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State<M> {
    phase: Phase,
    experiment: Experiment,
    /// Current communication point [s]; after a failed step, the last good time.
    time: f64,
    values: Vec<Value>,
    /// First derivatives of Real inputs at the current communication point (`fmi2SetRealInputDerivatives`),
    /// used by the next step only.
    derivatives: BTreeMap<ValueRef, f64>,
    /// The model, once built from the current parameters.
    model: Option<M>,
    /// Inputs were set since the outputs were computed: the outputs that depend on them directly are
    /// computed anew before they are read.
    #[serde(default)]
    inputs_set: bool,
}

/// The serialised form of a state: tied to the GUID so that a state of another FMU is refused, and
/// naming the model so that the refusal says whose state it is.
#[derive(Serialize)]
struct Serialized<'a, M> {
    guid: &'a str,
    fmu: &'a str,
    state: &'a State<M>,
}

/// What a serialised state says about its origin, read before the state itself: another FMU's
/// state has another layout, and would otherwise fail on a missing field instead of on the GUID.
#[derive(Deserialize)]
struct Origin {
    guid: String,
    /// The model identifier; absent in states serialised before it was written.
    fmu: Option<String>,
}

/// The state of a serialised state, read once its origin is known to be this FMU.
#[derive(Deserialize)]
struct Stored<M> {
    state: State<M>,
}

/// Whether a call reads or sets values, for the function a message points to.
#[derive(Clone, Copy)]
enum Access {
    Get,
    Set,
}

/// Tolerance on `currentCommunicationPoint` against the instance's time [s], relative to
/// max(1, |t|): masters that compute t_k = t0 + k·h rather than accumulate differ by rounding only.
const TIME_TOLERANCE: f64 = 1e-9;

pub struct Instance<M> {
    pub logger: Logger,
    table: Table,
    /// The model identifier, written into serialised states.
    identifier: &'static str,
    guid: String,
    state: State<M>,
    /// Keeps the strings returned by fmi2GetString alive until the next call.
    strings: Vec<CString>,
}

impl<M: FmuModel> Instance<M> {
    /// A new instance, after checking the GUID the master read from the XML.
    pub fn new(logger: Logger, master_guid: &str) -> Result<Instance<M>, (Logger, String)> {
        let info = M::info();
        let own = match guid(&info) {
            Ok(g) => g,
            Err(e) => return Err((logger, e.to_string())),
        };
        if master_guid != own {
            return Err((
                logger,
                format!(
                    "GUID {master_guid:?} does not match this binary's {own}: the modelDescription.xml is from another build"
                ),
            ));
        }
        let table = match Table::new(info.variables) {
            Ok(t) => t,
            Err(e) => return Err((logger, e.to_string())),
        };
        let state = Self::fresh_state(&table);
        Ok(Instance { logger, table, identifier: info.identifier, guid: own, state, strings: Vec::new() })
    }

    fn fresh_state(table: &Table) -> State<M> {
        State {
            phase: Instantiated,
            experiment: Experiment::default(),
            time: 0.0,
            values: table.start_values(),
            derivatives: BTreeMap::new(),
            model: None,
            inputs_set: false,
        }
    }

    pub fn phase(&self) -> Phase {
        self.state.phase
    }

    /// Logs a failed call; an fmi2Error puts the instance into the error state.
    pub fn fail(&mut self, function: &str, failure: &Failure) {
        self.logger.log(failure.status, &format!("{function}: {}", failure.message));
        if failure.status == ERROR {
            self.state.phase = Error;
        }
    }

    fn require(&self, allowed: &[Phase]) -> Result<(), Failure> {
        if allowed.contains(&self.state.phase) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|p| p.name()).collect();
        Err(Failure::error(format!(
            "not allowed in state {} (allowed in: {})",
            self.state.phase.name(),
            names.join(", ")
        )))
    }

    fn values(&self) -> Values<'_> {
        Values { table: &self.table, slots: &self.state.values }
    }

    /// Builds the model from the current values if it is not built yet, and computes its outputs.
    fn ensure_model(&mut self) -> Result<(), Failure> {
        if self.state.model.is_none() {
            let model = M::initialize(self.values(), self.state.experiment).map_err(|e| Failure::error(e.0))?;
            self.state.model = Some(model);
            self.update_outputs().map_err(|f| Failure::error(f.message))?;
        }
        Ok(())
    }

    fn update_outputs(&mut self) -> Result<(), Failure> {
        let Some(model) = &self.state.model else { return Ok(()) };
        let outputs = model.outputs();
        let slots: Vec<usize> = self.table.real_outputs().collect();
        if outputs.len() != slots.len() {
            return Err(Failure::error(format!(
                "internal error: the model reports {} outputs, its table declares {}",
                outputs.len(),
                slots.len()
            )));
        }
        if let Some((i, v)) = slots.iter().zip(&outputs).find(|(_, v)| !v.is_finite()) {
            return Err(Failure::discard(format!("output {} = {v} is not finite", self.table.variables()[*i].name)));
        }
        for (i, v) in slots.into_iter().zip(outputs) {
            self.state.values[i] = Value::Real(v);
        }
        Ok(())
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>, tolerance: Option<f64>) -> Result<(), Failure> {
        self.require(&[Instantiated])?;
        if !start.is_finite() {
            return Err(Failure::error(format!("startTime = {start} is not a finite number")));
        }
        if let Some(stop) = stop.filter(|s| s.is_nan() || *s < start) {
            return Err(Failure::error(format!("stopTime = {stop} is before startTime = {start}")));
        }
        if let Some(tol) = tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(Failure::error(format!("tolerance = {tol}: must be a finite number > 0")));
        }
        let start = snap(start);
        self.state.experiment = Experiment { start_time: start, tolerance, stop_time: stop };
        self.state.time = start;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> Result<(), Failure> {
        self.require(&[Instantiated])?;
        self.state.phase = InitializationMode;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Result<(), Failure> {
        self.require(&[InitializationMode])?;
        self.ensure_model()?;
        self.state.phase = StepComplete;
        let note = self.state.model.as_ref().and_then(M::setup_note);
        let mut message = format!("initialised at t = {} s", self.state.time);
        if let Some(n) = &note {
            message += &format!(": {}", n.message);
        }
        if note.is_some_and(|n| n.warning) {
            return Err(Failure::warning(message));
        }
        self.logger.log(super::logger::OK, &message);
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), Failure> {
        self.require(&[StepComplete, StepFailed])?;
        self.state.phase = Terminated;
        self.logger.info(|| format!("terminated at t = {} s", self.state.time));
        Ok(())
    }

    /// Back to the state after fmi2Instantiate, every variable at its start value.
    pub fn reset(&mut self) -> Result<(), Failure> {
        self.require(ANY_STATE)?;
        self.state = Self::fresh_state(&self.table);
        Ok(())
    }

    /// The variable of base type `base` with value reference `vr`. When `vr` is a variable of another
    /// type (an Enumeration set as a String, an Integer as a Real), the message names it, its type and
    /// the function to use.
    fn lookup(&self, base: BaseType, vr: ValueRef, access: Access) -> Result<usize, Failure> {
        self.table.find(base, vr).ok_or_else(|| {
            let mut message = format!("no {} variable has value reference {vr}", base.as_str());
            let (verb, prefix) = match access {
                Access::Get => ("read", "Get"),
                Access::Set => ("set", "Set"),
            };
            let others: Vec<String> = self
                .table
                .others(base, vr)
                .map(|v| {
                    format!("{}, {}, {verb} with fmi2{prefix}{}", v.name, v.kind.describe(), v.kind.base().as_str())
                })
                .collect();
            if !others.is_empty() {
                message += &format!(": it is {}", others.join("; "));
            }
            Failure::error(message)
        })
    }

    /// Sets values; all are checked before any is changed.
    pub fn set(&mut self, base: BaseType, vrs: &[ValueRef], values: Vec<Value>) -> Result<(), Failure> {
        self.require(&[Instantiated, InitializationMode, StepComplete])?;
        let mut checked = Vec::with_capacity(vrs.len());
        for (&vr, value) in vrs.iter().zip(values) {
            let i = self.lookup(base, vr, Access::Set)?;
            let v = &self.table.variables()[i];
            match v.causality {
                Causality::Output => return Err(Failure::error(format!("{} is an output and cannot be set", v.name))),
                Causality::Parameter if self.state.phase == StepComplete => {
                    return Err(Failure::error(format!(
                        "{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                        v.name
                    )));
                }
                _ => {}
            }
            check_value(v, &value).map_err(|e| Failure::error(format!("{} = {}: {e}", v.name, value.to_xml())))?;
            checked.push((i, value));
        }
        let inputs = checked.iter().any(|(i, _)| self.table.variables()[*i].causality == Causality::Input);
        for (i, value) in checked {
            self.state.values[i] = value;
        }
        self.state.inputs_set |= inputs;
        if self.state.phase != StepComplete {
            // Parameters or start inputs changed: the model is rebuilt from them when needed.
            self.state.model = None;
        }
        Ok(())
    }

    pub fn get(&mut self, base: BaseType, vrs: &[ValueRef]) -> Result<Vec<Value>, Failure> {
        self.require(READABLE)?;
        let indices = vrs.iter().map(|&vr| self.lookup(base, vr, Access::Get)).collect::<Result<Vec<_>, _>>()?;
        let outputs = indices.iter().any(|&i| self.table.variables()[i].causality == Causality::Output);
        if self.state.phase == InitializationMode && outputs {
            self.ensure_model()?;
        }
        if self.state.phase == StepComplete && outputs && self.state.inputs_set {
            self.feed_through()?;
        }
        Ok(indices.into_iter().map(|i| self.state.values[i].clone()).collect())
    }

    /// The outputs computed anew from the inputs set at the current communication point (direct
    /// feedthrough); if they would not be finite, the call fails and the model stays as it was.
    fn feed_through(&mut self) -> Result<(), Failure> {
        let before = self.state.model.clone();
        let State { model, values, derivatives, .. } = &mut self.state;
        let inputs = Inputs { values: Values { table: &self.table, slots: values }, derivatives };
        if let Some(m) = model {
            m.feed_through(inputs).map_err(|e| Failure::error(e.0))?;
        }
        if let Err(f) = self.update_outputs() {
            self.state.model = before;
            return Err(Failure::error(format!(
                "the outputs for the inputs set at t = {} s: {}",
                self.state.time, f.message
            )));
        }
        self.state.inputs_set = false;
        Ok(())
    }

    /// Keeps C copies of strings returned to the master until the next fmi2GetString.
    pub fn hold_strings(&mut self, strings: Vec<CString>) -> &[CString] {
        self.strings = strings;
        &self.strings
    }

    pub fn set_input_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], values: &[f64]) -> Result<(), Failure> {
        self.require(&[Instantiated, InitializationMode, StepComplete])?;
        let mut checked = Vec::with_capacity(vrs.len());
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let v = &self.table.variables()[self.lookup(BaseType::Real, vr, Access::Set)?];
            if v.causality != Causality::Input {
                return Err(Failure::error(format!("{} is not an input", v.name)));
            }
            if order != 1 {
                return Err(Failure::error(format!(
                    "derivative order {order} of {}: only order 1 is supported",
                    v.name
                )));
            }
            if !value.is_finite() {
                return Err(Failure::error(format!("derivative of {} = {value}: not a finite number", v.name)));
            }
            checked.push((vr, value));
        }
        self.state.derivatives.extend(checked);
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), Failure> {
        self.require(&[StepComplete])?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::error(format!("communicationStepSize = {h}: must be a finite number > 0")));
        }
        let now = self.state.time;
        if !t.is_finite() || (t - now).abs() > TIME_TOLERANCE * now.abs().max(1.0) {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t} s, but the instance is at t = {now} s: steps must follow each other"
            )));
        }
        // FMI 2.0 §2.1.6: past a defined stopTime the FMU has to return fmi2Error (up to the
        // rounding of a master's last communication point).
        if let Some(stop) = self.state.experiment.stop_time
            && t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0)
        {
            return Err(Failure::error(format!(
                "the step from t = {t} s by {h} s ends at {} s, after stopTime = {stop} s of fmi2SetupExperiment",
                t + h
            )));
        }
        // The model steps from its own time to the end on its clock, not to the master's rounding.
        let end = snap(t + h);
        if end <= now {
            return Err(Failure::error(format!(
                "communicationStepSize = {h} s: the step ends at t = {end} s on the model clock (whole \
                 nanoseconds), not after its start t = {now} s"
            )));
        }
        self.ensure_model()?;
        // A step whose outputs are not finite (an input finite but far out of range) is undone.
        let before = self.state.model.clone();
        let State { model, values, derivatives, .. } = &mut self.state;
        let inputs = Inputs { values: Values { table: &self.table, slots: values }, derivatives };
        let result = match model {
            Some(m) => m.do_step(inputs, now, end),
            None => return Err(Failure::error("internal error: no model after initialisation")),
        };
        // Derivatives are those at this communication point: the next step holds unless given new ones;
        // the outputs are those of the step's end.
        self.state.derivatives.clear();
        self.state.inputs_set = false;
        match result {
            Ok(()) => {
                self.state.time = end;
                if let Err(failure) = self.update_outputs() {
                    // The failed update left the outputs of the start of the step in place.
                    (self.state.model, self.state.time, self.state.phase) = (before, now, StepFailed);
                    return Err(Failure::discard(format!(
                        "step from t = {t} s by {h} s undone, the model stays at t = {now} s: {}",
                        failure.message
                    )));
                }
                self.logger.info(|| format!("stepped from t = {t} s to t = {end} s"));
                match self.state.model.as_mut().and_then(M::step_note) {
                    Some(note) => Err(Failure::warning(format!("at t = {end} s: {note}"))),
                    None => Ok(()),
                }
            }
            Err(StepFailure { last_good_time, message }) => {
                self.state.time = last_good_time;
                self.state.phase = StepFailed;
                if let Err(failure) = self.update_outputs() {
                    // A last good state that is not: back to the start of the step (whose outputs
                    // the failed update left in place).
                    (self.state.model, self.state.time) = (before, now);
                    return Err(Failure::discard(format!(
                        "step from t = {t} s by {h} s failed ({message}) and is undone, the model stays at t = {now} s: {}",
                        failure.message
                    )));
                }
                Err(Failure::discard(format!(
                    "step from t = {t} s by {h} s failed, the model stays at its last good state at t = {last_good_time} s: {message}"
                )))
            }
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime): the time of the last good state [s].
    pub fn last_successful_time(&self) -> Result<f64, Failure> {
        self.require(STATUS_QUERY)?;
        Ok(self.state.time)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): whether the model ended the simulation. These models
    /// never do: a failed step (fmi2Discard) is a failure, which a master may take again from a saved
    /// state or end as one, not the end of the model's run (a master that reads it as such ends
    /// normally: fmpy without a word).
    pub fn wants_to_terminate(&self) -> Result<bool, Failure> {
        self.require(STATUS_QUERY)?;
        Ok(false)
    }

    /// Status kinds this FMU cannot report (it never returns fmi2Pending): fmi2Discard, per the standard.
    pub fn unavailable_status(&self, kind: &str) -> Result<(), Failure> {
        self.require(STATUS_QUERY)?;
        Err(Failure::discard(format!("status {kind} is not available: steps run synchronously")))
    }

    pub fn get_state(&self) -> Result<State<M>, Failure> {
        self.require(ANY_STATE)?;
        Ok(self.state.clone())
    }

    pub fn set_state(&mut self, state: &State<M>) -> Result<(), Failure> {
        self.require(ANY_STATE)?;
        self.state = state.clone();
        Ok(())
    }

    pub fn serialize_state(&self, state: &State<M>) -> Result<Vec<u8>, Failure> {
        self.require(ANY_STATE)?;
        serde_json::to_vec(&Serialized { guid: &self.guid, fmu: self.identifier, state })
            .map_err(|e| Failure::error(format!("cannot serialise the FMU state: {e}")))
    }

    pub fn deserialize_state(&self, bytes: &[u8]) -> Result<State<M>, Failure> {
        self.require(ANY_STATE)?;
        let invalid = |e: serde_json::Error| Failure::error(format!("the serialised FMU state is not valid: {e}"));
        let origin: Origin = serde_json::from_slice(bytes).map_err(invalid)?;
        if origin.guid != self.guid {
            let of = origin.fmu.map(|f| format!(" ({f})")).unwrap_or_default();
            return Err(Failure::error(format!(
                "the serialised FMU state is from GUID {}{of}, this FMU is {} ({})",
                origin.guid, self.guid, self.identifier
            )));
        }
        let s: Stored<M> = serde_json::from_slice(bytes).map_err(invalid)?;
        let types_match = s.state.values.len() == self.table.variables().len()
            && s.state.values.iter().zip(self.table.variables()).all(|(v, var)| v.base() == var.kind.base());
        if !types_match {
            return Err(Failure::error("the serialised FMU state does not match the variable table"));
        }
        if let Some(model) = &s.state.model {
            model
                .check_restored()
                .map_err(|e| Failure::error(format!("the serialised FMU state is not valid: {e}")))?;
        }
        Ok(s.state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::logger::c_string;
    use crate::fmi::model::{ModelError, ModelInfo};
    use crate::fmi::variables::{Kind, Variable};

    /// x' = u; a step with |u| > 100 fails halfway, u = 666 panics.
    #[derive(Clone, Debug, Serialize, Deserialize)]
    struct Integrator {
        x: f64,
    }

    impl FmuModel for Integrator {
        fn info() -> ModelInfo {
            ModelInfo {
                identifier: "integrator",
                description: "x' = u".into(),
                version: "0",
                variables: vec![
                    Variable::input("u", 0, "m", 0.0, ""),
                    Variable::output("x", 1, "m", ""),
                    Variable::parameter("label", 0, Kind::String, Value::String("start".into()), ""),
                    Variable::parameter("on", 0, Kind::Boolean, Value::Boolean(true), ""),
                ],
                default_experiment: (0.0, 1.0, 0.1),
                documentation: String::new(),
            }
        }
        fn initialize(_: Values<'_>, _: Experiment) -> Result<Self, ModelError> {
            Ok(Integrator { x: 0.0 })
        }
        fn do_step(&mut self, inputs: Inputs<'_>, t: f64, t_end: f64) -> Result<(), StepFailure> {
            let h = t_end - t;
            let (u, du) = inputs.ramp(0).map_err(|e| StepFailure { last_good_time: t, message: e.0 })?;
            assert!(u != 666.0, "the number of the beast");
            if u.abs() > 100.0 {
                self.x += u * h / 2.0;
                return Err(StepFailure { last_good_time: t + h / 2.0, message: "too fast".into() });
            }
            self.x += u * h + du * h * h / 2.0;
            Ok(())
        }
        fn outputs(&self) -> Vec<f64> {
            vec![self.x]
        }
        fn feed_through(&mut self, _: Inputs<'_>) -> Result<(), ModelError> {
            Ok(())
        }
    }

    /// A new instance, with no logger.
    fn instance<M: FmuModel>() -> Instance<M> {
        let guid = guid(&M::info()).unwrap();
        Instance::<M>::new(Logger::new(None, std::ptr::null_mut(), "i", false), &guid)
            .unwrap_or_else(|(_, e)| panic!("{e}"))
    }

    fn running() -> Instance<Integrator> {
        let mut i = instance::<Integrator>();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i
    }

    fn x(i: &mut Instance<Integrator>) -> f64 {
        match i.get(BaseType::Real, &[1]).unwrap()[0] {
            Value::Real(x) => x,
            _ => unreachable!(),
        }
    }

    #[test]
    fn a_failed_step_discards_and_keeps_the_last_good_state() {
        let mut i = running();
        i.set(BaseType::Real, &[0], vec![Value::Real(2.0)]).unwrap();
        i.do_step(0.0, 0.5).unwrap();
        assert_eq!(x(&mut i), 1.0);
        i.set(BaseType::Real, &[0], vec![Value::Real(200.0)]).unwrap();
        let f = i.do_step(0.5, 0.5).unwrap_err();
        assert_eq!(f.status, DISCARD);
        assert!(f.message.contains("last good state at t = 0.75 s: too fast"), "{}", f.message);
        assert_eq!(i.phase(), StepFailed);
        assert_eq!(i.last_successful_time().unwrap(), 0.75);
        assert!(!i.wants_to_terminate().unwrap(), "a failure, not the end of the model's run");
        assert_eq!(x(&mut i), 51.0, "outputs of the last good state");
        assert_eq!(i.do_step(0.75, 0.1).unwrap_err().status, ERROR, "no step after a failed one");
    }

    /// A step that overflows the outputs (reviewer's report: the linear tank under a_x = 1e300
    /// returned fmi2OK with an infinite kinetic energy, and its state could not be read back) is
    /// undone: fmi2Discard, the state before the step kept.
    #[test]
    fn a_step_to_non_finite_outputs_is_undone() {
        let mut i = running();
        i.set(BaseType::Real, &[0], vec![Value::Real(2.0)]).unwrap();
        i.do_step(0.0, 0.5).unwrap();
        i.set(BaseType::Real, &[0], vec![Value::Real(99.0)]).unwrap();
        let f = i.do_step(0.5, 1e307).unwrap_err();
        assert_eq!(f.status, DISCARD);
        assert!(
            f.message.ends_with("undone, the model stays at t = 0.5 s: output x = inf is not finite"),
            "{}",
            f.message
        );
        assert_eq!((i.phase(), i.last_successful_time().unwrap()), (StepFailed, 0.5));
        assert_eq!(x(&mut i), 1.0, "outputs of the state before the step");
        let state = i.get_state().unwrap();
        assert_eq!(state.model.as_ref().map(|m| m.x), Some(1.0), "the model before the step");
    }

    /// A value reference of a variable of another type is named, with its type and the function that
    /// reaches it (references are per type: here u, label and on are all 0).
    #[test]
    fn a_reference_of_another_type_names_the_variable() {
        let mut i = running();
        assert_eq!(
            i.get(BaseType::Integer, &[0]).unwrap_err().message,
            "no Integer variable has value reference 0: it is u, a Real, read with fmi2GetReal; \
             label, a String, read with fmi2GetString; on, a Boolean, read with fmi2GetBoolean"
        );
        assert_eq!(
            i.set(BaseType::String, &[1], vec![Value::String("1".into())]).unwrap_err().message,
            "no String variable has value reference 1: it is x, a Real, set with fmi2SetReal"
        );
        assert_eq!(i.get(BaseType::Real, &[7]).unwrap_err().message, "no Real variable has value reference 7");
    }

    /// The linear tank whose wave reaches the roof says so once, as fmi2Warning, and runs on
    /// (reviewer's report: it returned fmi2OK with the surface below the bottom).
    #[test]
    fn the_linear_tank_warns_once_when_its_wave_leaves_the_tank() {
        use crate::fmi::tank::{TankFmu, vr};
        let mut i = instance::<TankFmu>();
        i.enter_initialization().unwrap();
        i.set(BaseType::Integer, &[vr::METHOD], vec![Value::Integer(1)]).unwrap();
        i.exit_initialization().unwrap();
        i.do_step(0.0, 0.1).unwrap();
        // A static tilt a/g · L/2 = 1.2 m at the walls, against 1 m of freeboard: the wave overshoots it.
        i.set(BaseType::Real, &[vr::A_X], vec![Value::Real(8.0)]).unwrap();
        let w = i.do_step(0.1, 1.0).unwrap_err();
        assert_eq!(w.status, WARNING);
        assert!(w.message.starts_with("at t = 1.1 s: linear theory's surface reached the roof"), "{}", w.message);
        assert_eq!((i.phase(), i.last_successful_time().unwrap()), (StepComplete, 1.1), "the step was taken");
        i.do_step(1.1, 1.0).unwrap();
    }

    #[test]
    fn the_ramp_is_the_value_plus_the_derivative_for_one_step() {
        let mut i = running();
        i.set_input_derivatives(&[0], &[1], &[4.0]).unwrap();
        i.set(BaseType::Real, &[0], vec![Value::Real(1.0)]).unwrap();
        i.do_step(0.0, 1.0).unwrap();
        assert_eq!(x(&mut i), 3.0);
        i.do_step(1.0, 1.0).unwrap();
        assert_eq!(x(&mut i), 4.0, "the next step holds u");
        let e = i.set_input_derivatives(&[0], &[2], &[1.0]).unwrap_err();
        assert!(e.message.contains("only order 1"), "{}", e.message);
    }

    #[test]
    fn communication_points_may_differ_from_the_time_by_rounding_only() {
        let mut i = running();
        i.do_step(0.0, 0.1).unwrap();
        i.do_step(0.1 + 1e-15, 0.1).unwrap();
        let e = i.do_step(0.2 + 1e-6, 0.1).unwrap_err();
        assert!(e.message.contains("steps must follow each other"), "{}", e.message);
    }

    /// FMI 2.0 §2.1.6: with stopTime defined, a step that would end after it is fmi2Error (reviewer:
    /// the stop time was not kept, and steps past it returned fmi2OK); a last point that overshoots it
    /// by rounding is not, and a state serialised before the stop time was kept reads back.
    #[test]
    fn no_step_ends_after_a_defined_stop_time() {
        let mut i = instance::<Integrator>();
        i.setup_experiment(0.0, Some(0.3), None).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        let mut t = 0.0;
        for _ in 0..3 {
            i.do_step(t, 0.1).unwrap();
            t += 0.1;
        }
        assert!(t > 0.3, "the accumulated points overshoot 0.3 by rounding: {t}");
        let e = i.do_step(t, 0.1).unwrap_err();
        assert_eq!(e.status, ERROR);
        assert!(e.message.contains("ends at 0.4") && e.message.contains("after stopTime = 0.3 s"), "{}", e.message);
        // Without a stop time, steps go on.
        let mut i = running();
        i.do_step(0.0, 2.0).unwrap();
        let mut json: serde_json::Value =
            serde_json::from_slice(&i.serialize_state(&i.get_state().unwrap()).unwrap()).unwrap();
        json["state"]["experiment"].as_object_mut().unwrap().remove("stop_time");
        let old = i.deserialize_state(&serde_json::to_vec(&json).unwrap()).unwrap();
        assert_eq!(old.experiment.stop_time, None);
    }

    const NO_CALLBACKS: super::super::logger::CallbackFunctions = super::super::logger::CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };

    #[test]
    fn strings_booleans_and_state_buffers_through_the_c_interface() {
        use super::super::abi;
        use super::super::logger::OK;
        use std::ffi::{CStr, c_char, c_void};
        let guid = c_string(&guid(&Integrator::info()).unwrap());
        unsafe {
            let c = abi::instantiate::<Integrator>(c"p".as_ptr(), 1, guid.as_ptr(), &NO_CALLBACKS, 0);
            assert_eq!(abi::set_string::<Integrator>(c, [0].as_ptr(), 1, [c"tank A".as_ptr()].as_ptr()), OK);
            assert_eq!(abi::set_boolean::<Integrator>(c, [0].as_ptr(), 1, [0].as_ptr()), OK);
            assert_eq!(abi::enter_initialization_mode::<Integrator>(c), OK);
            let mut s: [*const c_char; 1] = [std::ptr::null()];
            assert_eq!(abi::get_string::<Integrator>(c, [0].as_ptr(), 1, s.as_mut_ptr()), OK);
            assert_eq!(CStr::from_ptr(s[0]).to_str().unwrap(), "tank A");
            let mut b = [7];
            assert_eq!(abi::get_boolean::<Integrator>(c, [0].as_ptr(), 1, b.as_mut_ptr()), OK);
            assert_eq!(b, [0]);
            assert_eq!(abi::set_string::<Integrator>(c, [0].as_ptr(), 1, [std::ptr::null()].as_ptr()), ERROR);
            assert_eq!(abi::reset::<Integrator>(c), OK);

            // A state buffer that is too small is refused; one of the right size round-trips.
            let mut state: *mut c_void = std::ptr::null_mut();
            assert_eq!(abi::get_fmu_state::<Integrator>(c, &mut state), OK);
            let mut size = 0;
            assert_eq!(abi::serialized_fmu_state_size::<Integrator>(c, state, &mut size), OK);
            let mut buffer = vec![0 as c_char; size];
            assert_eq!(abi::serialize_fmu_state::<Integrator>(c, state, buffer.as_mut_ptr(), size - 1), ERROR);
            assert_eq!(abi::reset::<Integrator>(c), OK);
            assert_eq!(abi::serialize_fmu_state::<Integrator>(c, state, buffer.as_mut_ptr(), size), OK);
            // Deserialising into the existing state overwrites it in place.
            let before = state;
            assert_eq!(abi::deserialize_fmu_state::<Integrator>(c, buffer.as_ptr(), size, &mut state), OK);
            assert_eq!(state, before);
            assert_eq!(abi::free_fmu_state::<Integrator>(c, &mut state), OK);
            assert!(state.is_null());
            abi::free_instance::<Integrator>(c);
        }
    }

    /// Another FMU's state is refused on its GUID, named with its model, before its layout is read
    /// (the support's state has no field the tank's needs).
    #[test]
    fn a_state_of_another_fmu_is_refused_naming_whose_it_is() {
        use crate::fmi::tank::TankFmu;
        use crate::support::fmu::SupportFmu;
        let support = instance::<SupportFmu>();
        let bytes = support.serialize_state(&support.get_state().unwrap()).unwrap();
        let tank = instance::<TankFmu>();
        let e = tank.deserialize_state(&bytes).unwrap_err().message;
        let (theirs, ours) = (guid(&SupportFmu::info()).unwrap(), guid(&TankFmu::info()).unwrap());
        assert_eq!(
            e,
            format!("the serialised FMU state is from GUID {theirs} (slosh_support), this FMU is {ours} (slosh_tank)")
        );
        // Its own state is taken back, and so is one without the identifier, as states were before.
        let own = tank.serialize_state(&tank.get_state().unwrap()).unwrap();
        tank.deserialize_state(&own).unwrap();
        let mut json: serde_json::Value = serde_json::from_slice(&own).unwrap();
        json.as_object_mut().unwrap().remove("fmu");
        tank.deserialize_state(&serde_json::to_vec(&json).unwrap()).unwrap();
    }

    #[test]
    fn a_panic_in_the_model_is_an_error_not_an_unwind() {
        let guid = c_string(&guid(&Integrator::info()).unwrap());
        let functions = NO_CALLBACKS;
        use super::super::abi;
        unsafe {
            let c = abi::instantiate::<Integrator>(c"p".as_ptr(), 1, guid.as_ptr(), &functions, 0);
            assert!(!c.is_null());
            assert_eq!(abi::enter_initialization_mode::<Integrator>(c), super::super::logger::OK);
            assert_eq!(abi::exit_initialization_mode::<Integrator>(c), super::super::logger::OK);
            assert_eq!(abi::set_real::<Integrator>(c, [0].as_ptr(), 1, [666.0].as_ptr()), super::super::logger::OK);
            assert_eq!(abi::do_step::<Integrator>(c, 0.0, 0.1), ERROR);
            assert_eq!((*(c as *mut Instance<Integrator>)).phase(), Error);
            assert_eq!(abi::reset::<Integrator>(c), super::super::logger::OK);
            abi::free_instance::<Integrator>(c);
            // Model exchange is refused.
            assert!(abi::instantiate::<Integrator>(c"p".as_ptr(), 0, guid.as_ptr(), &functions, 0).is_null());
        }
    }
}
