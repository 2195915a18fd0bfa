//! SSP import: `slosh cosim system.ssp` (System Structure and Parameterization 1.0: a zip with
//! `SystemStructure.ssd` and the FMUs under `resources/`) or a bare `system.ssd` (its FMUs relative
//! to it). The description ([`super::ssd`]) is checked against the FMUs' own descriptions — every
//! connector names a variable of its kind and type, every parameter value is of its variable's type
//! — and turned into the [`SystemFile`] a TOML file would give, so that one [`System::resolve`]
//! checks both and everything after it (algorithms, typed connections, results, errors) is shared.
//!
//! What the SSD does not say comes from the command line ([`SspOptions`]): the communication step
//! (`--step`, else the smallest `stepSize` the FMUs' own DefaultExperiments declare), the algorithm
//! (`--algorithm`, Jacobi by default), what drives the system's own inputs (`--input` table columns
//! named after them, `--record NAME=FILE`, or a value in the system's parameter bindings); start and
//! stop come from `ssd:DefaultExperiment` unless `--start` / `--stop` are given. The system's own
//! outputs are what is recorded (a column each, named after the connector); a system without any
//! records every output of every component, as a TOML file does by default.

use super::archive::{ScratchDir, unpack};
use super::fmu::read_description;
use super::model_description::{Causality, ModelDescription, ScalarVariable, VariableType};
use super::run::{CosimError, RunOptions, RunSummary, run};
use super::source::CsvTable;
use super::ssd::{self, Component, Connector, ConnectorType, Description, Kind, Parameter, ParameterValue, SsdError};
use super::system::{
    Algorithm, ConnectionSpec, InstanceSpec, OutputSpec, RecordSpec, SourceSpec, System, SystemError, SystemFile,
    TableSpec, a_type, unit_conflict, unit_in, unit_of,
};
use std::collections::BTreeMap;
use std::path::{Component as PathPart, Path, PathBuf};

/// The description inside an `.ssp`: the standard's default variant.
pub const DEFAULT_SSD: &str = "SystemStructure.ssd";

/// Largest `.ssd` or `.ssv` read [bytes].
const MAX_XML_BYTES: u64 = 64 << 20;

/// What an SSP run takes from the command line.
#[derive(Clone, Debug, Default)]
pub struct SspOptions {
    /// Override `ssd:DefaultExperiment` startTime (default 0) and stopTime [s].
    pub start: Option<f64>,
    pub stop: Option<f64>,
    /// Communication step [s]: default the smallest `stepSize` of the FMUs' DefaultExperiments.
    pub step: Option<f64>,
    pub algorithm: Algorithm,
    /// A CSV table (FMI cross-check format) with a column per system input connector it drives.
    pub input: Option<PathBuf>,
    /// `(connector, file)`: a ground-motion record (PEER .AT2, or CSV with its units in the header)
    /// driving a system input connector.
    pub records: Vec<(String, PathBuf)>,
    /// `element.variable=value` (or `connector=value` for a system connector), over every binding.
    pub parameters: Vec<String>,
}

