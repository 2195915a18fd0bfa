//! The SSP 1.0 system structure description (`.ssd`) and parameter values (`.ssv`), read into what
//! `slosh cosim` runs: one flat system of FMU components, their connectors, connections and
//! parameter bindings, and the default experiment. Element and attribute names are the standard's
//! (SSP 1.0, Modelica Association 2019, and its XML schemas); what the master cannot run — nested
//! systems, SSP or SSD components, signal dictionaries, parameter mappings (`.ssm`), connection
//! transformations, Model Exchange, binary parameters — is refused with the element, its line and
//! what is supported. Graphics, annotations, units and enumerations declared in the file are read
//! past: the FMUs' own declarations are what the checks use.

use super::xml::{self, Element};

pub const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The MIME types SSP 1.0 defines for a component and for a parameter binding.
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
pub const PARAMETER_SET_TYPE: &str = "application/x-ssp-parameter-set";

/// Where something is: the file (as the user sees it) and the line; `what` names the element (and
/// attribute) there, e.g. `ssd:Connection/@endElement`.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub file: String,
    pub line: usize,
    pub what: String,
}

impl Place {
    /// `line 12: ssd:Connection/@endElement`: a [`super::system::SystemError`] key.
    pub fn key(&self) -> String {
        format!("line {}: {}", self.line, self.what)
    }

    /// The place of attribute `attribute` of the same element.
    pub fn at(&self, attribute: &str) -> Place {
        Place { what: format!("{}/@{attribute}", self.what), ..self.clone() }
    }
}

/// An SSP file that cannot run.
#[derive(Clone, Debug, PartialEq)]
pub struct SsdError {
    pub place: Place,
    pub message: String,
}

/// The connector kinds of SSP 1.0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    Inout,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
            Kind::Parameter => "parameter",
            Kind::CalculatedParameter => "calculatedParameter",
            Kind::Inout => "inout",
        }
    }
}

/// A connector's type (`ssc:Real`, …; `ssc:Binary` is refused: FMI 2.0 has no binary variables).
#[derive(Clone, Debug, PartialEq)]
pub enum ConnectorType {
    Real { unit: Option<String> },
    Integer,
    Boolean,
    String,
    Enumeration { name: String },
}

impl ConnectorType {
    pub fn name(&self) -> &'static str {
        match self {
            ConnectorType::Real { .. } => "Real",
            ConnectorType::Integer => "Integer",
            ConnectorType::Boolean => "Boolean",
            ConnectorType::String => "String",
            ConnectorType::Enumeration { .. } => "Enumeration",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: Kind,
    /// None: the type of the FMU variable (the standard's default).
    pub kind_type: Option<ConnectorType>,
    pub place: Place,
}

/// An `ssv:Parameter`'s value, typed as the parameter set gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    Real {
        value: f64,
        unit: Option<String>,
    },
    Integer(i32),
    Boolean(bool),
    String(String),
    /// The item's name.
    Enumeration(String),
}

impl ParameterValue {
    pub fn type_name(&self) -> &'static str {
        match self {
            ParameterValue::Real { .. } => "Real",
            ParameterValue::Integer(_) => "Integer",
            ParameterValue::Boolean(_) => "Boolean",
            ParameterValue::String(_) => "String",
            ParameterValue::Enumeration(_) => "Enumeration",
        }
    }

    /// The value as written, for messages.
    pub fn text(&self) -> String {
        match self {
            ParameterValue::Real { value, .. } => format!("{value:?}"),
            ParameterValue::Integer(x) => x.to_string(),
            ParameterValue::Boolean(b) => b.to_string(),
            ParameterValue::String(s) | ParameterValue::Enumeration(s) => format!("\"{s}\""),
        }
    }
}

/// One `ssv:Parameter`, its name with the binding's prefix prepended.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: ParameterValue,
    pub place: Place,
}

/// An `ssd:ParameterBinding`: its values inline (`ssd:ParameterValues`) or in a `.ssv` file
/// (`source`, relative to the SSD), not yet read.
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    pub source: Option<String>,
    pub prefix: String,
    pub inline: Vec<Parameter>,
    pub place: Place,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `source` URI as written.
    pub source: String,
    pub connectors: Vec<Connector>,
    pub bindings: Vec<Binding>,
    pub place: Place,
}

