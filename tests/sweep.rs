//! `slosh sweep` end to end, on the linear method (fast): resuming after an interruption or a
//! damaged case file gives the uninterrupted summary; a bad record or a failing solver fails only its
//! own cases, each reported, and the sweep exits with 3; a matrix without cases is bad input; the
//! design-code columns are of the part of the record a case simulated.

use slosh::sweep::figures::{Extremes, HYSTERESIS, dominant_wave_amplitude};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("slosh-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn records() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("records")
}

/// A sweep of 2 records × 2 fills, linear, 4 s each, written into `dir`; `extra` adds records.
fn sweep_file(dir: &Path, extra: &str) -> PathBuf {
    let r = records();
    let text = format!(
        r#"output = "out"
[scene]
wall_points = 16
linear = {{ modes = 8 }}
[records]
KOBE = {{ path = "{}" }}
NORTHR = {{ path = "{}", scales = [0.5] }}
{extra}
[methods]
linear = {{ method = "linear" }}
[[matrix]]
fills = [1.5, 2.7]
duration = 4.0
"#,
        r.join("KOBE_SHI000.csv").display(),
        r.join("NORTHR_RRS228.csv").display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn slosh(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_slosh")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The summary as rows of column → cell, without the columns that differ between runs.
fn summary(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records()
        .map(|row| {
            header
                .iter()
                .zip(row.unwrap().iter())
                .filter(|(h, _)| !["wall_time_s", "reused"].contains(&h.as_str()))
                .map(|(h, v)| (h.clone(), v.to_owned()))
                .collect()
        })
        .collect()
}

fn case_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv") && !p.to_string_lossy().ends_with("_summary.csv"))
        .collect();
    files.sort();
    files
}

#[test]
fn an_interrupted_and_damaged_sweep_resumes_to_the_same_summary() {
    let whole = workdir("whole");
    let file = sweep_file(&whole, "");
    slosh(&["sweep", file.to_str().unwrap(), "--quiet"]);
    let expected = summary(&whole.join("out/sweep_summary.csv"));
    assert_eq!(expected.len(), 4);
    assert!(expected.iter().all(|r| r["status"] == "ok"), "{expected:?}");
    let amplitude: f64 = expected[0]["dominant_amplitude_left_m"].parse().unwrap();
    assert!(amplitude > 0.0 && amplitude < 0.5, "{amplitude}");

    // Interrupted after 2 of the 4 cases, one of them then truncated and another file deleted.
    let dir = workdir("resumed");
    let file = sweep_file(&dir, "");
    slosh(&["sweep", file.to_str().unwrap(), "--quiet", "--max-cases", "2", "--jobs", "1"]);
    let partial = summary(&dir.join("out/sweep_summary.csv"));
    assert_eq!(partial.iter().filter(|r| r["status"] == "not run").count(), 2);
    let files = case_files(&dir);
    assert_eq!(files.len(), 2);
    let text = std::fs::read_to_string(&files[0]).unwrap();
    std::fs::write(&files[0], &text[..text.len() / 2]).unwrap();
    slosh(&["sweep", file.to_str().unwrap(), "--quiet", "--max-cases", "0"]);
    let damaged = summary(&dir.join("out/sweep_summary.csv"));
    assert_eq!(damaged.iter().filter(|r| r["status"] == "ok").count(), 1, "the truncated file is not used");

    slosh(&["sweep", file.to_str().unwrap(), "--quiet"]);
    let resumed = summary(&dir.join("out/sweep_summary.csv"));
    assert_eq!(resumed, expected);
    let mut r = csv::Reader::from_path(dir.join("out/sweep_summary.csv")).unwrap();
    let reused = r.records().filter(|row| &row.as_ref().unwrap()[28] == "1").count();
    assert_eq!(reused, 1, "only the intact file of the first run is reused");
    for d in [whole, dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Off a terminal a sweep reports its progress in lines of cases done (here one per case: each is a
/// quarter of the sweep), and none with --quiet.
#[test]
fn a_sweep_reports_its_progress_in_lines() {
    let dir = workdir("progress");
    let file = sweep_file(&dir, "");
    let out = slosh(&["sweep", file.to_str().unwrap(), "--jobs", "1"]);
    let said = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = said.lines().collect();
    assert_eq!(lines.len(), 3, "{said}");
    for (k, line) in lines.iter().enumerate() {
        assert!(line.starts_with(&format!("{} / 4 cases ({} %), ETA ", k + 1, 25 * (k + 1))), "{line}");
    }
    let quiet = slosh(&["sweep", file.to_str().unwrap(), "--quiet"]);
    assert!(quiet.stderr.is_empty(), "{}", String::from_utf8_lossy(&quiet.stderr));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_missing_or_corrupt_record_fails_only_its_own_cases() {
    let dir = workdir("records");
    std::fs::write(dir.join("bad.csv"), "time_s,accel_g\n0,0.1\n0.01,zero\n").unwrap();
    let extra = format!(
        "GONE = {{ path = \"{}\" }}\nBAD = {{ path = \"{}\" }}",
        dir.join("no-such.csv").display(),
        dir.join("bad.csv").display()
    );
    let file = sweep_file(&dir, &extra);
    let out =
        Command::new(env!("CARGO_BIN_EXE_slosh")).args(["sweep", file.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "some cases failed");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.stdout.is_empty(), "--quiet prints no closing line");
    let reported: Vec<&str> = stderr.lines().filter(|l| l.starts_with("failed ")).collect();
    assert_eq!(reported.len(), 4, "{stderr}");
    for r in &reported {
        assert!(
            r.starts_with("failed GONE_") && r.contains("no-such.csv")
                || r.starts_with("failed BAD_") && r.contains("'zero'"),
            "{r}"
        );
    }
    assert!(
        stderr.contains("error: 4 of 8 cases failed; the summary") && stderr.contains("sweep_summary.csv"),
        "{stderr}"
    );
    let rows = summary(&dir.join("out/sweep_summary.csv"));
    assert_eq!(rows.len(), 8);
    for row in &rows {
        match row["record"].as_str() {
            "KOBE" | "NORTHR" => assert_eq!(row["status"], "ok", "{row:?}"),
            "GONE" => {
                assert_eq!(row["status"], "failed");
                assert!(row["error"].contains("no-such.csv") && row["error"].contains("cannot read"), "{row:?}");
            }
            "BAD" => {
                assert_eq!(row["status"], "failed");
                assert!(row["error"].contains("bad.csv: line 3") && row["error"].contains("'zero'"), "{row:?}");
            }
            other => panic!("unexpected record {other}"),
        }
    }
    assert_eq!(case_files(&dir).len(), 4, "only the good records' cases wrote files");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_failing_solver_fails_its_case_with_exit_code_3_and_keeps_its_partial_file() {
    // The seed scheme at CFL 2 blows up within 0.1 s at nx = 20; the linear case beside it runs.
    let dir = workdir("solver");
    let text = format!(
        r#"output = "out"
[records]
KOBE = {{ path = "{}" }}
[methods]
linear = {{ method = "linear" }}
seed = {{ method = "seed", nx = [20], scene = {{ sph = {{ time_step = "adaptive", cfl = 2 }} }} }}
[[matrix]]
fills = [2.0]
duration = 1.0
"#,
        records().join("KOBE_SHI000.csv").display()
    );
    let file = dir.join("sweep.toml");
    std::fs::write(&file, text).unwrap();
    for quiet in [false, true] {
        let mut args = vec!["sweep", file.to_str().unwrap()];
        args.extend(quiet.then_some("-q"));
        let out = Command::new(env!("CARGO_BIN_EXE_slosh")).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(3), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let reported: Vec<&str> = stderr.lines().filter(|l| l.starts_with("failed ")).collect();
        assert_eq!(reported.len(), 1, "{args:?}: {stderr}");
        assert!(reported[0].starts_with("failed KOBE_x1_H2_seed_nx20_t1-"), "{}", reported[0]);
        assert!(reported[0].contains(": solver failed at t = "), "{}", reported[0]);
        assert!(stderr.contains("error: 1 of 2 cases failed"), "{stderr}");
        let rows = summary(&dir.join("out/sweep_summary.csv"));
        let status: Vec<(&str, &str)> = rows.iter().map(|r| (r["method"].as_str(), r["status"].as_str())).collect();
        assert_eq!(status, [("linear", "ok"), ("seed", "failed")]);
        assert!(rows[1]["error"].starts_with("solver failed at t = "), "{:?}", rows[1]);
        let key = &rows[1]["case"];
        let partial = std::fs::read_to_string(dir.join(format!("out/{key}.partial.csv"))).unwrap();
        assert!(
            partial.lines().last().unwrap().starts_with("# partial: rows to t = "),
            "the rows up to the failure are kept, marked"
        );
        assert!(!dir.join(format!("out/{key}.csv")).exists());
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_sweep_without_cases_is_bad_input_naming_the_empty_table() {
    let dir = workdir("no-cases");
    let file = sweep_file(&dir, "");
    let text = std::fs::read_to_string(&file).unwrap();
    let records = text.find("[records]").unwrap()..text.find("[methods]").unwrap();
    let methods = text.find("[methods]").unwrap()..text.find("[[matrix]]").unwrap();
    for (table, empty) in [
        ("records", text.replace(&text[records], "[records]\n")),
        ("methods", text.replace(&text[methods], "[methods]\n")),
    ] {
        std::fs::write(&file, empty).unwrap();
        let out =
            Command::new(env!("CARGO_BIN_EXE_slosh")).args(["sweep", file.to_str().unwrap(), "-q"]).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{table}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(&format!("sweep.toml: {table} = {{}}: name at least one")), "{e}");
        assert!(!dir.join("out").exists(), "nothing is run or written");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_design_columns_are_of_the_part_of_the_record_a_case_simulated() {
    // KOBE's first 4 s as a record of its own: its cases (4 s, the whole of it) and KOBE's (cut at
    // 4 s) are driven by the same motion, so their spectra and code heights agree. The first 4 s
    // are almost still (S_a(T₁) ≈ 9e-5 g); the whole 41 s of KOBE gives 0.24–0.28 g at these fills.
    let dir = workdir("design");
    let kobe: Vec<&str> = include_str!("../records/KOBE_SHI000.csv").lines().collect();
    assert_eq!(kobe[401].split(',').next(), Some("4.0000"));
    std::fs::write(dir.join("kobe4.csv"), kobe[..=401].join("\n")).unwrap();
    let extra = format!("KOBE4 = {{ path = \"{}\" }}", dir.join("kobe4.csv").display());
    let file = sweep_file(&dir, &extra);
    slosh(&["sweep", file.to_str().unwrap(), "--quiet"]);
    let rows = summary(&dir.join("out/sweep_summary.csv"));
    let cell = |record: &str, fill: &str, column: &str| -> f64 {
        let row = rows.iter().find(|r| r["record"] == record && r["fill_m"] == fill).unwrap();
        assert_eq!(row["duration_s"], "4");
        row[column].parse().unwrap()
    };
    for fill in ["1.5", "2.7"] {
        let sa = cell("KOBE", fill, "sa_t1_g");
        assert!(sa > 0.0 && sa < 1e-3, "H = {fill}: S_a(T1) of KOBE's first 4 s is {sa} g");
        for column in ["sa_t1_g", "d_housner_m", "d_aci_m"] {
            let (cut, own) = (cell("KOBE", fill, column), cell("KOBE4", fill, column));
            assert!((cut / own - 1.0).abs() < 1e-9, "H = {fill}, {column}: {cut} vs {own}");
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn dominant_wave_amplitude_of_synthetic_signals() {
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
    // A sine of 0.25 m: 0.25; crests 0.3 over troughs −0.1: 0.2.
    let sine: Vec<f64> = t.iter().map(|t| 0.25 * (std::f64::consts::TAU * t / 1.97).sin()).collect();
    assert!((dominant_wave_amplitude(&sine, 0.0) - 0.25).abs() < 1e-4);
    let skew: Vec<f64> = sine.iter().map(|&y| if y > 0.0 { 1.2 * y } else { 0.4 * y }).collect();
    assert!((dominant_wave_amplitude(&skew, 0.0) - 0.2).abs() < 1e-4);
    // Sample-to-sample jitter of ±2 mm (as SPH surface detection has), sampled at 1 kHz, where the
    // sine moves 0.8 mm per sample: the jitter makes extra crossings at every zero crossing, which
    // split the half-waves unless the hysteresis band (2 % of max |η| = 5 mm) covers it.
    let fine: Vec<f64> = (0..20_000)
        .map(|k| {
            0.25 * (std::f64::consts::TAU * k as f64 * 0.001 / 1.97).sin() + if k % 2 == 0 { 0.002 } else { -0.002 }
        })
        .collect();
    assert!(dominant_wave_amplitude(&fine, 0.0) < 0.2);
    let band = HYSTERESIS * Extremes::of(&fine).abs_max();
    assert!((dominant_wave_amplitude(&fine, band) - 0.252).abs() < 0.001);
}

#[test]
fn a_bad_sweep_file_is_bad_input_naming_the_field() {
    let dir = workdir("bad-file");
    let file = sweep_file(&dir, "");
    let text = std::fs::read_to_string(&file).unwrap().replace("fills = [1.5, 2.7]", "fills = [1.5, 3.2]");
    std::fs::write(&file, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_slosh")).args(["sweep", file.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("sweep.toml") && e.contains("methods.linear") && e.contains("fill_height = 3.2"), "{e}");
    assert!(!dir.join("out").exists(), "nothing is run or written");
    std::fs::remove_dir_all(dir).unwrap();
}

/// An output interval that gives more rows than `slosh run` allows fails its cases with the run's
/// message (the sweep had no such limit, and aborted on allocating 10¹³ output times).
#[test]
fn too_many_output_rows_fail_the_cases_naming_the_interval() {
    let dir = workdir("rows");
    let file = sweep_file(&dir, "");
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("output = \"out\"", "output = \"out\"\noutput_interval = 1e-13");
    std::fs::write(&file, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_slosh")).args(["sweep", file.to_str().unwrap(), "-q"]).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let reported: Vec<&str> = stderr.lines().filter(|l| l.starts_with("failed ")).collect();
    assert_eq!(reported.len(), 4, "{stderr}");
    assert!(
        reported
            .iter()
            .all(|l| l.ends_with(": output_interval = 1e-13: gives 4.000e13 rows over 4 s; at most 1e8 are allowed")),
        "{stderr}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