/// Whether `path` is an SSP file: `.ssp` (a package) or `.ssd` (a bare description).
pub fn is_ssp(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// Loads `path` (an `.ssp` or `.ssd`) as `options` say and runs it.
pub fn run_ssp(path: &Path, options: &SspOptions, run_options: &RunOptions) -> Result<RunSummary, CosimError> {
    let (system, _package) = load(path, options)?;
    run(system, run_options)
}

/// A checked system from an `.ssp` or `.ssd`, with the folder an `.ssp` was unpacked into (to keep
/// while the system lives: it holds the FMUs).
pub fn load(path: &Path, options: &SspOptions) -> Result<(System, Option<ScratchDir>), SystemError> {
    let shown_path = path.display().to_string();
    let whole = |message: String| SystemError { file: shown_path.clone(), key: "(file)".into(), message };
    let package = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("ssp"));
    let (scratch, ssd_path, shown) = if package {
        if !path.is_file() {
            return Err(whole("no such file".into()));
        }
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let scratch = ScratchDir::new(&stem).map_err(|e| whole(e.to_string()))?;
        unpack(path, scratch.path(), &[(DEFAULT_SSD, MAX_XML_BYTES)]).map_err(|e| whole(e.to_string()))?;
        let ssd_path = scratch.path().join(DEFAULT_SSD);
        if !ssd_path.is_file() {
            let mut held: Vec<String> = files_under(scratch.path(), scratch.path());
            held.sort();
            return Err(whole(format!(
                "holds no {DEFAULT_SSD} at its top level: an SSP package keeps its system there (it holds: {})",
                if held.is_empty() { "nothing".to_string() } else { held.join(", ") }
            )));
        }
        let shown = Shown { root: scratch.path().to_path_buf(), as_seen: shown_path.clone() };
        (Some(scratch), ssd_path, shown)
    } else {
        (None, path.to_path_buf(), Shown { root: PathBuf::new(), as_seen: String::new() })
    };
    let base = ssd_path.parent().unwrap_or(Path::new("")).to_path_buf();
    let ssd_file = shown.name(&ssd_path);
    let text =
        read_text(&ssd_path).map_err(|m| SystemError { file: ssd_file.clone(), key: "(file)".into(), message: m })?;
    let description = ssd::read_description(&text, &ssd_file).map_err(ssd_error)?;
    let results = path.with_extension("csv");
    let mut b = Builder { shown: &shown, base: &base, package, options, keys: Vec::new(), extra_inputs: Vec::new() };
    let (spec, columns) = b.assemble(description, results)?;
    let mut system = System::resolve(spec, &ssd_file, &base, true).map_err(|e| b.remap(e))?;
    for (probe, column) in system.probes.iter_mut().zip(columns) {
        if let Some(c) = column {
            probe.column = c;
        }
    }
    for (key, _) in &mut system.inputs {
        *key = b.remap(SystemError { file: String::new(), key: key.clone(), message: String::new() }).key;
    }
    system.inputs.extend(b.extra_inputs);
    system.inputs.push(("system".into(), path.to_path_buf()));
    Ok((system, scratch))
}

/// Every file under `dir`, relative to `root`.
fn files_under(dir: &Path, root: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    entries
        .flatten()
        .flat_map(|e| {
            let p = e.path();
            if p.is_dir() {
                files_under(&p, root)
            } else {
                vec![p.strip_prefix(root).unwrap_or(&p).display().to_string()]
            }
        })
        .collect()
}

fn read_text(path: &Path) -> Result<String, String> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > MAX_XML_BYTES {
        return Err(format!("is {size} bytes, more than the {MAX_XML_BYTES} an SSP file may be"));
    }
    std::fs::read_to_string(path).map_err(|e| e.to_string())
}

fn ssd_error(e: SsdError) -> SystemError {
    SystemError { file: e.place.file.clone(), key: e.place.key(), message: e.message }
}

/// How files inside an unpacked package are named to the user: `x.ssp/resources/a.fmu`, not the
/// scratch folder.
struct Shown {
    root: PathBuf,
    as_seen: String,
}

impl Shown {
    fn name(&self, path: &Path) -> String {
        match path.strip_prefix(&self.root) {
            Ok(rest) if self.as_seen.is_empty() => rest.display().to_string(),
            Ok(rest) => format!("{}/{}", self.as_seen.trim_end_matches('/'), rest.display()),
            Err(_) => path.display().to_string(),
        }
    }

    /// A message with the scratch folder's paths replaced by the package's.
    fn text(&self, message: &str) -> String {
        let root = self.root.display().to_string();
        if root.is_empty() { message.to_string() } else { message.replace(&root, &self.as_seen) }
    }
}

/// One end of a connection, resolved.
#[derive(Clone, Copy)]
enum Owner {
    Element(usize),
    System,
}

/// Builds the [`SystemFile`] of a description, remembering for each TOML key the SSD place it stands
/// for, so that the shared checks' errors name the SSD element.
struct Builder<'a> {
    shown: &'a Shown,
    base: &'a Path,
    package: bool,
    options: &'a SspOptions,
    /// TOML key → (file, key) of the SSD place.
    keys: Vec<(String, String, String)>,
    /// Parameter files read, for the check that no output overwrites one.
    extra_inputs: Vec<(String, PathBuf)>,
}

