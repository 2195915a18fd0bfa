//! The one-FMU shortcut: run an FMU from `start` to `stop` with inputs from a CSV table (a `time`
//! column and one column per input variable, read as the FMI cross-check rules say:
//! [`super::source`]) and parameters given as
//! `name=value` texts; the results are `time` and every output variable.

use super::model_description::{BaseType, Causality, ScalarVariable};
use super::run::{CosimError, RunOptions, RunSummary, run};
use super::source::CsvTable;
use super::system::{Algorithm, InstanceSpec, OutputSpec, SourceSpec, System, SystemError, SystemFile, TableSpec};
use crate::output::csv::Header;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One FMU, its time grid, inputs and parameters.
#[derive(Clone, Debug, Default)]
pub struct SingleRun {
    pub fmu: PathBuf,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// CSV table of inputs: `time` and columns named after input variables.
    pub input: Option<PathBuf>,
    /// `name=value` texts: a number, `true`/`false`, or text (an enumeration item or a String).
    pub parameters: Vec<String>,
    pub out: PathBuf,
    pub plot: Option<PathBuf>,
    /// The results' header (the variable names alone unless told).
    pub header: Option<Header>,
}

/// `value` as TOML would type it: boolean, integer, float, else a string; for a String variable the
/// text as it is (`vtk.folder=2024` is a folder name, not a number).
pub(super) fn parameter_value(var: Option<&ScalarVariable>, text: &str) -> toml::Value {
    if var.is_some_and(|v| v.kind.base() == BaseType::String) {
        return toml::Value::String(text.to_string());
    }
    match text {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        _ => text
            .parse::<i64>()
            .map(toml::Value::Integer)
            .or_else(|_| text.parse::<f64>().map(toml::Value::Float))
            .unwrap_or_else(|_| toml::Value::String(text.to_string())),
    }
}

/// The option of a one-FMU run that a key of the system file it stands for comes from: every source
/// is a column of `--input`, `start`, `stop` and `step` are the options of those names, the FMU's
/// parameters `--param NAME=…`, and the FMU's own keys the FMU.
fn option_of(key: &str, instance: &str) -> String {
    if key.starts_with("source[") {
        return "--input".into();
    }
    if let Some(parameter) = key.strip_prefix(&format!("fmu.{instance}.parameters.")) {
        return format!("--param {parameter}");
    }
    match key {
        "start" | "stop" | "step" => format!("--{key}"),
        _ if key.starts_with("fmu") => "FMU".into(),
        _ => key.into(),
    }
}

/// Runs one FMU as `options` say.
pub fn run_fmu(options: &SingleRun, progress: bool) -> Result<RunSummary, CosimError> {
    let err =
        |key: &str, message: String| SystemError { file: options.fmu.display().to_string(), key: key.into(), message };
    let description = super::fmu::read_description(&options.fmu).map_err(|e| err("FMU", e.to_string()))?;
    let name = description.co_simulation.model_identifier.as_str();
    let mut parameters = BTreeMap::new();
    for p in &options.parameters {
        let (k, v) = p.split_once('=').ok_or_else(|| err("--param", format!("`{p}` is not of the form name=value")))?;
        let (k, v) = (k.trim(), v.trim());
        parameters.insert(k.to_string(), parameter_value(description.variable(k), v));
    }
    let mut spec = SystemFile {
        start: options.start,
        stop: options.stop,
        step: options.step,
        algorithm: Algorithm::Jacobi,
        iteration: Default::default(),
        fmus: vec![InstanceSpec { name: name.into(), path: options.fmu.clone(), parameters, logging: false }],
        connections: Vec::new(),
        sources: Vec::new(),
        output: OutputSpec::default(),
    };
    let here = Path::new("");
    // Inputs: every column of the table must be an input of the FMU.
    if let Some(input) = &options.input {
        let table = CsvTable::read(input).map_err(|e| err("--input", e.to_string()))?;
        let inputs: Vec<&str> = description.with_causality(Causality::Input).map(|v| v.name.as_str()).collect();
        if table.columns.is_empty() {
            let message = format!(
                "{} has a time column only: add a column per input to drive (inputs: {})",
                input.display(),
                inputs.join(", ")
            );
            return Err(err("--input", message).into());
        }
        // Before its first row a table holds that row's values: inputs the user never gave.
        if table.times[0] > options.start {
            let message = format!(
                "{} starts at t = {} s, after --start {} s: its first row must be at or before the start",
                input.display(),
                crate::bounds::number(table.times[0]),
                crate::bounds::number(options.start)
            );
            return Err(err("--input", message).into());
        }
        for (column, _) in &table.columns {
            if !inputs.contains(&column.as_str()) {
                return Err(err(
                    "--input",
                    format!(
                        "column `{column}` of {} is not an input of the FMU (inputs: {})",
                        input.display(),
                        inputs.join(", ")
                    ),
                )
                .into());
            }
            spec.sources.push(SourceSpec {
                to: format!("{name}.{column}"),
                table: Some(TableSpec { path: input.clone(), column: column.clone() }),
                ..SourceSpec::default()
            });
        }
    }
    // The options' names, not the keys of a system file there is none of.
    let mut system = System::resolve(spec, &options.fmu.display().to_string(), here, false)
        .map_err(|e| SystemError { key: option_of(&e.key, name), ..e })?;
    for (key, _) in &mut system.inputs {
        *key = option_of(key, name);
    }
    let (results, plot, header) = (Some(options.out.clone()), options.plot.clone(), options.header);
    run(system, &RunOptions { progress, results, plot, header })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_texts_are_typed_like_toml() {
        assert_eq!(parameter_value(None, "3"), toml::Value::Integer(3));
        assert_eq!(parameter_value(None, "2.5e3"), toml::Value::Float(2500.0));
        assert_eq!(parameter_value(None, "true"), toml::Value::Boolean(true));
        assert_eq!(parameter_value(None, "linear"), toml::Value::String("linear".into()));
    }

    #[test]
    fn a_string_parameter_takes_its_text_as_it_is() {
        use crate::fmi::FmuModel;
        let xml = crate::fmi::description::model_description_xml(&crate::fmi::tank::TankFmu::info()).unwrap();
        let d = super::super::model_description::ModelDescription::parse(&xml).unwrap();
        let folder = d.variable("vtk.folder");
        assert_eq!(parameter_value(folder, "2024"), toml::Value::String("2024".into()));
        assert_eq!(parameter_value(folder, "true"), toml::Value::String("true".into()));
        assert_eq!(parameter_value(d.variable("sph.nx"), "40"), toml::Value::Integer(40));
    }
}
