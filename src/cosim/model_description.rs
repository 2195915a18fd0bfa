//! `modelDescription.xml` of an FMI 2.0 co-simulation FMU, read with quick-xml + serde: the model's
//! attributes, the co-simulation capabilities, units, type definitions, the default experiment and
//! every scalar variable (Real, Integer, Boolean, String, Enumeration) with causality, variability,
//! initial and start, and the outputs' direct dependencies on inputs (ModelStructure). Elements the
//! master does not use (annotations) are skipped.

use serde::Deserialize;
use std::path::Path;

/// The XML could not be read or does not describe an FMI 2.0 co-simulation FMU.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct DescriptionError {
    pub file: String,
    pub message: String,
}

/// FMI 2.0 `causality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// FMI 2.0 `variability`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// A variable's type and its start value, if it has one.
#[derive(Clone, Debug, PartialEq)]
pub enum VariableType {
    /// `unit` is the variable's own or, failing that, its declared type's.
    Real {
        unit: Option<String>,
        start: Option<f64>,
    },
    Integer {
        start: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<String>,
    },
    /// `items` are the declared type's item names, for values 1, 2, … as listed (with their values).
    Enumeration {
        declared_type: String,
        items: Vec<(String, i32)>,
        start: Option<i32>,
    },
}

/// The four types of the C interface a variable is exchanged as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VariableType {
    pub fn base(&self) -> BaseType {
        match self {
            VariableType::Real { .. } => BaseType::Real,
            VariableType::Integer { .. } | VariableType::Enumeration { .. } => BaseType::Integer,
            VariableType::Boolean { .. } => BaseType::Boolean,
            VariableType::String { .. } => BaseType::String,
        }
    }

    /// The type's name as in the XML.
    pub fn name(&self) -> &'static str {
        match self {
            VariableType::Real { .. } => "Real",
            VariableType::Integer { .. } => "Integer",
            VariableType::Boolean { .. } => "Boolean",
            VariableType::String { .. } => "String",
            VariableType::Enumeration { .. } => "Enumeration",
        }
    }

    pub fn has_start(&self) -> bool {
        match self {
            VariableType::Real { start, .. } => start.is_some(),
            VariableType::Integer { start } | VariableType::Enumeration { start, .. } => start.is_some(),
            VariableType::Boolean { start } => start.is_some(),
            VariableType::String { start } => start.is_some(),
        }
    }
}

/// One `ScalarVariable`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: VariableType,
    /// An output's direct dependencies, as ModelStructure/Outputs declares them: the positions (in
    /// `variables`) of the variables its value at a communication point follows; `None` where the
    /// description does not say (FMI 2.0: then it depends on all inputs).
    pub dependencies: Option<Vec<usize>>,
}

/// A `Unit` with its SI base-unit exponents (kg, m, s, A, K, mol, cd, rad), factor and offset.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub name: String,
    pub exponents: [i32; 8],
    pub factor: f64,
    pub offset: f64,
}

/// The `CoSimulation` element.
#[derive(Clone, Debug, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `DefaultExperiment` [s] (each attribute optional).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime")]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance")]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize")]
    pub step_size: Option<f64>,
}

/// What the master needs of `modelDescription.xml`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub co_simulation: CoSimulation,
    pub units: Vec<Unit>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<ScalarVariable>,
}

/// The largest `modelDescription.xml` read [bytes]: some thousands of variables take a few hundred
/// kB; 16 MiB keeps a small archive from forcing a read of gigabytes (a 6.5 MB FMU with a 1.6 GB
/// XML comment took 73 s and 1.66 GB of memory).
pub const MAX_BYTES: u64 = 16 << 20;

