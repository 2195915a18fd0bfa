//! Measured accuracy of the tank models against known answers, each run timed in the same process:
//! the figures behind `slosh bench accuracy` (error against cost, per case and method) and
//! `slosh bench stability` (module [`stability`]).
//!
//! Cases, each an error figure against a known answer (see the case modules):
//! - [`free_decay`]: first-mode free decay — period against linear theory, numerical damping ratio;
//! - [`harmonic`]: small harmonic base acceleration below, near and above the first mode — the
//!   steady left-wall amplitude against linear theory's frequency response;
//! - [`record`]: an earthquake record (KOBE/SHI000, all of it) — wall elevation and net force
//!   histories against a reference run (the best scheme at the finest affordable resolution);
//! - [`dam_break`]: collapse of a water column — surge front against Koshizuka & Oka's (1996) MPS
//!   computation of the same ideal problem, and against the experiments of Martin & Moyce (1952)
//!   and Koshizuka & Oka;
//! - [`rest`]: hydrostatic rest — bottom pressure and spurious speeds;
//! - [`standing_wave`]: finite-amplitude standing waves to third order, for the nonlinear model,
//!   whose own benchmark (known answers, convergence, where it stops, cost) is [`nonlinear`].
//!
//! Every run is timed by wall clock and by the CPU time of the one worker thread it runs on (the
//! benchmark runs on a 1-thread pool, so that CPU time is the cost of the run even on a shared,
//! loaded machine, where wall time also counts the waiting).

mod chart;
pub mod dam_break;
mod free_decay;
mod harmonic;
pub mod nonlinear;
mod record;
mod rest;
pub mod stability;
pub mod standing_wave;
mod timing;

use crate::error::SolverError;
use crate::records::Record;
use crate::scene::{Integrator, Method, Scene, TimeStepPolicy};
use std::path::Path;

pub use chart::{chart, pareto_front};
pub use timing::{Timed, simulate};

/// The CFL number of the chart's adaptive runs not given one (`Config::at_cfl`): seed's working CFL,
/// and every SPH scheme's default when the chart's rows were first measured.
pub const CHART_CFL: f64 = 0.3;

/// One way of running a model: the method, and for SPH the resolution and the time-step policy
/// (for the nonlinear model `nx` is its resolution N, `nonlinear.modes`).
/// Every SPH run has the scenes' stiffness k = 200 (the paper's, c0 = √(k g H)): measured in the
/// record case before, k = 40 puts the liquid's acoustic period 4H/c0 ≈ 0.3 s into the record's band
/// and the net force's peak comes out 2.4 times too large.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub method: Method,
    /// Particles along the tank length (SPH), or the nonlinear model's modes N.
    pub nx: usize,
    /// Time-step policy (SPH only): fixed = the paper's Δt = 1.25·10⁻⁴ s; adaptive = `cfl`.
    pub time_step: TimeStepPolicy,
    /// CFL number of the adaptive policy (the scene's `sph.cfl`), [`CHART_CFL`] unless `at_cfl`.
    pub cfl: f64,
    /// Time integration of the delta scheme.
    pub integrator: Integrator,
    /// The delta scheme's h/Δx (the scenes' `delta.smoothing_ratio`, 2 by default).
    pub smoothing_ratio: f64,
}

impl Config {
    pub fn linear() -> Config {
        Config { cfl: 0.0, ..Config::sph(Method::Linear, 0, TimeStepPolicy::Fixed) }
    }

    /// The nonlinear potential-flow model at resolution N = `modes`.
    pub fn nonlinear(modes: usize) -> Config {
        Config { cfl: 0.0, ..Config::sph(Method::Nonlinear, modes, TimeStepPolicy::Fixed) }
    }

    /// An SPH method at CFL [`CHART_CFL`] and the scenes' default integrator.
    pub fn sph(method: Method, nx: usize, time_step: TimeStepPolicy) -> Config {
        let defaults = Scene::default();
        Config {
            method,
            nx,
            time_step,
            cfl: CHART_CFL,
            integrator: defaults.delta.integrator,
            smoothing_ratio: defaults.delta.smoothing_ratio,
        }
    }

    /// The same with the delta scheme's integrator `integrator`.
    pub fn with(self, integrator: Integrator) -> Config {
        Config { integrator, ..self }
    }

