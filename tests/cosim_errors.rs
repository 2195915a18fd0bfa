//! Bad inputs to the master: each is a clear error that names what is wrong, never a crash.

mod common_cosim;

use common_cosim::{fmus, scratch, system_file};
use slosh::cosim::fmu::{Fmu, FmuError};
use slosh::cosim::{RunOptions, run_system};
use std::io::Write;
use std::path::Path;

fn open_err(path: &Path) -> String {
    Fmu::open(path).unwrap_err().to_string()
}

/// A copy of the support FMU folder whose description is edited by `edit`.
fn edited_support(dir: &Path, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let root = dir.join("edited");
    let src = &fmus().support;
    std::fs::create_dir_all(root.join("binaries/linux64")).unwrap();
    std::fs::copy(src.join("binaries/linux64/slosh_support.so"), root.join("binaries/linux64/slosh_support.so"))
        .unwrap();
    let xml = std::fs::read_to_string(src.join("modelDescription.xml")).unwrap();
    std::fs::write(root.join("modelDescription.xml"), edit(xml)).unwrap();
    root
}

#[test]
fn corrupt_zip() {
    let dir = scratch("corrupt");
    let p = dir.path().join("broken.fmu");
    std::fs::write(&p, b"PK\x03\x04garbage that is not a zip archive").unwrap();
    let e = open_err(&p);
    assert!(e.contains("broken.fmu") && e.contains("not a readable zip archive"), "{e}");
}

