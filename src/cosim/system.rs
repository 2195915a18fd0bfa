//! The system description file (TOML): FMU instances with parameter values, connections
//! (output → input), input sources, the outputs to record, the time grid and the algorithm.
//!
//! ```toml
//! start = 0.0            # [s], default 0
//! stop = 20.0            # [s]
//! step = 0.01            # communication step [s]
//! algorithm = "jacobi"   # or "gauss-seidel", "iterative"
//!
//! [iteration]            # only for "iterative" (these are the defaults)
//! tolerance = 1e-10      # relative to the largest |value| the connection has carried
//! absolute_tolerance = 1e-9 # plus this floor, in the connection's SI unit (see `Iteration`)
//! max_iterations = 50
//! relaxation = 0.5       # first relaxation factor; later ones by Aitken's Δ² rule
//!
//! [[fmu]]
//! name = "support"
//! path = "../fmu/slosh_support.fmu"   # relative to this file; a .fmu or an unpacked folder
//! parameters = { mass = 5000.0, stiffness = 2.0e6 }
//!
//! [[connection]]
//! from = "support.a_tank"
//! to = "tank.a_x"
//!
//! [[source]]
//! to = "support.a_g"
//! record = { path = "../records/KOBE_SHI000.csv", units = "g", scale = 1.0 }
//! # or: constant = 1.5 / harmonic = { amplitude = 1.0, frequency = 0.5 } / table = { path = "in.csv", column = "a" }
//!
//! [output]
//! variables = ["support.u", "tank.force_net_x"]   # default: every output of every FMU
//! file = "coupled.csv"                             # relative to this file
//! plot = "coupled.svg"                             # optional
//! header = "names"                                 # "time","support.u",… (default); "units": time [s],support.u [m],…
//! ```
//!
//! Connections join variables of one type (Real, Integer, Boolean, String; an Enumeration is
//! exchanged as an Integer); sources drive Real inputs (a record or a harmonic) or any numeric one
//! (a constant, a table column), with values of its type.
//!
//! Everything is checked before anything runs: unknown keys and names, type mismatches, units that
//! differ across a connection or between a source and its input (a record is in m/s², a table
//! column in the unit its header declares), a source value its input's type cannot take, an input
//! left unconnected without a start value, two sources driving one input — each error names the key.

use super::fmu::{Fmu, FmuError};
use super::model_description::{
    BaseType, Causality, ModelDescription, ScalarVariable, Unit, Variability, VariableType,
};
use super::run::{Grid, MAX_STEPS};
use super::source::{Between, CsvTable, Signal};
use crate::output::csv::Header;
use crate::records::Units;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A system file that cannot run; `key` is the TOML key at fault (e.g. `fmu.tank.parameters.methd`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {key}: {message}")]
pub struct SystemError {
    pub file: String,
    pub key: String,
    pub message: String,
}

/// How the FMUs are advanced over one communication step (see [`super::algorithm`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// All FMUs stepped at once (in parallel) with the inputs of the step's start.
    #[default]
    Jacobi,
    /// FMUs stepped one after the other along the connections, each with its predecessors' new outputs.
    GaussSeidel,
    /// Gauss-Seidel repeated with rollback until the torn connections converge (needs FMU state).
    Iterative,
}

impl Algorithm {
    /// The name a system file gives it.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Jacobi => "jacobi",
            Algorithm::GaussSeidel => "gauss-seidel",
            Algorithm::Iterative => "iterative",
        }
    }
}

/// Settings of the iterative algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Iteration {
    /// Convergence: every torn connection's change ≤ absolute_tolerance + tolerance × the largest
    /// |value| it has carried.
    pub tolerance: f64,
    /// The floor of the test, in each connection's own unit (default 10⁻⁹: far below anything
    /// measurable in N, m/s² or N·m). A value that is a small difference of large ones — the tank's
    /// net force, two wall forces of 2·10⁴ N that nearly cancel at rest — carries their rounding
    /// noise (≈ 10⁻¹¹ N), which no iteration removes and a relative test of the small value asks
    /// for: with no floor the coupled tank–support system could not pass its first step.
    pub absolute_tolerance: f64,
    pub max_iterations: usize,
    /// First relaxation factor ω₀ ∈ (0, 1]; the later ones follow Aitken's Δ² rule.
    pub relaxation: f64,
}