    /// The same with the delta scheme's h/Δx at `ratio`.
    pub fn smoothed(self, ratio: f64) -> Config {
        Config { smoothing_ratio: ratio, ..self }
    }

    /// The same with the adaptive time step at CFL number `cfl`.
    pub fn at_cfl(self, cfl: f64) -> Config {
        Config { time_step: TimeStepPolicy::Adaptive, cfl, ..self }
    }

    pub fn is_sph(&self) -> bool {
        self.method.is_sph()
    }

    /// The paper's tank at still-water depth `fill` [m], run this way.
    pub fn scene(&self, fill: f64) -> Scene {
        let mut s = Scene { method: self.method, fill_height: fill, ..Scene::default() };
        if self.is_sph() {
            s.sph.nx = self.nx;
            s.sph.time_step = self.time_step;
            s.sph.cfl = Some(self.cfl);
            s.delta.integrator = self.integrator;
            s.delta.smoothing_ratio = self.smoothing_ratio;
            // The midpoint integrator has no kernel sum to fade the diffusion at the surface with.
            s.delta.surface_diffusion |= self.integrator == Integrator::Midpoint;
        }
        if self.method == Method::Nonlinear {
            s.nonlinear.modes = self.nx;
        }
        s
    }

    /// The method's name: for delta with its h/Δx, `delta-h2` (say), `delta-midpoint-h2` with the
    /// midpoint integrator — always written out, so that the names outlast a change of default.
    pub fn method_label(&self) -> String {
        match (self.method, self.integrator) {
            (Method::Delta, Integrator::Midpoint) => format!("delta-midpoint-h{}", self.smoothing_ratio),
            (Method::Delta, _) => format!("delta-h{}", self.smoothing_ratio),
            (m, _) => m.name().to_string(),
        }
    }

    /// The time-step policy for people: `fixed` or e.g. `cfl=0.3`.
    pub fn step_label(&self) -> String {
        self.scene(2.0).step_rule().label()
    }

    /// `linear`, `nonlinear N=128`, or e.g. `seed nx=30 cfl=0.3`.
    pub fn label(&self) -> String {
        match self.method {
            Method::Linear => "linear".into(),
            Method::Nonlinear => format!("nonlinear N={}", self.nx),
            _ => format!("{} nx={} {}", self.method_label(), self.nx, self.step_label()),
        }
    }

    /// The resolution column of the CSV: nx for SPH, N for the nonlinear model, empty for linear.
    fn resolution(&self) -> String {
        if self.method == Method::Linear { String::new() } else { self.nx.to_string() }
    }
}

/// What a case measures: its name and the meaning of its two figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// E.g. `free decay H=2 m`.
    pub name: String,
    /// The error figure charted against cost (dimensionless, ≥ 0), e.g. `|T/T_linear − 1|`.
    pub error: String,
    /// A second figure of the same run, e.g. the numerical damping ratio.
    pub second: String,
}

/// One case run one way: its figures and its cost.
#[derive(Clone, Debug)]
pub struct Measurement {
    pub case: Case,
    pub config: Config,
    /// The case's error figure (NaN when the run failed).
    pub error: f64,
    /// The case's second figure (NaN when the run failed).
    pub second: f64,
    /// Simulated time [s], wall time [s] and CPU time of the run's thread [s].
    pub simulated: f64,
    pub wall: f64,
    pub cpu: f64,
    /// `ok`, or `failed at t = … s: cause` when the run stopped early.
    pub outcome: String,
}

impl Measurement {
    fn new(case: &Case, config: Config, (error, second): (f64, f64), run: &Timed) -> Measurement {
        let failed = run.failure.is_some();
        Measurement {
            case: case.clone(),
            config,
            error: if failed { f64::NAN } else { error },
            second: if failed { f64::NAN } else { second },
            simulated: run.simulated,
            wall: run.wall,
            cpu: run.cpu,
            outcome: run.failure.as_ref().map_or_else(|| "ok".into(), |e: &SolverError| format!("failed {e}")),
        }
    }

    pub fn is_ok(&self) -> bool {
        self.outcome == "ok"
    }
}