impl ModelDescription {
    /// Reads and checks `path` (at most [`MAX_BYTES`]).
    pub fn read(path: &Path) -> Result<ModelDescription, DescriptionError> {
        use std::io::Read;
        let file = path.display().to_string();
        let fail = |message: String| DescriptionError { file: file.clone(), message };
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| fail(format!("cannot read: {e}")))?;
        if text.len() as u64 > MAX_BYTES {
            return Err(fail(format!("more than {MAX_BYTES} bytes: refused")));
        }
        Self::parse(&text).map_err(fail)
    }

    /// Parses the XML text; the message names the element or attribute at fault.
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        // The version first: another version's attributes differ (FMI 3.0 has no guid), and
        // "missing attribute `guid`" would hide that the version is the fault.
        let version: raw::Version = quick_xml::de::from_str(xml).map_err(|e| readable(&e.to_string()))?;
        if version.fmi_version != "2.0" {
            return Err(format!("fmiVersion = \"{}\": only FMI 2.0 is supported", version.fmi_version));
        }
        let raw: raw::Root = quick_xml::de::from_str(xml).map_err(|e| readable(&e.to_string()))?;
        raw.check()
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variables of one causality, in file order.
    pub fn with_causality(&self, c: Causality) -> impl Iterator<Item = &ScalarVariable> {
        self.variables.iter().filter(move |v| v.causality == c)
    }

    /// Whether output `output` depends directly on input `input` (both by name): as declared, or
    /// when no dependencies are declared.
    pub fn feeds_through(&self, input: &str, output: &str) -> bool {
        let (Some(i), Some(o)) =
            (self.variables.iter().position(|v| v.name == input), self.variables.iter().find(|v| v.name == output))
        else {
            return false;
        };
        o.dependencies.as_ref().is_none_or(|d| d.contains(&i))
    }
}

/// serde's "missing field `@guid`" reads better as "missing attribute guid".
fn readable(message: &str) -> String {
    message.replace("missing field `@", "missing attribute `").replace("field `@", "attribute `")
}

/// The XML as serde sees it; [`raw::Root::check`] turns it into a [`ModelDescription`].
mod raw {
    use super::*;

    fn no() -> bool {
        false
    }

    #[derive(Deserialize)]
    pub struct Version {
        #[serde(rename = "@fmiVersion")]
        pub fmi_version: String,
    }

    #[derive(Deserialize)]
    pub struct Root {
        #[serde(rename = "@fmiVersion")]
        fmi_version: String,
        #[serde(rename = "@modelName")]
        model_name: String,
        #[serde(rename = "@guid")]
        guid: String,
        #[serde(rename = "@description")]
        description: Option<String>,
        #[serde(rename = "@generationTool")]
        generation_tool: Option<String>,
        #[serde(rename = "CoSimulation")]
        co_simulation: Option<CoSim>,
        #[serde(rename = "UnitDefinitions")]
        unit_definitions: Option<UnitDefinitions>,
        #[serde(rename = "TypeDefinitions")]
        type_definitions: Option<TypeDefinitions>,
        #[serde(rename = "DefaultExperiment")]
        default_experiment: Option<DefaultExperiment>,
        #[serde(rename = "ModelVariables")]
        model_variables: Option<ModelVariables>,
        #[serde(rename = "ModelStructure")]
        model_structure: Option<ModelStructure>,
    }

    #[derive(Deserialize)]
    struct ModelStructure {
        #[serde(rename = "Outputs")]
        outputs: Option<Unknowns>,
    }

    #[derive(Deserialize)]
    struct Unknowns {
        #[serde(rename = "Unknown", default)]
        unknowns: Vec<Unknown>,
    }

    #[derive(Deserialize)]
    struct Unknown {
        #[serde(rename = "@index")]
        index: usize,
        #[serde(rename = "@dependencies")]
        dependencies: Option<String>,
    }

    #[derive(Deserialize)]
    struct CoSim {
        #[serde(rename = "@modelIdentifier")]
        model_identifier: String,
        #[serde(rename = "@needsExecutionTool", default = "no")]
        needs_execution_tool: bool,
        #[serde(rename = "@canHandleVariableCommunicationStepSize", default = "no")]
        can_handle_variable_communication_step_size: bool,
        #[serde(rename = "@canInterpolateInputs", default = "no")]
        can_interpolate_inputs: bool,
        #[serde(rename = "@maxOutputDerivativeOrder", default)]
        max_output_derivative_order: u32,
        #[serde(rename = "@canRunAsynchronuously", default = "no")]
        can_run_asynchronuously: bool,
        #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default = "no")]
        can_be_instantiated_only_once_per_process: bool,
        #[serde(rename = "@canNotUseMemoryManagementFunctions", default = "no")]
        can_not_use_memory_management_functions: bool,
        #[serde(rename = "@canGetAndSetFMUstate", default = "no")]
        can_get_and_set_fmu_state: bool,
        #[serde(rename = "@canSerializeFMUstate", default = "no")]
        can_serialize_fmu_state: bool,
        #[serde(rename = "@providesDirectionalDerivative", default = "no")]
        provides_directional_derivative: bool,
    }

    #[derive(Deserialize)]
    struct UnitDefinitions {
        #[serde(rename = "Unit", default)]
        units: Vec<RawUnit>,
    }

    #[derive(Deserialize)]
    struct RawUnit {
        #[serde(rename = "@name")]
        name: String,
        #[serde(rename = "BaseUnit")]
        base: Option<BaseUnit>,
    }

