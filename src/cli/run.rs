//! `slosh run`: one tank, one excitation, time histories to CSV (and optionally an SVG plot and VTK
//! particle snapshots).

use super::Failure;
use slosh::Error;
use slosh::bounds::number;
use slosh::excitation::Excitation;
use slosh::model::{Model, Outputs};
use slosh::output::csv::{Header, Naming, ResultsWriter, print_summary, tank_channels};
use slosh::output::plot::{self, Axes, Panel, Series};
use slosh::output::progress::{Progress, real_time_factor};
use slosh::output::vtk::VtkSeries;
use slosh::records::{self, Units};
use slosh::scene::{Method, Scene, StepRule, TimeStepPolicy};
use slosh::stepping::{InputMode, output_times, step_through};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The record `slosh run` uses when no excitation is given, relative to the repository root.
const DEFAULT_RECORD: &str = "records/KOBE_SHI000.csv";
/// Simulated time of harmonic and free-decay runs without `--duration` [s].
const DEFAULT_DURATION: f64 = 10.0;

/// A harmonic base acceleration a_x = amplitude · sin(2π frequency t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// [m/s²]
    amplitude: f64,
    /// [Hz]
    frequency: f64,
}

fn parse_harmonic(text: &str) -> Result<Harmonic, String> {
    let allowed = "expected AMP:FREQ, amplitude [m/s2] and frequency [Hz] > 0, e.g. 0.5:0.8";
    let (amplitude, frequency) = text.split_once(':').ok_or(allowed)?;
    match (amplitude.trim().parse::<f64>(), frequency.trim().parse::<f64>()) {
        (Ok(amplitude), Ok(frequency)) if amplitude.is_finite() && frequency.is_finite() && frequency > 0.0 => {
            Ok(Harmonic { amplitude, frequency })
        }
        _ => Err(allowed.into()),
    }
}

#[derive(clap::Args, Debug)]
// Negative numbers are values, so that their range check names the option (`--fill -1`).
#[command(group = clap::ArgGroup::new("excitation").args(["record", "harmonic", "free_decay"]), allow_negative_numbers = true)]
pub struct RunArgs {
    /// Scene file, TOML or JSON (examples/scene.toml shows its sections); the options below override its values [default: the paper's tank, 3 m × 3 m, H = 2 m]
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Ground-motion record, PEER .AT2 or CSV (time, acceleration) [default: records/KOBE_SHI000.csv]
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    /// Harmonic base acceleration a_x = AMP·sin(2π·FREQ·t) instead of a record
    #[arg(long, value_name = "AMP_m/s2:FREQ_Hz", value_parser = parse_harmonic, allow_hyphen_values = true)]
    harmonic: Option<Harmonic>,
    /// Free decay, no base motion, from the first sloshing mode η = A·cos(πx/L) at rest
    #[arg(long, value_name = "AMPLITUDE_m")]
    free_decay: Option<f64>,
    /// Units of the record's values, for a CSV whose header declares none; a file that declares units must agree
    #[arg(long, conflicts_with_all = ["harmonic", "free_decay"])]
    units: Option<Units>,
    /// Multiplies the base acceleration (record, harmonic) by FACTOR
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0)]
    scale: f64,
    /// Model of the liquid [default: the scene's method, auto]
    #[arg(long)]
    method: Option<Method>,
    /// Relative error allowed to method auto's choice [default: the scene's auto.tolerance, 0.2]
    #[arg(long, value_name = "REL")]
    tolerance: Option<f64>,
    /// Still-water depth H [m]
    #[arg(long, value_name = "H")]
    fill: Option<f64>,
    /// SPH particles along the tank length
    #[arg(long, value_name = "N")]
    nx: Option<usize>,
    /// SPH time-step policy [default: the scene's, auto: the method's own, seed fixed, delta adaptive]
    #[arg(long)]
    time_step: Option<TimeStepPolicy>,
    /// SPH time step [s] of the fixed policy
    #[arg(long, value_name = "S")]
    dt: Option<f64>,
    /// CFL number of the adaptive SPH time step [default: the method's working CFL, seed 0.3, delta 1.5] (seed is stable to 0.5, delta to 2)
    #[arg(long, value_name = "N")]
    cfl: Option<f64>,
    /// x positions [m] of extra elevation probes (replace the scene's)
    #[arg(long = "probe", value_name = "X", num_args = 1..)]
    probes: Vec<f64>,
    /// Simulated time [s] [default: the record's duration; 10 s for --harmonic and --free-decay]
    #[arg(long, value_name = "T")]
    duration: Option<f64>,
    /// Time between output rows [s]
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    output_interval: f64,
    /// How the base acceleration varies within one output interval
    #[arg(long, value_enum, default_value_t = InputMode::Linear)]
    input: InputMode,
    /// Results table (CSV), replaced if it exists [default: out/<record>_H<fill>_<method>[_nx<nx>].csv, named after what ran, never replacing a file: <name>-2.csv … if taken]
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also plot the time histories as SVG
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Write particle snapshots for ParaView (.vtp files and particles.pvd) into DIR (SPH methods only)
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Time between particle snapshots [s], rounded to a whole number of output intervals
    #[arg(long, value_name = "S", default_value_t = 0.1, requires = "vtk")]
    vtk_interval: f64,
    /// Worker threads of the simulation [default: one per core]
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress (a bar on a terminal, a line every 10 % or 30 s elsewhere) and no summary
    #[arg(long, short)]
    quiet: bool,
}

