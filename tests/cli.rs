//! The `slosh` binary end to end: argument errors, exit codes and the files a run writes.

mod common_cli;
mod common_cosim;

use common_cli::{slosh, stderr, workdir};
use std::path::Path;
use std::process::Command;

/// Runs a command that must fail with exit code 1, and returns its error text.
fn bad_input(name: &str, args: &[&str]) -> String {
    let dir = workdir(name);
    let out = slosh(&dir, args);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
    assert!(!dir.join("out").exists(), "{args:?}: a rejected run writes nothing");
    std::fs::remove_dir_all(dir).unwrap();
    stderr(&out)
}

/// The header and the rows of a results file.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_owned).collect();
    // A partial file's last line says so: `# partial: …`.
    let rows =
        lines.filter(|l| !l.starts_with('#')).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn unknown_method_lists_the_known_ones() {
    let e = bad_input("method", &["run", "--method", "vof", "--harmonic", "1:1"]);
    assert!(e.contains("'vof'") && e.contains("linear") && e.contains("seed"), "{e}");
}

#[test]
fn fill_at_the_roof_names_the_field_and_the_limit() {
    let e = bad_input("fill", &["run", "--method", "linear", "--harmonic", "1:1", "--fill", "3"]);
    assert!(e.contains("fill_height = 3") && e.contains("< tank.height = 3"), "{e}");
}

#[test]
fn missing_record_names_the_file() {
    let e = bad_input("record", &["run", "--method", "linear", "--record", "no/such/RSN999.AT2"]);
    assert!(e.contains("no/such/RSN999.AT2"), "{e}");
}

#[test]
fn vtk_needs_an_sph_method() {
    let e = bad_input("vtk", &["run", "--method", "linear", "--harmonic", "1:1", "--vtk", "snapshots"]);
    assert!(e.contains("--vtk") && e.contains("SPH"), "{e}");
}

#[test]
fn malformed_values_are_explained() {
    let e = bad_input("harmonic-format", &["run", "--harmonic", "0.5"]);
    assert!(e.contains("AMP:FREQ"), "{e}");
    let e = bad_input("exclusive", &["run", "--harmonic", "1:1", "--free-decay", "0.1"]);
    assert!(e.contains("cannot be used with"), "{e}");
    let e = bad_input("decay", &["run", "--method", "linear", "--free-decay", "1.5"]);
    assert!(e.contains("--free-decay 1.5") && e.contains("< 1 m"), "{e}");
    let e = bad_input("interval", &["run", "--method", "linear", "--harmonic", "1:1", "--output-interval", "0"]);
    assert!(e.contains("--output-interval 0"), "{e}");
    let e = bad_input("rows", &["run", "--method", "linear", "--harmonic", "1:1", "--output-interval", "1e-9"]);
    assert!(e.contains("1.000e10 rows over 10 s"), "{e}");
    let e = bad_input("threads", &["run", "--method", "linear", "--harmonic", "1:1", "--threads", "0"]);
    assert!(e.contains("--threads 0"), "{e}");
    let e =
        bad_input("cfl", &["run", "--method", "delta", "--harmonic", "1:1", "--time-step", "adaptive", "--cfl", "2.5"]);
    assert!(e.contains("sph.cfl") && e.contains("2.5") && e.contains("≤ 2"), "{e}");
    let e = bad_input("units", &["run", "--harmonic", "1:1", "--units", "g"]);
    assert!(e.contains("cannot be used with '--units"), "{e}");
}

