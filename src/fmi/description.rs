//! `modelDescription.xml`, the GUID and `documentation/index.html`, all generated from a model's
//! [`ModelInfo`] — never hand-edited, so the XML and the binary cannot drift apart.

use super::model::ModelInfo;
use super::variables::{BaseType, Causality, Enumeration, Kind, Variable};
use std::fmt::Write;

/// The log categories, named as FMI 2.0 suggests: a message's category follows from its status.
pub const LOG_STATUS_ERROR: &str = "logStatusError";
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
pub const LOG_ALL: &str = "logAll";

/// Log categories the shim declares and honours in `fmi2SetDebugLogging`, with their meaning.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (LOG_STATUS_ERROR, "Calls that failed (fmi2Error; always reported)"),
    (
        LOG_STATUS_DISCARD,
        "Steps the model could not finish, and status queries it cannot answer (fmi2Discard; always reported)",
    ),
    (LOG_STATUS_WARNING, "Calls that succeeded with a warning (fmi2Warning; always reported)"),
    (LOG_ALL, "All messages, including information on instantiation, initialisation, every step and termination"),
];

/// SI base-unit exponents (kg, m, s) of the unit names variables may use; `1` is dimensionless.
const UNITS: [(&str, [i32; 3]); 13] = [
    ("1", [0, 0, 0]),
    ("m", [0, 1, 0]),
    ("s", [0, 0, 1]),
    ("m/s2", [0, 1, -2]),
    ("kg/m3", [1, -3, 0]),
    ("Pa", [1, -1, -2]),
    ("Pa.s", [1, -1, -1]),
    ("N", [1, 1, -2]),
    ("N.m", [1, 2, -2]),
    ("J", [1, 2, -2]),
    ("kg", [1, 0, 0]),
    ("m/s", [0, 1, -1]),
    ("N/m", [1, 0, -2]),
];

/// A unit without an entry in the unit table: the table must be extended with its base units.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("variable {variable}: unit {unit} is not in the unit table of fmi::description")]
pub struct UnknownUnit {
    pub variable: String,
    pub unit: String,
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// 128-bit FNV-1a (a stable hash: the same text gives the same GUID on every build and platform).
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ b as u128).wrapping_mul(PRIME))
}

/// The GUID: the hash of the description written without a GUID, as `{8-4-4-4-12}` hex digits.
pub fn guid(info: &ModelInfo) -> Result<String, UnknownUnit> {
    let h = fnv1a_128(xml_with_guid(info, "")?.as_bytes());
    let x = format!("{h:032x}");
    Ok(format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32]))
}

/// The complete `modelDescription.xml`.
pub fn model_description_xml(info: &ModelInfo) -> Result<String, UnknownUnit> {
    xml_with_guid(info, &guid(info)?)
}

fn unit_exponents(v: &Variable, unit: &str) -> Result<[i32; 3], UnknownUnit> {
    UNITS
        .iter()
        .find(|(n, _)| *n == unit)
        .map(|(_, e)| *e)
        .ok_or_else(|| UnknownUnit { variable: v.name.clone(), unit: unit.to_string() })
}