/// What a run is, once the arguments are checked.
struct Plan {
    scene: Scene,
    excitation: Excitation,
    /// Initial first-mode amplitude [m] of a free-decay run.
    free_decay: Option<f64>,
    scale: f64,
    /// Output times t_0 = 0, …, t_n = duration [s].
    times: Vec<f64>,
    /// A snapshot every this many output rows.
    vtk_every: usize,
    /// The results file, and whether it may replace a file of that name (given with `--out`).
    out: (PathBuf, Naming),
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let plan = plan(args)?;
    slosh::interrupt::install().map_err(|e| Error::Io(format!("cannot handle Ctrl-C: {e}")))?;
    match args.threads {
        None => simulate(args, &plan),
        Some(n) => slosh::thread_pool(n)
            .map_err(|e| Error::Invalid(format!("--threads {n}: {e}")))?
            .install(|| simulate(args, &plan)),
    }
}

fn invalid(flag: &str, value: impl std::fmt::Display, allowed: &str) -> Failure {
    Failure::Input(Error::Invalid(format!("{flag} {value}: {allowed}")))
}

/// The options given that the run will not use, and why: a run that silently ignores a setting
/// looks like one that used it.
fn unused_options(args: &RunArgs, scene: &Scene) -> Vec<(&'static str, &'static str)> {
    let sph = [("--nx", args.nx.is_some()), ("--time-step", args.time_step.is_some())];
    let mut unused: Vec<_> = match (scene.method, scene.step_rule()) {
        // Auto sets the resolution and the time step of its own choice.
        (Method::Auto, _) => Vec::new(),
        (Method::Linear, _) => {
            let all = sph.into_iter().chain([("--dt", args.dt.is_some()), ("--cfl", args.cfl.is_some())]);
            all.filter(|o| o.1).map(|o| (o.0, "the linear model has no particles or time step")).collect()
        }
        (_, StepRule::Fixed(_)) if args.cfl.is_some() => {
            vec![("--cfl", "the time step is fixed (--time-step adaptive)")]
        }
        (_, StepRule::Adaptive { .. }) if args.dt.is_some() => {
            vec![("--dt", "the time step is adaptive (--time-step fixed)")]
        }
        _ => Vec::new(),
    };
    if args.free_decay.is_some() && args.scale != 1.0 {
        unused.push(("--scale", "a free decay has no excitation to scale"));
    }
    unused
}