/// The speed benchmark takes an SPH scheme only, and its --help lists only those (it listed every
/// method, then refused all but two).
#[test]
fn the_speed_benchmark_needs_an_sph_scheme() {
    for method in ["linear", "nonlinear", "auto"] {
        let e = bad_input("bench", &["bench", "--method", method, "--duration", "0.05", "--json", "out/b.json"]);
        assert!(e.contains(&format!("invalid value '{method}' for '--method")), "{e}");
        assert!(e.contains("[possible values: seed, delta]"), "{e}");
    }
    let dir = workdir("bench-help");
    let help = String::from_utf8_lossy(&slosh(&dir, &["bench", "--help"]).stdout).into_owned();
    // The values listed under --method, up to its default.
    let method = help.lines().skip_while(|l| !l.contains("--method")).take_while(|l| !l.contains("[default:"));
    let listed: Vec<&str> =
        method.filter_map(|l| l.trim().strip_prefix("- ")).map(|l| l.split(':').next().unwrap()).collect();
    assert_eq!(listed, ["seed", "delta"], "{help}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A record of one sample lasts 0 s: the error says so, rather than naming a `--duration 0` that was
/// never given.
#[test]
fn a_record_of_one_sample_asks_for_a_duration() {
    let dir = workdir("one-sample");
    std::fs::write(dir.join("one.AT2"), "h\nh\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS= 1, DT= .01 SEC\n0.1\n")
        .unwrap();
    let out = slosh(&dir, &["run", "--method", "linear", "--record", "one.AT2"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("the record lasts 0 s: give --duration T"), "{}", stderr(&out));
    let out = slosh(&dir, &["run", "--method", "linear", "--record", "one.AT2", "--duration", "0.05", "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_scene_file_is_reported_with_its_field() {
    let dir = workdir("scene");
    std::fs::write(dir.join("tank.toml"), "method = \"linear\"\n[tank]\nlength = -3.0\n").unwrap();
    let out = slosh(&dir, &["run", "--scene", "tank.toml", "--harmonic", "1:1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("tank.length = -3"), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn harmonic_linear_run_writes_the_table_and_the_plot() {
    let dir = workdir("harmonic");
    let out = slosh(
        &dir,
        &["run", "--method", "linear", "--harmonic", "0.5:0.8", "--duration", "0.505", "--plot", "plot/run.svg", "-q"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty() && out.stderr.is_empty(), "--quiet prints nothing");
    // Named after what ran, without --out.
    let (header, rows) = read_csv(&dir.join("out/harmonic0.5_0.8Hz_H2_linear.csv"));
    assert_eq!(std::fs::read_dir(dir.join("out")).unwrap().count(), 1, "no partial or temporary file");
    let channels = slosh::model::Outputs::channels(0);
    assert_eq!(header.len(), channels.len() + 2);
    assert_eq!(header[0], "time [s]");
    assert_eq!(header[1], "eta_left [m]");
    assert!(header.contains(&"force_net_x [N]".to_string()));
    assert_eq!(header.last().unwrap(), "a_x [m/s2]");
    // t = 0, 0.01, …, 0.50, then 0.505 exactly.
    assert_eq!(rows.len(), 52);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    for (k, row) in rows.iter().enumerate().take(51) {
        assert_eq!(row[0], k as f64 * 0.01);
    }
    assert_eq!(rows[51][0], 0.505);
    // The input column is the excitation at the row's time, to the last bit.
    for row in &rows {
        assert_eq!(row[header.len() - 1], 0.5 * (std::f64::consts::TAU * 0.8 * row[0]).sin());
    }
    // The liquid responds: while the tank accelerates right the liquid pushes it left (the
    // impulsive force, at most the whole liquid mass ρLHW = 6000 kg times a_x).
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (eta, force, a) = (column("eta_left [m]"), column("force_net_x [N]"), header.len() - 1);
    assert!(rows.iter().any(|r| r[eta].abs() > 1e-4), "the surface moves");
    for r in rows.iter().skip(1).take(20) {
        assert!(r[force] * r[a] < 0.0 && r[force].abs() < 6000.0 * r[a].abs(), "t = {}: {r:?}", r[0]);
    }
    let svg = std::fs::read_to_string(dir.join("plot/run.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<clipPath").count(), 4, "input, elevations, horizontal forces, roof");
    assert!(svg.contains(">harmonic 0.5 m/s² at 0.8 Hz × 1 · fill H = 2 m · linear</text>"), "the title says what ran");
    for axis in [">time [s]</text>", ">a_x [m/s²]</text>", ">η [m]</text>", ">F_x [N]</text>", ">F_y [N]</text>"] {
        assert!(svg.contains(axis), "axis label {axis}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Results written to a pipe (as `--out /dev/stdout` under a shell pipeline) arrive whole, the pipe
/// stays a pipe, and the summary goes to stderr, out of the data.
#[test]
fn results_to_a_pipe_keep_the_summary_out_of_them() {
    use std::os::unix::fs::FileTypeExt;
    let dir = workdir("pipe");
    let pipe = dir.join("results");
    assert!(Command::new("mkfifo").arg(&pipe).status().unwrap().success());
    let reader = {
        let pipe = pipe.clone();
        std::thread::spawn(move || std::fs::read_to_string(pipe).unwrap())
    };
    let out =
        slosh(&dir, &["run", "--method", "linear", "--harmonic", "1:1", "--duration", "0.05", "--out", "results"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::metadata(&pipe).unwrap().file_type().is_fifo(), "the pipe was replaced");
    let csv = reader.join().unwrap();
    assert!(csv.starts_with("time [s],") && csv.lines().count() == 7, "{csv}");
    assert!(out.stdout.is_empty() && stderr(&out).contains("6 rows"), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

/// A reader that closes the results pipe early (`… --out /dev/stdout | head -1`) ends `slosh run`
/// and `slosh cosim` quietly and successfully, as a shell pipeline expects, not with an i/o error.
#[test]
fn a_reader_that_closes_the_results_pipe_ends_the_command_quietly() {
    use std::io::BufRead;
    let dir = workdir("closed-pipe");
    let support = common_cosim::fmus().support.to_str().unwrap().to_string();
    for args in [
        vec!["run", "--method", "linear", "--harmonic", "1:1", "--duration", "100", "--out", "/dev/stdout"],
        vec!["cosim", &support, "--stop", "1000", "--step", "0.01", "--quiet", "--out", "/dev/stdout"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_slosh"))
            .args(&args)
            .current_dir(&dir)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
        // slosh run writes units in its header, the master the plain names.
        assert!(first.starts_with("time [s],") || first.starts_with("\"time\","), "{args:?}: {first}");
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success() && !stderr(&out).contains("error"),
            "{args:?}: {:?}: {}",
            out.status,
            stderr(&out)
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn scale_multiplies_the_input() {
    let dir = workdir("scale");
    let out = slosh(&dir, &["run", "--method", "linear", "--harmonic", "2:1", "--duration", "0.1", "--scale", "-0.5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("11 rows") && summary.contains("out/harmonic2_1Hz_x-0.5_H2_linear.csv"), "{summary}");
    let (_, rows) = read_csv(&dir.join("out/harmonic2_1Hz_x-0.5_H2_linear.csv"));
    for row in &rows {
        assert_eq!(*row.last().unwrap(), -0.5 * (2.0 * (std::f64::consts::TAU * row[0]).sin()));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// With stderr not a terminal (a log, CI) a run reports its progress in lines, one per tenth of the
/// run: simulated time, speed and ETA; --quiet silences them. (A long run printed nothing until it ended.)
#[test]
fn progress_off_a_terminal_is_a_line_every_tenth() {
    let dir = workdir("progress");
    let args = ["run", "--method", "linear", "--harmonic", "0.5:0.8", "--duration", "10"];
    let out = slosh(&dir, &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let said = stderr(&out);
    let lines: Vec<&str> = said.lines().collect();
    assert_eq!(lines.len(), 9, "{said}");
    for (k, line) in lines.iter().enumerate() {
        let start = format!("t = {}.00 / 10.00 s ({}0 %), ", k + 1, k + 1);
        assert!(line.starts_with(&start) && line.contains("× real time, ETA "), "{line}");
    }
    assert!(String::from_utf8_lossy(&out.stdout).contains("1001 rows"), "the summary follows on stdout");
    let quiet = slosh(&dir, &[&args[..], &["--quiet"]].concat());
    assert!(quiet.status.success() && quiet.stderr.is_empty(), "{}", stderr(&quiet));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn default_excitation_is_the_kobe_record() {
    let dir = workdir("default-record");
    let out = slosh(&dir, &["run", "--method", "linear", "--duration", "0.2", "--units", "g", "-q"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let record =
        slosh::records::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("records/KOBE_SHI000.csv"), None).unwrap();
    let (_, rows) = read_csv(&dir.join("out/KOBE_SHI000_H2_linear.csv"));
    assert_eq!(rows.len(), 21);
    for row in &rows {
        assert_eq!(*row.last().unwrap(), record.at(row[0]));
    }
    assert!(rows.iter().any(|r| *r.last().unwrap() != 0.0));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn flags_override_the_scene_file() {
    let dir = workdir("override");
    std::fs::write(dir.join("tank.json"), r#"{"method": "linear", "fill_height": 1.5, "probes": [1.0]}"#).unwrap();
    let args = ["run", "--scene", "tank.json", "--harmonic", "0.1:0.5", "--duration", "0.02", "-q"];
    let out = slosh(&dir, &[&args[..], &["--fill", "1", "--probe", "0.5", "2.5", "--out", "o.csv"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = read_csv(&dir.join("o.csv"));
    assert_eq!(&header[3..5], ["eta_probe1 [m]", "eta_probe2 [m]"]);
    assert_eq!(header[5], "force_left [N]");
    // At rest the right wall carries ρgH²W/2 for the fill of the flag, H = 1 m (not 1.5 m).
    let right = header.iter().position(|h| h == "force_right [N]").unwrap();
    assert!((rows[0][right] - 4905.0).abs() < 0.01 * 4905.0, "{}", rows[0][right]);
    std::fs::remove_dir_all(dir).unwrap();
}

/// The tiny SPH case of the brief.
const TINY_SPH: [&str; 10] =
    ["run", "--method", "seed", "--nx", "12", "--fill", "1", "--duration", "0.05", "--harmonic=1:1"];

#[test]
fn sph_run_writes_particle_snapshots_with_a_collection() {
    let dir = workdir("vtk-sph");
    let out = slosh(&dir, &[&TINY_SPH[..], &["--vtk", "snaps", "--vtk-interval", "0.02", "-q"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let pvd = std::fs::read_to_string(dir.join("snaps/particles.pvd")).unwrap();
    let times: Vec<&str> = pvd.split("timestep=\"").skip(1).map(|s| &s[..s.find('"').unwrap()]).collect();
    assert_eq!(times, ["0", "0.02", "0.04"]);
    let (header, rows) = read_csv(&dir.join("out/harmonic1_1Hz_H1_seed_nx12.csv"));
    let particles = rows[4][header.iter().position(|h| h == "particles [1]").unwrap()];
    let vtp = std::fs::read_to_string(dir.join("snaps/particles_000002.vtp")).unwrap();
    assert!(vtp.contains(&format!("NumberOfPoints=\"{particles}\"")), "{particles} particles");
    for name in ["velocity", "density", "pressure", "mass"] {
        assert!(vtp.contains(&format!("Name=\"{name}\"")), "{name}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn thread_count_does_not_change_the_results() {
    let dir = workdir("threads");
    for n in ["1", "2"] {
        let out = slosh(&dir, &[&TINY_SPH[..], &["--threads", n, "--out", &format!("t{n}.csv"), "-q"]].concat());
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let one = std::fs::read_to_string(dir.join("t1.csv")).unwrap();
    assert_eq!(one.lines().count(), 7);
    assert_eq!(one, std::fs::read_to_string(dir.join("t2.csv")).unwrap());
    std::fs::remove_dir_all(dir).unwrap();
}

/// The δ-SPH pair terms run in AVX2 where the machine has it and in SSE2 elsewhere: bitwise the
/// same results (with artificial viscosity and density diffusion, each a variant of the loop).
#[test]
fn the_vector_width_of_the_pair_loop_does_not_change_the_results() {
    let dir = workdir("avx2");
    let args = ["run", "--method", "delta", "--nx", "30", "--fill", "1", "--duration", "0.5", "--harmonic=2:1", "-q"];
    let scene = "[delta]\nartificial_viscosity = 0.02\n";
    std::fs::write(dir.join("viscous.toml"), scene).unwrap();
    for (name, extra) in [("plain", vec![]), ("viscous", vec!["--scene", "viscous.toml"])] {
        let mut files = Vec::new();
        for avx2 in [true, false] {
            let file = format!("{name}-{avx2}.csv");
            let mut cmd = Command::new(env!("CARGO_BIN_EXE_slosh"));
            cmd.args(args).args(&extra).args(["--out", &file]).current_dir(&dir);
            if !avx2 {
                cmd.env("SLOSH_NO_AVX2", "1");
            }
            let out = cmd.output().unwrap();
            assert!(out.status.success(), "{}", stderr(&out));
            files.push(std::fs::read_to_string(dir.join(&file)).unwrap());
        }
        assert!(files[0].lines().count() > 10);
        assert_eq!(files[0], files[1], "{name}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn solver_failure_exits_2_and_keeps_the_results() {
    let dir = workdir("failure");
    // Δt = 0.01 s is far beyond the acoustic limit of this SPH column: it blows up within 1 s.
    let args = [
        "run",
        "--method",
        "seed",
        "--nx",
        "12",
        "--fill",
        "1",
        "--dt",
        "0.01",
        "--harmonic",
        "20:2",
        "--duration",
        "1",
    ];
    let out = slosh(&dir, &[&args[..], &["--plot", "run.svg", "-q"]].concat());
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let e = stderr(&out);
    assert!(e.contains("solver failed at t = "), "{e}");
    let failed_at: f64 = e.split("at t = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    // Kept as partial, marked so on its last line, and no file under the final name.
    let partial = dir.join("out/harmonic20_2Hz_H1_seed_nx12.partial.csv");
    let text = std::fs::read_to_string(&partial).unwrap();
    let marker = text.lines().last().unwrap();
    assert!(marker.starts_with("# partial: rows to t = ") && marker.contains("solver failed at t = "), "{marker}");
    assert!(e.contains(&format!("are in out/{}", partial.file_name().unwrap().to_string_lossy())), "{e}");
    let (_, rows) = read_csv(&partial);
    assert!(!dir.join("out/harmonic20_2Hz_H1_seed_nx12.csv").exists());
    assert_eq!(rows.last().unwrap()[0], failed_at, "the last row is the last good state");
    assert_eq!(rows.len(), (failed_at / 0.01).round() as usize + 1);
    assert!(dir.join("run.svg").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn free_decay_starts_from_the_first_mode_without_base_motion() {
    let dir = workdir("free-decay");
    let out = slosh(&dir, &["run", "--method", "linear", "--free-decay", "0.05", "--duration", "0.3", "-q"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (header, rows) = read_csv(&dir.join("out/free-decay0.05m_H2_linear.csv"));
    assert_eq!(rows.len(), 31, "--duration overrides the 10 s default");
    // η = a·cos(πx/L): +a at the left wall, −a at the right one.
    assert!((rows[0][1] - 0.05).abs() < 1e-3 && (rows[0][2] + 0.05).abs() < 1e-3, "{:?}", &rows[0][..3]);
    assert!(rows.iter().all(|r| r[header.len() - 1] == 0.0));
    assert!(rows[30][1] < rows[0][1], "the surface falls back");
    std::fs::remove_dir_all(dir).unwrap();
}

/// `--method auto` climbs the ladder: the linear model for a weak excitation, the nonlinear one for
/// a steep wave it follows to the end (a free decay from 0.25 m: predicted linear error 0.34, above
/// the default tolerance 0.2), SPH for a wave at the roof; a tolerance out of every model's reach
/// is a warning that `--quiet` does not hide.
#[test]
fn auto_climbs_the_ladder_linear_nonlinear_sph() {
    let dir = workdir("auto");
    let weak =
        slosh(&dir, &["run", "--method", "auto", "--harmonic", "0.02:0.3", "--duration", "3", "--out", "weak.csv"]);
    assert!(weak.status.success(), "{}", stderr(&weak));
    assert!(stderr(&weak).contains("method auto → linear"), "{}", stderr(&weak));
    let steep =
        slosh(&dir, &["run", "--method", "auto", "--free-decay", "0.25", "--duration", "2", "--out", "steep.csv"]);
    assert!(steep.status.success(), "{}", stderr(&steep));
    assert!(stderr(&steep).contains("method auto → nonlinear"), "{}", stderr(&steep));
    let roof = slosh(
        &dir,
        &["run", "--method", "auto", "--fill", "2.9", "--harmonic", "3:0.5", "--duration", "0.5", "--out", "roof.csv"],
    );
    assert!(roof.status.success(), "{}", stderr(&roof));
    assert!(
        stderr(&roof).contains("method auto → delta") && stderr(&roof).contains("reaches the roof"),
        "{}",
        stderr(&roof)
    );
    let (_, rows) = read_csv(&dir.join("roof.csv"));
    assert!(rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
    let args = ["run", "--method", "auto", "--free-decay", "0.25", "--duration", "0.05", "--quiet"];
    let tight = slosh(&dir, &[&args[..], &["--tolerance", "0.001", "--out", "tight.csv"]].concat());
    assert!(tight.status.success(), "{}", stderr(&tight));
    let said = stderr(&tight);
    assert!(said.contains("method auto → nonlinear") && said.contains("warning"), "{said}");
    let quiet = slosh(&dir, &[&args[..], &["--out", "quiet.csv"]].concat());
    assert!(quiet.status.success() && stderr(&quiet).is_empty(), "{}", stderr(&quiet));
}

/// A negative number after a space is the option's value, checked by its range (clap took `-1` for
/// an unknown flag).
#[test]
fn negative_values_reach_the_range_checks() {
    let e = bad_input("negative-fill", &["run", "--method", "linear", "--harmonic", "1:1", "--fill", "-1"]);
    assert!(e.contains("fill_height = -1: must be > 0"), "{e}");
    let e = bad_input("negative-probe", &["run", "--method", "linear", "--harmonic", "1:1", "--probe", "-0.5"]);
    assert!(e.contains("probes[0] = -0.5"), "{e}");
}

/// A system file sets its own times, parameters and inputs: the one-FMU options are refused, not
/// ignored.
#[test]
fn a_system_file_refuses_the_one_fmu_options() {
    let dir = workdir("cosim-options");
    std::fs::write(dir.join("system.toml"), "stop = 1.0\nstep = 0.1\n").unwrap();
    let out = slosh(&dir, &["cosim", "system.toml", "--stop", "2", "--param", "mass=1", "--out", "o.csv"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("system.toml: --stop, --param apply to running one FMU"), "{}", stderr(&out));
    assert!(!dir.join("o.csv").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

/// Linear theory past the roof says nothing of the liquid: the run says so on stderr.
#[test]
fn linear_theory_past_the_roof_is_warned_of() {
    let dir = workdir("linear-roof");
    let out = slosh(&dir, &["run", "--method", "linear", "--harmonic", "5:0.5", "--duration", "10", "-q"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).starts_with("warning: linear theory's surface reached the roof at t = "), "{}", stderr(&out));
    let out = slosh(&dir, &["run", "--method", "linear", "--harmonic", "0.1:0.5", "--duration", "10", "-q"]);
    assert!(out.status.success() && out.stderr.is_empty(), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

/// The flags replace the scene file's values before anything is checked, and `.TOML` is TOML.
#[test]
fn a_scene_value_a_flag_replaces_need_not_be_valid() {
    let dir = workdir("scene-override");
    std::fs::write(dir.join("TANK.TOML"), "method = \"linear\"\nfill_height = 5.0\n").unwrap();
    let args = ["run", "--scene", "TANK.TOML", "--harmonic", "0.1:0.5", "--duration", "0.02", "-q"];
    let out = slosh(&dir, &[&args[..], &["--fill", "1"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = slosh(&dir, &args);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("fill_height = 5"), "{}", stderr(&out));
    std::fs::remove_dir_all(dir).unwrap();
}

/// Options the run will not use are named on stderr (the run goes on): silently ignored, they look
/// used.
#[test]
fn unused_options_are_warned_of() {
    let dir = workdir("unused");
    let warnings = |args: &[&str]| {
        let out = slosh(&dir, &[&["run", "--duration", "0.02", "-q"][..], args].concat());
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        stderr(&out).lines().map(str::to_owned).collect::<Vec<_>>()
    };
    assert_eq!(
        warnings(&["--method", "linear", "--harmonic", "1:1", "--nx", "30", "--cfl", "1"]),
        [
            "warning: --nx is not used: the linear model has no particles or time step",
            "warning: --cfl is not used: the linear model has no particles or time step"
        ]
    );
    assert_eq!(
        warnings(&["--method", "linear", "--free-decay", "0.01", "--scale", "2"]),
        ["warning: --scale is not used: a free decay has no excitation to scale"]
    );
    let tiny = ["--method", "seed", "--nx", "12", "--fill", "1", "--harmonic", "1:1"];
    assert_eq!(
        warnings(&[&tiny[..], &["--cfl", "0.3"]].concat()),
        ["warning: --cfl is not used: the time step is fixed (--time-step adaptive)"]
    );
    assert!(warnings(&[&tiny[..], &["--time-step", "adaptive", "--cfl", "0.3"]].concat()).is_empty());
    // delta's own time step is adaptive.
    let delta = ["--method", "delta", "--nx", "12", "--fill", "1", "--harmonic", "1:1"];
    assert_eq!(
        warnings(&[&delta[..], &["--dt", "1e-3"]].concat()),
        ["warning: --dt is not used: the time step is adaptive (--time-step fixed)"]
    );
    assert!(warnings(&[&delta[..], &["--cfl", "1"]].concat()).is_empty());
    std::fs::remove_dir_all(dir).unwrap();
}
