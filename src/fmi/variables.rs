//! The variable table of an FMU: every variable declared once, from which the shim checks calls, the
//! XML is generated and the GUID is derived.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// An FMI value reference.
pub type ValueRef = u32;

/// Who sets a variable (FMI 2.0 `causality`). The `initial` attribute follows from it: parameters are
/// `exact`, inputs have none (their start is used), outputs are `calculated`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before the simulation starts (variability `fixed`).
    Parameter,
    /// Set by the master at communication points (variability `continuous`).
    Input,
    /// Computed by the model at communication points (variability `continuous`).
    Output,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }

    /// FMI variability of variables of this causality.
    pub fn variability(self) -> &'static str {
        match self {
            Causality::Parameter => "fixed",
            Causality::Input | Causality::Output => "continuous",
        }
    }
}

/// An enumeration type: items numbered 1, 2, … in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Enumeration {
    /// Name of the `SimpleType` in `TypeDefinitions`.
    pub name: &'static str,
    /// (item name, description), in value order starting at 1.
    pub items: Vec<(String, String)>,
}

impl Enumeration {
    /// The items with their values, `1 = linear, 2 = seed, …`, for messages and the documentation.
    pub fn numbered(&self) -> String {
        let items: Vec<String> = self.items.iter().enumerate().map(|(i, (n, _))| format!("{} = {n}", i + 1)).collect();
        items.join(", ")
    }
}

/// The FMI type of a variable, with its attributes.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// A real with its unit (a name known to [`super::description`]'s unit table), optionally bounded
    /// (the bounds, inclusive as in FMI 2.0, are declared and enforced).
    Real {
        unit: &'static str,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// An integer, optionally bounded (the bounds are declared and enforced).
    Integer {
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean,
    String,
    /// An enumeration, exchanged as an Integer through the C interface.
    Enumeration(Enumeration),
}

/// The four value types of the C interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

impl Kind {
    /// The type for people: `a Real`, `an Enumeration (1 = linear, 2 = seed, …)`.
    pub fn describe(&self) -> String {
        match self {
            Kind::Integer { .. } => "an Integer".into(),
            Kind::Enumeration(e) => format!("an Enumeration ({})", e.numbered()),
            k => format!("a {}", k.base().as_str()),
        }
    }

    pub fn base(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration(_) => BaseType::Integer,
            Kind::Boolean => BaseType::Boolean,
            Kind::String => BaseType::String,
        }
    }
}

/// A variable's value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn base(&self) -> BaseType {
        match self {
            Value::Real(_) => BaseType::Real,
            Value::Integer(_) => BaseType::Integer,
            Value::Boolean(_) => BaseType::Boolean,
            Value::String(_) => BaseType::String,
        }
    }

    /// The value as written in a `start` attribute.
    pub fn to_xml(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => v.clone(),
        }
    }
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: ValueRef,
    pub causality: Causality,
    pub kind: Kind,
    /// Start value: required for parameters and inputs, absent for outputs.
    pub start: Option<Value>,
    /// Meaning, unit and sign convention, for the XML and the documentation.
    pub description: String,
    /// An output's direct feedthrough: the value references of the Real inputs whose value at a
    /// communication point it follows (declared as the output's `dependencies` in ModelStructure).
    pub depends_on: Vec<ValueRef>,
}

impl Variable {
    /// A Real parameter declaring `range` as its `min`/`max`. FMI 2.0 bounds are inclusive: an
    /// excluded end (`> 0`) is declared as the nearest value inside it (5e-324), which the model's
    /// validation accepts.
    pub fn real_parameter(
        name: impl Into<String>,
        vr: ValueRef,
        unit: &'static str,
        start: f64,
        range: crate::bounds::Interval,
        description: impl Into<String>,
    ) -> Self {
        let (min, max) = crate::bounds::ends(&range);
        Variable::parameter(name, vr, Kind::Real { unit, min, max }, Value::Real(start), description)
    }

    /// A fixed parameter with its start value.
    pub fn parameter(
        name: impl Into<String>,
        vr: ValueRef,
        kind: Kind,
        start: Value,
        description: impl Into<String>,
    ) -> Self {
        Variable {
            name: name.into(),
            vr,
            causality: Causality::Parameter,
            kind,
            start: Some(start),
            description: description.into(),
            depends_on: Vec::new(),
        }
    }

    /// A continuous Real input with its start value.
    pub fn input(
        name: impl Into<String>,
        vr: ValueRef,
        unit: &'static str,
        start: f64,
        description: impl Into<String>,
    ) -> Self {
        Variable {
            name: name.into(),
            vr,
            causality: Causality::Input,
            kind: Kind::Real { unit, min: None, max: None },
            start: Some(Value::Real(start)),
            description: description.into(),
            depends_on: Vec::new(),
        }
    }

    /// A continuous Real output (no start: it is calculated).
    pub fn output(name: impl Into<String>, vr: ValueRef, unit: &'static str, description: impl Into<String>) -> Self {
        Variable {
            name: name.into(),
            vr,
            causality: Causality::Output,
            kind: Kind::Real { unit, min: None, max: None },
            start: None,
            description: description.into(),
            depends_on: Vec::new(),
        }
    }
}