/// The ` min=".." max=".."` attributes of the bounds declared.
fn bounds(min: Option<String>, max: Option<String>) -> String {
    let min = min.map(|m| format!(r#" min="{m}""#)).unwrap_or_default();
    let max = max.map(|m| format!(r#" max="{m}""#)).unwrap_or_default();
    min + &max
}

fn xml_with_guid(info: &ModelInfo, guid: &str) -> Result<String, UnknownUnit> {
    let mut x = String::new();
    let id = escape(info.identifier);
    // `write!` into a String cannot fail.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{}" generationTool="slosh {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        escape(&info.description),
        escape(info.version)
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );

    // Units, in the order of first use.
    let mut units: Vec<(&str, [i32; 3])> = Vec::new();
    for v in &info.variables {
        if let Kind::Real { unit, .. } = v.kind {
            let e = unit_exponents(v, unit)?;
            if !units.iter().any(|(n, _)| *n == unit) {
                units.push((unit, e));
            }
        }
    }
    let _ = writeln!(x, "  <UnitDefinitions>");
    for (name, [kg, m, s]) in &units {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s)] {
            if *e != 0 {
                let _ = write!(base, r#" {sym}="{e}""#);
            }
        }
        if base.is_empty() {
            let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(name));
        } else {
            let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#, escape(name));
        }
    }
    let _ = writeln!(x, "  </UnitDefinitions>");

    let mut enums: Vec<&Enumeration> = Vec::new();
    for v in &info.variables {
        if let Kind::Enumeration(e) = &v.kind
            && !enums.iter().any(|a| a.name == e.name)
        {
            enums.push(e);
        }
    }
    if !enums.is_empty() {
        let _ = writeln!(x, "  <TypeDefinitions>");
        for e in enums {
            let _ = writeln!(x, r#"    <SimpleType name="{}">"#, escape(e.name));
            let _ = writeln!(x, "      <Enumeration>");
            for (i, (name, description)) in e.items.iter().enumerate() {
                let _ = writeln!(
                    x,
                    r#"        <Item name="{}" value="{}" description="{}"/>"#,
                    escape(name),
                    i + 1,
                    escape(description)
                );
            }
            let _ = writeln!(x, "      </Enumeration>");
            let _ = writeln!(x, "    </SimpleType>");
        }
        let _ = writeln!(x, "  </TypeDefinitions>");
    }

    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(x, r#"    <Category name="{name}" description="{}"/>"#, escape(description));
    }
    let _ = writeln!(x, "  </LogCategories>");
    let (start, stop, step) = info.default_experiment;
    let _ = writeln!(x, r#"  <DefaultExperiment startTime="{start:?}" stopTime="{stop:?}" stepSize="{step:?}"/>"#);

    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in info.variables.iter().enumerate() {
        let initial = match v.causality {
            Causality::Parameter => r#" initial="exact""#,
            Causality::Input => "",
            Causality::Output => r#" initial="calculated""#,
        };
        let _ = writeln!(
            x,
            r#"    <!-- index {} --><ScalarVariable name="{}" valueReference="{}" causality="{}" variability="{}"{initial} description="{}">"#,
            i + 1,
            escape(&v.name),
            v.vr,
            v.causality.as_str(),
            v.causality.variability(),
            escape(&v.description)
        );
        let start = v.start.as_ref().map(|s| format!(r#" start="{}""#, escape(&s.to_xml()))).unwrap_or_default();
        let element = match &v.kind {
            Kind::Real { unit, min, max } => {
                let bounds = bounds(min.map(|m| format!("{m:?}")), max.map(|m| format!("{m:?}")));
                format!(r#"<Real unit="{}"{bounds}{start}/>"#, escape(unit))
            }
            Kind::Integer { min, max } => {
                format!("<Integer{}{start}/>", bounds(min.map(|m| m.to_string()), max.map(|m| m.to_string())))
            }
            Kind::Boolean => format!("<Boolean{start}/>"),
            Kind::String => format!("<String{start}/>"),
            Kind::Enumeration(e) => format!(r#"<Enumeration declaredType="{}"{start}/>"#, escape(e.name)),
        };
        let _ = writeln!(x, "      {element}");
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Each output depends directly on the inputs it declares (their 1-based indices), on none else.
    let index = |vr: u32| {
        info.variables
            .iter()
            .position(|v| v.causality == Causality::Input && v.kind.base() == BaseType::Real && v.vr == vr)
    };
    let outputs: Vec<(usize, String)> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| {
            let inputs: Vec<String> =
                v.depends_on.iter().filter_map(|&vr| index(vr)).map(|j| (j + 1).to_string()).collect();
            (i + 1, inputs.join(" "))
        })
        .collect();
    let _ = writeln!(x, "  <ModelStructure>");
    if !outputs.is_empty() {
        let _ = writeln!(x, "    <Outputs>");
        for (i, dependencies) in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{i}" dependencies="{dependencies}"/>"#);
        }
        let _ = writeln!(x, "    </Outputs>");
        let _ = writeln!(x, "    <InitialUnknowns>");
        for (i, _) in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    Ok(x)
}

/// What every FMU of this shim does, for its documentation.
const INTERFACE: &str = r#"
<h2>Co-simulation interface (FMI 2.0)</h2>
<ul>
<li>Each fmi2DoStep lands exactly on currentCommunicationPoint + communicationStepSize, sub-stepping inside;
variable step sizes are allowed. The model's clock counts whole nanoseconds: the end of each step is snapped to
the nearest nanosecond before the model sees it, so that masters that compute the same points differently (t0 +
k&middot;h, a running sum, integer nanoseconds) give bitwise the same results; a point already on the nanosecond
grid (any time written with nine decimals or fewer) is taken as it is, and a step that ends less than half a
nanosecond after its start is fmi2Error. currentCommunicationPoint must be the instance's time (up to rounding,
10<sup>-9</sup> relative) and the step size finite and &gt; 0, else fmi2Error. So is a step that would end after the
stopTime given to fmi2SetupExperiment (as FMI 2.0 requires), up to the same rounding.</li>
<li>Inputs are held constant over a step at the value set at its start, unless the master gives a first
derivative with fmi2SetRealInputDerivatives (order 1, <code>canInterpolateInputs</code>): the input is then the
ramp u(t) + u'(t)&middot;(&tau; &minus; t). Derivatives apply to the step that follows them only.</li>
<li>An output that depends directly on an input declares it (<code>dependencies</code> in ModelStructure, direct
feedthrough) and follows it: set the input at a communication point and the output read there is computed from
the value set (the state is not stepped; the next step starts from it as before). The other outputs follow the
state alone (<code>dependencies=""</code>).</li>
<li>Parameters are fixed: settable only before fmi2ExitInitializationMode.</li>
<li>The state machine of the standard is enforced. A call in the wrong state, an unknown value reference, a
null pointer or a non-finite or out-of-range value is fmi2Error with the reason logged; after fmi2Error the
instance is in the error state, left by fmi2Reset or fmi2SetFMUstate.</li>
<li>A step the model cannot finish returns fmi2Discard: the model stays at its last good state, which
fmi2GetRealStatus(fmi2LastSuccessfulTime) reports, and outputs are those of that state.
fmi2GetBooleanStatus(fmi2Terminated) is false: the model did not end the simulation, it failed a step, which a
master may take again from a saved FMU state (a shorter step, say) or end as a failure.</li>
<li>FMU state can be got, set and serialised (JSON, tied to the GUID); restoring and continuing gives bitwise
the uninterrupted run. Many instances may live in one process and in different threads.</li>
<li>Log categories: logStatusError (calls that return fmi2Error), logStatusDiscard (fmi2Discard) and
logStatusWarning (fmi2Warning), always reported; logAll (information: instantiation, initialisation, one line
per step, termination), as selected by fmi2SetDebugLogging.</li>
<li>Not provided: directional derivatives, output derivatives, asynchronous steps (fmi2CancelStep is an
error; fmi2GetStatus, fmi2GetIntegerStatus and fmi2GetStringStatus return fmi2Discard).</li>
</ul>
"#;

/// `documentation/index.html`: the model's text, the interface's behaviour and the table of every variable.
pub fn documentation_html(info: &ModelInfo) -> Result<String, UnknownUnit> {
    let mut h = String::new();
    let id = escape(info.identifier);
    let _ = writeln!(h, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>");
    let _ = writeln!(h, "<h1>{id}</h1>\n<p>{}</p>", escape(&info.description));
    let _ = writeln!(h, "<p>GUID <code>{}</code>, generated by slosh {}.</p>", guid(info)?, escape(info.version));
    h.push_str(&info.documentation);
    h.push_str(INTERFACE);
    let _ = writeln!(
        h,
        "<h2>Variables</h2>\n<table border=\"1\">\n<tr><th>name</th><th>value reference</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>"
    );
    for v in &info.variables {
        let (ty, unit) = match &v.kind {
            Kind::Real { unit, .. } => ("Real".to_string(), unit.to_string()),
            Kind::Enumeration(e) => (format!("Enumeration {} ({})", e.name, e.numbered()), String::new()),
            k => (k.base().as_str().to_string(), String::new()),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.vr,
            v.causality.as_str(),
            escape(&ty),
            escape(&unit),
            v.start.as_ref().map(|s| escape(&s.to_xml())).unwrap_or_default(),
            escape(&v.description)
        );
    }
    let _ = writeln!(h, "</table>\n</body></html>");
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::variables::{Value, Variable};

    fn info(variables: Vec<Variable>) -> ModelInfo {
        ModelInfo {
            identifier: "m",
            description: "a <test> model".into(),
            version: "0",
            variables,
            default_experiment: (0.0, 1.0, 0.1),
            documentation: String::new(),
        }
    }

    #[test]
    fn guid_changes_with_the_table_and_is_stable() {
        let a = info(vec![Variable::input("u", 0, "m", 0.0, "")]);
        let b = info(vec![Variable::input("u", 0, "m", 1.0, "")]);
        assert_eq!(guid(&a).unwrap(), guid(&a.clone()).unwrap());
        assert_ne!(guid(&a).unwrap(), guid(&b).unwrap());
        let g = guid(&a).unwrap();
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}') && g.matches('-').count() == 4, "{g}");
        // FNV-1a 128 of the empty string is the offset basis.
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
    }

    #[test]
    fn xml_escapes_and_declares_units_once() {
        let x = model_description_xml(&info(vec![
            Variable::input("u", 0, "m/s2", 0.0, "a \"quoted\" & <tagged> input"),
            Variable::output("y", 1, "m/s2", ""),
            Variable::parameter("n", 2, Kind::Integer { min: Some(0), max: Some(4) }, Value::Integer(2), ""),
        ]))
        .unwrap();
        assert!(x.contains("a &quot;quoted&quot; &amp; &lt;tagged&gt; input"), "{x}");
        assert_eq!(x.matches(r#"<Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>"#).count(), 1, "{x}");
        assert!(x.contains(r#"<Integer min="0" max="4" start="2"/>"#), "{x}");
        assert!(x.contains(r#"<Unknown index="2" dependencies=""/>"#), "{x}");
        // A direct feedthrough names the input's index.
        let x = model_description_xml(&info(vec![
            Variable::parameter("n", 2, Kind::Integer { min: None, max: None }, Value::Integer(2), ""),
            Variable::input("u", 0, "m", 0.0, ""),
            Variable::output("y", 1, "m", "").depending_on(&[0]),
        ]))
        .unwrap();
        assert!(x.contains(r#"<Unknown index="3" dependencies="2"/>"#), "{x}");
    }

    #[test]
    fn unknown_unit_names_the_variable() {
        let e = model_description_xml(&info(vec![Variable::output("y", 1, "furlong", "")])).unwrap_err();
        assert_eq!(e.to_string(), "variable y: unit furlong is not in the unit table of fmi::description");
    }
}