fn plan(args: &RunArgs) -> Result<Plan, Failure> {
    let mut scene = match &args.scene {
        Some(path) => Scene::from_file(path)?,
        None => Scene::default(),
    };
    if let Some(method) = args.method {
        scene.method = method;
    }
    if let Some(fill) = args.fill {
        scene.fill_height = fill;
    }
    if let Some(nx) = args.nx {
        scene.sph.nx = nx;
    }
    if let Some(policy) = args.time_step {
        scene.sph.time_step = policy;
    }
    if let Some(dt) = args.dt {
        scene.sph.dt = dt;
    }
    if let Some(cfl) = args.cfl {
        scene.sph.cfl = Some(cfl);
    }
    if !args.probes.is_empty() {
        scene.probes = args.probes.clone();
    }
    scene.validate().map_err(Error::from)?;
    for (flag, why) in unused_options(args, &scene) {
        eprintln!("warning: {flag} is not used: {why}");
    }

    if args.vtk.is_some() && !scene.method.is_sph() && scene.method != Method::Auto {
        return Err(invalid(
            "--vtk",
            format!("with --method {}", scene.method.name()),
            "particle snapshots need an SPH method (--method delta or seed)",
        ));
    }
    if !args.scale.is_finite() {
        return Err(invalid("--scale", number(args.scale), "must be a finite number"));
    }
    if let Some(n) = args.threads {
        slosh::check_threads(n).map_err(|allowed| invalid("--threads", n, &allowed))?;
    }
    if !(args.output_interval > 0.0 && args.output_interval.is_finite()) {
        return Err(invalid(
            "--output-interval",
            number(args.output_interval),
            "must be a finite number of seconds > 0",
        ));
    }
    if !(args.vtk_interval > 0.0 && args.vtk_interval.is_finite()) {
        return Err(invalid("--vtk-interval", number(args.vtk_interval), "must be a finite number of seconds > 0"));
    }
    if let Some(a) = args.free_decay {
        let limit = scene.fill_height.min(scene.tank.height - scene.fill_height);
        if a.is_nan() || a.abs() >= limit {
            return Err(invalid(
                "--free-decay",
                number(a),
                &format!("|amplitude| must be < {limit} m, so that the surface stays between the bottom and the roof"),
            ));
        }
    }

    let excitation = if let Some(h) = args.harmonic {
        Excitation::Harmonic { amplitude: h.amplitude, frequency: h.frequency }
    } else if args.free_decay.is_some() {
        Excitation::None
    } else {
        let path = match &args.record {
            Some(path) => path.clone(),
            None => default_record()?,
        };
        Excitation::Record(records::read(&path, args.units).map_err(Error::from)?)
    };
    let duration = args.duration.or(excitation.duration()).unwrap_or(DEFAULT_DURATION);
    if !(duration > 0.0 && duration.is_finite()) {
        if args.duration.is_none() {
            // Not a flag the user gave: the record's own length (a PEER file of one sample lasts 0 s).
            return Err(Error::Invalid(format!("the record lasts {} s: give --duration T", number(duration))).into());
        }
        return Err(invalid("--duration", number(duration), "must be a finite number of seconds > 0"));
    }
    let times = output_times(duration, args.output_interval).map_err(|why| match args.duration {
        Some(_) => invalid("--output-interval", number(args.output_interval), &why),
        // Not a flag the user gave: the record's own length (a record with dt = 1e300 s).
        None => Error::Invalid(format!(
            "the record lasts {} s, which at --output-interval {} s {why}: give --duration T",
            number(duration),
            number(args.output_interval)
        ))
        .into(),
    })?;
    if let Some(tol) = args.tolerance {
        if !(tol > 0.0 && tol < 1.0) {
            return Err(invalid("--tolerance", number(tol), "must be a relative error > 0 and < 1"));
        }
        scene.auto.tolerance = tol;
    }
    if scene.method == Method::Auto {
        let a_x = |t: f64| args.scale * excitation.acceleration(t);
        // The amplitude the linear model predicts for this very excitation (or the free-decay start).
        let amplitude = match args.free_decay {
            Some(a) => a.abs(),
            None => slosh::auto::linear_peak(&scene, &a_x, duration)?,
        };
        // Rule 4: where linear theory is not enough, the nonlinear model is run over the excitation
        // (about a second for a 40 s record) to see whether it follows it to its end.
        let nonlinear = (slosh::auto::linear_error(&scene, amplitude) > scene.auto.tolerance)
            .then(|| slosh::auto::nonlinear_run(&scene, args.free_decay, &a_x, duration));
        let (resolved, choice) = slosh::auto::resolve(&scene, amplitude, scene.auto.tolerance, nonlinear.as_ref());
        // The choice is progress (--quiet hides it), unless it could not meet the tolerance.
        if let Some(choice) = choice.filter(|c| !args.quiet || !c.within_tolerance) {
            eprintln!("method auto → {}: {}", resolved.method.name(), choice.reason);
        }
        scene = resolved;
        if args.vtk.is_some() && !scene.method.is_sph() {
            return Err(invalid(
                "--vtk",
                "with --method auto",
                &format!("auto chose the {} model, which has no particles", scene.method.name()),
            ));
        }
    }
    let vtk_every = ((args.vtk_interval / args.output_interval).round() as usize).max(1);
    let out = match &args.out {
        Some(path) => (path.clone(), Naming::Replace),
        None => (Path::new("out").join(format!("{}.csv", run_name(args, &excitation, &scene))), Naming::New),
    };
    let outputs: Vec<(&str, &Path)> =
        [Some(("--out", out.0.as_path())), args.plot.as_deref().map(|p| ("--plot", p))].into_iter().flatten().collect();
    let inputs: Vec<(&str, &Path)> =
        [args.record.as_deref().map(|p| ("--record", p)), args.scene.as_deref().map(|p| ("--scene", p))]
            .into_iter()
            .flatten()
            .collect();
    slosh::output::distinct::check(&outputs, &inputs).map_err(Error::Invalid)?;
    Ok(Plan { scene, excitation, free_decay: args.free_decay, scale: args.scale, times, vtk_every, out })
}

