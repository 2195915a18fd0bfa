//! `slosh bench`: benchmarks. `speed` (the default): steps/s and pair interactions/s of the SPH
//! solver (see slosh::bench); `accuracy`: error against known answers and cost for every method
//! (see slosh::accuracy); `stability`: the CFL × resolution stability map (slosh::accuracy::stability).

use super::Failure;
use slosh::Scene;
use slosh::scene::Method;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    #[command(subcommand)]
    command: Option<BenchCommand>,
    /// The speed benchmark's options, for `slosh bench` without a subcommand
    #[command(flatten)]
    speed: SpeedArgs,
}

#[derive(clap::Subcommand, Debug)]
enum BenchCommand {
    /// Time the SPH solver: steps/s, pair interactions/s per core, real-time factor, 1 vs 2 threads (default)
    Speed(SpeedArgs),
    /// Error against known answers and CPU time, for every method, resolution and Δt policy (about 3 CPU hours; --replot redraws from the CSV)
    Accuracy(AccuracyArgs),
    /// Stability map of the SPH schemes over CFL number × resolution, a long run and a violent case (minutes)
    Stability(StabilityArgs),
    /// The nonlinear model against its known answers, its convergence, where it stops, its cost
    Nonlinear(NonlinearArgs),
}

#[derive(clap::Args, Debug)]
struct NonlinearArgs {
    /// Only the fast sections (small waves, standing waves): seconds
    #[arg(long)]
    quick: bool,
    /// Where to write the figures (CSV)
    #[arg(long, default_value = "out/nonlinear.csv")]
    csv: PathBuf,
    /// Where to write the validity map (SVG)
    #[arg(long, default_value = "out/nonlinear.svg")]
    svg: PathBuf,
}

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
struct SpeedArgs {
    /// SPH scheme to time
    #[arg(long, default_value = "seed", value_parser = sph_method())]
    method: Method,
    /// SPH particles along the tank length
    #[arg(long, default_value_t = 60)]
    nx: usize,
    /// Still-water depth H [m]
    #[arg(long, default_value_t = 2.0)]
    fill: f64,
    /// Simulated time of each timed run [s] [default: 2, or the record's length with --record]
    #[arg(long)]
    duration: Option<f64>,
    /// Time a ground-motion record (e.g. records/KOBE_SHI000.csv) instead of a 0.5 m/s², 0.5 Hz sine
    #[arg(long)]
    record: Option<PathBuf>,
    /// Time only this time-step policy [default: fixed and adaptive]
    #[arg(long)]
    time_step: Option<slosh::scene::TimeStepPolicy>,
    /// CFL number of the adaptive time step [default: the method's working CFL, seed 0.3, delta 1.5]
    #[arg(long)]
    cfl: Option<f64>,
    /// Where to write the figures as JSON
    #[arg(long, default_value = "out/bench-speed.json")]
    json: PathBuf,
}

#[derive(clap::Args, Debug)]
struct AccuracyArgs {
    /// A small subset (every method once at nx = 20, short runs): seconds instead of minutes
    #[arg(long)]
    quick: bool,
    /// Run only this case, and merge its figures into the existing CSV (replacing that case's rows)
    #[arg(long, conflicts_with = "replot")]
    only: Option<slosh::accuracy::CaseKind>,
    /// Run only this method's configurations, and merge their figures into the existing CSV
    /// (replacing the same runs' rows, keeping the others)
    #[arg(long, conflicts_with = "replot")]
    method: Option<Method>,
    /// The record case's reference from the results of `slosh run` of the reference configuration
    /// (delta nx = 240 at its defaults, the whole record) instead of running it (an hour of CPU)
    #[arg(long, conflicts_with = "replot")]
    reference: Option<PathBuf>,
    /// Run nothing: read the figures from the CSV, print the table and redraw the chart
    #[arg(long)]
    replot: bool,
    /// Ground-motion record of the record case
    #[arg(long, default_value = "records/KOBE_SHI000.csv")]
    record: PathBuf,
    /// Where to write the figures (CSV)
    #[arg(long, default_value = "out/accuracy.csv")]
    csv: PathBuf,
    /// Where to write the chart (SVG)
    #[arg(long, default_value = "out/accuracy.svg")]
    svg: PathBuf,
}

#[derive(clap::Args, Debug)]
struct StabilityArgs {
    /// A small subset (two CFL numbers at nx = 20, short runs)
    #[arg(long)]
    quick: bool,
    /// Ground-motion record of the violent case (scaled by 1.5, 95 % fill)
    #[arg(long, default_value = "records/NORTHR_RRS228.csv")]
    record: PathBuf,
    /// Where to write the figures (CSV)
    #[arg(long, default_value = "out/stability.csv")]
    csv: PathBuf,
    /// Where to write the map (SVG)
    #[arg(long, default_value = "out/stability.svg")]
    svg: PathBuf,
}

/// The methods the speed benchmark times, the SPH schemes, with their help texts.
fn sph_method() -> impl clap::builder::TypedValueParser<Value = Method> {
    use clap::{ValueEnum, builder::TypedValueParser};
    let schemes = Method::value_variants().iter().filter(|m| m.is_sph()).filter_map(|m| m.to_possible_value());
    clap::builder::PossibleValuesParser::new(schemes)
        .map(|name| Method::from_str(&name, false).expect("a possible value names a method"))
}

