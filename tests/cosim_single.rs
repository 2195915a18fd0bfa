//! The one-FMU shortcut: the support FMU driven from a CSV of inputs, against the library model; and
//! an FMU's warning passed on to the user.

mod common_cosim;

use common_cosim::{fmus, read_csv, scratch};
use slosh::cosim::{SingleRun, run_fmu};
use slosh::support::{Support, SupportParameters};

fn options(dir: &std::path::Path, input: &str, parameters: &[&str]) -> SingleRun {
    let csv = dir.join("in.csv");
    std::fs::write(&csv, input).unwrap();
    SingleRun {
        fmu: fmus().support.clone(),
        start: 0.0,
        stop: 2.0,
        step: 0.05,
        input: Some(csv),
        parameters: parameters.iter().map(|s| s.to_string()).collect(),
        out: dir.join("out.csv"),
        plot: None,
        header: None,
    }
}

#[test]
fn inputs_from_csv_are_interpolated_and_every_output_is_written() {
    let dir = scratch("single");
    let input = "time,a_g,F_fluid\n0,0,0\n0.5,1.5,200\n1.0,-1.0,-100\n3.0,0.5,0\n";
    let o = options(dir.path(), input, &["mass=100", "stiffness=4.0e4", "damping_ratio=0.05"]);
    let summary = run_fmu(&o, false).unwrap();
    assert_eq!(summary.steps, 40);
    let (names, rows) = read_csv(&o.out);
    assert_eq!(names, ["time", "a_tank", "u", "v", "base_shear"]);
    // The library model, stepped with the same piecewise-linear inputs.
    let table = slosh::cosim::source::CsvTable::read(o.input.as_ref().unwrap()).unwrap();
    let linear = slosh::cosim::source::Between::Linear;
    let (a_g, force) = (table.signal("a_g", linear).unwrap(), table.signal("F_fluid", linear).unwrap());
    let p = SupportParameters { mass: 100.0, stiffness: 4.0e4, damping_ratio: 0.05, u0: 0.0, v0: 0.0 };
    let mut s = Support::new(p, 0.0, 0.0).unwrap();
    let mut worst: f64 = 0.0;
    for row in &rows[1..] {
        let t = row[0];
        s.step(0.05, a_g.at(t), force.at(t));
        let out = s.outputs();
        worst = worst.max((row[2] - out.u).abs() / 1e-3).max((row[1] - out.a_tank).abs());
    }
    // The FMU rebuilds the ramp end as u(t) + slope·h: equal up to rounding.
    assert!(worst < 1e-12, "{worst}");
    assert!(rows.iter().map(|r| r[2].abs()).fold(0.0, f64::max) > 1e-3);
}

/// An input table in the FMI cross-check format: a time written twice is a jump (the value before
/// it, then the value after it). The master steps to the jump (the support FMU can vary its step),
/// ramps up to the value before it and starts the next step from the value after it. (Refused
/// before: `time 0.5 does not increase`.)
#[test]
fn a_repeated_time_in_the_input_is_a_jump_the_master_steps_to() {
    let dir = scratch("jump");
    let input = "\"time\",\"a_g\"\n0,0\n0.5,2\n0.5,-1\n2,-1\n";
    let o = SingleRun { stop: 1.0, step: 0.2, ..options(dir.path(), input, &["mass=100", "stiffness=4.0e4"]) };
    let summary = run_fmu(&o, false).unwrap();
    let (_, rows) = read_csv(&o.out);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.2, 0.4, 0.5, 0.6000000000000001, 0.8, 1.0]);
    assert_eq!(summary.steps, 6);
    // The library model over the same points: the ramp 4t up to the jump, then -1 from the state
    // reached there (the FMU rebuilds a ramp's end as u(t) + slope·h: equal up to rounding).
    let p = SupportParameters { mass: 100.0, stiffness: 4.0e4, damping_ratio: 0.02, u0: 0.0, v0: 0.0 };
    let mut s = Support::new(p, 0.0, 0.0).unwrap();
    for (k, row) in rows.iter().enumerate().skip(1) {
        let t = row[0];
        if t <= 0.5 {
            s.step(t - rows[k - 1][0], 4.0 * t, 0.0);
        } else {
            if rows[k - 1][0] == 0.5 {
                let (u0, v0) = (s.outputs().u, s.outputs().v);
                s = Support::new(SupportParameters { u0, v0, ..p }, -1.0, 0.0).unwrap();
            }
            s.step(t - rows[k - 1][0], -1.0, 0.0);
        }
        let u = s.outputs().u;
        assert!((row[2] - u).abs() <= 1e-12 * u.abs(), "t = {t}: u = {} against {u}", row[2]);
    }
}