/// The name of a run's results without `--out`: what ran, `<record>[_x<scale>]_H<fill>_<method>[_<resolution>]`
/// (`KOBE_SHI000_H2_delta_nx60`, `…_nonlinear_N128`), the excitation `harmonic<amp>_<freq>Hz` or `free-decay<amplitude>m`
/// without a record.
fn run_name(args: &RunArgs, excitation: &Excitation, scene: &Scene) -> String {
    let mut name = match (excitation, args.harmonic, args.free_decay) {
        (Excitation::Record(r), ..) => r.name.clone(),
        (_, Some(h), _) => format!("harmonic{}_{}Hz", h.amplitude, h.frequency),
        (_, _, Some(a)) => format!("free-decay{a}m"),
        _ => "run".into(),
    };
    if args.scale != 1.0 && args.free_decay.is_none() {
        name.push_str(&format!("_x{}", args.scale));
    }
    name.push_str(&format!("_H{}_{}", scene.fill_height, scene.method.name()));
    if let Some(tag) = scene.resolution_tag() {
        name.push_str(&format!("_{tag}"));
    }
    slosh::output::file_name::cleaned(&name)
}

/// The plot's title, what ran: `KOBE_SHI000 × 0.5 · fill H = 2 m · delta, nx = 60`; a harmonic
/// excitation `harmonic 0.5 m/s² at 0.8 Hz × 1`, a free decay `free decay from 0.05 m`.
fn title(args: &RunArgs, excitation: &Excitation, scene: &Scene) -> String {
    let what = match (excitation, args.harmonic, args.free_decay) {
        (Excitation::Record(r), ..) => format!("{} × {}", r.name, args.scale),
        (_, Some(h), _) => format!("harmonic {} m/s² at {} Hz × {}", h.amplitude, h.frequency, args.scale),
        (_, _, Some(a)) => format!("free decay from {a} m"),
        _ => "no excitation".into(),
    };
    let method = if scene.method.is_sph() {
        format!("{}, nx = {}", scene.method.name(), scene.sph.nx)
    } else {
        scene.method.name().into()
    };
    format!("{what} · fill H = {} m · {method}", scene.fill_height)
}

/// The default record, looked up in the source tree the binary was built from, then in the
/// current directory.
fn default_record() -> Result<PathBuf, Error> {
    let candidates = [Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_RECORD), PathBuf::from(DEFAULT_RECORD)];
    candidates.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        Error::Invalid(format!(
            "the default record {DEFAULT_RECORD} is in neither {} nor the current directory; \
             give --record FILE, --harmonic AMP:FREQ or --free-decay AMPLITUDE",
            env!("CARGO_MANIFEST_DIR")
        ))
    })
}