impl Builder<'_> {
    fn map(&mut self, toml_key: impl Into<String>, place: &ssd::Place) {
        self.keys.push((toml_key.into(), place.file.clone(), place.key()));
    }

    fn map_option(&mut self, toml_key: impl Into<String>, option: impl Into<String>) {
        self.keys.push((toml_key.into(), "command line".into(), option.into()));
    }

    /// A shared check's error, named by the SSD place its key stands for (the longest key that is
    /// it or a prefix of it).
    fn remap(&self, e: SystemError) -> SystemError {
        let hit = self
            .keys
            .iter()
            .filter(|(k, _, _)| {
                e.key == *k || e.key.strip_prefix(k.as_str()).is_some_and(|r| r.starts_with('.') || r.starts_with('['))
            })
            .max_by_key(|(k, _, _)| k.len());
        let message = self.shown.text(&e.message);
        match hit {
            Some((_, file, key)) => SystemError { file: file.clone(), key: key.clone(), message },
            None => SystemError { file: self.shown.text(&e.file), key: e.key, message },
        }
    }

    fn err(place: &ssd::Place, message: impl Into<String>) -> SystemError {
        SystemError { file: place.file.clone(), key: place.key(), message: message.into() }
    }

    fn option_err(option: &str, message: impl Into<String>) -> SystemError {
        SystemError { file: "command line".into(), key: option.into(), message: message.into() }
    }

    /// The file a relative URI (`resources/a.fmu`, percent-encoded) names.
    fn uri_path(&self, uri: &str, place: &ssd::Place) -> Result<PathBuf, SystemError> {
        let refuse = |why: &str| Err(Self::err(place, format!("\"{uri}\": {why}")));
        if uri.contains('#') {
            return refuse(
                "a fragment (#…) names an SSD variant or an embedded system, which slosh cosim does not run",
            );
        }
        if uri.split('/').next().is_some_and(|first| first.contains(':')) {
            return refuse("URIs with a scheme are not supported: give the path relative to the SSD (resources/x.fmu)");
        }
        let Some(decoded) = percent_decode(uri) else { return refuse("a malformed %-escape") };
        let relative = PathBuf::from(&decoded);
        if self.package
            && relative.components().any(|c| matches!(c, PathPart::ParentDir | PathPart::RootDir | PathPart::Prefix(_)))
        {
            return refuse("leaves the package: a source inside an .ssp is relative to it, without ..");
        }
        // Absolute: the shared check would take a relative path as relative to the SSD once more.
        let path = std::path::absolute(self.base.join(relative)).map_err(|e| Self::err(place, e.to_string()))?;
        if !path.exists() {
            if self.package {
                let mut held = files_under(self.base, self.base);
                held.sort();
                return refuse(&format!("no such file in the package (it holds: {})", held.join(", ")));
            }
            // A bare SSD's sources may lie anywhere relative to it: name the file looked for.
            return refuse(&format!(
                "no such file: {} (relative to the SSD's folder; an FMU of this project is made by `slosh fmu`)",
                path.display()
            ));
        }
        Ok(path)
    }

    fn assemble(&mut self, d: Description, results: PathBuf) -> Result<(SystemFile, Vec<Option<String>>), SystemError> {
        if d.components.is_empty() {
            let file = self.shown.name(&self.base.join(DEFAULT_SSD));
            return Err(SystemError {
                file,
                key: "ssd:System".into(),
                message: "has no ssd:Component: add at least one FMU".into(),
            });
        }
        // The components and their FMUs' descriptions.
        let mut fmus: Vec<(PathBuf, ModelDescription)> = Vec::new();
        for (i, c) in d.components.iter().enumerate() {
            let source = c.place.at("source");
            let path = self.uri_path(&c.source, &source)?;
            let description =
                read_description(&path).map_err(|e| Self::err(&source, self.shown.text(&e.to_string())))?;
            self.map(format!("fmu[{i}]"), &c.place);
            self.map(format!("fmu.{}", c.name), &c.place);
            self.map(format!("fmu.{}.path", c.name), &source);
            for k in &c.connectors {
                check_connector(c, k, &description)?;
            }
            fmus.push((path, description));
        }
        let element = |name: &str| d.components.iter().position(|c| c.name == name);
        // Parameter values, by instance and variable: component bindings in order, then the system's
        // (which take precedence, as SSP 1.0 says), then --param.
        let mut values: Vec<BTreeMap<String, (toml::Value, Option<ssd::Place>)>> = vec![BTreeMap::new(); fmus.len()];
        let mut system_values: BTreeMap<String, (ParameterValue, ssd::Place)> = BTreeMap::new();
        for (i, c) in d.components.iter().enumerate() {
            for p in self.parameters(&c.bindings)? {
                self.bind(&mut values[i], &c.name, &fmus[i].1, &p.name, &p)?;
            }
        }
        for p in self.parameters(&d.bindings)? {
            let target = d
                .components
                .iter()
                .enumerate()
                .filter(|(_, c)| p.name.len() > c.name.len() + 1 && p.name.starts_with(&format!("{}.", c.name)))
                .max_by_key(|(_, c)| c.name.len());
            if let Some((i, c)) = target {
                let variable = p.name[c.name.len() + 1..].to_string();
                self.bind(&mut values[i], &c.name, &fmus[i].1, &variable, &p)?;
            } else if d.connectors.iter().any(|k| k.name == p.name) {
                system_values.insert(p.name.clone(), (p.value.clone(), p.place.clone()));
            } else {
                eprintln!(
                    "warning: {}: {}: `{}` names no variable of an element (element.variable) nor a system connector: \
                     ignored, as SSP 1.0 says of such names",
                    p.place.file,
                    p.place.key(),
                    p.name
                );
            }
        }
        // Connections.
        let mut connections = Vec::new();
        let mut system_inputs: BTreeMap<String, Vec<String>> = BTreeMap::new();
        let mut system_outputs: BTreeMap<String, String> = BTreeMap::new();
        let mut connected_inputs: Vec<(usize, String)> = Vec::new();
        for c in &d.connections {
            let resolve = |end: &ssd::End, which: &str| -> Result<(Owner, &Connector), SystemError> {
                match &end.element {
                    Some(name) => {
                        let i = element(name).ok_or_else(|| {
                            let names: Vec<&str> = d.components.iter().map(|c| c.name.as_str()).collect();
                            Self::err(
                                &c.place.at(&format!("{which}Element")),
                                format!("\"{name}\" names no element of the system (elements: {})", names.join(", ")),
                            )
                        })?;
                        let k = d.components[i].connectors.iter().find(|k| k.name == end.connector).ok_or_else(|| {
                            let names: Vec<&str> = d.components[i].connectors.iter().map(|k| k.name.as_str()).collect();
                            Self::err(
                                &c.place.at(&format!("{which}Connector")),
                                format!(
                                    "\"{}\" is no connector of element `{name}` (its ssd:Connectors: {}): a connection \
                                     joins declared connectors",
                                    end.connector,
                                    if names.is_empty() { "none".into() } else { names.join(", ") }
                                ),
                            )
                        })?;
                        Ok((Owner::Element(i), k))
                    }
                    None => {
                        let k = d.connectors.iter().find(|k| k.name == end.connector).ok_or_else(|| {
                            let names: Vec<&str> = d.connectors.iter().map(|k| k.name.as_str()).collect();
                            Self::err(
                                &c.place.at(&format!("{which}Connector")),
                                format!(
                                    "\"{}\" is no connector of the system (no {which}Element: the system's own; its \
                                     connectors: {})",
                                    end.connector,
                                    if names.is_empty() { "none".into() } else { names.join(", ") }
                                ),
                            )
                        })?;
                        Ok((Owner::System, k))
                    }
                }
            };
            let a = resolve(&c.start, "start")?;
            let b = resolve(&c.end, "end")?;
            let dotted = |o: Owner, k: &Connector| match o {
                Owner::Element(i) => format!("{}.{}", d.components[i].name, k.name),
                Owner::System => k.name.clone(),
            };
            // Data flows from the start to the end; a connection written the other way round is taken
            // as the flow it can only mean (as pyssp-standard reads it).
            let flow = |x: (Owner, &Connector), y: (Owner, &Connector)| match ((x.0, x.1.kind), (y.0, y.1.kind)) {
                ((Owner::Element(_), Kind::Output), (Owner::Element(_), Kind::Input)) => Some(0),
                ((Owner::System, Kind::Input), (Owner::Element(_), Kind::Input)) => Some(1),
                ((Owner::System, Kind::Parameter), (Owner::Element(_), Kind::Parameter | Kind::Input)) => Some(1),
                ((Owner::Element(_), Kind::Output), (Owner::System, Kind::Output)) => Some(2),
                _ => None,
            };
            let (from, to, how) = match (flow(a, b), flow(b, a)) {
                (Some(h), _) => (a, b, h),
                (None, Some(h)) => (b, a, h),
                _ => {
                    return Err(Self::err(
                        &c.place,
                        format!(
                            "joins {} ({}) and {} ({}): slosh cosim runs connections from an element's output to an \
                             element's input, from a system input to element inputs, from a system parameter to \
                             element parameters or inputs, and from an element's output to a system output",
                            c.start.label(),
                            a.1.kind.name(),
                            c.end.label(),
                            b.1.kind.name()
                        ),
                    ));
                }
            };
            check_system_type(from, to, &d, &fmus, &c.place)?;
            let (f, t) = (dotted(from.0, from.1), dotted(to.0, to.1));
            match how {
                0 => {
                    let k = connections.len();
                    self.map(format!("connection[{k}]"), &c.place);
                    self.map(format!("connection[{k}].from"), &c.place);
                    self.map(format!("connection[{k}].to"), &c.place);
                    if let Owner::Element(i) = to.0 {
                        connected_inputs.push((i, to.1.name.clone()));
                    }
                    connections.push(ConnectionSpec { from: f, to: t });
                }
                1 => {
                    let Owner::Element(i) = to.0 else { unreachable!("a system connector drives an element") };
                    if from.1.kind == Kind::Input {
                        connected_inputs.push((i, to.1.name.clone()));
                        system_inputs.entry(from.1.name.clone()).or_default().push(t);
                    } else if let Some((value, place)) = system_values.get(&from.1.name) {
                        let p = Parameter { name: to.1.name.clone(), value: value.clone(), place: place.clone() };
                        self.bind(&mut values[i], &d.components[i].name, &fmus[i].1, &to.1.name, &p)?;
                    }
                }
                _ => {
                    if let Some(other) = system_outputs.insert(to.1.name.clone(), f) {
                        return Err(Self::err(
                            &c.place,
                            format!(
                                "a second connection into system output `{}` (from {other} already): an output has one \
                                 producer",
                                to.1.name
                            ),
                        ));
                    }
                }
            }
        }
        for k in &d.connectors {
            if matches!(k.kind, Kind::CalculatedParameter | Kind::Inout) {
                return Err(Self::err(
                    &k.place.at("kind"),
                    format!("\"{}\": a system connector is an input, an output or a parameter here", k.kind.name()),
                ));
            }
        }
        // What drives the system's inputs: --input columns, --record, a bound value.
        let mut sources = Vec::new();
        let mut driven: BTreeMap<String, String> = BTreeMap::new();
        let start = self.options.start.or(d.start).unwrap_or(0.0);
        if let Some(input) = &self.options.input {
            let table = CsvTable::read(input).map_err(|e| Self::option_err("--input", e.to_string()))?;
            let names: Vec<&str> =
                d.connectors.iter().filter(|k| k.kind == Kind::Input).map(|k| k.name.as_str()).collect();
            if table.times.first().is_some_and(|&t0| t0 > start) {
                return Err(Self::option_err(
                    "--input",
                    format!(
                        "{} starts at t = {} s, after the start {start} s: its first row must be at or before it",
                        input.display(),
                        table.times[0]
                    ),
                ));
            }
            for (column, _) in &table.columns {
                if !names.contains(&column.as_str()) {
                    return Err(Self::option_err(
                        "--input",
                        format!(
                            "column `{column}` of {} is not an input connector of the system (its inputs: {})",
                            input.display(),
                            if names.is_empty() { "none".into() } else { names.join(", ") }
                        ),
                    ));
                }
                driven.insert(column.clone(), format!("--input column `{column}`"));
                for to in system_inputs.get(column).into_iter().flatten() {
                    self.map_option(format!("source[{}]", sources.len()), format!("--input column `{column}`"));
                    sources.push(SourceSpec {
                        to: to.clone(),
                        table: Some(TableSpec { path: absolute(input), column: column.clone() }),
                        ..SourceSpec::default()
                    });
                }
            }
        }
        for (name, path) in &self.options.records {
            let option = format!("--record {name}={}", path.display());
            if !d.connectors.iter().any(|k| k.kind == Kind::Input && k.name == *name) {
                let names: Vec<&str> =
                    d.connectors.iter().filter(|k| k.kind == Kind::Input).map(|k| k.name.as_str()).collect();
                return Err(Self::option_err(
                    &option,
                    format!(
                        "`{name}` is not an input connector of the system (its inputs: {})",
                        if names.is_empty() { "none".into() } else { names.join(", ") }
                    ),
                ));
            }
            if let Some(other) = driven.insert(name.clone(), option.clone()) {
                return Err(Self::option_err(&option, format!("system input `{name}` is driven by {other} already")));
            }
            for to in system_inputs.get(name).into_iter().flatten() {
                self.map_option(format!("source[{}]", sources.len()), option.clone());
                sources.push(SourceSpec {
                    to: to.clone(),
                    record: Some(RecordSpec { path: absolute(path), units: None, scale: 1.0 }),
                    ..SourceSpec::default()
                });
            }
        }
        for k in d.connectors.iter().filter(|k| k.kind == Kind::Input) {
            let Some(targets) = system_inputs.get(&k.name) else { continue };
            if driven.contains_key(&k.name) {
                continue;
            }
            let Some((value, place)) = system_values.get(&k.name) else {
                return Err(Self::err(
                    &k.place,
                    format!(
                        "system input `{}` drives {} but nothing drives it: give --input TABLE with a column `{}`, \
                         --record {}=FILE, or a value in the system's ssd:ParameterBindings",
                        k.name,
                        targets.join(", "),
                        k.name,
                        k.name
                    ),
                ));
            };
            for to in targets {
                let (element_name, variable) = to.split_once('.').expect("element.variable");
                let i = element(element_name).expect("a resolved element");
                let p = Parameter { name: variable.into(), value: value.clone(), place: place.clone() };
                self.bind(&mut values[i], element_name, &fmus[i].1, variable, &p)?;
            }
        }
        // --param over everything.
        for text in &self.options.parameters {
            let option = format!("--param {text}");
            let (name, value) = text
                .split_once('=')
                .ok_or_else(|| Self::option_err(&option, "is not of the form element.variable=value"))?;
            let (name, value) = (name.trim(), value.trim());
            let target = d
                .components
                .iter()
                .enumerate()
                .filter(|(_, c)| name.starts_with(&format!("{}.", c.name)))
                .max_by_key(|(_, c)| c.name.len());
            let Some((i, c)) = target else {
                let names: Vec<&str> = d.components.iter().map(|c| c.name.as_str()).collect();
                return Err(Self::option_err(
                    &option,
                    format!("`{name}` is not element.variable of an element of the system ({})", names.join(", ")),
                ));
            };
            let variable = &name[c.name.len() + 1..];
            let v = super::single::parameter_value(fmus[i].1.variable(variable), value);
            self.map_option(format!("fmu.{}.parameters.{variable}", c.name), option);
            values[i].insert(variable.to_string(), (v, None));
        }
        // An input nothing sets is the FMU's start, which it must have.
        for (i, c) in d.components.iter().enumerate() {
            for v in fmus[i].1.with_causality(Causality::Input) {
                let set =
                    connected_inputs.iter().any(|(j, n)| *j == i && *n == v.name) || values[i].contains_key(&v.name);
                if !set && !v.kind.has_start() {
                    return Err(Self::err(
                        &c.place,
                        format!(
                            "input `{}` of the FMU is left unconnected and has no start value: connect it (a connector of \
                             kind input and an ssd:Connection), or give it a value in a parameter binding",
                            v.name
                        ),
                    ));
                }
            }
        }
        // The system's outputs, in the order of its connectors: recorded under their names.
        let mut variables = Vec::new();
        let mut columns = Vec::new();
        for k in d.connectors.iter().filter(|k| k.kind == Kind::Output) {
            let Some(from) = system_outputs.get(&k.name) else {
                return Err(Self::err(
                    &k.place,
                    format!("system output `{}` is not connected: connect an element's output to it", k.name),
                ));
            };
            self.map(format!("output.variables[{}]", variables.len()), &k.place);
            variables.push(from.clone());
            columns.push(Some(k.name.clone()));
        }
        // The time grid.
        let stop = match (self.options.stop, d.stop) {
            (Some(s), _) => {
                self.map_option("stop", "--stop");
                s
            }
            (None, Some(s)) => {
                let file = self.shown.name(&self.base.join(DEFAULT_SSD));
                self.keys.push(("stop".into(), file, "ssd:DefaultExperiment/@stopTime".into()));
                s
            }
            (None, None) => {
                return Err(Self::option_err(
                    "--stop",
                    "no stop time: the SSD has no ssd:DefaultExperiment stopTime; give --stop",
                ));
            }
        };
        let step = match self.options.step {
            Some(h) => {
                self.map_option("step", "--step");
                h
            }
            None => {
                let declared = fmus.iter().filter_map(|(_, f)| f.default_experiment.as_ref().and_then(|x| x.step_size));
                let h = declared.fold(f64::INFINITY, f64::min);
                if !h.is_finite() {
                    return Err(Self::option_err(
                        "--step",
                        "no communication step: SSP 1.0 has none and no FMU declares a DefaultExperiment stepSize; give --step",
                    ));
                }
                self.map_option("step", "the smallest DefaultExperiment stepSize of the FMUs (--step to choose)");
                h
            }
        };
        self.map_option("algorithm", "--algorithm");
        if self.options.start.is_some() {
            self.map_option("start", "--start");
        }
        let fmus_spec = d
            .components
            .iter()
            .zip(fmus)
            .zip(values)
            .map(|((c, (path, _)), values)| InstanceSpec {
                name: c.name.clone(),
                path,
                parameters: values
                    .into_iter()
                    .map(|(k, (v, place))| {
                        if let Some(place) = place {
                            self.map(format!("fmu.{}.parameters.{k}", c.name), &place);
                        }
                        (k, v)
                    })
                    .collect(),
                logging: false,
            })
            .collect();
        let explicit = !variables.is_empty();
        let spec = SystemFile {
            start,
            stop,
            step,
            algorithm: self.options.algorithm,
            iteration: Default::default(),
            fmus: fmus_spec,
            connections,
            sources,
            output: OutputSpec {
                variables: explicit.then_some(variables),
                file: Some(absolute(&results)),
                plot: None,
                header: None,
            },
        };
        Ok((spec, columns))
    }

    /// The parameters of `bindings`, those of files read.
    fn parameters(&mut self, bindings: &[ssd::Binding]) -> Result<Vec<Parameter>, SystemError> {
        let mut out = Vec::new();
        for b in bindings {
            match &b.source {
                None => out.extend(b.inline.iter().cloned()),
                Some(uri) => {
                    let path = self.uri_path(uri, &b.place.at("source"))?;
                    let file = self.shown.name(&path);
                    let text = read_text(&path).map_err(|m| SystemError {
                        file: file.clone(),
                        key: "(file)".into(),
                        message: m,
                    })?;
                    out.extend(ssd::read_parameter_set(&text, &file, &b.prefix).map_err(ssd_error)?);
                    self.extra_inputs.push((format!("{}: {}", b.place.file, b.place.at("source").key()), path));
                }
            }
        }
        Ok(out)
    }

    /// Sets `variable` of instance `instance` to the parameter's value, typed for it; a name no
    /// variable has is ignored with a warning (SSP 1.0: "ignored if no matching variable is found").
    fn bind(
        &mut self,
        values: &mut BTreeMap<String, (toml::Value, Option<ssd::Place>)>,
        instance: &str,
        fmu: &ModelDescription,
        variable: &str,
        p: &Parameter,
    ) -> Result<(), SystemError> {
        let Some(var) = fmu.variable(variable) else {
            eprintln!(
                "warning: {}: {}: `{instance}` ({}) has no variable `{variable}`: ignored, as SSP 1.0 says of names no \
                 variable has",
                p.place.file,
                p.place.key(),
                fmu.model_name
            );
            return Ok(());
        };
        let value =
            typed(var, fmu, &p.value).map_err(|m| Self::err(&p.place, format!("`{instance}.{variable}`: {m}")))?;
        values.insert(variable.to_string(), (value, Some(p.place.clone())));
        Ok(())
    }
}