/// Which runs the benchmark makes.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Every case but the dam break and rest runs once per config.
    pub configs: Vec<Config>,
    /// Still-water depths [m] of the free decays, and their length [s] (ten periods and more: see
    /// `free_decay`).
    pub decay_fills: Vec<f64>,
    pub decay_duration: f64,
    /// Forcing frequencies of the harmonic case, as multiples of ω1 (H = 2 m), the forcing's ramp
    /// and the fitted window after it [s].
    pub harmonic_ratios: Vec<f64>,
    pub harmonic_ramp: f64,
    pub harmonic_window: f64,
    /// The part [start, end] [s] of the record that is run, from rest at its start (None: all of it).
    pub record_window: Option<(f64, f64)>,
    /// The run the record case compares against, and runs of the record case only (beyond
    /// `configs`), such as the reference scheme at the next resolution, to show its convergence.
    pub record_reference: Config,
    pub record_extra: Vec<Config>,
    /// Resolutions of the dam break, run for every SPH method and policy of `configs`.
    pub dam_break_nx: Vec<usize>,
    /// Resolution and length [s] of the rest case, run for every method and policy of `configs`.
    pub rest_nx: usize,
    pub rest_duration: f64,
    /// Which of the cases run (all by default; [`Plan::only`] keeps one).
    pub cases: Vec<CaseKind>,
    /// The record case's reference read from a file ([`record::Reference::read`]) instead of run.
    pub record_reference_file: Option<std::path::PathBuf>,
}

/// The cases, for choosing which run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CaseKind {
    Decay,
    Harmonic,
    Record,
    DamBreak,
    Rest,
}

impl Plan {
    /// Linear; seed at nx = 30 (the paper's fixed Δt and CFL 0.3) and 60 (CFL 0.3: seed is stable
    /// only to CFL 0.5); delta (symplectic Euler) at h = 1.5Δx, nx = 30 and 60, CFL 0.3 and 1, and
    /// 1.5 at 60; delta with the midpoint integrator at nx = 60, CFL 1; delta at its default
    /// h = 2Δx, nx = 30 and 60, CFL 1 and its working 1.5; at 2.5Δx, nx = 30 and 60, CFL 1 (the
    /// period error falls with h/Δx: docs/accuracy.md, *Why delta's defaults*). The whole KOBE record is run against
    /// delta at its defaults at nx = 240 (h = 2Δx, CFL 1.5), so that its nx = 30, 60 and 120 runs
    /// show its convergence; delta at nx = 120, h = 1.5Δx (CFL 1) is run beside them, to show that
    /// 1.5Δx approaches it only slowly. (The reference was nx = 120 at h = 2.5Δx, CFL 1, until a
    /// check at nx = 240 put it 16.4 % off in η: docs/accuracy.md, *The record case's reference*.) About 3
    /// CPU hours (AMD EPYC, two benchmark processes side by side; the record case alone 1.8 hours,
    /// its reference ≈ 64 minutes). Seed at nx = 60 with the paper's Δt is run by the paper's study
    /// (`examples/paper_study.toml`). The dam break runs to nx = 240, where delta's front has
    /// converged (nx = 360 moves it ≤ 0.7 %).
    pub fn full() -> Plan {
        use Method::{Delta, Seed};
        use TimeStepPolicy::{Adaptive, Fixed};
        let delta = |nx, h| Config::sph(Delta, nx, Adaptive).smoothed(h);
        let configs = vec![
            Config::linear(),
            Config::sph(Seed, 30, Fixed),
            Config::sph(Seed, 30, Adaptive),
            Config::sph(Seed, 60, Adaptive),
            delta(30, 1.5),
            delta(30, 1.5).at_cfl(1.0),
            delta(60, 1.5),
            delta(60, 1.5).at_cfl(1.0),
            delta(60, 1.5).at_cfl(1.5),
            delta(60, 1.5).at_cfl(1.0).with(Integrator::Midpoint),
            delta(30, 2.0).at_cfl(1.0),
            delta(30, 2.0).at_cfl(1.5),
            delta(60, 2.0).at_cfl(1.0),
            delta(60, 2.0).at_cfl(1.5),
            delta(30, 2.5).at_cfl(1.0),
            delta(60, 2.5).at_cfl(1.0),
            Config::nonlinear(64),
            Config::nonlinear(128),
        ];
        Plan {
            configs,
            decay_fills: vec![2.0, 1.5],
            decay_duration: 20.0,
            harmonic_ratios: vec![0.5, 0.9, 1.3],
            harmonic_ramp: 15.0,
            harmonic_window: 25.0,
            record_window: None,
            record_reference: delta(240, 2.0).at_cfl(1.5),
            record_extra: vec![delta(120, 1.5).at_cfl(1.0), delta(120, 2.0).at_cfl(1.5)],
            dam_break_nx: vec![30, 60, 120, 240],
            rest_nx: 20,
            rest_duration: 20.0,
            cases: vec![CaseKind::Decay, CaseKind::Harmonic, CaseKind::Record, CaseKind::DamBreak, CaseKind::Rest],
            record_reference_file: None,
        }
    }