impl Variable {
    /// This output, depending directly on the Real inputs `inputs`: set one of them at a
    /// communication point and the output read there follows it.
    pub fn depending_on(self, inputs: &[ValueRef]) -> Variable {
        Variable { depends_on: inputs.to_vec(), ..self }
    }
}

/// A variable table that breaks a rule of FMI 2.0 (a programming error of the model, caught by its tests
/// and at instantiation).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("variable table: {0}")]
pub struct TableError(pub String);

/// The checked variable table with its lookups.
#[derive(Clone, Debug)]
pub struct Table {
    variables: Vec<Variable>,
    index: BTreeMap<(BaseType, ValueRef), usize>,
}

impl Table {
    /// Checks unique names and value references (per base type), start values of the right type for
    /// parameters and inputs, none for outputs, and enumeration starts among the items.
    pub fn new(variables: Vec<Variable>) -> Result<Table, TableError> {
        let mut index = BTreeMap::new();
        let mut names = std::collections::BTreeSet::new();
        for (i, v) in variables.iter().enumerate() {
            if !names.insert(v.name.as_str()) {
                return Err(TableError(format!("name {} is declared twice", v.name)));
            }
            if index.insert((v.kind.base(), v.vr), i).is_some() {
                return Err(TableError(format!("{} value reference {} is used twice", v.kind.base().as_str(), v.vr)));
            }
            if !v.depends_on.is_empty() && v.causality != Causality::Output {
                return Err(TableError(format!("{} is not an output but declares dependencies", v.name)));
            }
            if let Some(vr) = v.depends_on.iter().find(|&&vr| {
                !variables
                    .iter()
                    .any(|i| i.causality == Causality::Input && i.kind.base() == BaseType::Real && i.vr == vr)
            }) {
                return Err(TableError(format!(
                    "output {} depends on Real value reference {vr}, which is no Real input",
                    v.name
                )));
            }
            match (&v.start, v.causality) {
                (None, Causality::Output) => {}
                (Some(_), Causality::Output) => return Err(TableError(format!("output {} has a start value", v.name))),
                (None, _) => return Err(TableError(format!("{} has no start value", v.name))),
                (Some(s), _) => {
                    if s.base() != v.kind.base() {
                        return Err(TableError(format!("start of {} is not a {}", v.name, v.kind.base().as_str())));
                    }
                    if let Err(e) = check_value(v, s) {
                        return Err(TableError(format!("start of {}: {e}", v.name)));
                    }
                }
            }
        }
        Ok(Table { variables, index })
    }

    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Position of the variable of base type `base` with value reference `vr`.
    pub fn find(&self, base: BaseType, vr: ValueRef) -> Option<usize> {
        self.index.get(&(base, vr)).copied()
    }

    /// The variables of other base types than `base` with value reference `vr` (references are per
    /// base type, so there may be several).
    pub fn others(&self, base: BaseType, vr: ValueRef) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(move |v| v.vr == vr && v.kind.base() != base)
    }

    /// Start values, in table order (outputs start at zero / empty until calculated).
    pub fn start_values(&self) -> Vec<Value> {
        self.variables
            .iter()
            .map(|v| {
                v.start.clone().unwrap_or(match v.kind.base() {
                    BaseType::Real => Value::Real(0.0),
                    BaseType::Integer => Value::Integer(0),
                    BaseType::Boolean => Value::Boolean(false),
                    BaseType::String => Value::String(String::new()),
                })
            })
            .collect()
    }

    /// Positions of the Real outputs, in table order.
    pub fn real_outputs(&self) -> impl Iterator<Item = usize> + '_ {
        self.variables.iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).map(|(i, _)| i)
    }
}

/// Checks a value against the variable's declared range: finite reals and integers within their
/// bounds, enumeration values among the items. The message says what is allowed.
pub fn check_value(v: &Variable, value: &Value) -> Result<(), String> {
    match (&v.kind, value) {
        (Kind::Real { .. }, Value::Real(x)) if !x.is_finite() => Err(format!("{x} is not a finite number")),
        (Kind::Real { min, max, .. }, Value::Real(x)) => within(*x, *min, *max, |v| Value::Real(v).to_xml()),
        (Kind::Integer { min, max }, Value::Integer(x)) => within(*x, *min, *max, |v| v.to_string()),
        (Kind::Enumeration(e), Value::Integer(x)) => {
            if (1..=e.items.len() as i32).contains(x) {
                Ok(())
            } else {
                Err(format!("{x} is not an item of {} ({})", e.name, e.numbered()))
            }
        }
        _ => Ok(()),
    }
}

/// `x` against the declared bounds, naming those declared; numbers are written by `show` as in the XML.
fn within<T: PartialOrd + Copy>(x: T, min: Option<T>, max: Option<T>, show: fn(T) -> String) -> Result<(), String> {
    match (min, max) {
        (Some(lo), Some(hi)) if !(lo <= x && x <= hi) => {
            Err(format!("{} is outside [{}, {}]", show(x), show(lo), show(hi)))
        }
        (Some(lo), None) if x < lo => Err(format!("{} is below the minimum {}", show(x), show(lo))),
        (None, Some(hi)) if x > hi => Err(format!("{} is above the maximum {}", show(x), show(hi))),
        _ => Ok(()),
    }
}

