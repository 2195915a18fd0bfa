//! The accuracy and stability benchmarks' library functions, on small subsets (run in release:
//! `cargo test --release --test accuracy`).

use slosh::accuracy::stability::{self, Outcome, Scheme};
use slosh::accuracy::{self, Config, Plan};
use slosh::scene::{Method, TimeStepPolicy};

fn record(name: &str) -> slosh::records::Record {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("records").join(name);
    slosh::records::read(&path, None).expect("the record in records/")
}

/// `slosh bench accuracy --quick`: every case gives finite figures for every method, with a cost,
/// and the CSV and chart are written.
#[test]
fn quick_accuracy_gives_finite_figures_for_every_method() {
    let report = accuracy::run(&Plan::quick(), &record("KOBE_SHI000.csv"), &mut |_| ()).unwrap();
    for method in [Method::Linear, Method::Seed, Method::Delta] {
        let runs: Vec<_> = report.measurements.iter().filter(|m| m.config.method == method).collect();
        // linear: decay, harmonic, record ×2, rest; SPH: those and the dam break.
        assert!(runs.len() >= 5, "{method:?}: {} measurements", runs.len());
        for m in runs {
            assert!(m.is_ok(), "{} {}: {}", m.case.name, m.config.label(), m.outcome);
            assert!(m.error.is_finite() && m.error >= 0.0, "{} {}: error {}", m.case.name, m.config.label(), m.error);
            assert!(m.second.is_finite(), "{} {}: {}", m.case.name, m.config.label(), m.second);
            assert!(m.cpu >= 0.0 && m.wall > 0.0 && m.simulated > 0.0);
        }
    }
    // The linear model is exact for the linear cases and not for the strong record.
    let linear = |case: &str| {
        report.measurements.iter().find(|m| m.config.method == Method::Linear && m.case.name.starts_with(case)).unwrap()
    };
    assert!(linear("free decay").error < 1e-9);
    assert!(linear("KOBE").error > 0.01);
    let dir = std::env::temp_dir().join(format!("slosh-accuracy-{}", std::process::id()));
    report.write_csv(&dir.join("accuracy.csv")).unwrap();
    accuracy::chart(&report, &dir.join("accuracy.svg")).unwrap();
    let back = accuracy::read_csv(&dir.join("accuracy.csv")).unwrap();
    assert_eq!(back.len(), report.measurements.len());
    for (a, b) in back.iter().zip(&report.measurements) {
        assert_eq!((&a.case, a.config, a.error, a.cpu, &a.outcome), (&b.case, b.config, b.error, b.cpu, &b.outcome));
    }
    assert!(std::fs::read_to_string(dir.join("accuracy.svg")).unwrap().contains("<circle"));
    std::fs::remove_dir_all(dir).unwrap();
}