impl Default for Iteration {
    fn default() -> Self {
        Iteration { tolerance: 1e-10, absolute_tolerance: 1e-9, max_iterations: 50, relaxation: 0.5 }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    #[serde(default)]
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    #[serde(default)]
    pub algorithm: Algorithm,
    #[serde(default)]
    pub iteration: Iteration,
    #[serde(rename = "fmu")]
    pub fmus: Vec<InstanceSpec>,
    #[serde(default, rename = "connection")]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default, rename = "source")]
    pub sources: Vec<SourceSpec>,
    #[serde(default)]
    pub output: OutputSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    pub name: String,
    pub path: PathBuf,
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// Print everything the FMU logs to stderr, its information too (its warnings always are).
    #[serde(default)]
    pub logging: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSpec {
    pub to: String,
    pub record: Option<RecordSpec>,
    pub constant: Option<f64>,
    pub harmonic: Option<HarmonicSpec>,
    pub table: Option<TableSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    pub path: PathBuf,
    /// Needed for a CSV record without units in its header (PEER .AT2 files are in g).
    pub units: Option<Units>,
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicSpec {
    pub amplitude: f64,
    /// [Hz]
    pub frequency: f64,
    /// [rad]
    #[serde(default)]
    pub phase: f64,
    #[serde(default)]
    pub offset: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    pub path: PathBuf,
    pub column: String,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    pub variables: Option<Vec<String>>,
    pub file: Option<PathBuf>,
    pub plot: Option<PathBuf>,
    /// The results' header: the variable names alone (the default) or with their units.
    pub header: Option<Header>,
}

/// A variable of one instance: its position, and its value reference with the base type it is
/// exchanged as (value references are per base type).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Port {
    pub instance: usize,
    pub base: BaseType,
    pub vr: u32,
}

impl Port {
    pub fn of(instance: usize, v: &ScalarVariable) -> Port {
        Port { instance, base: v.kind.base(), vr: v.value_reference }
    }
}

/// A parameter (or input start) value, typed for its variable.
#[derive(Clone, Debug, PartialEq)]
pub enum StartValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// One FMU instance, opened, with its parameter values.
pub struct Node {
    pub name: String,
    pub fmu: Fmu,
    pub parameters: Vec<(u32, StartValue)>,
    pub logging: bool,
}

/// A resolved output → input connection of two variables of one type.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
    /// `instance.variable → instance.variable`, for messages.
    pub label: String,
}

/// A resolved source driving one input (a Real, Integer, Boolean or Enumeration).
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    pub to: Port,
    pub signal: Signal,
}

/// A recorded variable: a CSV column.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub port: Port,
    pub column: String,
    pub unit: String,
}

/// A checked system, ready to run.
pub struct System {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub algorithm: Algorithm,
    pub iteration: Iteration,
    pub nodes: Vec<Node>,
    pub connections: Vec<Connection>,
    pub sources: Vec<Source>,
    pub probes: Vec<Probe>,
    pub results: PathBuf,
    pub plot: Option<PathBuf>,
    pub header: Header,
    /// The files the run reads, each with the key that names it (`fmu.tank.path`,
    /// `source[0].record`, the system file): no output may be one of them.
    pub inputs: Vec<(String, PathBuf)>,
    /// The labels of the connections on an algebraic loop ([`algebraic_loops`]).
    pub algebraic_loop: Vec<String>,
}

/// The connections that lie on an algebraic loop: going round, each output depends directly on the
/// input before it (as the FMUs declare it, or declare nothing), so that the values at a
/// communication point depend on themselves — the added mass of a tank on its support is one. An
/// explicit algorithm lags such a loop by a step; only an iterative one solves it.
fn algebraic_loops(nodes: &[Node], connections: &[Connection], names: &[(String, String)]) -> Vec<String> {
    // Connection d leads on to connection e when e leaves the instance d enters, from an output that
    // depends directly on d's input.
    let leads = |d: usize, e: usize| {
        let (to, from) = (connections[d].to.instance, connections[e].from.instance);
        to == from && nodes[to].fmu.description.feeds_through(&names[d].1, &names[e].0)
    };
    let on_loop = |c: usize| {
        let (mut seen, mut stack) = (vec![false; connections.len()], vec![c]);
        while let Some(d) = stack.pop() {
            for e in (0..connections.len()).filter(|&e| leads(d, e)) {
                if e == c {
                    return true;
                }
                if !std::mem::replace(&mut seen[e], true) {
                    stack.push(e);
                }
            }
        }
        false
    };
    (0..connections.len()).filter(|&c| on_loop(c)).map(|c| connections[c].label.clone()).collect()
}