    /// A few CPU seconds: every method once at nx = 20 (adaptive Δt), one depth, one frequency,
    /// two seconds of the record against delta at nx = 30 — enough to exercise every case.
    pub fn quick() -> Plan {
        use Method::{Delta, Seed};
        use TimeStepPolicy::Adaptive;
        Plan {
            configs: vec![
                Config::linear(),
                Config::sph(Seed, 20, Adaptive),
                Config::sph(Delta, 20, Adaptive),
                Config::nonlinear(32),
            ],
            decay_fills: vec![2.0],
            decay_duration: 3.0,
            harmonic_ratios: vec![0.5],
            harmonic_ramp: 3.0,
            harmonic_window: 5.0,
            record_window: Some((11.0, 13.0)),
            record_reference: Config::sph(Delta, 30, Adaptive),
            record_extra: Vec::new(),
            dam_break_nx: vec![30],
            rest_nx: 20,
            rest_duration: 1.0,
            ..Plan::full()
        }
    }

    /// The same plan with only the configs of `method` (and for the record case none of its extra
    /// runs but theirs): the runs to merge into earlier figures when one method changed.
    pub fn of_method(self, method: Method) -> Plan {
        let keep = |c: &Config| c.method == method;
        Plan {
            configs: self.configs.iter().copied().filter(keep).collect(),
            record_extra: self.record_extra.iter().copied().filter(keep).collect(),
            ..self
        }
    }

    /// The same plan, running only `case`.
    pub fn only(self, case: CaseKind) -> Plan {
        Plan { cases: vec![case], ..self }
    }

    /// The SPH configs at resolution `nx`, one per method and time-step policy, in order.
    fn sph_kinds(&self, nx: usize) -> Vec<Config> {
        let mut kinds: Vec<Config> = Vec::new();
        for c in self.configs.iter().filter(|c| c.is_sph()) {
            let kind = Config { nx, ..*c };
            if !kinds.contains(&kind) {
                kinds.push(kind);
            }
        }
        kinds
    }
}

/// All measurements of a plan, and the reference run of the record case.
#[derive(Clone, Debug)]
pub struct Report {
    pub machine: String,
    pub measurements: Vec<Measurement>,
    /// The record case's reference config and its CPU time [s].
    pub reference: Config,
    pub reference_cpu: f64,
    /// Wall time of the whole benchmark [s].
    pub wall: f64,
}

/// Runs every case of the plan on one worker thread. `record` is the ground motion of the record
/// case (KOBE/SHI000 in `slosh bench accuracy`). `progress` hears of each finished measurement.
pub fn run(
    plan: &Plan,
    record: &Record,
    progress: &mut (dyn FnMut(&Measurement) + Send),
) -> Result<Report, crate::Error> {
    let pool = crate::thread_pool(1)?;
    let start = std::time::Instant::now();
    pool.install(|| {
        let mut measurements = Vec::new();
        let mut keep = |m: Measurement| {
            progress(&m);
            measurements.push(m);
        };
        let runs = |case| plan.cases.contains(&case);
        for &fill in plan.decay_fills.iter().filter(|_| runs(CaseKind::Decay)) {
            for &config in &plan.configs {
                keep(free_decay::measure(config, fill, plan.decay_duration)?);
            }
        }
        for &ratio in plan.harmonic_ratios.iter().filter(|_| runs(CaseKind::Harmonic)) {
            for &config in &plan.configs {
                keep(harmonic::measure(config, ratio, plan.harmonic_ramp, plan.harmonic_window)?);
            }
        }
        let mut reference_cpu = 0.0;
        if runs(CaseKind::Record) {
            let window = plan.record_window.unwrap_or((0.0, record.duration()));
            let reference = match &plan.record_reference_file {
                Some(path) => record::Reference::read(path, window)?,
                None => record::Reference::run(plan.record_reference, record, window)?,
            };
            reference_cpu = reference.cpu;
            for &config in plan.configs.iter().chain(&plan.record_extra) {
                for m in reference.measure(config, record)? {
                    keep(m);
                }
            }
        }
        for &nx in plan.dam_break_nx.iter().filter(|_| runs(CaseKind::DamBreak)) {
            for config in plan.sph_kinds(nx) {
                keep(dam_break::measure(config)?);
            }
        }
        if runs(CaseKind::Rest) {
            // Linear and nonlinear once each (the nonlinear model at its first resolution), SPH at rest_nx.
            let mut rest_configs: Vec<Config> = plan.configs.iter().copied().filter(|c| !c.is_sph()).collect();
            rest_configs.dedup_by_key(|c| c.method);
            rest_configs.extend(plan.sph_kinds(plan.rest_nx));
            for config in rest_configs {
                keep(rest::measure(config, plan.rest_duration)?);
            }
        }
        Ok(Report {
            machine: crate::bench::machine(),
            measurements,
            reference: plan.record_reference,
            reference_cpu,
            wall: start.elapsed().as_secs_f64(),
        })
    })
}