/// The simulation loop: advance to each output time, write the row; on a solver failure or a stop
/// request keep everything written so far as the partial file, and say so.
fn simulate(args: &RunArgs, plan: &Plan) -> Result<(), Failure> {
    let scene = &plan.scene;
    let mut model = match plan.free_decay {
        Some(a) => Model::with_initial_mode(scene, a)?,
        None => Model::new(scene)?,
    };
    let a_x = |t: f64| plan.scale * plan.excitation.acceleration(t);
    // The snapshot folder first: one that cannot be made stops the run before a results file is begun.
    let mut vtk = match &args.vtk {
        Some(dir) => Some(VtkSeries::create(dir, "particles")?),
        None => None,
    };
    let (out, naming) = &plan.out;
    let mut csv = ResultsWriter::create_named(out, &tank_channels(scene.probes.len()), *naming, Header::Units)?;
    let mut history = Vec::new();
    // When the linear model's surface first left the tank: past it, linear theory says nothing.
    let mut left_the_tank: Option<(f64, &str)> = None;
    let progress = Progress::new(plan.times[plan.times.len() - 1], !args.quiet);
    let record = |model: &Model, k: usize, outputs: &Outputs, a: f64| -> Result<(), Failure> {
        if let (Model::Linear(linear), None) = (model, left_the_tank) {
            left_the_tank = linear.beyond_validity().map(|what| (plan.times[k], what));
        }
        let mut row = outputs.values();
        row.push(a);
        csv.write(plan.times[k], &row)?;
        if let Some(series) = vtk.as_mut().filter(|_| k.is_multiple_of(plan.vtk_every)) {
            snapshot(series, plan.times[k], model)?;
        }
        if args.plot.is_some() {
            history.push((plan.times[k], outputs.clone(), a));
        }
        progress.set(plan.times[k]);
        Ok(())
    };
    let start = Instant::now();
    let stop = step_through(&mut model, &plan.times, args.input, &a_x, record)?;
    progress.finish();
    let wall = start.elapsed().as_secs_f64();

    let (rows, simulated) = (csv.rows(), csv.last_time().unwrap_or(0.0));
    let csv_path = match &stop {
        None => csv.finish()?,
        Some(stop) => csv.keep_partial(&stop.to_string())?,
    };
    let say = |line: String| print_summary(&csv_path, &line);
    if let Some(path) = &args.plot {
        let title = title(args, &plan.excitation, scene);
        plot::plot_with(&title, "time [s]", &panels(&history, scene), Axes::default(), path)?;
    }
    if !args.quiet {
        let (what, taken) = match (&stop, naming) {
            (Some(_), _) => ("partial results, ", String::new()),
            (None, Naming::New) if csv_path != *out => {
                ("", format!(" ({} exists; --out FILE replaces a file)", out.display()))
            }
            _ => ("", String::new()),
        };
        say(format!(
            "{what}{rows} rows, t = 0 … {simulated} s, {} method, {wall:.2} s wall ({:.2}× real time) → {}{taken}",
            scene.method.name(),
            real_time_factor(simulated, wall),
            csv_path.display()
        ));
        if let Some(path) = &args.plot {
            say(format!("plot → {}", path.display()));
        }
        if let Some(series) = &vtk {
            say(format!("{} particle snapshots → {}", series.len(), series.collection_path().display()));
        }
    }
    if let Some((t, what)) = left_the_tank {
        eprintln!(
            "warning: linear theory's surface {what} at t = {t} s: the wave is beyond the linear model, whose \
             results from there on are not the liquid's; --method delta (or auto) models it"
        );
    }
    match stop {
        Some(stop) => Err(Failure::Stopped { stop, until: simulated, partial: csv_path }),
        None => Ok(()),
    }
}

fn model_method(model: &Model) -> &'static str {
    match model {
        Model::Linear(_) => "linear",
        Model::Nonlinear(_) => "nonlinear",
        Model::Sph(sph) => sph.scene().method.name(),
    }
}

fn snapshot(series: &mut VtkSeries, time: f64, model: &Model) -> Result<(), Failure> {
    match model {
        Model::Sph(sph) => {
            series.write(time, &sph.particles())?;
            Ok(())
        }
        Model::Linear(_) | Model::Nonlinear(_) => Err(invalid(
            "--vtk",
            format!("with --method {}", model_method(model)),
            "particle snapshots need an SPH method",
        )),
    }
}

/// The plot of a run: input, elevations, horizontal forces, roof force.
fn panels(history: &[(f64, Outputs, f64)], scene: &Scene) -> Vec<Panel> {
    let series = |label: String, value: &dyn Fn(&Outputs, f64) -> f64| {
        Series::line(label, history.iter().map(|(t, o, a)| (*t, value(o, *a))).collect())
    };
    let mut elevations =
        vec![series("left wall".into(), &|o, _| o.eta_left), series("right wall".into(), &|o, _| o.eta_right)];
    for (i, x) in scene.probes.iter().enumerate() {
        elevations.push(series(format!("probe {} (x = {x} m)", i + 1), &|o, _| o.eta_probes[i]));
    }
    vec![
        Panel {
            title: "Base acceleration".into(),
            y_label: "a_x [m/s²]".into(),
            series: vec![series("a_x".into(), &|_, a| a)],
        },
        Panel { title: "Free-surface elevation".into(), y_label: "η [m]".into(), series: elevations },
        Panel {
            title: "Horizontal liquid force on the tank".into(),
            y_label: "F_x [N]".into(),
            series: vec![
                series("left wall".into(), &|o, _| o.force_left),
                series("right wall".into(), &|o, _| o.force_right),
                series("net".into(), &|o, _| o.force_net_x),
            ],
        },
        Panel {
            title: "Liquid force on the roof".into(),
            y_label: "F_y [N]".into(),
            series: vec![series("roof".into(), &|o, _| o.force_roof)],
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_argument() {
        assert_eq!(parse_harmonic("0.5:0.8"), Ok(Harmonic { amplitude: 0.5, frequency: 0.8 }));
        assert_eq!(parse_harmonic("-2:1e-1"), Ok(Harmonic { amplitude: -2.0, frequency: 0.1 }));
        for bad in ["0.5", "0.5:0", "a:1", "1:-1", "inf:1"] {
            assert!(parse_harmonic(bad).unwrap_err().contains("AMP:FREQ"), "{bad}");
        }
    }
}