struct Resolver<'a> {
    file: String,
    base: &'a Path,
}

impl Resolver<'_> {
    fn err(&self, key: impl Into<String>, message: impl Into<String>) -> SystemError {
        SystemError { file: self.file.clone(), key: key.into(), message: message.into() }
    }

    fn path(&self, p: &Path) -> PathBuf {
        if p.is_absolute() { p.to_path_buf() } else { self.base.join(p) }
    }
}

/// `instance.variable` → (instance position, variable).
fn lookup<'n>(nodes: &'n [Node], dotted: &str) -> Result<(usize, &'n ScalarVariable), String> {
    let (inst, var) =
        dotted.split_once('.').ok_or_else(|| format!("`{dotted}` is not of the form instance.variable"))?;
    let i = nodes.iter().position(|n| n.name == inst).ok_or_else(|| {
        let names: Vec<&str> = nodes.iter().map(|n| n.name.as_str()).collect();
        format!("no FMU instance `{inst}` (instances: {})", names.join(", "))
    })?;
    let d = &nodes[i].fmu.description;
    let v =
        d.variable(var).ok_or_else(|| format!("FMU instance `{inst}` ({}) has no variable `{var}`", d.model_name))?;
    Ok((i, v))
}

/// The value `v` as the type of `var`, or what is expected.
pub fn typed_value(var: &ScalarVariable, v: &toml::Value) -> Result<StartValue, String> {
    use toml::Value as T;
    let what = || format!("{} is {} but the value is {} ({v})", var.name, var.kind.name(), v.type_str());
    Ok(match (&var.kind, v) {
        (VariableType::Real { .. }, T::Float(x)) => StartValue::Real(*x),
        (VariableType::Real { .. }, T::Integer(x)) => StartValue::Real(*x as f64),
        (VariableType::Integer { .. }, T::Integer(x)) => {
            StartValue::Integer(i32::try_from(*x).map_err(|_| format!("{x} is outside the 32-bit range"))?)
        }
        (VariableType::Enumeration { items, .. }, T::Integer(x)) => {
            match items.iter().find(|(_, n)| i64::from(*n) == *x) {
                Some((_, value)) => StartValue::Integer(*value),
                None => return Err(enumeration_items(var, v, items)),
            }
        }
        (VariableType::Enumeration { items, .. }, T::String(s)) => match items.iter().find(|(n, _)| n == s) {
            Some((_, value)) => StartValue::Integer(*value),
            None => return Err(enumeration_items(var, v, items)),
        },
        (VariableType::Boolean { .. }, T::Boolean(b)) => StartValue::Boolean(*b),
        (VariableType::String { .. }, T::String(s)) => StartValue::String(s.clone()),
        _ => return Err(what()),
    })
}

impl StartValue {
    /// The base type it is set as.
    pub fn base(&self) -> BaseType {
        match self {
            StartValue::Real(_) => BaseType::Real,
            StartValue::Integer(_) => BaseType::Integer,
            StartValue::Boolean(_) => BaseType::Boolean,
            StartValue::String(_) => BaseType::String,
        }
    }
}

/// The variable's type for people: `a Real`, `an Integer`, `an Enumeration (Method)`.
pub(super) fn a_type(v: &ScalarVariable) -> String {
    match &v.kind {
        VariableType::Integer { .. } => "an Integer".into(),
        VariableType::Enumeration { declared_type, .. } => format!("an Enumeration ({declared_type})"),
        k => format!("a {}", k.name()),
    }
}