impl Report {
    /// A table for people, one block per case.
    pub fn summary(&self) -> String {
        let mut s = format!("{} · runs on 1 thread; cost = CPU time of the run\n", self.machine);
        let mut cases: Vec<&Case> = Vec::new();
        for m in &self.measurements {
            if !cases.contains(&&m.case) {
                cases.push(&m.case);
            }
        }
        for case in cases {
            s += &format!(
                "\n{}\n  {:<28} {:>12} {:>12} {:>8} {:>8}  outcome\n",
                case.name, "run", case.error, case.second, "cpu [s]", "wall [s]"
            );
            for m in self.measurements.iter().filter(|m| &m.case == case) {
                s += &format!(
                    "  {:<28} {:>12} {:>12} {:>8.2} {:>8.2}  {}\n",
                    m.config.label(),
                    figure(m.error),
                    figure(m.second),
                    m.cpu,
                    m.wall,
                    m.outcome.clone()
                );
            }
        }
        if self.reference_cpu > 0.0 {
            s += &format!("\nrecord reference: {} ({:.1} s CPU)", self.reference.label(), self.reference_cpu);
        }
        if self.wall > 0.0 {
            s += &format!(" · whole benchmark: {:.1} s wall", self.wall);
        }
        s += "\n";
        s
    }

    /// Writes the measurements as CSV, one row per case and run.
    pub fn write_csv(&self, path: &Path) -> Result<(), crate::output::WriteError> {
        let mut rows = vec![
            [
                "case",
                "method",
                "nx",
                "time_step",
                "error_name",
                "error",
                "second_name",
                "second",
                "simulated [s]",
                "wall [s]",
                "cpu [s]",
                "outcome",
            ]
            .map(String::from)
            .to_vec(),
        ];
        for m in &self.measurements {
            let sph = m.config.is_sph();
            rows.push(vec![
                m.case.name.clone(),
                m.config.method_label(),
                m.config.resolution(),
                if sph { m.config.step_label() } else { String::new() },
                m.case.error.clone(),
                csv_number(m.error),
                m.case.second.clone(),
                csv_number(m.second),
                csv_number(m.simulated),
                csv_number(m.wall),
                csv_number(m.cpu),
                m.outcome.clone(),
            ]);
        }
        crate::output::csv::write_table(path, &rows)
    }
}