/// A path given on the command line (relative to the working folder), as an absolute one.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The SSV type a variable's values are given as.
fn ssv_type(var: &ScalarVariable) -> &'static str {
    match &var.kind {
        VariableType::Real { .. } => "ssv:Real",
        VariableType::Integer { .. } => "ssv:Integer",
        VariableType::Boolean { .. } => "ssv:Boolean",
        VariableType::String { .. } => "ssv:String",
        VariableType::Enumeration { .. } => "ssv:Enumeration",
    }
}

/// A parameter set's value as the value of `var`, as the TOML format would give it (the shared check
/// then takes it: an enumeration item by name, a whole number in range); or why it cannot be.
fn typed(var: &ScalarVariable, fmu: &ModelDescription, value: &ParameterValue) -> Result<toml::Value, String> {
    use toml::Value as T;
    let v = match (&var.kind, value) {
        (VariableType::Real { .. }, ParameterValue::Real { value, unit }) => {
            if let Some(u) = unit
                && let Some((a, b)) = unit_conflict(Some(unit_in(fmu, u)), unit_of(fmu, var))
            {
                return Err(format!(
                    "the value is in {a} but the variable is in {b}: slosh cosim converts no units; give the value in {b}"
                ));
            }
            T::Float(*value)
        }
        (VariableType::Integer { .. }, ParameterValue::Integer(x)) => T::Integer(i64::from(*x)),
        (VariableType::Enumeration { .. }, ParameterValue::Integer(x)) => T::Integer(i64::from(*x)),
        (VariableType::Enumeration { .. }, ParameterValue::Enumeration(s)) => T::String(s.clone()),
        (VariableType::Boolean { .. }, ParameterValue::Boolean(b)) => T::Boolean(*b),
        (VariableType::String { .. }, ParameterValue::String(s)) => T::String(s.clone()),
        _ => {
            let items = match &var.kind {
                VariableType::Enumeration { items, .. } => {
                    let names: Vec<&str> = items.iter().map(|(n, _)| n.as_str()).collect();
                    format!(" (one of {})", names.join(", "))
                }
                _ => String::new(),
            };
            return Err(format!(
                "the value is an ssv:{} ({}) but the variable is {}: give an {}{items}",
                value.type_name(),
                value.text(),
                a_type(var),
                ssv_type(var)
            ));
        }
    };
    super::system::typed_value(var, &v).map_err(|m| format!("{}: {m}", value.text()))?;
    Ok(v)
}

