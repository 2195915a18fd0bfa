//! SSP import: the coupled tank–support system of examples/coupled_system.toml written as an SSP 1.0
//! package (`.ssp`, its FMUs zipped inside) and as a bare `.ssd`, run by `slosh cosim`'s SSP path,
//! gives byte for byte the results of the TOML system; bad SSP files give errors that name the
//! element or attribute, the value and what is allowed.

mod common_cosim;

use common_cosim::{fmus, scratch};
use slosh::cosim::ssp::{SspOptions, load, run_ssp};
use slosh::cosim::system::Algorithm;
use slosh::cosim::{RunOptions, run_system};
use std::io::Write;
use std::path::{Path, PathBuf};

const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

fn record() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("records/KOBE_SHI000.csv")
}

/// examples/coupled_system.toml with the test's FMUs, the repository's record, `stop` and a
/// results file in `dir`; `outputs` replaces its recorded variables (None: every output).
fn toml_system(dir: &Path, stop: f64, outputs: Option<&str>, source: Option<&str>) -> PathBuf {
    let example = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/coupled_system.toml"))
        .unwrap()
        .replace("\"../fmu/slosh_support.fmu\"", &format!("{:?}", fmus().support.display().to_string()))
        .replace("\"../fmu/slosh_tank.fmu\"", &format!("{:?}", fmus().tank.display().to_string()))
        .replace("\"../records/", &format!("\"{}/records/", env!("CARGO_MANIFEST_DIR")))
        .replace("stop = 20.0", &format!("stop = {stop:?}"))
        .replace("file = \"../out/coupled_system.csv\"", "file = \"toml.csv\"")
        .replace("plot = \"../out/coupled_system.svg\"\n", "");
    let mut lines: Vec<String> = example.lines().map(str::to_string).collect();
    if let Some(l) = lines.iter_mut().find(|l| l.starts_with("variables = ")) {
        *l = outputs.map(|o| format!("variables = {o}")).unwrap_or_default();
    }
    let mut text = lines.join("\n");
    if let Some(s) = source {
        text = text.replace(&format!("record = {{ path = \"{}\" }}", record().display()), s);
    }
    assert!(text.contains("[[source]]") && !text.contains("../"), "{text}");
    let path = dir.join("system.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The recorded variables of examples/coupled_system.toml.
const RECORDED: [&str; 6] =
    ["support.u", "support.a_tank", "support.base_shear", "tank.force_net_x", "tank.eta_left", "tank.eta_right"];

/// The coupled system as an SSD: the ground acceleration a system input `a_g`; the support's
/// parameters inline, the tank's in `tank_parameters` (an .ssv source), with `system_outputs`
/// connectors named after what they record.
fn coupled_ssd(support: &str, tank: &str, tank_parameters: &str, system_outputs: &[&str], experiment: &str) -> String {
    let mut connectors =
        String::from(r#"<ssd:Connector name="a_g" kind="input"><ssc:Real unit="m/s2"/></ssd:Connector>"#);
    let mut connections = String::new();
    for o in system_outputs {
        let (element, variable) = o.split_once('.').unwrap();
        connectors += &format!(r#"<ssd:Connector name="{o}" kind="output"><ssc:Real/></ssd:Connector>"#);
        connections +=
            &format!(r#"<ssd:Connection startElement="{element}" startConnector="{variable}" endConnector="{o}"/>"#);
    }
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="{SSD}" xmlns:ssc="{SSC}" xmlns:ssv="{SSV}" version="1.0" name="coupled">
  <ssd:System name="coupled">
    <ssd:Connectors>{connectors}</ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="support" type="application/x-fmu-sharedlibrary" source="{support}">
        <ssd:Connectors>
          <ssd:Connector name="a_g" kind="input"><ssc:Real unit="m/s2"/></ssd:Connector>
          <ssd:Connector name="F_fluid" kind="input"><ssc:Real unit="N"/></ssd:Connector>
          <ssd:Connector name="a_tank" kind="output"><ssc:Real unit="m/s2"/></ssd:Connector>
          <ssd:Connector name="u" kind="output"><ssc:Real unit="m"/></ssd:Connector>
          <ssd:Connector name="base_shear" kind="output"/>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="support">
                <ssv:Parameters>
                  <ssv:Parameter name="mass"><ssv:Real value="5000.0" unit="kg"/></ssv:Parameter>
                  <ssv:Parameter name="stiffness"><ssv:Real value="1233700.550136170"/></ssv:Parameter>
                  <ssv:Parameter name="damping_ratio"><ssv:Real value="0.02"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="tank" source="{tank}">
        <ssd:Connectors>
          <ssd:Connector name="a_x" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="force_net_x" kind="output"><ssc:Real unit="N"/></ssd:Connector>
          <ssd:Connector name="eta_left" kind="output"/>
          <ssd:Connector name="eta_right" kind="output"/>
          <ssd:Connector name="method" kind="parameter"><ssc:Enumeration name="Method"/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="{tank_parameters}"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startConnector="a_g" endElement="support" endConnector="a_g"/>
      <ssd:Connection startElement="support" startConnector="a_tank" endElement="tank" endConnector="a_x"/>
      <ssd:Connection startElement="tank" startConnector="force_net_x" endElement="support" endConnector="F_fluid"/>
      {connections}
    </ssd:Connections>
  </ssd:System>
  {experiment}
</ssd:SystemStructureDescription>
"#
    )
}

/// The tank's parameters of examples/coupled_system.toml as a parameter set file.
fn tank_ssv() -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="{SSV}" version="1.0" name="tank">
  <ssv:Parameters>
    <ssv:Parameter name="method"><ssv:Enumeration value="linear"/></ssv:Parameter>
    <ssv:Parameter name="linear.modes"><ssv:Integer value="3"/></ssv:Parameter>
    <ssv:Parameter name="linear.damping_ratio"><ssv:Real value="0.005"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#
    )
}

/// An unpacked FMU folder zipped into `.fmu` bytes (stored: the test's debug binaries are large).
fn fmu_bytes(folder: &Path) -> Vec<u8> {
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for entry in [
        "modelDescription.xml".to_string(),
        format!("binaries/linux64/{}.so", folder.file_name().unwrap().to_str().unwrap()),
    ] {
        z.start_file(entry.as_str(), stored).unwrap();
        z.write_all(&std::fs::read(folder.join(&entry)).unwrap()).unwrap();
    }
    z.finish().unwrap().into_inner()
}

/// Writes a zip at `path` of `entries` (name, bytes).
fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut z = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in entries {
        z.start_file(*name, stored).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap();
}

fn ssp_options(stop: Option<f64>) -> SspOptions {
    SspOptions { stop, records: vec![("a_g".into(), record())], ..SspOptions::default() }
}

fn quiet(out: &Path) -> RunOptions {
    RunOptions { results: Some(out.to_path_buf()), ..RunOptions::default() }
}

/// The package: SystemStructure.ssd, both FMUs and the tank's parameter set under resources/; its
/// system outputs are the TOML file's recorded variables, under the same names, and its
/// DefaultExperiment the stop time. The two results files are the same bytes.
#[test]
fn an_ssp_package_gives_the_toml_systems_results_bitwise() {
    let dir = scratch("ssp-package");
    let toml = toml_system(dir.path(), 8.0, Some(&format!("{RECORDED:?}")), None);
    run_system(&toml, &RunOptions::default()).unwrap();
    let ssd = coupled_ssd(
        "resources/slosh_support.fmu",
        "resources/slosh_tank.fmu",
        "resources/tank.ssv",
        &RECORDED,
        r#"<ssd:DefaultExperiment startTime="0.0" stopTime="8.0"/>"#,
    );
    let ssp = dir.path().join("coupled.ssp");
    let (support, tank, ssv) = (fmu_bytes(&fmus().support), fmu_bytes(&fmus().tank), tank_ssv());
    write_zip(
        &ssp,
        &[
            ("SystemStructure.ssd", ssd.as_bytes()),
            ("resources/slosh_support.fmu", &support),
            ("resources/slosh_tank.fmu", &tank),
            ("resources/tank.ssv", ssv.as_bytes()),
        ],
    );
    // No --stop (the DefaultExperiment's) and no --step (the FMUs' stepSize, 0.01 s as in the TOML).
    let summary = run_ssp(&ssp, &ssp_options(None), &RunOptions::default()).unwrap();
    assert_eq!((summary.steps, summary.results.clone()), (800, dir.path().join("coupled.csv")));
    let (a, b) = (
        std::fs::read_to_string(dir.path().join("toml.csv")).unwrap(),
        std::fs::read_to_string(&summary.results).unwrap(),
    );
    assert!(a.starts_with("\"time\",\"support.u\",\"support.a_tank\""), "{}", &a[..80]);
    assert_eq!(a.lines().count(), 802, "a header and 801 rows");
    assert!(a == b, "the SSP system's results differ from the TOML system's");
    let f = common_cosim::column(&summary.results, "tank.force_net_x");
    assert!(f.iter().any(|x| x.abs() > 500.0), "the record moves the system");
}

/// A bare .ssd beside its FMUs (unpacked folders, as the TOML format takes them), without system
/// outputs (every output of every FMU is recorded, as a TOML file does by default), its input from
/// an `--input` table, `--stop`, `--step` and `--algorithm gauss-seidel` from the options: the TOML
/// system with a table source and the same algorithm gives the same bytes.
#[test]
fn a_bare_ssd_with_a_table_input_gives_the_toml_systems_results_bitwise() {
    let dir = scratch("ssp-bare");
    let table = dir.path().join("ground.csv");
    let mut text = String::from("\"time\",\"a_g\"\n");
    for k in 0..=300 {
        let t = k as f64 * 0.01;
        text += &format!("{t:?},{:?}\n", 2.0 * (7.0 * t).sin());
    }
    std::fs::write(&table, text).unwrap();
    let source = format!("table = {{ path = \"{}\", column = \"a_g\" }}", table.display());
    let toml = toml_system(dir.path(), 3.0, None, Some(&source));
    let toml_text =
        std::fs::read_to_string(&toml).unwrap().replace("algorithm = \"jacobi\"", "algorithm = \"gauss-seidel\"");
    std::fs::write(&toml, toml_text).unwrap();
    run_system(&toml, &RunOptions::default()).unwrap();
    std::os::unix::fs::symlink(&fmus().support, dir.path().join("support")).unwrap();
    std::os::unix::fs::symlink(&fmus().tank, dir.path().join("tank")).unwrap();
    std::fs::write(dir.path().join("tank%params.ssv"), tank_ssv()).unwrap();
    let ssd = dir.path().join("coupled.ssd");
    std::fs::write(&ssd, coupled_ssd("support", "tank", "tank%25params.ssv", &[], "")).unwrap();
    let options = SspOptions {
        stop: Some(3.0),
        step: Some(0.01),
        algorithm: Algorithm::GaussSeidel,
        input: Some(table),
        ..SspOptions::default()
    };
    let out = dir.path().join("ssd.csv");
    run_ssp(&ssd, &options, &quiet(&out)).unwrap();
    let (a, b) =
        (std::fs::read_to_string(dir.path().join("toml.csv")).unwrap(), std::fs::read_to_string(&out).unwrap());
    assert!(a.starts_with("\"time\",\"support.a_tank\",\"support.u\""), "{}", &a[..80]);
    assert!(a == b, "the SSD system's results differ from the TOML system's");
}

/// `system.ssd` in `dir` from `ssd` (FMUs by folder), loaded with a record on `a_g`: the error.
fn ssd_error(dir: &Path, ssd: &str, options: &SspOptions) -> String {
    let path = dir.join("bad.ssd");
    std::fs::write(&path, ssd).unwrap();
    match load(&path, options) {
        Ok(_) => panic!("{ssd}\nwas accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_ssp_files_name_the_element_the_value_and_what_is_allowed() {
    let dir = scratch("ssp-errors");
    std::os::unix::fs::symlink(&fmus().support, dir.path().join("support")).unwrap();
    std::os::unix::fs::symlink(&fmus().tank, dir.path().join("tank")).unwrap();
    std::fs::write(dir.path().join("tank.ssv"), tank_ssv()).unwrap();
    let good = coupled_ssd("support", "tank", "tank.ssv", &["support.u"], r#"<ssd:DefaultExperiment stopTime="1"/>"#);
    let options = ssp_options(None);
    // The good file loads: the errors below are each one change's.
    std::fs::write(dir.path().join("good.ssd"), &good).unwrap();
    load(&dir.path().join("good.ssd"), &options).unwrap();
    let cases: Vec<(String, &[&str])> = vec![
        (
            good.replace(r#"endElement="tank" endConnector="a_x""#, r#"endElement="tnak" endConnector="a_x""#),
            &["bad.ssd: line ", "ssd:Connection/@endElement: \"tnak\" names no element of the system (elements: support, tank)"],
        ),
        (
            good.replace(r#"endConnector="F_fluid""#, r#"endConnector="F_flud""#),
            &["ssd:Connection/@endConnector: \"F_flud\" is no connector of element `support` (its ssd:Connectors: a_g, F_fluid, a_tank, u, base_shear)"],
        ),
        (
            good.replace(r#"<ssd:Connector name="a_tank" kind="output"><ssc:Real unit="m/s2"/>"#, r#"<ssd:Connector name="a_tank" kind="output"><ssc:Boolean/>"#),
            &["ssd:Component name=\"support\": ssd:Connector name=\"a_tank\": is an ssc:Boolean but the FMU variable `a_tank` is a Real: a connector's type is its variable's"],
        ),
        (
            good.replace(r#"<ssc:Real unit="N"/></ssd:Connector>
          <ssd:Connector name="a_tank""#, r#"<ssc:Real unit="kN"/></ssd:Connector>
          <ssd:Connector name="a_tank""#),
            &["ssd:Connector name=\"F_fluid\": is in kN but the FMU variable `F_fluid` is in N"],
        ),
        (
            good.replace(r#"<ssd:Connector name="u" kind="output">"#, r#"<ssd:Connector name="u" kind="input">"#),
            &["ssd:Connector name=\"u\"/@kind: \"input\" but `u` has causality Output: the connector's kind is its variable's (output)"],
        ),
        (
            good.replace(r#"<ssv:Real value="5000.0" unit="kg"/>"#, r#"<ssv:Integer value="5000"/>"#),
            &["ssv:Parameter name=\"mass\": `support.mass`: the value is an ssv:Integer (5000) but the variable is a Real: give an ssv:Real"],
        ),
        (
            good.replace(r#"<ssv:Real value="0.02"/>"#, r#"<ssv:Real value="two percent"/>"#),
            &["ssv:Parameter name=\"damping_ratio\": ssv:Real/@value: \"two percent\" is not a number (xs:double)"],
        ),
        (
            good.replace(r#"<ssd:ParameterBinding source="tank.ssv"/>"#, r#"<ssd:ParameterBinding source="tank.ssv"><ssd:ParameterMapping source="map.ssm"/></ssd:ParameterBinding>"#),
            &["ssd:ParameterBinding: ssd:ParameterMapping: parameter mappings (.ssm) are not supported"],
        ),
        (
            good.replace("<ssd:Elements>", r#"<ssd:Elements><ssd:System name="inner"/>"#),
            &["ssd:System name=\"inner\": is a nested system: slosh cosim runs one flat system of FMU components"],
        ),
        (
            good.replace(r#"source="tank">"#, r#"source="tank.ssp" type="application/x-ssp-package">"#),
            &["ssd:Component name=\"tank\"/@type: \"application/x-ssp-package\" references another system", "supported: application/x-fmu-sharedlibrary"],
        ),
        (
            good.replace("</ssd:Connections>", r#"<ssd:Connection startElement="support" startConnector="u" endElement="tank" endConnector="force_net_x"/></ssd:Connections>"#),
            &["ssd:Connection: joins support.u (output) and tank.force_net_x (output): slosh cosim runs connections from an element's output to an element's input"],
        ),
        (
            good.replace(r#"source="tank">"#, r#"source="tonk">"#),
            &["ssd:Component name=\"tank\"/@source: \"tonk\": no such file: ", "tonk (relative to the SSD's folder"],
        ),
        (
            good.replace(r#"<ssd:DefaultExperiment stopTime="1"/>"#, ""),
            &["command line: --stop: no stop time: the SSD has no ssd:DefaultExperiment stopTime; give --stop"],
        ),
    ];
    for (ssd, expected) in cases {
        let e = ssd_error(dir.path(), &ssd, &options);
        for x in expected {
            assert!(e.contains(x), "expected {x:?} in\n{e}");
        }
    }
    // Units that differ across a connection: the shared check's, named by the SSD's connection.
    let units = good.replace(
        "</ssd:Connections>",
        r#"<ssd:Connection startElement="tank" startConnector="eta_left" endElement="support" endConnector="a_g"/></ssd:Connections>"#,
    );
    let e = ssd_error(dir.path(), &units, &options);
    assert!(
        e.contains("ssd:Connection: `tank.eta_left` is in m but `support.a_g` is in m/s2: a connection joins variables of one unit"),
        "{e}"
    );
    // A parameter set's value of the wrong type, in its own file.
    std::fs::write(
        dir.path().join("tank.ssv"),
        tank_ssv().replace(r#"<ssv:Integer value="3"/>"#, r#"<ssv:Real value="3.5"/>"#),
    )
    .unwrap();
    let e = ssd_error(dir.path(), &good, &options);
    assert!(
        e.contains("tank.ssv: line 5: ssv:Parameter name=\"linear.modes\": `tank.linear.modes`: the value is an ssv:Real (3.5) but the variable is an Integer: give an ssv:Integer"),
        "{e}"
    );
    std::fs::write(dir.path().join("tank.ssv"), tank_ssv().replace(r#"value="linear""#, r#"value="lineer""#)).unwrap();
    let e = ssd_error(dir.path(), &good, &options);
    assert!(
        e.contains(
            "`tank.method`: \"lineer\": method = \"lineer\" is not an item: method is an enumeration, one of linear = 1"
        ),
        "{e}"
    );
    // A system input nothing drives.
    std::fs::write(dir.path().join("tank.ssv"), tank_ssv()).unwrap();
    let e = ssd_error(dir.path(), &good, &SspOptions::default());
    assert!(e.contains("system input `a_g` drives support.a_g but nothing drives it: give --input TABLE with a column `a_g`, --record a_g=FILE"), "{e}");
    // A package without its SystemStructure.ssd.
    let ssp = dir.path().join("empty.ssp");
    write_zip(&ssp, &[("Other.ssd", good.as_bytes())]);
    let e = load(&ssp, &options).err().unwrap().to_string();
    assert!(
        e.contains("empty.ssp: (file): holds no SystemStructure.ssd at its top level")
            && e.contains("(it holds: Other.ssd)"),
        "{e}"
    );
}

/// examples/coupled_system.ssd (with the test's FMUs) gives examples/coupled_system.toml's results.
#[test]
fn the_example_ssd_is_the_example_toml_system() {
    let dir = scratch("ssp-example");
    let toml = toml_system(dir.path(), 2.0, Some(&format!("{RECORDED:?}")), None);
    run_system(&toml, &RunOptions::default()).unwrap();
    let example = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/coupled_system.ssd"))
        .unwrap()
        .replace("../fmu/slosh_support.fmu", &fmus().support.display().to_string())
        .replace("../fmu/slosh_tank.fmu", &fmus().tank.display().to_string());
    let ssd = dir.path().join("coupled_system.ssd");
    std::fs::write(&ssd, example).unwrap();
    let out = dir.path().join("ssd.csv");
    run_ssp(&ssd, &ssp_options(Some(2.0)), &quiet(&out)).unwrap();
    let (a, b) =
        (std::fs::read_to_string(dir.path().join("toml.csv")).unwrap(), std::fs::read_to_string(&out).unwrap());
    assert_eq!(a.lines().count(), 202);
    assert!(a == b, "examples/coupled_system.ssd's results differ from examples/coupled_system.toml's");
}