/// Reads measurements back from a CSV written by [`Report::write_csv`] (to merge a re-run case
/// into earlier figures).
pub fn read_csv(path: &Path) -> Result<Vec<Measurement>, crate::Error> {
    let bad = |line: usize, what: &str| crate::Error::Parse(format!("{}: line {line}: {what}", path.display()));
    let mut reader =
        ::csv::Reader::from_path(path).map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))?;
    let mut out = Vec::new();
    for (i, row) in reader.records().enumerate() {
        let line = i + 2;
        let row = row.map_err(|e| bad(line, &e.to_string()))?;
        let cell = |k: usize| row.get(k).ok_or_else(|| bad(line, &format!("no column {}", k + 1)));
        let number = |k: usize| -> Result<f64, crate::Error> {
            let text = cell(k)?;
            if text.is_empty() {
                Ok(f64::NAN)
            } else {
                text.parse().map_err(|_| bad(line, &format!("not a number: {text}")))
            }
        };
        let label = cell(1)?;
        let unknown = || bad(line, &format!("unknown method {label}"));
        // `delta-midpoint-h2` = delta, midpoint integrator, h = 2Δx (see `Config::method_label`).
        // Only delta has a smoothing ratio, always written, and only one a scene accepts (1 to 3).
        let (name, ratio) = match label.split_once("-h") {
            Some((name, ratio)) if name.starts_with("delta") => {
                let ratio = ratio.parse::<f64>().ok().filter(|r| (1.0..=3.0).contains(r)).ok_or_else(unknown)?;
                (name, Some(ratio))
            }
            Some(_) => return Err(unknown()),
            None => (label, None),
        };
        let (method, integrator) = match (name, ratio) {
            ("linear", None) => (Method::Linear, Integrator::SymplecticEuler),
            ("nonlinear", None) => (Method::Nonlinear, Integrator::SymplecticEuler),
            ("seed", None) => (Method::Seed, Integrator::SymplecticEuler),
            ("delta", Some(_)) => (Method::Delta, Integrator::SymplecticEuler),
            ("delta-midpoint", Some(_)) => (Method::Delta, Integrator::Midpoint),
            ("delta" | "delta-midpoint", None) => {
                return Err(bad(
                    line,
                    &format!(
                        "method {label} without its h/Δx: write {label}-h1.5 (a CSV from before the labels carried it) or the run's h"
                    ),
                ));
            }
            _ => return Err(unknown()),
        };
        let nx = || cell(2)?.parse::<usize>().map_err(|_| bad(line, "nx is not a whole number"));
        let config = if method == Method::Linear {
            Config::linear()
        } else if method == Method::Nonlinear {
            Config::nonlinear(nx()?)
        } else {
            let nx = nx()?;
            let mut fixed = Config::sph(method, nx, TimeStepPolicy::Fixed).with(integrator);
            if let Some(ratio) = ratio {
                fixed = fixed.smoothed(ratio);
            }
            match cell(3)? {
                "fixed" => fixed,
                step => {
                    let cfl = step.strip_prefix("cfl=").and_then(|c| c.parse().ok());
                    fixed.at_cfl(cfl.ok_or_else(|| bad(line, &format!("time step {step}: not fixed or cfl=<number>")))?)
                }
            }
        };
        out.push(Measurement {
            case: Case { name: cell(0)?.into(), error: cell(4)?.into(), second: cell(6)?.into() },
            config,
            error: number(5)?,
            second: number(7)?,
            simulated: number(8)?,
            wall: number(9)?,
            cpu: number(10)?,
            outcome: cell(11)?.into(),
        });
    }
    Ok(out)
}

impl Report {
    /// `earlier` measurements with those of the runs this report made replaced by this report's,
    /// the rest kept: the same case and config replaced in place, a new config of a case after the
    /// case's last earlier row (a re-run of one method's configs).
    pub fn merged_by_config_into(self, earlier: Vec<Measurement>) -> Report {
        let mut measurements = earlier;
        for m in self.measurements.clone() {
            let same = |e: &Measurement| e.case.name == m.case.name && e.config == m.config;
            if let Some(slot) = measurements.iter_mut().find(|e| same(e)) {
                *slot = m;
            } else {
                let at =
                    measurements.iter().rposition(|e| e.case.name == m.case.name).map_or(measurements.len(), |i| i + 1);
                measurements.insert(at, m);
            }
        }
        Report { measurements, ..self }
    }

    /// `earlier` measurements with those of the cases this report ran replaced by this report's,
    /// in the place of the first one replaced.
    pub fn merged_into(self, earlier: Vec<Measurement>) -> Report {
        let names: Vec<String> = self.measurements.iter().map(|m| m.case.name.clone()).collect();
        let mut fresh = Some(self.measurements);
        let mut measurements = Vec::new();
        for m in earlier {
            if names.contains(&m.case.name) {
                measurements.extend(fresh.take().into_iter().flatten());
            } else {
                measurements.push(m);
            }
        }
        measurements.extend(fresh.into_iter().flatten());
        Report { measurements, ..self }
    }
}

/// A figure for the summary: 4 significant digits, `failed` for NaN.
fn figure(v: f64) -> String {
    if v.is_nan() { "failed".into() } else { format!("{v:.4e}") }
}

/// A CSV cell: the number, or empty when it is not finite.
fn csv_number(v: f64) -> String {
    if v.is_finite() { v.to_string() } else { String::new() }
}