/// An FMI 2.0 causality as the SSP connector kind it matches.
fn kind_of(c: Causality) -> Option<Kind> {
    match c {
        Causality::Input => Some(Kind::Input),
        Causality::Output => Some(Kind::Output),
        Causality::Parameter => Some(Kind::Parameter),
        Causality::CalculatedParameter => Some(Kind::CalculatedParameter),
        _ => None,
    }
}

/// A component's connector names a variable of its FMU of the matching kind and type (and unit).
fn check_connector(c: &Component, k: &Connector, fmu: &ModelDescription) -> Result<(), SystemError> {
    let Some(var) = fmu.variable(&k.name) else {
        let mut names: Vec<&str> =
            fmu.variables.iter().filter(|v| kind_of(v.causality) == Some(k.kind)).map(|v| v.name.as_str()).collect();
        names.truncate(40);
        return Err(Builder::err(
            &k.place.at("name"),
            format!(
                "FMU `{}` of element `{}` has no variable \"{}\" ({} variables: {})",
                fmu.model_name,
                c.name,
                k.name,
                k.kind.name(),
                if names.is_empty() { "none".into() } else { names.join(", ") }
            ),
        ));
    };
    if kind_of(var.causality) != Some(k.kind) {
        let expected = kind_of(var.causality).map_or("none (its causality is local or independent)", Kind::name);
        return Err(Builder::err(
            &k.place.at("kind"),
            format!(
                "\"{}\" but `{}` has causality {:?}: the connector's kind is its variable's ({expected})",
                k.kind.name(),
                var.name,
                var.causality
            ),
        ));
    }
    if let Some(t) = &k.kind_type {
        check_type(t, var, fmu).map_err(|m| Builder::err(&k.place, m))?;
    }
    Ok(())
}