/// Whether output `from` can drive input `to`: one base type (an Enumeration is an Integer), and for
/// two Enumerations one declared type.
fn one_type(from: &ScalarVariable, to: &ScalarVariable, from_name: &str, to_name: &str) -> Result<(), String> {
    let enumerations = match (&from.kind, &to.kind) {
        (VariableType::Enumeration { declared_type: a, .. }, VariableType::Enumeration { declared_type: b, .. }) => {
            Some(a != b)
        }
        _ => None,
    };
    if from.kind.base() == to.kind.base() && enumerations != Some(true) {
        return Ok(());
    }
    Err(format!(
        "`{from_name}` is {} but `{to_name}` is {}: a connection joins variables of one type (an Enumeration \
         is exchanged as an Integer)",
        a_type(from),
        a_type(to)
    ))
}

/// Whether the number `x` (a source's value) is one input `v` can take: any finite number for a Real,
/// a whole number in the 32-bit range for an Integer, 0 or 1 for a Boolean, an item's value for an
/// Enumeration.
fn takes(v: &ScalarVariable, x: f64) -> Result<(), String> {
    let whole = x.fract() == 0.0 && (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&x);
    let ok = match &v.kind {
        VariableType::Real { .. } => x.is_finite(),
        VariableType::Integer { .. } => whole,
        VariableType::Boolean { .. } => x == 0.0 || x == 1.0,
        VariableType::Enumeration { items, .. } => whole && items.iter().any(|(_, i)| f64::from(*i) == x),
        VariableType::String { .. } => false,
    };
    if ok {
        return Ok(());
    }
    let allowed = match &v.kind {
        VariableType::Integer { .. } => "a whole number from -2147483648 to 2147483647".to_string(),
        VariableType::Boolean { .. } => "0 or 1".to_string(),
        VariableType::Enumeration { items, .. } => {
            let list: Vec<String> = items.iter().map(|(n, i)| format!("{i} ({n})")).collect();
            format!("one of {}", list.join(", "))
        }
        _ => "a finite number".to_string(),
    };
    Err(format!("{x} for `{}`, {}: it takes {allowed}", v.name, a_type(v)))
}

/// A unit by name, with its definition where the FMU gives one.
pub(super) type UnitRef<'a> = (&'a str, Option<&'a Unit>);

/// The unit `name` as FMU description `d` defines it.
pub(super) fn unit_in<'a>(d: &'a ModelDescription, name: &'a str) -> UnitRef<'a> {
    (name, d.units.iter().find(|u| u.name == name))
}

/// The unit of a Real variable of `d`, if it declares one.
pub(super) fn unit_of<'a>(d: &'a ModelDescription, v: &'a ScalarVariable) -> Option<UnitRef<'a>> {
    match &v.kind {
        VariableType::Real { unit: Some(u), .. } => Some(unit_in(d, u)),
        _ => None,
    }
}

/// The names of two declared units that differ: neither the same name nor definitions with the same
/// base-unit exponents, factor and offset. A side without a unit matches anything (it declares none).
pub(super) fn unit_conflict<'a>(a: Option<UnitRef<'a>>, b: Option<UnitRef<'a>>) -> Option<(&'a str, &'a str)> {
    let (Some((na, da)), Some((nb, db))) = (a, b) else { return None };
    let same = na == nb
        || matches!((da, db), (Some(x), Some(y)) if x.exponents == y.exponents && x.factor == y.factor && x.offset == y.offset);
    (!same).then_some((na, nb))
}

fn enumeration_items(var: &ScalarVariable, value: &toml::Value, items: &[(String, i32)]) -> String {
    let list: Vec<String> = items.iter().map(|(n, v)| format!("{n} = {v}")).collect();
    format!("{} = {value} is not an item: {} is an enumeration, one of {}", var.name, var.name, list.join(", "))
}