/// Read access to the current values by value reference, for a model building or stepping itself.
#[derive(Clone, Copy)]
pub struct Values<'a> {
    pub(crate) table: &'a Table,
    pub(crate) slots: &'a [Value],
}

/// A model asked for a variable that its own table does not declare with that type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("no {base} variable with value reference {vr}")]
pub struct MissingVariable {
    pub base: &'static str,
    pub vr: ValueRef,
}

impl<'a> Values<'a> {
    fn get(&self, base: BaseType, vr: ValueRef) -> Result<&'a Value, MissingVariable> {
        self.table.find(base, vr).map(|i| &self.slots[i]).ok_or(MissingVariable { base: base.as_str(), vr })
    }

    pub fn real(&self, vr: ValueRef) -> Result<f64, MissingVariable> {
        match self.get(BaseType::Real, vr)? {
            Value::Real(x) => Ok(*x),
            _ => Err(MissingVariable { base: "Real", vr }),
        }
    }

    /// An Integer or Enumeration value.
    pub fn string(&self, vr: ValueRef) -> Result<&'a str, MissingVariable> {
        match self.get(BaseType::String, vr)? {
            Value::String(x) => Ok(x.as_str()),
            _ => Err(MissingVariable { base: "String", vr }),
        }
    }

    pub fn integer(&self, vr: ValueRef) -> Result<i32, MissingVariable> {
        match self.get(BaseType::Integer, vr)? {
            Value::Integer(x) => Ok(*x),
            _ => Err(MissingVariable { base: "Integer", vr }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real_param(name: &str, vr: ValueRef, start: f64) -> Variable {
        Variable::parameter(name, vr, Kind::Real { unit: "m", min: None, max: None }, Value::Real(start), "")
    }

    #[test]
    fn duplicate_names_and_references_are_rejected() {
        let e = Table::new(vec![real_param("a", 1, 0.0), real_param("a", 2, 0.0)]).unwrap_err();
        assert!(e.0.contains("name a"), "{e}");
        let e = Table::new(vec![real_param("a", 1, 0.0), real_param("b", 1, 0.0)]).unwrap_err();
        assert!(e.0.contains("Real value reference 1"), "{e}");
        // Value references are per base type.
        let int = Variable::parameter("n", 1, Kind::Integer { min: None, max: None }, Value::Integer(3), "");
        Table::new(vec![real_param("a", 1, 0.0), int]).unwrap();
    }

    #[test]
    fn starts_must_match_type_and_range() {
        let e = Table::new(vec![Variable::parameter(
            "a",
            1,
            Kind::Real { unit: "m", min: None, max: None },
            Value::Integer(1),
            "",
        )])
        .unwrap_err();
        assert!(e.0.contains("not a Real"), "{e}");
        let e = Table::new(vec![real_param("a", 1, f64::NAN)]).unwrap_err();
        assert!(e.0.contains("finite"), "{e}");
        let mut out = Variable::output("y", 2, "m", "");
        out.start = Some(Value::Real(0.0));
        assert!(Table::new(vec![out]).unwrap_err().0.contains("output y"));
    }

    #[test]
    fn ranges_name_what_is_allowed() {
        let e = Enumeration { name: "Method", items: vec![("a".into(), String::new()), ("b".into(), String::new())] };
        let v = Variable::parameter("m", 0, Kind::Enumeration(e), Value::Integer(1), "");
        assert_eq!(check_value(&v, &Value::Integer(3)).unwrap_err(), "3 is not an item of Method (1 = a, 2 = b)");
        let v = Variable::parameter("n", 0, Kind::Integer { min: Some(0), max: Some(4) }, Value::Integer(1), "");
        assert_eq!(check_value(&v, &Value::Integer(5)).unwrap_err(), "5 is outside [0, 4]");
        assert!(check_value(&v, &Value::Integer(4)).is_ok());
        let real = |min, max| Variable::parameter("x", 0, Kind::Real { unit: "m", min, max }, Value::Real(0.5), "");
        let v = real(Some(0.0), None);
        assert_eq!(check_value(&v, &Value::Real(-0.5)).unwrap_err(), "-0.5 is below the minimum 0.0");
        assert!(check_value(&v, &Value::Real(0.0)).is_ok(), "bounds are inclusive");
        let e = check_value(&real(None, Some(1.0)), &Value::Real(2.0)).unwrap_err();
        assert_eq!(e, "2.0 is above the maximum 1.0");
        let e = check_value(&real(Some(0.0), Some(1.0)), &Value::Real(2.0)).unwrap_err();
        assert_eq!(e, "2.0 is outside [0.0, 1.0]");
        let e = Table::new(vec![real(Some(1.0), None)]).unwrap_err();
        assert!(e.0.contains("start of x: 0.5 is below the minimum 1.0"), "{e}");
    }
}