/// Every kind of run the chart can hold comes back from the CSV as the same config: the method
/// label carries the integrator and delta's smoothing ratio, always; a label that is none of them
/// (an unknown or out-of-range ratio, a ratio on a scheme without one, delta without one) is an
/// error naming the line and the label.
#[test]
fn configs_round_trip_through_the_csv() {
    use slosh::scene::Integrator;
    let adaptive = |method, nx| Config::sph(method, nx, TimeStepPolicy::Adaptive);
    let configs = [
        Config::linear(),
        Config::sph(Method::Seed, 30, TimeStepPolicy::Fixed),
        adaptive(Method::Delta, 60).at_cfl(1.5),
        adaptive(Method::Delta, 60).with(Integrator::Midpoint).smoothed(1.5),
        adaptive(Method::Delta, 30).at_cfl(1.0).smoothed(2.5),
        adaptive(Method::Delta, 60).with(Integrator::Midpoint).smoothed(1.75),
    ];
    let case = accuracy::Case { name: "case".into(), error: "e".into(), second: "s".into() };
    let measurements = configs
        .iter()
        .map(|&config| accuracy::Measurement {
            case: case.clone(),
            config,
            error: 0.1,
            second: 0.2,
            simulated: 1.0,
            wall: 1.0,
            cpu: 1.0,
            outcome: "ok".into(),
        })
        .collect();
    let report =
        accuracy::Report { machine: String::new(), measurements, reference: configs[2], reference_cpu: 0.0, wall: 0.0 };
    let labels: Vec<String> = report.measurements.iter().map(|m| m.config.method_label()).collect();
    assert_eq!(labels, ["linear", "seed", "delta-h2", "delta-midpoint-h1.5", "delta-h2.5", "delta-midpoint-h1.75"]);
    let dir = std::env::temp_dir().join(format!("slosh-labels-{}", std::process::id()));
    let path = dir.join("accuracy.csv");
    report.write_csv(&path).unwrap();
    let back: Vec<Config> = accuracy::read_csv(&path).unwrap().iter().map(|m| m.config).collect();
    assert_eq!(back, configs);
    assert_eq!(configs[4].scene(2.0).delta.smoothing_ratio, 2.5);
    let original = std::fs::read_to_string(&path).unwrap();
    for bad in ["delta-hx", "delta-hNaN", "delta-h9", "seed-h2", "delta"] {
        std::fs::write(&path, original.replace("delta-h2.5", bad)).unwrap();
        let error = accuracy::read_csv(&path).unwrap_err().to_string();
        assert!(error.contains("line 6") && error.contains(bad), "{bad}: {error}");
        assert_eq!(error.contains("delta-h1.5"), bad == "delta", "{bad}: {error}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Dam break at nx = 60 (the column a = 0.5 m is 10 particles wide): the surge front follows
/// Koshizuka & Oka's (1996) MPS computation of the same ideal problem within an RMS relative error
/// of 4 % (delta) and 8 % (seed), and runs ahead of the experiments (Martin & Moyce 1952, Koshizuka
/// & Oka 1996), which lag any inviscid free-slip model (the gate is not lifted at once, the plate
/// has friction): by more than 5 % on average over their points. Measured here (CFL 0.3): delta
/// 3.0 % from the MPS run, 11 % ahead of the experiments on average; seed 5.7 % and 7.2 %
/// (its numerical friction slows it towards the experiments). A column that does not move, or a
/// front at twice the right speed, is 52 % off the MPS run.
#[test]
fn dam_break_front_follows_the_ideal_computation_ahead_of_the_experiments() {
    use accuracy::dam_break::{KOSHIZUKA_OKA, KOSHIZUKA_OKA_MPS, MARTIN_MOYCE, front, front_at, rms_relative};
    for (method, bound) in [(Method::Seed, 0.08), (Method::Delta, 0.04)] {
        let config = Config::sph(method, 60, TimeStepPolicy::Adaptive);
        let (z, run) = front(config, 4.2).unwrap();
        assert!(run.failure.is_none(), "{method:?}: {:?}", run.failure);
        let mps = rms_relative(&z, &KOSHIZUKA_OKA_MPS);
        assert!(mps < bound, "{method:?}: RMS against the MPS computation {mps}");
        let experiments: Vec<_> = MARTIN_MOYCE.iter().chain(&KOSHIZUKA_OKA).collect();
        let ahead = experiments.iter().map(|&&(t, ze)| front_at(&z, t).unwrap() / ze - 1.0).sum::<f64>()
            / experiments.len() as f64;
        assert!(ahead > 0.05, "{method:?}: the front is on average {ahead} ahead of the experiments");
        // The front only advances.
        assert!(z.windows(2).all(|w| w[1].1 >= w[0].1 - 0.05), "{method:?}: the front went back");
    }
}

/// The seed scheme at CFL 2 is far beyond its acoustic limit: the map reports the failure with its
/// time and cause, and its figures (of the last good state) are finite.
#[test]
fn unstable_setting_is_reported_with_time_and_cause() {
    let cell = stability::cell(Scheme::new(Method::Seed), 20, 2.0, 1.0).unwrap();
    assert!(cell.outcome.is_failure(), "{}", cell.describe());
    let failure = cell.failure.as_ref().expect("a solver error");
    assert!(failure.time < 1.0 && failure.time == cell.simulated, "{}", cell.describe());
    assert!(matches!(cell.outcome, Outcome::DensityBlowUp | Outcome::NonFinite | Outcome::TimeStepCollapse));
    assert!(cell.min_spacing.is_finite() && cell.escaped.is_finite() && cell.cpu.is_finite());
    // And a stable setting is reported stable.
    let cell = stability::cell(Scheme::new(Method::Delta), 20, 0.3, 0.5).unwrap();
    assert_eq!(cell.outcome, Outcome::Stable, "{}", cell.describe());
    assert!(cell.min_spacing > 0.5, "{}", cell.describe());
}