/// One end of a connection: a connector of an element, or of the system itself (no element).
#[derive(Clone, Debug, PartialEq)]
pub struct End {
    pub element: Option<String>,
    pub connector: String,
}

impl End {
    pub fn label(&self) -> String {
        match &self.element {
            Some(e) => format!("{e}.{}", self.connector),
            None => format!("the system's {}", self.connector),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub start: End,
    pub end: End,
    pub place: Place,
}

/// A system structure description, flat: one system of FMU components.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    pub name: String,
    /// The system's own connectors.
    pub connectors: Vec<Connector>,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// The system's own parameter bindings (names `element.variable`, or a system connector's).
    pub bindings: Vec<Binding>,
    /// `ssd:DefaultExperiment` startTime and stopTime [s].
    pub start: Option<f64>,
    pub stop: Option<f64>,
}

/// Reads one file's element tree in which errors name `file`.
struct Reader<'a> {
    file: &'a str,
}

impl Reader<'_> {
    fn place(&self, e: &Element, what: impl Into<String>) -> Place {
        Place { file: self.file.to_string(), line: e.line, what: what.into() }
    }

    fn err<T>(&self, place: Place, message: impl Into<String>) -> Result<T, SsdError> {
        Err(SsdError { place, message: message.into() })
    }

    /// A required attribute.
    fn required<'e>(&self, e: &'e Element, what: &str, attribute: &str) -> Result<&'e str, SsdError> {
        match e.attribute(attribute) {
            Some(v) => Ok(v),
            None => self.err(self.place(e, what).at(attribute), "is missing: the standard requires it"),
        }
    }

    fn double(&self, e: &Element, what: &str, attribute: &str) -> Result<Option<f64>, SsdError> {
        let Some(text) = e.attribute(attribute) else { return Ok(None) };
        match parse_double(text) {
            Some(x) => Ok(Some(x)),
            None => self.err(self.place(e, what).at(attribute), format!("\"{text}\" is not a number (xs:double)")),
        }
    }

    fn description(&self, root: &Element) -> Result<Description, SsdError> {
        let what = "ssd:SystemStructureDescription";
        if !root.is(SSD, "SystemStructureDescription") {
            return self.err(
                self.place(root, format!("<{}>", root.name)),
                format!(
                    "is not an SSP system structure description: the root element must be SystemStructureDescription \
                     in the namespace {SSD} (it is {} in {})",
                    root.name,
                    root.namespace.as_deref().unwrap_or("no namespace")
                ),
            );
        }
        let version = self.required(root, what, "version")?;
        if version != "1.0" {
            return self.err(
                self.place(root, what).at("version"),
                format!("\"{version}\": slosh cosim reads SSP 1.0 (version=\"1.0\")"),
            );
        }
        let system = root.child(SSD, "System").map_or_else(
            || self.err(self.place(root, what), "has no ssd:System: a description holds one system"),
            Ok,
        )?;
        let mut d = self.system(system)?;
        d.name = root.attribute("name").unwrap_or_default().to_string();
        if let Some(x) = root.child(SSD, "DefaultExperiment") {
            d.start = self.double(x, "ssd:DefaultExperiment", "startTime")?;
            d.stop = self.double(x, "ssd:DefaultExperiment", "stopTime")?;
        }
        Ok(d)
    }

    fn system(&self, s: &Element) -> Result<Description, SsdError> {
        let what = "ssd:System";
        if let Some(x) = s.child(SSD, "SignalDictionaries") {
            return self.err(self.place(x, "ssd:SignalDictionaries"), UNSUPPORTED_SIGNAL_DICTIONARY);
        }
        let mut components = Vec::new();
        for e in s.child(SSD, "Elements").map(|e| e.children.as_slice()).unwrap_or_default() {
            match (e.namespace.as_deref(), e.name.as_str()) {
                (Some(SSD), "Component") => components.push(self.component(e)?),
                (Some(SSD), "System") => {
                    let name = e.attribute("name").unwrap_or_default();
                    return self.err(
                        self.place(e, format!("ssd:System name=\"{name}\"")),
                        "is a nested system: slosh cosim runs one flat system of FMU components (ssd:Component); \
                         move its components and connections into the top-level system",
                    );
                }
                (Some(SSD), "SignalDictionaryReference") => {
                    return self.err(self.place(e, "ssd:SignalDictionaryReference"), UNSUPPORTED_SIGNAL_DICTIONARY);
                }
                _ => {
                    return self.err(
                        self.place(e, format!("<{}>", e.name)),
                        "is not an element of ssd:Elements (ssd:Component, ssd:System, ssd:SignalDictionaryReference)",
                    );
                }
            }
        }
        if let Some(x) = components
            .iter()
            .enumerate()
            .find_map(|(i, c)| components[..i].iter().find(|o| o.name == c.name).map(|_| c))
        {
            return self
                .err(x.place.at("name"), format!("\"{}\" names two elements: element names are unique", x.name));
        }
        let mut connections = Vec::new();
        for c in s.child(SSD, "Connections").into_iter().flat_map(|c| c.children_named(SSD, "Connection")) {
            connections.push(self.connection(c)?);
        }
        Ok(Description {
            name: s.attribute("name").unwrap_or_default().to_string(),
            connectors: self.connectors(s, what)?,
            components,
            connections,
            bindings: self.bindings(s)?,
            start: None,
            stop: None,
        })
    }

    fn component(&self, e: &Element) -> Result<Component, SsdError> {
        let name = self.required(e, "ssd:Component", "name")?;
        let what = format!("ssd:Component name=\"{name}\"");
        let place = self.place(e, &what);
        let kind = e.attribute("type").unwrap_or(FMU_TYPE);
        if kind != FMU_TYPE {
            let why = match kind {
                "application/x-ssp-definition" | "application/x-ssp-package" => {
                    "references another system (an SSD or SSP): slosh cosim runs one flat system"
                }
                _ => "is not a component type SSP 1.0 defines",
            };
            return self.err(place.at("type"), format!("\"{kind}\" {why}; supported: {FMU_TYPE} (an FMU)"));
        }
        match e.attribute("implementation").unwrap_or("any") {
            "any" | "CoSimulation" => {}
            other => {
                return self.err(
                    place.at("implementation"),
                    format!("\"{other}\": slosh cosim runs FMUs as Co-Simulation (\"any\" or \"CoSimulation\")"),
                );
            }
        }
        let source = self.required(e, &what, "source")?.to_string();
        Ok(Component {
            name: name.to_string(),
            source,
            connectors: self.connectors(e, &what)?,
            bindings: self.bindings(e)?,
            place,
        })
    }

    fn connectors(&self, owner: &Element, owner_what: &str) -> Result<Vec<Connector>, SsdError> {
        let mut out: Vec<Connector> = Vec::new();
        for c in owner.child(SSD, "Connectors").into_iter().flat_map(|c| c.children_named(SSD, "Connector")) {
            let name = self.required(c, "ssd:Connector", "name")?;
            let place = self.place(c, format!("{owner_what}: ssd:Connector name=\"{name}\""));
            let kind = match self.required(c, "ssd:Connector", "kind")? {
                "input" => Kind::Input,
                "output" => Kind::Output,
                "parameter" => Kind::Parameter,
                "calculatedParameter" => Kind::CalculatedParameter,
                "inout" => Kind::Inout,
                other => {
                    return self.err(
                        place.at("kind"),
                        format!("\"{other}\": a kind is input, output, parameter, calculatedParameter or inout"),
                    );
                }
            };
            let mut kind_type = None;
            for t in c.children.iter().filter(|t| t.namespace.as_deref() == Some(SSC)) {
                kind_type = Some(match t.name.as_str() {
                    "Real" => ConnectorType::Real { unit: t.attribute("unit").map(str::to_string) },
                    "Integer" => ConnectorType::Integer,
                    "Boolean" => ConnectorType::Boolean,
                    "String" => ConnectorType::String,
                    "Enumeration" => {
                        ConnectorType::Enumeration { name: self.required(t, "ssc:Enumeration", "name")?.to_string() }
                    }
                    "Binary" => {
                        return self.err(
                            self.place(t, format!("{}: ssc:Binary", place.what)),
                            "FMI 2.0 has no binary variables: a connector is ssc:Real, ssc:Integer, ssc:Boolean, \
                             ssc:String or ssc:Enumeration",
                        );
                    }
                    _ => continue,
                });
            }
            if out.iter().any(|o| o.name == name) {
                return self.err(place.at("name"), format!("\"{name}\" names two connectors of one element"));
            }
            out.push(Connector { name: name.to_string(), kind, kind_type, place });
        }
        Ok(out)
    }

    fn bindings(&self, owner: &Element) -> Result<Vec<Binding>, SsdError> {
        let mut out = Vec::new();
        for b in
            owner.child(SSD, "ParameterBindings").into_iter().flat_map(|b| b.children_named(SSD, "ParameterBinding"))
        {
            let place = self.place(b, "ssd:ParameterBinding");
            let kind = b.attribute("type").unwrap_or(PARAMETER_SET_TYPE);
            if kind != PARAMETER_SET_TYPE {
                return self.err(
                    place.at("type"),
                    format!("\"{kind}\": supported is {PARAMETER_SET_TYPE} (an SSV parameter set)"),
                );
            }
            if let Some(m) = b.child(SSD, "ParameterMapping") {
                return self.err(
                    self.place(m, "ssd:ParameterBinding: ssd:ParameterMapping"),
                    "parameter mappings (.ssm) are not supported: name the parameters in the parameter set as the \
                     FMU variables they set (with the binding's prefix, if any)",
                );
            }
            match b.attribute("sourceBase").unwrap_or("SSD") {
                "SSD" => {}
                other => {
                    return self.err(
                        place.at("sourceBase"),
                        format!("\"{other}\": supported is \"SSD\" (a parameter file relative to the SSD)"),
                    );
                }
            }
            let prefix = b.attribute("prefix").unwrap_or_default().to_string();
            let values = b.child(SSD, "ParameterValues");
            let source = b.attribute("source").map(str::to_string);
            let inline = match (&source, values) {
                (Some(_), Some(v)) => {
                    return self.err(
                        self.place(v, "ssd:ParameterBinding: ssd:ParameterValues"),
                        "is given beside a source attribute: a binding has one or the other",
                    );
                }
                (None, None) => {
                    return self.err(place, "has neither a source nor ssd:ParameterValues: give one");
                }
                (None, Some(v)) => match v.child(SSV, "ParameterSet") {
                    Some(set) => self.parameter_set(set, &prefix)?,
                    None => {
                        return self.err(
                            self.place(v, "ssd:ParameterValues"),
                            format!("holds no ssv:ParameterSet (namespace {SSV})"),
                        );
                    }
                },
                (Some(_), None) => Vec::new(),
            };
            out.push(Binding { source, prefix, inline, place });
        }
        Ok(out)
    }

    fn parameter_set(&self, set: &Element, prefix: &str) -> Result<Vec<Parameter>, SsdError> {
        let mut out = Vec::new();
        for p in set.child(SSV, "Parameters").into_iter().flat_map(|p| p.children_named(SSV, "Parameter")) {
            let name = self.required(p, "ssv:Parameter", "name")?;
            let place = self.place(p, format!("ssv:Parameter name=\"{name}\""));
            let Some(v) = p.children.iter().find(|c| c.namespace.as_deref() == Some(SSV)) else {
                return self
                    .err(place, "has no value (ssv:Real, ssv:Integer, ssv:Boolean, ssv:String, ssv:Enumeration)");
            };
            let value_place = self.place(v, format!("{}: ssv:{}", place.what, v.name)).at("value");
            let text =
                |v: &Element| self.required(v, &format!("{}: ssv:{}", place.what, v.name), "value").map(str::to_string);
            let value = match v.name.as_str() {
                "Real" => {
                    let t = text(v)?;
                    let Some(value) = parse_double(&t) else {
                        return self.err(value_place, format!("\"{t}\" is not a number (xs:double)"));
                    };
                    ParameterValue::Real { value, unit: v.attribute("unit").map(str::to_string) }
                }
                "Integer" => {
                    let t = text(v)?;
                    match t.trim().parse::<i32>() {
                        Ok(x) => ParameterValue::Integer(x),
                        Err(_) => {
                            return self.err(
                                value_place,
                                format!("\"{t}\" is not an xs:int (a whole number from -2147483648 to 2147483647)"),
                            );
                        }
                    }
                }
                "Boolean" => {
                    let t = text(v)?;
                    match t.trim() {
                        "true" | "1" => ParameterValue::Boolean(true),
                        "false" | "0" => ParameterValue::Boolean(false),
                        _ => {
                            return self
                                .err(value_place, format!("\"{t}\" is not an xs:boolean (true, false, 1 or 0)"));
                        }
                    }
                }
                "String" => ParameterValue::String(text(v)?),
                "Enumeration" => ParameterValue::Enumeration(text(v)?),
                "Binary" => {
                    return self.err(
                        self.place(v, format!("{}: ssv:Binary", place.what)),
                        "FMI 2.0 has no binary variables: a parameter is ssv:Real, ssv:Integer, ssv:Boolean, \
                         ssv:String or ssv:Enumeration",
                    );
                }
                other => {
                    return self.err(
                        self.place(v, format!("{}: ssv:{other}", place.what)),
                        "is not a parameter type (ssv:Real, ssv:Integer, ssv:Boolean, ssv:String, ssv:Enumeration)",
                    );
                }
            };
            out.push(Parameter { name: format!("{prefix}{name}"), value, place });
        }
        Ok(out)
    }

    fn connection(&self, c: &Element) -> Result<Connection, SsdError> {
        let what = "ssd:Connection";
        let place = self.place(c, what);
        if let Some(t) = c.children.iter().find(|t| t.namespace.as_deref() == Some(SSC)) {
            return self.err(
                self.place(t, format!("{what}: ssc:{}", t.name)),
                "connection transformations are not supported: a connection passes the value as it is",
            );
        }
        let end = |element: &str, connector: &str| -> Result<End, SsdError> {
            Ok(End {
                element: c.attribute(element).map(str::to_string),
                connector: self.required(c, what, connector)?.to_string(),
            })
        };
        Ok(Connection { start: end("startElement", "startConnector")?, end: end("endElement", "endConnector")?, place })
    }
}