/// A connector type is its variable's: one base type (an Enumeration for an Enumeration), one unit.
fn check_type(t: &ConnectorType, var: &ScalarVariable, fmu: &ModelDescription) -> Result<(), String> {
    let same = matches!(
        (t, &var.kind),
        (ConnectorType::Real { .. }, VariableType::Real { .. })
            | (ConnectorType::Integer, VariableType::Integer { .. })
            | (ConnectorType::Boolean, VariableType::Boolean { .. })
            | (ConnectorType::String, VariableType::String { .. })
            | (ConnectorType::Enumeration { .. }, VariableType::Enumeration { .. })
    );
    if !same {
        return Err(format!(
            "is an ssc:{} but the FMU variable `{}` is {}: a connector's type is its variable's",
            t.name(),
            var.name,
            a_type(var)
        ));
    }
    if let ConnectorType::Real { unit: Some(u) } = t
        && let Some((a, b)) = unit_conflict(Some(unit_in(fmu, u)), unit_of(fmu, var))
    {
        return Err(format!("is in {a} but the FMU variable `{}` is in {b}: slosh cosim converts no units", var.name));
    }
    Ok(())
}

/// A system connector that declares a type has the type of the element connector it is joined to.
fn check_system_type(
    from: (Owner, &Connector),
    to: (Owner, &Connector),
    d: &Description,
    fmus: &[(PathBuf, ModelDescription)],
    place: &ssd::Place,
) -> Result<(), SystemError> {
    let (system, (i, element)) = match (from.0, to.0) {
        (Owner::System, Owner::Element(i)) => (from.1, (i, to.1)),
        (Owner::Element(i), Owner::System) => (to.1, (i, from.1)),
        _ => return Ok(()),
    };
    let (Some(t), Some(var)) = (&system.kind_type, fmus[i].1.variable(&element.name)) else { return Ok(()) };
    check_type(t, var, &fmus[i].1).map_err(|m| {
        Builder::err(
            place,
            format!("system connector `{}` {m} (`{}.{}`)", system.name, d.components[i].name, element.name),
        )
    })
}

/// `%xx` escapes decoded (an URI path to a file path); None if one is malformed or not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' {
            let hex = std::str::from_utf8(bytes.get(k + 1..k + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_are_percent_decoded() {
        assert_eq!(percent_decode("resources/my%20tank.fmu").as_deref(), Some("resources/my tank.fmu"));
        assert_eq!(percent_decode("a%2"), None);
        assert_eq!(percent_decode("a%zz"), None);
    }
}