/// The header holds the variable names alone, in quotes, as the FMI cross-check rules and fmpy write
/// them, so that tools find the columns by name; `--header units` (`header: Some(Units)`) adds the
/// units the FMU declares. (The header carried the units only: `time [s],a_tank [m/s2],…`.)
#[test]
fn the_header_names_the_variables_and_units_are_asked_for() {
    let dir = scratch("header");
    let o = options(dir.path(), "time,a_g\n0,0\n", &[]);
    run_fmu(&o, false).unwrap();
    let text = std::fs::read_to_string(&o.out).unwrap();
    assert_eq!(text.lines().next().unwrap(), r#""time","a_tank","u","v","base_shear""#);
    let o = SingleRun { header: Some(slosh::output::csv::Header::Units), ..o };
    run_fmu(&o, false).unwrap();
    let text = std::fs::read_to_string(&o.out).unwrap();
    assert_eq!(text.lines().next().unwrap(), "time [s],a_tank [m/s2],u [m],v [m/s],base_shear [N]");
}

#[test]
fn a_column_that_is_not_an_input_is_refused() {
    let dir = scratch("single-bad");
    let o = options(dir.path(), "time,a_x\n0,1\n", &[]);
    let e = run_fmu(&o, false).unwrap_err().to_string();
    assert!(e.contains("column `a_x`") && e.contains("inputs: a_g, F_fluid"), "{e}");
    let o = options(dir.path(), "time\n0\n1\n", &[]);
    let e = run_fmu(&o, false).unwrap_err().to_string();
    assert!(e.contains("--input") && e.contains("time column only") && e.contains("inputs: a_g, F_fluid"), "{e}");
    let o = options(dir.path(), "time,a_g\n0,1\n", &["stiffnes=1"]);
    let e = run_fmu(&o, false).unwrap_err().to_string();
    // The option, not the key of a system file there is none of (it said fmu.slosh_support.parameters.stiffnes).
    assert!(e.contains(": --param stiffnes: ") && e.contains("has no variable `stiffnes`"), "{e}");
    let o = SingleRun { stop: -1.0, ..options(dir.path(), "time,a_g\n0,1\n", &[]) };
    let e = run_fmu(&o, false).unwrap_err().to_string();
    assert!(e.contains(": --stop: -1: must be finite and after start = 0"), "{e}");
    // A table that starts after the start would hold its first row before it, unasked.
    let o = SingleRun { start: 0.0, ..options(dir.path(), "time,a_g\n0.5,1\n1,2\n", &[]) };
    let e = run_fmu(&o, false).unwrap_err().to_string();
    assert!(e.contains("--input: ") && e.contains("starts at t = 0.5 s, after --start 0 s"), "{e}");
    // A column in another unit than its input's (the table's units are read, not dropped).
    let o = options(dir.path(), "time [s],a_g [g],F_fluid [N]\n0,1,0\n", &[]);
    let e = run_fmu(&o, false).unwrap_err().to_string();
    assert!(
        e.contains("--input") && e.contains("`a_g` of") && e.contains("is in g but `slosh_support.a_g` is in m/s2"),
        "{e}"
    );
}

/// A call that returns fmi2Warning says why on stderr, debug logging or not: here the tank FMU's
/// method auto, asked for a tolerance no model reaches, runs its most accurate SPH and warns.
#[test]
fn an_fmu_warning_reaches_stderr() {
    let dir = scratch("warning");
    let out = dir.path().join("out.csv");
    let tank = fmus().tank.to_str().unwrap().to_string();
    let params = ["method=auto", "auto.tolerance=0.01", "auto.expected_amplitude=0.5"];
    let mut args = vec!["cosim", &tank, "--stop", "0.02", "--step", "0.01", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(params.iter().flat_map(|p| ["--param", p]));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_slosh")).args(&args).output().unwrap();
    let said = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{said}");
    assert!(said.contains("[logStatusWarning] fmi2ExitInitializationMode") && said.contains("nx = 120"), "{said}");
    assert_eq!(read_csv(&out).1.len(), 3, "the run went on: t = 0, 0.01, 0.02");
}