pub fn bench(args: &BenchArgs) -> Result<(), Failure> {
    match &args.command {
        None => speed(&args.speed),
        Some(BenchCommand::Speed(a)) => speed(a),
        Some(BenchCommand::Accuracy(a)) => accuracy(a),
        Some(BenchCommand::Stability(a)) => stability(a),
        Some(BenchCommand::Nonlinear(a)) => nonlinear(a),
    }
}

fn nonlinear(args: &NonlinearArgs) -> Result<(), Failure> {
    let records = ["records/KOBE_SHI000.csv", "records/IMPVALL_H-E07230.csv", "records/NORTHR_RRS228.csv"]
        .map(|p| read_record(Path::new(p)))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let rows = slosh::accuracy::nonlinear::run(&records, args.quick, &mut |r| {
        eprintln!("  {} · {}: {:.4e}", r.case, r.figure, r.value)
    })?;
    print!("{}", slosh::accuracy::nonlinear::summary(&rows));
    slosh::accuracy::nonlinear::write_csv(&rows, &args.csv)?;
    slosh::accuracy::nonlinear::map(&rows, &args.svg)?;
    println!("figures → {} · validity map → {}", args.csv.display(), args.svg.display());
    Ok(())
}

fn speed(args: &SpeedArgs) -> Result<(), Failure> {
    use slosh::excitation::Excitation;
    use slosh::scene::TimeStepPolicy;
    let mut scene = Scene { method: args.method, fill_height: args.fill, ..Scene::default() };
    scene.sph.nx = args.nx;
    if let Some(cfl) = args.cfl {
        scene.sph.cfl = Some(cfl);
    }
    scene.validate().map_err(slosh::Error::from)?;
    let excitation = match &args.record {
        Some(path) => Excitation::Record(read_record(path)?),
        None => Excitation::Harmonic { amplitude: 0.5, frequency: 0.5 },
    };
    let duration = args.duration.or(excitation.duration()).unwrap_or(2.0);
    if !(duration > 0.0 && duration <= 600.0) {
        return Err(slosh::Error::Invalid(format!("--duration = {duration}: must be > 0 and ≤ 600 s")).into());
    }
    let policies = match args.time_step {
        Some(p) => vec![p],
        None => vec![TimeStepPolicy::Fixed, TimeStepPolicy::Adaptive],
    };
    let report = slosh::bench::speed(&scene, &excitation, duration, &policies)?;
    print!("{}", report.summary());
    let json = serde_json::to_string_pretty(&report).map_err(|e| slosh::Error::Io(e.to_string()))?;
    slosh::output::atomic::write_file(&args.json, json.as_bytes())?;
    println!("figures → {}", args.json.display());
    Ok(())
}

fn read_record(path: &Path) -> Result<slosh::records::Record, Failure> {
    Ok(slosh::records::read(path, None).map_err(slosh::Error::from)?)
}

fn accuracy(args: &AccuracyArgs) -> Result<(), Failure> {
    use slosh::accuracy::{Plan, chart, run};
    let record = read_record(&args.record)?;
    let mut plan = if args.quick { Plan::quick() } else { Plan::full() };
    if args.replot {
        let measurements = slosh::accuracy::read_csv(&args.csv)?;
        let report = slosh::accuracy::Report {
            machine: slosh::bench::machine(),
            measurements,
            reference: plan.record_reference,
            reference_cpu: 0.0,
            wall: 0.0,
        };
        print!("{}", report.summary());
        chart(&report, &args.svg)?;
        println!("chart → {}", args.svg.display());
        return Ok(());
    }
    if let Some(case) = args.only {
        plan = plan.only(case);
    }
    if let Some(method) = args.method {
        plan = plan.of_method(method);
    }
    plan.record_reference_file = args.reference.clone();
    let mut report = run(&plan, &record, &mut |m| {
        eprintln!("  {:<40} {:<28} cpu {:>7.2} s  {}", m.case.name, m.config.label(), m.cpu, m.outcome)
    })?;
    if args.csv.exists() {
        if args.method.is_some() {
            report = report.merged_by_config_into(slosh::accuracy::read_csv(&args.csv)?);
        } else if args.only.is_some() {
            report = report.merged_into(slosh::accuracy::read_csv(&args.csv)?);
        }
    }
    print!("{}", report.summary());
    report.write_csv(&args.csv)?;
    chart(&report, &args.svg)?;
    println!("figures → {} · chart → {}", args.csv.display(), args.svg.display());
    Ok(())
}

fn stability(args: &StabilityArgs) -> Result<(), Failure> {
    use slosh::accuracy::stability::{Plan, map, run};
    let record = read_record(&args.record)?;
    let plan = if args.quick { Plan::quick() } else { Plan::full() };
    let report = run(&plan, &record, &mut |c| eprintln!("  {}", c.describe()))?;
    print!("{}", report.summary());
    report.write_csv(&args.csv)?;
    map(&report, &args.svg)?;
    println!("figures → {} · map → {}", args.csv.display(), args.svg.display());
    Ok(())
}