    #[derive(Deserialize, Default)]
    #[serde(default)]
    struct BaseUnit {
        #[serde(rename = "@kg")]
        kg: i32,
        #[serde(rename = "@m")]
        m: i32,
        #[serde(rename = "@s")]
        s: i32,
        #[serde(rename = "@A")]
        a: i32,
        #[serde(rename = "@K")]
        k: i32,
        #[serde(rename = "@mol")]
        mol: i32,
        #[serde(rename = "@cd")]
        cd: i32,
        #[serde(rename = "@rad")]
        rad: i32,
        #[serde(rename = "@factor")]
        factor: Option<f64>,
        #[serde(rename = "@offset")]
        offset: Option<f64>,
    }

    #[derive(Deserialize)]
    struct TypeDefinitions {
        #[serde(rename = "SimpleType", default)]
        types: Vec<SimpleType>,
    }

    #[derive(Deserialize)]
    struct SimpleType {
        #[serde(rename = "@name")]
        name: String,
        #[serde(rename = "Real")]
        real: Option<TypeAttributes>,
        #[serde(rename = "Enumeration")]
        enumeration: Option<EnumerationType>,
    }

    #[derive(Deserialize)]
    struct TypeAttributes {
        #[serde(rename = "@unit")]
        unit: Option<String>,
    }

    #[derive(Deserialize)]
    struct EnumerationType {
        #[serde(rename = "Item", default)]
        items: Vec<Item>,
    }

    #[derive(Deserialize)]
    struct Item {
        #[serde(rename = "@name")]
        name: String,
        #[serde(rename = "@value")]
        value: i32,
    }

    #[derive(Deserialize)]
    struct ModelVariables {
        #[serde(rename = "ScalarVariable", default)]
        variables: Vec<Scalar>,
    }

    #[derive(Deserialize)]
    struct Scalar {
        #[serde(rename = "@name")]
        name: String,
        #[serde(rename = "@valueReference")]
        value_reference: u32,
        #[serde(rename = "@description")]
        description: Option<String>,
        #[serde(rename = "@causality")]
        causality: Option<Causality>,
        #[serde(rename = "@variability")]
        variability: Option<Variability>,
        #[serde(rename = "@initial")]
        initial: Option<Initial>,
        #[serde(rename = "Real")]
        real: Option<Typed<f64>>,
        #[serde(rename = "Integer")]
        integer: Option<Typed<i32>>,
        #[serde(rename = "Boolean")]
        boolean: Option<Typed<bool>>,
        #[serde(rename = "String")]
        string: Option<Typed<String>>,
        #[serde(rename = "Enumeration")]
        enumeration: Option<Typed<i32>>,
    }

    #[derive(Deserialize)]
    struct Typed<T> {
        #[serde(rename = "@start")]
        start: Option<T>,
        #[serde(rename = "@unit")]
        unit: Option<String>,
        #[serde(rename = "@declaredType")]
        declared_type: Option<String>,
    }