const UNSUPPORTED_SIGNAL_DICTIONARY: &str =
    "signal dictionaries are not supported: connect the components' connectors directly (ssd:Connection)";

/// An xs:double: a decimal or scientific number, INF, -INF or NaN.
fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t.chars().all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E')) => t.parse().ok(),
        _ => None,
    }
}

/// Reads a system structure description; `file` names it in errors.
pub fn read_description(text: &str, file: &str) -> Result<Description, SsdError> {
    let r = Reader { file };
    let root = xml::parse(text).map_err(|m| syntax(file, m))?;
    r.description(&root)
}

/// Reads a parameter set file (`.ssv`); names get `prefix` prepended.
pub fn read_parameter_set(text: &str, file: &str, prefix: &str) -> Result<Vec<Parameter>, SsdError> {
    let r = Reader { file };
    let root = xml::parse(text).map_err(|m| syntax(file, m))?;
    if !root.is(SSV, "ParameterSet") {
        return r.err(
            r.place(&root, format!("<{}>", root.name)),
            format!(
                "is not an SSP parameter set: the root element must be ParameterSet in the namespace {SSV} (it is {} in {})",
                root.name,
                root.namespace.as_deref().unwrap_or("no namespace")
            ),
        );
    }
    r.parameter_set(&root, prefix)
}