impl System {
    /// Reads and checks a system file; relative paths in it are relative to its folder.
    pub fn load(path: &Path) -> Result<System, SystemError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SystemError {
            file: file.clone(),
            key: "(file)".into(),
            message: e.to_string(),
        })?;
        let spec: SystemFile = toml::from_str(&text).map_err(|e| SystemError {
            file: file.clone(),
            key: e
                .span()
                .map_or_else(|| "(file)".into(), |s| format!("line {}", text[..s.start].lines().count().max(1))),
            message: e.message().to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let mut system = System::resolve(spec, &file, base, true)?;
        system.inputs.push(("system".into(), path.to_path_buf()));
        Ok(system)
    }

    /// Checks a parsed file. `qualified` names CSV columns `instance.variable` (else `variable`).
    pub fn resolve(spec: SystemFile, file: &str, base: &Path, qualified: bool) -> Result<System, SystemError> {
        let r = Resolver { file: file.to_string(), base };
        if !(spec.step > 0.0 && spec.step.is_finite()) {
            return Err(r.err("step", format!("{}: must be a finite number > 0", spec.step)));
        }
        if !(spec.start.is_finite() && spec.stop.is_finite() && spec.stop > spec.start) {
            return Err(r.err("stop", format!("{}: must be finite and after start = {}", spec.stop, spec.start)));
        }
        if (spec.stop - spec.start) / spec.step > MAX_STEPS {
            return Err(r.err(
                "step",
                format!(
                    "{:?}: stop − start = {:?} s is more than 2^53 steps (the most whose times are exact): take a longer step",
                    spec.step,
                    spec.stop - spec.start
                ),
            ));
        }
        let it = spec.iteration;
        let checks = [
            (
                "iteration.tolerance",
                format!("{:?}", it.tolerance),
                it.tolerance > 0.0 && it.tolerance.is_finite(),
                "a finite number > 0",
            ),
            (
                "iteration.absolute_tolerance",
                format!("{:?}", it.absolute_tolerance),
                it.absolute_tolerance >= 0.0 && it.absolute_tolerance.is_finite(),
                "a finite number ≥ 0",
            ),
            ("iteration.max_iterations", it.max_iterations.to_string(), it.max_iterations >= 1, "at least 1"),
            (
                "iteration.relaxation",
                format!("{:?}", it.relaxation),
                it.relaxation > 0.0 && it.relaxation <= 1.0,
                "> 0 and ≤ 1",
            ),
        ];
        if let Some((key, value, _, allowed)) = checks.into_iter().find(|c| !c.2) {
            return Err(r.err(key, format!("{value}: must be {allowed}")));
        }
        if spec.fmus.is_empty() {
            return Err(r.err("fmu", "no FMU instance: add at least one [[fmu]] table"));
        }
        // Instances.
        let mut nodes: Vec<Node> = Vec::new();
        let mut inputs = Vec::new();
        for (i, f) in spec.fmus.into_iter().enumerate() {
            let key = format!("fmu[{i}]");
            if f.name.is_empty() || f.name.contains('.') {
                return Err(r.err(format!("{key}.name"), format!("`{}`: must be non-empty and contain no dot", f.name)));
            }
            if nodes.iter().any(|n| n.name == f.name) {
                return Err(r.err(format!("{key}.name"), format!("`{}` is used twice", f.name)));
            }
            let fmu = Fmu::open(&r.path(&f.path))
                .map_err(|e: FmuError| r.err(format!("fmu.{}.path", f.name), e.to_string()))?;
            inputs.push((format!("fmu.{}.path", f.name), r.path(&f.path)));
            let mut parameters = Vec::new();
            for (p, value) in &f.parameters {
                let pkey = format!("fmu.{}.parameters.{p}", f.name);
                let var = fmu.description.variable(p).ok_or_else(|| {
                    let settable: Vec<&str> =
                        fmu.description.variables.iter().filter(|v| settable(v)).map(|v| v.name.as_str()).collect();
                    r.err(
                        &pkey,
                        format!(
                            "{} has no variable `{p}` (settable: {})",
                            fmu.description.model_name,
                            settable.join(", ")
                        ),
                    )
                })?;
                if !settable(var) {
                    return Err(r.err(
                        &pkey,
                        format!(
                            "`{p}` is not a parameter or input (causality {:?}, variability {:?})",
                            var.causality, var.variability
                        ),
                    ));
                }
                parameters.push((var.value_reference, typed_value(var, value).map_err(|m| r.err(&pkey, m))?));
            }
            nodes.push(Node { name: f.name, fmu, parameters, logging: f.logging });
        }
        // Who drives each input.
        let mut drivers: BTreeMap<Port, String> = BTreeMap::new();
        let mut claim = |port: Port, key: &str| -> Result<(), SystemError> {
            if let Some(other) = drivers.insert(port, key.to_string()) {
                return Err(r.err(key, format!("this input is already driven by {other}: one input takes one driver")));
            }
            Ok(())
        };
        let port = |v: &ScalarVariable, key: &str, role: &str, causality: Causality| -> Result<(), SystemError> {
            if v.causality != causality {
                return Err(r.err(key, format!("`{}` is not an {role} (causality {:?})", v.name, v.causality)));
            }
            Ok(())
        };
        let mut connections = Vec::new();
        // Per connection, the names of its output and input.
        let mut connected = Vec::new();
        for (i, c) in spec.connections.iter().enumerate() {
            let (fk, tk) = (format!("connection[{i}].from"), format!("connection[{i}].to"));
            let (fi, fv) = lookup(&nodes, &c.from).map_err(|m| r.err(&fk, m))?;
            let (ti, tv) = lookup(&nodes, &c.to).map_err(|m| r.err(&tk, m))?;
            port(fv, &fk, "output", Causality::Output)?;
            port(tv, &tk, "input", Causality::Input)?;
            one_type(fv, tv, &c.from, &c.to).map_err(|m| r.err(format!("connection[{i}]"), m))?;
            let units = (unit_of(&nodes[fi].fmu.description, fv), unit_of(&nodes[ti].fmu.description, tv));
            if let Some((a, b)) = unit_conflict(units.0, units.1) {
                return Err(r.err(
                    format!("connection[{i}]"),
                    format!(
                        "`{}` is in {a} but `{}` is in {b}: a connection joins variables of one unit",
                        c.from, c.to
                    ),
                ));
            }
            let to = Port::of(ti, tv);
            claim(to, &tk)?;
            connections.push(Connection { from: Port::of(fi, fv), to, label: format!("{} → {}", c.from, c.to) });
            connected.push((fv.name.clone(), tv.name.clone()));
        }
        let mut sources = Vec::new();
        for (i, s) in spec.sources.into_iter().enumerate() {
            let key = format!("source[{i}]");
            let (ti, tv) = lookup(&nodes, &s.to).map_err(|m| r.err(format!("{key}.to"), m))?;
            port(tv, &format!("{key}.to"), "input", Causality::Input)?;
            let kinds = [s.record.is_some(), s.constant.is_some(), s.harmonic.is_some(), s.table.is_some()];
            if kinds.iter().filter(|k| **k).count() != 1 {
                return Err(r.err(&key, "needs exactly one of record, constant, harmonic, table"));
            }
            if tv.kind.base() == BaseType::String {
                let message =
                    format!("`{}` is a String: a source drives numbers; give its value under parameters", s.to);
                return Err(r.err(format!("{key}.to"), message));
            }
            if tv.kind.base() != BaseType::Real && (s.record.is_some() || s.harmonic.is_some()) {
                let what = if s.record.is_some() { "record" } else { "harmonic" };
                let message = format!("`{}` is {}: a {what} drives a Real input only", s.to, a_type(tv));
                return Err(r.err(format!("{key}.{what}"), message));
            }
            let target = &nodes[ti].fmu.description;
            let to_unit = unit_of(target, tv);
            let signal = if let Some(rec) = s.record {
                let acceleration =
                    Unit { name: "m/s2".into(), exponents: [0, 1, -2, 0, 0, 0, 0, 0], factor: 1.0, offset: 0.0 };
                if let Some((a, b)) = unit_conflict(Some(("m/s2", Some(&acceleration))), to_unit) {
                    return Err(r.err(
                        format!("{key}.record"),
                        format!("a record is an acceleration in {a} but `{}` is in {b}", s.to),
                    ));
                }
                let record = crate::records::read(&r.path(&rec.path), rec.units)
                    .map_err(|e| r.err(format!("{key}.record"), e.to_string()))?;
                inputs.push((format!("{key}.record"), r.path(&rec.path)));
                Signal::Record(record.scaled(rec.scale))
            } else if let Some(c) = s.constant {
                takes(tv, c).map_err(|m| r.err(format!("{key}.constant"), m))?;
                Signal::Constant(c)
            } else if let Some(h) = s.harmonic {
                Signal::Harmonic { amplitude: h.amplitude, frequency: h.frequency, phase: h.phase, offset: h.offset }
            } else if let Some(t) = s.table {
                let table =
                    CsvTable::read(&r.path(&t.path)).map_err(|e| r.err(format!("{key}.table"), e.to_string()))?;
                inputs.push((format!("{key}.table"), r.path(&t.path)));
                let column_key = format!("{key}.table.column");
                let signal = table
                    .signal(&t.column, between(tv))
                    .ok_or_else(|| r.err(&column_key, format!("no column `{}` in {}", t.column, t.path.display())))?;
                if let Some((a, b)) = unit_conflict(table.unit(&t.column).map(|u| unit_in(target, u)), to_unit) {
                    return Err(r.err(
                        &column_key,
                        format!("column `{}` of {} is in {a} but `{}` is in {b}", t.column, t.path.display(), s.to),
                    ));
                }
                if let Signal::Table { times, values, .. } = &signal
                    && let Some((k, m)) =
                        values.iter().enumerate().find_map(|(k, &x)| takes(tv, x).err().map(|m| (k, m)))
                {
                    let at = format!("column `{}` of {}, at t = {} s", t.column, t.path.display(), times[k]);
                    return Err(r.err(&column_key, format!("{at}: {m}")));
                }
                signal
            } else {
                unreachable!("exactly one kind is present")
            };
            let to = Port::of(ti, tv);
            claim(to, &format!("{key}.to"))?;
            sources.push(Source { to, signal });
        }
        // Every input needs a driver, a parameter value or a start value.
        for (i, n) in nodes.iter().enumerate() {
            for v in n.fmu.description.with_causality(Causality::Input) {
                let port = Port::of(i, v);
                let set = n.parameters.iter().any(|(vr, value)| *vr == v.value_reference && value.base() == port.base);
                if !drivers.contains_key(&port) && !set && !v.kind.has_start() {
                    return Err(r.err(
                        format!("fmu.{}", n.name),
                        format!("input `{}` is left unconnected and has no start value: connect it, drive it with a [[source]] or give it a value under parameters", v.name),
                    ));
                }
            }
        }
        // An FMU that can be instantiated only once per process gets one instance, whatever its copies.
        for (i, n) in nodes.iter().enumerate() {
            let d = &n.fmu.description;
            if let Some(other) = nodes[..i].iter().find(|o| o.fmu.description.guid == d.guid)
                && d.co_simulation.can_be_instantiated_only_once_per_process
            {
                return Err(r.err(
                    format!("fmu.{}", n.name),
                    format!(
                        "is a second instance of the FMU of `{}` (guid {}), which declares canBeInstantiatedOnlyOncePerProcess = true: one instance per process only",
                        other.name, d.guid
                    ),
                ));
            }
        }
        // The grid's last step is shorter when stop − start is not a whole number of steps.
        let grid = Grid::new(spec.start, spec.stop, spec.step);
        let last = grid.stop - grid.time(grid.steps - 1);
        if (last - spec.step).abs() > 1e-6 * spec.step
            && let Some(n) =
                nodes.iter().find(|n| !n.fmu.description.co_simulation.can_handle_variable_communication_step_size)
        {
            return Err(r.err(
                "stop",
                format!(
                    "{:?}: stop − start = {:?} s is not a whole number of steps of {:?} s, and FMU instance `{}` cannot vary its step (canHandleVariableCommunicationStepSize = false) to take a last one of {last:?} s: make stop − start a multiple of step",
                    spec.stop,
                    spec.stop - spec.start,
                    spec.step,
                    n.name
                ),
            ));
        }
        if spec.algorithm == Algorithm::Iterative
            && let Some(n) = nodes.iter().find(|n| !n.fmu.description.co_simulation.can_get_and_set_fmu_state)
        {
            return Err(r.err(
                "algorithm",
                format!(
                    "\"iterative\" rolls steps back, but FMU instance `{}` does not declare canGetAndSetFMUstate",
                    n.name
                ),
            ));
        }
        // Recorded variables: numbers (a String would be a NaN column), every numeric output by default.
        let explicit = spec.output.variables.is_some();
        let names: Vec<String> = match spec.output.variables {
            Some(v) => v,
            None => nodes
                .iter()
                .flat_map(|n| {
                    n.fmu.description.with_causality(Causality::Output).map(move |v| format!("{}.{}", n.name, v.name))
                })
                .collect(),
        };
        let mut probes = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let (i, v) = lookup(&nodes, name).map_err(|m| r.err(format!("output.variables[{k}]"), m))?;
            if v.kind.base() == BaseType::String {
                if explicit {
                    let message = format!("`{name}` is a String: a results table holds numbers");
                    return Err(r.err(format!("output.variables[{k}]"), message));
                }
                continue;
            }
            let unit = match &v.kind {
                VariableType::Real { unit, .. } => unit.clone().unwrap_or_else(|| "1".into()),
                _ => "1".into(),
            };
            let column = if qualified { name.clone() } else { v.name.clone() };
            probes.push(Probe { port: Port::of(i, v), column, unit });
        }
        let results = r.path(spec.output.file.as_deref().unwrap_or(Path::new("results.csv")));
        let algebraic_loop = algebraic_loops(&nodes, &connections, &connected);
        Ok(System {
            start: spec.start,
            stop: spec.stop,
            step: spec.step,
            algorithm: spec.algorithm,
            iteration: it,
            nodes,
            connections,
            sources,
            probes,
            results,
            plot: spec.output.plot.map(|p| r.path(&p)),
            header: spec.output.header.unwrap_or(Header::Names),
            inputs,
            algebraic_loop,
        })
    }
}