    impl Root {
        pub fn check(self) -> Result<ModelDescription, String> {
            let cs = self.co_simulation.ok_or("no CoSimulation element: not a co-simulation FMU")?;
            if cs.model_identifier.is_empty() || cs.model_identifier.contains(['/', '\\']) {
                return Err(format!("CoSimulation modelIdentifier = \"{}\" is not a file name", cs.model_identifier));
            }
            let types = self.type_definitions.map(|t| t.types).unwrap_or_default();
            let units = self
                .unit_definitions
                .map(|u| u.units)
                .unwrap_or_default()
                .into_iter()
                .map(|u| {
                    let b = u.base.unwrap_or_default();
                    Unit {
                        name: u.name,
                        exponents: [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad],
                        factor: b.factor.unwrap_or(1.0),
                        offset: b.offset.unwrap_or(0.0),
                    }
                })
                .collect();
            let mut variables = Vec::new();
            let mut names = std::collections::BTreeSet::new();
            for v in self.model_variables.map(|m| m.variables).unwrap_or_default() {
                if !names.insert(v.name.clone()) {
                    return Err(format!("ScalarVariable name = \"{}\" is declared twice", v.name));
                }
                variables.push(v.into_variable(&types)?);
            }
            let n = variables.len();
            let unknowns = self.model_structure.and_then(|m| m.outputs).map(|o| o.unknowns).unwrap_or_default();
            for u in unknowns {
                let at = |i: usize| format!("ModelStructure/Outputs/Unknown index = {i}");
                if !(1..=n).contains(&u.index) {
                    return Err(format!("{}: there are {n} ScalarVariables", at(u.index)));
                }
                let dependencies = u
                    .dependencies
                    .map(|d| {
                        d.split_whitespace()
                            .map(|k| match k.parse::<usize>() {
                                Ok(k) if (1..=n).contains(&k) => Ok(k - 1),
                                _ => Err(format!(
                                    "{}: dependencies holds `{k}`, not the index of a ScalarVariable (1 to {n})",
                                    at(u.index)
                                )),
                            })
                            .collect::<Result<Vec<_>, _>>()
                    })
                    .transpose()?;
                variables[u.index - 1].dependencies = dependencies;
            }
            Ok(ModelDescription {
                fmi_version: self.fmi_version,
                model_name: self.model_name,
                guid: self.guid,
                description: self.description,
                generation_tool: self.generation_tool,
                co_simulation: CoSimulation {
                    model_identifier: cs.model_identifier,
                    needs_execution_tool: cs.needs_execution_tool,
                    can_handle_variable_communication_step_size: cs.can_handle_variable_communication_step_size,
                    can_interpolate_inputs: cs.can_interpolate_inputs,
                    max_output_derivative_order: cs.max_output_derivative_order,
                    can_run_asynchronuously: cs.can_run_asynchronuously,
                    can_be_instantiated_only_once_per_process: cs.can_be_instantiated_only_once_per_process,
                    can_not_use_memory_management_functions: cs.can_not_use_memory_management_functions,
                    can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
                    can_serialize_fmu_state: cs.can_serialize_fmu_state,
                    provides_directional_derivative: cs.provides_directional_derivative,
                },
                units,
                default_experiment: self.default_experiment,
                variables,
            })
        }
    }