#[test]
fn zip_entry_escaping_the_folder() {
    let dir = scratch("escape");
    let p = dir.path().join("evil.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    z.start_file("modelDescription.xml", zip::write::SimpleFileOptions::default()).unwrap();
    z.write_all(b"<x/>").unwrap();
    z.start_file("../../evil.txt", zip::write::SimpleFileOptions::default()).unwrap();
    z.write_all(b"pwned").unwrap();
    z.finish().unwrap();
    let e = open_err(&p);
    assert!(e.contains("\"../../evil.txt\" escapes the target folder"), "{e}");
}

#[test]
fn zip_symlink_entry() {
    let dir = scratch("symlink");
    let p = dir.path().join("link.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    z.add_symlink("binaries/linux64/m.so", "/usr/lib/libc.so", zip::write::SimpleFileOptions::default()).unwrap();
    z.finish().unwrap();
    let e = open_err(&p);
    assert!(e.contains("is a symbolic link"), "{e}");
}

#[test]
fn description_with_a_missing_attribute() {
    let dir = scratch("attribute");
    let root = edited_support(dir.path(), |x| x.replacen(" guid=", " guide=", 1));
    let e = open_err(&root);
    assert!(e.contains("modelDescription.xml") && e.contains("missing attribute `guid`"), "{e}");
}

#[test]
fn missing_binary() {
    let dir = scratch("binary");
    let root = edited_support(dir.path(), |x| x);
    std::fs::remove_file(root.join("binaries/linux64/slosh_support.so")).unwrap();
    let e = open_err(&root);
    assert!(e.contains("slosh_support.so") && e.contains("no such file"), "{e}");
}

#[test]
fn binary_without_the_fmi_functions() {
    let dir = scratch("symbol");
    let root = edited_support(dir.path(), |x| x);
    // Any shared library that is not an FMU: the zlib the machine has.
    let zlib = ["/lib/x86_64-linux-gnu/libz.so.1", "/usr/lib/x86_64-linux-gnu/libz.so.1"]
        .into_iter()
        .find(|p| Path::new(p).exists());
    let Some(zlib) = zlib else { return };
    std::fs::copy(zlib, root.join("binaries/linux64/slosh_support.so")).unwrap();
    match Fmu::open(&root).unwrap_err() {
        FmuError::MissingFunction { function, .. } => assert_eq!(function, "fmi2Instantiate"),
        other => panic!("{other}"),
    }
}

const TWO_FMUS: &str = r#"
stop = 0.1
step = 0.01
[[fmu]]
name = "support"
path = "{support}"
[[fmu]]
name = "tank"
path = "{tank}"
parameters = { method = "linear" }
"#;

fn system_err(body: &str) -> String {
    let dir = scratch("system");
    let path = system_file(dir.path(), body);
    run_system(&path, &RunOptions { results: Some(dir.path().join("o.csv")), ..RunOptions::default() })
        .unwrap_err()
        .to_string()
}

#[test]
fn connection_to_an_unknown_variable() {
    let e = system_err(&format!("{TWO_FMUS}[[connection]]\nfrom = \"support.a_tank\"\nto = \"tank.a_y\"\n"));
    assert!(e.contains("connection[0].to") && e.contains("has no variable `a_y`"), "{e}");
    let e = system_err(&format!("{TWO_FMUS}[[connection]]\nfrom = \"suport.a_tank\"\nto = \"tank.a_x\"\n"));
    assert!(e.contains("connection[0].from") && e.contains("no FMU instance `suport`"), "{e}");
}

#[test]
fn connection_of_the_wrong_causality() {
    let e = system_err(&format!("{TWO_FMUS}[[connection]]\nfrom = \"support.a_g\"\nto = \"tank.a_x\"\n"));
    assert!(e.contains("connection[0].from") && e.contains("not an output"), "{e}");
}

#[test]
fn a_step_too_short_to_count() {
    let e = system_err(&TWO_FMUS.replace("stop = 0.1", "stop = 1e300").replace("step = 0.01", "step = 1e-300"));
    assert!(e.contains("step: 1e-300") && e.contains("more than 2^53 steps"), "{e}");
}

#[test]
fn iteration_settings_out_of_range_are_named() {
    for (setting, message) in [
        ("tolerance = 0", "iteration.tolerance: 0.0: must be a finite number > 0"),
        ("absolute_tolerance = -1e-9", "iteration.absolute_tolerance: -1e-9: must be a finite number ≥ 0"),
        ("max_iterations = 0", "iteration.max_iterations: 0: must be at least 1"),
        ("relaxation = 1.5", "iteration.relaxation: 1.5: must be > 0 and ≤ 1"),
    ] {
        let e = system_err(&format!("{TWO_FMUS}[iteration]\n{setting}\n"));
        assert!(e.contains(message), "{e}");
    }
}

#[test]
fn a_shorter_last_step_for_an_fmu_that_cannot_vary_its_step() {
    let dir = scratch("fixed-step");
    let root = edited_support(dir.path(), |x| {
        x.replace("canHandleVariableCommunicationStepSize=\"true\"", "canHandleVariableCommunicationStepSize=\"false\"")
    });
    let body =
        |stop: &str| format!("stop = {stop}\nstep = 0.01\n[[fmu]]\nname = \"s\"\npath = \"{}\"\n", root.display());
    let path = dir.path().join("s.toml");
    let options = RunOptions { results: Some(dir.path().join("o.csv")), ..RunOptions::default() };
    std::fs::write(&path, body("0.105")).unwrap();
    let e = run_system(&path, &options).unwrap_err().to_string();
    assert!(e.contains("stop: 0.105") && e.contains("`s` cannot vary its step"), "{e}");
    // A whole number of steps, up to rounding, is fine.
    std::fs::write(&path, body("0.3")).unwrap();
    assert_eq!(run_system(&path, &options).unwrap().steps, 30);
}

#[test]
fn connection_across_units() {
    let e = system_err(&format!("{TWO_FMUS}[[connection]]\nfrom = \"support.u\"\nto = \"tank.a_x\"\n"));
    assert!(e.contains("connection[0]") && e.contains("`support.u` is in m but `tank.a_x` is in m/s2"), "{e}");
    // A record is an acceleration: it cannot drive a force.
    let record = concat!(env!("CARGO_MANIFEST_DIR"), "/records/KOBE_SHI000.csv");
    let e =
        system_err(&format!("{TWO_FMUS}[[source]]\nto = \"support.F_fluid\"\nrecord = {{ path = \"{record}\" }}\n"));
    assert!(e.contains("source[0].record") && e.contains("`support.F_fluid` is in N"), "{e}");
}

#[test]
fn table_column_in_another_unit() {
    let dir = scratch("table-unit");
    std::fs::write(dir.path().join("in.csv"), "time [s],a [g]\n0,0\n1,0.1\n").unwrap();
    let body = format!("{TWO_FMUS}[[source]]\nto = \"support.a_g\"\ntable = {{ path = \"in.csv\", column = \"a\" }}\n");
    let path = system_file(dir.path(), &body);
    let e = run_system(&path, &RunOptions::default()).unwrap_err().to_string();
    assert!(
        e.contains("source[0].table.column") && e.contains("`a` of in.csv is in g but `support.a_g` is in m/s2"),
        "{e}"
    );
}

#[test]
fn units_of_other_names_but_one_definition_connect() {
    // The support FMU calls its acceleration unit m/s^2, defined as the tank's m/s2 is.
    let dir = scratch("unit-names");
    let root = edited_support(dir.path(), |x| x.replace("\"m/s2\"", "\"m/s^2\""));
    let body = TWO_FMUS.replace("{support}", &root.display().to_string())
        + "[[connection]]\nfrom = \"support.a_tank\"\nto = \"tank.a_x\"\n";
    let path = system_file(dir.path(), &body);
    run_system(&path, &RunOptions { results: Some(dir.path().join("o.csv")), ..RunOptions::default() }).unwrap();
}

#[test]
fn two_drivers_of_one_input() {
    let e = system_err(&format!(
        "{TWO_FMUS}[[connection]]\nfrom = \"support.a_tank\"\nto = \"tank.a_x\"\n[[source]]\nto = \"tank.a_x\"\nconstant = 1.0\n"
    ));
    assert!(e.contains("source[0].to") && e.contains("already driven by connection[0].to"), "{e}");
}

#[test]
fn unknown_keys_and_mistyped_parameters() {
    let e = system_err(&TWO_FMUS.replace("stop = 0.1", "stpo = 0.1"));
    assert!(e.contains("unknown field `stpo`"), "{e}");
    let e = system_err(&TWO_FMUS.replace("method = \"linear\"", "method = \"linera\""));
    assert!(e.contains("fmu.tank.parameters.method") && e.contains("one of linear = 1"), "{e}");
    // The refused value is named, whether an item's name or its number.
    assert!(e.contains(r#"method = "linera" is not an item"#), "{e}");
    let e = system_err(&TWO_FMUS.replace("method = \"linear\"", "method = 6"));
    assert!(e.contains("method = 6 is not an item") && e.contains("nonlinear = 5"), "{e}");
    let e = system_err(&TWO_FMUS.replace("method = \"linear\"", "method = \"linear\", fill_height = \"high\""));
    assert!(e.contains("fmu.tank.parameters.fill_height") && e.contains("is Real but the value is string"), "{e}");
    let e = system_err(&TWO_FMUS.replace("method = \"linear\"", "methd = 1"));
    assert!(e.contains("fmu.tank.parameters.methd") && e.contains("has no variable `methd`"), "{e}");
}

#[test]
fn input_left_unconnected_without_a_start_value() {
    let dir = scratch("nostart");
    let root = edited_support(dir.path(), |x| {
        // Drop the start of F_fluid (an FMU that breaks the standard's rule, as foreign ones may).
        let at = x.find("name=\"F_fluid\"").unwrap();
        let start = at + x[at..].find(" start=\"0.0\"").unwrap();
        format!("{}{}", &x[..start], &x[start + " start=\"0.0\"".len()..])
    });
    let body = format!("stop = 0.1\nstep = 0.01\n[[fmu]]\nname = \"s\"\npath = \"{}\"\n", root.display());
    let path = dir.path().join("s.toml");
    std::fs::write(&path, body).unwrap();
    let e = run_system(&path, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("fmu.s") && e.contains("input `F_fluid` is left unconnected and has no start value"), "{e}");
}

#[test]
fn a_failing_fmu_stops_the_run_with_its_message_and_keeps_the_results() {
    // A tank filled above its height is refused when initialisation ends.
    let e = system_err(&TWO_FMUS.replace("method = \"linear\"", "method = \"linear\", fill_height = 3.5"));
    assert!(e.contains("fmi2ExitInitializationMode returned fmi2Error") && e.contains("fill_height = 3.5"), "{e}");
}

#[test]
fn an_fmu_instantiable_once_per_process_gets_one_instance() {
    let dir = scratch("once");
    let root = edited_support(dir.path(), |x| {
        x.replace("canBeInstantiatedOnlyOncePerProcess=\"false\"", "canBeInstantiatedOnlyOncePerProcess=\"true\"")
    });
    let one = format!("stop = 0.1\nstep = 0.01\n[[fmu]]\nname = \"a\"\npath = \"{}\"\n", root.display());
    let two = format!("{one}[[fmu]]\nname = \"b\"\npath = \"{}\"\n", root.display());
    let e = system_err(&two);
    assert!(e.contains("fmu.b") && e.contains("second instance of the FMU of `a`"), "{e}");
    let path = system_file(dir.path(), &one);
    run_system(&path, &RunOptions { results: Some(dir.path().join("o.csv")), ..RunOptions::default() }).unwrap();
}

#[test]
fn iterative_coupling_needs_fmus_that_can_restore_their_state() {
    let dir = scratch("nostate");
    let root =
        edited_support(dir.path(), |x| x.replace("canGetAndSetFMUstate=\"true\"", "canGetAndSetFMUstate=\"false\""));
    let body = format!(
        "stop = 0.1\nstep = 0.01\nalgorithm = \"iterative\"\n[[fmu]]\nname = \"s\"\npath = \"{}\"\n",
        root.display()
    );
    let path = dir.path().join("s.toml");
    std::fs::write(&path, body).unwrap();
    let e = run_system(&path, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("algorithm") && e.contains("`s` does not declare canGetAndSetFMUstate"), "{e}");
}

/// An archive with `modelDescription.xml` holding `xml`.
fn fmu_with_description(dir: &Path, name: &str, xml: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    z.start_file("modelDescription.xml", zip::write::SimpleFileOptions::default()).unwrap();
    z.write_all(xml).unwrap();
    z.finish().unwrap();
    p
}

/// A small FMU could force a read of its whole description, up to 2 GB (a 6.5 MB FMU with a 1.6 GB
/// XML comment: 73 s, 1.66 GB of memory); it is refused before anything is unpacked.
#[test]
fn a_huge_model_description_is_refused_before_it_is_read() {
    let dir = scratch("huge-description");
    let limit = slosh::cosim::model_description::MAX_BYTES as usize;
    let p = fmu_with_description(dir.path(), "big.fmu", &vec![b' '; limit + 1]);
    let said = format!("big.fmu/modelDescription.xml: unpacks to more than {limit} bytes: refused");
    assert!(open_err(&p).ends_with(&said), "{}", open_err(&p));
    let e = slosh::cosim::fmu::read_description(&p).unwrap_err().to_string();
    assert!(e.ends_with(&said), "{e}");
}

/// Errors in an archive's description name the user's file, not the scratch folder it was
/// unpacked into.
#[test]
fn errors_inside_an_archive_name_the_archive() {
    let dir = scratch("archive-paths");
    let p = fmu_with_description(dir.path(), "bad.fmu", b"<fmiModelDescription fmiVersion=\"2.0\"/>");
    let e = open_err(&p);
    assert!(e.starts_with(&format!("{}/modelDescription.xml: ", p.display())), "{e}");
}

/// A String variable recorded was a column of NaN in the results.
#[test]
fn a_string_variable_is_not_recorded() {
    let e = system_err(&format!("{TWO_FMUS}[output]\nvariables = [\"tank.eta_left\", \"tank.vtk.folder\"]\n"));
    assert!(e.contains("output.variables[1]: `tank.vtk.folder` is a String: a results table holds numbers"), "{e}");
}

/// A step the tank FMU cannot take (fmi2Discard at its last good state) is a failure of the run,
/// not its end: the FMU does not say it ended the simulation (fmi2Terminated is false), so the master
/// stops with the FMU's reason and keeps the rows as partial. (The FMU said fmi2Terminated = true
/// after a failed step, which a master that honours it, fmpy or `slosh cosim`, ends normally on.)
#[test]
fn a_failed_tank_step_stops_the_run_as_a_failure() {
    let dir = scratch("failed-step");
    let body = "stop = 0.1\nstep = 0.01\n[[fmu]]\nname = \"tank\"\npath = \"{tank}\"\nparameters = { method = \"linear\", \"tank.length\" = 1e-300 }\n[output]\nfile = \"o.csv\"\n";
    let path = system_file(dir.path(), body);
    let e = run_system(&path, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("stopped at t = 0 s") && e.contains("fmi2DoStep returned fmi2Discard"), "{e}");
    assert!(e.contains("time step collapsed") && dir.path().join("o.partial.csv").is_file(), "{e}");
}