/// How a table drives `input`: interpolated if it is a continuous Real, else held (the FMI cross-check
/// rules' input semantics).
fn between(input: &ScalarVariable) -> Between {
    if input.kind.base() == BaseType::Real && input.variability == Variability::Continuous {
        Between::Linear
    } else {
        Between::Held
    }
}

/// Parameters, and inputs (whose value is their start), can be set before the run.
fn settable(v: &ScalarVariable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input) && v.variability != Variability::Constant
}

#[cfg(test)]
mod tests {
    use super::*;

    fn variable(name: &str, kind: VariableType) -> ScalarVariable {
        ScalarVariable {
            name: name.into(),
            value_reference: 0,
            description: None,
            causality: Causality::Input,
            variability: Variability::Discrete,
            initial: None,
            kind,
            dependencies: None,
        }
    }

    fn enumeration(declared_type: &str) -> VariableType {
        let items = vec![("a".into(), 1), ("b".into(), 2)];
        VariableType::Enumeration { declared_type: declared_type.into(), items, start: None }
    }

    /// One base type per connection (an Enumeration is an Integer), one declared type for two
    /// Enumerations; the message names both types.
    #[test]
    fn connections_join_one_type() {
        let (real, integer) = (VariableType::Real { unit: None, start: None }, VariableType::Integer { start: None });
        let check = |a: VariableType, b: VariableType| one_type(&variable("y", a), &variable("u", b), "f.y", "g.u");
        assert!(check(integer.clone(), enumeration("E")).is_ok());
        assert!(check(enumeration("E"), enumeration("E")).is_ok());
        assert_eq!(
            check(integer, real).unwrap_err(),
            "`f.y` is an Integer but `g.u` is a Real: a connection joins variables of one type (an Enumeration is \
             exchanged as an Integer)"
        );
        assert!(
            check(enumeration("E"), enumeration("F"))
                .unwrap_err()
                .contains("an Enumeration (E) but `g.u` is an Enumeration (F)")
        );
    }

    /// A source's number must be a value of the input's type.
    #[test]
    fn sources_give_values_of_the_inputs_type() {
        let n = variable("n", VariableType::Integer { start: None });
        assert!(takes(&n, -3.0).is_ok() && takes(&n, 2.5).is_err() && takes(&n, 3e9).is_err());
        let b = variable("b", VariableType::Boolean { start: None });
        assert!(takes(&b, 1.0).is_ok() && takes(&b, 0.0).is_ok());
        assert_eq!(takes(&b, 2.0).unwrap_err(), "2 for `b`, a Boolean: it takes 0 or 1");
        let e = variable("e", enumeration("E"));
        assert!(takes(&e, 2.0).is_ok());
        assert_eq!(takes(&e, 3.0).unwrap_err(), "3 for `e`, an Enumeration (E): it takes one of 1 (a), 2 (b)");
    }
}