    impl Scalar {
        fn into_variable(self, types: &[SimpleType]) -> Result<ScalarVariable, String> {
            let name = self.name;
            let declared =
                |t: &Option<String>| -> Result<Option<&SimpleType>, String> {
                    match t {
                        None => Ok(None),
                        Some(d) => types.iter().find(|s| &s.name == d).map(Some).ok_or_else(|| {
                            format!("variable {name}: declaredType = \"{d}\" is not in TypeDefinitions")
                        }),
                    }
                };
            let kinds = [
                self.real.is_some(),
                self.integer.is_some(),
                self.boolean.is_some(),
                self.string.is_some(),
                self.enumeration.is_some(),
            ];
            if kinds.iter().filter(|k| **k).count() != 1 {
                return Err(format!(
                    "variable {name}: needs exactly one of the elements Real, Integer, Boolean, String, Enumeration"
                ));
            }
            let kind = if let Some(r) = self.real {
                let unit = match r.unit.clone() {
                    Some(u) => Some(u),
                    None => declared(&r.declared_type)?.and_then(|t| t.real.as_ref()).and_then(|a| a.unit.clone()),
                };
                VariableType::Real { unit, start: r.start }
            } else if let Some(i) = self.integer {
                VariableType::Integer { start: i.start }
            } else if let Some(b) = self.boolean {
                VariableType::Boolean { start: b.start }
            } else if let Some(s) = self.string {
                VariableType::String { start: s.start }
            } else if let Some(e) = self.enumeration {
                let t = declared(&e.declared_type)?
                    .ok_or_else(|| format!("variable {name}: an Enumeration needs the attribute declaredType"))?;
                let items = t
                    .enumeration
                    .as_ref()
                    .ok_or_else(|| format!("variable {name}: declaredType = \"{}\" is not an enumeration", t.name))?
                    .items
                    .iter()
                    .map(|i| (i.name.clone(), i.value))
                    .collect();
                VariableType::Enumeration { declared_type: t.name.clone(), items, start: e.start }
            } else {
                unreachable!("exactly one type element is present")
            };
            let causality = self.causality.unwrap_or(Causality::Local);
            let variability = self.variability.unwrap_or(match kind {
                VariableType::Real { .. } => Variability::Continuous,
                _ => Variability::Discrete,
            });
            Ok(ScalarVariable {
                name,
                value_reference: self.value_reference,
                description: self.description,
                causality,
                variability,
                initial: self.initial,
                kind,
                dependencies: None,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::FmuModel;

    #[test]
    fn reads_the_tank_description_the_exporter_writes() {
        let xml = crate::fmi::description::model_description_xml(&crate::fmi::tank::TankFmu::info()).unwrap();
        let d = ModelDescription::parse(&xml).unwrap();
        assert_eq!(d.co_simulation.model_identifier, "slosh_tank");
        assert!(d.co_simulation.can_get_and_set_fmu_state && d.co_simulation.can_interpolate_inputs);
        let a = d.variable("a_x").unwrap();
        assert_eq!((a.causality, a.variability), (Causality::Input, Variability::Continuous));
        assert_eq!(a.kind, VariableType::Real { unit: Some("m/s2".into()), start: Some(0.0) });
        let m = d.variable("method").unwrap();
        match &m.kind {
            VariableType::Enumeration { items, .. } => assert_eq!(items[0], ("linear".to_string(), 1)),
            k => panic!("{k:?}"),
        }
        assert_eq!(d.variable("force_net_x").unwrap().causality, Causality::Output);
        assert!(d.feeds_through("a_x", "force_impulsive") && !d.feeds_through("a_x", "force_convective"));
        assert!(d.units.iter().any(|u| u.name == "N" && u.exponents[..3] == [1, 1, -2]));
    }

    const MINIMAL: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{1}">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUstate="true"/>
  <TypeDefinitions><SimpleType name="E"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Integer start="3"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="3" causality="input"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="4" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="fixed"><Enumeration declaredType="E" start="2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn every_variable_type_with_its_start() {
        let d = ModelDescription::parse(MINIMAL).unwrap();
        let kinds: Vec<_> = d.variables.iter().map(|v| v.kind.clone()).collect();
        assert_eq!(kinds[0], VariableType::Real { unit: None, start: None });
        assert_eq!(kinds[1], VariableType::Integer { start: Some(3) });
        assert_eq!(kinds[2], VariableType::Boolean { start: Some(true) });
        assert_eq!(kinds[3], VariableType::String { start: Some("hi".into()) });
        assert_eq!(d.variables[1].initial, Some(Initial::Exact));
        assert_eq!(d.variables[2].variability, Variability::Discrete);
        assert!(matches!(&kinds[4], VariableType::Enumeration { start: Some(2), items, .. } if items.len() == 2));
        assert!(!d.co_simulation.can_interpolate_inputs && d.co_simulation.can_get_and_set_fmu_state);
        // x declares no dependencies: it depends on every input.
        assert_eq!(d.variables[0].dependencies, None);
        assert!(d.feeds_through("b", "x"));
        let d = ModelDescription::parse(
            &MINIMAL.replace(r#"<Unknown index="1"/>"#, r#"<Unknown index="1" dependencies="3"/>"#),
        )
        .unwrap();
        assert_eq!(d.variables[0].dependencies, Some(vec![2]));
        let e = ModelDescription::parse(
            &MINIMAL.replace(r#"<Unknown index="1"/>"#, r#"<Unknown index="1" dependencies="9"/>"#),
        )
        .unwrap_err();
        assert!(e.contains("Unknown index = 1: dependencies holds `9`"), "{e}");
    }

    #[test]
    fn faults_are_named() {
        let e = ModelDescription::parse(&MINIMAL.replace(r#" guid="{1}""#, "")).unwrap_err();
        assert!(e.contains("missing attribute `guid`"), "{e}");
        let e = ModelDescription::parse(&MINIMAL.replace(r#"valueReference="1" "#, "")).unwrap_err();
        assert!(e.contains("valueReference"), "{e}");
        let e = ModelDescription::parse(
            &MINIMAL.replace("<CoSimulation modelIdentifier=\"m\" canGetAndSetFMUstate=\"true\"/>", ""),
        )
        .unwrap_err();
        assert!(e.contains("no CoSimulation"), "{e}");
        let e = ModelDescription::parse(&MINIMAL.replace("declaredType=\"E\"", "declaredType=\"F\"")).unwrap_err();
        assert!(e.contains("variable e") && e.contains("\"F\""), "{e}");
        let e = ModelDescription::parse(&MINIMAL.replace("causality=\"output\"", "causality=\"outptu\"")).unwrap_err();
        assert!(e.contains("outptu"), "{e}");
        assert!(ModelDescription::parse("<fmiModelDescription").is_err());
    }

    #[test]
    fn another_fmi_version_is_named_before_its_other_attributes() {
        // FMI 3.0 has an instantiationToken where 2.0 has a guid.
        let fmi3 = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{1}">
          <CoSimulation modelIdentifier="m"/><ModelVariables><Float64 name="x" valueReference="1"/></ModelVariables>
        </fmiModelDescription>"#;
        let e = ModelDescription::parse(fmi3).unwrap_err();
        assert!(e.contains(r#"fmiVersion = "3.0": only FMI 2.0 is supported"#), "{e}");
    }
}