fn syntax(file: &str, message: String) -> SsdError {
    let (line, message) = match message.strip_prefix("line ").and_then(|m| m.split_once(": ")) {
        Some((l, m)) => (l.parse().unwrap_or(0), m.to_string()),
        None => (0, message),
    };
    SsdError { place: Place { file: file.to_string(), line, what: "(XML)".into() }, message }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ssd(system: &str) -> String {
        format!(
            r#"<ssd:SystemStructureDescription xmlns:ssd="{SSD}" xmlns:ssc="{SSC}" xmlns:ssv="{SSV}" version="1.0" name="s">
<ssd:System name="root">{system}</ssd:System>
<ssd:DefaultExperiment startTime="0.5" stopTime="2"/>
</ssd:SystemStructureDescription>"#
        )
    }

    #[test]
    fn a_flat_system_is_read_with_its_typed_parameters() {
        let text = ssd(r#"
<ssd:Elements><ssd:Component name="a" source="resources/a.fmu">
<ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real unit="m"/></ssd:Connector></ssd:Connectors>
<ssd:ParameterBindings><ssd:ParameterBinding prefix="p."><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="x"><ssv:Parameters>
<ssv:Parameter name="k"><ssv:Real value="1.5e3"/></ssv:Parameter>
<ssv:Parameter name="n"><ssv:Integer value="-3"/></ssv:Parameter>
<ssv:Parameter name="b"><ssv:Boolean value="1"/></ssv:Parameter>
<ssv:Parameter name="m"><ssv:Enumeration value="linear"/></ssv:Parameter>
</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
</ssd:Component></ssd:Elements>
<ssd:Connections><ssd:Connection startElement="a" startConnector="y" endConnector="out"/></ssd:Connections>"#);
        let d = read_description(&text, "s.ssd").unwrap();
        assert_eq!((d.start, d.stop), (Some(0.5), Some(2.0)));
        let c = &d.components[0];
        assert_eq!(c.connectors[0].kind_type, Some(ConnectorType::Real { unit: Some("m".into()) }));
        let values: Vec<(&str, &ParameterValue)> =
            c.bindings[0].inline.iter().map(|p| (p.name.as_str(), &p.value)).collect();
        assert_eq!(
            values,
            [
                ("p.k", &ParameterValue::Real { value: 1500.0, unit: None }),
                ("p.n", &ParameterValue::Integer(-3)),
                ("p.b", &ParameterValue::Boolean(true)),
                ("p.m", &ParameterValue::Enumeration("linear".into()))
            ]
        );
        assert_eq!(d.connections[0].end, End { element: None, connector: "out".into() });
    }

    #[test]
    fn unsupported_features_are_refused_by_name_and_line() {
        let cases = [
            (
                r#"<ssd:Elements><ssd:System name="inner"/></ssd:Elements>"#,
                "ssd:System name=\"inner\"",
                "nested system",
            ),
            (
                r#"<ssd:Elements><ssd:Component name="a" source="b.ssp" type="application/x-ssp-package"/></ssd:Elements>"#,
                "ssd:Component name=\"a\"/@type",
                "references another system",
            ),
            (
                r#"<ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"><ssd:ParameterMapping source="m.ssm"/></ssd:ParameterBinding></ssd:ParameterBindings>"#,
                "ssd:ParameterMapping",
                "parameter mappings (.ssm) are not supported",
            ),
            (r#"<ssd:SignalDictionaries/>"#, "ssd:SignalDictionaries", "signal dictionaries"),
        ];
        for (system, what, message) in cases {
            let e = read_description(&ssd(system), "s.ssd").unwrap_err();
            assert!(e.place.what.ends_with(what) && e.message.contains(message), "{e:?}");
            assert_eq!(e.place.line, 2, "{e:?}");
        }
        let e = read_description(&ssd("").replace("version=\"1.0\"", "version=\"2.0\""), "s.ssd").unwrap_err();
        assert!(e.message.contains("\"2.0\": slosh cosim reads SSP 1.0"), "{e:?}");
    }

    #[test]
    fn bad_values_name_the_parameter_and_what_is_allowed() {
        let set = format!(
            r#"<ssv:ParameterSet xmlns:ssv="{SSV}" version="1.0" name="x"><ssv:Parameters>
<ssv:Parameter name="n"><ssv:Integer value="2.5"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#
        );
        let e = read_parameter_set(&set, "p.ssv", "").unwrap_err();
        assert_eq!(e.place.key(), "line 2: ssv:Parameter name=\"n\": ssv:Integer/@value");
        assert!(e.message.contains("\"2.5\" is not an xs:int"), "{e:?}");
        assert_eq!(parse_double("-INF"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_double("1e-3"), Some(1e-3));
        assert_eq!(parse_double("inf"), None);
    }
}
